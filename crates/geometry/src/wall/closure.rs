//! The closure of a wall: its triangles plus a cap over each boundary loop, with a BVH, and
//! the inside test by ray parity over it.
//!
//! A cap is the fan of triangles from the loop's vertex centroid to its edges, which for a
//! planar loop is exactly the planar polygon the loop bounds (any fan point gives the same
//! region for parity and the same volume).

use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy, BvhNode, TraversalAction};

use super::diagnostics::loop_centroid;
use crate::{Point3, TriangleMesh, Vec3};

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

/// Mesh triangles followed by cap triangles, as points, with a BVH over them.
#[derive(Debug, Clone)]
pub(super) struct Closure {
    triangles: Vec<[Point3; 3]>,
    mesh_triangles: usize,
    bvh: Bvh,
}

impl Closure {
    /// The mesh's triangles and cap fans `(c, b, a)` over each directed loop edge `a → b`, so
    /// every loop edge is traversed once each way.
    pub(super) fn new(mesh: &TriangleMesh, loops: &[Vec<u32>]) -> Closure {
        let vertices = mesh.vertices();
        let mut triangles: Vec<[Point3; 3]> = (0..mesh.num_triangles() as u32)
            .map(|i| mesh.corners(i))
            .collect();
        for l in loops {
            let c = loop_centroid(mesh, l);
            for w in 0..l.len() {
                let a = Point3::from(vertices[l[w] as usize]);
                let b = Point3::from(vertices[l[(w + 1) % l.len()] as usize]);
                triangles.push([c, b, a]);
            }
        }
        let aabbs: Vec<Aabb> = triangles
            .iter()
            .map(|[a, b, c]| Aabb::new(a.inf(b).inf(c), a.sup(b).sup(c)))
            .collect();
        let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &aabbs);
        Closure {
            triangles,
            mesh_triangles: mesh.num_triangles(),
            bvh,
        }
    }

    /// Every closure triangle: the mesh's, then the caps'.
    pub(super) fn triangles(&self) -> &[[Point3; 3]] {
        &self.triangles
    }

    /// Corners of mesh triangle `i` (stored here for the queries; the caller checks that
    /// `i` is a mesh triangle, not a cap).
    #[inline]
    pub(super) fn mesh_triangle(&self, i: u32) -> &[Point3; 3] {
        &self.triangles[i as usize]
    }

    /// The cap triangles (one fan per boundary loop, in loop order).
    pub(super) fn caps(&self) -> &[[Point3; 3]] {
        &self.triangles[self.mesh_triangles..]
    }

    /// Whether `p` lies inside the closure: odd parity along the first ray direction whose
    /// hits are all clean; on the surface (within `tol`) counts as inside; `bounds` (the
    /// mesh's) culls points far outside first.
    pub(super) fn contains(&self, p: &Point3, bounds: ([f64; 3], [f64; 3]), tol: f64) -> bool {
        if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
            return false;
        }
        let (lo, hi) = bounds;
        let t = tol;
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
            match self.ray_parity(p, &d, tol) {
                RayResult::OnSurface => return true,
                RayResult::Parity(odd) => return odd,
                RayResult::Ambiguous(odd) => last = odd,
            }
        }
        last
    }

    fn ray_parity(&self, o: &Point3, d: &Vec3, tol: f64) -> RayResult {
        let inv = Vec3::new(1.0 / d.x, 1.0 / d.y, 1.0 / d.z);
        let mut crossings = 0u32;
        let mut ambiguous = false;
        let mut on_surface = false;
        self.bvh.traverse(|node: &BvhNode| {
            if !ray_hits_aabb(node, o, &inv, tol) {
                return TraversalAction::Prune;
            }
            if let Some(i) = node.leaf_data() {
                let [a, b, c] = &self.triangles[i as usize];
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
