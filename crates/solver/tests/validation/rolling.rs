//! Rolling resistance: a sphere rolling on a plane decelerates at a = −5/7·μ_r·g.
//!
//! Rolling without slip with a resisting torque μ_r R m g (wall contact: R* = R,
//! |F_n| = m g): m a = −F_f and (2/5) m R² a/R = F_f R − μ_r R m g, so a = −(5/7) μ_r g
//! (Ai et al. 2011, Powder Technol. 206:269, model A; the EPSD model C gives the same once
//! its spring is saturated, which takes a few collision times).

use polydem_core::{ParticleTable, Vec3};
use polydem_solver::contact::RollingModel;
use polydem_solver::{PlaneWall, Solver};

use super::common::*;

#[test]
fn rolling_sphere_decelerates_at_five_sevenths_mu_r_g() {
    let g = 9.81;
    let mu_r = 0.05;
    for (model, law) in [
        ("constant", RollingModel::ConstantTorque),
        ("epsd", RollingModel::Epsd),
    ] {
        let mut cfg = lsd_config(&[2500.0], 1000.0, 0.3, 0.5);
        cfg.contact.spec.rolling = law;
        cfg.contact.pair_default.rolling_friction = mu_r;
        cfg.contact.wall_default.rolling_friction = mu_r;
        cfg.gravity = Vec3::new(0.0, 0.0, -g);
        cfg.planes.push(PlaneWall {
            point: Vec3::zeros(),
            normal: Vec3::new(0.0, 0.0, 1.0),
        });
        let d = 2e-3;
        let m = mass(2500.0, d);
        // Start resting on the plane (static overlap m g / kn) and rolling: v = ω R.
        let z0 = 0.5 * d - m * g / 1000.0;
        let mut p = ParticleTable::default();
        p.push_moving(1, 1, d, [0.0, 0.0, z0], [0.1, 0.0, 0.0]);
        let mut s = Solver::new(&cfg, &p).unwrap();
        s.set_angular_velocity(0, Vec3::new(0.0, 0.1 / (0.5 * d), 0.0));
        assert!(s.model_summary().rotation);
        // Let transients (the EPSD spring) settle for 5 ms, then fit the slope over 10 ms.
        let mut samples = Vec::new();
        while s.time() < 0.015 {
            s.step().unwrap();
            if s.time() > 0.005 {
                samples.push((s.time(), s.velocities()[0].x));
            }
        }
        let nf = samples.len() as f64;
        let (mt, mv) = samples
            .iter()
            .fold((0.0, 0.0), |a, (t, v)| (a.0 + t / nf, a.1 + v / nf));
        let (sxy, sxx) = samples.iter().fold((0.0, 0.0), |a, (t, v)| {
            (a.0 + (t - mt) * (v - mv), a.1 + (t - mt) * (t - mt))
        });
        let slope = sxy / sxx;
        let expect = -5.0 / 7.0 * mu_r * g;
        eprintln!(
            "rolling {model}: a = {slope:.5} m/s², -5/7 μ_r g = {expect:.5}: a/closed - 1 = {:+.2e}",
            slope / expect - 1.0
        );
        // 2 %: the torque arm is R − δ (δ/R = 5e-3 here) and the contact's normal force
        // oscillates slightly around m g after the start.
        assert!(
            (slope - expect).abs() < 0.02 * expect.abs(),
            "{model}: a = {slope} vs {expect}"
        );
    }
}
