//! Benchmark (c): the MFiX hopper tutorial (data/scenes/hopper_mass_inflow.toml, run with
//! polydem-scene) cut to 0.1 s.
//!
//! The tutorial's phase-1 bed (HEXA lattice, normal 2 ± 0.2 mm on [1, 3] mm; scaled to
//! `bed_fraction` of its 3 981 particles through the solids fraction) falls into the cone
//! while phase 2 (log-normal 4.1 mm) rains in from the top inlet. Each method replaces the
//! scene's `[run]` integrator and time step and its `[contact]` damping: `pair_mass` is
//! `damping = "restitution"` with `dt_factor`, `mfix_nominal` is the tutorial's own
//! `damping = "mfix"` with dt = (t_c of two D_P0 = 2 mm phase-1 particles = 2.328e-4 s) /
//! factor, forced (the tutorial's DTSOLID at factor 50). Skin: `skin` × 1 mm (phase 1's
//! minimum).
//!
//! Measured at 0.1 s: the particle count (bed + injected), the number of particles in the
//! cone and tube (y < 0.035 m, below the cylinder–cone fold), and their diameter histogram
//! (20 bins on [1, 8] mm). Reference: the finest dt factor of the same damping with velocity
//! Verlet. Errors: `count_err` = |Δn|/n of the cone count, `hist_tv` = total-variation
//! distance ½ Σ |p_i − q_i| of the normalised histograms; headline = max of the two.

use std::collections::HashMap;
use std::time::Instant;

use polydem_scene::Scene;
use polydem_scene::schema::{DampingKw, IntegratorKw};
use polydem_solver::IntegratorKind;

use crate::benchmark::HOPPER_THRESHOLD;
use crate::method::{Damping, Method, Rebuild};
use crate::output::{Metric, Point};
use crate::{Progress, StudyError};

/// t_c of two D_P0 = 2 mm phase-1 particles of the tutorial (mfix-semantics.md §6.3).
pub const TC_NOMINAL: f64 = 2.328e-4;
/// Top of the counted slice, m: the outlet tube (y < 0), which fills as the bed
/// compacts. (The whole cone, y < 0.035, holds the entire scaled bed from the start, so its
/// count cannot tell methods apart at 0.1 s.)
pub const CONE_TOP: f64 = 0.0;
/// Histogram range and bins.
pub const HIST: (f64, f64, usize) = (1e-3, 8e-3, 20);

/// What one run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct HopperRun {
    /// All particles at the end.
    pub particles: usize,
    /// Particles below the fold.
    pub cone: usize,
    /// Their diameter histogram.
    pub hist: Vec<f64>,
    /// Leaks at the last frame.
    pub leaks: usize,
    /// Wall time, s.
    pub wall_s: f64,
    /// Particle-steps.
    pub particle_steps: f64,
    /// Guard tripped.
    pub tripped: bool,
}

fn herr(e: impl std::fmt::Display) -> StudyError {
    StudyError::Hopper(e.to_string())
}

/// Run method `m` on the hopper.
///
/// # Errors
/// [`StudyError::Hopper`] when the scene cannot be read or built; a guard trip is a result.
pub fn hopper(m: &Method, g: &crate::method::HopperGrid) -> Result<HopperRun, StudyError> {
    let base = Scene::load(&g.scene).map_err(herr)?;
    let mut f = base.file().clone();
    f.run.end_time = g.t_end;
    f.run.threads = 1;
    f.run.integrator = match m.integrator {
        IntegratorKind::SymplecticEuler => IntegratorKw::SymplecticEuler,
        IntegratorKind::VelocityVerlet => IntegratorKw::VelocityVerlet,
    };
    f.run.skin = Some(m.skin * 1e-3);
    match m.damping {
        Damping::PairMass => {
            f.contact.damping = DampingKw::Restitution;
            f.run.dt = None;
            f.run.dt_factor = Some(m.dt_factor);
            f.run.force_dt = false;
        }
        Damping::MfixNominal => {
            f.contact.damping = DampingKw::Mfix;
            f.run.dt = Some(TC_NOMINAL / m.dt_factor);
            f.run.dt_factor = None;
            f.run.force_dt = true;
        }
    }
    for i in &mut f.inits {
        if let Some(sf) = i.solids_fraction.as_mut() {
            *sf *= g.bed_fraction;
        }
    }
    let dir = g
        .scene
        .parent()
        .map(|p| p.to_path_buf())
        .unwrap_or_default();
    let scene = Scene::validate(f, dir, base.name().to_string()).map_err(herr)?;
    let clock = Instant::now();
    let mut run = scene.build(None).map_err(herr)?;
    let mut tripped = false;
    let mut steps_ps = 0.0;
    let mut last = (0u64, run.solver().len());
    let mut tick = |p: &polydem_scene::Progress| {
        steps_ps += (p.steps - last.0) as f64 * last.1 as f64;
        last = (p.steps, p.particles);
        true
    };
    match run.run_to(g.t_end, &mut (), &mut tick) {
        Ok(_) => {}
        Err(polydem_scene::SceneError::Solver(polydem_solver::SolverError::Unstable {
            ..
        })) => tripped = true,
        Err(e) => return Err(herr(e)),
    }
    let wall_s = clock.elapsed().as_secs_f64();
    let s = run.solver();
    let (lo, hi, n) = HIST;
    let mut hist = vec![0.0; n];
    let mut cone = 0;
    for (x, d) in s.positions().iter().zip(s.diameters()) {
        if x.y < CONE_TOP {
            cone += 1;
            let k = (((d - lo) / (hi - lo)) * n as f64)
                .floor()
                .clamp(0.0, n as f64 - 1.0);
            hist[k as usize] += 1.0;
        }
    }
    Ok(HopperRun {
        particles: s.len(),
        cone,
        hist,
        leaks: run.last_leaks(),
        wall_s,
        particle_steps: steps_ps,
        tripped,
    })
}

fn to_point(m: Method, r: &HopperRun, reference: &HopperRun) -> Point {
    let norm = |h: &[f64]| {
        let s: f64 = h.iter().sum();
        h.iter()
            .map(|x| if s > 0.0 { x / s } else { 0.0 })
            .collect::<Vec<f64>>()
    };
    let (p, q) = (norm(&r.hist), norm(&reference.hist));
    let tv = 0.5 * p.iter().zip(&q).map(|(a, b)| (a - b).abs()).sum::<f64>();
    let count_err =
        (r.cone as f64 - reference.cone as f64).abs() / (reference.cone as f64).max(1.0);
    let metrics = vec![
        Metric {
            name: "particles",
            value: Some(r.particles as f64),
            reference: Some(reference.particles as f64),
        },
        Metric {
            name: "cone_count",
            value: Some(r.cone as f64),
            reference: Some(reference.cone as f64),
        },
        Metric {
            name: "leaks",
            value: Some(r.leaks as f64),
            reference: Some(0.0),
        },
        Metric {
            name: "count_err",
            value: Some(count_err),
            reference: None,
        },
        Metric {
            name: "hist_tv",
            value: Some(tv),
            reference: None,
        },
    ];
    Point::new(
        "hopper",
        m,
        3.0,
        metrics,
        Some(count_err.max(tv)),
        r.wall_s,
        r.particle_steps,
        r.tripped,
        HOPPER_THRESHOLD,
    )
}

/// Every point of benchmark (c).
///
/// # Errors
/// As [`hopper`].
pub fn run(
    grid: &crate::Grid,
    progress: &mut dyn FnMut(&Progress<'_>),
) -> Result<Vec<Point>, StudyError> {
    let Some(g) = &grid.hopper else {
        return Ok(Vec::new());
    };
    let finest = g.dt_factors.iter().copied().fold(0.0, f64::max);
    let mut methods = Vec::new();
    for f in &g.families {
        for &dt in &g.dt_factors {
            methods.push(Method::new(*f, dt));
        }
    }
    let total = methods.len();
    let mut refs: HashMap<Damping, HopperRun> = HashMap::new();
    let mut out = Vec::with_capacity(total);
    for m in methods {
        if let std::collections::hash_map::Entry::Vacant(v) = refs.entry(m.damping) {
            let mut rm = m;
            rm.integrator = IntegratorKind::VelocityVerlet;
            rm.dt_factor = finest;
            rm.rebuild = Rebuild::Displacement;
            v.insert(hopper(&rm, g)?);
        }
        let reference = refs[&m.damping].clone();
        let r = if m.integrator == IntegratorKind::VelocityVerlet && m.dt_factor == finest {
            reference.clone()
        } else {
            hopper(&m, g)?
        };
        let p = to_point(m, &r, &reference);
        progress(&Progress {
            benchmark: "hopper",
            index: out.len() + 1,
            total,
            point: &p,
        });
        out.push(p);
    }
    Ok(out)
}
