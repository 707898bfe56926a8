//! Shared types of polydem.
//!
//! - [`Real`] is `f64`; all physics is SI.
//! - [`ParticleTable`]: particles as a struct of arrays, the one table every stage passes on.
//! - [`csv_schema`]: the CSV interchange between the binaries (column names, float format,
//!   reading with line and field in every error), in one place.
//! - [`rng`]: named random streams derived from one `--seed`, stable across releases.
//! - [`MeshData`]: plain triangle-mesh data, so crates that only draw or record a mesh need
//!   not depend on the geometry crate.
//! - [`stats`]: sample statistics (count, mean, sd, range), e.g. of one phase's diameters.

pub mod csv_schema;
pub mod histogram;
pub mod mesh;
pub mod observer;
pub mod particles;
pub mod rng;
pub mod stats;

pub use histogram::Histogram;
pub use mesh::MeshData;
pub use nalgebra;
pub use particles::ParticleTable;
pub use stats::SampleStats;

/// The floating-point type of all physics.
pub type Real = f64;
/// A 3-vector of [`Real`].
pub type Vec3 = nalgebra::Vector3<Real>;
/// A point in 3-space.
pub type Point3 = nalgebra::Point3<Real>;
