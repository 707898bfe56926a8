//! The sub-domain: what the solver knows of the space around its particles (design.md §7).
//!
//! A solver owns the particles of one box. Everything it needs from outside that box comes
//! through the [`Domain`] trait:
//!
//! - **collectives**: maxima, minima and exact integer sums over the ranks, which every
//!   decision the ranks share goes through (the rebuild trigger, v_max, the time step's
//!   smallest diameters, the skins' speed quantile by radix selection, the guard's energies
//!   as [`crate::exact::ExactSum`] limbs), so each rank decides what a serial run decides.
//! - **wrap and migration**, at a neighbour-list rebuild: a particle past a periodic face is
//!   shifted back by the period (only at rebuilds, so the displacement since the last build
//!   that decides the next rebuild stays valid); then every owned particle whose centre
//!   another rank owns is sent there with its whole state (`solver/migrate.rs`: id, phase,
//!   sizes, masses, position, velocity, spin, force and torque, its wall springs and, as
//!   LAMMPS' `fix_neigh_history` packs them, the springs of every pair it is listed in,
//!   keyed by the two global ids).
//! - **ghost layer**, at the same rebuild: copies of the particles within the ghost width of
//!   the sub-domain, each with a shift. In the serial [`PeriodicDomain`] they are periodic
//!   images (shift ± the period), found in staged x, then y, then z passes over the owned
//!   particles and the ghosts of the earlier passes, so images across edges and corners come
//!   free (as LAMMPS' `comm_brick`); the MPI domain (crates/mpi) sends each particle to every
//!   rank whose widened sub-domain holds it or one of those images, with the same
//!   comparisons, so one rank gets the serial images.
//! - **forward**, every step: the ghosts' packed state (position and radius, the velocities
//!   the pair kernel reads, mass and phase) from their sources, positions as source + shift
//!   (one addition per shifted coordinate, the same on every rank).
//! - **gathered frames**: rank 0 gets every rank's particles for the outputs, in id order.
//!
//! Ghosts follow the owned particles in the packed arrays the neighbour build and the pair
//! pass read; a pair with a ghost is computed in the canonical orientation (by radius, then
//! global id) and only the owned particle's share is kept, so a pair across a periodic face
//! or a rank cut is computed on both sides and nothing is sent back.

use polydem_core::Vec3;

pub use crate::config::PeriodicBox;
use crate::kin::Kin;

/// Axis names, for messages.
pub const AXES: [&str; 3] = ["x", "y", "z"];

/// A ghost: a copy of particle `source` (an owned index of the rank that sends it) displaced
/// by `shift`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ghost {
    /// The source particle.
    pub source: u32,
    /// Added to the source's position, m (zero on axes it does not cross).
    pub shift: Vec3,
}

/// The owned particles a ghost layer is made from (at a rebuild).
#[derive(Debug, Clone, Copy)]
pub struct GhostSource<'a> {
    /// Global ids.
    pub id: &'a [u64],
    /// Positions, m.
    pub pos: &'a [Vec3],
    /// Radii, m.
    pub radius: &'a [f64],
    /// Half-skins of the new list, m.
    pub half_skin: &'a [f64],
}

/// The ghosts of a rebuild, in the order they follow the owned particles.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GhostTable {
    /// Global ids (of the source particles).
    pub id: Vec<u64>,
    /// Positions (source + shift), m.
    pub pos: Vec<Vec3>,
    /// Radii, m.
    pub radius: Vec<f64>,
    /// Half-skins, m.
    pub half_skin: Vec<f64>,
}

impl GhostTable {
    /// Empty the table.
    pub fn clear(&mut self) {
        self.id.clear();
        self.pos.clear();
        self.radius.clear();
        self.half_skin.clear();
    }
    /// Number of ghosts.
    pub fn len(&self) -> usize {
        self.id.len()
    }
    /// No ghost.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }
    /// Append the ghost of source `k` of `src` shifted by `s` (one addition per shifted
    /// coordinate, [`shifted`]).
    pub fn push_image(&mut self, src: &GhostSource<'_>, k: usize, s: Vec3) {
        let q = src.pos[k];
        self.id.push(src.id[k]);
        self.pos.push(Vec3::new(
            shifted(q.x, s.x),
            shifted(q.y, s.y),
            shifted(q.z, s.z),
        ));
        self.radius.push(src.radius[k]);
        self.half_skin.push(src.half_skin[k]);
    }
}

/// The particles of a frame gathered from every rank, in id order (outputs and monitors).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct OwnedFrame {
    /// Simulated time, s.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// Global ids, ascending.
    pub ids: Vec<u64>,
    /// Phases (1-based).
    pub phase: Vec<u32>,
    /// Diameters, m.
    pub diameter: Vec<f64>,
    /// Positions, m.
    pub position: Vec<Vec3>,
    /// Velocities, m/s.
    pub velocity: Vec<Vec3>,
    /// Angular velocities, rad/s (when the run has them).
    pub angular_velocity: Option<Vec<Vec3>>,
    /// The moving walls (the same on every rank).
    pub walls: Vec<polydem_core::observer::WallFrame>,
}

/// Words per particle of a frame on the wire (id, phase, d, x, v, ω).
pub const FRAME_WORDS: usize = 12;

impl OwnedFrame {
    /// The borrowed view.
    pub fn view(&self) -> polydem_core::observer::FrameView<'_> {
        polydem_core::observer::FrameView {
            time: self.time,
            step: self.step,
            ids: &self.ids,
            phase: &self.phase,
            diameter: &self.diameter,
            position: &self.position,
            velocity: &self.velocity,
            angular_velocity: self.angular_velocity.as_deref(),
            walls: &self.walls,
        }
    }

    /// The particles as a table (spins when the frame has them).
    pub fn to_table(&self) -> polydem_core::ParticleTable {
        let col = |v: &[Vec3], k: usize| v.iter().map(|p| p[k]).collect::<Vec<f64>>();
        polydem_core::ParticleTable {
            id: self.ids.clone(),
            phase: self.phase.clone(),
            d: self.diameter.clone(),
            x: col(&self.position, 0),
            y: col(&self.position, 1),
            z: col(&self.position, 2),
            vx: col(&self.velocity, 0),
            vy: col(&self.velocity, 1),
            vz: col(&self.velocity, 2),
            spin: self
                .angular_velocity
                .as_ref()
                .map(|w| [col(w, 0), col(w, 1), col(w, 2)]),
            extra: Default::default(),
        }
    }

    /// The particles of `f` as words (`FRAME_WORDS` each), to gather from the ranks.
    pub fn encode(f: &polydem_core::observer::FrameView<'_>) -> Vec<u64> {
        let mut w = Vec::with_capacity(f.ids.len() * FRAME_WORDS);
        for k in 0..f.ids.len() {
            let (p, v) = (f.position[k], f.velocity[k]);
            let o = f.angular_velocity.map_or(Vec3::zeros(), |a| a[k]);
            w.extend([f.ids[k], u64::from(f.phase[k]), f.diameter[k].to_bits()]);
            w.extend([p.x, p.y, p.z, v.x, v.y, v.z, o.x, o.y, o.z].map(f64::to_bits));
        }
        w
    }

    /// The frame of the particles in `words` (every rank's [`OwnedFrame::encode`],
    /// concatenated), sorted by id.
    pub fn decode(time: f64, step: u64, spin: bool, words: &[u64]) -> Self {
        let mut rows: Vec<&[u64]> = words.chunks_exact(FRAME_WORDS).collect();
        rows.sort_unstable_by_key(|r| r[0]);
        let f = |x: u64| f64::from_bits(x);
        let v3 = |r: &[u64], k: usize| Vec3::new(f(r[k]), f(r[k + 1]), f(r[k + 2]));
        Self {
            time,
            step,
            ids: rows.iter().map(|r| r[0]).collect(),
            phase: rows.iter().map(|r| r[1] as u32).collect(),
            diameter: rows.iter().map(|r| f(r[2])).collect(),
            position: rows.iter().map(|r| v3(r, 3)).collect(),
            velocity: rows.iter().map(|r| v3(r, 6)).collect(),
            angular_velocity: spin.then(|| rows.iter().map(|r| v3(r, 9)).collect()),
            walls: Vec::new(),
        }
    }
}

/// The sub-domain a solver runs in (see the module docs). The collectives are called by
/// every rank in the same order (the solver's decisions are the same on every rank); on one
/// rank they are the identity.
pub trait Domain: std::fmt::Debug + Send + Sync {
    /// The whole box, m: along a periodic axis its length is the period; along the others it
    /// is where the decomposition cuts (particles beyond it belong to the edge ranks).
    fn global_box(&self) -> (Vec3, Vec3);
    /// Which axes are periodic.
    fn periodic(&self) -> [bool; 3];
    /// Number of ranks (1: serial).
    fn ranks(&self) -> usize {
        1
    }
    /// This rank (0-based).
    fn rank(&self) -> usize {
        0
    }
    /// The rank that owns a centre at `p` (inside the periodic box along periodic axes).
    fn owner_of(&self, p: &Vec3) -> usize {
        let _ = p;
        0
    }
    /// Element-wise maximum over the ranks, in place.
    fn max_f64(&self, x: &mut [f64]) {
        let _ = x;
    }
    /// Element-wise minimum over the ranks, in place.
    fn min_f64(&self, x: &mut [f64]) {
        let _ = x;
    }
    /// Element-wise sum over the ranks, in place (exact).
    fn sum_i64(&self, x: &mut [i64]) {
        let _ = x;
    }
    /// Element-wise sum over the ranks, in place (exact).
    fn sum_u64(&self, x: &mut [u64]) {
        let _ = x;
    }
    /// At a rebuild: the owned particles (positions `pos`) that have passed a periodic face,
    /// each with the shift (± the period) that brings it back, appended to `out`.
    fn wrap(&mut self, pos: &[Vec3], out: &mut Vec<(u32, Vec3)>) {
        let (lo, hi) = self.global_box();
        let per = self.periodic();
        wrap_shifts(lo, hi, per, pos, out);
    }
    /// At a rebuild, after the wrap: send each record (a particle's whole state as words) to
    /// its rank; the records sent here, from every rank, in rank order.
    fn migrate(&mut self, out: Vec<(usize, Vec<u64>)>) -> Vec<Vec<u64>> {
        out.into_iter().map(|(_, w)| w).collect()
    }
    /// At a rebuild: the ghost layer of width `width` around the owned particles `src` (the
    /// ghost width: no listed pair reaches further), in `out`; the domain keeps what its
    /// [`Domain::forward`] needs.
    fn ghost_layer(&mut self, src: &GhostSource<'_>, width: f64, out: &mut GhostTable);
    /// Every step: fill the ghosts' entries of the packed arrays (after the owned particles)
    /// from their sources (`kp`, `kin` hold the owned particles first, fresh).
    fn forward(&mut self, owned: usize, kp: &mut [[f64; 4]], kin: &mut [Kin]);
    /// The frame gathered on rank 0 (None on the other ranks). `encoded`: this rank's
    /// particles ([`OwnedFrame::encode`]).
    fn gather_frame(&self, encoded: &[u64]) -> Option<Vec<u64>> {
        Some(encoded.to_vec())
    }
    /// Refuse a decomposition whose sub-domains are narrower than the ghost width `width`
    /// (the message names the rank count that would fit).
    fn check_width(&self, width: f64) -> Result<(), String> {
        let _ = width;
        Ok(())
    }
    /// Migrations so far that could not go to the neighbours alone and were exchanged
    /// among every rank (a particle had moved beyond them), the same count on every rank.
    fn migration_fallbacks(&self) -> u64 {
        0
    }
    /// At a rebuild: move the cut planes by the load `weight` of the owned particles at
    /// `pos` (summed over the ranks), keeping sub-domains at least `width` wide. True when
    /// a cut moved (particles then change owners through [`Domain::migrate`]).
    fn rebalance(&mut self, pos: &[Vec3], weight: &[u64], width: f64) -> bool {
        let _ = (pos, weight, width);
        false
    }
}

/// The wrap of [`Domain::wrap`] for a box `lo`..`hi` periodic along `per`.
pub fn wrap_shifts(lo: Vec3, hi: Vec3, per: [bool; 3], pos: &[Vec3], out: &mut Vec<(u32, Vec3)>) {
    for (i, p) in pos.iter().enumerate() {
        let mut s = Vec3::zeros();
        for k in 0..3 {
            if !per[k] {
                continue;
            }
            if p[k] < lo[k] {
                s[k] = hi[k] - lo[k];
            } else if p[k] >= hi[k] {
                s[k] = -(hi[k] - lo[k]);
            }
        }
        if s != Vec3::zeros() {
            out.push((i as u32, s));
        }
    }
}

/// The serial domain: one box, periodic along the chosen axes (images are ghosts).
#[derive(Debug, Clone)]
pub struct PeriodicDomain {
    b: PeriodicBox,
    period: Vec3,
    ghosts: Vec<Ghost>,
}

impl PeriodicDomain {
    /// The domain of `b` (checked by the solver: finite lo < hi).
    pub fn new(b: PeriodicBox) -> Self {
        Self {
            period: b.hi - b.lo,
            b,
            ghosts: Vec::new(),
        }
    }
}

/// `x + s`, or `x` itself where nothing is added (so a coordinate that is not shifted keeps
/// its bits, the sign of a zero included).
#[inline]
pub fn shifted(x: f64, s: f64) -> f64 {
    if s != 0.0 { x + s } else { x }
}

impl Domain for PeriodicDomain {
    fn global_box(&self) -> (Vec3, Vec3) {
        (self.b.lo, self.b.hi)
    }

    fn periodic(&self) -> [bool; 3] {
        self.b.periodic
    }

    fn ghost_layer(&mut self, src: &GhostSource<'_>, width: f64, out: &mut GhostTable) {
        out.clear();
        let g = &mut self.ghosts;
        g.clear();
        let n = src.pos.len();
        for k in 0..3 {
            if !self.b.periodic[k] {
                continue;
            }
            let (lo, hi, l) = (self.b.lo[k], self.b.hi[k], self.period[k]);
            // Owned particles, then the ghosts of the earlier axes (their coordinate along k
            // is their source's: earlier passes shift other axes only).
            let earlier = g.len();
            for c in 0..n + earlier {
                let (source, base) = if c < n {
                    (c as u32, Vec3::zeros())
                } else {
                    (g[c - n].source, g[c - n].shift)
                };
                let x = src.pos[source as usize][k];
                let mut push = |d: f64| {
                    let mut shift = base;
                    shift[k] = d;
                    g.push(Ghost { source, shift });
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
        for gh in g.iter() {
            out.push_image(src, gh.source as usize, gh.shift);
        }
    }

    fn forward(&mut self, owned: usize, kp: &mut [[f64; 4]], kin: &mut [Kin]) {
        let n = owned;
        for (g, gh) in self.ghosts.iter().enumerate() {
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
        let (id, r, h) = ([10, 11, 12], [0.01; 3], [0.0; 3]);
        let src = GhostSource {
            id: &id,
            pos: &pos,
            radius: &r,
            half_skin: &h,
        };
        let mut table = GhostTable::default();
        d.ghost_layer(&src, 0.1, &mut table);
        let g = d.ghosts.clone();
        for (k, gh) in g.iter().enumerate() {
            assert_eq!(table.id[k], id[gh.source as usize]);
            assert_eq!(table.pos[k], pos[gh.source as usize] + gh.shift);
        }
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
        d.forward(pos.len(), &mut kp, &mut kin);
        for (k, gh) in g.iter().enumerate() {
            let q = kp[pos.len() + k];
            let p = pos[gh.source as usize] + gh.shift;
            assert_eq!([q[0], q[1], q[2], q[3]], [p.x, p.y, p.z, 0.01]);
            assert_eq!(kin[pos.len() + k].m, kin[gh.source as usize].m);
        }
        // Exchange: only periodic axes wrap.
        let mut out = Vec::new();
        d.wrap(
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
