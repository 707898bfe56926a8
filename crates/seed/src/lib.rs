//! Lattice seeding of polydisperse particles (MFiX `GENERATE_PARTICLE_CONFIG_DEM`, made
//! exact and overlap-free).
//!
//! - [`LatticeParams`]: cubic or hexagonal close packed ([`LatticeKind`]), clearance
//!   `spacing` (a fraction of the largest diameter, default 0.05), per-axis space factors,
//!   randomness in [0, 1] with per-axis factors, bounded so that no two particles can ever
//!   overlap ([`Lattice::min_distance_bound`]).
//! - [`Quantity`]: exactly one of solids fraction (of the region volume), count or mass.
//! - [`Diameters`]: a [`SizeDistribution`] (e.g. `polydem_psd::Psd`) sampled on a named
//!   stream (count from the exact mean volume), or a stream of given diameters (the output of
//!   `psd-sample`), whose pitch-setting maximum is given or taken from the data.
//! - [`Region`]: a box, or a box intersected with the inside of a
//!   [`polydem_geometry::WallMesh`]; sites closer than the wall clearance to a facet or a box
//!   face are dropped.
//! - [`Seeder`]: fills phases bottom-up against gravity (or [`Fill::Spread`]), stacks later
//!   phases above earlier ones and never overlaps them; [`SeedReport`] says what was achieved.
//!
//! ```
//! use polydem_core::rng::stream;
//! use polydem_seed::{Diameters, LatticeKind, LatticeParams, PhaseSpec, Quantity, Region, Seeder};
//!
//! let region = Region::new_box([0.0; 3], [0.02, 0.02, 0.02]).unwrap();
//! let spec = PhaseSpec::new(1, LatticeParams::of_kind(LatticeKind::Hex), Quantity::Count(100));
//! let mut ds = (0..100).map(|_| Ok(1e-3));
//! let mut seeder = Seeder::new();
//! let report = seeder
//!     .seed(&spec, &region, Diameters::Stream { iter: &mut ds, d_max: None }, &mut stream(7, "seed/jitter/1"))
//!     .unwrap();
//! assert_eq!(report.count, 100);
//! assert_eq!(seeder.particles().len(), 100);
//! ```

mod diameters;
mod error;
mod frame;
mod lattice;
mod phase;
mod quantity;
mod region;
mod report;
mod seeder;

pub use diameters::{Diameters, SizeDistribution};
pub use error::{QuantityKind, SeedError};
pub use frame::Frame;
pub use lattice::{Lattice, LatticeKind, LatticeParams};
pub use phase::{DEFAULT_GRAVITY, Fill, PhaseSpec};
pub use quantity::Quantity;
pub use region::{PLANAR_LOOP_TOL_REL, Region, Solid, check_closable, volume_in_box};
pub use report::SeedReport;
pub use seeder::{CUBIC_FRACTION, HCP_FRACTION, MFIX_WALL_FACTOR, Seeder, lattice_fraction};

impl SizeDistribution for polydem_psd::Sampler {
    fn max_diameter(&self) -> f64 {
        self.psd().max()
    }
    fn mean_volume(&self) -> f64 {
        self.psd().mean_volume()
    }
    fn sample_diameter(&self, rng: &mut polydem_core::rng::StreamRng) -> f64 {
        self.sample(rng)
    }
}
