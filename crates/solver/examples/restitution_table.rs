//! Prints the restitution error of binary head-on LSD collisions against dt/t_c, for both
//! integrators (the numbers behind the tolerances in tests/validation/lsd.rs).
//!
//! `cargo run --release -p polydem-solver --example restitution_table`

use polydem_core::ParticleTable;
use polydem_solver::{
    ContactConfig, IntegratorKind, PhaseMaterial, Solver, SolverConfig, TimeStepRule,
};

fn main() {
    for integ in [
        IntegratorKind::SymplecticEuler,
        IntegratorKind::VelocityVerlet,
    ] {
        for factor in [50.0, 100.0] {
            for ratio in [1.0, 3.0, 10.0] {
                let mut line = format!("{:>16} t_c/{factor:<4} ratio {ratio:>3}:", integ.name());
                for e in [0.1, 0.3, 0.5, 0.7, 0.9] {
                    let mut cfg = SolverConfig::new(
                        vec![PhaseMaterial::new(2500.0)],
                        ContactConfig::lsd(1000.0, e, 0.0),
                    );
                    cfg.integrator = integ;
                    cfg.time_step = TimeStepRule::Auto { factor };
                    let (d1, d2) = (2e-3, 2e-3 * ratio);
                    let mut p = ParticleTable::default();
                    p.push_moving(1, 1, d1, [-(0.5 * d1 + 5e-5), 0.0, 0.0], [0.5, 0.0, 0.0]);
                    p.push_moving(2, 1, d2, [0.5 * d2 + 5e-5, 0.0, 0.0], [-0.5, 0.0, 0.0]);
                    let mut s = Solver::new(&cfg, &p).expect("solver");
                    let mut touched = false;
                    for _ in 0..1_000_000 {
                        s.step().expect("step");
                        let gap = (s.positions()[1] - s.positions()[0]).norm() - 0.5 * (d1 + d2);
                        if gap < 0.0 {
                            touched = true;
                        } else if touched {
                            break;
                        }
                    }
                    // The dashpot may act for part of the next kick window; step clear of it.
                    for _ in 0..3 {
                        s.step().expect("step");
                    }
                    let e_out = (s.velocities()[1].x - s.velocities()[0].x) / 1.0;
                    line += &format!(" {:+.3}%", 100.0 * (e_out - e) / e);
                }
                println!("{line}");
            }
        }
    }
}
