//! The solver's mesh wall: the flat arrays the contact code reads, copied once from
//! polydem-geometry's [`TriangleMesh`] (welded with the solver's exact weld), its bin grid,
//! in the wall's own frame (a moving wall's pose is kept beside it, by the solver's
//! `WallContacts`: the contact search takes the particle into this frame).

use polydem_core::Vec3;
use polydem_geometry::{GeometryError, TriangleMesh};

use super::bins::BinGrid;
use super::closest_point_on_triangle;
use crate::config::MeshWallConfig;

/// A mesh wall as the contact code reads it: welded vertices, triangles, normals and the
/// Voronoi-test directions in flat arrays, and a bin grid of the triangles.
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
    grid: BinGrid,
}

impl TriMesh {
    /// Weld the configured mesh (bit-identical vertices only, zero-area triangles dropped:
    /// [`TriangleMesh::with_exact_weld`]) and build the wall from it.
    ///
    /// # Errors
    /// Those of [`TriangleMesh::with_exact_weld`]: no triangles, a non-finite vertex, a
    /// triangle naming a missing vertex, every triangle of zero area.
    pub fn new(cfg: &MeshWallConfig) -> Result<Self, GeometryError> {
        let model = TriangleMesh::with_exact_weld(&cfg.mesh)?;
        Ok(Self::from_model(&model, cfg.one_sided))
    }

    /// The wall of a welded mesh, at the identity pose.
    pub fn from_model(model: &TriangleMesh, one_sided: bool) -> Self {
        let verts: Vec<Vec3> = model.vertices().iter().map(|v| Vec3::from(*v)).collect();
        let tris = model.triangles().to_vec();
        let normals = model.normals().to_vec();
        let nt = tris.len() as u32;
        let edge_inward: Vec<[Vec3; 3]> = (0..nt)
            .map(|t| [0, 1, 2].map(|k| model.edge_inward(t, k)))
            .collect();
        // Non-manifold edges (3+ triangles) have no neighbour: each triangle keeps only its own
        // test, which can let an extra seam contact through; such meshes are unusual for walls.
        let edge_nb_inward: Vec<[Option<Vec3>; 3]> = (0..nt)
            .map(|t| {
                [0, 1, 2].map(|k| {
                    model
                        .across(t, k)
                        .map(|e| edge_inward[e.triangle as usize][e.edge as usize])
                })
            })
            .collect();
        let mut vert_dir_start = Vec::with_capacity(verts.len() + 1);
        let mut vert_dirs = Vec::new();
        vert_dir_start.push(0);
        for v in 0..verts.len() as u32 {
            vert_dirs.extend(model.vertex_edge_directions(v));
            vert_dir_start.push(vert_dirs.len() as u32);
        }
        let grid = BinGrid::new(&verts, &tris);
        Self {
            verts,
            tris,
            normals,
            edge_inward,
            edge_nb_inward,
            vert_dir_start,
            vert_dirs,
            one_sided,
            grid,
        }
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
    /// The centre and radius of a sphere holding every vertex (the vertices' bounding box's
    /// centre and its farthest vertex), m: how far a moving wall's points can have moved is
    /// bounded over it.
    pub fn bounding_sphere(&self) -> (Vec3, f64) {
        let (mut lo, mut hi) = (self.verts[0], self.verts[0]);
        for v in &self.verts {
            lo = lo.inf(v);
            hi = hi.sup(v);
        }
        let c = 0.5 * (lo + hi);
        let r = self
            .verts
            .iter()
            .map(|v| (v - c).norm())
            .fold(0.0, f64::max);
        (c, r)
    }

    pub fn triangles_within(&self, p: &Vec3, r: f64, out: &mut Vec<u32>) {
        out.clear();
        self.grid.gather(p, r, out);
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

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use polydem_core::MeshData;
    use polydem_geometry::{HopperParams, HopperSpec, hopper, read_stl};

    use super::*;

    /// The arrays of a mesh wall as the solver built them before it used polydem-geometry's
    /// model (its own weld and adjacency, kept verbatim here as the oracle).
    struct OldArrays {
        verts: Vec<Vec3>,
        tris: Vec<[u32; 3]>,
        normals: Vec<Vec3>,
        edge_inward: Vec<[Vec3; 3]>,
        edge_nb_inward: Vec<[Option<Vec3>; 3]>,
        vert_dir_start: Vec<u32>,
        vert_dirs: Vec<Vec3>,
    }

    fn old_arrays(m: &MeshData) -> Result<OldArrays, String> {
        if m.triangles.is_empty() {
            return Err("no triangles".into());
        }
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
            let u = n.cross(&e);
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
        Ok(OldArrays {
            verts,
            tris,
            normals,
            edge_inward,
            edge_nb_inward,
            vert_dir_start,
            vert_dirs,
        })
    }

    fn bits(v: &Vec3) -> [u64; 3] {
        [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]
    }

    /// Every array of the wall equals the old code's, bit for bit.
    fn assert_same_as_old(name: &str, m: &MeshData) {
        let old = old_arrays(m).unwrap();
        let new = TriMesh::new(&MeshWallConfig {
            mesh: m.clone(),
            one_sided: true,
        })
        .unwrap();
        let b = |v: &[Vec3]| v.iter().map(bits).collect::<Vec<_>>();
        assert_eq!(b(&new.verts), b(&old.verts), "{name}: vertices");
        assert_eq!(new.tris, old.tris, "{name}: triangles");
        assert_eq!(b(&new.normals), b(&old.normals), "{name}: normals");
        let inward = |v: &[[Vec3; 3]]| v.iter().map(|e| e.each_ref().map(bits)).collect::<Vec<_>>();
        assert_eq!(
            inward(&new.edge_inward),
            inward(&old.edge_inward),
            "{name}: inward"
        );
        let nb = |v: &[[Option<Vec3>; 3]]| {
            v.iter()
                .map(|e| e.each_ref().map(|u| u.as_ref().map(bits)))
                .collect::<Vec<_>>()
        };
        assert_eq!(
            nb(&new.edge_nb_inward),
            nb(&old.edge_nb_inward),
            "{name}: neighbours' inward"
        );
        assert_eq!(
            new.vert_dir_start, old.vert_dir_start,
            "{name}: vertex fans"
        );
        assert_eq!(
            b(&new.vert_dirs),
            b(&old.vert_dirs),
            "{name}: vertex edge directions"
        );
    }

    #[test]
    fn arrays_equal_the_old_welds_on_the_hopper_stl_and_procedural_hoppers() {
        let stl =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/geometry/hopper.stl");
        let from_file = read_stl(&stl).unwrap();
        assert!(from_file.triangles.len() > 1000);
        assert_same_as_old("data/geometry/hopper.stl", &from_file);
        // The procedural hopper lists its vertices ring by ring, not in order of first use.
        assert_same_as_old("hopper", &hopper(&HopperParams::mfix_tutorial()));
        assert_same_as_old(
            "silo",
            &hopper(&HopperParams::new(HopperSpec::polydem_silo()).unwrap()),
        );
    }

    #[test]
    fn arrays_equal_the_old_welds_on_a_soup_with_every_oddity() {
        // A triangle soup (three vertices per triangle, as an STL facet list) of a unit square,
        // a fin on its diagonal and a roof, with: a −0.0 copy of a corner (welds apart from
        // +0.0), an unused vertex (kept, it widens the bin grid), a zero-area triangle among
        // the others (dropped, later triangles move up), a non-manifold edge (the diagonal,
        // used three times) and an inconsistently wound pair.
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [-0.0, 0.0, 0.0],
            [0.5, 0.5, 1.0],
            [9.0, 9.0, 9.0],
        ];
        let mut m = MeshData::default();
        for t in [
            [2, 0, 1],
            [0, 2, 3],
            [0, 1, 1],
            [0, 2, 5],
            [4, 5, 3],
            [5, 2, 3],
        ] {
            let base = m.vertices.len() as u32;
            for k in t {
                m.vertices.push(p[k]);
            }
            m.triangles.push([base, base + 1, base + 2]);
        }
        m.vertices.push(p[6]);
        assert_same_as_old("soup", &m);
        let w = TriMesh::new(&MeshWallConfig {
            mesh: m,
            one_sided: false,
        })
        .unwrap();
        assert_eq!(w.tris.len(), 5, "the zero-area triangle is dropped");
        assert_eq!(
            w.verts.len(),
            7,
            "−0.0 and the unused vertex are kept apart"
        );
        assert!(w.edge_nb_inward.iter().flatten().any(Option::is_some));
    }

    #[test]
    fn unusable_meshes_are_typed_errors() {
        let tri = |vertices: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>| MeshWallConfig {
            mesh: MeshData {
                vertices,
                triangles,
            },
            one_sided: true,
        };
        let ok = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        assert!(matches!(
            TriMesh::new(&tri(ok.clone(), vec![])),
            Err(GeometryError::NoTriangles { .. })
        ));
        let mut nan = ok.clone();
        nan.push([f64::NAN, 0.0, 0.0]);
        assert!(matches!(
            TriMesh::new(&tri(nan, vec![[0, 1, 2]])),
            Err(GeometryError::NonFiniteVertex { vertex: 3, .. })
        ));
        assert!(matches!(
            TriMesh::new(&tri(ok.clone(), vec![[0, 1, 2], [0, 1, 3]])),
            Err(GeometryError::VertexIndexOutOfRange {
                triangle: 1,
                index: 3,
                vertices: 3,
                ..
            })
        ));
        assert!(matches!(
            TriMesh::new(&tri(ok, vec![[0, 1, 1], [2, 2, 2]])),
            Err(GeometryError::AllTrianglesDegenerate { triangles: 2, .. })
        ));
    }
}
