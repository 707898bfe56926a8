//! Queries against closed forms and brute force: inside/outside, distance, closest point,
//! triangles within a radius.

use polydem_geometry::{
    HopperParams, HopperSpec, Point3, TriFeature, Vec3, WallMesh, box_mesh, hopper,
};

use crate::common::{polygon_margin, rng, uniform};

fn tutorial() -> (HopperSpec, WallMesh) {
    let p = HopperParams::mfix_tutorial();
    (p.spec().clone(), WallMesh::new(&hopper(&p)).unwrap())
}

#[test]
fn hopper_inside_outside_at_named_places() {
    let (_, w) = tutorial();
    let c = 0.0625;
    let inside = [
        (c, 0.1, c, "cylinder, on the axis"),
        (c + 0.05, 0.15, c, "cylinder, near the wall"),
        (c, 0.02, c - 0.02, "cone"),
        (c, 0.001, c, "cone, just above the orifice"),
        (c + 0.005, -0.006, c, "outlet tube"),
        (c, -0.0129, c, "tube, just above the outlet plane"),
        (c, 0.1599, c, "just below the inlet plane"),
        (c, 0.16, c, "on the inlet cap (closed set)"),
    ];
    for (x, y, z, what) in inside {
        assert!(w.is_inside(&Point3::new(x, y, z)), "{what}");
    }
    let outside = [
        (c, 0.1601, c, "above the top plane"),
        (c, 0.3, c, "far above"),
        (c, -0.0131, c, "below the bottom plane"),
        (c + 0.07, 0.1, c, "outside the cylinder radially"),
        (
            0.001,
            0.1,
            0.001,
            "in the bounding box corner, outside the cylinder",
        ),
        (c + 0.04, 0.01, c, "beside the cone"),
        (c + 0.02, -0.006, c, "beside the tube"),
        (f64::NAN, 0.1, c, "NaN"),
    ];
    for (x, y, z, what) in outside {
        assert!(!w.is_inside(&Point3::new(x, y, z)), "{what}");
    }
}

#[test]
fn hopper_inside_matches_the_analytic_polygonal_solid() {
    // Random points in a box 10 % larger than the hopper's bounds; the exact answer is the
    // regular-52-gon cross-section test at the point's height. Points within 1e-9 m of the
    // surface are skipped (the answer there is a matter of rounding, not of the algorithm).
    for (name, spec) in [
        ("tutorial", HopperSpec::mfix_tutorial()),
        (
            "rotated hexagon, closed bottom",
            HopperSpec {
                segments: 6,
                angle_offset: 0.3,
                open_bottom: false,
                inward_normals: false,
                ..HopperSpec::mfix_tutorial()
            },
        ),
    ] {
        let p = HopperParams::new(spec.clone()).unwrap();
        let w = WallMesh::new(&hopper(&p)).unwrap();
        let (lo, hi) = w.bounds();
        let mut r = rng(name);
        let (mut n_in, mut n_out) = (0, 0);
        for _ in 0..20_000 {
            let q = Point3::new(
                uniform(&mut r, lo[0] - 0.01, hi[0] + 0.01),
                uniform(&mut r, lo[1] - 0.02, hi[1] + 0.02),
                uniform(&mut r, lo[2] - 0.01, hi[2] + 0.01),
            );
            let expected = match polygon_margin(&spec, &q) {
                None => false,
                Some(m) if m.abs() < 1e-9 => continue,
                Some(m) => m > 0.0,
            };
            if (q.y - spec.y_top).abs() < 1e-9 || (q.y - spec.y_outlet_bottom).abs() < 1e-9 {
                continue;
            }
            assert_eq!(w.is_inside(&q), expected, "{name}: {q:?}");
            if expected { n_in += 1 } else { n_out += 1 }
        }
        // Both classes well represented (the hopper fills ~55 % of its box).
        assert!(n_in > 5_000 && n_out > 5_000, "{n_in} {n_out}");
    }
}

#[test]
fn lattice_points_on_symmetry_lines_are_classified() {
    // Points on the axis, on vertex lines and on face-centre lines of the 52-gon: exactly the
    // places a naive ray test trips over (rays through the caps' fan centre, along edges).
    let (spec, w) = tutorial();
    let half = std::f64::consts::PI / 52.0;
    let mut checked = 0;
    for k in 0..200 {
        let y = -0.0125 + 0.1720 * f64::from(k) / 199.0;
        let rad = crate::common::hopper_radius(&spec, y).unwrap();
        for j in 0..52 {
            // Axis, half radius, just inside and just outside, on vertex and face-centre lines.
            for (frac, off) in [
                (0.0, 0.0),
                (0.5, 0.0),
                (0.5, half),
                (0.99, 0.0),
                (0.99, half),
                (1.01, 0.0),
                (1.01, half),
            ] {
                let a = std::f64::consts::TAU * f64::from(j) / 52.0 + off;
                let q = Point3::new(
                    spec.axis_x + rad * frac * a.cos(),
                    y,
                    spec.axis_z + rad * frac * a.sin(),
                );
                let m = polygon_margin(&spec, &q).unwrap();
                if m.abs() < 1e-9 {
                    continue;
                }
                assert_eq!(w.is_inside(&q), m > 0.0, "{q:?}");
                checked += 1;
            }
        }
    }
    assert!(checked > 70_000, "{checked}");
}

#[test]
fn box_inside_and_distance_are_exact() {
    let (lo, hi) = ([-0.1, 0.0, 0.2], [0.3, 0.5, 0.4]);
    let w = WallMesh::new(&box_mesh(lo, hi, true)).unwrap();
    let mut r = rng("box");
    for _ in 0..5_000 {
        let p = Point3::new(
            uniform(&mut r, -0.3, 0.5),
            uniform(&mut r, -0.2, 0.7),
            uniform(&mut r, 0.0, 0.6),
        );
        let inside = (0..3).all(|k| p[k] > lo[k] && p[k] < hi[k]);
        let d = if inside {
            (0..3)
                .map(|k| (p[k] - lo[k]).min(hi[k] - p[k]))
                .fold(f64::INFINITY, f64::min)
        } else {
            (0..3)
                .map(|k| (lo[k] - p[k]).max(p[k] - hi[k]).max(0.0).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        assert_eq!(w.is_inside(&p), inside, "{p:?}");
        // Closest-point arithmetic on O(0.1) coordinates: a few ulps.
        assert!(
            (w.distance(&p) - d).abs() < 1e-15,
            "{p:?}: {} vs {d}",
            w.distance(&p)
        );
    }
}

#[test]
fn distance_to_the_cylinder_wall_is_the_polygon_apothem_distance() {
    // Inside the cylinder part, away from the cone and the (open) top, the nearest wall is a
    // cylinder facet: distance = apothem − max_j (p − axis)·m_j, the 2-D distance to the
    // nearest side of the 52-gon (convex, so the foot lies on that side).
    let (spec, w) = tutorial();
    let mut r = rng("cyl_dist");
    for _ in 0..5_000 {
        let rad = uniform(&mut r, 0.0, 0.03);
        let a = uniform(&mut r, 0.0, std::f64::consts::TAU);
        let p = Point3::new(
            spec.axis_x + rad * a.cos(),
            uniform(&mut r, 0.085, 0.12),
            spec.axis_z + rad * a.sin(),
        );
        // Wall distance here is ≤ 0.0624 m; every cone point is ≥ 0.077 m away (nearest from
        // the axis at y = 0.085), and the rim at y = 0.16 belongs to the same facets.
        let expected = polygon_margin(&spec, &p).unwrap();
        assert!(
            (w.distance(&p) - expected).abs() < 1e-15,
            "{p:?}: {} vs {expected}",
            w.distance(&p)
        );
    }
    // A point outside the cylinder, level with its middle: 2-D distance to the polygon, which
    // on a face-normal line is (|p − axis| − apothem).
    let half = std::f64::consts::PI / 52.0;
    let apothem = 0.0625 * half.cos();
    for j in 0..52 {
        let a = std::f64::consts::TAU * f64::from(j) / 52.0 + half;
        let p = Point3::new(
            spec.axis_x + 0.07 * a.cos(),
            0.1,
            spec.axis_z + 0.07 * a.sin(),
        );
        assert!((w.distance(&p) - (0.07 - apothem)).abs() < 1e-15);
    }
}

#[test]
fn distance_to_the_cone_wall_matches_the_facet_plane() {
    // A point on the axis is equidistant from all 52 cone faces. In the meridian plane through
    // a face's centre line (perpendicular to the face's horizontal edges) the face is the
    // segment from (a1, 0) to (a2, 0.035), aᵢ = rᵢ·cos(π/52) the apothems, so the distance is
    // the 2-D point-line distance when the foot falls inside the segment (checked); the
    // cylinder (0.0624 m) and the orifice rim are farther for these heights.
    let (spec, w) = tutorial();
    let half = std::f64::consts::PI / 52.0;
    let (a1, a2) = (0.0125 * half.cos(), 0.0625 * half.cos());
    for y0 in [0.02, 0.03, 0.045] {
        // Line through (a1, 0) with direction (a2 − a1, 0.035); point (0, y0).
        let (dx, dy) = (a2 - a1, 0.035);
        let len = (dx * dx + dy * dy).sqrt();
        let d_line = ((0.0 - a1) * dy - (y0 - 0.0) * dx).abs() / len;
        let p = Point3::new(spec.axis_x, y0, spec.axis_z);
        // Check that the foot lies on the face (between y = 0 and 0.035).
        let t = ((0.0 - a1) * dx + y0 * dy) / (len * len);
        assert!((0.0..=1.0).contains(&t));
        assert!(
            (w.distance(&p) - d_line).abs() < 1e-15,
            "{y0}: {} vs {d_line}",
            w.distance(&p)
        );
    }
}

#[test]
fn bvh_distance_and_triangles_within_match_brute_force() {
    let mut r = rng("brute");
    for spec in [
        HopperSpec::mfix_tutorial(),
        HopperSpec {
            segments: 7,
            open_top: false,
            ..HopperSpec::mfix_tutorial()
        },
    ] {
        let w = WallMesh::new(&hopper(&HopperParams::new(spec).unwrap())).unwrap();
        let (lo, hi) = w.bounds();
        let mut out = Vec::new();
        for _ in 0..2_000 {
            let p = Point3::new(
                uniform(&mut r, lo[0] - 0.02, hi[0] + 0.02),
                uniform(&mut r, lo[1] - 0.02, hi[1] + 0.02),
                uniform(&mut r, lo[2] - 0.02, hi[2] + 0.02),
            );
            let rad = uniform(&mut r, 0.0, 0.02);
            let dists: Vec<f64> = (0..w.num_triangles() as u32)
                .map(|i| (w.closest_point_on_triangle(i, &p).0 - p).norm())
                .collect();
            let brute: Vec<u32> = (0..w.num_triangles() as u32)
                .filter(|&i| dists[i as usize] <= rad)
                .collect();
            w.triangles_within(&p, rad, &mut out);
            assert_eq!(out, brute, "{p:?} r = {rad}");
            let best = dists.iter().copied().fold(f64::INFINITY, f64::min);
            // Early-exit and bounded forms agree with the full distance.
            assert_eq!(w.is_within(&p, rad), best <= rad);
            assert_eq!(w.distance_up_to(&p, rad), (best <= rad).then_some(best));
            assert_eq!(w.distance_up_to(&p, best), Some(best));
            // Same arithmetic, so the minimum is found exactly.
            assert_eq!(w.distance(&p), best);
            let (i, q, f) = w.closest_point(&p).unwrap();
            assert_eq!(dists[i as usize], best);
            assert_eq!(w.closest_point_on_triangle(i, &p), (q, f));
        }
        w.triangles_within(&Point3::new(0.0, 0.0, 0.0), -1.0, &mut out);
        assert!(out.is_empty());
    }
}

#[test]
fn closest_point_features_on_a_reference_triangle() {
    // Triangle a = (0,0,0), b = (1,0,0), c = (0,1,0), lifted 0.3 above its plane.
    let m = polydem_geometry::MeshData {
        vertices: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        triangles: vec![[0, 1, 2]],
    };
    let w = WallMesh::new(&m).unwrap();
    assert_eq!(w.normal(0), Vec3::new(0.0, 0.0, 1.0));
    let cases = [
        ((0.2, 0.2), (0.2, 0.2), TriFeature::Face),
        ((-0.5, -0.5), (0.0, 0.0), TriFeature::Vertex(0)),
        ((2.0, -0.1), (1.0, 0.0), TriFeature::Vertex(1)),
        ((-0.1, 3.0), (0.0, 1.0), TriFeature::Vertex(2)),
        ((0.5, -1.0), (0.5, 0.0), TriFeature::Edge(0)),
        ((1.0, 1.0), (0.5, 0.5), TriFeature::Edge(1)),
        ((-2.0, 0.25), (0.0, 0.25), TriFeature::Edge(2)),
        // Exactly on the edge's normal line through the plane: the edge, not the face.
        ((0.5, 0.0), (0.5, 0.0), TriFeature::Edge(0)),
    ];
    for ((x, y), (qx, qy), f) in cases {
        let (q, got) = w.closest_point_on_triangle(0, &Point3::new(x, y, 0.3));
        assert_eq!(got, f, "({x}, {y})");
        assert!(
            (q - Point3::new(qx, qy, 0.0)).norm() < 1e-15,
            "({x}, {y}): {q:?}"
        );
    }
    // Property: the returned point is in the triangle and no sampled triangle point is closer.
    let mut r = rng("closest");
    for _ in 0..2_000 {
        let p = Point3::new(
            uniform(&mut r, -2.0, 2.0),
            uniform(&mut r, -2.0, 2.0),
            uniform(&mut r, -1.0, 1.0),
        );
        let (q, f) = w.closest_point_on_triangle(0, &p);
        assert!(q.x >= -1e-15 && q.y >= -1e-15 && q.x + q.y <= 1.0 + 1e-15 && q.z == 0.0);
        let on_edge0 = q.y.abs() < 1e-15;
        let on_edge2 = q.x.abs() < 1e-15;
        let on_edge1 = (q.x + q.y - 1.0).abs() < 1e-15;
        match f {
            TriFeature::Face => assert!(!on_edge0 && !on_edge1 && !on_edge2),
            TriFeature::Edge(0) => assert!(on_edge0),
            TriFeature::Edge(1) => assert!(on_edge1),
            TriFeature::Edge(2) => assert!(on_edge2),
            TriFeature::Vertex(k) => assert!((q - w.triangle(0)[k as usize]).norm() < 1e-15),
            TriFeature::Edge(_) => unreachable!(),
        }
        let dq = (q - p).norm();
        for _ in 0..20 {
            let (u, v) = (uniform(&mut r, 0.0, 1.0), uniform(&mut r, 0.0, 1.0));
            let (u, v) = if u + v > 1.0 {
                (1.0 - u, 1.0 - v)
            } else {
                (u, v)
            };
            assert!(dq <= (Point3::new(u, v, 0.0) - p).norm() + 1e-15);
        }
    }
}
