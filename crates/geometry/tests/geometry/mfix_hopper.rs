//! Our hopper against MFiX's own `hopper.stl` (read from ../shared/mfix, never copied here).

use polydem_geometry::{
    HopperParams, Orientation, Point3, StlFormat, WallMesh, hopper, read_stl_data,
};

use crate::common::{rng, shared_mfix, uniform};

fn mfix_wall() -> WallMesh {
    let path = shared_mfix("hopper.stl");
    WallMesh::from_stl(&path).unwrap_or_else(|e| {
        panic!(
            "MFiX hopper.stl must be readable at {}: {e}",
            path.display()
        )
    })
}

#[test]
fn mfix_stl_reads_with_the_documented_topology() {
    let d = read_stl_data(&shared_mfix("hopper.stl")).unwrap();
    assert_eq!(d.format, StlFormat::Ascii);
    assert_eq!(d.mesh.triangles.len(), 1226);
    // mfix-semantics §6.2: the vertex winding agrees with the stored normals.
    assert!(d.normal_winding_mismatches().is_empty());
    let w = mfix_wall();
    let diag = w.diagnostics();
    assert_eq!(diag.open_edges.len(), 62);
    assert!(diag.is_clean(), "{diag:?}");
    assert_eq!(diag.orientation, Orientation::Inward);
    let mut loops: Vec<(usize, f64)> = diag
        .boundary_loops
        .iter()
        .map(|l| (l.vertices.len(), l.cap_area))
        .collect();
    loops.sort_by_key(|l| l.0);
    assert_eq!(loops.iter().map(|l| l.0).collect::<Vec<_>>(), vec![10, 52]);
    // Cap areas from §6.2 (given to 5 and 4 significant digits; the file's 6-digit
    // coordinates perturb them by ~1e-6 relative).
    assert!((loops[0].1 / 4.592e-4 - 1.0).abs() < 2e-4, "{}", loops[0].1);
    assert!((loops[1].1 / 0.012242 - 1.0).abs() < 1e-4, "{}", loops[1].1);
}

#[test]
fn our_hopper_has_mfix_bounds_and_volume() {
    let ours = WallMesh::new(&hopper(&HopperParams::mfix_tutorial())).unwrap();
    let theirs = mfix_wall();
    let (olo, ohi) = ours.bounds();
    let (tlo, thi) = theirs.bounds();
    let expected_lo = [0.0, -0.013, 0.0];
    let expected_hi = [0.125, 0.16, 0.125];
    for k in 0..3 {
        // MFiX's file prints 6 significant digits: |error| ≤ 5e-8 m for coordinates < 0.16 m.
        // Ours are computed in f64 (exact at the polygon's quarter points, see shapes.rs).
        assert!(
            (tlo[k] - expected_lo[k]).abs() <= 1e-7 && (thi[k] - expected_hi[k]).abs() <= 1e-7,
            "MFiX {k}"
        );
        assert!(
            (olo[k] - expected_lo[k]).abs() <= 1e-15 && (ohi[k] - expected_hi[k]).abs() <= 1e-15,
            "ours {k}"
        );
        assert!((olo[k] - tlo[k]).abs() <= 1e-7 && (ohi[k] - thi[k]).abs() <= 1e-7);
    }
    // Enclosed volume with planar caps: §6.2 gives 1.7132e-3 m³ for MFiX's file; the issue's
    // acceptance is 1.713e-3 within 1 % for both.
    let (vo, vt) = (ours.enclosed_volume(), theirs.enclosed_volume());
    assert!((vo / 1.713e-3 - 1.0).abs() < 0.01, "ours {vo}");
    assert!((vt / 1.713e-3 - 1.0).abs() < 0.01, "MFiX {vt}");
    assert!((vt / 1.7132e-3 - 1.0).abs() < 1e-4, "MFiX {vt}");
    // The only intended difference is the tube polygon (52-gon vs MFiX's 10-gon) and MFiX's
    // 52→10 fan band: together well under 0.1 % of the volume.
    assert!((vo / vt - 1.0).abs() < 1e-3, "{vo} vs {vt}");
}

#[test]
fn inside_tests_of_ours_and_mfix_agree_except_near_the_outlet() {
    let ours = WallMesh::new(&hopper(&HopperParams::mfix_tutorial())).unwrap();
    let theirs = mfix_wall();
    let mut r = rng("mfix_inside");
    let (mut disagree, mut disagree_above_cone_band, n) = (0, 0, 20_000);
    for _ in 0..n {
        let p = Point3::new(
            uniform(&mut r, -0.01, 0.135),
            uniform(&mut r, -0.02, 0.17),
            uniform(&mut r, -0.01, 0.135),
        );
        if ours.is_inside(&p) != theirs.is_inside(&p) {
            disagree += 1;
            if p.y > 0.00875 {
                disagree_above_cone_band += 1;
            }
        }
    }
    // Above the bottom cone band the two meshes are the same 52-gon up to MFiX's 6-digit
    // rounding (~5e-8 m): a random point lands that close to a wall with probability ~1e-6.
    assert!(disagree_above_cone_band <= 1, "{disagree_above_cone_band}");
    // Below, the region between a 52-gon and a 10-gon tube/band is ~1e-6 m³ of the 3.3e-3 m³
    // sampled: expect ~0.03 % of points, allow 0.2 %.
    assert!(f64::from(disagree) < 2e-3 * f64::from(n), "{disagree}");
    for (x, y, z, inside) in [
        (0.0625, 0.1, 0.0625, true),
        (0.0625, 0.02, 0.0625, true),
        (0.0625, -0.006, 0.0625, true),
        (0.0625, 0.165, 0.0625, false),
        (0.0625, -0.015, 0.0625, false),
        (0.0625 + 0.065, 0.1, 0.0625, false),
    ] {
        assert_eq!(
            theirs.is_inside(&Point3::new(x, y, z)),
            inside,
            "({x}, {y}, {z})"
        );
    }
}
