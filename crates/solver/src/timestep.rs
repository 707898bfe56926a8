//! Stability limits of the integrators, from the stability map.
//!
//! `stability_limit` is the largest dt/t_c (t_c: the shortest collision time over the pairs
//! that can occur) accepted for a user time step without `force`. Measured with
//! `examples/stability_map.rs` and re-checked by `tests/validation/stability.rs` (dt/t_c
//! raised by ×1.15 from 0.02; binary LSD collisions at e = 0.1, 0.5, 0.9 and a 200-sphere
//! pack poured into a box of planes, μ = 0.5): the guard first trips at dt/t_c = 0.433 for
//! both integrators (in the pack, where several contacts per sphere stiffen it, and for
//! Euler also the e = 0.1 collision); no step before that gives e_out > 1 or NaN. (Verlet
//! gives e_out = 1.006 at 0.498, past the boundary.) Restitution errors stay
//! below 3 % up to 0.1 and grow irregularly beyond 0.15 (e = 0.1 returns 0.19 at 0.19). The
//! limit is set at 0.15 for both: the accuracy knee, a factor 2.5 below the measured
//! boundary, which leaves room for a sphere pressed into a corner (three walls: √3 × t_c⁻¹).

use crate::config::IntegratorKind;

/// Largest accepted dt/t_c for a user time step.
pub fn stability_limit(i: IntegratorKind) -> f64 {
    match i {
        IntegratorKind::SymplecticEuler => 0.15,
        IntegratorKind::VelocityVerlet => 0.15,
    }
}

/// The guard-trip boundaries of dt/t_c measured by the stability map (see the module doc).
pub fn measured_boundary(i: IntegratorKind) -> f64 {
    match i {
        IntegratorKind::SymplecticEuler => 0.433,
        IntegratorKind::VelocityVerlet => 0.433,
    }
}
