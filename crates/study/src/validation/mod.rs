//! Validation against closed forms, published references and a peer code, with the charts
//! of `docs/validation/` (the page `docs/validation.md` shows them all).
//!
//! - [`chung_ooi`]: Chung & Ooi (2011), Granular Matter 13:643–656, tests 5–8 (Hertz–Mindlin,
//!   no rolling resistance) as functions of one impact each, their rigid-body closed forms in
//!   the sliding regimes and the paper's curves as the re-implementations digitised them
//!   ([`chung_ooi_data`]); tests 1–4 are `crates/solver/tests/validation/hertz.rs`, and
//!   [`chung_ooi`] also computes their curves for the charts.
//! - [`beverloo`]: the discharge rates of a series of silos, `W` against `(D − k d)^{5/2}`,
//!   with `C` and `k` fitted by least squares.
//! - [`peer`]: the silo's discharge in polydem beside LIGGGHTS 3.8 from the same initial
//!   particles: discharged mass against time per seed, the steady rates and their spread.
//! - [`drum`]: the rotating drum beside LIGGGHTS 3.8 from the same initial particles: the
//!   dynamic angle of repose (a line fitted to the free surface in the mid-plane) and the
//!   radial segregation index per frame, from particle snapshots.
//! - [`table`]: the one reader of the results CSVs (the `csv` crate; errors name file, line
//!   and column).
//! - [`xy`]: line and marker charts (plotters, the study's font and rendering).
//! - [`charts`]: every chart of `docs/validation/`, drawn by the example `validation_charts`.
//!
//! The heavy runs (the silo series, the peer runs) are scripts (`scripts/validate_*.sh`);
//! their results are committed as CSV under `docs/validation/` and read back here.

pub mod beverloo;
pub mod charts;
pub mod chung_ooi;
pub mod chung_ooi_data;
pub mod drum;
pub mod peer;
pub mod table;
pub mod xy;

/// Why a validation could not run or read its data.
#[derive(Debug, thiserror::Error)]
pub enum ValidationError {
    /// The solver refused the configuration or failed.
    #[error("{case}: {source}")]
    Solver {
        /// Which case.
        case: String,
        /// The solver's error.
        source: Box<polydem_solver::SolverError>,
    },
    /// An impact did not end within the step budget.
    #[error("{case}: the contact had not ended after {steps} steps")]
    NoRebound {
        /// Which case.
        case: String,
        /// Steps taken.
        steps: usize,
    },
    /// A results CSV could not be read.
    #[error("cannot read {path}: {msg}")]
    Open {
        /// The file.
        path: String,
        /// Why.
        msg: String,
    },
    /// A row of a results CSV is wrong.
    #[error("{path}:{line}: {msg}")]
    Read {
        /// The file.
        path: String,
        /// 1-based line.
        line: usize,
        /// What is wrong, naming the field.
        msg: String,
    },
    /// A fit or summary had too little data.
    #[error("{0}")]
    Data(String),
    /// A chart could not be drawn or written.
    #[error(transparent)]
    Chart(#[from] crate::StudyError),
}
