//! The volume a closed triangle surface encloses, by the divergence theorem.

use crate::Point3;

/// Signed volume (m³) enclosed by `triangles` (a closed surface): the sum of the signed
/// tetrahedra from `centre` to each triangle, `a·(b × c)/6` with corners relative to `centre`
/// (a point near the surface keeps the terms small). Positive when the triangles' normals point
/// outward.
pub(super) fn signed_volume(triangles: &[[Point3; 3]], centre: &Point3) -> f64 {
    let mut six_v = 0.0;
    for [a, b, c] in triangles {
        let (a, b, c) = (a - centre, b - centre, c - centre);
        six_v += a.dot(&b.cross(&c));
    }
    six_v / 6.0
}
