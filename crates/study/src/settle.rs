//! Benchmark (b): a polydisperse column settling in a box of planes.
//!
//! `side × side × layers` spheres, diameters uniform in [1.5, 2.5] mm (ratio 5/3), on a
//! cubic lattice of spacing 1.15 × 2.5 mm with a lateral jitter and small random lateral
//! velocities (stream `"study/settle"` of the grid's seed), fall under g = 9.81 m/s² into a
//! square box of planes (floor and four sides) and settle for `t_end`. μ = 0.5 with walls
//! and between spheres, e = 0.5. Measured at the end: the bed height H = 2 Σ V_i z_i / Σ V_i
//! (the height of a uniform bed with the same volume centroid), the packing fraction
//! φ = Σ V_i / (L² H), and the kinetic energy (to show the bed is at rest). The reference is
//! the t_c/200 velocity-Verlet run of the same contact law and damping (default skin and
//! rebuild); the headline error is max(|Δφ|/φ, |ΔH|/H).

use std::collections::HashMap;
use std::f64::consts::PI;
use std::time::Instant;

use polydem_core::{ParticleTable, Vec3, rng};
use polydem_solver::{IntegratorKind, PlaneWall, Solver, SolverError};
use rand::RngExt as _;

use crate::benchmark::SETTLE_THRESHOLD;
use crate::method::{Damping, Law, Method, Rebuild, SettleGrid};
use crate::output::{Metric, Point};
use crate::{Progress, StudyError};

/// Smallest diameter, m.
pub const D_MIN: f64 = 1.5e-3;
/// Largest diameter, m.
pub const D_MAX: f64 = 2.5e-3;
/// Friction coefficient.
pub const MU: f64 = 0.5;

/// What a settling run measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settled {
    /// Packing fraction.
    pub phi: f64,
    /// Bed height, m.
    pub height: f64,
    /// Final kinetic energy, J.
    pub kinetic: f64,
    /// Wall time, s.
    pub wall_s: f64,
    /// Particle-steps.
    pub particle_steps: f64,
    /// Guard tripped.
    pub tripped: bool,
}

/// The initial column.
pub fn column(g: &SettleGrid, seed: u64) -> (ParticleTable, f64) {
    let s = 1.15 * D_MAX;
    let l = s * g.side as f64;
    let mut r = rng::stream(seed, "study/settle");
    let mut p = ParticleTable::default();
    let jitter = 0.5 * (s - D_MAX);
    let mut id = 1;
    for k in 0..g.layers {
        for j in 0..g.side {
            for i in 0..g.side {
                let d = D_MIN + (D_MAX - D_MIN) * r.random::<f64>();
                let mut jit = || (2.0 * r.random::<f64>() - 1.0) * jitter;
                let pos = [
                    s * (i as f64 + 0.5) + jit(),
                    s * (j as f64 + 0.5) + jit(),
                    s * (k as f64 + 0.5),
                ];
                let vel = [
                    0.05 * (2.0 * r.random::<f64>() - 1.0),
                    0.05 * (2.0 * r.random::<f64>() - 1.0),
                    0.0,
                ];
                p.push_moving(id, 1, d, pos, vel);
                id += 1;
            }
        }
    }
    (p, l)
}

/// Run method `m` on the column.
///
/// # Errors
/// [`StudyError::Solver`] when the solver refuses the configuration.
pub fn settle(m: &Method, g: &SettleGrid, seed: u64) -> Result<Settled, StudyError> {
    let err = |source| StudyError::Solver {
        err: Box::new(source),
        benchmark: "settle",
        method: m.label(),
    };
    let (p, l) = column(g, seed);
    let mut cfg = crate::binary::solver_config(m, MU, (D_MIN * D_MAX).sqrt());
    cfg.gravity = Vec3::new(0.0, 0.0, -9.81);
    cfg.skin = Some(m.skin * D_MIN);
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
    let mut s = Solver::new(&cfg, &p).map_err(err)?;
    let clock = Instant::now();
    let n = s.len() as f64;
    let mut steps = 0u64;
    let mut tripped = false;
    while s.time() < g.t_end - 0.5 * s.dt() {
        match s.step() {
            Ok(()) => steps += 1,
            Err(SolverError::Unstable { .. }) => {
                tripped = true;
                break;
            }
            Err(e) => return Err(err(e)),
        }
        if let Rebuild::Every(k) = m.rebuild
            && steps.is_multiple_of(u64::from(k))
        {
            s.rebuild_neighbors();
        }
    }
    let wall_s = clock.elapsed().as_secs_f64();
    let (mut v, mut vz) = (0.0, 0.0);
    for (x, d) in s.positions().iter().zip(s.diameters()) {
        let vi = PI / 6.0 * d * d * d;
        v += vi;
        vz += vi * x.z;
    }
    let height = 2.0 * vz / v;
    Ok(Settled {
        phi: v / (l * l * height),
        height,
        kinetic: s.kinetic_energy(),
        wall_s,
        particle_steps: n * steps as f64,
        tripped,
    })
}

fn to_point(m: Method, r: &Settled, reference: &Settled) -> Point {
    let rel = |a: f64, b: f64| (a - b).abs() / b;
    let (pe, he) = (rel(r.phi, reference.phi), rel(r.height, reference.height));
    let metrics = vec![
        Metric {
            name: "packing_fraction",
            value: Some(r.phi),
            reference: Some(reference.phi),
        },
        Metric {
            name: "bed_height_m",
            value: Some(r.height),
            reference: Some(reference.height),
        },
        Metric {
            name: "kinetic_energy_j",
            value: Some(r.kinetic),
            reference: Some(reference.kinetic),
        },
        Metric {
            name: "packing_err",
            value: Some(pe),
            reference: None,
        },
        Metric {
            name: "height_err",
            value: Some(he),
            reference: None,
        },
    ];
    Point::new(
        "settle",
        m,
        D_MAX / D_MIN,
        metrics,
        Some(pe.max(he)),
        r.wall_s,
        r.particle_steps,
        r.tripped,
        SETTLE_THRESHOLD,
    )
}

/// The reference factor.
pub const REFERENCE_FACTOR: f64 = 200.0;

/// Every point of benchmark (b): the grid's families × dt factors, the neighbour-list
/// variants, and the references themselves (t_c/200 Verlet, error 0 by definition).
///
/// # Errors
/// As [`settle`].
pub fn run(
    grid: &crate::Grid,
    progress: &mut dyn FnMut(&Progress<'_>),
) -> Result<Vec<Point>, StudyError> {
    let g = &grid.settle;
    let mut methods: Vec<Method> = Vec::new();
    for f in &g.families {
        for &dt in &g.dt_factors {
            methods.push(Method::new(*f, dt));
        }
        // The reference factor for both integrators.
        methods.push(Method::new(*f, REFERENCE_FACTOR));
    }
    for &(skin, rebuild) in &g.variants {
        for integrator in [
            IntegratorKind::SymplecticEuler,
            IntegratorKind::VelocityVerlet,
        ] {
            let mut m = Method::new(
                crate::method::Family {
                    law: Law::Lsd,
                    damping: Damping::PairMass,
                    integrator,
                },
                g.variant_dt,
            );
            m.skin = skin;
            m.rebuild = rebuild;
            methods.push(m);
        }
    }
    let mut refs: HashMap<(Law, Damping), Settled> = HashMap::new();
    let total = methods.len();
    let mut out = Vec::with_capacity(total);
    for m in methods {
        let key = (m.law, m.damping);
        if let std::collections::hash_map::Entry::Vacant(v) = refs.entry(key) {
            let mut rm = m;
            rm.integrator = IntegratorKind::VelocityVerlet;
            rm.dt_factor = REFERENCE_FACTOR;
            rm.skin = crate::method::DEFAULT_SKIN;
            rm.rebuild = Rebuild::Displacement;
            v.insert(settle(&rm, g, grid.seed)?);
        }
        let reference = refs[&key];
        let is_ref = m.integrator == IntegratorKind::VelocityVerlet
            && m.dt_factor == REFERENCE_FACTOR
            && m.skin == crate::method::DEFAULT_SKIN
            && m.rebuild == Rebuild::Displacement;
        let r = if is_ref {
            reference
        } else {
            settle(&m, g, grid.seed)?
        };
        let p = to_point(m, &r, &reference);
        progress(&Progress {
            benchmark: "settle",
            index: out.len() + 1,
            total,
            point: &p,
        });
        out.push(p);
    }
    Ok(out)
}
