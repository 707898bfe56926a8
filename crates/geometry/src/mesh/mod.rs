//! [`TriangleMesh`]: polydem's one triangle-mesh model. Welded vertices, triangles, unit
//! normals from the winding and the adjacency (the triangle across each edge, vertex fans
//! and rings, open, non-manifold and inconsistent edges), built once when the mesh is made.
//! [`WallMesh`](crate::WallMesh) (seeding, inside tests, distances, diagnostics) and the
//! solver's mesh walls are both built from it.
//!
//! Files: `weld.rs` (the two welds), `adjacency.rs` (edges, neighbours, fans, rings); this
//! file holds the model, its constructors and the quantities derived from it (bend angles,
//! in-plane edge directions).

mod adjacency;
mod weld;

pub use adjacency::EdgeRef;
pub use weld::MERGE_TOLERANCE_REL;

use adjacency::Adjacency;

use crate::stl::{is_degenerate, validate_mesh};
use crate::{GeometryError, MeshData, Point3, Vec3};

/// A welded triangle mesh with its unit normals and adjacency.
///
/// Two constructors weld two ways:
/// - [`TriangleMesh::new`] / [`TriangleMesh::with_merge_tolerance`]: vertices closer than a
///   tolerance merge, numbered in order of first use by the triangles; a triangle of
///   (numerically) zero area is an error. Every vertex is used.
/// - [`TriangleMesh::with_exact_weld`]: only vertices with bit-identical coordinates weld,
///   numbered in the order of the input's vertex list, all kept; triangles of exactly zero
///   area are dropped. This is the solver's wall: its contact results depend on these exact
///   numbers.
///
/// Triangle `i` keeps its corners' order, so its normal (right-hand rule) is the input's. Edge
/// `k` of a triangle joins its vertices `k` and `(k + 1) % 3`.
#[derive(Debug, Clone)]
pub struct TriangleMesh {
    mesh: MeshData,
    normals: Vec<Vec3>,
    adjacency: Adjacency,
    merged_vertices: usize,
}

impl TriangleMesh {
    /// Weld `mesh`, merging vertices closer than [`MERGE_TOLERANCE_REL`] times the diagonal of
    /// its bounding box.
    ///
    /// # Errors
    /// [`GeometryError::NoTriangles`], [`GeometryError::VertexIndexOutOfRange`],
    /// [`GeometryError::NonFiniteCoordinate`], [`GeometryError::DegenerateTriangle`] (also for a
    /// triangle that collapses when vertices are merged), [`GeometryError::TooLarge`]; all named
    /// `<mesh>`.
    pub fn new(mesh: &MeshData) -> Result<TriangleMesh, GeometryError> {
        validate_mesh(mesh, "<mesh>")?;
        let (lo, hi) = mesh.bounds().unwrap_or(([0.0; 3], [0.0; 3]));
        let diag =
            ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2) + (hi[2] - lo[2]).powi(2)).sqrt();
        Self::with_merge_tolerance(mesh, MERGE_TOLERANCE_REL * diag)
    }

    /// Weld `mesh`, merging every vertex into the first earlier vertex (in order of first use
    /// by the triangles) within `tol` metres of it. `tol = 0` merges only identical points
    /// (−0.0 and +0.0 are identical). Vertices no triangle uses are dropped.
    ///
    /// # Errors
    /// [`GeometryError::InvalidTolerance`] for a negative or non-finite `tol`; otherwise as
    /// [`TriangleMesh::new`].
    pub fn with_merge_tolerance(mesh: &MeshData, tol: f64) -> Result<TriangleMesh, GeometryError> {
        if !tol.is_finite() || tol < 0.0 {
            return Err(GeometryError::InvalidTolerance { value: tol });
        }
        let src = "<mesh>";
        validate_mesh(mesh, src)?;
        let (merged, merged_away) = weld::merge_within(mesh, tol);
        let mut normals = Vec::with_capacity(merged.triangles.len());
        for (i, t) in merged.triangles.iter().enumerate() {
            let [a, b, c] = t.map(|k| merged.vertices[k as usize]);
            let collapsed = t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || is_degenerate(a, b, c);
            match winding_normal(a, b, c) {
                Some(n) if !collapsed => normals.push(n),
                _ => {
                    return Err(GeometryError::DegenerateTriangle {
                        source_name: src.to_owned(),
                        triangle: i,
                    });
                }
            }
        }
        Ok(Self::from_parts(merged, normals, merged_away))
    }

    /// Weld `mesh` as the solver's walls do: vertices with bit-identical coordinates become
    /// one (an STL file repeats each vertex per facet; −0.0 and +0.0 stay apart), numbered in
    /// the order of `mesh.vertices`, every vertex kept, used or not. Triangles keep their order,
    /// except that those of exactly zero area (or NaN) are dropped: they carry no surface.
    ///
    /// # Errors
    /// [`GeometryError::NoTriangles`], then [`GeometryError::TooLarge`], then
    /// [`GeometryError::NonFiniteVertex`] for the first vertex with a non-finite coordinate
    /// (used or not), then [`GeometryError::VertexIndexOutOfRange`] for the first triangle
    /// naming a vertex that does not exist, then [`GeometryError::AllTrianglesDegenerate`];
    /// all named `<mesh>`.
    pub fn with_exact_weld(mesh: &MeshData) -> Result<TriangleMesh, GeometryError> {
        let src = "<mesh>";
        if mesh.triangles.is_empty() {
            return Err(GeometryError::NoTriangles {
                source_name: src.to_owned(),
            });
        }
        for count in [mesh.triangles.len(), mesh.vertices.len()] {
            if u32::try_from(count).is_err() {
                return Err(GeometryError::TooLarge {
                    source_name: src.to_owned(),
                    count: count as u64,
                });
            }
        }
        let (vertices, remap) = weld::weld_bitwise(mesh, src)?;
        let mut triangles = Vec::with_capacity(mesh.triangles.len());
        let mut normals = Vec::with_capacity(mesh.triangles.len());
        for (k, t) in mesh.triangles.iter().enumerate() {
            let mut w = [0u32; 3];
            for c in 0..3 {
                w[c] = *remap.get(t[c] as usize).ok_or_else(|| {
                    GeometryError::VertexIndexOutOfRange {
                        source_name: src.to_owned(),
                        triangle: k,
                        index: t[c],
                        vertices: remap.len(),
                    }
                })?;
            }
            let [a, b, c] = w.map(|i| vertices[i as usize]);
            if let Some(n) = winding_normal(a, b, c) {
                triangles.push(w);
                normals.push(n);
            }
        }
        if triangles.is_empty() {
            return Err(GeometryError::AllTrianglesDegenerate {
                source_name: src.to_owned(),
                triangles: mesh.triangles.len(),
            });
        }
        let merged = mesh.vertices.len() - vertices.len();
        Ok(Self::from_parts(
            MeshData {
                vertices,
                triangles,
            },
            normals,
            merged,
        ))
    }

    /// The model of a welded mesh whose indices are in range and whose triangles have the
    /// given unit normals.
    fn from_parts(mesh: MeshData, normals: Vec<Vec3>, merged_vertices: usize) -> TriangleMesh {
        let adjacency = Adjacency::new(&mesh);
        TriangleMesh {
            mesh,
            normals,
            adjacency,
            merged_vertices,
        }
    }

    /// The welded vertices and the triangles over them.
    pub fn mesh_data(&self) -> &MeshData {
        &self.mesh
    }

    /// The welded vertices (m).
    pub fn vertices(&self) -> &[[f64; 3]] {
        &self.mesh.vertices
    }

    /// The triangles, as welded vertex ids.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.mesh.triangles
    }

    /// Number of welded vertices.
    pub fn num_vertices(&self) -> usize {
        self.mesh.vertices.len()
    }

    /// Number of triangles.
    pub fn num_triangles(&self) -> usize {
        self.mesh.triangles.len()
    }

    /// Input vertices welded into an earlier one (for [`with_exact_weld`](Self::with_exact_weld):
    /// input vertices minus welded vertices).
    pub fn merged_vertices(&self) -> usize {
        self.merged_vertices
    }

    /// Corners of triangle `i`.
    ///
    /// # Panics
    /// If `i >= num_triangles()` (a caller bug, not user input).
    pub fn corners(&self, i: u32) -> [Point3; 3] {
        self.mesh.triangles[i as usize].map(|k| Point3::from(self.mesh.vertices[k as usize]))
    }

    /// Unit normals of the triangles from their winding (right-hand rule), in triangle order.
    pub fn normals(&self) -> &[Vec3] {
        &self.normals
    }

    /// Unit normal of triangle `i`.
    ///
    /// # Panics
    /// If `i >= num_triangles()`.
    pub fn normal(&self, i: u32) -> Vec3 {
        self.normals[i as usize]
    }

    /// The same edge in the one other triangle using edge `k` of triangle `i`; `None` for an
    /// open edge, a non-manifold edge (three or more triangles) or `k > 2`.
    ///
    /// # Panics
    /// If `i >= num_triangles()`.
    pub fn across(&self, i: u32, k: u8) -> Option<EdgeRef> {
        *self.adjacency.across[i as usize].get(k as usize)?
    }

    /// The triangle across each edge of triangle `i` (see [`across`](Self::across)).
    ///
    /// # Panics
    /// If `i >= num_triangles()`.
    pub fn edge_neighbors(&self, i: u32) -> [Option<u32>; 3] {
        self.adjacency.across[i as usize].map(|e| e.map(|e| e.triangle))
    }

    /// Unit direction in the plane of triangle `i`, perpendicular to its edge `k` and pointing
    /// into the triangle: `n × ê` for its unit normal `n` and the unit edge direction `ê`
    /// (vertex `k` to `k + 1`), normalised again.
    ///
    /// # Panics
    /// If `i >= num_triangles()` or `k > 2`.
    pub fn edge_inward(&self, i: u32, k: u8) -> Vec3 {
        let t = self.mesh.triangles[i as usize];
        let k = k as usize;
        let a = Vec3::from(self.mesh.vertices[t[k] as usize]);
        let b = Vec3::from(self.mesh.vertices[t[(k + 1) % 3] as usize]);
        let e = (b - a).normalize();
        // In-plane and perpendicular to e; a counter-clockwise winding puts it inside.
        self.normals[i as usize].cross(&e).normalize()
    }

    /// Signed bend angle (rad) across edge `k` of triangle `i`, seen from the side the normals
    /// point to (the fluid side for MFiX walls): the angle between the two unit normals,
    /// positive for a **ridge** (the neighbour falls away behind the normal side: convex
    /// towards the particles, where edge contacts are real) and negative for a **valley**
    /// (concave: a sphere touching both faces gets two face contacts, never an edge contact).
    /// About 0 for coplanar neighbours. `None` for an open or non-manifold edge, or when the
    /// two triangles traverse the edge in the same direction (inconsistent winding), or for
    /// `k > 2`.
    ///
    /// # Panics
    /// If `i >= num_triangles()`.
    pub fn edge_bend_angle(&self, i: u32, k: u8) -> Option<f64> {
        let j = self.across(i, k)?.triangle;
        let ti = self.mesh.triangles[i as usize];
        let (a, b) = (ti[k as usize], ti[(k as usize + 1) % 3]);
        let tj = self.mesh.triangles[j as usize];
        // In a consistently wound pair, j traverses the edge as b → a.
        let reversed = (0..3).any(|m| tj[m] == b && tj[(m + 1) % 3] == a);
        if !reversed {
            return None;
        }
        let opposite = tj.into_iter().find(|&v| v != a && v != b)?;
        let (n1, n2) = (self.normals[i as usize], self.normals[j as usize]);
        let theta = n1.cross(&n2).norm().atan2(n1.dot(&n2));
        let w = Point3::from(self.mesh.vertices[opposite as usize])
            - Point3::from(self.mesh.vertices[a as usize]);
        Some(if n1.dot(&w) < 0.0 { theta } else { -theta })
    }

    /// Triangles using vertex `v` (its fan), ascending; empty for an unknown vertex.
    pub fn triangles_at_vertex(&self, v: u32) -> &[u32] {
        self.adjacency.fan(v)
    }

    /// Vertices joined to vertex `v` by an edge (its ring), ascending; empty for an unknown
    /// vertex.
    pub fn vertex_neighbors(&self, v: u32) -> &[u32] {
        self.adjacency.ring(v)
    }

    /// Unit directions of the edges leaving vertex `v`, towards each of
    /// [`vertex_neighbors`](Self::vertex_neighbors) in that order.
    pub fn vertex_edge_directions(&self, v: u32) -> impl Iterator<Item = Vec3> + '_ {
        let from = self
            .mesh
            .vertices
            .get(v as usize)
            .copied()
            .unwrap_or_default();
        self.vertex_neighbors(v).iter().map(move |&w| {
            (Vec3::from(self.mesh.vertices[w as usize]) - Vec3::from(from)).normalize()
        })
    }

    /// Edges used by exactly one triangle, as vertex-id pairs `[a, b]`, `a < b`, sorted.
    pub fn open_edges(&self) -> &[[u32; 2]] {
        &self.adjacency.open_edges
    }

    /// The open edges directed as their triangle traverses them, in the order of
    /// [`open_edges`](Self::open_edges).
    pub(crate) fn open_edges_directed(&self) -> &[(u32, u32)] {
        &self.adjacency.open_directed
    }

    /// Edges used by three or more triangles (`[a, b]`, `a < b`, sorted).
    pub fn non_manifold_edges(&self) -> &[[u32; 2]] {
        &self.adjacency.non_manifold_edges
    }

    /// Edges whose two triangles traverse them in the same direction, one of the two being
    /// flipped (`[a, b]`, `a < b`, sorted).
    pub fn inconsistent_edges(&self) -> &[[u32; 2]] {
        &self.adjacency.inconsistent_edges
    }
}

/// Unit normal of triangle `a, b, c` from its winding (right-hand rule), `(b − a) × (c − a)`
/// over its length; `None` when that length is zero or NaN.
fn winding_normal(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> Option<Vec3> {
    let (a, b, c) = (Vec3::from(a), Vec3::from(b), Vec3::from(c));
    let n = (b - a).cross(&(c - a));
    let len = n.norm();
    (len > 0.0).then(|| n / len)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stl::unit_normal;
    use crate::{HopperParams, box_mesh, hopper};

    #[test]
    fn normals_are_the_stl_writers_bit_for_bit() {
        // WallMesh took its normals from `unit_normal` (array arithmetic) before the model
        // computed them with nalgebra: the same operations in the same order, so the same bits.
        for m in [
            hopper(&HopperParams::mfix_tutorial()),
            box_mesh([-0.3, 0.0, 0.1], [0.7, 0.2, 0.4], true),
        ] {
            let model = TriangleMesh::new(&m).unwrap();
            for (i, t) in model.triangles().iter().enumerate() {
                let n = unit_normal(model.mesh_data(), *t);
                assert_eq!(
                    model.normal(i as u32).map(f64::to_bits),
                    Vec3::from(n).map(f64::to_bits)
                );
            }
        }
    }
}
