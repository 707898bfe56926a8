//! Diagnostics of a mesh: duplicate triangles, boundary loops (closed chains of open edges)
//! and open chains, orientation, gathered in [`MeshDiagnostics`]. Problems are reported, never
//! raised.

use crate::{Point3, TriangleMesh, Vec3};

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

/// Topology and orientation report of a [`WallMesh`](crate::WallMesh). Problems are reported
/// here, never as panics or errors (except zero-area triangles, which
/// [`WallMesh::new`](crate::WallMesh::new) rejects).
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
    /// Closed chains of open edges; each is capped for
    /// [`WallMesh::is_inside`](crate::WallMesh::is_inside) and
    /// [`WallMesh::enclosed_volume`](crate::WallMesh::enclosed_volume).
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

/// Pairs `(i, j)`, `i < j`, of triangles with the same three vertices, sorted.
pub(crate) fn duplicate_triangles(triangles: &[[u32; 3]]) -> Vec<(u32, u32)> {
    let mut sorted_tris: Vec<([u32; 3], u32)> = triangles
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
    duplicate_triangles
}

/// Orientation of the capped surface: [`Orientation::Inconsistent`] when some edge is
/// non-manifold or inconsistently wound or some open chain is not closed, else by the sign
/// of the capped volume.
pub(crate) fn orientation(
    mesh: &TriangleMesh,
    open_chains: &[Vec<u32>],
    signed_volume: f64,
) -> Orientation {
    if !mesh.inconsistent_edges().is_empty()
        || !mesh.non_manifold_edges().is_empty()
        || !open_chains.is_empty()
    {
        Orientation::Inconsistent
    } else if signed_volume < 0.0 {
        Orientation::Inward
    } else {
        Orientation::Outward
    }
}

/// Chain directed open edges into loops. At a vertex with several outgoing open edges (two
/// loops touching) the smallest next vertex id is taken. Returns (closed loops, open chains).
pub(crate) fn trace_loops(directed: &[(u32, u32)]) -> (Vec<Vec<u32>>, Vec<Vec<u32>>) {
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

pub(crate) fn loop_centroid(mesh: &TriangleMesh, l: &[u32]) -> Point3 {
    let mut c = Vec3::zeros();
    for &v in l {
        c += Vec3::from(mesh.vertices()[v as usize]);
    }
    Point3::from(c / l.len() as f64)
}

pub(crate) fn describe_loop(mesh: &TriangleMesh, l: &[u32]) -> BoundaryLoop {
    let c = loop_centroid(mesh, l);
    // Newell normal of the cap as wound in the closure (reverse loop order).
    let mut n = Vec3::zeros();
    for w in 0..l.len() {
        let a = Point3::from(mesh.vertices()[l[w] as usize]) - c;
        let b = Point3::from(mesh.vertices()[l[(w + 1) % l.len()] as usize]) - c;
        n += b.cross(&a);
    }
    let len = n.norm();
    let unit = if len > 0.0 { n / len } else { Vec3::zeros() };
    let max_plane_deviation = l
        .iter()
        .map(|&v| {
            (Point3::from(mesh.vertices()[v as usize]) - c)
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
