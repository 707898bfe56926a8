//! The zero level set of a sampled function as a triangle mesh: marching tetrahedra on a
//! regular grid of samples (each cell cut into six tetrahedra around its main diagonal, so
//! neighbouring cells share their faces' triangulation and the surface has no cracks).
//!
//! MFiX's GUI samples its implicit shapes on such a grid (`sample_implicit`: VTK's sampled
//! function and contour filter, a marching-cubes variant); the surface here passes through
//! the same crossing points on the grid's edges, its triangles are cut differently inside a
//! cell. Each triangle faces the inside (f < 0): the fluid of a GUI implicit shape.

use std::collections::HashMap;

use polydem_core::MeshData;

/// A regular grid of samples: `n` points per axis from `lo` to `hi` (both included).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// Low corner, m.
    pub lo: [f64; 3],
    /// High corner, m.
    pub hi: [f64; 3],
    /// Samples per axis (≥ 2).
    pub n: [usize; 3],
}

impl Grid {
    /// The sample point (i, j, k).
    pub fn point(&self, i: [usize; 3]) -> [f64; 3] {
        let mut p = [0.0; 3];
        for a in 0..3 {
            let t = i[a] as f64 / (self.n[a] - 1) as f64;
            p[a] = self.lo[a] + t * (self.hi[a] - self.lo[a]);
        }
        p
    }
}

/// The six tetrahedra of a cell, as corner numbers (bit 0: +x, bit 1: +y, bit 2: +z), all
/// around the diagonal 0–7.
const TETS: [[usize; 4]; 6] = [
    [0, 1, 3, 7],
    [0, 3, 2, 7],
    [0, 2, 6, 7],
    [0, 6, 4, 7],
    [0, 4, 5, 7],
    [0, 5, 1, 7],
];

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The surface f = 0 of `f` sampled on `grid`, its triangles facing f < 0. A sample with
/// f ≥ 0 is outside. `None` when the grid has fewer than 2 samples on an axis.
pub fn zero_surface(grid: &Grid, f: impl Fn([f64; 3]) -> f64) -> Option<MeshData> {
    if grid.n.iter().any(|&n| n < 2) {
        return None;
    }
    let [nx, ny, nz] = grid.n;
    let id = |i: usize, j: usize, k: usize| (k * ny + j) * nx + i;
    let mut value = vec![0.0; nx * ny * nz];
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                value[id(i, j, k)] = f(grid.point([i, j, k]));
            }
        }
    }
    let mut mesh = MeshData {
        vertices: Vec::new(),
        triangles: Vec::new(),
    };
    // One vertex per cut grid edge, shared by every triangle through it.
    let mut on_edge: HashMap<(usize, usize), u32> = HashMap::new();
    let mut vertex = |a: usize, b: usize, pa: [f64; 3], pb: [f64; 3], mesh: &mut MeshData| {
        let key = (a.min(b), a.max(b));
        *on_edge.entry(key).or_insert_with(|| {
            let (fa, fb) = (value[a], value[b]);
            let t = (fa / (fa - fb)).clamp(0.0, 1.0);
            let p = [0, 1, 2].map(|c| pa[c] + t * (pb[c] - pa[c]));
            mesh.vertices.push(p);
            (mesh.vertices.len() - 1) as u32
        })
    };
    for k in 0..nz - 1 {
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                let corner = |c: usize| [i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1)];
                let gid: [usize; 8] = std::array::from_fn(|c| {
                    let [a, b, d] = corner(c);
                    id(a, b, d)
                });
                let pos: [[f64; 3]; 8] = std::array::from_fn(|c| grid.point(corner(c)));
                for tet in TETS {
                    let inside: Vec<usize> = tet
                        .iter()
                        .copied()
                        .filter(|&c| value[gid[c]] < 0.0)
                        .collect();
                    let outside: Vec<usize> = tet
                        .iter()
                        .copied()
                        .filter(|&c| value[gid[c]] >= 0.0)
                        .collect();
                    if inside.is_empty() || outside.is_empty() {
                        continue;
                    }
                    let mut cut = |a: usize, b: usize, mesh: &mut MeshData| {
                        vertex(gid[a], gid[b], pos[a], pos[b], mesh)
                    };
                    let polygon: Vec<u32> = match (inside.len(), outside.len()) {
                        (1, 3) => outside
                            .iter()
                            .map(|&o| cut(inside[0], o, &mut mesh))
                            .collect(),
                        (3, 1) => inside
                            .iter()
                            .map(|&n| cut(n, outside[0], &mut mesh))
                            .collect(),
                        _ => {
                            // Two and two: the quad through the four cut edges, in cyclic order.
                            let (a, b) = (inside[0], inside[1]);
                            let (c, d) = (outside[0], outside[1]);
                            vec![
                                cut(a, c, &mut mesh),
                                cut(a, d, &mut mesh),
                                cut(b, d, &mut mesh),
                                cut(b, c, &mut mesh),
                            ]
                        }
                    };
                    // Face the inside: the normal points from the outside corners to the inside ones.
                    let centre = |cs: &[usize]| {
                        let mut s = [0.0; 3];
                        for &c in cs {
                            for (a, x) in s.iter_mut().enumerate() {
                                *x += pos[c][a] / cs.len() as f64;
                            }
                        }
                        s
                    };
                    let towards_inside = sub(centre(&inside), centre(&outside));
                    for t in 1..polygon.len() - 1 {
                        let mut tri = [polygon[0], polygon[t], polygon[t + 1]];
                        let [p, q, r] = tri.map(|v| mesh.vertices[v as usize]);
                        if dot(cross(sub(q, p), sub(r, p)), towards_inside) < 0.0 {
                            tri.swap(1, 2);
                        }
                        mesh.triangles.push(tri);
                    }
                }
            }
        }
    }
    Some(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Signed volume enclosed by a closed mesh (positive for outward-facing triangles).
    fn signed_volume(m: &MeshData) -> f64 {
        m.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| m.vertices[v as usize]);
                dot(a, cross(b, c)) / 6.0
            })
            .sum()
    }

    #[test]
    fn a_sampled_sphere_is_closed_faces_inward_and_converges_to_its_volume() {
        // The sphere r = 0.4 on n³ samples over [−0.5, 0.5]³: every edge shared by two
        // triangles (closed), the enclosed volume negative (triangles face the inside), and
        // |V − 4/3πr³| shrinking as the grid is refined (second order: the piecewise-linear
        // interpolant's error is O(h²); at n = 41, h = 0.025 the error is below 1 %).
        let exact = 4.0 / 3.0 * std::f64::consts::PI * 0.4_f64.powi(3);
        let mut errs = Vec::new();
        for n in [11, 21, 41] {
            let g = Grid {
                lo: [-0.5; 3],
                hi: [0.5; 3],
                n: [n; 3],
            };
            let m = zero_surface(&g, |p| dot(p, p) - 0.16).unwrap();
            let mut edges: HashMap<(u32, u32), i32> = HashMap::new();
            for t in &m.triangles {
                for e in 0..3 {
                    let (a, b) = (t[e], t[(e + 1) % 3]);
                    *edges.entry((a.min(b), a.max(b))).or_default() += 1;
                }
            }
            assert!(
                edges.values().all(|&c| c == 2),
                "n = {n}: open or non-manifold"
            );
            let v = signed_volume(&m);
            assert!(v < 0.0, "n = {n}: triangles face outward");
            errs.push((-v - exact).abs() / exact);
        }
        assert!(errs[0] > errs[1] && errs[1] > errs[2], "{errs:?}");
        assert!(errs[2] < 0.01, "{errs:?}");
        // Second order: halving h divides the error by about 4 (at least by 2.5 here).
        assert!(errs[1] / errs[2] > 2.5, "{errs:?}");
    }

    #[test]
    fn a_function_without_a_sign_change_gives_no_surface() {
        let g = Grid {
            lo: [0.0; 3],
            hi: [1.0; 3],
            n: [5; 3],
        };
        assert!(zero_surface(&g, |_| 1.0).unwrap().triangles.is_empty());
        assert!(zero_surface(&Grid { n: [1, 5, 5], ..g }, |_| 1.0).is_none());
    }
}
