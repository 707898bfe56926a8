//! The sub-domain: what the solver knows of the space around its particles (design.md §7).
//!
//! A solver owns the particles of one box. Everything it needs from outside that box comes
//! through the [`Domain`] trait, in three moments:
//!
//! - **exchange**, at a neighbour-list rebuild: owned particles that left the owned box are
//!   handled. Here, in the serial [`PeriodicDomain`], a particle past a periodic face is
//!   shifted back by the period (only at rebuilds, so the displacement since the last build
//!   that decides the next rebuild stays valid). An MPI domain will instead pack the leavers
//!   (global id, phase, diameter, position, velocity, spin, force and torque, its pair
//!   springs keyed by the partner's global id — the owner's copy and, as LAMMPS'
//!   `fix_neigh_history` packs them, the partner's — and its wall springs by wall object and
//!   contact point) and send them to the neighbour rank.
//! - **ghost layer**, at the same rebuild: copies of the particles within the ghost width of
//!   the box's faces, each with a shift. Here they are periodic images (shift ± the period),
//!   found in staged x, then y, then z passes over the owned particles and the ghosts of the
//!   earlier passes, so images across edges and corners come free (as LAMMPS' `comm_brick`);
//!   an MPI domain adds the neighbour ranks' particles (shift 0 inside the box, ± the period
//!   across a periodic face) the same way.
//! - **forward**, every step: the ghosts' packed state (position and radius, the velocities
//!   the pair kernel reads, mass and phase) from their sources, positions as source + shift
//!   (one addition per shifted coordinate, the same on every rank).
//!
//! Ghosts follow the owned particles in the packed arrays the neighbour build and the pair
//! pass read; a pair with a ghost is computed in the canonical orientation (by radius, then
//! global id) and only the owned particle's share is kept, so a pair across a periodic face
//! (or, later, a rank cut) is computed on both sides and nothing is sent back.

use polydem_core::Vec3;

use crate::solver::Kin;

/// Axis names, for messages.
pub const AXES: [&str; 3] = ["x", "y", "z"];

/// A box with periodic axes: the serial domain's configuration (`SolverConfig::periodic`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodicBox {
    /// Low corner, m.
    pub lo: Vec3,
    /// High corner, m.
    pub hi: Vec3,
    /// Which axes are periodic (at least one).
    pub periodic: [bool; 3],
    /// Largest diameter the run can hold (inlets and distributions included), m; the ghost
    /// width is this (or the largest present, if bigger) plus the skin. `None`: the largest
    /// present.
    pub max_diameter: Option<f64>,
}

/// A ghost: a copy of particle `source` (an owned index here; on MPI, a slot of what a
/// neighbour rank sent) displaced by `shift`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ghost {
    /// The source particle.
    pub source: u32,
    /// Added to the source's position, m (zero on axes it does not cross).
    pub shift: Vec3,
}

/// The sub-domain a solver runs in (see the module docs).
pub trait Domain: std::fmt::Debug + Send + Sync {
    /// The owned box, m.
    fn owned_box(&self) -> (Vec3, Vec3);
    /// Which axes are periodic.
    fn periodic(&self) -> [bool; 3];
    /// At a rebuild: the owned particles (positions `pos`) that have left the owned box and
    /// stay owned here, each with the shift that brings it back, appended to `out`.
    fn exchange(&mut self, pos: &[Vec3], out: &mut Vec<(u32, Vec3)>);
    /// At a rebuild: the ghost layer of width `width` around the owned particles at `pos`
    /// (the ghost width: no particle reaches further than that), in `out`.
    fn ghost_layer(&mut self, pos: &[Vec3], width: f64, out: &mut Vec<Ghost>);
    /// Every step: fill the ghosts' entries of the packed arrays (after the owned particles'
    /// `kp.len() - ghosts.len()` entries) from their sources.
    fn forward(&mut self, ghosts: &[Ghost], kp: &mut [[f64; 4]], kin: &mut [Kin]);
}

/// The serial domain: one box, periodic along the chosen axes (images are ghosts).
#[derive(Debug, Clone)]
pub struct PeriodicDomain {
    b: PeriodicBox,
    period: Vec3,
}

impl PeriodicDomain {
    /// The domain of `b` (checked by the solver: finite lo < hi).
    pub fn new(b: PeriodicBox) -> Self {
        Self {
            period: b.hi - b.lo,
            b,
        }
    }
}

/// `x + s`, or `x` itself where nothing is added (so a coordinate that is not shifted keeps
/// its bits, the sign of a zero included).
#[inline]
pub(crate) fn shifted(x: f64, s: f64) -> f64 {
    if s != 0.0 { x + s } else { x }
}

impl Domain for PeriodicDomain {
    fn owned_box(&self) -> (Vec3, Vec3) {
        (self.b.lo, self.b.hi)
    }

    fn periodic(&self) -> [bool; 3] {
        self.b.periodic
    }

    fn exchange(&mut self, pos: &[Vec3], out: &mut Vec<(u32, Vec3)>) {
        for (i, p) in pos.iter().enumerate() {
            let mut s = Vec3::zeros();
            for k in 0..3 {
                if !self.b.periodic[k] {
                    continue;
                }
                if p[k] < self.b.lo[k] {
                    s[k] = self.period[k];
                } else if p[k] >= self.b.hi[k] {
                    s[k] = -self.period[k];
                }
            }
            if s != Vec3::zeros() {
                out.push((i as u32, s));
            }
        }
    }

    fn ghost_layer(&mut self, pos: &[Vec3], width: f64, out: &mut Vec<Ghost>) {
        out.clear();
        let n = pos.len();
        for k in 0..3 {
            if !self.b.periodic[k] {
                continue;
            }
            let (lo, hi, l) = (self.b.lo[k], self.b.hi[k], self.period[k]);
            // Owned particles, then the ghosts of the earlier axes (their coordinate along k
            // is their source's: earlier passes shift other axes only).
            let earlier = out.len();
            for c in 0..n + earlier {
                let (source, base) = if c < n {
                    (c as u32, Vec3::zeros())
                } else {
                    (out[c - n].source, out[c - n].shift)
                };
                let x = pos[source as usize][k];
                let mut push = |d: f64| {
                    let mut shift = base;
                    shift[k] = d;
                    out.push(Ghost { source, shift });
                };
                // Near the low face: its image beyond the high face, and the other way.
                if x < lo + width {
                    push(l);
                }
                if x >= hi - width {
                    push(-l);
                }
            }
        }
    }

    fn forward(&mut self, ghosts: &[Ghost], kp: &mut [[f64; 4]], kin: &mut [Kin]) {
        let n = kp.len() - ghosts.len();
        for (g, gh) in ghosts.iter().enumerate() {
            let (q, s) = (kp[gh.source as usize], gh.shift);
            kp[n + g] = [
                shifted(q[0], s.x),
                shifted(q[1], s.y),
                shifted(q[2], s.z),
                q[3],
            ];
            kin[n + g] = kin[gh.source as usize];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn images_are_staged_so_edges_and_corners_come_free() {
        // A unit box periodic in x and y; a particle near the (lo x, lo y) edge has three
        // images: +x, +y and +x+y; one near the lo x face only has one; one in the middle
        // none.
        let mut d = PeriodicDomain::new(PeriodicBox {
            lo: Vec3::zeros(),
            hi: Vec3::new(1.0, 1.0, 1.0),
            periodic: [true, true, false],
            max_diameter: None,
        });
        let pos = [
            Vec3::new(0.05, 0.05, 0.05),
            Vec3::new(0.05, 0.5, 0.5),
            Vec3::new(0.5, 0.5, 0.05),
        ];
        let mut g = Vec::new();
        d.ghost_layer(&pos, 0.1, &mut g);
        let mut got: Vec<(u32, [f64; 3])> = g
            .iter()
            .map(|g| (g.source, [g.shift.x, g.shift.y, g.shift.z]))
            .collect();
        got.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(
            got,
            vec![
                (0, [0.0, 1.0, 0.0]),
                (0, [1.0, 0.0, 0.0]),
                (0, [1.0, 1.0, 0.0]),
                (1, [1.0, 0.0, 0.0]),
            ]
        );
        // Forward: positions are source + shift, radius and kinematics the source's.
        let mut kp: Vec<[f64; 4]> = pos.iter().map(|p| [p.x, p.y, p.z, 0.01]).collect();
        kp.resize(pos.len() + g.len(), [0.0; 4]);
        let mut kin = vec![Kin::default(); kp.len()];
        kin[0].m = 2.0;
        d.forward(&g, &mut kp, &mut kin);
        for (k, gh) in g.iter().enumerate() {
            let q = kp[pos.len() + k];
            let p = pos[gh.source as usize] + gh.shift;
            assert_eq!([q[0], q[1], q[2], q[3]], [p.x, p.y, p.z, 0.01]);
            assert_eq!(kin[pos.len() + k].m, kin[gh.source as usize].m);
        }
        // Exchange: only periodic axes wrap.
        let mut out = Vec::new();
        d.exchange(
            &[
                Vec3::new(1.0, 0.5, 2.0),
                Vec3::new(-0.01, -0.02, 0.5),
                Vec3::new(0.5, 0.5, -3.0),
            ],
            &mut out,
        );
        assert_eq!(
            out,
            vec![
                (0, Vec3::new(-1.0, 0.0, 0.0)),
                (1, Vec3::new(1.0, 1.0, 0.0))
            ]
        );
    }
}
