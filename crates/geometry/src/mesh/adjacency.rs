//! Adjacency of a welded mesh, built once: the triangle across each edge, the triangles at
//! each vertex (its fan), the vertices joined to each vertex by an edge (its ring), and the
//! edges that are open, non-manifold or inconsistently wound.
//!
//! Edge `k` of a triangle joins its vertices `k` and `(k + 1) % 3`.

use crate::MeshData;

/// One edge of one triangle: edge `edge` (0, 1 or 2) of triangle `triangle`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct EdgeRef {
    /// The triangle.
    pub triangle: u32,
    /// Which of its edges: `edge` joins its vertices `edge` and `(edge + 1) % 3`.
    pub edge: u8,
}

/// Adjacency tables of a mesh (see the module docs). Edge lists hold vertex-id pairs `[a, b]`
/// with `a < b`, sorted.
#[derive(Debug, Clone)]
pub(crate) struct Adjacency {
    /// Per triangle and edge: the same edge in the one other triangle using it; `None` for an
    /// open edge and for a non-manifold one (three or more triangles).
    pub across: Vec<[Option<EdgeRef>; 3]>,
    /// Vertex → triangles (CSR: `fan[fan_start[v]..fan_start[v + 1]]`), ascending.
    pub fan_start: Vec<u32>,
    pub fan: Vec<u32>,
    /// Vertex → vertices joined to it by an edge (CSR), ascending.
    pub ring_start: Vec<u32>,
    pub ring: Vec<u32>,
    /// Edges used by exactly one triangle.
    pub open_edges: Vec<[u32; 2]>,
    /// The open edges directed as their triangle traverses them, in the order of `open_edges`.
    pub open_directed: Vec<(u32, u32)>,
    /// Edges used by three or more triangles.
    pub non_manifold_edges: Vec<[u32; 2]>,
    /// Edges whose two triangles traverse them in the same direction.
    pub inconsistent_edges: Vec<[u32; 2]>,
}

impl Adjacency {
    /// The adjacency of `mesh` (indices already checked to be in range). Vertices no triangle
    /// uses get an empty fan and ring.
    pub fn new(mesh: &MeshData) -> Adjacency {
        let nt = mesh.triangles.len();
        let nv = mesh.vertices.len();
        let (fan_start, fan) = csr(
            nv,
            mesh.triangles
                .iter()
                .enumerate()
                .flat_map(|(i, t)| t.iter().map(move |&v| (v, i as u32))),
        );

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
        let mut across = vec![[None; 3]; nt];
        let mut keys: Vec<[u32; 2]> = Vec::new();
        let mut open_edges = Vec::new();
        let mut open_directed = Vec::new();
        let mut non_manifold_edges = Vec::new();
        let mut inconsistent_edges = Vec::new();
        let mut g = 0;
        while g < edges.len() {
            let mut h = g + 1;
            while h < edges.len() && edges[h].0 == edges[g].0 && edges[h].1 == edges[g].1 {
                h += 1;
            }
            let group = &edges[g..h];
            let key = [edges[g].0, edges[g].1];
            keys.push(key);
            match group.len() {
                1 => {
                    let (lo, hi, _, _, fwd) = group[0];
                    open_edges.push(key);
                    open_directed.push(if fwd { (lo, hi) } else { (hi, lo) });
                }
                2 => {
                    let (e0, e1) = (group[0], group[1]);
                    across[e0.2 as usize][e0.3 as usize] = Some(EdgeRef {
                        triangle: e1.2,
                        edge: e1.3,
                    });
                    across[e1.2 as usize][e1.3 as usize] = Some(EdgeRef {
                        triangle: e0.2,
                        edge: e0.3,
                    });
                    if e0.4 == e1.4 {
                        inconsistent_edges.push(key);
                    }
                }
                _ => non_manifold_edges.push(key),
            }
            g = h;
        }
        // Keys ascend by (min, max), so each vertex's ring comes out ascending: first the
        // smaller neighbours (keys (w, v)), then the larger (keys (v, w)).
        let (ring_start, ring) = csr(nv, keys.iter().flat_map(|&[a, b]| [(a, b), (b, a)]));
        Adjacency {
            across,
            fan_start,
            fan,
            ring_start,
            ring,
            open_edges,
            open_directed,
            non_manifold_edges,
            inconsistent_edges,
        }
    }

    /// Triangles at vertex `v`, ascending; empty for an unknown vertex.
    pub fn fan(&self, v: u32) -> &[u32] {
        row(&self.fan_start, &self.fan, v)
    }

    /// Vertices joined to `v` by an edge, ascending; empty for an unknown vertex.
    pub fn ring(&self, v: u32) -> &[u32] {
        row(&self.ring_start, &self.ring, v)
    }
}

/// Compressed rows of `(row, value)` pairs over `n` rows, each row in the order given.
fn csr(n: usize, pairs: impl Iterator<Item = (u32, u32)> + Clone) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; n + 1];
    for (r, _) in pairs.clone() {
        start[r as usize + 1] += 1;
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut values = vec![0u32; start[n] as usize];
    for (r, v) in pairs {
        values[fill[r as usize] as usize] = v;
        fill[r as usize] += 1;
    }
    (start, values)
}

fn row<'a>(start: &[u32], values: &'a [u32], v: u32) -> &'a [u32] {
    let v = v as usize;
    if v + 1 >= start.len() {
        return &[];
    }
    &values[start[v] as usize..start[v + 1] as usize]
}
