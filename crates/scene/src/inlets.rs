//! The scene's inlets: each `[[inlet]]` as the solver's [`Inlet`], with its random source
//! ([`InletRng`]: its PSD on one named stream, placements on another).

use polydem_core::Vec3;
use polydem_core::rng::{self, StreamRng};
use polydem_psd::{Psd, Sampler};
use polydem_solver::{Inlet, InletConfig, InletRandom, InletRate, InletShape, SolverError};
use rand_core::Rng as _;

use crate::scene::Scene;
use crate::schema::{InletSpec, ShapeKw};
use crate::{SceneError, invalid};

/// The random source of one inlet: its PSD on one named stream, placements on another.
#[derive(Debug, Clone)]
pub struct InletRng {
    sampler: Sampler,
    pub(crate) psd: StreamRng,
    pub(crate) place: StreamRng,
}

impl InletRng {
    /// Inlet `k` (0-based) of a run seeded with `seed`, drawing diameters from `psd`.
    pub fn new(psd: &Psd, seed: u64, k: usize) -> Self {
        InletRng {
            sampler: psd.sampler(),
            psd: rng::stream(seed, &format!("inlet/{k}/psd")),
            place: rng::stream(seed, &format!("inlet/{k}/place")),
        }
    }
}

impl InletRandom for InletRng {
    fn diameter(&mut self) -> f64 {
        self.sampler.sample(&mut self.psd)
    }
    fn uniform(&mut self) -> f64 {
        (self.place.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// The patch of an `[[inlet]]` (a missing size or radius NaN, which validation refuses).
pub(crate) fn inlet_shape(s: &InletSpec) -> InletShape {
    match s.shape {
        ShapeKw::Circle => InletShape::Circle {
            center: Vec3::from(s.center),
            normal: Vec3::from(s.normal),
            radius: s.radius.unwrap_or(f64::NAN),
        },
        ShapeKw::Rectangle => InletShape::Rectangle {
            center: Vec3::from(s.center),
            normal: Vec3::from(s.normal),
            u_axis: Vec3::from(s.u_axis.unwrap_or([f64::NAN; 3])),
            size: s.size.unwrap_or([f64::NAN; 2]),
        },
    }
}

/// Inlet `k` (0-based) of `scene`, `s`, as the solver's inlet with its random source; a
/// configuration the solver refuses is an error naming the scene's key (`inlet[k + 1].…`).
pub(crate) fn inlet(
    scene: &Scene,
    k: usize,
    s: &InletSpec,
) -> Result<(Inlet, InletRng), SceneError> {
    let f = scene.file();
    let psd = scene.psd(s.phase);
    let mut r = InletRng::new(psd, f.run.seed, k);
    let cfg = InletConfig {
        phase: s.phase,
        density: f.phases[s.phase as usize - 1].density,
        shape: inlet_shape(s),
        velocity: Vec3::from(s.velocity),
        rate: match (s.solids_fraction, s.volume_rate, s.mass_rate) {
            (Some(e), _, _) => InletRate::SolidsFraction(e),
            (_, Some(q), _) => InletRate::VolumeRate(q),
            (_, _, Some(m)) => InletRate::MassRate(m),
            _ => unreachable!("validated: exactly one rate"),
        },
        start: s.start,
        end: s.end.unwrap_or(f64::INFINITY),
        area: s.area,
        max_diameter: psd.max(),
        attempts: s.attempts,
    };
    let inlet = Inlet::new(cfg, &mut r).map_err(|e| match e {
        SolverError::Config { key, problem } => invalid(
            key.replacen("inlet.", &format!("inlet[{}].", k + 1), 1),
            problem,
        ),
        other => SceneError::Solver(other),
    })?;
    Ok((inlet, r))
}
