//! Triangle meshes the translation builds or changes before the scene reads them: MFiX's
//! placement of an STL (GUI transforms, `scale_stl`/`tx_stl`…, flipped normals), implicit
//! shapes sampled into a surface ([`implicit`], [`isosurface`]), and facets of zero area
//! dropped ([`clean`]; [`stl_read`] reads the files the geometry reader refuses for them).

pub mod clean;
pub mod implicit;
pub mod isosurface;
pub mod stl_read;

use polydem_core::MeshData;

/// Append `b`'s triangles (and vertices) to `a`.
pub fn append(a: &mut MeshData, b: &MeshData) {
    let off = a.vertices.len() as u32;
    a.vertices.extend_from_slice(&b.vertices);
    a.triangles
        .extend(b.triangles.iter().map(|t| t.map(|v| v + off)));
}

/// Reverse every triangle's winding (its normal turns round).
pub fn flip(m: &mut MeshData) {
    for t in &mut m.triangles {
        t.swap(1, 2);
    }
}

/// The mean of the distinct vertices (VTK's centre of mass of a point set, unweighted).
pub fn vertex_centroid(m: &MeshData) -> [f64; 3] {
    let mut seen: Vec<[u64; 3]> = m.vertices.iter().map(|v| v.map(f64::to_bits)).collect();
    seen.sort_unstable();
    seen.dedup();
    let n = seen.len().max(1) as f64;
    let mut c = [0.0; 3];
    for v in &seen {
        for a in 0..3 {
            c[a] += f64::from_bits(v[a]) / n;
        }
    }
    c
}

/// A placement as MFiX's GUI composes it: p' = Rz·Ry·Rx·S·(p − c) + c + t (rotations in
/// degrees about x, then y, then z; S a per-axis scale).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// The centre turned and scaled about, m.
    pub centre: [f64; 3],
    /// Per-axis scale.
    pub scale: [f64; 3],
    /// Rotations about x, y, z, degrees.
    pub rotation: [f64; 3],
    /// Translation applied last, m.
    pub translation: [f64; 3],
}

impl Placement {
    /// Whether it moves nothing.
    pub fn is_identity(&self) -> bool {
        self.scale == [1.0; 3] && self.rotation == [0.0; 3] && self.translation == [0.0; 3]
    }

    /// `p` placed.
    pub fn apply(&self, p: [f64; 3]) -> [f64; 3] {
        let mut q: [f64; 3] = std::array::from_fn(|a| (p[a] - self.centre[a]) * self.scale[a]);
        for (axis, deg) in self.rotation.iter().enumerate() {
            if *deg == 0.0 {
                continue;
            }
            let (s, c) = deg.to_radians().sin_cos();
            let (u, w) = match axis {
                0 => (1, 2),
                1 => (2, 0),
                _ => (0, 1),
            };
            let (qu, qw) = (q[u], q[w]);
            q[u] = c * qu - s * qw;
            q[w] = s * qu + c * qw;
        }
        std::array::from_fn(|a| q[a] + self.centre[a] + self.translation[a])
    }

    /// Every vertex of `m` placed; a mirroring scale (negative determinant) also reverses the
    /// winding, so the normals stay on the same side of the surface.
    pub fn apply_to(&self, m: &mut MeshData) {
        for v in &mut m.vertices {
            *v = self.apply(*v);
        }
        if self.scale.iter().filter(|s| **s < 0.0).count() % 2 == 1 {
            flip(m);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_placement_scales_turns_about_its_centre_then_translates() {
        // (1, 0, 0) about c = (1, 1, 0): p − c = (0, −1, 0), ×2 → (0, −2, 0), 90° about z →
        // (2, 0, 0), + c + t = (3, 1, 0) + (0, 0, 0.5).
        let p = Placement {
            centre: [1.0, 1.0, 0.0],
            scale: [2.0; 3],
            rotation: [0.0, 0.0, 90.0],
            translation: [0.0, 0.0, 0.5],
        };
        let q = p.apply([1.0, 0.0, 0.0]);
        for (a, b) in q.iter().zip([3.0, 1.0, 0.5]) {
            assert!((a - b).abs() < 1e-12, "{q:?}");
        }
        let still = Placement {
            centre: [1.0; 3],
            scale: [1.0; 3],
            rotation: [0.0; 3],
            translation: [0.0; 3],
        };
        assert!(still.is_identity() && !p.is_identity());
    }

    #[test]
    fn append_flip_and_centroid() {
        let mut a = MeshData {
            vertices: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            triangles: vec![[0, 1, 2]],
        };
        let b = a.clone();
        append(&mut a, &b);
        assert_eq!(a.triangles, vec![[0, 1, 2], [3, 4, 5]]);
        flip(&mut a);
        assert_eq!(a.triangles[0], [0, 2, 1]);
        // Duplicated vertices count once: the centroid of the three distinct points.
        let c = vertex_centroid(&a);
        assert!((c[0] - 1.0 / 3.0).abs() < 1e-15 && (c[1] - 1.0 / 3.0).abs() < 1e-15);
    }
}
