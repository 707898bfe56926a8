//! polydem-solver: the discrete element method for polydisperse spheres.
//!
//! - [`Solver`]: built from a [`SolverConfig`] (phases, contact law by keyword, gravity,
//!   integrator, time-step rule, walls, threads) and a [`polydem_core::ParticleTable`]; steps
//!   with [`Solver::step`] or [`Solver::run_until`], reporting through
//!   [`polydem_core::observer::Observer`]. Particles can be added mid-run
//!   ([`Solver::add_particles`]); [`Solver::has_room`] tells whether a sphere fits.
//! - [`contact`]: normal (`hooke`, `hertz`), damping (`restitution`, `mfix`, `tsuji`),
//!   tangential (`none`, `linear_history`, `mindlin`) and rolling (`none`, `constant`, `epsd`)
//!   parts, picked by keyword in [`contact::registry`].
//! - Neighbour search: a size-aware cell list feeding a Verlet half list with a skin; walls:
//!   planes and triangle meshes with one contact per touching patch.
//! - [`domain`]: the sub-domain the solver knows its surroundings through (owned box, ghost
//!   layer, exchange, forward refresh); the serial [`PeriodicDomain`] makes periodic images
//!   ghosts with a shift (`SolverConfig::periodic`).
//! - The time step comes from the shortest collision time over the pairs that can occur,
//!   walls included, divided by a factor (50); a stability guard stops a run that blows up
//!   with [`SolverError::Unstable`].
//!
//! Results do not depend on the thread count: forces are computed per pair and summed per
//! particle in a fixed order, and every reduction uses fixed chunks. Nor do they depend on the
//! particles' index order: pairs are oriented, summed and carried by global id.
//!
//! ```
//! use polydem_core::{ParticleTable, Vec3};
//! use polydem_solver::{ContactConfig, PhaseMaterial, Solver, SolverConfig};
//! let mut cfg = SolverConfig::new(vec![PhaseMaterial::new(2500.0)], ContactConfig::lsd(1000.0, 0.5, 0.0));
//! cfg.gravity = Vec3::new(0.0, 0.0, -9.81);
//! let mut p = ParticleTable::default();
//! p.push(0, 1, 2e-3, [0.0, 0.0, 0.0]);
//! let mut s = Solver::new(&cfg, &p).unwrap();
//! s.run_until(0.01, None, &mut ()).unwrap();
//! assert!(s.positions()[0].z < 0.0);
//! ```

pub mod config;
pub mod contact;
pub mod domain;
pub mod error;
pub mod exact;
pub mod inlet;
mod kin;
pub mod lanes;
pub mod motion;
mod neighbor;
pub mod outlet;
mod params;
mod solver;
pub mod walls;

/// The integrators' stability limits (the time-step rule's file, `solver/time_step.rs`).
pub use solver::time_step as timestep;

pub use config::{
    ContactConfig, GuardConfig, GuardLimit, IntegratorKind, Interaction, KernelChoice,
    MeshWallConfig, OverlapPeak, OverlapPeaks, PeriodicBox, PhaseMaterial, PlaneWall, RigidGroup,
    SolverConfig, TimeStepRule, WallMotion, WallRef,
};
pub use domain::{Domain, Ghost, GhostSource, GhostTable, OwnedFrame, PeriodicDomain};
pub use error::SolverError;
pub use inlet::{Inlet, InletConfig, InletRandom, InletRate, InletShape, InletState, InletStats};
pub use kin::Kin;
pub use outlet::{OutletConfig, OutletShape, OutletStats};
pub use solver::checkpoint::{SolverState, WallSpring};
pub use solver::{LeftOut, ModelSummary, Solver, SolverWarning, WallLoad};
