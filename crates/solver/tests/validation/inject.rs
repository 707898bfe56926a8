//! Adding particles mid-run: bigger diameters than any before are found by the neighbour
//! search (MFiX sizes its grid before the inlet's PSD is known and misses them), room queries,
//! and the time step shrinking (with a warning) when smaller particles arrive.

use polydem_core::{ParticleTable, Vec3};
use polydem_solver::{PlaneWall, Solver, SolverConfig, SolverWarning};

use super::common::*;

#[test]
fn a_bigger_particle_injected_mid_run_feels_every_small_one_it_touches() {
    // A layer of 1 mm spheres at rest; a 10 mm sphere is added so that it overlaps the 9
    // spheres under it by known amounts. Its force must be the sum of the 9 linear springs
    // (exact up to rounding: no damping at rest, no friction), which needs every one of the 9
    // pairs to be in the list.
    let cfg = lsd_config(&[2500.0], 1000.0, 0.5, 0.0);
    let mut p = ParticleTable::default();
    let mut id = 0;
    for i in -5..=5 {
        for j in -5..=5 {
            p.push(
                id,
                1,
                1e-3,
                [f64::from(i) * 1.2e-3, f64::from(j) * 1.2e-3, 0.0],
            );
            id += 1;
        }
    }
    let mut s = Solver::new(&cfg, &p).unwrap();
    for _ in 0..10 {
        s.step().unwrap();
    }
    let (rb, rs) = (5e-3, 0.5e-3);
    let zc = 5.2e-3; // overlaps the sphere below by 0.3 mm, its 4 side neighbours by 0.16 mm, the 4 diagonal ones by 0.03 mm
    assert!(!s.has_room(&Vec3::new(0.0, 0.0, zc), rb));
    assert!(s.has_room(&Vec3::new(0.0, 0.0, rb + rs + 1e-6), rb));
    let mut big = ParticleTable::default();
    big.push(10_000, 1, 2.0 * rb, [0.0, 0.0, zc]);
    s.add_particles(&big).unwrap();
    s.refresh_forces();
    let k = s.ids().iter().position(|&i| i == 10_000).unwrap();
    let c = s.positions()[k];
    let mut expect = Vec3::zeros();
    let mut touching = 0;
    for (q, d) in s.positions().iter().zip(s.diameters()) {
        let dv = c - q;
        let dist = dv.norm();
        let ov = rb + 0.5 * d - dist;
        if dist > 0.0 && ov > 0.0 && *d < 2e-3 {
            expect += dv / dist * (1000.0 * ov);
            touching += 1;
        }
    }
    assert_eq!(touching, 9);
    let f = s.forces()[k];
    eprintln!(
        "inject: big sphere's force vs the sum of its {touching} springs: {:.2e} relative",
        (f - expect).norm() / expect.norm()
    );
    assert!(
        (f - expect).norm() < 1e-9 * expect.norm(),
        "{f:?} vs {expect:?} ({touching} contacts)"
    );
}

#[test]
fn smaller_particles_shrink_the_automatic_step_with_a_warning() {
    let mut cfg = lsd_config(&[2500.0], 1000.0, 0.5, 0.0);
    cfg.planes.push(PlaneWall {
        point: Vec3::zeros(),
        normal: Vec3::new(0.0, 0.0, 1.0),
    });
    let mut p = ParticleTable::default();
    p.push(1, 1, 2e-3, [0.0, 0.0, 0.01]);
    let mut s = Solver::new(&cfg, &p).unwrap();
    let dt0 = s.dt();
    let mut q = ParticleTable::default();
    q.push(2, 1, 1e-3, [0.01, 0.0, 0.01]);
    s.add_particles(&q).unwrap();
    // t_c ∝ √m ∝ d^{3/2}: halving the smallest diameter divides dt by 2^{3/2}.
    assert!((dt0 / s.dt() - 2f64.powf(1.5)).abs() < 1e-9);
    assert!(matches!(
        s.warnings().last(),
        Some(SolverWarning::TimeStepReduced { .. })
    ));
    // Declaring the inlet's smallest diameter up front sizes dt once.
    cfg.phases[0].min_diameter = Some(1e-3);
    let mut s = Solver::new(&cfg, &p).unwrap();
    let dt1 = s.dt();
    s.add_particles(&q).unwrap();
    assert_eq!(s.dt(), dt1);
    assert!(s.warnings().is_empty());
    // Duplicate ids and unknown phases are refused, and nothing is added.
    let n = s.len();
    assert!(s.add_particles(&q).is_err());
    let mut bad = ParticleTable::default();
    bad.push(9, 3, 1e-3, [0.0; 3]);
    assert!(s.add_particles(&bad).is_err());
    assert_eq!(s.len(), n);
}

#[test]
fn particles_added_without_a_rebuild_collide_exactly_as_after_one() {
    // Added particles join the current lists with no pairs and the solver rebuilds before any
    // of them could touch (the closing distance is bounded by twice the largest speed). So a
    // stream of spheres shot at a resting row, each added a fraction of a millimetre away at
    // 2 m/s with friction on, must give the same trajectories, bit for bit, as when every
    // addition is followed by an immediate rebuild.
    let run = |rebuild_at_once: bool| {
        let mut cfg = lsd_config(&[2500.0], 1000.0, 0.5, 0.3);
        // A wide skin, so that the displacement trigger (skin/2 = 1 mm) comes long after the
        // 0.2 mm gaps close: only the pending-gap bound can bring the rebuild in time.
        cfg.skin = Some(2e-3);
        let mut p = ParticleTable::default();
        for k in 0..8 {
            p.push(k, 1, 1e-3, [f64::from(k as u32) * 1.05e-3, 0.0, 0.0]);
        }
        let mut s = Solver::new(&cfg, &p).unwrap();
        let mut id = 100;
        for round in 0..8u32 {
            let mut q = ParticleTable::default();
            let x = f64::from(round) * 1.05e-3 + 1e-5 * f64::from(round % 3);
            // 0.2 mm above its target, falling at 2 m/s; a neighbour 1.3 mm higher.
            q.push_moving(id, 1, 1e-3, [x, 1.2e-3, 1e-4], [0.0, -2.0, 0.0]);
            q.push_moving(id + 1, 1, 1e-3, [x, 2.5e-3, 0.0], [0.1, -2.5, 0.0]);
            id += 2;
            let before = s.rebuilds();
            s.add_particles(&q).unwrap();
            if rebuild_at_once {
                s.rebuild_neighbors();
            } else {
                assert_eq!(
                    s.rebuilds(),
                    before,
                    "the addition itself rebuilt the lists"
                );
            }
            for _ in 0..60 {
                s.step().unwrap();
            }
        }
        (
            s.positions().to_vec(),
            s.velocities().to_vec(),
            s.angular_velocities().to_vec(),
        )
    };
    let (x1, v1, w1) = run(false);
    let (x2, v2, w2) = run(true);
    assert_eq!(x1, x2);
    assert_eq!(v1, v2);
    assert_eq!(w1, w2);
    // And the collisions did happen: the row, at rest before, was hit and set moving (the
    // last sphere, aimed at in the last round, not yet).
    assert!(v1.iter().take(7).all(|v| v.y < -0.1), "{v1:?}");
}

/// A resting bed of 100 equal 1 mm spheres on a floor, with friction, and 12 fast spheres
/// falling onto it (equal sizes: pair ownership goes by index; rows numbered against y, so a
/// sort into cell order reverses each row and hands its pairs to the other sphere).
fn bombarded_bed() -> (SolverConfig, ParticleTable) {
    let mut cfg = lsd_config(&[2500.0], 1000.0, 0.5, 0.3);
    cfg.planes.push(PlaneWall {
        point: Vec3::zeros(),
        normal: Vec3::new(0.0, 0.0, 1.0),
    });
    let mut p = ParticleTable::default();
    let mut id = 0;
    for i in 0..10 {
        for j in (0..10).rev() {
            p.push(
                id,
                1,
                1e-3,
                [f64::from(i) * 1.02e-3, f64::from(j) * 1.02e-3, 0.5e-3],
            );
            id += 1;
        }
    }
    for k in 0..12u32 {
        let (x, y) = (f64::from(k % 4) * 2.5e-3, f64::from(k / 4) * 3.1e-3);
        p.push_moving(
            id,
            1,
            1e-3,
            [x + 0.3e-3, y + 0.2e-3, 3e-3 + 0.7e-3 * f64::from(k)],
            [0.05 * f64::from(k % 3), -0.1, -2.0 - 0.1 * f64::from(k)],
        );
        id += 1;
    }
    (cfg, p)
}

#[test]
fn per_particle_skins_leave_trajectories_exactly_as_a_fresh_list_every_step() {
    // The list gives fast particles wider skins (up to 4× skin/2, by speed against the 90th
    // percentile), so that a few fast ones no longer set the rebuild rate. Which pairs are
    // listed changes, never which touch: a resting bed on a floor bombarded by fast spheres,
    // with friction, must follow the same trajectories, bit for bit, with a narrow skin, a wide
    // one, and a list rebuilt from scratch every step.
    let run = |skin: f64, every_step: bool| {
        let (mut cfg, p) = bombarded_bed();
        cfg.skin = Some(skin);
        let mut s = Solver::new(&cfg, &p).unwrap();
        for _ in 0..3000 {
            if every_step {
                s.rebuild_neighbors();
            }
            s.step().unwrap();
        }
        (
            s.positions().to_vec(),
            s.velocities().to_vec(),
            s.angular_velocities().to_vec(),
            s.rebuilds(),
        )
    };
    let (x0, v0, w0, _) = run(1e-4, true);
    let (x1, v1, w1, r1) = run(1e-4, false);
    let (x2, v2, w2, r2) = run(6e-4, false);
    assert_eq!(x0, x1);
    assert_eq!(v0, v1);
    assert_eq!(w0, w1);
    assert_eq!(x0, x2);
    assert_eq!(v0, v2);
    assert_eq!(w0, w2);
    // The bed was hit (some bed sphere moves) and the lists were rebuilt, far less often with
    // the wide skin.
    assert!(v1.iter().take(100).any(|v| v.norm() > 0.05), "bed not hit");
    assert!(r1 > 10 && r2 < r1, "rebuilds {r1} (narrow) vs {r2} (wide)");
}

#[test]
fn spatial_sorts_renumber_particles_without_changing_their_motion() {
    // With `sort_every`, the particles are renumbered in cell order at construction and then
    // at rebuilds, and every per-particle array and pair spring moves with them. Pair
    // orientation (by size, then id), the order of each particle's sums (partners by id) and
    // the springs (carried by ids) do not depend on the index order, so the trajectories are
    // the same bits (springs not carried across the sorts move spheres by 1.3e-4 m, measured
    // before ids keyed them).
    let run = |sort_every: u64, threads: usize| {
        let (mut cfg, p) = bombarded_bed();
        cfg.skin = Some(1e-4);
        cfg.sort_every = sort_every;
        cfg.threads = threads;
        let mut s = Solver::new(&cfg, &p).unwrap();
        let mut orders = std::collections::HashSet::new();
        for _ in 0..3000 {
            s.step().unwrap();
            orders.insert(s.ids().to_vec());
        }
        let mut by_id: Vec<(u64, Vec3, Vec3, Vec3)> = (0..s.len())
            .map(|k| {
                (
                    s.ids()[k],
                    s.positions()[k],
                    s.velocities()[k],
                    s.angular_velocities()[k],
                )
            })
            .collect();
        by_id.sort_by_key(|r| r.0);
        (by_id, orders.len())
    };
    let (plain, n_plain) = run(0, 1);
    let (sorted, n_sorted) = run(50, 1);
    let (sorted2, _) = run(50, 2);
    assert_eq!(n_plain, 1);
    assert!(
        n_sorted > 2,
        "only {n_sorted} orders: the sorts did not renumber"
    );
    let mut worst: f64 = 0.0;
    for (a, b) in plain.iter().zip(&sorted) {
        assert_eq!(a.0, b.0);
        worst = worst.max((a.1 - b.1).norm());
    }
    assert_eq!(
        plain, sorted,
        "sorted and unsorted differ (positions by {worst:e} m)"
    );
    // The bed was hit.
    assert!(
        plain.iter().take(100).any(|r| r.2.norm() > 0.05),
        "bed not hit"
    );
    // Threads do not change the sorted run.
    assert_eq!(sorted, sorted2);
}
