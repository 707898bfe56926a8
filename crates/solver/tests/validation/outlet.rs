//! Outlets: particles reaching one leave the run with their springs, the rest carries on as
//! if they had never been there; counts and masses per phase; thread-count independence and
//! checkpoints with removals.

use polydem_core::{ParticleTable, Vec3};
use polydem_solver::{OutletConfig, OutletShape, PlaneWall, Solver, SolverConfig};

use super::common::*;

/// A frictional cluster of 27 spheres thrown together onto a floor, where it settles in
/// contact (springs and tangential history).
fn cluster(p: &mut ParticleTable, first_id: u64) {
    let mut id = first_id;
    for i in -1..=1 {
        for j in -1..=1 {
            for k in -1..=1 {
                let x = [i, j, k].map(|c| f64::from(c) * 2.02e-3);
                // Towards the centre, with a swirl: the contacts slide and stick (≈ 0.1 m/s).
                let v = [
                    -x[0] * 20.0 + x[1] * 30.0,
                    -x[1] * 20.0 - x[0] * 30.0,
                    -x[2] * 20.0,
                ];
                p.push_moving(id, 1 + (id % 2) as u32, 2e-3, x, v);
                id += 1;
            }
        }
    }
}

fn config(threads: usize, sort_every: u64) -> SolverConfig {
    let mut cfg = lsd_config(&[2500.0, 1000.0], 2000.0, 0.6, 0.4);
    cfg.threads = threads;
    cfg.sort_every = sort_every;
    cfg.outlets.push(OutletConfig {
        name: "box".into(),
        shape: OutletShape::Box {
            min: Vec3::new(0.02, -1.0, -1.0),
            max: Vec3::new(1.0, 1.0, 1.0),
        },
    });
    cfg
}

#[test]
fn removing_a_particle_leaves_the_others_exactly_as_without_it() {
    // The cluster, with and without a stray sphere flying off along x into a box outlet.
    // The stray (of a size and phase the cluster has: the same time step), thrown up into a
    // box outlet above z = 0.01 m while the cluster lies on the floor, never touches the cluster; removing it (it is index 0, so every other index
    // shifts) must leave the cluster's trajectories and springs bit for bit as in the run
    // that never had it.
    let mut cfg = config(1, 0);
    cfg.gravity = Vec3::new(0.0, 0.0, -9.81);
    cfg.outlets.push(OutletConfig {
        name: "above".into(),
        shape: OutletShape::Box {
            min: Vec3::new(-1.0, -1.0, 0.01),
            max: Vec3::new(1.0, 1.0, 1.0),
        },
    });
    cfg.planes.push(PlaneWall {
        point: Vec3::new(0.0, 0.0, -3.03e-3),
        normal: Vec3::new(0.0, 0.0, 1.0),
    });
    let mut with = ParticleTable::default();
    with.push_moving(1000, 2, 2e-3, [0.012, 0.0, 0.0], [0.0, 0.0, 0.5]);
    cluster(&mut with, 0);
    let mut without = ParticleTable::default();
    cluster(&mut without, 0);
    let mut a = Solver::new(&cfg, &with).unwrap();
    let mut b = Solver::new(&cfg, &without).unwrap();
    // Rising at 0.5 m/s against gravity it reaches z = 0.01 m at t = (0.5 − √(0.25 − 0.1962))/9.81.
    let t_cross = (0.5 - (0.25_f64 - 2.0 * 9.81 * 0.01).sqrt()) / 9.81;
    a.run_until(t_cross - 0.001, None, &mut ()).unwrap();
    b.run_until(t_cross - 0.001, None, &mut ()).unwrap();
    assert_eq!(a.len(), 28);
    let springs = b.capture_state().pair_xi;
    assert!(springs.iter().any(|x| *x != [0.0; 3]), "no spring to carry");
    a.run_until(0.08, None, &mut ()).unwrap();
    b.run_until(0.08, None, &mut ()).unwrap();
    assert_eq!(a.len(), 27);
    assert!(!a.ids().contains(&1000));
    let st = a.outlet_stats();
    assert_eq!(st[1].0, "above");
    assert_eq!(st[0].1.total_count(), 0);
    assert_eq!(st[1].1.count, vec![0, 1]);
    let m = 1000.0 * std::f64::consts::PI / 6.0 * 2e-3_f64.powi(3);
    assert_eq!(st[1].1.mass[0], 0.0);
    assert!((st[1].1.mass[1] - m).abs() < 1e-15 * m);
    // Removed at the first step whose centre is past the plane (the integrator's error on a
    // ballistic flight is O(dt)).
    let t_out = st[1].1.last.unwrap();
    eprintln!(
        "outlet: removed at {t_out:.6} s, ballistic crossing {t_cross:.6} s: {:+.2} dt",
        (t_out - t_cross) / a.dt()
    );
    assert!(
        (t_out - t_cross).abs() <= 3.0 * a.dt(),
        "left at {t_out}, crossing at {t_cross}"
    );
    assert_eq!(a.ids(), b.ids());
    assert_eq!(a.positions(), b.positions());
    assert_eq!(a.velocities(), b.velocities());
    assert_eq!(a.angular_velocities(), b.angular_velocities());
    // The cluster is in contact (springs carried through the removal's rebuild).
    assert!(a.listed_pairs() > 0);
    let sa = a.capture_state();
    let sb = b.capture_state();
    assert_eq!(sa.pair_xi, sb.pair_xi);
    assert!(
        sa.pair_xi.iter().any(|x| *x != [0.0; 3]),
        "no spring to carry"
    );
}

/// A falling, colliding stream through a plane outlet, sorted spatially.
fn stream(threads: usize) -> Solver {
    let mut cfg = config(threads, 7);
    cfg.gravity = Vec3::new(0.0, 0.0, -9.81);
    cfg.outlets.push(OutletConfig {
        name: "floor".into(),
        shape: OutletShape::Plane {
            point: Vec3::new(0.0, 0.0, -0.01),
            normal: Vec3::new(0.0, 0.0, 2.0),
        },
    });
    let mut p = ParticleTable::default();
    let mut id = 0;
    for k in 0..40 {
        for i in 0..5 {
            let x = [
                f64::from(i) * 2.2e-3,
                f64::from(k % 3) * 1e-4,
                f64::from(k) * 2.3e-3,
            ];
            let v = [0.0, 0.0, -0.3 * f64::from(i % 3)];
            p.push_moving(id, 1 + (id % 2) as u32, 2e-3, x, v);
            id += 1;
        }
    }
    Solver::new(&cfg, &p).unwrap()
}

#[test]
fn removals_do_not_depend_on_the_thread_count_and_survive_a_checkpoint() {
    let mut one = stream(1);
    let mut two = stream(2);
    one.run_until(0.08, None, &mut ()).unwrap();
    two.run_until(0.08, None, &mut ()).unwrap();
    let left = one.outlet_stats()[1].1.total_count();
    eprintln!("outlet: {left} of 200 left through the floor by t = 0.08 s");
    assert!(left > 20 && left < 200, "{left} left");
    assert_eq!(one.outlet_stats()[1].1, two.outlet_stats()[1].1);
    assert_eq!(one.capture_state(), two.capture_state());
    // Every particle is either in the run or counted out, once.
    let n0 = 200;
    let counted: u64 = one.outlet_stats().iter().map(|o| o.1.total_count()).sum();
    assert_eq!(one.len() as u64 + counted, n0);
    assert!(one.positions().iter().all(|p| p.z > -0.01));
    // Continue from a checkpoint taken mid-removal: the same as going on.
    let state = one.capture_state();
    let mut resumed = stream(2);
    resumed.restore_state(state).unwrap();
    one.run_until(0.12, None, &mut ()).unwrap();
    resumed.run_until(0.12, None, &mut ()).unwrap();
    assert_eq!(one.capture_state(), resumed.capture_state());
    assert!(one.outlet_stats()[1].1.total_count() > left);
}

#[test]
fn an_unusable_outlet_is_refused_by_its_index() {
    let mut cfg = config(1, 0);
    cfg.outlets.push(OutletConfig {
        name: "flat".into(),
        shape: OutletShape::Box {
            min: Vec3::new(0.0, 0.0, 0.0),
            max: Vec3::new(1.0, 0.0, 1.0),
        },
    });
    let e = Solver::new(&cfg, &ParticleTable::default()).unwrap_err();
    assert!(e.to_string().contains("outlets[1]"), "{e}");
}
