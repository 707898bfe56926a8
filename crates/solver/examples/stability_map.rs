//! Stability map: for each integrator, raise dt/t_c and report where the guard trips, in
//! binary collisions (e = 0.1, 0.5, 0.9; e_out shown) and in a dense pack poured into a box.
//!
//! `cargo run --release -p polydem-solver --example stability_map`

use polydem_core::{ParticleTable, Vec3};
use polydem_solver::{
    ContactConfig, IntegratorKind, PhaseMaterial, PlaneWall, Solver, SolverConfig, TimeStepRule,
};

fn binary(integ: IntegratorKind, ratio: f64, e: f64) -> Result<f64, String> {
    let mut cfg = SolverConfig::new(
        vec![PhaseMaterial::new(2500.0)],
        ContactConfig::lsd(1000.0, e, 0.0),
    );
    cfg.integrator = integ;
    let d = 2e-3;
    let mut p = ParticleTable::default();
    p.push_moving(1, 1, d, [-(d / 2.0 + 1e-5), 0.0, 0.0], [0.5, 0.0, 0.0]);
    p.push_moving(2, 1, d, [d / 2.0 + 1e-5, 0.0, 0.0], [-0.5, 0.0, 0.0]);
    let probe = Solver::new(&cfg, &p).map_err(|e| e.to_string())?;
    cfg.time_step = TimeStepRule::Fixed {
        dt: ratio * probe.collision_time(),
        force: true,
    };
    let mut s = Solver::new(&cfg, &p).map_err(|e| e.to_string())?;
    for _ in 0..(4.0 / ratio) as usize + 20 {
        s.step().map_err(|e| e.to_string())?;
    }
    Ok(s.velocities()[1].x - s.velocities()[0].x)
}

fn pack(integ: IntegratorKind, ratio: f64) -> Result<(), String> {
    let mut cfg = SolverConfig::new(
        vec![PhaseMaterial::new(2500.0)],
        ContactConfig::lsd(1000.0, 0.5, 0.5),
    );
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
                p.push(
                    id,
                    1,
                    d,
                    [
                        1.2e-3 + 2.4e-3 * f64::from(i),
                        1.2e-3 + 2.4e-3 * f64::from(j),
                        1.2e-3 + 2.3e-3 * f64::from(k),
                    ],
                );
                id += 1;
            }
        }
    }
    let probe = Solver::new(&cfg, &p).map_err(|e| e.to_string())?;
    let t_c = probe.collision_time();
    cfg.time_step = TimeStepRule::Fixed {
        dt: ratio * t_c,
        force: true,
    };
    let mut s = Solver::new(&cfg, &p).map_err(|e| e.to_string())?;
    // 0.15 s of settling, whatever the step.
    let steps = (0.15 / (ratio * t_c)) as usize;
    for _ in 0..steps {
        s.step().map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn main() {
    for integ in [
        IntegratorKind::SymplecticEuler,
        IntegratorKind::VelocityVerlet,
    ] {
        println!("{}", integ.name());
        let mut r = 0.02;
        while r < 1.0 {
            let mut line = format!("  dt/t_c {r:.3}:");
            for e in [0.1, 0.5, 0.9] {
                match binary(integ, r, e) {
                    Ok(v) => line += &format!(" e {e}→{v:.4}"),
                    Err(_) => line += &format!(" e {e}→TRIP"),
                }
            }
            match pack(integ, r) {
                Ok(()) => line += " pack ok",
                Err(e) => line += &format!(" pack TRIP ({})", &e[..e.len().min(90)]),
            }
            println!("{line}");
            r *= 1.15;
        }
    }
}
