//! GUI-built geometry (`#!MFIX-GUI geometry` with implicit shapes, booleans, filters, GUI
//! transforms, several STLs) built into the wall mesh, on decks and STLs of our own.

use std::path::{Path, PathBuf};

use polydem_mfix::load;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir()
        .join(format!("polydem-mfix-gui-{}", std::process::id()))
        .join(name);
    if d.exists() {
        std::fs::remove_dir_all(&d).unwrap();
    }
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A pure-DEM deck around the GUI geometry `geometry`, in the box ±5 cm × [−10.5, 6] cm ×
/// ±5 cm, its bed (IC 1, ε = 0.2 of 4 mm spheres) between y = −3 and 3 cm.
fn deck(dir: &Path, geometry: &str) -> PathBuf {
    let text = format!(
        "tstop = 0.002\nro_g0 = 0.0\nx_min = -0.05 x_max = 0.05\ny_min = -0.105 y_max = 0.06\n\
         z_min = -0.05 z_max = 0.05\ncartesian_grid = .T.\nuse_stl = .T.\nmmax = 1\n\
         solids_model(1) = 'DEM'\nd_p0(1) = 4e-3\nro_s0(1) = 2500\nkn = 1000 kn_w = 1000\n\
         mew = 0.3 mew_w = 0.3\ndes_en_input(1) = 0.5\ndes_en_wall_input(1) = 0.5\n\
         gener_part_config = .T.\n\
         ic_x_w(1) = -0.05 ic_x_e(1) = 0.05 ic_y_s(1) = -0.03 ic_y_n(1) = 0.03\n\
         ic_z_b(1) = -0.05 ic_z_t(1) = 0.05\nic_ep_g(1) = 0.8\nic_ep_s(1,1) = 0.2\n\
         bc_type(1) = 'CG_NSW'\n\
         #!MFIX-GUI geometry = {geometry}\n"
    );
    let p = dir.join("g.mfx");
    std::fs::write(&p, text).unwrap();
    p
}

/// Two cylinders about y, joined (r = 4 cm, |y| ≤ 5 cm; r = 1 cm below, down to −10 cm),
/// sampled on the GUI's default 40 points per axis: MFiX's hopper_3d way of building a
/// vessel.
const IMPLICIT: &str = r#"{"geometry_dict": {"body": {"geo_type": "implicit", "type": "cylinder", "radius": 0.04, "height": 0.1, "visible": false},
#!MFIX-GUI   "spout": {"geo_type": "implicit", "type": "cylinder", "radius": {"__type__": "equation", "eq": "float(1*cm)"}, "height": 0.06, "centery": -0.07},
#!MFIX-GUI   "union": {"geo_type": "boolean_implicit", "type": "union", "children": ["body", "spout"]},
#!MFIX-GUI   "sample_implicit": {"geo_type": "filter", "type": "sample_implicit", "minx": -0.05, "maxx": 0.05, "miny": -0.105, "maxy": 0.06, "minz": -0.05, "maxz": 0.05}},
#!MFIX-GUI   "tree": {"body": [], "spout": [], "union": ["body", "spout"], "sample_implicit": ["union"]}}"#;

#[test]
fn implicit_shapes_are_sampled_into_a_closed_vessel_that_seeds_as_ic_ep_s_asks() {
    let dir = scratch("implicit");
    let t = load(&deck(&dir, IMPLICIT)).unwrap();
    assert_eq!(t.scene.geometry.stl.as_deref(), Some("g.polydem.stl"));
    assert!(
        t.notes
            .iter()
            .any(|n| n.contains("built from the GUI's geometry_dict") && n.contains("40×40×40")),
        "{:?}",
        t.notes
    );
    let wall = polydem_geometry::WallMesh::from_stl(&dir.join("g.polydem.stl")).unwrap();
    assert!(
        wall.diagnostics().is_closed(),
        "the sampled vessel is closed"
    );
    // Its volume: π r² h of the body plus the spout below it, π·(1 cm)²·5 cm. The sampled
    // surface lies inside the shapes (chords of the circles, the cap rims cut across the
    // cells): on this grid (2.6 mm across, 4.2 mm along y) it encloses 1.75 % less, and
    // never more.
    let exact = std::f64::consts::PI * (0.04_f64.powi(2) * 0.1 + 0.01_f64.powi(2) * 0.05);
    let v = wall.enclosed_volume();
    assert!(v < exact && v > 0.97 * exact, "volume {v} vs {exact}");
    // The bed: ε·V/V̄ with V the IC box ∩ vessel, π(4 cm)²·6 cm: 1800 spheres of 4 mm
    // analytically; the seeding fills the mesh's own volume, so it places at most that,
    // and within the volume's deficit (3 %).
    let want = 0.2 * std::f64::consts::PI * 0.04_f64.powi(2) * 0.06
        / (std::f64::consts::FRAC_PI_6 * 4e-3_f64.powi(3));
    let mut run = t.to_scene().unwrap().build(None).unwrap();
    let n = run.solver().len() as f64;
    assert!(n <= want && n > 0.97 * want, "{n} seeded, ε·V/V̄ = {want}");
    run.run_to(0.002, &mut (), &mut |_| true).unwrap();
    assert_eq!(
        run.solver().len() as f64,
        n,
        "no particle leaves the closed vessel"
    );
}

/// Our 1 cm cube at `at`, normals inward, as ASCII STL.
fn cube(dir: &Path, name: &str, at: [f64; 3]) {
    let v = |i: u32| {
        [
            at[0] + (i & 1) as f64 * 0.01,
            at[1] + ((i >> 1) & 1) as f64 * 0.01,
            at[2] + ((i >> 2) & 1) as f64 * 0.01,
        ]
    };
    let quads = [
        [0, 1, 3, 2],
        [4, 6, 7, 5],
        [0, 4, 5, 1],
        [2, 3, 7, 6],
        [0, 2, 6, 4],
        [1, 5, 7, 3],
    ];
    let mut s = String::from("solid cube\n");
    for q in quads {
        for t in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
            s.push_str("facet normal 0 0 0\nouter loop\n");
            for i in t {
                let p = v(i);
                s.push_str(&format!("vertex {} {} {}\n", p[0], p[1], p[2]));
            }
            s.push_str("endloop\nendfacet\n");
        }
    }
    s.push_str("endsolid cube\n");
    std::fs::write(dir.join(name), s).unwrap();
}

#[test]
fn gui_transforms_are_applied_and_several_stls_combined() {
    let dir = scratch("stls");
    cube(&dir, "a.stl", [0.0; 3]);
    cube(&dir, "b.stl", [-0.03, 0.0, 0.0]);
    // a.stl moved 2 cm up and turned 90° about z about its centre; b.stl as it is.
    let g = r#"{"geometry_dict": {"a.stl": {"geo_type": "stl", "filename": "${proj_dir}/a.stl", "translationy": 0.02, "rotationz": 90.0},
#!MFIX-GUI   "b.stl": {"geo_type": "stl", "filename": "${proj_dir}/b.stl"}}, "tree": {"a.stl": [], "b.stl": []}}"#;
    let t = load(&deck(&dir, g)).unwrap();
    assert_eq!(t.scene.geometry.stl.as_deref(), Some("g.polydem.stl"));
    let m = polydem_geometry::read_stl(&dir.join("g.polydem.stl")).unwrap();
    assert_eq!(m.triangles.len(), 24);
    let top = m
        .vertices
        .iter()
        .map(|v| v[1])
        .fold(f64::NEG_INFINITY, f64::max);
    assert!((top - 0.03).abs() < 1e-12, "{top}");
    // The 90° turn about its centre keeps the cube on its own footprint.
    let (lo, hi) = m
        .vertices
        .iter()
        .filter(|v| v[1] > 0.015)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v[0]), b.max(v[0]))
        });
    assert!(lo.abs() < 1e-12 && (hi - 0.01).abs() < 1e-12, "{lo} {hi}");
    // One STL, untransformed: the file itself, as before.
    let g = r#"{"geometry_dict": {"b.stl": {"geo_type": "stl", "filename": "${proj_dir}/b.stl", "centerx": 0.1}}, "tree": {"b.stl": []}}"#;
    let t = load(&deck(&dir, g)).unwrap();
    assert_eq!(t.scene.geometry.stl.as_deref(), Some("b.stl"));
}

#[test]
fn gui_items_polydem_does_not_build_are_refused_by_name() {
    let dir = scratch("refused");
    let g = r#"{"geometry_dict": {"box1": {"geo_type": "primitive", "type": "box"}}, "tree": {"box1": []}}"#;
    let e = load(&deck(&dir, g)).unwrap_err().to_string();
    assert!(
        e.contains("`box1`") && e.contains("primitive") && e.contains("export"),
        "{e}"
    );
    // An implicit shape without a sample_implicit filter is not exported by the GUI.
    let g = r#"{"geometry_dict": {"c": {"geo_type": "implicit", "type": "cylinder"}}, "tree": {"c": []}}"#;
    let e = load(&deck(&dir, g)).unwrap_err().to_string();
    assert!(e.contains("sample_implicit"), "{e}");
}
