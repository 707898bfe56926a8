//! Stability map: raise dt/t_c until the guard trips; the boundary must agree with the stored
//! one, stay well above the accepted limit, and nothing before it may give e_out > 1 or NaN.

use polydem_core::{ParticleTable, Vec3};
use polydem_solver::timestep::{measured_boundary, stability_limit};
use polydem_solver::{IntegratorKind, PlaneWall, Solver, SolverError, TimeStepRule};

use super::common::*;

fn binary(integ: IntegratorKind, ratio: f64, e: f64) -> Result<f64, SolverError> {
    let mut cfg = lsd_config(&[2500.0], 1000.0, e, 0.0);
    cfg.integrator = integ;
    let d = 2e-3;
    let mut p = ParticleTable::default();
    p.push_moving(1, 1, d, [-(d / 2.0 + 1e-5), 0.0, 0.0], [0.5, 0.0, 0.0]);
    p.push_moving(2, 1, d, [d / 2.0 + 1e-5, 0.0, 0.0], [-0.5, 0.0, 0.0]);
    let t_c = Solver::new(&cfg, &p)?.collision_time();
    cfg.time_step = TimeStepRule::Fixed {
        dt: ratio * t_c,
        force: true,
    };
    let mut s = Solver::new(&cfg, &p)?;
    for _ in 0..(4.0 / ratio) as usize + 20 {
        s.step()?;
    }
    Ok(s.velocities()[1].x - s.velocities()[0].x)
}

fn pack(integ: IntegratorKind, ratio: f64) -> Result<(), SolverError> {
    let mut cfg = lsd_config(&[2500.0], 1000.0, 0.5, 0.5);
    cfg.integrator = integ;
    cfg.gravity = Vec3::new(0.0, 0.0, -9.81);
    let l = 0.012;
    for k in 0..3 {
        let mut n = Vec3::zeros();
        n[k] = 1.0;
        cfg.planes.push(PlaneWall {
            point: Vec3::zeros(),
            normal: n,
        });
        if k < 2 {
            let mut q = Vec3::zeros();
            q[k] = l;
            cfg.planes.push(PlaneWall {
                point: q,
                normal: -n,
            });
        }
    }
    let mut p = ParticleTable::default();
    let mut id = 0;
    for k in 0..8 {
        for j in 0..5 {
            for i in 0..5 {
                let d = if (i + j + k) % 3 == 0 { 2.2e-3 } else { 1.8e-3 };
                let c = [
                    1.2e-3 + 2.4e-3 * f64::from(i),
                    1.2e-3 + 2.4e-3 * f64::from(j),
                    1.2e-3 + 2.3e-3 * f64::from(k),
                ];
                p.push(id, 1, d, c);
                id += 1;
            }
        }
    }
    let t_c = Solver::new(&cfg, &p)?.collision_time();
    cfg.time_step = TimeStepRule::Fixed {
        dt: ratio * t_c,
        force: true,
    };
    let mut s = Solver::new(&cfg, &p)?;
    for _ in 0..(0.15 / (ratio * t_c)) as usize {
        s.step()?;
    }
    Ok(())
}

#[test]
fn stability_map_boundary_is_where_stored_and_nothing_before_it_gains_energy() {
    for integ in [
        IntegratorKind::SymplecticEuler,
        IntegratorKind::VelocityVerlet,
    ] {
        // Same grid as examples/stability_map.rs (×1.15 from 0.02), started at its 12th point
        // (0.0936) to keep the test short; the points below were checked there.
        let mut r = 0.02 * 1.15f64.powi(11);
        let mut boundary = None;
        while r < 1.0 {
            let mut tripped = pack(integ, r).is_err();
            for e in [0.1, 0.5, 0.9] {
                match binary(integ, r, e) {
                    Ok(v) => {
                        assert!(
                            v.is_finite() && v < 1.0,
                            "{integ:?} dt/t_c {r}: e {e} → {v}"
                        );
                    }
                    Err(_) => tripped = true,
                }
            }
            if tripped {
                boundary = Some(r);
                break;
            }
            r *= 1.15;
        }
        let b = boundary.expect("the guard must trip before dt/t_c = 1");
        eprintln!(
            "stability {integ:?}: guard trips at dt/t_c = {b:.4} (stored {:.4}); accepted limit {:.4}",
            measured_boundary(integ),
            stability_limit(integ)
        );
        // The stored boundary is this grid point (to rounding of the grid, 1e-3).
        assert!(
            (b - measured_boundary(integ)).abs() < 1e-3,
            "{integ:?}: boundary {b}"
        );
        assert!(b >= 2.0 * stability_limit(integ));
    }
}

#[test]
fn user_dt_is_warned_refused_or_forced() {
    let cfg = lsd_config(&[2500.0], 1000.0, 0.5, 0.0);
    let mut p = ParticleTable::default();
    p.push(1, 1, 2e-3, [0.0; 3]);
    let t_c = Solver::new(&cfg, &p).unwrap().collision_time();
    let mut c = cfg.clone();
    c.time_step = TimeStepRule::Fixed {
        dt: 0.12 * t_c,
        force: false,
    };
    let s = Solver::new(&c, &p).unwrap();
    assert_eq!(s.warnings().len(), 1, "{:?}", s.warnings());
    c.time_step = TimeStepRule::Fixed {
        dt: 0.2 * t_c,
        force: false,
    };
    let err = Solver::new(&c, &p).unwrap_err();
    assert!(matches!(err, SolverError::TimeStepTooLarge { .. }), "{err}");
    c.time_step = TimeStepRule::Fixed {
        dt: 0.2 * t_c,
        force: true,
    };
    assert!(Solver::new(&c, &p).is_ok());
}

#[test]
fn guard_names_step_time_ids_and_cause() {
    // Two spheres driven far into each other by a huge dt: the guard must stop the run with
    // an error naming the step, the time, both ids and a cause.
    let mut cfg = lsd_config(&[2500.0], 1000.0, 0.9, 0.0);
    let mut p = ParticleTable::default();
    p.push_moving(41, 1, 2e-3, [-1.01e-3, 0.0, 0.0], [5.0, 0.0, 0.0]);
    p.push_moving(42, 1, 2e-3, [1.01e-3, 0.0, 0.0], [-5.0, 0.0, 0.0]);
    let t_c = Solver::new(&cfg, &p).unwrap().collision_time();
    cfg.time_step = TimeStepRule::Fixed {
        dt: 0.05 * t_c,
        force: false,
    };
    cfg.guard.check_interval = 1;
    let mut s = Solver::new(&cfg, &p).unwrap();
    let err = (0..10_000).try_for_each(|_| s.step()).unwrap_err();
    match &err {
        SolverError::Unstable {
            step,
            time,
            ids,
            cause,
            ..
        } => {
            assert!(*step > 0 && *time > 0.0);
            assert_eq!(ids.len(), 2);
            assert!(ids.contains(&41) && ids.contains(&42));
            assert!(!cause.is_empty());
        }
        e => panic!("unexpected {e}"),
    }
    assert!(err.to_string().contains("overlap"), "{err}");
}

#[test]
fn the_default_guard_catches_a_blown_up_rebound_inside_one_short_contact() {
    // With the default guard (configured interval 25 steps), a contact lasting two steps used
    // to end between two checks, and a 10:1 pair moving with the big sphere's momentum hid a
    // rebound gain inside its common kinetic energy (the study reported e_out = 4.15 as a
    // result). Now the guard checks at least twice per collision time and measures the gain
    // in the centre-of-mass frame: at dt = t_c (a one-step contact that gains 72 % of the
    // pair's energy; 1 % of the lab-frame kinetic energy) the run must stop with `Unstable`
    // before the pair is 10 diameters apart, and well inside the stable range (t_c/20) it
    // must not. (Between 0.45 and 0.83 t_c this pair still rebounds with e < 0.6: a contact
    // of one or two steps has no time to blow up.)
    let run = |factor: f64| -> Result<f64, SolverError> {
        let mut cfg = lsd_config(&[2500.0], 1000.0, 0.5, 0.0);
        cfg.integrator = IntegratorKind::SymplecticEuler;
        let (d1, d2) = (10e-3, 1e-3);
        let probe = head_on(&cfg, d1, d2, 0.5, -0.5, (1, 1));
        cfg.time_step = TimeStepRule::Fixed {
            dt: probe.collision_time() / factor,
            force: true,
        };
        let mut s = head_on(&cfg, d1, d2, 0.5, -0.5, (1, 1));
        let v0 = rel_normal_speed(&s);
        while (s.positions()[1] - s.positions()[0]).norm() < 10.0 * d1 {
            s.step()?;
        }
        Ok(rel_normal_speed(&s) / v0)
    };
    let r = run(1.0);
    assert!(matches!(r, Err(SolverError::Unstable { .. })), "{r:?}");
    let e = run(20.0).unwrap();
    eprintln!("stability: 10:1 pair at dt = t_c/20: e_out/e_in ratio {e:.4}; at dt = t_c: {r:?}");
    assert!(e.abs() < 1.0, "e_out ratio {e}");
}
