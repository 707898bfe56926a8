//! The brick of sub-domains: how a box is cut among ranks (no MPI here, so it is tested
//! without ranks). Rank r has coordinates (cx, cy, cz), x-major: r = (cx·py + cy)·pz + cz.
//! Along each axis, slab c owns [cut_c, cut_{c+1}); along an axis that is not periodic the
//! first and last slabs reach to −∞ and +∞ (a particle beyond the box stays with its edge
//! rank), along a periodic one the wrap keeps every centre in [lo, hi).

use polydem_core::Vec3;
use polydem_solver::domain::{AXES, shifted};

/// The cut planes of a brick of ranks over a box.
#[derive(Debug, Clone, PartialEq)]
pub struct Brick {
    /// Low corner, m.
    pub lo: Vec3,
    /// High corner, m.
    pub hi: Vec3,
    /// Which axes are periodic.
    pub periodic: [bool; 3],
    /// Ranks along each axis.
    pub dims: [usize; 3],
    /// Cut positions along each axis: `dims[k] + 1` of them, from `lo[k]` to `hi[k]`.
    pub cuts: [Vec<f64>; 3],
}

impl Brick {
    /// `ranks` sub-domains over `lo`..`hi`: the factorisation whose sub-domains have the
    /// least surface (the least ghost volume), cut evenly.
    pub fn new(lo: Vec3, hi: Vec3, periodic: [bool; 3], ranks: usize) -> Self {
        let dims = Self::dims_for(hi - lo, ranks);
        let cuts = [0, 1, 2].map(|k| {
            (0..=dims[k])
                .map(|c| {
                    if c == dims[k] {
                        hi[k]
                    } else {
                        lo[k] + (hi[k] - lo[k]) * (c as f64 / dims[k] as f64)
                    }
                })
                .collect()
        });
        Self {
            lo,
            hi,
            periodic,
            dims,
            cuts,
        }
    }

    /// The factorisation px·py·pz = `ranks` of least sub-domain surface for a box of
    /// extents `e` (ties: the first in x-major order).
    pub fn dims_for(e: Vec3, ranks: usize) -> [usize; 3] {
        let mut best = ([ranks, 1, 1], f64::INFINITY);
        for px in 1..=ranks {
            if !ranks.is_multiple_of(px) {
                continue;
            }
            for py in 1..=ranks / px {
                if !(ranks / px).is_multiple_of(py) {
                    continue;
                }
                let pz = ranks / px / py;
                let (a, b, c) = (e.x / px as f64, e.y / py as f64, e.z / pz as f64);
                let surface = a * b + b * c + a * c;
                if surface < best.1 {
                    best = ([px, py, pz], surface);
                }
            }
        }
        best.0
    }

    /// Number of ranks.
    pub fn ranks(&self) -> usize {
        self.dims.iter().product()
    }

    /// The rank at coordinates `c`.
    pub fn rank_of(&self, c: [usize; 3]) -> usize {
        (c[0] * self.dims[1] + c[1]) * self.dims[2] + c[2]
    }

    /// The coordinates of rank `r`.
    pub fn coords_of(&self, r: usize) -> [usize; 3] {
        let z = r % self.dims[2];
        let y = (r / self.dims[2]) % self.dims[1];
        [r / (self.dims[1] * self.dims[2]), y, z]
    }

    /// The slab along axis `k` that owns coordinate `x`.
    pub fn slab(&self, k: usize, x: f64) -> usize {
        let c = &self.cuts[k];
        // The last cut not above x, among the inner ones.
        (1..self.dims[k]).take_while(|&s| c[s] <= x).count()
    }

    /// The rank that owns a centre at `p`.
    pub fn owner_of(&self, p: &Vec3) -> usize {
        self.rank_of([0, 1, 2].map(|k| self.slab(k, p[k])))
    }

    /// Whether slab `c` along axis `k`, widened by `w` on both sides, holds `x` (the edge
    /// slabs of an axis that is not periodic reach to infinity).
    fn near(&self, k: usize, c: usize, x: f64, w: f64) -> bool {
        let open = !self.periodic[k];
        let lo_ok = (open && c == 0) || x >= self.cuts[k][c] - w;
        let hi_ok = (open && c + 1 == self.dims[k]) || x < self.cuts[k][c + 1] + w;
        lo_ok && hi_ok
    }

    /// Where a particle at `p` owned by rank `me` has ghosts for a ghost width `w`: each
    /// (rank, shift) whose widened sub-domain holds `p + shift`, but (me, 0) itself. The
    /// periodic images are those of the serial box: +L when x < lo + w, −L when
    /// x ≥ hi − w (the same comparisons, so one rank gives the serial run's ghosts).
    pub fn ghost_targets(&self, p: &Vec3, me: usize, w: f64, out: &mut Vec<(usize, Vec3)>) {
        out.clear();
        // Per axis: (slab, shift along it).
        let mut per_axis: [Vec<(usize, f64)>; 3] = Default::default();
        for k in 0..3 {
            let x = p[k];
            let l = self.hi[k] - self.lo[k];
            let mut shifts = vec![0.0];
            if self.periodic[k] {
                if x < self.lo[k] + w {
                    shifts.push(l);
                }
                if x >= self.hi[k] - w {
                    shifts.push(-l);
                }
            }
            for s in shifts {
                let xs = shifted(x, s);
                for c in 0..self.dims[k] {
                    // Along a periodic axis an image goes to every slab it is near, even
                    // when the owner's slab is the only one (its own image).
                    if self.near(k, c, xs, w) {
                        per_axis[k].push((c, s));
                    }
                }
            }
        }
        for &(cx, sx) in &per_axis[0] {
            for &(cy, sy) in &per_axis[1] {
                for &(cz, sz) in &per_axis[2] {
                    let r = self.rank_of([cx, cy, cz]);
                    let s = Vec3::new(sx, sy, sz);
                    if r == me && s == Vec3::zeros() {
                        continue;
                    }
                    out.push((r, s));
                }
            }
        }
    }

    /// The ranks that exchange ghosts with rank `me` for a ghost width `w` (itself
    /// included, for its periodic images): those whose slabs are within 2w of its own along
    /// every axis, across a periodic face too. The relation is symmetric by construction
    /// (each pair of slabs is measured in one order), so every pair of ranks agrees on it,
    /// and it holds every rank [`Brick::ghost_targets`] can name.
    pub fn peers(&self, me: usize, w: f64) -> Vec<usize> {
        let c = self.coords_of(me);
        let near = |k: usize, a: usize| -> bool {
            let (i, j) = (a.min(c[k]), a.max(c[k]));
            let cut = &self.cuts[k];
            let (lo_i, hi_i, lo_j, hi_j) = (cut[i], cut[i + 1], cut[j], cut[j + 1]);
            // Slabs in order: j is above i, so the gap is lo_j − hi_i; across the periodic
            // face, i sits one period above j.
            let direct = lo_j - hi_i;
            let l = self.hi[k] - self.lo[k];
            let across = if self.periodic[k] {
                (lo_i + l) - hi_j
            } else {
                f64::INFINITY
            };
            direct.min(across) < 2.0 * w
        };
        self.ranks_where(&near)
    }

    /// The ranks whose slab a along every axis k satisfies `f(k, a)`, ascending.
    fn ranks_where(&self, f: &dyn Fn(usize, usize) -> bool) -> Vec<usize> {
        let along: [Vec<usize>; 3] =
            [0, 1, 2].map(|k| (0..self.dims[k]).filter(|&a| f(k, a)).collect());
        let mut out = Vec::new();
        for &x in &along[0] {
            for &y in &along[1] {
                for &z in &along[2] {
                    out.push(self.rank_of([x, y, z]));
                }
            }
        }
        out.sort_unstable();
        out
    }

    /// Whether new slab `a` (of `self`) along axis `k` meets old slab `c` (of `old`)
    /// widened by `w`, directly or one period away along a periodic axis (the wrap moves a
    /// centre by one period); the edge slabs of an open axis reach to infinity.
    fn meets(&self, old: &Brick, k: usize, a: usize, c: usize, w: f64) -> bool {
        let open = !self.periodic[k];
        let last = self.dims[k] - 1;
        let edge = |s: usize, lo: bool| open && if lo { s == 0 } else { s == last };
        let (n_lo, n_hi) = (
            if edge(a, true) {
                f64::NEG_INFINITY
            } else {
                self.cuts[k][a]
            },
            if edge(a, false) {
                f64::INFINITY
            } else {
                self.cuts[k][a + 1]
            },
        );
        let (o_lo, o_hi) = (
            if edge(c, true) {
                f64::NEG_INFINITY
            } else {
                old.cuts[k][c] - w
            },
            if edge(c, false) {
                f64::INFINITY
            } else {
                old.cuts[k][c + 1] + w
            },
        );
        let l = self.hi[k] - self.lo[k];
        let shifts: &[f64] = if open { &[0.0] } else { &[0.0, l, -l] };
        shifts.iter().any(|&s| n_lo < o_hi + s && o_lo + s < n_hi)
    }

    /// The ranks a rebuild's migration exchanges with, for rank `me`, when the cuts were
    /// `old` at the last rebuild and are `self`'s now: a particle it owned then sits in its
    /// old sub-domain, and one that has moved less than `w` beyond it lies in the new
    /// sub-domain of a rank whose new slabs meet its old ones widened by `w` along every
    /// axis. Returns (the ranks it sends to, the ranks it receives from), ascending (itself
    /// among them unless the cuts moved past its old slab); rank q is in `me`'s first list
    /// exactly when `me` is in q's second, so every
    /// message sent is awaited. Neither list grows with the rank count, only with how far
    /// the cuts moved.
    pub fn migration_peers(&self, old: &Brick, me: usize, w: f64) -> (Vec<usize>, Vec<usize>) {
        let c = self.coords_of(me);
        let to = self.ranks_where(&|k, a| self.meets(old, k, a, c[k], w));
        let from = self.ranks_where(&|k, a| self.meets(old, k, c[k], a, w));
        (to, from)
    }

    /// Refuse slabs narrower than the ghost width `w`, naming the largest rank count along
    /// that axis that fits.
    #[allow(clippy::needless_range_loop)] // k indexes dims, cuts, lo, hi and AXES alike
    pub fn check_width(&self, w: f64) -> Result<(), String> {
        for k in 0..3 {
            if self.dims[k] < 2 {
                continue;
            }
            let c = &self.cuts[k];
            if let Some(s) = (0..self.dims[k]).find(|&s| !(c[s + 1] - c[s] >= w)) {
                let l = self.hi[k] - self.lo[k];
                // The most even slabs at least w wide.
                let fit = (2..=self.dims[k])
                    .take_while(|&p| l / p as f64 >= w)
                    .last()
                    .unwrap_or(1);
                return Err(format!(
                    "{} ranks cut the {} axis ({} m from {} to {} m) into {} slabs; slab {s} \
                     is {} m wide, narrower than the ghost width {w} m (largest diameter + \
                     skin): at most {fit} ranks fit along {} (run fewer ranks, e.g. mpirun \
                     -np {})",
                    self.ranks(),
                    AXES[k],
                    l,
                    self.lo[k],
                    self.hi[k],
                    self.dims[k],
                    c[s + 1] - c[s],
                    AXES[k],
                    self.ranks() / self.dims[k] * fit.min(self.dims[k]),
                ));
            }
        }
        Ok(())
    }

    /// Move the cuts along each axis with more than one slab so that each slab holds an
    /// equal share of the load: `hist[k]` is the load in `bins` equal bins over
    /// [lo, hi] along axis k (summed over every rank, so every rank moves the same cuts).
    /// Slabs stay at least `w` wide. True when a cut moved.
    #[allow(clippy::needless_range_loop)] // k indexes dims, cuts, lo, hi and hist alike
    pub fn balance(&mut self, hist: &[Vec<u64>; 3], w: f64) -> bool {
        let mut moved = false;
        for k in 0..3 {
            let p = self.dims[k];
            if p < 2 {
                continue;
            }
            let h = &hist[k];
            let total: u64 = h.iter().sum();
            if total == 0 {
                continue;
            }
            let (lo, hi) = (self.lo[k], self.hi[k]);
            let bw = (hi - lo) / h.len() as f64;
            let mut cuts = vec![lo];
            let mut acc = 0u64;
            let mut b = 0usize;
            for s in 1..p {
                // The first bin edge where the load so far reaches s/p of the total.
                let target = (total as u128 * s as u128).div_ceil(p as u128) as u64;
                while b < h.len() && acc + h[b] <= target {
                    acc += h[b];
                    b += 1;
                }
                let prev = *cuts.last().unwrap_or(&lo);
                let room = hi - (p - s) as f64 * w;
                let x = (lo + bw * b as f64).max(prev + w).min(room);
                cuts.push(x);
            }
            cuts.push(hi);
            // Rounding may leave a clamped slab an ulp under w: widen it, and keep the old
            // cuts when the slabs cannot all be w wide (the load then stays as it is).
            for s in 1..p {
                while cuts[s] - cuts[s - 1] < w && cuts[s] < hi {
                    cuts[s] = cuts[s].next_up();
                }
            }
            if (0..p).any(|s| !(cuts[s + 1] - cuts[s] >= w)) {
                continue;
            }
            if cuts != self.cuts[k] {
                self.cuts[k] = cuts;
                moved = true;
            }
        }
        moved
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranks_and_coordinates_round_trip_and_owners_partition_space() {
        let b = Brick::new(
            Vec3::zeros(),
            Vec3::new(4.0, 2.0, 1.0),
            [true, false, false],
            4,
        );
        // A flat box is cut along its long axes.
        assert_eq!(b.dims, [2, 2, 1]);
        for r in 0..4 {
            assert_eq!(b.rank_of(b.coords_of(r)), r);
        }
        assert_eq!(b.owner_of(&Vec3::new(0.1, 0.1, 0.5)), 0);
        assert_eq!(b.owner_of(&Vec3::new(3.9, 1.9, 0.5)), 3);
        // Beyond the box along an open axis: the edge rank.
        assert_eq!(b.owner_of(&Vec3::new(0.1, 7.0, -3.0)), 1);
        // A cut belongs to the slab above it.
        assert_eq!(b.owner_of(&Vec3::new(2.0, 0.5, 0.5)), 2);
    }

    #[test]
    fn one_rank_has_the_serial_periodic_images() {
        let b = Brick::new(
            Vec3::zeros(),
            Vec3::new(1.0, 1.0, 1.0),
            [true, true, false],
            1,
        );
        let mut out = Vec::new();
        b.ghost_targets(&Vec3::new(0.05, 0.05, 0.05), 0, 0.1, &mut out);
        let mut s: Vec<[f64; 3]> = out.iter().map(|(_, s)| [s.x, s.y, s.z]).collect();
        s.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(s, vec![[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]);
        b.ghost_targets(&Vec3::new(0.5, 0.5, 0.05), 0, 0.1, &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn two_ranks_along_a_periodic_axis_see_each_other_across_both_faces() {
        let b = Brick::new(
            Vec3::zeros(),
            Vec3::new(2.0, 1.0, 1.0),
            [true, false, false],
            2,
        );
        assert_eq!(b.dims, [2, 1, 1]);
        let mut out = Vec::new();
        // Rank 0's particle near x = 0: rank 1 sees it shifted by +2 (across the periodic
        // face) and not unshifted (it is 0.95 m from rank 1's box).
        b.ghost_targets(&Vec3::new(0.05, 0.5, 0.5), 0, 0.1, &mut out);
        assert_eq!(out, vec![(1, Vec3::new(2.0, 0.0, 0.0))]);
        // Near the cut at x = 1: rank 1 sees it as it is.
        b.ghost_targets(&Vec3::new(0.95, 0.5, 0.5), 0, 0.1, &mut out);
        assert_eq!(out, vec![(1, Vec3::zeros())]);
    }

    #[test]
    fn peers_are_symmetric_and_hold_every_ghost_target() {
        for (per, ranks) in [
            ([true, true, false], 8),
            ([false, true, true], 12),
            ([true; 3], 27),
        ] {
            let mut b = Brick::new(Vec3::zeros(), Vec3::new(1.0, 0.7, 0.4), per, ranks);
            // Uneven cuts, as the balancer leaves them.
            for k in 0..3 {
                let p = b.dims[k];
                for c in 1..p {
                    let u = c as f64 / p as f64;
                    b.cuts[k][c] = b.lo[k] + (b.hi[k] - b.lo[k]) * u * u;
                }
            }
            let w = 0.02;
            let peers: Vec<Vec<usize>> = (0..ranks).map(|r| b.peers(r, w)).collect();
            for a in 0..ranks {
                assert!(peers[a].contains(&a));
                for &q in &peers[a] {
                    assert!(peers[q].contains(&a), "{a} ↔ {q} in {:?}", b.dims);
                }
            }
            let mut out = Vec::new();
            let mut rng = 12345u64;
            for _ in 0..2000 {
                let mut u = || {
                    rng = rng
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    (rng >> 11) as f64 / (1u64 << 53) as f64
                };
                let p = Vec3::new(u(), 0.7 * u(), 0.4 * u());
                let me = b.owner_of(&p);
                b.ghost_targets(&p, me, w, &mut out);
                for (r, _) in &out {
                    assert!(peers[me].contains(r), "{p:?}: {me} → {r}");
                }
            }
        }
    }

    #[test]
    fn migration_peers_agree_and_hold_every_new_owner_within_the_margin() {
        for (per, ranks) in [
            ([false; 3], 8),
            ([true, true, false], 12),
            ([true; 3], 27),
            ([false, false, true], 2),
        ] {
            let old = Brick::new(Vec3::zeros(), Vec3::new(1.0, 0.7, 0.4), per, ranks);
            // The balancer moved the cuts (by more than a slab's width in places).
            let mut new = old.clone();
            for k in 0..3 {
                let p = new.dims[k];
                for c in 1..p {
                    let u = c as f64 / p as f64;
                    new.cuts[k][c] = new.lo[k] + (new.hi[k] - new.lo[k]) * u * u * u;
                }
            }
            let w = 0.02;
            let peers: Vec<_> = (0..ranks)
                .map(|r| new.migration_peers(&old, r, w))
                .collect();
            for a in 0..ranks {
                let (to, from) = old.migration_peers(&old, a, w);
                assert!(to.contains(&a) && from.contains(&a) && to == from);
                for q in 0..ranks {
                    assert_eq!(
                        peers[a].0.contains(&q),
                        peers[q].1.contains(&a),
                        "{a} → {q}"
                    );
                }
            }
            // Unmoved cuts: the neighbours (and the ranks across periodic faces) only.
            let (to, _) = old.migration_peers(&old, 0, w);
            let d = old.dims.map(|n| n.min(3));
            assert!(to.len() <= d[0] * d[1] * d[2], "{to:?}");
            let mut rng = 99u64;
            let mut u = || {
                rng = rng
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (rng >> 11) as f64 / (1u64 << 53) as f64
            };
            for _ in 0..5000 {
                let p = Vec3::new(u(), 0.7 * u(), 0.4 * u());
                let me = old.owner_of(&p);
                // Moved by less than w along each axis, then wrapped as the solver does.
                let mut q = p + Vec3::new(u() - 0.5, u() - 0.5, u() - 0.5) * (1.9 * w);
                for k in 0..3 {
                    let l = old.hi[k] - old.lo[k];
                    if per[k] && q[k] < old.lo[k] {
                        q[k] += l;
                    } else if per[k] && q[k] >= old.hi[k] {
                        q[k] -= l;
                    }
                }
                let to = new.owner_of(&q);
                assert!(peers[me].0.contains(&to), "{p:?} → {q:?}: {me} → {to}");
            }
        }
    }

    #[test]
    fn narrow_slabs_are_refused_with_the_count_that_fits() {
        let b = Brick::new(Vec3::zeros(), Vec3::new(0.3, 0.1, 0.1), [false; 3], 4);
        assert_eq!(b.dims, [4, 1, 1]);
        let e = b.check_width(0.09).unwrap_err();
        assert!(e.contains("at most 3 ranks fit along x"), "{e}");
        assert!(b.check_width(0.05).is_ok());
    }

    #[test]
    fn balancing_puts_equal_loads_in_each_slab() {
        let mut b = Brick::new(Vec3::zeros(), Vec3::new(1.0, 1.0, 1.0), [false; 3], 2);
        // x-cut: all the load in the first quarter.
        let mut hx = vec![0u64; 100];
        for v in hx.iter_mut().take(25) {
            *v = 4;
        }
        let hist = [hx, vec![0; 100], vec![0; 100]];
        let k = b.dims.iter().position(|&d| d == 2).unwrap();
        let mut h: [Vec<u64>; 3] = [vec![0; 100], vec![0; 100], vec![0; 100]];
        h[k] = hist[0].clone();
        assert!(b.balance(&h, 0.01));
        assert!((b.cuts[k][1] - 0.125).abs() < 0.011, "{:?}", b.cuts[k]);
        // Again: nothing moves.
        assert!(!b.balance(&h, 0.01));
    }
}
