//! Procedural shapes: exact volumes, orientation, parameter validation, the committed hopper.stl.

use polydem_geometry::{
    GeometryError, HopperParams, HopperSpec, MFIX_HOPPER_STL_NAME, Orientation, POLYDEM_DRUM,
    POLYDEM_DRUM_STL_NAME, Point3, WallMesh, box_mesh, drum, hopper, write_stl_ascii_to,
};

use crate::common::{rng, uniform};

#[test]
fn the_drum_is_closed_inward_and_holds_its_polygon_prism() {
    // Volume of a prism on a regular n-gon of circumradius R: n/2 R² sin(2π/n) L, to the
    // rounding of the signed-volume sum (1e-12 relative).
    let (c, r, l, n) = ([0.1, 0.02, -0.3], 0.05, 0.04, 48u32);
    let w = WallMesh::new(&drum(c, r, l, n)).unwrap();
    let d = w.diagnostics();
    assert!(d.is_closed() && d.is_clean(), "{d:?}");
    assert_eq!(d.orientation, Orientation::Inward);
    let exact = 0.5 * f64::from(n) * r * r * (std::f64::consts::TAU / f64::from(n)).sin() * l;
    assert!((w.enclosed_volume() / exact - 1.0).abs() < 1e-12);
    assert!(w.is_inside(&Point3::new(c[0], c[1], c[2] + 0.9 * r)));
    assert!(!w.is_inside(&Point3::new(c[0], c[1] + 0.6 * l, c[2])));
}

#[test]
fn box_volume_is_exact_and_orientation_follows_the_flag() {
    let (lo, hi) = ([0.1, -0.2, 0.3], [0.4, 0.3, 1.1]);
    let exact = 0.3 * 0.5 * 0.8;
    for inward in [false, true] {
        let w = WallMesh::new(&box_mesh(lo, hi, inward)).unwrap();
        let d = w.diagnostics();
        assert!(d.is_closed() && d.is_clean(), "{d:?}");
        assert_eq!(
            d.orientation,
            if inward {
                Orientation::Inward
            } else {
                Orientation::Outward
            }
        );
        // 12 tetrahedra of O(0.1) coordinates about the box centre: rounding ~1e-16 relative each.
        assert!(
            (w.enclosed_volume() - exact).abs() <= 1e-15 * exact * 10.0,
            "{}",
            w.enclosed_volume()
        );
        assert_eq!(w.signed_volume() < 0.0, inward);
        assert_eq!(w.bounds(), (lo, hi));
    }
    // Corners in any order give the same box.
    assert_eq!(box_mesh(hi, lo, true), box_mesh(lo, hi, true));
}

#[test]
fn hopper_volume_matches_prism_and_frustum_formulas() {
    // MFiX tutorial: the analytic polygonal volume, and the capped mesh volume.
    let p = HopperParams::mfix_tutorial();
    let w = WallMesh::new(&hopper(&p)).unwrap();
    let exact = p.polygonal_volume();
    // Divergence-theorem sum of ~1500 tetrahedra with O(0.1 m) coordinates: relative rounding
    // well below 1e-12.
    assert!(
        (w.enclosed_volume() - exact).abs() <= 1e-12 * exact,
        "{} vs {exact}",
        w.enclosed_volume()
    );
    // Spelled out for the tutorial: A(r) = 26·r²·sin(2π/52).
    let s52 = (std::f64::consts::TAU / 52.0).sin();
    let (a1, a2) = (
        26.0 * 0.0125f64.powi(2) * s52,
        26.0 * 0.0625f64.powi(2) * s52,
    );
    let by_hand = a1 * 0.013 + 0.035 / 3.0 * (a1 + a2 + (a1 * a2).sqrt()) + a2 * 0.125;
    assert!((exact - by_hand).abs() <= 1e-15, "{exact} vs {by_hand}");
    // And it is MFiX's 1.713e-3 m³ within 1 %.
    assert!((exact / 1.713e-3 - 1.0).abs() < 0.01, "{exact}");

    // Random valid hoppers (seeded), open or closed, in or out: same formula.
    let mut r = rng("hopper_volume");
    for case in 0..40 {
        let cyl = uniform(&mut r, 0.01, 0.5);
        let spec = HopperSpec {
            axis_x: uniform(&mut r, -1.0, 1.0),
            axis_z: uniform(&mut r, -1.0, 1.0),
            cylinder_radius: cyl,
            orifice_radius: uniform(&mut r, 0.05, 1.0) * cyl,
            y_outlet_bottom: -uniform(&mut r, 0.0, 0.2) * f64::from(case % 2),
            y_cone_bottom: 0.0,
            y_cone_top: uniform(&mut r, 0.01, 0.5),
            y_top: uniform(&mut r, 0.6, 1.5),
            segments: 3 + (r.random_range(0..70u32)),
            angle_offset: uniform(&mut r, -3.0, 3.0),
            cylinder_bands: 1 + r.random_range(0..5u32),
            cone_bands: 1 + r.random_range(0..5u32),
            outlet_bands: 1 + r.random_range(0..3u32),
            open_top: case % 3 == 0,
            open_bottom: case % 5 == 0,
            inward_normals: case % 4 != 0,
        };
        let p = HopperParams::new(spec.clone()).unwrap();
        let w = WallMesh::new(&hopper(&p)).unwrap();
        let d = w.diagnostics();
        let exact = p.polygonal_volume();
        assert!(
            (w.enclosed_volume() - exact).abs() <= 1e-12 * exact,
            "case {case}: {} vs {exact}",
            w.enclosed_volume()
        );
        assert!(d.is_clean(), "case {case}: {d:?}");
        let loops = usize::from(spec.open_top) + usize::from(spec.open_bottom);
        assert_eq!(d.boundary_loops.len(), loops, "case {case}");
        assert_eq!(
            d.open_edges.len(),
            loops * spec.segments as usize,
            "case {case}"
        );
        assert_eq!(
            d.orientation,
            if spec.inward_normals {
                Orientation::Inward
            } else {
                Orientation::Outward
            },
            "case {case}"
        );
    }
}

use rand::RngExt as _;

#[test]
fn hopper_parameters_are_validated() {
    let ok = HopperSpec::mfix_tutorial();
    assert_eq!(
        HopperParams::new(ok.clone()).unwrap(),
        HopperParams::mfix_tutorial()
    );
    let cases: Vec<(&str, HopperSpec)> = vec![
        (
            "orifice_radius",
            HopperSpec {
                orifice_radius: 0.0,
                ..ok.clone()
            },
        ),
        (
            "cylinder_radius",
            HopperSpec {
                cylinder_radius: 0.01,
                ..ok.clone()
            },
        ),
        (
            "y_outlet_bottom",
            HopperSpec {
                y_outlet_bottom: 0.01,
                ..ok.clone()
            },
        ),
        (
            "y_cone_top",
            HopperSpec {
                y_cone_top: 0.0,
                ..ok.clone()
            },
        ),
        (
            "y_top",
            HopperSpec {
                y_top: 0.035,
                ..ok.clone()
            },
        ),
        (
            "segments",
            HopperSpec {
                segments: 2,
                ..ok.clone()
            },
        ),
        (
            "cone_bands",
            HopperSpec {
                cone_bands: 0,
                ..ok.clone()
            },
        ),
        (
            "axis_x",
            HopperSpec {
                axis_x: f64::NAN,
                ..ok.clone()
            },
        ),
        (
            "segments",
            HopperSpec {
                segments: u32::MAX,
                ..ok.clone()
            },
        ),
    ];
    for (field, spec) in cases {
        match HopperParams::new(spec) {
            Err(GeometryError::InvalidParameter { name, .. }) => assert_eq!(name, field),
            other => panic!("{field}: {other:?}"),
        }
    }
    // No tube: y_outlet_bottom == y_cone_bottom is allowed.
    let p = HopperParams::new(HopperSpec {
        y_outlet_bottom: 0.0,
        ..ok
    })
    .unwrap();
    let w = WallMesh::new(&hopper(&p)).unwrap();
    assert_eq!(w.bounds().0[1], 0.0);
}

#[test]
fn mfix_tutorial_hopper_has_the_documented_layout() {
    let m = hopper(&HopperParams::mfix_tutorial());
    // 52 segments × 2 triangles × (8 + 4 + 1) bands; 14 rings of 52 vertices.
    assert_eq!(m.triangles.len(), 52 * 2 * 13);
    assert_eq!(m.vertices.len(), 52 * 14);
    let (lo, hi) = m.bounds().unwrap();
    // Vertex 0 on +x and 52 divisible by 4: the cylinder touches x, z = 0 and 0.125 exactly
    // (cos π = −1 and sin(π/2) = 1 are exact; the last bit of the angle does not matter).
    for k in [0, 2] {
        assert!(
            lo[k].abs() <= 1e-17 && (hi[k] - 0.125).abs() <= 1e-17,
            "{lo:?} {hi:?}"
        );
    }
    assert_eq!((lo[1], hi[1]), (-0.013, 0.16));
}

/// `data/geometry/hopper.stl` is exactly what `examples/gen_hopper.rs` writes now. If this
/// fails after an intended change, regenerate with
/// `cargo run --release -p polydem-geometry --example gen_hopper` and commit the file.
#[test]
fn committed_drum_stl_is_regenerated_byte_identically() {
    let committed = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/geometry/drum.stl"
    ))
    .expect("data/geometry/drum.stl is committed");
    let (c, r, l, n) = POLYDEM_DRUM;
    let mut now = Vec::new();
    write_stl_ascii_to(&mut now, &drum(c, r, l, n), POLYDEM_DRUM_STL_NAME).unwrap();
    assert!(
        committed == now,
        "data/geometry/drum.stl is stale: run the gen_drum example"
    );
}

#[test]
fn committed_hopper_stl_is_regenerated_byte_identically() {
    let committed = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/geometry/hopper.stl"
    ))
    .expect("data/geometry/hopper.stl is committed");
    let mut now = Vec::new();
    write_stl_ascii_to(
        &mut now,
        &hopper(&HopperParams::mfix_tutorial()),
        MFIX_HOPPER_STL_NAME,
    )
    .unwrap();
    assert!(
        committed == now,
        "data/geometry/hopper.stl is stale: run the gen_hopper example"
    );
}

/// `data/geometry/silo.stl` is exactly what `examples/gen_silo.rs` writes now.
#[test]
fn committed_silo_stl_is_regenerated_byte_identically() {
    let committed = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/geometry/silo.stl"
    ))
    .expect("data/geometry/silo.stl is committed");
    let mesh = hopper(&HopperParams::new(HopperSpec::polydem_silo()).unwrap());
    let mut now = Vec::new();
    write_stl_ascii_to(&mut now, &mesh, "polydem_silo").unwrap();
    assert!(
        committed == now,
        "data/geometry/silo.stl is stale: run the gen_silo example"
    );
}
