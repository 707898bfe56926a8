//! Rigid particle groups (MFiX's `des_rigid_motion`) against closed forms: the group's
//! particles are where the closed-form pose puts them, a free sphere struck by a translating
//! group leaves as from an infinite mass, the group feels nothing, and its load is what the
//! free particles receive, reversed.

use polydem_core::{ParticleTable, Vec3};
use polydem_solver::motion::{Motion, MotionChain, Signal};
use polydem_solver::{RigidGroup, Solver};

use super::common::*;

const D: f64 = 2e-3;

fn rotate_z(center: Vec3, omega: f64) -> Motion {
    Motion::Rotate {
        center,
        axis: Vec3::z(),
        omega: Signal::from(omega),
    }
}

fn translate(v: Vec3) -> Motion {
    Motion::Translate {
        velocity: [Signal::from(v.x), Signal::from(v.y), Signal::from(v.z)],
    }
}

/// The rigid group's particles (phase 2) in id order: ids, positions, velocities, spins.
fn group(s: &Solver) -> Vec<(u64, Vec3, Vec3, Vec3)> {
    let f = s.root_frame().unwrap();
    (0..f.ids.len())
        .filter(|&k| f.phase[k] == 2)
        .map(|k| {
            (
                f.ids[k],
                f.position[k],
                f.velocity[k],
                f.angular_velocity.as_ref().map_or(Vec3::zeros(), |w| w[k]),
            )
        })
        .collect()
}

/// A row of `n` rigid spheres of phase 2 along x from `x0`, `pitch` apart (ids from 100).
fn rigid_row(t: &mut ParticleTable, n: usize, x0: Vec3, pitch: f64, d: f64) {
    for k in 0..n {
        let p = x0 + Vec3::x() * (pitch * k as f64);
        t.push(100 + k as u64, 2, d, [p.x, p.y, p.z]);
    }
}

#[test]
fn a_rigid_group_is_where_its_closed_form_pose_puts_it() {
    // A screw-like motion: a translation along z at W composed with a rotation about the z
    // axis through c at Ω. Every particle X₀ is at c + R_z(Ωt)(X₀ − c) + W t ẑ with velocity
    // W ẑ + Ω ẑ × (x − c − W t ẑ) and spin Ω ẑ (written out here, not through the solver's
    // Pose): 1e-12 m is ~1e4 ulps of the 1e-2 m coordinates, room for the different operation
    // order, while a step's motion is ~1e-5 m, so a position late by one step fails.
    let (omega, w) = (7.0, 0.3);
    let c = Vec3::new(0.01, -0.02, 0.0);
    let mut cfg = lsd_config(&[2500.0, 7800.0], 1000.0, 0.5, 0.3);
    cfg.rigid.push(RigidGroup {
        phase: 2,
        motion: MotionChain {
            motions: vec![translate(Vec3::new(0.0, 0.0, w)), rotate_z(c, omega)],
        },
        torque_center: c,
    });
    let mut t = ParticleTable::default();
    // A free sphere far away sets the time step.
    t.push(1, 1, D, [1.0, 1.0, 1.0]);
    rigid_row(&mut t, 6, Vec3::new(0.0, 0.0, 0.005), 1.5 * D, D);
    let x0: Vec<Vec3> = (0..6)
        .map(|k| Vec3::new(1.5 * D * k as f64, 0.0, 0.005))
        .collect();
    let mut s = Solver::new(&cfg, &t).unwrap();
    assert_eq!(s.len(), 1, "the group's particles are not free particles");
    for _ in 0..5 {
        s.run_steps(37).unwrap();
        let time = s.time();
        let (sn, cs) = (omega * time).sin_cos();
        for (k, (id, x, v, spin)) in group(&s).into_iter().enumerate() {
            assert_eq!(id, 100 + k as u64);
            let r = x0[k] - c;
            let expect = c
                + Vec3::new(cs * r.x - sn * r.y, sn * r.x + cs * r.y, r.z)
                + Vec3::new(0.0, 0.0, w * time);
            assert!((x - expect).norm() < 1e-12, "t {time}: {x:?} vs {expect:?}");
            let ve = Vec3::new(0.0, 0.0, w)
                + Vec3::new(0.0, 0.0, omega).cross(&(expect - c - Vec3::new(0.0, 0.0, w * time)));
            assert!((v - ve).norm() < 1e-12, "t {time}: {v:?} vs {ve:?}");
            assert_eq!(spin, Vec3::new(0.0, 0.0, omega));
        }
    }
}

#[test]
fn a_free_sphere_struck_by_a_translating_group_leaves_as_from_an_infinite_mass() {
    // In the frame of a group moving at constant U (a Galilean frame) a free sphere at rest
    // comes at it at −U and an elastic contact (e = 1, no friction) sends it back at +U: 2U in
    // the lab, momentum 2mU, whatever the group's own mass (a driven body). The linear
    // spring's rebound under symplectic Euler at dt = t_c/50 conserves a modified energy and
    // the contact's start and end fall between steps: measured 2U·(1 + 1.0e-4); 1e-3 is far
    // below what a finite group mass would give (a group of the free sphere's own mass stops
    // and it leaves at U: 50 %).
    let u = 0.5;
    let mut cfg = lsd_config(&[2500.0, 2500.0], 1000.0, 1.0, 0.0);
    cfg.rigid.push(RigidGroup {
        phase: 2,
        motion: MotionChain {
            motions: vec![translate(Vec3::new(u, 0.0, 0.0))],
        },
        torque_center: Vec3::zeros(),
    });
    let mut t = ParticleTable::default();
    // The group: a 3 × 3 plate of spheres in the y–z plane, the middle one on the x axis.
    for (k, (y, z)) in [-1.0, 0.0, 1.0]
        .iter()
        .flat_map(|y| [-1.0, 0.0, 1.0].map(|z| (*y, z)))
        .enumerate()
    {
        t.push(100 + k as u64, 2, D, [0.0, y * D, z * D]);
    }
    t.push(1, 1, D, [1.05 * D, 0.0, 0.0]);
    let mut s = Solver::new(&cfg, &t).unwrap();
    let m = mass(2500.0, D);
    let mut touched = false;
    let mut impulse = Vec3::zeros();
    for _ in 0..20_000 {
        s.step().unwrap();
        let load = s.wall_loads();
        assert_eq!(load.len(), 1);
        // The group receives exactly the opposite of the one contact's force.
        assert_eq!(load[0].1.force, -s.forces()[0]);
        impulse -= load[0].1.force * s.dt();
        if s.forces()[0].norm() > 0.0 {
            touched = true;
        } else if touched {
            break;
        }
    }
    assert!(touched, "the group never reached the sphere");
    let v = s.velocities()[0];
    assert!(
        (v.x / (2.0 * u) - 1.0).abs() < 1e-3,
        "leaves at {v:?}, closed form 2U = {}",
        2.0 * u
    );
    assert!(v.y.abs() < 1e-12 && v.z.abs() < 1e-12, "{v:?}");
    // The momentum it gained is the group's impulse on it (what the load reports): the sums
    // of the same per-step forces (measured 3e-16 apart; 1e-12).
    assert!(((m * v.x) / impulse.x - 1.0).abs() < 1e-12, "{impulse:?}");
}

#[test]
fn a_rigid_group_feels_no_force_however_heavy_its_load() {
    // A plate of rigid spheres carrying a free sphere 1000× denser under 100 g: the plate
    // moves on exactly as prescribed (a slow lift at W) while its load is the sphere's weight.
    let w = 0.01;
    let mut cfg = lsd_config(&[2.5e6, 2500.0], 1e5, 0.3, 0.3);
    cfg.gravity = Vec3::new(0.0, 0.0, -981.0);
    cfg.rigid.push(RigidGroup {
        phase: 2,
        motion: MotionChain {
            motions: vec![translate(Vec3::new(0.0, 0.0, w))],
        },
        torque_center: Vec3::zeros(),
    });
    let mut t = ParticleTable::default();
    let mut x0 = Vec::new();
    for i in -2..=2 {
        for j in -2..=2 {
            let p = [f64::from(i) * D, f64::from(j) * D, 0.0];
            x0.push(Vec3::from(p));
            t.push(100 + x0.len() as u64 - 1, 2, D, p);
        }
    }
    t.push(1, 1, D, [0.3 * D, 0.2 * D, 1.001 * D]);
    let mut s = Solver::new(&cfg, &t).unwrap();
    let weight = mass(2.5e6, D) * 981.0;
    // 0.2 s: the bounce (e = 0.3) has died out and the sphere rests on the plate.
    while s.time() < 0.2 {
        s.run_steps(100).unwrap();
    }
    let lift = Vec3::new(0.0, 0.0, w * s.time());
    for (k, (_, x, v, _)) in group(&s).into_iter().enumerate() {
        assert!((x - (x0[k] + lift)).norm() < 1e-15, "{x:?}");
        assert_eq!(v, Vec3::new(0.0, 0.0, w));
    }
    let load = s.wall_loads()[0].1;
    // Resting on a plate lifted at constant speed (no acceleration): the plate carries the
    // weight (measured 1.3e-14 apart once the bounce has died out; 1e-9).
    assert!(
        (load.force.z / -weight - 1.0).abs() < 1e-9,
        "{load:?} against the weight {weight} N"
    );
    // It rides up with the plate (measured 4e-13 apart; 1e-9).
    assert!(
        (s.velocities()[0].z / w - 1.0).abs() < 1e-9,
        "{:?}",
        s.velocities()[0]
    );
}

#[test]
fn the_group_load_is_minus_what_the_free_particles_receive() {
    // A turning paddle of rigid spheres sweeps a bed of free spheres (no gravity, friction on,
    // no walls): by Newton's third law the force on the paddle is minus the sum of the forces
    // on the free spheres (their pair forces cancel), and its torque about its axis minus the
    // sum of theirs about it ((x − c) × F plus their own spin torques). The load is summed
    // exactly; the free sums are plain f64 sums of ~100 terms, hence 1e-10 of the largest
    // term's scale (measured ≤ 2e-17 for the force, 1.5e-16 for the torque; a contact left
    // out would be ~1e-2 of it).
    let omega = 20.0;
    let c = Vec3::zeros();
    let mut cfg = lsd_config(&[2500.0, 7800.0], 1000.0, 0.6, 0.4);
    cfg.rigid.push(RigidGroup {
        phase: 2,
        motion: MotionChain {
            motions: vec![rotate_z(c, omega)],
        },
        torque_center: c,
    });
    let mut t = ParticleTable::default();
    rigid_row(&mut t, 8, Vec3::new(0.0, 0.0, 0.0), 0.8 * D, D);
    let mut id = 1;
    // A 5 × 4 bed in the paddle's way (it turns from +x towards +y).
    for i in 0..5 {
        for j in 0..4 {
            let (x, y) = (1.2 * D * f64::from(i + 1), 1.2 * D * f64::from(j + 1));
            t.push(id, 1, D, [x, y, 0.0]);
            id += 1;
        }
    }
    let mut s = Solver::new(&cfg, &t).unwrap();
    let (mut checked, mut work, mut turn) = (0, 0.0, 0.0);
    for _ in 0..60 {
        s.run_steps(50).unwrap();
        let load = s.wall_loads()[0].1;
        let (mut f, mut tq, mut scale) = (Vec3::zeros(), Vec3::zeros(), 0.0_f64);
        for i in 0..s.len() {
            let fi = s.forces()[i];
            f += fi;
            tq += (s.positions()[i] - c).cross(&fi);
            scale = scale.max(fi.norm());
        }
        if scale == 0.0 {
            continue;
        }
        checked += 1;
        work += load.power;
        turn += load.torque.z;
        for i in 0..s.len() {
            tq += s.torques()[i];
        }
        assert!(
            (load.force + f).norm() <= 1e-10 * scale,
            "{:?} vs {f:?}",
            load.force
        );
        // Each contact's force F at its point p gives the free sphere (x − c) × F + (p − x) × F
        // = (p − c) × F (no rolling resistance here): the paddle gets minus the sum.
        assert!(
            (load.torque + tq).norm() <= 1e-10 * scale * 10.0 * D,
            "{:?} vs {tq:?}",
            load.torque
        );
    }
    assert!(checked > 10, "the paddle touched nothing");
    // The paddle works on the bed (it drives it): over the samples its power is positive and
    // the torque the bed exerts on it opposes its turning.
    assert!(
        work > 0.0 && turn < 0.0,
        "power {work} W, torque {turn} N·m"
    );
}
