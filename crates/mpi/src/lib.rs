//! polydem on MPI ranks: the brick of sub-domains ([`brick`], plain geometry, always built)
//! and, with the `mpi` feature, its [`world::MpiDomain`] over rsmpi, which the solver uses
//! through its `Domain` trait (the only crate that calls MPI), and the start-up, abort and
//! gather helpers dem-run needs.

pub mod brick;
#[cfg(feature = "mpi")]
pub mod world;

#[cfg(feature = "mpi")]
pub use mpi;
