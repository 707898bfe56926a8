//! Walls: planes and triangle meshes, with exactly one contact per touching surface patch.
//!
//! A sphere near a mesh is tested against the triangles found in its candidate list (built
//! with the neighbour list from a uniform bin grid of the triangles). Each triangle gives its
//! closest point and the feature it lies on (face, edge or vertex, Ericson's Voronoi-region
//! method). The rules that keep one contact per patch:
//! 1. A face contact (closest point inside the triangle) always counts.
//! 2. An edge contact counts only if the centre lies in the edge's Voronoi region of the
//!    *mesh*, i.e. not over either adjacent face (d̂·u ≤ ε for the in-plane inward direction
//!    u of both faces), no adjacent face already has a face contact, and it was not counted
//!    from the other triangle of the edge.
//! 3. A vertex contact counts only if d̂·e ≤ ε for every mesh edge e leaving the vertex, no
//!    face or edge contact touches that vertex, and it was not counted already.
//! 4. On a one-sided mesh a face contact whose centre is behind the face (pushed back out
//!    along its normal) counts only if the centre is not in front of another touching
//!    triangle lying wholly on the face's back side: beside an acute convex wedge (a chute's
//!    slope over a ceiling) such a centre is in the open space, not in the wall.
//!
//! On a flat triangulated floor this leaves exactly the contact the analytic plane gives
//! (rules 2–3 reject the points on seams unless the centre is exactly above the seam, where the
//! seam contact has the plane's normal and depth). Concave junctions (the hopper's cone and
//! cylinder) give one contact per face touched, as the analytic surface does; convex edges
//! and vertices give the rounded-edge contact.
//!
//! Files: `mesh.rs` (a mesh wall: the flat arrays the rules read, copied once from
//! polydem-geometry's `TriangleMesh` welded the solver's way, and the wall's pose),
//! `bins.rs` (its bin grid of candidate triangles), `contacts.rs` (the rules, every step),
//! `spheres.rs` (a rigid particle group as a wall of spheres);
//! this file holds planes, the resolved contact and the closest-point helper.

mod bins;
mod contacts;
mod mesh;
mod spheres;

use polydem_core::Vec3;

use crate::config::PlaneWall;

pub(crate) use contacts::{RawBuf, mesh_contacts};
pub(crate) use mesh::TriMesh;
pub(crate) use spheres::{SphereContact, SphereGroup};

/// Tolerance on the Voronoi tests (cosine): points this close to a region boundary count on
/// both sides, and the dedup rules keep one.
const VORONOI_EPS: f64 = 1e-9;

/// Which feature of a triangle a closest point lies on (polydem-geometry's type).
pub use polydem_geometry::TriFeature as Feature;

/// Closest point on triangle (a, b, c) to p, with its feature: polydem-geometry's
/// implementation on the solver's vector type.
#[inline]
pub fn closest_point_on_triangle(p: &Vec3, a: &Vec3, b: &Vec3, c: &Vec3) -> (Vec3, Feature) {
    let (q, f) = polydem_geometry::closest_point_triangle(
        &(*p).into(),
        &(*a).into(),
        &(*b).into(),
        &(*c).into(),
    );
    (q.coords, f)
}

/// A plane as the solver uses it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Plane {
    pub point: Vec3,
    pub normal: Vec3,
}

impl Plane {
    pub fn new(p: &PlaneWall) -> Option<Self> {
        let n = p.normal.norm();
        (n > 0.0 && n.is_finite() && p.point.iter().all(|v| v.is_finite())).then(|| Self {
            point: p.point,
            normal: p.normal / n,
        })
    }
    #[inline]
    pub fn signed_distance(&self, x: &Vec3) -> f64 {
        (x - self.point).dot(&self.normal)
    }
}

/// One resolved wall contact of a particle.
#[derive(Debug, Clone, Copy)]
pub(crate) struct WallContact {
    /// Wall object (planes first, then meshes).
    pub obj: u32,
    /// Unit normal from the particle centre towards the wall.
    pub normal: Vec3,
    /// Overlap, m.
    pub overlap: f64,
    /// Contact point on the wall, m.
    pub point: Vec3,
    /// The contact point in the wall's own frame (where its springs are matched; `point`
    /// for a wall that does not move), m.
    pub key: Vec3,
    /// The wall's velocity at the contact point (its rigid motion, plus the tangential part
    /// of its surface velocity), m/s.
    pub vel: Vec3,
    /// The wall's angular velocity, rad/s.
    pub spin: Vec3,
    /// A contact with a sphere of a rigid group (None: a plane or a mesh).
    pub sphere: Option<SphereContact>,
}

impl WallContact {
    /// A contact with a wall at rest.
    #[inline]
    pub fn at_rest(obj: u32, normal: Vec3, overlap: f64, point: Vec3) -> Self {
        Self {
            obj,
            normal,
            overlap,
            point,
            key: point,
            vel: Vec3::zeros(),
            spin: Vec3::zeros(),
            sphere: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_point_features() {
        let (a, b, c) = (
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        );
        let cases = [
            (
                Vec3::new(0.2, 0.2, 1.0),
                Feature::Face,
                Vec3::new(0.2, 0.2, 0.0),
            ),
            (
                Vec3::new(0.5, -1.0, 1.0),
                Feature::Edge(0),
                Vec3::new(0.5, 0.0, 0.0),
            ),
            (
                Vec3::new(1.0, 1.0, 0.3),
                Feature::Edge(1),
                Vec3::new(0.5, 0.5, 0.0),
            ),
            (
                Vec3::new(-1.0, 0.5, 0.0),
                Feature::Edge(2),
                Vec3::new(0.0, 0.5, 0.0),
            ),
            (Vec3::new(-1.0, -1.0, 0.0), Feature::Vertex(0), a),
            (Vec3::new(2.0, -0.5, 0.0), Feature::Vertex(1), b),
            (Vec3::new(-0.5, 2.0, 0.0), Feature::Vertex(2), c),
        ];
        for (p, f, q) in cases {
            let (got, gf) = closest_point_on_triangle(&p, &a, &b, &c);
            assert_eq!(gf, f, "{p:?}");
            assert!((got - q).norm() < 1e-15, "{p:?}");
        }
    }
}
