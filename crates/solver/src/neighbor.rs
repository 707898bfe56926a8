//! Neighbour search: a cell list feeding a Verlet (half) list with a skin.
//!
//! Pair ownership follows size, then the global id: particle `i` owns pair (i, j) when
//! r_j < r_i, or r_j = r_i and id_j > id_i. Nothing in the list depends on the particles' index
//! order (the input's order, the spatial sort, or on an MPI rank the local numbering): rows are
//! sorted by partner id, the reverse index by owner id, and springs are carried by ids. An owner searches only the cells within 2 r_i + skin of itself, so most particles
//! scan a 27-cell stencil and only the few big ones scan wider: the search is correct for any
//! diameter ratio (the reach follows the largest diameter actually present, recomputed at every
//! rebuild, so particles injected later that are bigger than any before are found; MFiX sizes
//! its grid before the inlet PSD is known) and its cost stays linear in N.
//!
//! The list holds every pair closer than r_i + r_j + h_i + h_j, where h_k is particle k's
//! half-skin; it is rebuilt when any particle has moved more than its own h_k since the last
//! build (then d_i + d_j ≤ h_i + h_j for every pair, so no pair left out can touch), or
//! particles were added. With one skin for all, h = skin/2. Pairs are stored in
//! CSR order (by owner, partners by id), with a reverse index (pairs by partner, owners by id) so
//! forces can be summed per particle in a fixed order: results depend neither on the number of
//! threads nor on the index order.
//!
//! Ghosts (periodic images, later a neighbour rank's particles) follow the `owned` particles in
//! the arrays a build reads; a pair is listed when at least one side is owned, in the same
//! orientation by (radius, id), so a pair across a periodic face appears once from each side.
//!
//! `cell_order` gives the particles in the same grid's cell order, for the solver's spatial sort
//! (`SolverConfig::sort_every`); `carry_history` carries the springs across it.

use polydem_core::Vec3;
use rayon::prelude::*;

/// A built half list.
#[derive(Debug, Clone, Default)]
pub(crate) struct PairList {
    /// CSR offsets by owner (len n + 1).
    pub start: Vec<u32>,
    /// Owner of each pair.
    pub pi: Vec<u32>,
    /// Partner of each pair.
    pub pj: Vec<u32>,
    /// Offsets of the reverse index by partner (len n + 1).
    pub rev_start: Vec<u32>,
    /// Each pair's slot in the reverse index: pairs grouped by partner (partner `j` owns slots
    /// `rev_start[j]..rev_start[j + 1]`), ascending owner id within a partner. The partner's
    /// share goes there, so each particle sums its shares as one contiguous run.
    pub rev_pos: Vec<u32>,
    /// The pair in each reverse-index slot (the inverse of `rev_pos`).
    pub rev_pair: Vec<u32>,
}

/// Whether the particle of id `idi` and radius `ri` owns its pair with (`idj`, `rj`): the
/// bigger one, or for equal radii the smaller id. Never true both ways, and independent of
/// where either sits in memory.
#[inline]
pub(crate) fn owns(idi: u64, idj: u64, ri: f64, rj: f64) -> bool {
    rj < ri || (rj == ri && idj > idi)
}

/// Indices `0..id.len()` in ascending id (the identity when the ids are already ascending).
fn by_id(id: &[u64]) -> Vec<u32> {
    let mut order: Vec<u32> = (0..id.len() as u32).collect();
    if !id.is_sorted() {
        order.sort_unstable_by_key(|&i| id[i as usize]);
    }
    order
}

/// Owners per work block of the build (fixed: the list does not depend on the threads).
const BUILD_BLOCK: usize = 128;

/// The cell grid of a build: cubes of the median particle's reach, 2 (r_med + h_min), over the
/// particles' bounding box, ordered x-major (cells along z contiguous).
struct Grid {
    lo: Vec3,
    inv_cell: f64,
    nd: [usize; 3],
}

impl Grid {
    fn new(pos: &[Vec3], radius: &[f64], h_min: f64) -> Self {
        let n = pos.len();
        let mut lo = Vec3::repeat(f64::INFINITY);
        let mut hi = Vec3::repeat(f64::NEG_INFINITY);
        for p in pos {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let mut rs: Vec<f64> = radius.to_vec();
        let k50 = rs.len() / 2;
        let (_, r50, _) = rs.select_nth_unstable_by(k50, f64::total_cmp);
        let r50 = *r50;
        let ext = hi - lo;
        let mut cell = 2.0 * (r50 + h_min);
        // Saturated per axis (far below usize::MAX, so the + 1 cannot wrap): the loop below
        // coarsens the cells until the grid is small.
        let dims = |c: f64| [0, 1, 2].map(|k| (ext[k] / c).floor().min(1e15) as usize + 1);
        let mut nd = dims(cell);
        // Bound the grid (a stray particle far away must not blow up memory; the prefix sum
        // over cells is then at most a few passes over the particles). Correctness does not
        // depend on the cell size.
        let max_cells = (64.0 * n as f64 + 4096.0).min(16_777_216.0);
        while (nd[0] as f64) * (nd[1] as f64) * (nd[2] as f64) > max_cells {
            cell *= 1.25;
            nd = dims(cell);
        }
        Self {
            lo,
            inv_cell: 1.0 / cell,
            nd,
        }
    }

    #[inline]
    fn coord(&self, x: f64, k: usize) -> usize {
        (((x - self.lo[k]) * self.inv_cell).floor().max(0.0) as usize).min(self.nd[k] - 1)
    }

    #[inline]
    fn lin(&self, c: [usize; 3]) -> usize {
        (c[0] * self.nd[1] + c[1]) * self.nd[2] + c[2]
    }

    /// Each particle's cell, and the CSR offsets of the cells (len cells + 1).
    fn bin(&self, pos: &[Vec3]) -> (Vec<u32>, Vec<u32>) {
        let cells: Vec<u32> = pos
            .par_iter()
            .map(|p| self.lin([self.coord(p.x, 0), self.coord(p.y, 1), self.coord(p.z, 2)]) as u32)
            .collect();
        let ncell = self.nd[0] * self.nd[1] * self.nd[2];
        let mut cell_start = vec![0u32; ncell + 1];
        for &c in &cells {
            cell_start[c as usize + 1] += 1;
        }
        for k in 0..ncell {
            cell_start[k + 1] += cell_start[k];
        }
        (cells, cell_start)
    }
}

/// Particle indices in cell order (by index within a cell), from [`Grid::bin`]'s output.
fn in_cell_order(cells: &[u32], cell_start: &[u32]) -> Vec<u32> {
    let mut fill = cell_start.to_vec();
    let mut order = vec![0u32; cells.len()];
    for (i, &c) in cells.iter().enumerate() {
        order[fill[c as usize] as usize] = i as u32;
        fill[c as usize] += 1;
    }
    order
}

/// The particles in the build's cell order (new index → old index; by index within a cell),
/// for a spatial sort: particles that are neighbours in space become neighbours in memory.
pub(crate) fn cell_order(pos: &[Vec3], radius: &[f64], half_skin: f64) -> Vec<u32> {
    if pos.is_empty() {
        return Vec::new();
    }
    let (cells, cell_start) = Grid::new(pos, radius, half_skin).bin(pos);
    in_cell_order(&cells, &cell_start)
}

/// Build the half list of all pairs closer than r_i + r_j + h_i + h_j, h the particles'
/// half-skins (all equal to skin/2 for a uniform skin), among particles `0..owned` and the
/// ghosts after them (pairs of two ghosts are left out). `id`: each particle's global id (a
/// ghost has its source's); no particle may reach two particles of one id.
///
/// The cell size is the reach of a median particle, 2 (r_med + h_min): an owner scans the cells
/// overlapping the box [p − R, p + R] of its own reach R = 2 r_i + 2h for a uniform skin (its
/// partners are no bigger than itself), so a typical owner scans a (2R + c)³ box — about 6 times the volume of
/// its reach sphere — whatever the largest diameter present, and a big owner scans further.
/// (Sizing cells from the largest particles makes every small owner scan their huge cells:
/// with the tutorial's 8 mm inlet particles over a bed of 2 mm ones that was 20 times the
/// volume and half of the run time.) Positions are copied into cell order first, so the scan
/// reads contiguous memory.
pub(crate) fn build(
    pos: &[Vec3],
    radius: &[f64],
    half_skin: &[f64],
    id: &[u64],
    owned: usize,
) -> PairList {
    let n = pos.len();
    debug_assert!(radius.len() == n && half_skin.len() == n && id.len() == n && owned <= n);
    if n == 0 {
        return PairList {
            start: vec![0],
            rev_start: vec![0],
            ..Default::default()
        };
    }
    let h_min = half_skin.iter().copied().fold(f64::INFINITY, f64::min);
    let grid = Grid::new(pos, radius, h_min);
    // An owner's partners are no bigger than itself, but one may carry a wider skin: the scan
    // reach of owner i is r_i + h_i + max{r_j + h_j : r_j ≤ r_i}, the last term bounded per
    // radius bin (a prefix maximum over bins of ascending radius; a bin's maximum covers its
    // members bigger than the owner too, which only widens the scan).
    const NBIN: usize = 256;
    let (r_lo, r_hi) = radius
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &r| {
            (a.min(r), b.max(r))
        });
    let bin_w = ((r_hi - r_lo) / NBIN as f64).max(f64::MIN_POSITIVE);
    let bin_of = |r: f64| (((r - r_lo) / bin_w) as usize).min(NBIN - 1);
    let mut reach_of_bin = [0.0f64; NBIN];
    for (&r, &h) in radius.iter().zip(half_skin) {
        let b = bin_of(r);
        reach_of_bin[b] = reach_of_bin[b].max(r + h);
    }
    for b in 1..NBIN {
        reach_of_bin[b] = reach_of_bin[b].max(reach_of_bin[b - 1]);
    }
    let (coord, lin) = (|x: f64, k: usize| grid.coord(x, k), |c| grid.lin(c));
    let (cells, cell_start) = grid.bin(pos);
    // Cell-ordered copies: index, position + radius packed, and half-skin.
    let sorted = in_cell_order(&cells, &cell_start);
    let packed: Vec<[f64; 4]> = sorted
        .iter()
        .map(|&i| {
            let (p, r) = (pos[i as usize], radius[i as usize]);
            [p.x, p.y, p.z, r]
        })
        .collect();
    let packed_h: Vec<f64> = sorted.iter().map(|&i| half_skin[i as usize]).collect();
    let nblocks = n.div_ceil(BUILD_BLOCK);
    // Per block: partners of each owner (sorted), and the owners' counts.
    let blocks: Vec<(Vec<u32>, Vec<u32>)> = (0..nblocks)
        .into_par_iter()
        .with_max_len(1)
        .map(|b| {
            let mut pj = Vec::new();
            let mut counts = Vec::with_capacity(BUILD_BLOCK);
            for i in b * BUILD_BLOCK..((b + 1) * BUILD_BLOCK).min(n) {
                let p = pos[i];
                let (ri, hi, idi) = (radius[i], half_skin[i], id[i]);
                // A ghost owner pairs with owned partners only.
                let ghost = i >= owned;
                let reach = ri + hi + reach_of_bin[bin_of(ri)];
                let first = pj.len();
                let (x0, x1) = (coord(p.x - reach, 0), coord(p.x + reach, 0));
                let (y0, y1) = (coord(p.y - reach, 1), coord(p.y + reach, 1));
                let (z0, z1) = (coord(p.z - reach, 2), coord(p.z + reach, 2));
                for ix in x0..=x1 {
                    for iy in y0..=y1 {
                        // Cells along z are contiguous in the cell order: one slice per row.
                        let a = cell_start[lin([ix, iy, z0])] as usize;
                        let e = cell_start[lin([ix, iy, z1]) + 1] as usize;
                        for ((q, &j), &hj) in
                            packed[a..e].iter().zip(&sorted[a..e]).zip(&packed_h[a..e])
                        {
                            let rj = q[3];
                            if !owns(idi, id[j as usize], ri, rj) || (ghost && j as usize >= owned)
                            {
                                continue;
                            }
                            let cut = ri + rj + hi + hj;
                            let (dx, dy, dz) = (q[0] - p.x, q[1] - p.y, q[2] - p.z);
                            if dx * dx + dy * dy + dz * dz < cut * cut {
                                pj.push(j);
                            }
                        }
                    }
                }
                pj[first..].sort_unstable_by_key(|&j| id[j as usize]);
                counts.push((pj.len() - first) as u32);
            }
            (pj, counts)
        })
        .collect();
    let total: usize = blocks.iter().map(|b| b.0.len()).sum();
    let mut start = Vec::with_capacity(n + 1);
    start.push(0u32);
    let mut pi = Vec::with_capacity(total);
    let mut pj = Vec::with_capacity(total);
    let mut i = 0u32;
    for (bj, counts) in &blocks {
        pj.extend_from_slice(bj);
        for &c in counts {
            pi.extend(std::iter::repeat_n(i, c as usize));
            start.push(start.last().copied().unwrap_or(0) + c);
            i += 1;
        }
    }
    let mut rev_start = vec![0u32; n + 1];
    for &j in &pj {
        rev_start[j as usize + 1] += 1;
    }
    for k in 0..n {
        rev_start[k + 1] += rev_start[k];
    }
    // Owners in id order fill each partner's run, so a run is in owner-id order.
    let mut fill = rev_start.clone();
    let mut rev_pos = vec![0u32; pj.len()];
    let mut rev_pair = vec![0u32; pj.len()];
    for i in by_id(id) {
        let i = i as usize;
        for p in start[i] as usize..start[i + 1] as usize {
            let j = pj[p] as usize;
            rev_pos[p] = fill[j];
            rev_pair[fill[j] as usize] = p as u32;
            fill[j] += 1;
        }
    }
    PairList {
        start,
        pi,
        pj,
        rev_start,
        rev_pos,
        rev_pair,
    }
}

/// A built list with the ids of the particles it indexes and how many of them are owned (the
/// rest are ghosts).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Listed<'a> {
    pub list: &'a PairList,
    pub id: &'a [u64],
    pub owned: usize,
}

/// Carry per-pair history from `old` to `new` by global ids: a pair in both keeps its springs,
/// new pairs start from `T::default()`. `new_of_old[i]` is old owned particle i's new index (the
/// identity unless the particles were renumbered; `u32::MAX` when it was removed); ghosts are found through their ids. Ownership
/// by (radius, id) never changes, so a spring never changes sign.
///
/// Each owned particle holds a copy of its pairs' springs, as LAMMPS' `fix_neigh_history` packs
/// them per atom: a new pair whose owner is owned takes the owner's copy (the old pair with
/// that owner owned and that partner id); a new pair with a ghost owner takes its owned
/// partner's copy (the old pair with that partner owned and that owner id). Without ghosts the
/// two copies are one spring. Only non-default values are carried.
pub(crate) fn carry_history<T>(
    old: Listed<'_>,
    old_hist: &[T],
    new: Listed<'_>,
    new_of_old: &[u32],
) -> Vec<T>
where
    T: Copy + Default + PartialEq,
{
    let (ol, nl) = (old.list, new.list);
    let mut h = vec![T::default(); nl.pj.len()];
    for (p, &v) in old_hist.iter().enumerate() {
        if v == T::default() {
            continue;
        }
        let (o, q) = (ol.pi[p] as usize, ol.pj[p] as usize);
        let (a, b) = (old.id[o], old.id[q]);
        if o < old.owned && new_of_old[o] != u32::MAX {
            // The owner's copy, to the pair of the same owner and partner id.
            let o2 = new_of_old[o] as usize;
            let (s, e) = (nl.start[o2] as usize, nl.start[o2 + 1] as usize);
            if let Ok(k) = nl.pj[s..e].binary_search_by_key(&b, |&j| new.id[j as usize]) {
                h[s + k] = v;
            }
        }
        if q < old.owned && new_of_old[q] != u32::MAX {
            // The partner's copy, to the pair of the same partner and owner id if that owner
            // is now a ghost.
            let q2 = new_of_old[q] as usize;
            let run = &nl.rev_pair[nl.rev_start[q2] as usize..nl.rev_start[q2 + 1] as usize];
            if let Ok(k) = run.binary_search_by_key(&a, |&r| new.id[nl.pi[r as usize] as usize]) {
                let r = run[k] as usize;
                if nl.pi[r] as usize >= new.owned {
                    h[r] = v;
                }
            }
        }
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;
    use polydem_core::rng::stream;
    use rand::RngExt as _;

    /// Pairs closer than r_i + r_j + h_i + h_j, by O(N²) search, sorted.
    fn brute(pos: &[Vec3], radius: &[f64], h: &[f64]) -> Vec<(u32, u32)> {
        let mut v = Vec::new();
        for i in 0..pos.len() {
            for j in 0..pos.len() {
                if i != j && owns(i as u64, j as u64, radius[i], radius[j]) {
                    let c = radius[i] + radius[j] + h[i] + h[j];
                    if (pos[i] - pos[j]).norm_squared() < c * c {
                        v.push((i as u32, j as u32));
                    }
                }
            }
        }
        v.sort_unstable();
        v
    }

    /// `n` spheres at random in a 30 mm box, radii 0.5–0.6 mm with every 20th `ratio` × 0.5 mm.
    fn random_box(rng: &mut impl rand::Rng, n: usize, ratio: f64) -> (Vec<Vec3>, Vec<f64>) {
        let mut pos = Vec::new();
        let mut rad = Vec::new();
        for k in 0..n {
            let r = if k % 20 == 0 {
                0.5e-3 * ratio
            } else {
                0.5e-3 * (1.0 + 0.2 * rng.random::<f64>())
            };
            rad.push(r);
            pos.push(
                Vec3::new(
                    rng.random::<f64>(),
                    rng.random::<f64>(),
                    rng.random::<f64>(),
                ) * 0.03,
            );
        }
        (pos, rad)
    }

    /// Ids equal to the indices.
    fn iota(n: usize) -> Vec<u64> {
        (0..n as u64).collect()
    }

    fn listed(l: &PairList) -> Vec<(u32, u32)> {
        let mut got: Vec<(u32, u32)> = l.pi.iter().zip(&l.pj).map(|(&a, &b)| (a, b)).collect();
        got.sort_unstable();
        got
    }

    #[test]
    fn cell_list_finds_exactly_the_brute_force_pairs_for_wide_size_ratios() {
        // Diameter ratios 1, 3, 10 and 30, random positions in a box: the list must equal the
        // O(N²) reference exactly (a missed pair is a missed contact).
        let mut rng = stream(11, "neighbor-test");
        for ratio in [1.0, 3.0, 10.0, 30.0] {
            let n = 600;
            let (pos, rad) = random_box(&mut rng, n, ratio);
            let h = vec![0.1e-3; n]; // skin 0.2 mm
            let l = build(&pos, &rad, &h, &iota(n), n);
            assert_eq!(listed(&l), brute(&pos, &rad, &h), "ratio {ratio}");
            // The reverse index gives every pair its own slot, inside its partner's run.
            let mut seen = vec![0u8; l.pj.len()];
            for (&slot, &j) in l.rev_pos.iter().zip(&l.pj) {
                seen[slot as usize] += 1;
                let run = l.rev_start[j as usize]..l.rev_start[j as usize + 1];
                assert!(
                    run.contains(&slot),
                    "slot {slot} outside partner {j}'s {run:?}"
                );
            }
            assert!(seen.iter().all(|&s| s == 1));
        }
    }

    #[test]
    fn per_particle_skins_find_exactly_the_brute_force_pairs() {
        // Half-skins from 1 to 8× the smallest, on particles of any size (big and fast, small
        // and fast, big and slow): the list must hold exactly the pairs closer than
        // r_i + r_j + h_i + h_j.
        let mut rng = stream(12, "neighbor-skin-test");
        for ratio in [1.0, 3.0, 10.0] {
            let n = 600;
            let (pos, rad) = random_box(&mut rng, n, ratio);
            let h: Vec<f64> = (0..n)
                .map(|k| {
                    if k % 7 == 0 {
                        0.1e-3 * (1.0 + 7.0 * rng.random::<f64>())
                    } else {
                        0.1e-3
                    }
                })
                .collect();
            assert_eq!(
                listed(&build(&pos, &rad, &h, &iota(n), n)),
                brute(&pos, &rad, &h),
                "ratio {ratio}"
            );
        }
    }

    #[test]
    fn history_is_carried_over_for_surviving_pairs() {
        let pos = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.5e-3, 0.0, 0.0),
            Vec3::new(3.0e-3, 0.0, 0.0),
        ];
        let rad = vec![1e-3; 3];
        let ids = iota(3);
        let a = build(&pos, &rad, &[0.5e-4; 3], &ids, 3);
        let hist: Vec<f64> = (0..a.pj.len()).map(|k| k as f64 + 100.0).collect();
        let mut pos2 = pos.clone();
        pos2[2].x = 10.0; // pair (1,2) breaks
        let b = build(&pos2, &rad, &[0.5e-4; 3], &ids, 3);
        let at = |list| Listed {
            list,
            id: &ids,
            owned: 3,
        };
        let h2 = carry_history(at(&a), &hist, at(&b), &[0, 1, 2]);
        assert_eq!(b.pj.len(), 1);
        assert_eq!(h2[0], hist[0]);
    }

    #[test]
    fn springs_follow_a_renumbering_by_id_and_keep_their_owner() {
        // Equal radii (ownership by id) and a random permutation of the particles, ids moving
        // with them. Each old pair's spring is a value unique to the pair and odd in its
        // orientation, g(a, b) = −g(b, a) (a, b: ids), so the carried list must hold
        // g(owner, partner) for every surviving pair and 0 for new ones; the owner is the
        // smaller id before and after, rows are in partner-id order and the reverse runs in
        // owner-id order.
        let mut rng = stream(11, "renumber");
        let (pos, _) = random_box(&mut rng, 1500, 1.0);
        let n = pos.len();
        let rad = vec![0.8e-3; n];
        let h = vec![0.1e-3; n];
        // Ids are not the indices: 7 k + 3 for index k.
        let id: Vec<u64> = (0..n as u64).map(|k| 7 * k + 3).collect();
        let g = |a: u64, b: u64| {
            let (lo, hi) = (a.min(b) as f64, a.max(b) as f64);
            let s = if a < b { 1.0 } else { -1.0 };
            Vec3::new(s * (lo * 1e4 + hi), s * lo, s * hi)
        };
        let old = build(&pos, &rad, &h, &id, n);
        let hist: Vec<Vec3> = (0..old.pj.len())
            .map(|p| g(id[old.pi[p] as usize], id[old.pj[p] as usize]))
            .collect();
        // new index k holds old particle order[k]; the new positions move a little.
        let mut order: Vec<u32> = (0..n as u32).collect();
        for k in (1..order.len()).rev() {
            order.swap(k, rng.random_range(0..=k));
        }
        let mut new_of_old = vec![0u32; n];
        for (k, &o) in order.iter().enumerate() {
            new_of_old[o as usize] = k as u32;
        }
        let id2: Vec<u64> = order.iter().map(|&o| id[o as usize]).collect();
        let pos2: Vec<Vec3> = order
            .iter()
            .map(|&o| {
                let d: [f64; 3] = rng.random();
                pos[o as usize] + Vec3::new(d[0] - 0.5, d[1] - 0.5, d[2] - 0.5) * 0.6e-3
            })
            .collect();
        let new = build(&pos2, &rad, &h, &id2, n);
        let carried = carry_history(
            Listed {
                list: &old,
                id: &id,
                owned: n,
            },
            &hist,
            Listed {
                list: &new,
                id: &id2,
                owned: n,
            },
            &new_of_old,
        );
        let old_pairs: std::collections::HashSet<(u64, u64)> = (0..old.pj.len())
            .map(|p| (id[old.pi[p] as usize], id[old.pj[p] as usize]))
            .collect();
        let (mut kept, mut fresh) = (0, 0);
        for p in 0..new.pj.len() {
            let (a, b) = (id2[new.pi[p] as usize], id2[new.pj[p] as usize]);
            assert!(a < b, "pair {a}-{b} owned by the larger id");
            assert!(!old_pairs.contains(&(b, a)), "pair {a}-{b} changed owner");
            if old_pairs.contains(&(a, b)) {
                assert_eq!(carried[p], g(a, b), "pair {a}-{b}");
                kept += 1;
            } else {
                assert_eq!(carried[p], Vec3::zeros());
                fresh += 1;
            }
        }
        assert!(kept > 300 && fresh > 50, "{kept} {fresh}");
        for i in 0..n {
            let row = &new.pj[new.start[i] as usize..new.start[i + 1] as usize];
            assert!(
                row.windows(2)
                    .all(|w| id2[w[0] as usize] < id2[w[1] as usize])
            );
            let run = &new.rev_pair[new.rev_start[i] as usize..new.rev_start[i + 1] as usize];
            assert!(run.windows(2).all(|w| {
                id2[new.pi[w[0] as usize] as usize] < id2[new.pi[w[1] as usize] as usize]
            }));
            for &r in run {
                assert_eq!(new.pj[r as usize] as usize, i);
            }
        }
    }

    #[test]
    fn cell_order_is_a_permutation_that_visits_cells_in_order() {
        let mut rng = stream(12, "cell-order");
        let (pos, rad) = random_box(&mut rng, 2000, 5.0);
        let order = cell_order(&pos, &rad, 0.1e-3);
        let mut seen = vec![false; pos.len()];
        for &o in &order {
            assert!(!seen[o as usize]);
            seen[o as usize] = true;
        }
        let grid = Grid::new(&pos, &rad, 0.1e-3);
        let (cells, _) = grid.bin(&pos);
        for w in order.windows(2) {
            let (a, b) = (w[0] as usize, w[1] as usize);
            assert!(cells[a] < cells[b] || (cells[a] == cells[b] && a < b));
        }
    }
}
