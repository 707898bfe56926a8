//! Facets of zero area: MFiX reads them (and they cannot touch a particle: no point of a
//! segment or a point is closer to a sphere than the facets around it); polydem's wall mesh
//! needs a normal on every facet, so they are dropped and counted.

use polydem_core::MeshData;

/// Whether the triangle a, b, c has zero area as the wall mesh judges it: two corners within
/// `tol` of each other, or |(b − a) × (c − a)| ≤ 1e-12·(longest edge)².
pub fn is_zero_area(a: [f64; 3], b: [f64; 3], c: [f64; 3], tol: f64) -> bool {
    let d = |p: [f64; 3], q: [f64; 3]| [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
    let n2 = |v: [f64; 3]| v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    let (ab, ac, bc) = (d(a, b), d(a, c), d(b, c));
    let t2 = tol * tol;
    if n2(ab) <= t2 || n2(ac) <= t2 || n2(bc) <= t2 {
        return true;
    }
    let x = [
        ab[1] * ac[2] - ab[2] * ac[1],
        ab[2] * ac[0] - ab[0] * ac[2],
        ab[0] * ac[1] - ab[1] * ac[0],
    ];
    let longest = n2(ab).max(n2(ac)).max(n2(bc));
    n2(x).sqrt() <= 1e-12 * longest
}

/// `mesh` without its zero-area triangles (corners closer than `tol` count as one), and how
/// many were dropped.
pub fn drop_zero_area(mesh: &MeshData, tol: f64) -> (MeshData, usize) {
    let keep: Vec<[u32; 3]> = mesh
        .triangles
        .iter()
        .copied()
        .filter(|t| {
            let [a, b, c] = t.map(|v| mesh.vertices[v as usize]);
            !(t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || is_zero_area(a, b, c, tol))
        })
        .collect();
    let dropped = mesh.triangles.len() - keep.len();
    (
        MeshData {
            vertices: mesh.vertices.clone(),
            triangles: keep,
        },
        dropped,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slivers_points_and_repeated_corners_are_dropped_and_counted() {
        let m = MeshData {
            vertices: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [2.0, 0.0, 0.0],   // collinear with 0 and 1
                [1e-12, 0.0, 0.0], // within tol of 0
            ],
            triangles: vec![[0, 1, 2], [0, 1, 3], [0, 0, 2], [4, 0, 2]],
        };
        let (clean, n) = drop_zero_area(&m, 1e-9);
        assert_eq!(n, 3);
        assert_eq!(clean.triangles, vec![[0, 1, 2]]);
        assert!(!is_zero_area(
            [0.0; 3],
            [1.0, 0.0, 0.0],
            [0.0, 1e-6, 0.0],
            1e-9
        ));
    }
}
