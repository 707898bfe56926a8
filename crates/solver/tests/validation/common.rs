//! Helpers shared by the validation tests.

use polydem_core::{ParticleTable, Vec3};
use polydem_solver::{ContactConfig, PhaseMaterial, Solver, SolverConfig};

/// A config with one phase per density given, LSD contact.
pub fn lsd_config(densities: &[f64], kn: f64, e: f64, mu: f64) -> SolverConfig {
    SolverConfig::new(
        densities.iter().map(|&r| PhaseMaterial::new(r)).collect(),
        ContactConfig::lsd(kn, e, mu),
    )
}

/// Two spheres on the x axis approaching head-on; returns the solver.
pub fn head_on(
    cfg: &SolverConfig,
    d1: f64,
    d2: f64,
    v1: f64,
    v2: f64,
    phases: (u32, u32),
) -> Solver {
    let mut p = ParticleTable::default();
    let gap = 0.05 * d1.min(d2);
    p.push_moving(
        1,
        phases.0,
        d1,
        [-(0.5 * d1 + 0.5 * gap), 0.0, 0.0],
        [v1, 0.0, 0.0],
    );
    p.push_moving(
        2,
        phases.1,
        d2,
        [0.5 * d2 + 0.5 * gap, 0.0, 0.0],
        [v2, 0.0, 0.0],
    );
    Solver::new(cfg, &p).unwrap()
}

/// Result of one binary collision.
#[derive(Debug, Clone, Copy)]
pub struct Collision {
    /// Normal restitution from the velocities.
    pub e: f64,
    /// Contact duration, with the start and end interpolated linearly in the gap.
    pub duration: f64,
    /// Largest overlap seen, m.
    #[allow(dead_code)]
    pub max_overlap: f64,
}

/// Step until the two particles (indices 0 and 1) have touched and separated.
pub fn collide(s: &mut Solver, max_steps: usize) -> Result<Collision, polydem_solver::SolverError> {
    let gap = |s: &Solver| {
        let d = s.diameters();
        (s.positions()[1] - s.positions()[0]).norm() - 0.5 * (d[0] + d[1])
    };
    let v_rel0 = rel_normal_speed(s);
    let (mut t_start, mut t_end) = (None, None);
    let mut max_overlap: f64 = 0.0;
    let mut g_prev = gap(s);
    let mut t_prev = s.time();
    for _ in 0..max_steps {
        s.step()?;
        let g = gap(s);
        let t = s.time();
        max_overlap = max_overlap.max(-g);
        if t_start.is_none() && g < 0.0 {
            t_start = Some(t_prev + (t - t_prev) * g_prev / (g_prev - g));
        }
        if t_start.is_some() && g_prev < 0.0 && g >= 0.0 {
            t_end = Some(t_prev + (t - t_prev) * (-g_prev) / (g - g_prev));
            break;
        }
        g_prev = g;
        t_prev = t;
    }
    // The linear dashpot may act for part of the next kick window; step clear of it.
    for _ in 0..3 {
        s.step()?;
    }
    let v_rel1 = rel_normal_speed(s);
    Ok(Collision {
        e: -v_rel1 / v_rel0,
        duration: t_end.unwrap_or(f64::NAN) - t_start.unwrap_or(f64::NAN),
        max_overlap,
    })
}

/// Approach speed of particle 0 towards 1 along their line of centres (> 0 closing).
pub fn rel_normal_speed(s: &Solver) -> f64 {
    let n: Vec3 = (s.positions()[1] - s.positions()[0]).normalize();
    (s.velocities()[0] - s.velocities()[1]).dot(&n)
}

/// Sphere mass.
pub fn mass(rho: f64, d: f64) -> f64 {
    rho * std::f64::consts::PI / 6.0 * d * d * d
}
