//! [`WallMesh`]: a [`TriangleMesh`] as a wall for seeding and inside tests: parry's BVH for
//! the distance queries, caps over open boundary loops, and a diagnostics report.
//!
//! Files: `diagnostics.rs` (duplicates, boundary loops, orientation: [`MeshDiagnostics`]),
//! `closure.rs` (caps, the inside test by ray parity), `queries.rs` (distances over the BVH),
//! `volume.rs` (the enclosed volume); this file builds the wall and holds its accessors.

mod closure;
mod diagnostics;
mod queries;
mod volume;

pub use diagnostics::{BoundaryLoop, MeshDiagnostics, Orientation};

use parry3d_f64::shape::{TriMesh, TriMeshFlags};

use crate::{GeometryError, MeshData, Point3, TriangleMesh, Vec3};
use closure::Closure;

/// A wall: a [`TriangleMesh`] (duplicate vertices merged, unit normals from the winding, edge
/// and vertex adjacency), a parry `TriMesh` (with `FIX_INTERNAL_EDGES`) and BVH-backed
/// queries.
///
/// # Inside, for open meshes
/// Hoppers are open at the inlet and outlet planes. Every closed chain of open edges (a
/// [`BoundaryLoop`]) is closed by a **cap**: the fan of triangles from the loop's vertex
/// centroid to its edges, which for a planar loop is exactly the planar polygon the loop bounds
/// (any fan point gives the same region for parity and the same volume). The *closure* is the
/// mesh plus its caps. Then:
/// - [`is_inside`](Self::is_inside)`(p)` is true when a ray from `p` crosses the closure an odd
///   number of times (parity, so it does not depend on normal orientation); points on the
///   closure (within `1e-12` of the bounding-box diagonal) count as inside. A ray that passes
///   within `1e-9` (barycentric) of an edge or vertex, or lies in a triangle's plane, is
///   re-cast along another fixed direction.
/// - [`enclosed_volume`](Self::enclosed_volume) is the volume of the closure (divergence
///   theorem over mesh and cap triangles).
/// - [`distance`](Self::distance) is to the mesh only: caps are not walls.
///
/// For the MFiX hopper this makes the inside the hopper's interior between the inlet plane
/// y = 0.16 m and the outlet plane y = −0.013 m.
#[derive(Debug, Clone)]
pub struct WallMesh {
    mesh: TriangleMesh,
    trimesh: TriMesh,
    diagnostics: MeshDiagnostics,
    closure: Closure,
    volume: f64,
    signed_volume: f64,
    bounds: ([f64; 3], [f64; 3]),
    /// Length scale for "on the surface" (1e-12 of the bounding-box diagonal).
    surface_tol: f64,
}

impl WallMesh {
    /// Build a wall from a mesh, merging vertices closer than
    /// [`MERGE_TOLERANCE_REL`](crate::MERGE_TOLERANCE_REL) times the bounding-box diagonal.
    ///
    /// # Errors
    /// [`GeometryError::NoTriangles`], [`GeometryError::VertexIndexOutOfRange`],
    /// [`GeometryError::NonFiniteCoordinate`], [`GeometryError::DegenerateTriangle`] (also for a
    /// triangle that collapses when vertices are merged), [`GeometryError::TooLarge`]; all named
    /// `<mesh>`.
    pub fn new(mesh: &MeshData) -> Result<WallMesh, GeometryError> {
        Self::from_merged(TriangleMesh::new(mesh)?)
    }

    /// Read an STL file and build a wall from it; errors name the file.
    ///
    /// # Errors
    /// Those of [`read_stl`](crate::read_stl) and [`WallMesh::new`].
    pub fn from_stl(path: &std::path::Path) -> Result<WallMesh, GeometryError> {
        let mesh = crate::read_stl(path)?;
        Self::new(&mesh).map_err(|e| e.with_source_name(&path.display().to_string()))
    }

    /// Build a wall, merging every vertex into the first earlier vertex (in order of first use
    /// by the triangles) within `tol` metres of it. `tol = 0` merges only identical points.
    ///
    /// # Errors
    /// [`GeometryError::InvalidTolerance`] for a negative or non-finite `tol`; otherwise as
    /// [`WallMesh::new`].
    pub fn with_merge_tolerance(mesh: &MeshData, tol: f64) -> Result<WallMesh, GeometryError> {
        Self::from_merged(TriangleMesh::with_merge_tolerance(mesh, tol)?)
    }

    /// The wall of a mesh welded by merging (every vertex used, numbered in order of first use,
    /// no degenerate triangle).
    fn from_merged(mesh: TriangleMesh) -> Result<WallMesh, GeometryError> {
        let points: Vec<Point3> = mesh.vertices().iter().map(|v| Point3::from(*v)).collect();
        // The vertices are distinct and numbered in order of first use, which is the order
        // parry's exact merge produces, so parry keeps vertex and triangle numbering (tested).
        let trimesh = TriMesh::with_flags(
            points,
            mesh.triangles().to_vec(),
            TriMeshFlags::FIX_INTERNAL_EDGES,
        )
        .map_err(|_| GeometryError::NoTriangles {
            source_name: "<mesh>".to_owned(),
        })?;

        let (loops, open_chains) = diagnostics::trace_loops(mesh.open_edges_directed());
        let boundary_loops: Vec<BoundaryLoop> = loops
            .iter()
            .map(|l| diagnostics::describe_loop(&mesh, l))
            .collect();
        let closure = Closure::new(&mesh, &loops);
        let (lo, hi) = mesh.mesh_data().bounds().unwrap_or(([0.0; 3], [0.0; 3]));
        let centre = Point3::new(
            0.5 * (lo[0] + hi[0]),
            0.5 * (lo[1] + hi[1]),
            0.5 * (lo[2] + hi[2]),
        );
        let signed_volume = volume::signed_volume(closure.triangles(), &centre);
        let diag =
            ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2) + (hi[2] - lo[2]).powi(2)).sqrt();
        let diagnostics = MeshDiagnostics {
            num_vertices: mesh.num_vertices(),
            num_triangles: mesh.num_triangles(),
            merged_vertices: mesh.merged_vertices(),
            open_edges: mesh.open_edges().to_vec(),
            boundary_loops,
            orientation: diagnostics::orientation(&mesh, &open_chains, signed_volume),
            open_chains,
            non_manifold_edges: mesh.non_manifold_edges().to_vec(),
            inconsistent_edges: mesh.inconsistent_edges().to_vec(),
            duplicate_triangles: diagnostics::duplicate_triangles(mesh.triangles()),
        };
        Ok(WallMesh {
            mesh,
            trimesh,
            diagnostics,
            closure,
            volume: signed_volume.abs(),
            signed_volume,
            bounds: (lo, hi),
            surface_tol: 1e-12 * diag,
        })
    }

    /// The mesh model the wall is built on (welded vertices, normals, adjacency).
    pub fn triangle_mesh(&self) -> &TriangleMesh {
        &self.mesh
    }

    /// The cleaned mesh (merged vertices, same triangle order as the input).
    pub fn mesh_data(&self) -> &MeshData {
        self.mesh.mesh_data()
    }

    /// Number of triangles.
    pub fn num_triangles(&self) -> usize {
        self.mesh.num_triangles()
    }

    /// Corners of triangle `i`.
    ///
    /// # Panics
    /// If `i >= num_triangles()` (a caller bug, not user input).
    pub fn triangle(&self, i: u32) -> [Point3; 3] {
        assert!(
            (i as usize) < self.mesh.num_triangles(),
            "triangle {i} out of range"
        );
        *self.closure.mesh_triangle(i)
    }

    /// Unit normal of triangle `i` from its winding (right-hand rule).
    ///
    /// # Panics
    /// If `i >= num_triangles()`.
    pub fn normal(&self, i: u32) -> Vec3 {
        self.mesh.normal(i)
    }

    /// The triangle across each edge (edge `k` = vertices `k`, `k+1`), or `None` for an open
    /// edge or a non-manifold edge (three or more triangles; see
    /// [`MeshDiagnostics::non_manifold_edges`]).
    ///
    /// # Panics
    /// If `i >= num_triangles()`.
    pub fn edge_neighbors(&self, i: u32) -> [Option<u32>; 3] {
        self.mesh.edge_neighbors(i)
    }

    /// Signed bend angle (rad) across edge `k` of triangle `i`: see
    /// [`TriangleMesh::edge_bend_angle`].
    ///
    /// # Panics
    /// If `i >= num_triangles()`.
    pub fn edge_bend_angle(&self, i: u32, k: u8) -> Option<f64> {
        self.mesh.edge_bend_angle(i, k)
    }

    /// Merged vertex ids of triangle `i`.
    ///
    /// # Panics
    /// If `i >= num_triangles()`.
    pub fn vertex_index(&self, i: u32) -> [u32; 3] {
        self.mesh.triangles()[i as usize]
    }

    /// Triangles using merged vertex `v`, ascending; empty for an unknown vertex.
    pub fn triangles_at_vertex(&self, v: u32) -> &[u32] {
        self.mesh.triangles_at_vertex(v)
    }

    /// Whether `p` is inside the capped closure (see the type-level docs for the definition).
    pub fn is_inside(&self, p: &Point3) -> bool {
        self.closure.contains(p, self.bounds, self.surface_tol)
    }

    /// Volume (m³) enclosed by the mesh with its open loops capped (see the type-level docs):
    /// the absolute value of [`signed_volume`](Self::signed_volume). Meaningful when the
    /// orientation is consistent ([`MeshDiagnostics::orientation`] not `Inconsistent`).
    pub fn enclosed_volume(&self) -> f64 {
        self.volume
    }

    /// Signed volume (m³) of the capped closure by the divergence theorem: positive when the
    /// normals point outward, negative when they point inward.
    pub fn signed_volume(&self) -> f64 {
        self.signed_volume
    }

    /// Axis-aligned bounds `(min, max)` of the vertices (m).
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        self.bounds
    }

    /// Topology and orientation report (computed once at construction).
    pub fn diagnostics(&self) -> MeshDiagnostics {
        self.diagnostics.clone()
    }

    /// The parry mesh (vertex and triangle numbering identical to [`mesh_data`](Self::mesh_data)),
    /// built with `FIX_INTERNAL_EDGES`.
    pub fn trimesh(&self) -> &TriMesh {
        &self.trimesh
    }

    /// The cap triangles (one fan per boundary loop, in loop order), as corner points.
    pub fn cap_triangles(&self) -> &[[Point3; 3]] {
        self.closure.caps()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{HopperParams, box_mesh, hopper};

    #[test]
    fn parry_keeps_the_models_numbering() {
        // A soup with repeated and nearly repeated corners, merged before parry sees it.
        let mut soup = MeshData::default();
        let b = box_mesh([0.0; 3], [1.0; 3], false);
        for t in &b.triangles {
            let n = soup.vertices.len() as u32;
            for &k in t {
                let v = b.vertices[k as usize];
                soup.vertices
                    .push([v[0] + 1e-12 * f64::from(n % 3), v[1], v[2]]);
            }
            soup.triangles.push([n, n + 1, n + 2]);
        }
        for m in [hopper(&HopperParams::mfix_tutorial()), b, soup] {
            let w = WallMesh::new(&m).unwrap();
            let parry: Vec<[f64; 3]> = w
                .trimesh()
                .vertices()
                .iter()
                .map(|p| [p.x, p.y, p.z])
                .collect();
            assert_eq!(parry.as_slice(), w.mesh_data().vertices.as_slice());
            assert_eq!(w.trimesh().indices(), w.mesh_data().triangles.as_slice());
        }
    }
}
