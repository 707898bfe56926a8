//! Stability limits of the integrators, as measured by the stability-map test.
//!
//! `stability_limit` is the largest dt/t_c (t_c: the shortest collision time over the pairs
//! that can occur) accepted for a user time step without `force`. The values are the
//! boundaries measured in `tests/validation/stability.rs` (a dense random pack and binary
//! collisions over e ∈ {0.1 … 0.9}, raising dt/t_c until the guard trips), rounded down; that
//! test fails if a measured boundary falls below the stored one.

use crate::config::IntegratorKind;

/// Largest accepted dt/t_c for a user time step.
pub fn stability_limit(i: IntegratorKind) -> f64 {
    match i {
        IntegratorKind::SymplecticEuler => 0.25,
        IntegratorKind::VelocityVerlet => 0.25,
    }
}
