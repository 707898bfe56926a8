//! Welding: the vertices of a triangle soup made shared, two ways for two users.
//!
//! - [`merge_within`] (walls for seeding, inside tests and diagnostics): in order of first
//!   use by the triangles, each vertex joins the first earlier representative within a
//!   tolerance; vertices no triangle uses are dropped; −0.0 and +0.0 are one coordinate.
//! - [`weld_bitwise`] (the solver's walls): vertices with bit-identical coordinates become one,
//!   numbered in the order of the input's vertex list; every vertex is kept, used or not.

use std::collections::HashMap;

use crate::{GeometryError, MeshData};

/// Default vertex-merge tolerance, relative to the diagonal of the mesh's bounding box.
///
/// `1e-8` of the diagonal (2 nm for the 0.22 m hopper) is far below any DEM length (particles
/// are ≥ 1e-5 of a vessel) and far above the rounding of coordinates computed along different
/// arithmetic paths in `f64` (~1e-16 relative) or of the same `f64` stored twice as `f32`
/// (which rounds identically). Vertices of a binary (f32) STL that were *meant* to coincide but
/// were computed separately in `f32` differ by ~1e-7 relative; use
/// [`WallMesh::with_merge_tolerance`](crate::WallMesh::with_merge_tolerance) for those.
pub const MERGE_TOLERANCE_REL: f64 = 1e-8;

/// Merge vertices: in order of first use by the triangles, each vertex joins the first earlier
/// representative within `tol` (smallest id among those in the 27 neighbouring grid cells),
/// else becomes a new representative. Returns the merged mesh (unused vertices dropped) and the
/// number of used input vertices merged away.
pub(crate) fn merge_within(mesh: &MeshData, tol: f64) -> (MeshData, usize) {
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

/// Weld vertices with bit-identical coordinates (an STL file repeats each vertex per facet):
/// every input vertex, in input order, maps to the first vertex with the same bits (so −0.0
/// and +0.0 stay apart). Returns the welded vertices and the map from input vertex to welded
/// vertex.
///
/// # Errors
/// [`GeometryError::NonFiniteVertex`] for the first vertex with a NaN or infinite coordinate,
/// used or not.
pub(crate) fn weld_bitwise(
    mesh: &MeshData,
    source_name: &str,
) -> Result<(Vec<[f64; 3]>, Vec<u32>), GeometryError> {
    let mut first: HashMap<[u64; 3], u32> = HashMap::new();
    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut remap = Vec::with_capacity(mesh.vertices.len());
    for (k, v) in mesh.vertices.iter().enumerate() {
        if !v.iter().all(|c| c.is_finite()) {
            return Err(GeometryError::NonFiniteVertex {
                source_name: source_name.to_owned(),
                vertex: k,
            });
        }
        let id = *first.entry(v.map(f64::to_bits)).or_insert_with(|| {
            vertices.push(*v);
            (vertices.len() - 1) as u32
        });
        remap.push(id);
    }
    Ok((vertices, remap))
}
