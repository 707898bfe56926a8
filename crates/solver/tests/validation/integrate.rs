//! Integrators: free fall against the closed forms, energy drift without dissipation,
//! determinism.

use polydem_core::{ParticleTable, Vec3};
use polydem_solver::{IntegratorKind, PlaneWall, Solver, TimeStepRule};

use super::common::*;

#[test]
fn free_fall_is_exact_to_the_integrators_order() {
    let g = -9.80665;
    for integ in [
        IntegratorKind::SymplecticEuler,
        IntegratorKind::VelocityVerlet,
    ] {
        let mut cfg = lsd_config(&[2500.0], 1000.0, 0.5, 0.0);
        cfg.gravity = Vec3::new(0.0, 0.0, g);
        cfg.integrator = integ;
        let dt = 2e-5;
        cfg.time_step = TimeStepRule::Fixed { dt, force: false };
        let mut p = ParticleTable::default();
        p.push_moving(7, 1, 2e-3, [0.0, 0.0, 1.0], [0.0, 0.0, 0.3]);
        let mut s = Solver::new(&cfg, &p).unwrap();
        let n = 5000;
        for _ in 0..n {
            s.step().unwrap();
        }
        let t = n as f64 * dt;
        let z = s.positions()[0].z;
        let exact = 1.0 + 0.3 * t + 0.5 * g * t * t;
        match integ {
            // Velocity Verlet is exact for constant acceleration: only rounding remains
            // (2000 steps × ~1e-16 relative ≈ 1e-13 m; 1e-11 m bound).
            IntegratorKind::VelocityVerlet => assert!((z - exact).abs() < 1e-11, "{z} vs {exact}"),
            // Symplectic Euler: x_n = x0 + v0 t + g dt² n(n+1)/2, i.e. exact + g t dt/2: the
            // first-order error, matched to rounding.
            IntegratorKind::SymplecticEuler => {
                let discrete = exact + 0.5 * g * t * dt;
                assert!((z - discrete).abs() < 1e-11, "{z} vs {discrete}");
                assert!((z - exact).abs() > 1e-6);
            }
        }
        let vz = s.velocities()[0].z;
        eprintln!(
            "free fall {integ:?}: z - exact = {:+.2e} m, z - (exact + g t dt/2) = {:+.2e} m",
            z - exact,
            z - (exact + 0.5 * g * t * dt)
        );
        assert!((vz - (0.3 + g * t)).abs() < 1e-12);
    }
}

fn gas(integ: IntegratorKind, threads: usize, mu: f64) -> Solver {
    // 343 spheres (d 1–3 mm) in a closed box of planes, random velocities, no gravity.
    let mut cfg = lsd_config(&[2500.0], 1000.0, if mu > 0.0 { 0.5 } else { 1.0 }, mu);
    cfg.integrator = integ;
    cfg.threads = threads;
    let l = 0.03;
    for k in 0..3 {
        let mut n = Vec3::zeros();
        n[k] = 1.0;
        cfg.planes.push(PlaneWall {
            point: Vec3::zeros(),
            normal: n,
        });
        let mut p = Vec3::zeros();
        p[k] = l;
        cfg.planes.push(PlaneWall {
            point: p,
            normal: -n,
        });
    }
    if mu > 0.0 {
        cfg.gravity = Vec3::new(0.0, 0.0, -9.81);
    }
    let mut rng = polydem_core::rng::stream(3, "gas");
    use rand::RngExt as _;
    let mut t = ParticleTable::default();
    let mut id = 0;
    for i in 0..7 {
        for j in 0..7 {
            for k in 0..7 {
                let d = 1e-3 + 2e-3 * rng.random::<f64>();
                let c = [i, j, k].map(|q| 0.0025 + f64::from(q) * 0.004);
                let v = [0, 1, 2].map(|_| rng.random_range(-0.5..0.5));
                t.push_moving(id, 1, d, c, v);
                id += 1;
            }
        }
    }
    Solver::new(&cfg, &t).unwrap()
}

#[test]
fn energy_drift_without_dissipation_is_bounded() {
    // e = 1, μ = 0: total energy (kinetic + elastic) is conserved by the physics. With
    // dt = t_c/50 a symplectic integrator keeps it within a bounded band; over 3000 steps
    // (~60 collision times, ~10 collisions per particle) we require < 1 % drift of the
    // initial energy at the end and < 3 % excursion at any checked step.
    for integ in [
        IntegratorKind::SymplecticEuler,
        IntegratorKind::VelocityVerlet,
    ] {
        let mut s = gas(integ, 1, 0.0);
        let e0 = s.mechanical_energy();
        let mut worst: f64 = 0.0;
        for k in 0..3000 {
            s.step().unwrap();
            if k % 100 == 0 {
                worst = worst.max((s.mechanical_energy() - e0).abs() / e0);
            }
        }
        let end = (s.mechanical_energy() - e0).abs() / e0;
        eprintln!("energy drift {integ:?}: end {end:.2e}, worst excursion {worst:.2e} of E0");
        assert!(end < 0.01, "{integ:?}: end drift {end}");
        assert!(worst < 0.03, "{integ:?}: worst excursion {worst}");
    }
}

#[test]
fn same_seed_same_result_and_thread_count_does_not_change_bits() {
    let run = |threads: usize| {
        let mut s = gas(IntegratorKind::SymplecticEuler, threads, 0.5);
        for _ in 0..600 {
            s.step().unwrap();
        }
        (
            s.positions().to_vec(),
            s.velocities().to_vec(),
            s.angular_velocities().to_vec(),
        )
    };
    let a = run(1);
    let b = run(1);
    let c = run(2);
    let d = run(3);
    assert_eq!(a, b);
    // Bit-identical: forces are summed per particle in a fixed order, reductions in fixed chunks.
    assert_eq!(a, c);
    assert_eq!(a, d);
}
