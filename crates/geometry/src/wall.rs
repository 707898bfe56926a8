//! [`WallMesh`]: a cleaned triangle mesh with adjacency, BVH-backed queries and capped open
//! boundary loops.

use std::collections::HashMap;

use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy, BvhNode, TraversalAction};
use parry3d_f64::shape::{TriMesh, TriMeshFlags};

use crate::stl::{is_degenerate, unit_normal, validate_mesh};
use crate::{GeometryError, MeshData, Point3, Vec3};

/// Default vertex-merge tolerance, relative to the diagonal of the mesh's bounding box.
///
/// `1e-8` of the diagonal (2 nm for the 0.22 m hopper) is far below any DEM length (particles
/// are ≥ 1e-5 of a vessel) and far above the rounding of coordinates computed along different
/// arithmetic paths in `f64` (~1e-16 relative) or of the same `f64` stored twice as `f32`
/// (which rounds identically). Vertices of a binary (f32) STL that were *meant* to coincide but
/// were computed separately in `f32` differ by ~1e-7 relative; use
/// [`WallMesh::with_merge_tolerance`] for those.
pub const MERGE_TOLERANCE_REL: f64 = 1e-8;

/// Where on a triangle a closest point lies.
///
/// Edge `k` joins vertices `k` and `(k+1) % 3`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TriFeature {
    /// Strictly inside the triangle (the projection of the query point onto its plane).
    Face,
    /// On edge `k`, between its end points.
    Edge(u8),
    /// At vertex `k`.
    Vertex(u8),
}

/// Whether the triangle normals point into or out of the enclosed (capped) volume.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Orientation {
    /// Normals point into the enclosed volume (MFiX walls: normals into the fluid).
    Inward,
    /// Normals point out of the enclosed volume (the usual solid-body convention).
    Outward,
    /// Some neighbouring triangles disagree on orientation, or the mesh is non-manifold, so
    /// inward/outward is not defined.
    Inconsistent,
}

/// A boundary loop: a closed chain of open edges (an inlet or outlet rim).
#[derive(Debug, Clone, PartialEq)]
pub struct BoundaryLoop {
    /// Merged vertex ids in order along the loop (first not repeated at the end). The direction
    /// follows the open edges' direction in their triangles.
    pub vertices: Vec<u32>,
    /// Area of the planar cap (half the magnitude of the Newell normal, m²).
    pub cap_area: f64,
    /// Unit normal of the best-fit plane (Newell's method), oriented like the cap triangles used
    /// for the volume: out of the capped volume when the mesh is [`Orientation::Outward`].
    pub cap_normal: Vec3,
    /// Largest distance of a loop vertex from the best-fit plane through the centroid (m):
    /// 0 for a planar loop.
    pub max_plane_deviation: f64,
}

/// Topology and orientation report of a [`WallMesh`]. Problems are reported here, never as
/// panics or errors (except zero-area triangles, which [`WallMesh::new`] rejects).
///
/// Edges are given as merged vertex-id pairs `[a, b]` with `a < b`, sorted.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshDiagnostics {
    /// Vertices after merging.
    pub num_vertices: usize,
    /// Triangles.
    pub num_triangles: usize,
    /// Input vertices that were merged into another one (duplicates removed).
    pub merged_vertices: usize,
    /// Edges used by exactly one triangle.
    pub open_edges: Vec<[u32; 2]>,
    /// Closed chains of open edges; each is capped for [`WallMesh::is_inside`] and
    /// [`WallMesh::enclosed_volume`].
    pub boundary_loops: Vec<BoundaryLoop>,
    /// Open edges that could not be chained into a closed loop (only on non-manifold or
    /// otherwise broken boundaries); these are not capped.
    pub open_chains: Vec<Vec<u32>>,
    /// Edges used by three or more triangles.
    pub non_manifold_edges: Vec<[u32; 2]>,
    /// Edges shared by two triangles that traverse it in the same direction (one of the two is
    /// flipped).
    pub inconsistent_edges: Vec<[u32; 2]>,
    /// Pairs `(i, j)`, `i < j`, of triangles with the same three vertices.
    pub duplicate_triangles: Vec<(u32, u32)>,
    /// Orientation of the (capped) surface.
    pub orientation: Orientation,
}

impl MeshDiagnostics {
    /// No open edges.
    pub fn is_closed(&self) -> bool {
        self.open_edges.is_empty()
    }

    /// No non-manifold edges, no inconsistent edges, no duplicates, every open edge in a loop.
    pub fn is_clean(&self) -> bool {
        self.non_manifold_edges.is_empty()
            && self.inconsistent_edges.is_empty()
            && self.duplicate_triangles.is_empty()
            && self.open_chains.is_empty()
    }
}

/// A wall: a triangle mesh with duplicate vertices merged, edge and vertex adjacency, unit
/// normals from the winding, a parry `TriMesh` (with `FIX_INTERNAL_EDGES`) and BVH-backed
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
    mesh: MeshData,
    trimesh: TriMesh,
    normals: Vec<Vec3>,
    neighbors: Vec<[Option<u32>; 3]>,
    vertex_tri_start: Vec<u32>,
    vertex_tris: Vec<u32>,
    diagnostics: MeshDiagnostics,
    /// Mesh triangles followed by cap triangles, as points.
    closure: Vec<[Point3; 3]>,
    closure_bvh: Bvh,
    volume: f64,
    signed_volume: f64,
    bounds: ([f64; 3], [f64; 3]),
    /// Length scale for "on the surface" (1e-12 of the bounding-box diagonal).
    surface_tol: f64,
}

/// Ray directions for the parity test: fixed, irrational-looking, no component zero, far from
/// the coordinate axes and diagonals (so rays from lattice points rarely graze edges of
/// axis-aligned or axisymmetric meshes). Normalised at use.
const RAY_DIRS: [[f64; 3]; 5] = [
    [0.576_692_819_147, 0.213_466_190_851, 0.788_563_123_497],
    [-0.681_305_214_773, 0.391_247_608_114, 0.618_903_547_221],
    [0.312_781_940_553, -0.847_191_526_037, 0.429_872_015_664],
    [-0.455_019_872_331, -0.512_338_471_905, -0.728_155_364_917],
    [0.903_112_457_649, 0.288_740_312_557, -0.317_662_905_173],
];

/// Barycentric margin for "too close to an edge to trust this ray".
const BARY_EPS: f64 = 1e-9;

impl WallMesh {
    /// Build a wall from a mesh, merging vertices closer than [`MERGE_TOLERANCE_REL`] times the
    /// bounding-box diagonal.
    ///
    /// # Errors
    /// [`GeometryError::NoTriangles`], [`GeometryError::VertexIndexOutOfRange`],
    /// [`GeometryError::NonFiniteCoordinate`], [`GeometryError::DegenerateTriangle`] (also for a
    /// triangle that collapses when vertices are merged), [`GeometryError::TooLarge`]; all named
    /// `<mesh>`.
    pub fn new(mesh: &MeshData) -> Result<WallMesh, GeometryError> {
        validate_mesh(mesh, "<mesh>")?;
        let (lo, hi) = mesh_bounds(mesh);
        let diag =
            ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2) + (hi[2] - lo[2]).powi(2)).sqrt();
        Self::with_merge_tolerance(mesh, MERGE_TOLERANCE_REL * diag)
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
        if !tol.is_finite() || tol < 0.0 {
            return Err(GeometryError::InvalidTolerance { value: tol });
        }
        validate_mesh(mesh, "<mesh>")?;
        let src = "<mesh>";
        let (merged, merged_away) = merge_vertices(mesh, tol);
        for (i, t) in merged.triangles.iter().enumerate() {
            let [a, b, c] = t.map(|k| merged.vertices[k as usize]);
            if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || is_degenerate(a, b, c) {
                return Err(GeometryError::DegenerateTriangle {
                    source_name: src.to_owned(),
                    triangle: i,
                });
            }
        }
        let points: Vec<Point3> = merged.vertices.iter().map(|v| Point3::from(*v)).collect();
        // Our vertices are already distinct and numbered in order of first use, which is the
        // order parry's exact merge produces, so parry keeps vertex and triangle numbering.
        let trimesh = TriMesh::with_flags(
            points,
            merged.triangles.clone(),
            TriMeshFlags::FIX_INTERNAL_EDGES,
        )
        .map_err(|_| GeometryError::NoTriangles {
            source_name: src.to_owned(),
        })?;
        // Adopt parry's buffers as the canonical mesh so indices agree by construction.
        let clean = MeshData {
            vertices: trimesh.vertices().iter().map(|p| [p.x, p.y, p.z]).collect(),
            triangles: trimesh.indices().to_vec(),
        };
        Ok(Self::from_clean(clean, trimesh, merged_away))
    }

    fn from_clean(mesh: MeshData, trimesh: TriMesh, merged_away: usize) -> WallMesh {
        let nt = mesh.triangles.len();
        let nv = mesh.vertices.len();
        let normals: Vec<Vec3> = mesh
            .triangles
            .iter()
            .map(|t| Vec3::from(unit_normal(&mesh, *t)))
            .collect();

        // Vertex → triangles (CSR), ascending triangle ids.
        let mut counts = vec![0u32; nv + 1];
        for t in &mesh.triangles {
            for &v in t {
                counts[v as usize + 1] += 1;
            }
        }
        for i in 0..nv {
            counts[i + 1] += counts[i];
        }
        let vertex_tri_start = counts.clone();
        let mut fill = counts;
        let mut vertex_tris = vec![0u32; vertex_tri_start[nv] as usize];
        for (i, t) in mesh.triangles.iter().enumerate() {
            for &v in t {
                vertex_tris[fill[v as usize] as usize] = i as u32;
                fill[v as usize] += 1;
            }
        }

        // Edges: (min, max, triangle, k, forward) sorted, grouped by (min, max).
        let mut edges: Vec<(u32, u32, u32, u8, bool)> = Vec::with_capacity(3 * nt);
        for (i, t) in mesh.triangles.iter().enumerate() {
            for k in 0..3 {
                let a = t[k];
                let b = t[(k + 1) % 3];
                edges.push((a.min(b), a.max(b), i as u32, k as u8, a < b));
            }
        }
        edges.sort_unstable();
        let mut neighbors = vec![[None; 3]; nt];
        let mut open_edges = Vec::new();
        let mut non_manifold_edges = Vec::new();
        let mut inconsistent_edges = Vec::new();
        // Directed open edges (as in their triangle) for loop tracing.
        let mut open_directed: Vec<(u32, u32)> = Vec::new();
        let mut g = 0;
        while g < edges.len() {
            let mut h = g + 1;
            while h < edges.len() && edges[h].0 == edges[g].0 && edges[h].1 == edges[g].1 {
                h += 1;
            }
            let group = &edges[g..h];
            let key = [edges[g].0, edges[g].1];
            match group.len() {
                1 => {
                    let (lo, hi, _, _, fwd) = group[0];
                    open_edges.push(key);
                    open_directed.push(if fwd { (lo, hi) } else { (hi, lo) });
                }
                2 => {
                    let (e0, e1) = (group[0], group[1]);
                    neighbors[e0.2 as usize][e0.3 as usize] = Some(e1.2);
                    neighbors[e1.2 as usize][e1.3 as usize] = Some(e0.2);
                    if e0.4 == e1.4 {
                        inconsistent_edges.push(key);
                    }
                }
                _ => non_manifold_edges.push(key),
            }
            g = h;
        }

        // Duplicate triangles.
        let mut sorted_tris: Vec<([u32; 3], u32)> = mesh
            .triangles
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let mut s = *t;
                s.sort_unstable();
                (s, i as u32)
            })
            .collect();
        sorted_tris.sort_unstable();
        let mut duplicate_triangles = Vec::new();
        let mut g = 0;
        while g < sorted_tris.len() {
            let mut h = g + 1;
            while h < sorted_tris.len() && sorted_tris[h].0 == sorted_tris[g].0 {
                h += 1;
            }
            for a in g..h {
                for b in a + 1..h {
                    duplicate_triangles.push((sorted_tris[a].1, sorted_tris[b].1));
                }
            }
            g = h;
        }
        duplicate_triangles.sort_unstable();

        let (loops, open_chains) = trace_loops(&open_directed);
        let boundary_loops: Vec<BoundaryLoop> =
            loops.iter().map(|l| describe_loop(&mesh, l)).collect();

        // Closure = mesh triangles + cap fans (c, b, a) over each directed loop edge a→b, so
        // every loop edge is traversed once each way.
        let tri_pts = |t: &[u32; 3]| t.map(|k| Point3::from(mesh.vertices[k as usize]));
        let mut closure: Vec<[Point3; 3]> = mesh.triangles.iter().map(tri_pts).collect();
        for l in &loops {
            let c = loop_centroid(&mesh, l);
            for w in 0..l.len() {
                let a = Point3::from(mesh.vertices[l[w] as usize]);
                let b = Point3::from(mesh.vertices[l[(w + 1) % l.len()] as usize]);
                closure.push([c, b, a]);
            }
        }
        let (lo, hi) = mesh_bounds(&mesh);
        let centre = Point3::new(
            0.5 * (lo[0] + hi[0]),
            0.5 * (lo[1] + hi[1]),
            0.5 * (lo[2] + hi[2]),
        );
        let mut six_v = 0.0;
        for [a, b, c] in &closure {
            let (a, b, c) = (a - centre, b - centre, c - centre);
            six_v += a.dot(&b.cross(&c));
        }
        let signed_volume = six_v / 6.0;
        let orientation = if !inconsistent_edges.is_empty()
            || !non_manifold_edges.is_empty()
            || !open_chains.is_empty()
        {
            Orientation::Inconsistent
        } else if signed_volume < 0.0 {
            Orientation::Inward
        } else {
            Orientation::Outward
        };
        let aabbs: Vec<Aabb> = closure
            .iter()
            .map(|[a, b, c]| Aabb::new(a.inf(b).inf(c), a.sup(b).sup(c)))
            .collect();
        let closure_bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &aabbs);
        let diag =
            ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2) + (hi[2] - lo[2]).powi(2)).sqrt();

        let diagnostics = MeshDiagnostics {
            num_vertices: nv,
            num_triangles: nt,
            merged_vertices: merged_away,
            open_edges,
            boundary_loops,
            open_chains,
            non_manifold_edges,
            inconsistent_edges,
            duplicate_triangles,
            orientation,
        };
        WallMesh {
            mesh,
            trimesh,
            normals,
            neighbors,
            vertex_tri_start,
            vertex_tris,
            diagnostics,
            closure,
            closure_bvh,
            volume: signed_volume.abs(),
            signed_volume,
            bounds: (lo, hi),
            surface_tol: 1e-12 * diag,
        }
    }

    /// The cleaned mesh (merged vertices, same triangle order as the input).
    pub fn mesh_data(&self) -> &MeshData {
        &self.mesh
    }

    /// Number of triangles.
    pub fn num_triangles(&self) -> usize {
        self.mesh.triangles.len()
    }

    /// Corners of triangle `i`.
    ///
    /// # Panics
    /// If `i >= num_triangles()` (a caller bug, not user input).
    pub fn triangle(&self, i: u32) -> [Point3; 3] {
        assert!(
            (i as usize) < self.mesh.triangles.len(),
            "triangle {i} out of range"
        );
        self.closure[i as usize]
    }

    /// Unit normal of triangle `i` from its winding (right-hand rule).
    ///
    /// # Panics
    /// If `i >= num_triangles()`.
    pub fn normal(&self, i: u32) -> Vec3 {
        self.normals[i as usize]
    }

    /// Every triangle whose closest point to `p` is within `r` (inclusive) of `p`, in ascending
    /// order, written to `out` (cleared first). BVH-accelerated.
    pub fn triangles_within(&self, p: &Point3, r: f64, out: &mut Vec<u32>) {
        out.clear();
        if r.is_nan() || r < 0.0 {
            return;
        }
        let r2 = r * r;
        self.trimesh.bvh().traverse(|node: &BvhNode| {
            if aabb_dist2(node, p) > r2 {
                return TraversalAction::Prune;
            }
            if let Some(i) = node.leaf_data() {
                let (q, _) = self.closest_point_on_triangle(i, p);
                if (q - p).norm_squared() <= r2 {
                    out.push(i);
                }
            }
            TraversalAction::Continue
        });
        out.sort_unstable();
    }

    /// Closest point of triangle `i` to `p`, and the feature it lies on (Ericson, *Real-Time
    /// Collision Detection*, §5.1.5, Voronoi regions). A point whose projection falls exactly on
    /// an edge or vertex gets that edge or vertex (region tests use `≤`), so two coplanar
    /// neighbours both report `Edge` for a point straight above their shared edge.
    ///
    /// # Panics
    /// If `i >= num_triangles()`.
    pub fn closest_point_on_triangle(&self, i: u32, p: &Point3) -> (Point3, TriFeature) {
        assert!(
            (i as usize) < self.mesh.triangles.len(),
            "triangle {i} out of range"
        );
        let [a, b, c] = self.closure[i as usize];
        closest_point_triangle(p, &a, &b, &c)
    }

    /// The triangle across each edge (edge `k` = vertices `k`, `k+1`), or `None` for an open
    /// edge or a non-manifold edge (three or more triangles; see
    /// [`MeshDiagnostics::non_manifold_edges`]).
    ///
    /// # Panics
    /// If `i >= num_triangles()`.
    pub fn edge_neighbors(&self, i: u32) -> [Option<u32>; 3] {
        self.neighbors[i as usize]
    }

    /// Signed bend angle (rad) across edge `k` of triangle `i`, seen from the side the normals
    /// point to (the fluid side for MFiX walls): the angle between the two unit normals, positive
    /// for a **ridge** (the neighbour falls away behind the normal side: convex towards the
    /// particles, where edge contacts are real) and negative for a **valley** (concave: a sphere
    /// touching both faces gets two face contacts, never an edge contact). About 0 for coplanar
    /// neighbours. `None` for an open or non-manifold edge, or when the two triangles traverse the
    /// edge in the same direction (inconsistent winding), or for `k > 2`.
    ///
    /// # Panics
    /// If `i >= num_triangles()`.
    pub fn edge_bend_angle(&self, i: u32, k: u8) -> Option<f64> {
        if k > 2 {
            return None;
        }
        let j = self.neighbors[i as usize][k as usize]?;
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

    /// Merged vertex ids of triangle `i`.
    ///
    /// # Panics
    /// If `i >= num_triangles()`.
    pub fn vertex_index(&self, i: u32) -> [u32; 3] {
        self.mesh.triangles[i as usize]
    }

    /// Triangles using merged vertex `v`, ascending; empty for an unknown vertex.
    pub fn triangles_at_vertex(&self, v: u32) -> &[u32] {
        let v = v as usize;
        if v + 1 >= self.vertex_tri_start.len() {
            return &[];
        }
        &self.vertex_tris[self.vertex_tri_start[v] as usize..self.vertex_tri_start[v + 1] as usize]
    }

    /// Unsigned distance (m) from `p` to the mesh surface (caps excluded), BVH best-first.
    pub fn distance(&self, p: &Point3) -> f64 {
        self.closest_point(p)
            .map_or(f64::INFINITY, |(_, q, _)| (q - p).norm())
    }

    /// The distance (m) from `p` to the mesh if it is at most `max`, else `None`. Faster than
    /// [`distance`](Self::distance) when `max` is small: BVH nodes farther than `max` are
    /// never opened.
    pub fn distance_up_to(&self, p: &Point3, max: f64) -> Option<f64> {
        if max.is_nan() || max < 0.0 {
            return None;
        }
        // find_best keeps only costs strictly below its bound, and max² may round below the
        // squared distance whose root is max: widen by a few ulps, then check `d <= max`.
        let bound = (max * max * (1.0 + 8.0 * f64::EPSILON)).next_up();
        let (_, d2) = self.trimesh.bvh().find_best(
            bound,
            |node: &BvhNode, _| aabb_dist2(node, p),
            |i, _| {
                let (q, _) = self.closest_point_on_triangle(i, p);
                Some((q - p).norm_squared())
            },
        )?;
        let d = d2.sqrt();
        (d <= max).then_some(d)
    }

    /// Whether some triangle has its closest point within `r` (inclusive) of `p`: the
    /// early-exit form of `distance(p) <= r`, for clearance checks while seeding.
    pub fn is_within(&self, p: &Point3, r: f64) -> bool {
        if r.is_nan() || r < 0.0 {
            return false;
        }
        let r2 = r * r;
        let mut found = false;
        self.trimesh.bvh().traverse(|node: &BvhNode| {
            if aabb_dist2(node, p) > r2 {
                return TraversalAction::Prune;
            }
            if let Some(i) = node.leaf_data() {
                let (q, _) = self.closest_point_on_triangle(i, p);
                if (q - p).norm_squared() <= r2 {
                    found = true;
                    return TraversalAction::EarlyExit;
                }
            }
            TraversalAction::Continue
        });
        found
    }

    /// The closest point of the mesh to `p`: `(triangle, point, feature)`; ties go to the
    /// triangle the BVH visits first. `None` only for a non-finite `p`.
    pub fn closest_point(&self, p: &Point3) -> Option<(u32, Point3, TriFeature)> {
        let (i, _) = self.trimesh.bvh().find_best(
            f64::INFINITY,
            |node: &BvhNode, _| aabb_dist2(node, p),
            |i, _| {
                let (q, _) = self.closest_point_on_triangle(i, p);
                Some((q - p).norm_squared())
            },
        )?;
        let (q, f) = self.closest_point_on_triangle(i, p);
        Some((i, q, f))
    }

    /// Whether `p` is inside the capped closure (see the type-level docs for the definition).
    pub fn is_inside(&self, p: &Point3) -> bool {
        if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
            return false;
        }
        let (lo, hi) = self.bounds;
        let t = self.surface_tol;
        if p.x < lo[0] - t
            || p.y < lo[1] - t
            || p.z < lo[2] - t
            || p.x > hi[0] + t
            || p.y > hi[1] + t
            || p.z > hi[2] + t
        {
            return false;
        }
        let mut last = false;
        for d in RAY_DIRS {
            let d = Vec3::from(d).normalize();
            match self.ray_parity(p, &d) {
                RayResult::OnSurface => return true,
                RayResult::Parity(odd) => return odd,
                RayResult::Ambiguous(odd) => last = odd,
            }
        }
        last
    }

    fn ray_parity(&self, o: &Point3, d: &Vec3) -> RayResult {
        let inv = Vec3::new(1.0 / d.x, 1.0 / d.y, 1.0 / d.z);
        let mut crossings = 0u32;
        let mut ambiguous = false;
        let mut on_surface = false;
        let tol = self.surface_tol;
        self.closure_bvh.traverse(|node: &BvhNode| {
            if !ray_hits_aabb(node, o, &inv, tol) {
                return TraversalAction::Prune;
            }
            if let Some(i) = node.leaf_data() {
                let [a, b, c] = &self.closure[i as usize];
                match ray_triangle(o, d, a, b, c, tol) {
                    Hit::Miss => {}
                    Hit::Cross => crossings += 1,
                    Hit::Graze => {
                        crossings += 1;
                        ambiguous = true;
                    }
                    Hit::Origin => {
                        on_surface = true;
                        return TraversalAction::EarlyExit;
                    }
                }
            }
            TraversalAction::Continue
        });
        if on_surface {
            RayResult::OnSurface
        } else if ambiguous {
            RayResult::Ambiguous(crossings % 2 == 1)
        } else {
            RayResult::Parity(crossings % 2 == 1)
        }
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
        &self.closure[self.mesh.triangles.len()..]
    }
}

enum RayResult {
    OnSurface,
    Parity(bool),
    Ambiguous(bool),
}

enum Hit {
    Miss,
    Cross,
    Graze,
    Origin,
}

/// Möller–Trumbore ray/triangle with a classification of unsafe hits.
#[inline]
fn ray_triangle(o: &Point3, d: &Vec3, a: &Point3, b: &Point3, c: &Point3, tol: f64) -> Hit {
    let e1 = b - a;
    let e2 = c - a;
    let pv = d.cross(&e2);
    let det = e1.dot(&pv);
    let s = o - a;
    let n = e1.cross(&e2);
    let n_len = n.norm();
    if det.abs() <= 1e-12 * n_len {
        // Ray parallel to the plane: unsafe only if it runs within the plane.
        let dist = n.dot(&s).abs() / n_len;
        if dist <= tol {
            // The origin may even lie on this triangle; treat as grazing.
            return Hit::Graze;
        }
        return Hit::Miss;
    }
    let inv = 1.0 / det;
    let u = s.dot(&pv) * inv;
    if !(-BARY_EPS..=1.0 + BARY_EPS).contains(&u) {
        return Hit::Miss;
    }
    let q = s.cross(&e1);
    let v = d.dot(&q) * inv;
    if v < -BARY_EPS || u + v > 1.0 + BARY_EPS {
        return Hit::Miss;
    }
    let t = e2.dot(&q) * inv;
    if t.abs() <= tol {
        return Hit::Origin;
    }
    if t < 0.0 {
        return Hit::Miss;
    }
    if u < BARY_EPS || v < BARY_EPS || u + v > 1.0 - BARY_EPS {
        return Hit::Graze;
    }
    Hit::Cross
}

#[inline]
fn ray_hits_aabb(node: &BvhNode, o: &Point3, inv: &Vec3, tol: f64) -> bool {
    let mins = node.mins();
    let maxs = node.maxs();
    let mut tmin = f64::NEG_INFINITY;
    let mut tmax = f64::INFINITY;
    for k in 0..3 {
        let t1 = (mins[k] - tol - o[k]) * inv[k];
        let t2 = (maxs[k] + tol - o[k]) * inv[k];
        tmin = tmin.max(t1.min(t2));
        tmax = tmax.min(t1.max(t2));
    }
    tmax >= tmin.max(0.0)
}

#[inline]
fn aabb_dist2(node: &BvhNode, p: &Point3) -> f64 {
    let mins = node.mins();
    let maxs = node.maxs();
    let mut d2 = 0.0;
    for k in 0..3 {
        let e = (mins[k] - p[k]).max(p[k] - maxs[k]).max(0.0);
        d2 += e * e;
    }
    d2
}

/// Closest point on triangle `abc` to `p`, with the feature it lies on (Ericson, Real-Time
/// Collision Detection §5.1.5). The one implementation: [`WallMesh`] and the solver's walls
/// both call it.
#[inline]
pub fn closest_point_triangle(
    p: &Point3,
    a: &Point3,
    b: &Point3,
    c: &Point3,
) -> (Point3, TriFeature) {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(&ap);
    let d2 = ac.dot(&ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (*a, TriFeature::Vertex(0));
    }
    let bp = p - b;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (*b, TriFeature::Vertex(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (a + ab * v, TriFeature::Edge(0));
    }
    let cp = p - c;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (*c, TriFeature::Vertex(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + ac * w, TriFeature::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + (c - b) * w, TriFeature::Edge(1));
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    (a + ab * v + ac * w, TriFeature::Face)
}

fn mesh_bounds(mesh: &MeshData) -> ([f64; 3], [f64; 3]) {
    mesh.bounds().unwrap_or(([0.0; 3], [0.0; 3]))
}

/// Merge vertices: in order of first use by the triangles, each vertex joins the first earlier
/// representative within `tol` (smallest id among those in the 27 neighbouring grid cells),
/// else becomes a new representative. Returns the merged mesh (unused vertices dropped) and the
/// number of used input vertices merged away.
fn merge_vertices(mesh: &MeshData, tol: f64) -> (MeshData, usize) {
    let mut map: Vec<Option<u32>> = vec![None; mesh.vertices.len()];
    let mut out = MeshData::default();
    let mut used = 0usize;
    let mut exact: HashMap<[u64; 3], u32> = HashMap::new();
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    let cell = |x: f64| -> i64 {
        // Saturating float-to-int conversion keeps absurd coordinates in range.
        (x / tol).floor() as i64
    };
    let tol2 = tol * tol;
    let mut triangles = Vec::with_capacity(mesh.triangles.len());
    for t in &mesh.triangles {
        let mut nt = [0u32; 3];
        for (k, &vi) in t.iter().enumerate() {
            if let Some(id) = map[vi as usize] {
                nt[k] = id;
                continue;
            }
            used += 1;
            let p = mesh.vertices[vi as usize];
            let key = p.map(|x| (x + 0.0).to_bits());
            let mut found = if tol > 0.0 {
                None
            } else {
                exact.get(&key).copied()
            };
            if tol > 0.0 {
                let c = p.map(cell);
                let mut best: Option<u32> = None;
                for dx in -1..=1i64 {
                    for dy in -1..=1i64 {
                        for dz in -1..=1i64 {
                            let key = [
                                c[0].saturating_add(dx),
                                c[1].saturating_add(dy),
                                c[2].saturating_add(dz),
                            ];
                            if let Some(list) = grid.get(&key) {
                                for &id in list {
                                    let q = out.vertices[id as usize];
                                    let d2 = (p[0] - q[0]).powi(2)
                                        + (p[1] - q[1]).powi(2)
                                        + (p[2] - q[2]).powi(2);
                                    if d2 <= tol2 && best.is_none_or(|b| id < b) {
                                        best = Some(id);
                                    }
                                }
                            }
                        }
                    }
                }
                found = best;
            }
            let id = match found {
                Some(id) => id,
                None => {
                    let id = out.vertices.len() as u32;
                    out.vertices.push(p);
                    exact.insert(key, id);
                    if tol > 0.0 {
                        grid.entry(p.map(cell)).or_default().push(id);
                    }
                    id
                }
            };
            map[vi as usize] = Some(id);
            nt[k] = id;
        }
        triangles.push(nt);
    }
    out.triangles = triangles;
    let merged_away = used - out.vertices.len();
    (out, merged_away)
}

/// Chain directed open edges into loops. At a vertex with several outgoing open edges (two
/// loops touching) the smallest next vertex id is taken. Returns (closed loops, open chains).
fn trace_loops(directed: &[(u32, u32)]) -> (Vec<Vec<u32>>, Vec<Vec<u32>>) {
    let mut sorted: Vec<(u32, u32)> = directed.to_vec();
    sorted.sort_unstable();
    let mut used = vec![false; sorted.len()];
    let find_out = |v: u32, used: &[bool]| -> Option<usize> {
        let start = sorted.partition_point(|e| e.0 < v);
        (start..sorted.len())
            .take_while(|&i| sorted[i].0 == v)
            .find(|&i| !used[i])
    };
    let mut loops = Vec::new();
    let mut chains = Vec::new();
    for s in 0..sorted.len() {
        if used[s] {
            continue;
        }
        used[s] = true;
        let start = sorted[s].0;
        let mut chain = vec![start];
        let mut cur = sorted[s].1;
        loop {
            if cur == start {
                loops.push(chain);
                break;
            }
            chain.push(cur);
            match find_out(cur, &used) {
                Some(e) => {
                    used[e] = true;
                    cur = sorted[e].1;
                }
                None => {
                    chains.push(chain);
                    break;
                }
            }
        }
    }
    (loops, chains)
}

fn loop_centroid(mesh: &MeshData, l: &[u32]) -> Point3 {
    let mut c = Vec3::zeros();
    for &v in l {
        c += Vec3::from(mesh.vertices[v as usize]);
    }
    Point3::from(c / l.len() as f64)
}

fn describe_loop(mesh: &MeshData, l: &[u32]) -> BoundaryLoop {
    let c = loop_centroid(mesh, l);
    // Newell normal of the cap as wound in the closure (reverse loop order).
    let mut n = Vec3::zeros();
    for w in 0..l.len() {
        let a = Point3::from(mesh.vertices[l[w] as usize]) - c;
        let b = Point3::from(mesh.vertices[l[(w + 1) % l.len()] as usize]) - c;
        n += b.cross(&a);
    }
    let len = n.norm();
    let unit = if len > 0.0 { n / len } else { Vec3::zeros() };
    let max_plane_deviation = l
        .iter()
        .map(|&v| {
            (Point3::from(mesh.vertices[v as usize]) - c)
                .dot(&unit)
                .abs()
        })
        .fold(0.0, f64::max);
    BoundaryLoop {
        vertices: l.to_vec(),
        cap_area: 0.5 * len,
        cap_normal: unit,
        max_plane_deviation,
    }
}
