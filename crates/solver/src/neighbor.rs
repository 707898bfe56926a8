//! Neighbour search: a cell list feeding a Verlet (half) list with a skin.
//!
//! Pair ownership follows size: particle `i` owns pair (i, j) when r_j < r_i, or r_j = r_i and
//! j > i. An owner searches only the cells within 2 r_i + skin of itself, so most particles
//! scan a 27-cell stencil and only the few big ones scan wider: the search is correct for any
//! diameter ratio (the reach follows the largest diameter actually present, recomputed at every
//! rebuild, so particles injected later that are bigger than any before are found; MFiX sizes
//! its grid before the inlet PSD is known) and its cost stays linear in N.
//!
//! The list holds every pair closer than r_i + r_j + skin; it is rebuilt when any particle has
//! moved more than skin/2 since the last build, or particles were added. Pairs are stored in
//! CSR order (by owner, partners sorted), with a reverse index (pairs by partner) so forces can
//! be summed per particle in a fixed order: results do not depend on the number of threads.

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
    /// Pair indices grouped by partner, ascending within a partner.
    pub rev: Vec<u32>,
}

#[inline]
fn owns(i: usize, j: usize, ri: f64, rj: f64) -> bool {
    rj < ri || (rj == ri && j > i)
}

/// Build the half list of all pairs closer than r_i + r_j + skin.
pub(crate) fn build(pos: &[Vec3], radius: &[f64], skin: f64) -> PairList {
    let n = pos.len();
    if n == 0 {
        return PairList {
            start: vec![0],
            rev_start: vec![0],
            ..Default::default()
        };
    }
    let mut lo = Vec3::repeat(f64::INFINITY);
    let mut hi = Vec3::repeat(f64::NEG_INFINITY);
    for p in pos {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    // Cell size from the 95th-percentile radius: 95 % of the owners scan 27 cells and only the
    // largest few scan further (their reach 2r + skin sets how far), so wide size ratios cost
    // little and no pair is missed whatever the cell size.
    let mut rs: Vec<f64> = radius.to_vec();
    let k95 = ((rs.len() as f64 * 0.95) as usize).min(rs.len() - 1);
    let (_, r95, _) = rs.select_nth_unstable_by(k95, f64::total_cmp);
    let r95 = *r95;
    let ext = hi - lo;
    let mut cell = 2.0 * r95 + skin;
    let dims = |c: f64| [0, 1, 2].map(|k| (ext[k] / c).floor() as usize + 1);
    let mut nd = dims(cell);
    // Keep the grid at most a few cells per particle (a stray particle far away must not
    // blow up memory); correctness does not depend on the cell size.
    while (nd[0] as f64) * (nd[1] as f64) * (nd[2] as f64) > 4.0 * n as f64 + 64.0 {
        cell *= 1.25;
        nd = dims(cell);
    }
    let ncell = nd[0] * nd[1] * nd[2];
    let cell_coord = |p: &Vec3| -> [usize; 3] {
        [0, 1, 2].map(|k| (((p[k] - lo[k]) / cell).floor().max(0.0) as usize).min(nd[k] - 1))
    };
    let lin = |c: [usize; 3]| (c[0] * nd[1] + c[1]) * nd[2] + c[2];
    let cells: Vec<u32> = pos.par_iter().map(|p| lin(cell_coord(p)) as u32).collect();
    let mut cell_start = vec![0u32; ncell + 1];
    for &c in &cells {
        cell_start[c as usize + 1] += 1;
    }
    for k in 0..ncell {
        cell_start[k + 1] += cell_start[k];
    }
    let mut fill = cell_start.clone();
    let mut sorted = vec![0u32; n];
    for (i, &c) in cells.iter().enumerate() {
        sorted[fill[c as usize] as usize] = i as u32;
        fill[c as usize] += 1;
    }
    let lists: Vec<Vec<u32>> = (0..n)
        .into_par_iter()
        .map(|i| {
            let p = pos[i];
            let ri = radius[i];
            let reach = 2.0 * ri + skin;
            let k = (reach / cell - 1e-12).ceil().max(1.0) as isize;
            let c = cell_coord(&p);
            let mut out = Vec::new();
            let rng = |d: usize| {
                let a = (c[d] as isize - k).max(0) as usize;
                let b = ((c[d] as isize + k) as usize).min(nd[d] - 1);
                a..=b
            };
            for ix in rng(0) {
                for iy in rng(1) {
                    for iz in rng(2) {
                        let cc = lin([ix, iy, iz]);
                        for &j in &sorted[cell_start[cc] as usize..cell_start[cc + 1] as usize] {
                            let j = j as usize;
                            let rj = radius[j];
                            if j == i || !owns(i, j, ri, rj) {
                                continue;
                            }
                            let cut = ri + rj + skin;
                            if (pos[j] - p).norm_squared() < cut * cut {
                                out.push(j as u32);
                            }
                        }
                    }
                }
            }
            out.sort_unstable();
            out
        })
        .collect();
    let mut start = Vec::with_capacity(n + 1);
    start.push(0u32);
    let total: usize = lists.iter().map(Vec::len).sum();
    let mut pi = Vec::with_capacity(total);
    let mut pj = Vec::with_capacity(total);
    for (i, l) in lists.iter().enumerate() {
        pj.extend_from_slice(l);
        pi.extend(std::iter::repeat_n(i as u32, l.len()));
        start.push(pj.len() as u32);
    }
    let mut rev_start = vec![0u32; n + 1];
    for &j in &pj {
        rev_start[j as usize + 1] += 1;
    }
    for k in 0..n {
        rev_start[k + 1] += rev_start[k];
    }
    let mut fill = rev_start.clone();
    let mut rev = vec![0u32; pj.len()];
    for (p, &j) in pj.iter().enumerate() {
        rev[fill[j as usize] as usize] = p as u32;
        fill[j as usize] += 1;
    }
    PairList {
        start,
        pi,
        pj,
        rev_start,
        rev,
    }
}

/// Carry per-pair history from `old` to `new` (pairs present in both keep theirs; new pairs
/// start from `T::default()`). `old_to_new` maps old particle indices to new ones (`None`:
/// removed); it must preserve order.
pub(crate) fn carry_history<T: Copy + Default + Send + Sync>(
    old: &PairList,
    old_hist: &[T],
    new: &PairList,
    old_to_new: Option<&[Option<u32>]>,
) -> Vec<T> {
    let mut h = vec![T::default(); new.pj.len()];
    if old_hist.is_empty() {
        return h;
    }
    let n_old = old.start.len().saturating_sub(1);
    for oi in 0..n_old {
        let ni = match old_to_new {
            Some(m) => match m[oi] {
                Some(x) => x as usize,
                None => continue,
            },
            None => oi,
        };
        if ni + 1 >= new.start.len() {
            continue;
        }
        let (os, oe) = (old.start[oi] as usize, old.start[oi + 1] as usize);
        let (ns, ne) = (new.start[ni] as usize, new.start[ni + 1] as usize);
        let (mut a, mut b) = (os, ns);
        while a < oe && b < ne {
            let oj = match old_to_new {
                Some(m) => match m[old.pj[a] as usize] {
                    Some(x) => x,
                    None => {
                        a += 1;
                        continue;
                    }
                },
                None => old.pj[a],
            };
            let nj = new.pj[b];
            match oj.cmp(&nj) {
                std::cmp::Ordering::Less => a += 1,
                std::cmp::Ordering::Greater => b += 1,
                std::cmp::Ordering::Equal => {
                    h[b] = old_hist[a];
                    a += 1;
                    b += 1;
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

    fn brute(pos: &[Vec3], radius: &[f64], skin: f64) -> Vec<(u32, u32)> {
        let mut v = Vec::new();
        for i in 0..pos.len() {
            for j in 0..pos.len() {
                if i != j && owns(i, j, radius[i], radius[j]) {
                    let c = radius[i] + radius[j] + skin;
                    if (pos[i] - pos[j]).norm_squared() < c * c {
                        v.push((i as u32, j as u32));
                    }
                }
            }
        }
        v.sort_unstable();
        v
    }

    #[test]
    fn cell_list_finds_exactly_the_brute_force_pairs_for_wide_size_ratios() {
        // Diameter ratios 1, 3, 10 and 30, random positions in a box: the list must equal the
        // O(N²) reference exactly (a missed pair is a missed contact).
        let mut rng = stream(11, "neighbor-test");
        for ratio in [1.0, 3.0, 10.0, 30.0] {
            let n = 600;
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
            let skin = 0.2e-3;
            let l = build(&pos, &rad, skin);
            let got: Vec<(u32, u32)> = l.pi.iter().zip(&l.pj).map(|(&a, &b)| (a, b)).collect();
            let mut got_sorted = got.clone();
            got_sorted.sort_unstable();
            assert_eq!(got_sorted, brute(&pos, &rad, skin), "ratio {ratio}");
            // Reverse index covers every pair once.
            let mut seen = vec![0u8; l.pj.len()];
            for &p in &l.rev {
                seen[p as usize] += 1;
            }
            assert!(seen.iter().all(|&s| s == 1));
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
        let a = build(&pos, &rad, 1e-4);
        let hist: Vec<u32> = (0..a.pj.len() as u32).map(|k| k + 100).collect();
        let mut pos2 = pos.clone();
        pos2[2].x = 10.0; // pair (1,2) breaks
        let b = build(&pos2, &rad, 1e-4);
        let h2 = carry_history(&a, &hist, &b, None);
        assert_eq!(b.pj.len(), 1);
        assert_eq!(h2[0], hist[0]);
    }
}
