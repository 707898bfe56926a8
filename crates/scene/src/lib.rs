//! polydem-scene: the scene file (TOML) of a DEM run, its validation, and building and
//! running it with mass inlets.
//!
//! - [`schema`]: the file as written ([`schema::SceneFile`]); unknown keys and unknown
//!   keyword values are errors that name the key and the allowed values.
//! - [`Scene`]: a validated scene ([`Scene::load`], [`Scene::parse`]): every number range
//!   checked with a message naming its key, PSDs built, paths resolved against the scene
//!   file's folder. [`Scene::effective_toml`] is the scene with every default filled in.
//! - [`Scene::build`] turns it into a [`Run`]: walls (STL or procedural hopper, planes), the
//!   initial particles (the scene's `[[init]]` lattices, or particles given by the caller,
//!   checked for overlaps and for lying in the domain), a [`polydem_solver::Solver`] with
//!   only the model parts the scene needs, and the inlets.
//! - [`Run::run_to`] steps the solver between inlet events, monitor samples and frame
//!   times, reporting frames and monitor samples ([`monitor`]) through a
//!   [`polydem_core::observer::Observer`] and counting particles outside the geometry
//!   (leaks) at every frame; outlets remove particles inside the solver and the
//!   [`Outcome`] counts them.
//! - [`Run::totals`]: the run's particles and counts over every rank ([`Totals`]), for a
//!   summary and the final particles file; [`Scene::left_out`]: what a run leaves out of the
//!   physics, and why ([`LeftOut`]).
//!
//! One job per file: `schema.rs` (the file as written; the contact parameter tables
//! generated from the solver's one list, [`polydem_solver::contact_parameters!`]),
//! `scene.rs` ([`Scene`]: reading, parsing, accessors), `validate.rs` (every check, once,
//! naming the key; the contact law resolved into the solver's typed spec), `seeding.rs` (the
//! initial particles), `solver_config.rs` (the [`polydem_solver::SolverConfig`]), `inlets.rs`
//! (each inlet and its [`InletRng`]), `build.rs` ([`Scene::build`]), `run.rs` ([`Run`]),
//! `resume.rs` ([`RunState`]), `monitor.rs`.
//!
//! Random streams (all from `[run].seed`): the first `[[init]]` samples its PSD on
//! `"psd-sample"` and jitters on `"seed-lattice/jitter"`, the streams `psd-sample` and
//! `seed-lattice --psd` use, so a pipeline `seed-lattice … | dem-run --init -` reproduces it;
//! later inits use `"init/<k>/psd"` and `"init/<k>/jitter"`; inlet k (0-based) uses
//! `"inlet/<k>/psd"` and `"inlet/<k>/place"`.
//!
//! ```
//! let text = r#"
//! gravity = [0.0, 0.0, -9.81]
//! [domain]
//! lo = [0.0, 0.0, 0.0]
//! hi = [0.02, 0.02, 0.02]
//! [[geometry.plane]]
//! point = [0.0, 0.0, 0.0]
//! normal = [0.0, 0.0, 1.0]
//! [[phase]]
//! id = 1
//! density = 2500.0
//! psd = "mono:d=0.002"
//! [contact]
//! normal = "hooke"
//! [contact.particles]
//! kn = 1000.0
//! restitution = 0.5
//! [[init]]
//! phase = 1
//! count = 10
//! [output]
//! frame_interval = 0.01
//! [run]
//! end_time = 0.02
//! "#;
//! let scene = polydem_scene::Scene::parse(text, std::path::Path::new(".")).unwrap();
//! let mut run = scene.build(None).unwrap();
//! let out = run.run_to(0.02, &mut (), &mut |_| true).unwrap();
//! assert_eq!(run.solver().len(), 10);
//! assert_eq!(out.frames, 3);
//! ```

pub mod schema;

mod build;
mod inlets;
mod left_out;
pub mod monitor;
mod motion;
mod run;
mod scene;
mod seeding;
mod solver_config;
mod totals;
mod validate;

use std::path::PathBuf;

pub use inlets::InletRng;
pub use left_out::LeftOut;
pub use polydem_solver::{GuardLimit, OverlapPeak};
pub use run::resume::RunState;
pub use run::{Outcome, Progress, Run};
pub use scene::Scene;
pub use totals::Totals;

/// Why a scene could not be read, built or run.
///
/// A variant that wraps another error prints it in its own message and does not return it
/// as its [`source`](std::error::Error::source), so a chain of causes names each once.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The scene file could not be read.
    #[error("cannot read scene {path}: {err}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        err: std::io::Error,
    },
    /// The TOML is malformed, has an unknown key or an unknown keyword value.
    #[error("scene {path}: {msg}")]
    Parse {
        /// The file.
        path: String,
        /// toml's message (line, column, key, allowed values).
        msg: String,
    },
    /// A value is missing, out of range or inconsistent.
    #[error("scene key `{key}`: {problem}")]
    Invalid {
        /// The key, e.g. `inlet[1].solids_fraction`.
        key: String,
        /// What is wrong, with the allowed values.
        problem: String,
    },
    /// The geometry could not be read or built.
    #[error("scene key `{key}`: {err}")]
    Geometry {
        /// The key (`geometry.stl`).
        key: String,
        /// Why.
        err: Box<polydem_geometry::GeometryError>,
    },
    /// A PSD could not be built.
    #[error("scene key `{key}`: {err}")]
    Psd {
        /// The key (`phase[2].psd`).
        key: String,
        /// Why.
        err: Box<polydem_psd::PsdError>,
    },
    /// Seeding an initial region failed.
    #[error("scene key `{key}`: {err}")]
    Seed {
        /// The key (`init[1]`).
        key: String,
        /// Why.
        err: Box<polydem_seed::SeedError>,
    },
    /// Two initial particles overlap.
    #[error(
        "initial particles {a} and {b} overlap: centre distance {distance:e} m < sum of radii {radii:e} m ({count} overlapping pairs in all)"
    )]
    Overlap {
        /// First id.
        a: u64,
        /// Second id.
        b: u64,
        /// Their centre distance, m.
        distance: f64,
        /// Their radii summed, m.
        radii: f64,
        /// How many pairs overlap.
        count: usize,
    },
    /// An initial particle is unusable (outside the domain, unknown phase).
    #[error("initial particle {id}: {problem}")]
    Particle {
        /// Its id.
        id: u64,
        /// What is wrong.
        problem: String,
    },
    /// A run state given to [`Run::restore_state`] (a checkpoint's) breaks an invariant the
    /// run relies on: `field` names it as [`RunState`] spells it (`next_id`,
    /// `inlets[0].pending`); the solver's own fields are refused by the solver
    /// ([`polydem_solver::SolverError::State`]).
    #[error("restored state `{field}`: {problem}")]
    State {
        /// The offending field.
        field: String,
        /// What is wrong with it.
        problem: String,
    },
    /// The solver refused the configuration or stopped.
    #[error(transparent)]
    Solver(#[from] polydem_solver::SolverError),
    /// An observer failed.
    #[error(transparent)]
    Observer(#[from] polydem_core::observer::ObserverError),
}

impl SceneError {
    /// The stability guard's limit a run exceeded, when that is what stopped it
    /// ([`Scene::guard_key`] names its key).
    pub fn guard_limit(&self) -> Option<GuardLimit> {
        match self {
            SceneError::Solver(polydem_solver::SolverError::Unstable { limit, .. }) => *limit,
            _ => None,
        }
    }
}

pub(crate) fn invalid(key: impl Into<String>, problem: impl Into<String>) -> SceneError {
    SceneError::Invalid {
        key: key.into(),
        problem: problem.into(),
    }
}
