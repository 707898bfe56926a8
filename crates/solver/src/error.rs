//! Typed errors of the solver.

use polydem_core::observer::ObserverError;

/// Everything that can stop a solver from being built or from stepping.
#[derive(Debug, thiserror::Error)]
pub enum SolverError {
    /// A configuration value is missing, out of range or inconsistent. `key` names it the way
    /// a scene file would (`contact.pair[1,2].restitution`).
    #[error("invalid solver configuration `{key}`: {problem}")]
    Config {
        /// The offending key.
        key: String,
        /// What is wrong with it.
        problem: String,
    },
    /// A particle given to the solver is unusable (unknown phase, bad diameter, non-finite
    /// state, duplicate id).
    #[error("particle {id} (row {row}): {problem}")]
    Particle {
        /// Its id.
        id: u64,
        /// Its row in the table it came in.
        row: usize,
        /// What is wrong with it.
        problem: String,
    },
    /// A wall mesh is unusable: no triangles, a non-finite vertex, a triangle naming a
    /// missing vertex, or every triangle of zero area (the cause, chained).
    #[error("wall mesh {index}")]
    Mesh {
        /// Index of the mesh in the order given.
        index: usize,
        /// What is wrong with it.
        #[source]
        source: polydem_geometry::GeometryError,
    },
    /// A state given to [`crate::Solver::restore_state`] (a checkpoint's) breaks an invariant
    /// a later step relies on: `field` names it the way the state spells it
    /// (`pos[12]`, `particles[3].diameter`, `pair_start`), `problem` says how. The solver is
    /// unchanged then.
    #[error("restored state `{field}`: {problem}")]
    State {
        /// The offending field (with the particle's index or record where there is one).
        field: String,
        /// What is wrong with it.
        problem: String,
    },
    /// A user time step above the integrator's measured stability limit (and not forced).
    #[error(
        "time step {dt:e} s is {ratio:.3} of the shortest collision time {t_c:e} s, above the \
         stability limit {limit:.3} of the {integrator} integrator (force it to run anyway)"
    )]
    TimeStepTooLarge {
        /// The requested step, s.
        dt: f64,
        /// Shortest collision time over the pairs that can occur, s.
        t_c: f64,
        /// dt / t_c.
        ratio: f64,
        /// The measured limit of dt / t_c.
        limit: f64,
        /// Integrator name.
        integrator: &'static str,
    },
    /// The stability guard stopped the run. Everything written before `step` is valid.
    #[error(
        "stability guard tripped at step {step} (t = {time:e} s): {what}; particles {ids:?}; likely cause: {cause}"
    )]
    Unstable {
        /// Step at which the problem was seen.
        step: u64,
        /// Simulated time, s.
        time: f64,
        /// What was seen (NaN, overlap ratio, energy growth, with numbers).
        what: String,
        /// Ids of the particles involved (at most a few).
        ids: Vec<u64>,
        /// The likely cause, in words.
        cause: String,
        /// The guard's limit that was exceeded (None for a non-finite state): the layers
        /// above name the key and flag that raise it.
        limit: Option<crate::config::GuardLimit>,
    },
    /// The thread pool could not be built.
    #[error("cannot build a thread pool of {threads} threads: {reason}")]
    ThreadPool {
        /// Requested number of threads.
        threads: usize,
        /// Why.
        reason: String,
    },
    /// The observer failed; the run stopped.
    #[error(transparent)]
    Observer(#[from] ObserverError),
}

pub(crate) fn state_err(field: impl Into<String>, problem: impl Into<String>) -> SolverError {
    SolverError::State {
        field: field.into(),
        problem: problem.into(),
    }
}

pub(crate) fn config_err(key: impl Into<String>, problem: impl Into<String>) -> SolverError {
    SolverError::Config {
        key: key.into(),
        problem: problem.into(),
    }
}
