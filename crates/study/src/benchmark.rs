//! The three benchmarks: their names (the study CSV's `benchmark` column), the threshold
//! above which a point is inaccurate, and the scene the hopper runs unless a grid names
//! another.

use std::path::PathBuf;

/// Binary collisions: a point is inaccurate when its e or t_c misses the requested
/// physics by more than this relative error (5 %).
pub const BINARY_THRESHOLD: f64 = 0.05;
/// Settling column: inaccurate when packing fraction or bed height differ from the
/// t_c/200 reference by more than this relative error (2 %).
pub const SETTLE_THRESHOLD: f64 = 0.02;
/// Hopper: inaccurate when the particle count in the cone differs by more than this
/// relative error, or the diameter histograms by more than this total-variation distance
/// (5 %).
pub const HOPPER_THRESHOLD: f64 = 0.05;

/// A benchmark of the study.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Benchmark {
    /// Head-on collisions of two spheres ([`crate::binary`]).
    Binary,
    /// A polydisperse column settling in a box ([`crate::settle`]).
    Settle,
    /// The tutorial bed falling into the hopper ([`crate::hopper`]).
    Hopper,
}

impl Benchmark {
    /// Every benchmark, in the order the study runs, reports and charts them.
    pub const ALL: [Benchmark; 3] = [Benchmark::Binary, Benchmark::Settle, Benchmark::Hopper];

    /// The name in the study CSV, the charts' file names and the recording.
    pub fn name(self) -> &'static str {
        match self {
            Benchmark::Binary => "binary",
            Benchmark::Settle => "settle",
            Benchmark::Hopper => "hopper",
        }
    }

    /// The benchmark of a name, if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|b| b.name() == name)
    }

    /// The headline error above which a point of this benchmark is inaccurate.
    pub fn threshold(self) -> f64 {
        match self {
            Benchmark::Binary => BINARY_THRESHOLD,
            Benchmark::Settle => SETTLE_THRESHOLD,
            Benchmark::Hopper => HOPPER_THRESHOLD,
        }
    }

    /// The scene [`Benchmark::Hopper`] runs by default: the tutorial in this repository.
    pub fn hopper_scene() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data/scenes/hopper_mass_inflow.toml")
    }
}
