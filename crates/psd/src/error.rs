//! Typed errors of the psd crate.

/// Why a distribution could not be built or a file not read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PsdError {
    /// A parameter is NaN or infinite.
    #[error("{name} must be a finite number (got {value})")]
    NotFinite {
        /// Parameter name as the user wrote it.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A parameter must be > 0.
    #[error("{name} must be > 0 (got {value})")]
    NotPositive {
        /// Parameter name.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The lower bound (given, or defaulted to mean − 3·stdev) is not > 0.
    #[error(
        "the minimum diameter {min} m is not > 0{why}; give a positive --min (MFiX Error 1500)"
    )]
    MinNotPositive {
        /// The offending bound.
        min: f64,
        /// Where it came from (empty if given).
        why: &'static str,
    },
    /// min ≥ max.
    #[error("the minimum diameter {min} m must be below the maximum {max} m (MFiX Error 1600)")]
    EmptyRange {
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// The truncation window holds (numerically) no probability.
    #[error(
        "the window [{min}, {max}] m holds a probability of {mass:e} of the untruncated distribution, too small to sample"
    )]
    NoProbability {
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
        /// Probability inside.
        mass: f64,
    },
    /// A tabulated distribution is malformed (built in code, not read from a file).
    #[error("tabulated distribution: {0}")]
    BadTable(String),
    /// A custom PSD file breaks a rule.
    #[error("{file}:{line}: {rule}")]
    File {
        /// File name.
        file: String,
        /// 1-based line (0 when the file as a whole is at fault).
        line: usize,
        /// The rule that was broken, in words.
        rule: String,
    },
    /// An MFiX custom-PSD file name does not follow `IC_PSD_0002_0001.txt`.
    #[error(
        "{name:?} is not an MFiX PSD file name: {why} (expected e.g. IC_PSD_0002_0001.txt or BC_PSD_0005_0003.txt)"
    )]
    BadFileName {
        /// The name.
        name: String,
        /// What is wrong.
        why: &'static str,
    },
    /// A distribution specification string could not be parsed.
    #[error("bad PSD spec {spec:?}: {why}")]
    BadSpec {
        /// The spec.
        spec: String,
        /// What is wrong.
        why: String,
    },
    /// A fit could not be done.
    #[error("fit: {0}")]
    Fit(String),
}
