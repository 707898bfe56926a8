//! A wall's distance queries, over parry's BVH of its triangles: triangles within a radius,
//! closest point (with its feature), distance, and the early-exit clearance test.

use parry3d_f64::partitioning::{BvhNode, TraversalAction};

use super::WallMesh;
use crate::{Point3, TriFeature, closest_point_triangle};

impl WallMesh {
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
            (i as usize) < self.mesh.num_triangles(),
            "triangle {i} out of range"
        );
        let [a, b, c] = self.closure.mesh_triangle(i);
        closest_point_triangle(p, a, b, c)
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
