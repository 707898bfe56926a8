//! The bin grid of a mesh wall: a uniform grid over the mesh's bounds (48 bins along its
//! longest side, at most 4096 per axis), each bin listing the triangles passing through it.
//! It gives the candidate triangles near a sphere when the neighbour lists are rebuilt.

use polydem_core::Vec3;

use super::closest_point_on_triangle;

/// Triangles per bin (CSR: `tris[start[c]..start[c + 1]]` for bin `c = (ix·n_y + iy)·n_z + iz`).
#[derive(Debug, Clone)]
pub(crate) struct BinGrid {
    lo: Vec3,
    h: f64,
    n: [usize; 3],
    start: Vec<u32>,
    tris: Vec<u32>,
}

impl BinGrid {
    /// The grid over `verts` (all of them, used or not) with the triangles `tris`.
    pub fn new(verts: &[Vec3], tris: &[[u32; 3]]) -> BinGrid {
        let mut lo = Vec3::repeat(f64::INFINITY);
        let mut hi = Vec3::repeat(f64::NEG_INFINITY);
        for v in verts {
            lo = lo.inf(v);
            hi = hi.sup(v);
        }
        let ext = hi - lo;
        let h = (ext.max() / 48.0).max(1e-12);
        let grid_n = [0, 1, 2].map(|k| ((ext[k] / h).floor() as usize + 1).min(4096));
        let ncell = grid_n[0] * grid_n[1] * grid_n[2];
        let cell_of = |x: f64, k: usize| -> usize {
            (((x - lo[k]) / h).floor().max(0.0) as usize).min(grid_n[k] - 1)
        };
        let mut per_cell: Vec<Vec<u32>> = vec![Vec::new(); ncell];
        for (ti, t) in tris.iter().enumerate() {
            let (a, b, c) = (
                verts[t[0] as usize],
                verts[t[1] as usize],
                verts[t[2] as usize],
            );
            let tlo = a.inf(&b).inf(&c);
            let thi = a.sup(&b).sup(&c);
            // Only the bins the triangle passes through (its centre within the half-diagonal):
            // a slanted sliver's bounding box covers many bins it never touches, and every
            // particle in those would test it.
            let half_diag = 0.5 * h * 3f64.sqrt() * (1.0 + 1e-9) + 1e-12;
            for ix in cell_of(tlo.x, 0)..=cell_of(thi.x, 0) {
                for iy in cell_of(tlo.y, 1)..=cell_of(thi.y, 1) {
                    for iz in cell_of(tlo.z, 2)..=cell_of(thi.z, 2) {
                        let centre =
                            lo + Vec3::new(ix as f64 + 0.5, iy as f64 + 0.5, iz as f64 + 0.5) * h;
                        let (q, _) = closest_point_on_triangle(&centre, &a, &b, &c);
                        if (q - centre).norm() <= half_diag {
                            per_cell[(ix * grid_n[1] + iy) * grid_n[2] + iz].push(ti as u32);
                        }
                    }
                }
            }
        }
        let mut bin_start = Vec::with_capacity(ncell + 1);
        let mut bin_tris = Vec::new();
        bin_start.push(0);
        for c in per_cell {
            bin_tris.extend(c);
            bin_start.push(bin_tris.len() as u32);
        }
        BinGrid {
            lo,
            h,
            n: grid_n,
            start: bin_start,
            tris: bin_tris,
        }
    }

    /// Append to `out` the triangles of every bin the box of half-width `r` around `p`
    /// touches (unsorted, with repeats).
    #[inline]
    pub fn gather(&self, p: &Vec3, r: f64, out: &mut Vec<u32>) {
        let h = self.h;
        let rng = |k: usize| -> Option<(usize, usize)> {
            let a = ((p[k] - r - self.lo[k]) / h).floor();
            let b = ((p[k] + r - self.lo[k]) / h).floor();
            let n = self.n[k] as f64;
            if b < 0.0 || a >= n {
                return None;
            }
            Some((a.max(0.0) as usize, (b.min(n - 1.0)) as usize))
        };
        let (Some((x0, x1)), Some((y0, y1)), Some((z0, z1))) = (rng(0), rng(1), rng(2)) else {
            return;
        };
        for ix in x0..=x1 {
            for iy in y0..=y1 {
                for iz in z0..=z1 {
                    let c = (ix * self.n[1] + iy) * self.n[2] + iz;
                    out.extend_from_slice(
                        &self.tris[self.start[c] as usize..self.start[c + 1] as usize],
                    );
                }
            }
        }
    }
}
