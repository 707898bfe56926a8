//! Verdicts of MFiX decks (issue 27), on decks of our own: MFiX's whole keyword set known,
//! refusals before unknown keywords, usrnlst.inc keywords named, a coupled deck's sentence
//! first, `ppo`, MFiX's coarse-graining names, CG_PO/CG_MI flush with the domain converted,
//! STL facets of zero area dropped with one warning, and the MFiX 25.2.1 decks of
//! ../shared/mfix translated into moving walls.

use std::path::{Path, PathBuf};

mod common;
use common::*;

use polydem_mfix::{load, parse::parse_deck, translate};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir()
        .join(format!("polydem-mfix-verdicts-{}", std::process::id()))
        .join(name);
    if d.exists() {
        std::fs::remove_dir_all(&d).unwrap();
    }
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A valid pure-DEM deck (a 1 cm box, five particles).
const BASE: &str = "tstop = 0.01\nro_g0 = 0.0\nx_max = 0.01 y_max = 0.01 z_max = 0.01\n\
mmax = 1\nsolids_model(1) = 'DEM'\nd_p0(1) = 1e-3\nro_s0(1) = 2500\n\
kn = 100 kn_w = 100\nmew = 0.3 mew_w = 0.3\ndes_en_input(1) = 0.5\ndes_en_wall_input(1) = 0.5\n\
gener_part_config = .T.\n\
ic_x_w(1) = 0 ic_x_e(1) = 0.01 ic_y_s(1) = 0 ic_y_n(1) = 0.01 ic_z_b(1) = 0 ic_z_t(1) = 0.01\n\
ic_ep_g(1) = 0.9\nic_des_np(1,1) = 5\n";

fn with(extra: &str) -> Result<polydem_mfix::Translation, polydem_mfix::DeckError> {
    deck(&format!("{BASE}{extra}"))
}

#[test]
fn mfix_keywords_the_tutorials_set_are_known_and_reported() {
    // Keywords of MFiX 21.3's namelists that the DEM tutorials set (an earlier table called
    // them unknown): all irrelevant to a pure-DEM run, reported by reason.
    let t = with(
        "resid_string(1) = 'P0'\nresid_string(2) = 'U0'\nppg_den = 1.0\nphip = 0.6\n\
         vtk_u_g(1) = .T.\nvtk_geo(1,1) = 'is_0001.stl'\nnfactor = 500\nleq_pc(1) = 'NONE'\n\
         ps_massflow_g(1) = 0.001\nps_x_w(1) = 0.0\nppo = .False.\ndes_le_bc = .False.\n",
    )
    .unwrap();
    let flat: Vec<&String> = t.irrelevant.iter().flat_map(|g| &g.1).collect();
    for k in [
        "resid_string",
        "ppg_den",
        "phip",
        "vtk_u_g",
        "vtk_geo",
        "nfactor",
        "leq_pc",
        "ps_massflow_g",
        "ps_x_w",
        "des_le_bc",
    ] {
        assert!(flat.iter().any(|x| *x == k), "{k} not reported: {flat:?}");
    }
    // A refused feature at its inactive value is reported as such, not refused.
    assert!(
        t.irrelevant
            .iter()
            .any(|(why, k)| why.contains("inactive value") && k.contains(&"des_le_bc".to_owned()))
    );
    assert!(!t.preprocess_only);
}

#[test]
fn unknown_means_not_an_mfix_keyword_with_the_nearest_mfix_one() {
    refused(
        with("resid_strng(1) = 'P0'\n"),
        &["t.mfx:16: unknown keyword `resid_strng(1)` (nearest known keyword: `resid_string`)"],
    );
    // polydem's former coarse-graining names are not MFiX's: MFiX's are suggested and refused.
    refused(
        with("cg_stat_wt(1) = 8\n"),
        &["`cg_stat_wt(1)`", "`cgp_stat_wt`"],
    );
    refused(
        with("cgp_stat_wt(1) = 8\n"),
        &["cgp_stat_wt(1) = 8", "coarse-grained DEM", "cgp_d_p0"],
    );
    refused(
        with("cgp_d_p0(1) = 0.004\n"),
        &["cgp_d_p0(1) = 0.004", "CGDEM"],
    );
    // A statistical weight of 1 is a real particle: nothing to refuse.
    with("cgp_stat_wt(1) = 1.0\n").unwrap();
}

#[test]
fn refusals_come_before_unknown_keywords_and_user_keywords_are_named() {
    // An unknown keyword on line 16 and call_usr on line 17: the refusal is the verdict,
    // whatever the order; the other refusals are listed with it.
    let r = with("read_kf(3) = .True.\ncall_usr = .True.\nusr_ros(1) = .True.\n");
    refused(
        r,
        &[
            "t.mfx:17: `call_usr = .True.` is not supported",
            "user routines",
            "also refused in this deck: usr_ros(1) = .True. (line 18)",
        ],
    );
    // With an usrnlst.inc beside the deck declaring it, read_kf is a user keyword.
    let dir = scratch("usrnlst");
    std::fs::write(
        dir.join("usrnlst.inc"),
        "!     COMMON / USR_DATA_L / READ_KF\n      NAMELIST / USR_INPUT_DATA / DUMMY_DPA, READ_KF\n",
    )
    .unwrap();
    let text = format!("{BASE}read_kf(3) = .True.\nread_kf(4) = .True.\n");
    std::fs::write(dir.join("u.mfx"), &text).unwrap();
    let e = load(&dir.join("u.mfx")).unwrap_err().to_string();
    for n in [
        "u.mfx:16: `read_kf(3) = .True.` is not supported",
        "declared in usrnlst.inc beside the deck",
        "MFiX's user routines",
        "read_kf(4) = .True. (line 17)",
    ] {
        assert!(e.contains(n), "`{n}` not in {e}");
    }
    // Without the file it is a typo.
    refused(
        translate(&parse_deck(&text, "u.mfx").unwrap(), Path::new(".")),
        &["unknown keyword `read_kf(3)`"],
    );
}

#[test]
fn a_coupled_deck_is_refused_for_the_coupling_first() {
    let base_gas = BASE.replace("ro_g0 = 0.0\n", "ro_g0 = 1.2\n");
    let text = format!("{base_gas}momentum_y_eq(0) = .True.\ncall_usr = .True.\nnot_a_key = 1\n");
    refused(
        deck(&text),
        &[
            "t.mfx: CFD–DEM coupling is not supported (momentum_x_eq(0) = .True. by default, ro_g0 = 1.2)",
        ],
    );
}

#[test]
fn ppo_translates_reports_and_marks_the_run_preprocessing_only() {
    let t = with("ppo = .True.\n").unwrap();
    assert!(t.preprocess_only);
    assert!(
        t.notes.iter().any(|n| n.contains("ppo = .True.")),
        "{:?}",
        t.notes
    );
    t.to_scene().unwrap();
}

/// A 1 cm cube as ASCII STL, normals inward, with `extra` zero-area facets appended.
fn cube_stl(extra: usize) -> String {
    let v = |i: u32| {
        [
            (i & 1) as f64 * 0.01,
            ((i >> 1) & 1) as f64 * 0.01,
            ((i >> 2) & 1) as f64 * 0.01,
        ]
    };
    // Faces as quads of corner numbers, wound so their normals point into the cube.
    let quads = [
        [0, 1, 3, 2],
        [4, 6, 7, 5],
        [0, 4, 5, 1],
        [2, 3, 7, 6],
        [0, 2, 6, 4],
        [1, 5, 7, 3],
    ];
    let mut s = String::from("solid cube\n");
    let mut facet = |a: [f64; 3], b: [f64; 3], c: [f64; 3]| {
        s.push_str("facet normal 0 0 0\nouter loop\n");
        for p in [a, b, c] {
            s.push_str(&format!("vertex {} {} {}\n", p[0], p[1], p[2]));
        }
        s.push_str("endloop\nendfacet\n");
    };
    for q in quads {
        facet(v(q[0]), v(q[1]), v(q[2]));
        facet(v(q[0]), v(q[2]), v(q[3]));
    }
    for k in 0..extra {
        // Collinear corners along the x edge: zero area.
        let x = 0.001 * (k as f64 + 1.0);
        facet([0.0; 3], [x, 0.0, 0.0], [2.0 * x, 0.0, 0.0]);
    }
    s.push_str("endsolid cube\n");
    s
}

#[test]
fn zero_area_facets_are_dropped_with_one_warning_and_the_path_once() {
    let dir = scratch("zero-area");
    std::fs::write(dir.join("geometry.stl"), cube_stl(3)).unwrap();
    let text = BASE.replace(
        "gener_part_config",
        "cartesian_grid = .T.\nuse_stl = .T.\ngener_part_config",
    );
    std::fs::write(dir.join("z.mfx"), &text).unwrap();
    let t = load(&dir.join("z.mfx")).unwrap();
    let warnings: Vec<&String> = t
        .notes
        .iter()
        .filter(|n| n.starts_with("warning:"))
        .collect();
    assert_eq!(warnings.len(), 1, "{:?}", t.notes);
    let w = warnings[0];
    assert!(
        w.contains("3 of 15 facets have zero area and are dropped"),
        "{w}"
    );
    assert_eq!(w.matches("geometry.stl").count(), 1, "{w}");
    // The mesh the scene reads is written beside the deck, and runs.
    assert_eq!(t.scene.geometry.stl.as_deref(), Some("z.polydem.stl"));
    let written = polydem_geometry::read_stl(&dir.join("z.polydem.stl")).unwrap();
    assert_eq!(written.triangles.len(), 12);
    let mut run = t.to_scene().unwrap().build(None).unwrap();
    run.run_to(1e-3, &mut (), &mut |_| true).unwrap();
    assert_eq!(run.solver().len(), 5);
    // A file polydem cannot read names its path once.
    std::fs::write(
        dir.join("geometry.stl"),
        "solid broken\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n",
    )
    .unwrap();
    let e = load(&dir.join("z.mfx")).unwrap_err().to_string();
    assert_eq!(e.matches("geometry.stl").count(), 1, "{e}");
}

#[test]
fn cg_po_and_cg_mi_flush_with_the_domain_box_become_po_and_mi() {
    let dir = scratch("flush");
    std::fs::write(dir.join("geometry.stl"), cube_stl(0)).unwrap();
    // A 1 cm cube STL in a 1 cm domain: the top CG_PO box straddles z = z_max, the bottom
    // CG_MI box straddles z = 0 (a cut-cell inlet flush with the floor).
    let text = BASE.replace(
        "gener_part_config",
        "cartesian_grid = .T.\nuse_stl = .T.\ngener_part_config",
    ) + "bc_type(1) = 'CG_PO'\nbc_x_w(1) = 0 bc_x_e(1) = 0.01 bc_y_s(1) = 0 bc_y_n(1) = 0.01 bc_z_b(1) = 0.009 bc_z_t(1) = 0.011\n\
           bc_type(2) = 'CG_MI'\nbc_x_w(2) = 0.002 bc_x_e(2) = 0.008 bc_y_s(2) = 0.002 bc_y_n(2) = 0.008 bc_z_b(2) = -0.001 bc_z_t(2) = 0.001\n\
           bc_ep_s(2,1) = 0.1\nbc_w_s(2,1) = 0.1\nbc_type(3) = 'CG_NSW'\n";
    std::fs::write(dir.join("f.mfx"), &text).unwrap();
    let t = load(&dir.join("f.mfx")).unwrap();
    let s = &t.scene;
    assert_eq!(s.outlets.len(), 1);
    assert_eq!(s.outlets[0].point.unwrap()[2], 0.01);
    assert_eq!(s.outlets[0].normal, Some([0.0, 0.0, -1.0]));
    assert_eq!(s.inlets.len(), 1);
    assert_eq!(s.inlets[0].normal, [0.0, 0.0, 1.0]);
    assert_eq!(s.inlets[0].center[2], 0.0);
    assert!(
        t.notes
            .iter()
            .any(|n| n.contains("BC 1 CG_PO is flush with the domain face z_max"))
    );
    assert!(
        t.notes
            .iter()
            .any(|n| n.contains("BC 2 CG_MI is flush with the domain face z_min"))
    );
    // One inside the domain is refused, as MFiX refuses it with DEM solids.
    let inside = text.replace(
        "bc_z_b(1) = 0.009 bc_z_t(1) = 0.011",
        "bc_z_b(1) = 0.004 bc_z_t(1) = 0.006",
    );
    std::fs::write(dir.join("f.mfx"), &inside).unwrap();
    let e = load(&dir.join("f.mfx")).unwrap_err().to_string();
    assert!(
        e.contains("bc_type(1) = 'CG_PO'") && e.contains("MFiX itself refuses"),
        "{e}"
    );
}

#[test]
fn mfix_25_decks_translate_into_moving_walls() {
    use polydem_scene::schema::{MotionKw, SignalKw};
    let base = repo().join("../shared/mfix/mfix-25.2.1");
    // The drum: its own STL stays, its surface turns at the keyframe's ω(t) in rev/s.
    let t = load(&base.join("rotating_drum_3d/rotating_drum.mfx")).unwrap();
    let g = &t.scene.geometry;
    assert_eq!(g.stl.as_deref(), Some("geometry_0001.stl"));
    let w = g.surface.as_ref().unwrap().omega.clone().unwrap();
    match &w[2] {
        SignalKw::Table(k) => {
            assert_eq!((k.table.as_str(), k.column), (".KF/keyframe_0001.csv", 1));
            assert_eq!(k.scale, 2.0 * std::f64::consts::PI);
        }
        o => panic!("{o:?}"),
    }
    t.to_scene().unwrap();
    // The conveyor: the vessel is the wall mesh, each belt a mesh wall whose surface moves.
    let t = load(&base.join("conveyor_3d/conveyor.mfx")).unwrap();
    let names: Vec<&str> = t
        .scene
        .geometry
        .meshes
        .iter()
        .map(|m| m.name.as_str())
        .collect();
    assert_eq!(names, ["bc_3", "bc_4"]);
    assert!(t.scene.geometry.surface.is_none());
    t.to_scene().unwrap();
    // The mixer: two paddle sets turning at ±1 rev/s about z, 2000 particles from the CSV.
    let t = load(&base.join("mixer_3d/mixer_dem_3d.mfx")).unwrap();
    let omegas: Vec<SignalKw> = t
        .scene
        .geometry
        .meshes
        .iter()
        .map(|m| match &m.motion[..] {
            [MotionKw::Rotate { axis, omega, .. }] if *axis == [0.0, 0.0, 1.0] => omega.clone(),
            o => panic!("{o:?}"),
        })
        .collect();
    let tau = 2.0 * std::f64::consts::PI;
    assert_eq!(omegas, [SignalKw::Const(tau), SignalKw::Const(-tau)]);
    assert_eq!(t.initial.as_ref().unwrap().len(), 2000);
    t.to_scene().unwrap();
}
