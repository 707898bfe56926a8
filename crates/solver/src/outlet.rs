//! Outlets: regions that remove the particles reaching them (MFiX's PO and MO boundaries,
//! a scene's `[[outlet]]`).
//!
//! An outlet is checked after every step's drift: a particle whose centre has reached it is
//! taken out of the run at once (its state, its ids, its pair and wall springs; see
//! `solver/remove.rs`), and the lists are rebuilt before the step's forces. What left is
//! counted per phase, by number and mass ([`OutletStats`]).
//!
//! # Against MFiX (`mass_outflow_dem.f`)
//! MFiX deletes a particle once its centre is on or beyond the outlet plane (distance into
//! the domain ≤ 0), as here. In the last radius before the plane it marks it EXITING: a PO
//! keeps only the normal velocity component, an MO sets the BC's solids velocity, and an
//! exiting particle moves ballistically without wall contacts. polydem has no exiting state:
//! a particle keeps its contacts and its velocity until its centre crosses. The difference
//! acts on particles already leaving (within one radius of the plane, moving out), so it
//! cannot change what reaches the outlet, only how the last radius is travelled.

use polydem_core::Vec3;

use crate::error::{SolverError, config_err};

/// Where particles are removed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OutletShape {
    /// The half-space behind a plane: a centre whose distance along `normal` from `point` is
    /// ≤ 0 has left. `normal` points into the domain (the side particles stay on).
    Plane {
        /// A point on the plane, m.
        point: Vec3,
        /// Normal pointing into the domain (normalised by the solver).
        normal: Vec3,
    },
    /// An axis-aligned box: a centre inside (bounds included) has left.
    Box {
        /// Lower corner, m.
        min: Vec3,
        /// Upper corner, m.
        max: Vec3,
    },
}

impl OutletShape {
    /// Whether a centre at `p` has left through this outlet.
    pub fn contains(&self, p: &Vec3) -> bool {
        match self {
            OutletShape::Plane { point, normal } => (p - point).dot(normal) <= 0.0,
            OutletShape::Box { min, max } => (0..3).all(|a| p[a] >= min[a] && p[a] <= max[a]),
        }
    }

    /// The shape with a unit normal, or an error naming `key` when it is unusable.
    pub(crate) fn checked(&self, key: &str) -> Result<OutletShape, SolverError> {
        match *self {
            OutletShape::Plane { point, normal } => {
                let n = normal.norm();
                if !(point.iter().all(|x| x.is_finite()) && n.is_finite() && n > 0.0) {
                    return Err(config_err(
                        key,
                        "needs a finite point and a non-zero normal",
                    ));
                }
                Ok(OutletShape::Plane {
                    point,
                    normal: normal / n,
                })
            }
            OutletShape::Box { min, max } => {
                if !(0..3).all(|a| min[a] < max[a] && !min[a].is_nan() && !max[a].is_nan()) {
                    return Err(config_err(key, "needs min < max on every axis"));
                }
                Ok(*self)
            }
        }
    }
}

/// One outlet.
#[derive(Debug, Clone, PartialEq)]
pub struct OutletConfig {
    /// Its name (the log and the summary count under it).
    pub name: String,
    /// Where it removes particles.
    pub shape: OutletShape,
}

/// What left through one outlet, per phase (index 0 is phase 1).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OutletStats {
    /// Particles removed, per phase.
    pub count: Vec<u64>,
    /// Their mass, kg, per phase.
    pub mass: Vec<f64>,
    /// Time of the last removal, s (None before any).
    pub last: Option<f64>,
}

impl OutletStats {
    pub(crate) fn new(phases: usize) -> Self {
        OutletStats {
            count: vec![0; phases],
            mass: vec![0.0; phases],
            last: None,
        }
    }

    /// Particles removed, all phases.
    pub fn total_count(&self) -> u64 {
        self.count.iter().sum()
    }

    /// Mass removed, all phases, kg.
    pub fn total_mass(&self) -> f64 {
        self.mass.iter().sum()
    }
}
