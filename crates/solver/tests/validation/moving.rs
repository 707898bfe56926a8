//! Moving walls against closed forms: a belt (surface velocity), a turntable (a rotating
//! plane), a plate carrying a sphere, a wiggling wall's period, and a fast plate that must not
//! pass through a small sphere.

use polydem_core::{MeshData, ParticleTable, Vec3};
use polydem_solver::motion::{Motion, MotionChain, Signal, SurfaceVelocity};
use polydem_solver::{MeshWallConfig, PlaneWall, Solver, SolverConfig, WallMotion, WallRef};

use super::common::*;

const G: f64 = 9.81;
const D: f64 = 2e-3;

fn floor(cfg: &mut SolverConfig) {
    cfg.planes.push(PlaneWall {
        point: Vec3::zeros(),
        normal: Vec3::new(0.0, 0.0, 1.0),
    });
}

fn zero3() -> [Signal; 3] {
    [Signal::from(0.0), Signal::from(0.0), Signal::from(0.0)]
}

fn one(p: [f64; 3], v: [f64; 3]) -> ParticleTable {
    let mut t = ParticleTable::default();
    t.push_moving(1, 1, D, p, v);
    t
}

/// The slip of a sphere resting on a floor against a surface moving at `u` (x): the contact
/// point's velocity v − R ω_y minus the surface's.
fn slip(s: &Solver, u: f64) -> f64 {
    s.velocities()[0].x - 0.5 * D * s.angular_velocities()[0].y - u
}

#[test]
fn a_sphere_dropped_on_a_belt_slides_then_rolls_at_two_sevenths_of_its_speed() {
    // Coulomb friction μ m g accelerates the centre and spins the sphere (torque μ m g R on
    // I = 2/5 m R²) until the contact point moves with the belt: v = 2V/7 at t* = 2V/(7 μ g)
    // (rigid-body closed form). The linear spring–dashpot's tangential compliance adds a
    // micro-slip oscillation of period ~ t_c: 1 % on the rolling speed and 4 % on t* (the
    // landing takes a few t_c, ~1 ms against t* ≈ 9.7 ms) are its size.
    let (v_belt, mu) = (0.1, 0.3);
    let mut cfg = lsd_config(&[2500.0], 1000.0, 0.5, mu);
    cfg.gravity = Vec3::new(0.0, 0.0, -G);
    floor(&mut cfg);
    let mut velocity = zero3();
    velocity[0] = Signal::from(v_belt);
    cfg.wall_motion.push(WallMotion {
        wall: WallRef::Plane(0),
        motion: MotionChain::default(),
        surface: Some(SurfaceVelocity {
            velocity,
            omega: zero3(),
            center: zero3(),
        }),
        torque_center: Vec3::zeros(),
    });
    let mut s = Solver::new(&cfg, &one([0.0, 0.0, 0.5 * D], [0.0; 3])).unwrap();
    let t_star = 2.0 * v_belt / (7.0 * mu * G);
    let mut t_roll = None;
    while s.time() < 3.0 * t_star {
        s.step().unwrap();
        if t_roll.is_none() && slip(&s, v_belt).abs() < 0.01 * v_belt {
            t_roll = Some(s.time());
        }
    }
    let t_roll = t_roll.expect("the sphere never rolls");
    assert!(
        (t_roll / t_star - 1.0).abs() < 0.04,
        "rolls from {t_roll} s, closed form {t_star} s"
    );
    let v = s.velocities()[0].x;
    assert!(
        (v / (2.0 * v_belt / 7.0) - 1.0).abs() < 0.01,
        "rolls at {v} m/s, closed form {} m/s",
        2.0 * v_belt / 7.0
    );
    // The belt carries the sphere's weight (its load, summed from the contacts; 1 %: the
    // landing's bounce has died out by then, e = 0.5).
    let loads = s.wall_loads();
    assert_eq!(loads.len(), 1);
    let w = 2500.0 * std::f64::consts::PI / 6.0 * D.powi(3) * G;
    assert!(
        (loads[0].1.force.z / -w - 1.0).abs() < 0.01,
        "{:?} against the weight {w} N",
        loads[0].1
    );
}

#[test]
fn a_sphere_rolling_on_a_turntable_circles_at_two_sevenths_of_its_rate() {
    // A sphere rolling without slip on a table turning at Ω: m v̇ = F, I ω̇ = R ẑ × F and the
    // rolling constraint give v̇ = (2/7) Ω ẑ × v: its velocity turns at 2Ω/7 whatever its
    // start (rigid-body closed form; the table turns about its own normal, so only its
    // velocity field ω × x moves). Started at rest in the lab it slides first, then rolls; the
    // velocity's turning rate is measured over the rolling stretch. 1 %: the tangential
    // spring's micro-slip, as on the belt.
    let (omega, mu) = (20.0, 0.5);
    let mut cfg = lsd_config(&[2500.0], 1000.0, 0.5, mu);
    cfg.gravity = Vec3::new(0.0, 0.0, -G);
    floor(&mut cfg);
    cfg.wall_motion.push(WallMotion {
        wall: WallRef::Plane(0),
        motion: MotionChain {
            motions: vec![Motion::Rotate {
                center: Vec3::zeros(),
                axis: Vec3::z(),
                omega: Signal::from(omega),
            }],
        },
        surface: None,
        torque_center: Vec3::zeros(),
    });
    let mut s = Solver::new(&cfg, &one([0.01, 0.0, 0.5 * D], [0.0; 3])).unwrap();
    let rolling = |s: &Solver| {
        let x = s.positions()[0];
        let v = s.velocities()[0];
        let w = s.angular_velocities()[0];
        // Contact point velocity against the table's there.
        let c = Vec3::new(x.x, x.y, 0.0);
        let vc = v + w.cross(&Vec3::new(0.0, 0.0, -0.5 * D));
        let vt = Vec3::z().cross(&c) * omega;
        (vc - vt).norm()
    };
    // Slide until rolling (the contact point moving with the table).
    while rolling(&s) > 1e-3 * omega * 0.01 {
        s.step().unwrap();
        assert!(s.time() < 0.1, "never rolls: slip {}", rolling(&s));
    }
    let t0 = s.time();
    let v0 = s.velocities()[0];
    let mut angle = 0.0;
    let mut prev = v0;
    while s.time() < t0 + 0.4 {
        s.step().unwrap();
        let v = s.velocities()[0];
        angle += (prev.x * v.y - prev.y * v.x).atan2(prev.x * v.x + prev.y * v.y);
        prev = v;
    }
    let rate = angle / (s.time() - t0);
    assert!(
        (rate / (2.0 * omega / 7.0) - 1.0).abs() < 0.01,
        "velocity turns at {rate} rad/s, closed form {}",
        2.0 * omega / 7.0
    );
    // It stays on the table, rolling: the speed is conserved (no work by a rolling
    // constraint on a table turning steadily, to the spring's micro-slip).
    assert!(
        (prev.norm() / v0.norm() - 1.0).abs() < 0.01,
        "{v0:?} → {prev:?}"
    );
}

#[test]
fn a_sphere_on_a_translating_plate_stays_at_rest_relative_to_it() {
    // Galilean invariance: a plate moving at constant U carrying a sphere at U is a plate at
    // rest with a sphere at rest, which stays (to rounding: 1e-12 m/s over 0.1 s).
    let u = [0.3, -0.2, 0.0];
    let mut cfg = lsd_config(&[2500.0], 1000.0, 0.5, 0.5);
    cfg.gravity = Vec3::new(0.0, 0.0, -G);
    floor(&mut cfg);
    cfg.wall_motion.push(WallMotion {
        wall: WallRef::Plane(0),
        motion: MotionChain {
            motions: vec![Motion::Translate {
                velocity: u.map(Signal::from),
            }],
        },
        surface: None,
        torque_center: Vec3::zeros(),
    });
    let z0 = 0.5 * D - 2500.0 * std::f64::consts::PI / 6.0 * D.powi(3) * G / 1000.0;
    let mut s = Solver::new(&cfg, &one([0.0, 0.0, z0], u)).unwrap();
    while s.time() < 0.1 {
        s.step().unwrap();
    }
    let v = s.velocities()[0];
    let x = s.positions()[0];
    let t = s.time();
    assert!((v - Vec3::from(u)).norm() < 1e-9, "{v:?}");
    assert!(
        (x.x - u[0] * t).abs() < 1e-9 && (x.y - u[1] * t).abs() < 1e-9,
        "{x:?} at t = {t}"
    );
    assert!(s.angular_velocities()[0].norm() < 1e-6);
}

/// Two triangles: the square [−L, L]² in the plane x = x0 (a baffle, both sides solid).
fn plate(x0: f64, l: f64) -> MeshData {
    MeshData {
        vertices: vec![[x0, -l, -l], [x0, l, -l], [x0, l, l], [x0, -l, l]],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    }
}

#[test]
fn a_fast_plate_pushes_a_small_sphere_and_never_passes_through_it() {
    // A two-sided plate at 5 m/s sweeps a 0.5 mm sphere at rest (no gravity): ~ 50 µm a step
    // against a 0.25 mm radius, far more than the skin between rebuilds. The wall candidates
    // must follow it (found again whenever it may have moved beyond the skin), so the sphere
    // ends ahead of the plate, at least as fast as it (an elastic push gives ~ 2 × 5 m/s).
    let d = 5e-4;
    let mut cfg = lsd_config(&[2500.0], 1000.0, 0.9, 0.0);
    cfg.meshes.push(MeshWallConfig {
        mesh: plate(-0.01, 0.005),
        one_sided: false,
    });
    let speed = 5.0;
    cfg.wall_motion.push(WallMotion {
        wall: WallRef::Mesh(0),
        motion: MotionChain {
            motions: vec![Motion::Translate {
                velocity: [speed, 0.0, 0.0].map(Signal::from),
            }],
        },
        surface: None,
        torque_center: Vec3::zeros(),
    });
    let mut t = ParticleTable::default();
    t.push(1, 1, d, [0.0, 0.0, 0.0]);
    let mut s = Solver::new(&cfg, &t).unwrap();
    while s.time() < 0.004 {
        s.step().unwrap();
    }
    let plate_x = -0.01 + speed * s.time();
    let x = s.positions()[0].x;
    assert!(plate_x > 0.0, "the plate has passed the start");
    assert!(
        x > plate_x,
        "the sphere ({x}) is behind the plate ({plate_x})"
    );
    assert!(s.velocities()[0].x >= speed, "{:?}", s.velocities()[0]);
    assert!((s.wall_pose(0).translation.x - speed * s.time()).abs() < 1e-15);
}

#[test]
fn a_wiggling_wall_returns_to_its_start_every_period() {
    let mut cfg = lsd_config(&[2500.0], 1000.0, 0.5, 0.0);
    cfg.meshes.push(MeshWallConfig {
        mesh: plate(0.0, 0.01),
        one_sided: false,
    });
    let period = 0.01;
    cfg.wall_motion.push(WallMotion {
        wall: WallRef::Mesh(0),
        motion: MotionChain {
            motions: vec![Motion::Wiggle {
                amplitude: Vec3::new(2e-3, 0.0, 0.0),
                period,
                phase: 0.0,
            }],
        },
        surface: None,
        torque_center: Vec3::zeros(),
    });
    let mut t = ParticleTable::default();
    t.push(1, 1, D, [0.05, 0.0, 0.0]);
    let mut s = Solver::new(&cfg, &t).unwrap();
    let mut peak: f64 = 0.0;
    let mut at_period = Vec::new();
    let mut k = 1;
    while s.time() < 3.0 * period {
        s.step().unwrap();
        let x = s.wall_pose(0).translation.x;
        peak = peak.max(x.abs());
        if s.time() >= k as f64 * period - 0.5 * s.dt() {
            at_period.push((s.time(), x));
            k += 1;
        }
    }
    // The pose is a closed form of time: at t = kT (to the step's rounding of t) it is at
    // its start; the swing reaches the amplitude.
    for (t, x) in &at_period {
        let exact = 2e-3 * (std::f64::consts::TAU * t / period).sin();
        assert!((x - exact).abs() < 1e-15, "{t}: {x} vs {exact}");
        assert!(
            x.abs() < 2e-3 * std::f64::consts::TAU * s.dt() / period,
            "{t}: {x}"
        );
    }
    assert!((peak / 2e-3 - 1.0).abs() < 1e-3, "{peak}");
}
