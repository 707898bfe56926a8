//! Walls: planes and triangle meshes, with exactly one contact per touching surface patch.
//!
//! A sphere near a mesh is tested against the triangles found in its candidate list (built
//! with the neighbour list from a uniform bin grid of the triangles). Each triangle gives its
//! closest point and the feature it lies on (face, edge or vertex, Ericson's Voronoi-region
//! method). The rules that keep one contact per patch:
//! 1. A face contact (closest point inside the triangle) always counts.
//! 2. An edge contact counts only if the centre lies in the edge's Voronoi region of the
//!    *mesh*, i.e. not over either adjacent face (d̂·u ≤ ε for the in-plane inward direction
//!    u of both faces), no adjacent face already has a face contact, and it was not counted
//!    from the other triangle of the edge.
//! 3. A vertex contact counts only if d̂·e ≤ ε for every mesh edge e leaving the vertex, no
//!    face or edge contact touches that vertex, and it was not counted already.
//!
//! On a flat triangulated floor this leaves exactly the contact the analytic plane gives
//! (rules 2–3 reject the points on seams unless the centre is exactly above the seam, where the
//! seam contact has the plane's normal and depth). Concave junctions (the hopper's cone and
//! cylinder) give one contact per face touched, as the analytic surface does; convex edges
//! and vertices give the rounded-edge contact.

use std::collections::HashMap;

use polydem_core::{MeshData, Vec3};

use crate::config::{MeshWallConfig, PlaneWall};

/// Tolerance on the Voronoi tests (cosine): points this close to a region boundary count on
/// both sides, and the dedup rules keep one.
const VORONOI_EPS: f64 = 1e-9;

/// Which feature of a triangle a closest point lies on (polydem-geometry's type).
pub use polydem_geometry::TriFeature as Feature;

/// Closest point on triangle (a, b, c) to p, with its feature: polydem-geometry's
/// implementation on the solver's vector type.
#[inline]
pub fn closest_point_on_triangle(p: &Vec3, a: &Vec3, b: &Vec3, c: &Vec3) -> (Vec3, Feature) {
    let (q, f) = polydem_geometry::closest_point_triangle(
        &(*p).into(),
        &(*a).into(),
        &(*b).into(),
        &(*c).into(),
    );
    (q.coords, f)
}

/// A plane as the solver uses it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Plane {
    pub point: Vec3,
    pub normal: Vec3,
}

impl Plane {
    pub fn new(p: &PlaneWall) -> Option<Self> {
        let n = p.normal.norm();
        (n > 0.0 && n.is_finite() && p.point.iter().all(|v| v.is_finite())).then(|| Self {
            point: p.point,
            normal: p.normal / n,
        })
    }
    #[inline]
    pub fn signed_distance(&self, x: &Vec3) -> f64 {
        (x - self.point).dot(&self.normal)
    }
}

/// A welded triangle mesh with adjacency and a bin grid.
#[derive(Debug, Clone)]
pub(crate) struct TriMesh {
    pub verts: Vec<Vec3>,
    pub tris: Vec<[u32; 3]>,
    pub normals: Vec<Vec3>,
    /// Per triangle and edge: unit in-plane direction perpendicular to the edge, into the
    /// triangle, for this triangle and for the neighbour across (None on a boundary edge).
    pub edge_inward: Vec<[Vec3; 3]>,
    pub edge_nb_inward: Vec<[Option<Vec3>; 3]>,
    /// Per vertex: unit directions of the mesh edges leaving it (CSR).
    pub vert_dir_start: Vec<u32>,
    pub vert_dirs: Vec<Vec3>,
    pub one_sided: bool,
    grid_lo: Vec3,
    grid_h: f64,
    grid_n: [usize; 3],
    bin_start: Vec<u32>,
    bin_tris: Vec<u32>,
}

impl TriMesh {
    pub fn new(cfg: &MeshWallConfig) -> Result<Self, String> {
        let m: &MeshData = &cfg.mesh;
        if m.triangles.is_empty() {
            return Err("no triangles".into());
        }
        // Weld vertices with bit-identical coordinates (STL repeats them per facet).
        let mut map: HashMap<[u64; 3], u32> = HashMap::new();
        let mut verts: Vec<Vec3> = Vec::new();
        let mut remap = Vec::with_capacity(m.vertices.len());
        for v in &m.vertices {
            if !v.iter().all(|c| c.is_finite()) {
                return Err("a vertex is not finite".into());
            }
            let key = [v[0].to_bits(), v[1].to_bits(), v[2].to_bits()];
            let id = *map.entry(key).or_insert_with(|| {
                verts.push(Vec3::new(v[0], v[1], v[2]));
                (verts.len() - 1) as u32
            });
            remap.push(id);
        }
        let mut tris = Vec::with_capacity(m.triangles.len());
        let mut normals = Vec::with_capacity(m.triangles.len());
        for (k, t) in m.triangles.iter().enumerate() {
            let mut w = [0u32; 3];
            for c in 0..3 {
                let idx = *remap.get(t[c] as usize).ok_or_else(|| {
                    format!("triangle {k} names vertex {} of {}", t[c], remap.len())
                })?;
                w[c] = idx;
            }
            let (a, b, c) = (
                verts[w[0] as usize],
                verts[w[1] as usize],
                verts[w[2] as usize],
            );
            let n = (b - a).cross(&(c - a));
            let len = n.norm();
            if !(len > 0.0) {
                // Degenerate triangles carry no surface; skip them.
                continue;
            }
            tris.push(w);
            normals.push(n / len);
        }
        if tris.is_empty() {
            return Err("all triangles are degenerate".into());
        }
        let inward = |t: &[u32; 3], n: &Vec3, k: usize, verts: &[Vec3]| -> Vec3 {
            let a = verts[t[k] as usize];
            let b = verts[t[(k + 1) % 3] as usize];
            let e = (b - a).normalize();
            let u = n.cross(&e); // in-plane, perpendicular to e; CCW winding puts it inside
            u.normalize()
        };
        let mut edge_map: HashMap<(u32, u32), Vec<(u32, u8)>> = HashMap::new();
        let mut edge_inward = Vec::with_capacity(tris.len());
        for (ti, t) in tris.iter().enumerate() {
            let mut arr = [Vec3::zeros(); 3];
            for k in 0..3 {
                arr[k] = inward(t, &normals[ti], k, &verts);
                let (a, b) = (t[k], t[(k + 1) % 3]);
                edge_map
                    .entry((a.min(b), a.max(b)))
                    .or_default()
                    .push((ti as u32, k as u8));
            }
            edge_inward.push(arr);
        }
        let mut edge_nb_inward = vec![[None; 3]; tris.len()];
        for list in edge_map.values() {
            if list.len() == 2 {
                let (t0, k0) = list[0];
                let (t1, k1) = list[1];
                edge_nb_inward[t0 as usize][k0 as usize] =
                    Some(edge_inward[t1 as usize][k1 as usize]);
                edge_nb_inward[t1 as usize][k1 as usize] =
                    Some(edge_inward[t0 as usize][k0 as usize]);
            }
            // Non-manifold edges (3+ triangles): each triangle keeps only its own test, which
            // can let an extra seam contact through; such meshes are unusual for walls.
        }
        let mut vert_edges: Vec<Vec<u32>> = vec![Vec::new(); verts.len()];
        let mut keys: Vec<&(u32, u32)> = edge_map.keys().collect();
        keys.sort_unstable();
        for &(a, b) in keys {
            vert_edges[a as usize].push(b);
            vert_edges[b as usize].push(a);
        }
        let mut vert_dir_start = Vec::with_capacity(verts.len() + 1);
        let mut vert_dirs = Vec::new();
        vert_dir_start.push(0);
        for (v, list) in vert_edges.iter().enumerate() {
            for &w in list {
                vert_dirs.push((verts[w as usize] - verts[v]).normalize());
            }
            vert_dir_start.push(vert_dirs.len() as u32);
        }
        // Bin grid over the bounds.
        let mut lo = Vec3::repeat(f64::INFINITY);
        let mut hi = Vec3::repeat(f64::NEG_INFINITY);
        for v in &verts {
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
        Ok(Self {
            verts,
            tris,
            normals,
            edge_inward,
            edge_nb_inward,
            vert_dir_start,
            vert_dirs,
            one_sided: cfg.one_sided,
            grid_lo: lo,
            grid_h: h,
            grid_n,
            bin_start,
            bin_tris,
        })
    }

    #[inline]
    pub fn corners(&self, t: u32) -> (Vec3, Vec3, Vec3) {
        let v = self.tris[t as usize];
        (
            self.verts[v[0] as usize],
            self.verts[v[1] as usize],
            self.verts[v[2] as usize],
        )
    }

    /// Triangles within distance `r` of `p`, sorted, into `out` (cleared first).
    pub fn triangles_within(&self, p: &Vec3, r: f64, out: &mut Vec<u32>) {
        out.clear();
        let h = self.grid_h;
        let rng = |k: usize| -> Option<(usize, usize)> {
            let a = ((p[k] - r - self.grid_lo[k]) / h).floor();
            let b = ((p[k] + r - self.grid_lo[k]) / h).floor();
            let n = self.grid_n[k] as f64;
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
                    let c = (ix * self.grid_n[1] + iy) * self.grid_n[2] + iz;
                    out.extend_from_slice(
                        &self.bin_tris[self.bin_start[c] as usize..self.bin_start[c + 1] as usize],
                    );
                }
            }
        }
        out.sort_unstable();
        out.dedup();
        let r2 = r * r;
        out.retain(|&t| {
            let (a, b, c) = self.corners(t);
            let (q, _) = closest_point_on_triangle(p, &a, &b, &c);
            (q - p).norm_squared() <= r2
        });
    }
}

/// One resolved wall contact of a particle.
#[derive(Debug, Clone, Copy)]
pub(crate) struct WallContact {
    /// Wall object (planes first, then meshes).
    pub obj: u32,
    /// Unit normal from the particle centre towards the wall.
    pub normal: Vec3,
    /// Overlap, m.
    pub overlap: f64,
    /// Contact point on the wall, m.
    pub point: Vec3,
}

#[derive(Debug, Clone, Copy)]
struct Raw {
    tri: u32,
    feature: Feature,
    point: Vec3,
    normal: Vec3,
    overlap: f64,
    valid: bool,
}

/// Contacts of a sphere (centre `p`, radius `r`) with mesh `mesh` (object id `obj`) among the
/// candidate triangles `cands`, one per patch, appended to `out`. Contacts up to `margin`
/// apart are included (negative overlap; for the dashpot fraction). `scratch` is reused.
#[allow(clippy::too_many_arguments)]
pub(crate) fn mesh_contacts(
    mesh: &TriMesh,
    obj: u32,
    p: &Vec3,
    r: f64,
    margin: f64,
    cands: &[u32],
    scratch: &mut Vec<RawBuf>,
    out: &mut Vec<WallContact>,
) {
    scratch.clear();
    for &t in cands {
        let (a, b, c) = mesh.corners(t);
        let n_face = mesh.normals[t as usize];
        // Cheap cull on the triangle's plane before the closest-point search.
        let s_plane = (p - a).dot(&n_face);
        if s_plane.abs() >= r + margin || (mesh.one_sided && s_plane <= -r) {
            continue;
        }
        let (q, feature) = closest_point_on_triangle(p, &a, &b, &c);
        let d = p - q;
        let dist = d.norm();
        let (normal, overlap) = if feature == Feature::Face && mesh.one_sided {
            // Signed: a centre behind the face is pushed back out along the face normal.
            let s = d.dot(&n_face);
            if s <= -r {
                continue;
            }
            (-n_face, r - s)
        } else {
            if dist >= r + margin || dist == 0.0 {
                continue;
            }
            (-d / dist, r - dist)
        };
        if overlap <= -margin {
            continue;
        }
        scratch.push(RawBuf(Raw {
            tri: t,
            feature,
            point: q,
            normal,
            overlap,
            valid: true,
        }));
    }
    let raws = scratch;
    // Rule 2 and 3 Voronoi tests.
    for k in 0..raws.len() {
        let rw = raws[k].0;
        let dhat = -rw.normal; // from the wall point to the centre
        let tv = mesh.tris[rw.tri as usize];
        match rw.feature {
            Feature::Face => {}
            Feature::Edge(e) => {
                let e = e as usize;
                let mut ok = dhat.dot(&mesh.edge_inward[rw.tri as usize][e]) <= VORONOI_EPS;
                if let Some(u) = mesh.edge_nb_inward[rw.tri as usize][e] {
                    ok &= dhat.dot(&u) <= VORONOI_EPS;
                }
                if mesh.one_sided {
                    // Only the front side of the surface near this edge is solid.
                    let front = dhat.dot(&mesh.normals[rw.tri as usize]) >= -VORONOI_EPS;
                    ok &= front;
                }
                let (va, vb) = (tv[e], tv[(e + 1) % 3]);
                // An adjacent face with a face contact owns this seam.
                ok &= !raws.iter().any(|o| {
                    o.0.feature == Feature::Face && {
                        let ov = mesh.tris[o.0.tri as usize];
                        ov.contains(&va) && ov.contains(&vb)
                    }
                });
                raws[k].0.valid = ok;
            }
            Feature::Vertex(vk) => {
                let v = tv[vk as usize];
                let s = mesh.vert_dir_start[v as usize] as usize;
                let e = mesh.vert_dir_start[v as usize + 1] as usize;
                let mut ok = mesh.vert_dirs[s..e]
                    .iter()
                    .all(|dir| dhat.dot(dir) <= VORONOI_EPS);
                if mesh.one_sided {
                    ok &= dhat.dot(&mesh.normals[rw.tri as usize]) >= -VORONOI_EPS;
                }
                ok &= !raws.iter().any(|o| {
                    o.0.feature == Feature::Face && mesh.tris[o.0.tri as usize].contains(&v)
                });
                raws[k].0.valid = ok;
            }
        }
    }
    // Dedup: an edge seen from both triangles, a vertex from several; an edge contact also
    // removes a vertex contact at its ends.
    for k in 0..raws.len() {
        if !raws[k].0.valid {
            continue;
        }
        let rw = raws[k].0;
        let tv = mesh.tris[rw.tri as usize];
        let key = feature_key(rw.tri, &tv, rw.feature);
        let dup = raws[..k].iter().any(|o| {
            o.0.valid && feature_key(o.0.tri, &mesh.tris[o.0.tri as usize], o.0.feature) == key
        });
        let mut drop = dup;
        if let Feature::Vertex(vk) = rw.feature {
            let v = tv[vk as usize];
            drop |= raws.iter().any(|o| {
                o.0.valid && matches!(o.0.feature, Feature::Edge(_)) && {
                    let (a, b) = edge_of(&mesh.tris[o.0.tri as usize], o.0.feature);
                    a == v || b == v
                }
            });
        }
        if drop {
            raws[k].0.valid = false;
        }
    }
    for rw in raws.iter().filter(|r| r.0.valid) {
        out.push(WallContact {
            obj,
            normal: rw.0.normal,
            overlap: rw.0.overlap,
            point: rw.0.point,
        });
    }
}

/// Scratch entry (opaque outside this module).
#[derive(Debug, Clone, Copy)]
pub(crate) struct RawBuf(Raw);

fn edge_of(tv: &[u32; 3], f: Feature) -> (u32, u32) {
    match f {
        Feature::Edge(e) => {
            let (a, b) = (tv[e as usize], tv[(e as usize + 1) % 3]);
            (a.min(b), a.max(b))
        }
        _ => (u32::MAX, u32::MAX),
    }
}

fn feature_key(tri: u32, tv: &[u32; 3], f: Feature) -> (u8, u32, u32) {
    match f {
        Feature::Face => (0, tri, 0),
        Feature::Edge(_) => {
            let (a, b) = edge_of(tv, f);
            (1, a, b)
        }
        Feature::Vertex(v) => (2, tv[v as usize], 0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_point_features() {
        let (a, b, c) = (
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        );
        let cases = [
            (
                Vec3::new(0.2, 0.2, 1.0),
                Feature::Face,
                Vec3::new(0.2, 0.2, 0.0),
            ),
            (
                Vec3::new(0.5, -1.0, 1.0),
                Feature::Edge(0),
                Vec3::new(0.5, 0.0, 0.0),
            ),
            (
                Vec3::new(1.0, 1.0, 0.3),
                Feature::Edge(1),
                Vec3::new(0.5, 0.5, 0.0),
            ),
            (
                Vec3::new(-1.0, 0.5, 0.0),
                Feature::Edge(2),
                Vec3::new(0.0, 0.5, 0.0),
            ),
            (Vec3::new(-1.0, -1.0, 0.0), Feature::Vertex(0), a),
            (Vec3::new(2.0, -0.5, 0.0), Feature::Vertex(1), b),
            (Vec3::new(-0.5, 2.0, 0.0), Feature::Vertex(2), c),
        ];
        for (p, f, q) in cases {
            let (got, gf) = closest_point_on_triangle(&p, &a, &b, &c);
            assert_eq!(gf, f, "{p:?}");
            assert!((got - q).norm() < 1e-15, "{p:?}");
        }
    }
}
