//! Adding particles mid-run: bigger diameters than any before are found by the neighbour
//! search (MFiX sizes its grid before the inlet's PSD is known and misses them), room queries,
//! and the time step shrinking (with a warning) when smaller particles arrive.

use polydem_core::{ParticleTable, Vec3};
use polydem_solver::{PlaneWall, Solver, SolverWarning};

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
