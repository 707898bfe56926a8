//! Plain triangle-mesh data.

/// A triangle mesh as plain arrays: vertex positions (m) and triangles as vertex indices.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MeshData {
    /// Vertex positions in metres.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles, counter-clockwise seen from the side the normal points to.
    pub triangles: Vec<[u32; 3]>,
}

impl MeshData {
    /// Axis-aligned bounds `(min, max)`, or `None` for a mesh without vertices.
    pub fn bounds(&self) -> Option<([f64; 3], [f64; 3])> {
        let first = *self.vertices.first()?;
        let mut lo = first;
        let mut hi = first;
        for v in &self.vertices {
            for k in 0..3 {
                lo[k] = lo[k].min(v[k]);
                hi[k] = hi[k].max(v[k]);
            }
        }
        Some((lo, hi))
    }
}
