//! polydem-study: speed against accuracy of DEM method choices, and where methods fail.
//!
//! A [`Grid`] (presets [`Grid::tiny`], [`Grid::default_grid`], [`Grid::full`]) lists method
//! choices — integrator, dt factor (dt = t_c / factor), contact law (LSD / Hertz), damping
//! (per pair mass, or MFiX's nominal `D_P0` masses), Verlet skin and neighbour-list rebuild
//! policy — and the cases of three benchmarks:
//!
//! - [`binary`] (a): head-on collisions of two spheres over size ratios 1–10, e = 0.5.
//!   References are closed forms: LSD e and t_c = π/√(k/m* − (η/2m*)²) (validation.md §2b);
//!   Hertz–Tsuji e = the requested e and the duration from the dimensionless contact
//!   s'' = −max(0, s^{3/2} + α s^{1/4} s') integrated by RK4 here (independent of the solver).
//! - [`settle`] (b): a polydisperse column poured into a box of planes; the final packing
//!   fraction and bed height against the t_c/200 velocity-Verlet run of the same contact law
//!   and damping.
//! - [`hopper`] (c): the MFiX hopper tutorial's initial bed (phase 1, normal 2 ± 0.2 mm)
//!   falling into the hopper mesh for 0.1 s; the diameter histogram of the particles in the
//!   cone and the count below the cylinder–cone fold, against the finest run.
//!
//! Every point reports wall time, particle-steps per second, its errors and whether the
//! stability guard ([`polydem_solver::SolverError::Unstable`]) tripped. A point is
//! `unstable` when the guard tripped (its values are left empty), `inaccurate` when its
//! headline error exceeds the benchmark's threshold ([`Benchmark::threshold`]:
//! [`BINARY_THRESHOLD`], [`SETTLE_THRESHOLD`], [`HOPPER_THRESHOLD`]), else `stable`.
//! [`output::write_csv`] writes the tidy long CSV; [`chart`] draws the Pareto charts and the
//! stability map as PNGs (plotters, with an embedded DejaVu Sans) and [`report::write_rrd`]
//! puts them in a Rerun recording; [`output::read_csv`] reads a study CSV back, so the charts
//! can be redrawn from a committed CSV without running the grid again.
//!
//! The library never prints: progress goes through a callback.

pub mod benchmark;
pub mod binary;
pub mod chart;
pub mod hopper;
pub mod method;
pub mod output;
pub mod report;
pub mod settle;
pub mod validation;

pub use benchmark::{BINARY_THRESHOLD, Benchmark, HOPPER_THRESHOLD, SETTLE_THRESHOLD};
pub use method::{Damping, Grid, Law, Method, Rebuild};
pub use output::{Point, Status};

/// Why a study could not run (a tripped guard is a result, not an error).
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The solver refused a configuration or failed otherwise than by the guard.
    #[error("{benchmark} / {method}: {err}")]
    Solver {
        /// Benchmark name.
        benchmark: &'static str,
        /// Method label.
        method: String,
        /// The solver's error (printed in the message, not chained as the source: a chain of
        /// causes names each once).
        err: Box<polydem_solver::SolverError>,
    },
    /// Writing an output file failed.
    #[error("cannot write {path}: {msg}")]
    Write {
        /// The file.
        path: String,
        /// Why.
        msg: String,
    },
    /// The recording failed.
    #[error(transparent)]
    Record(Box<polydem_record::RecordError>),
    /// A study CSV could not be opened.
    #[error("cannot read {path}: {msg}")]
    Open {
        /// The file.
        path: String,
        /// Why.
        msg: String,
    },
    /// A row of a study CSV is wrong.
    #[error("{path}:{line}: {msg}")]
    Read {
        /// The file.
        path: String,
        /// 1-based line.
        line: usize,
        /// What is wrong, naming the field.
        msg: String,
    },
    /// plotters could not draw a chart.
    #[error("chart: {0}")]
    Chart(String),
    /// The hopper case could not be set up.
    #[error("hopper setup: {0}")]
    Hopper(String),
}

impl From<polydem_record::RecordError> for StudyError {
    fn from(e: polydem_record::RecordError) -> Self {
        StudyError::Record(Box::new(e))
    }
}

/// Progress events, for a caller's stderr log.
#[derive(Debug, Clone)]
pub struct Progress<'a> {
    /// Benchmark.
    pub benchmark: &'static str,
    /// Index of the point in its benchmark (from 1).
    pub index: usize,
    /// Points in that benchmark.
    pub total: usize,
    /// The point just finished.
    pub point: &'a Point,
}

/// Run every benchmark of `grid`; `progress` is called after every point.
///
/// # Errors
/// [`StudyError::Solver`] when the solver refuses a configuration.
pub fn run_grid(
    grid: &Grid,
    progress: &mut dyn FnMut(&Progress<'_>),
) -> Result<Vec<Point>, StudyError> {
    let mut out = binary::run(grid, progress)?;
    out.extend(settle::run(grid, progress)?);
    out.extend(hopper::run(grid, progress)?);
    Ok(out)
}
