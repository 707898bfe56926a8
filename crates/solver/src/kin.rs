//! The packed record of a particle that the pair kernel reads (a leaf: the solver, its
//! kernels and the sub-domains that refresh the ghosts' copies all use it).

use polydem_core::Vec3;

/// What the pair kernel reads of a particle, packed in one cache line (aligned, so a
/// partner's never straddles two): velocities at the force's time, mass, phase (0-based);
/// position and radius are in the solver's `kp`. Ghosts get theirs from their sources
/// ([`crate::Domain::forward`]). Laid out as eight 8-byte words in this order, so the lane
/// kernel reads it as two rows of four ([`Kin::rows`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[repr(C, align(64))]
pub struct Kin {
    /// Velocity at the force's time, m/s.
    pub v: Vec3,
    /// Angular velocity at the force's time, rad/s.
    pub w: Vec3,
    /// Mass, kg.
    pub m: f64,
    /// Phase, 0-based (a whole word, so the record is eight words).
    pub phase: u64,
}

impl Kin {
    /// The record as two rows of four words: (vx, vy, vz, ωx) and (ωy, ωz, m, phase bits).
    #[inline(always)]
    pub(crate) fn rows(&self) -> [[f64; 4]; 2] {
        [
            [self.v.x, self.v.y, self.v.z, self.w.x],
            [self.w.y, self.w.z, self.m, f64::from_bits(self.phase)],
        ]
    }
}
