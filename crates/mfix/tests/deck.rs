//! Decks: every form of our own fixture, the tutorial deck against the tutorial scene, the
//! GUI section (STL and custom PSD), and each refusal with its message.

use std::path::{Path, PathBuf};

mod common;
use common::*;

use polydem_mfix::{DeckError, load, parse::parse_deck, translate};
use polydem_scene::schema::{DampingKw, LatticeKw, NormalKw, SceneFile, ShapeKw, TangentialKw};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir()
        .join(format!("polydem-mfix-{}", std::process::id()))
        .join(name);
    if d.exists() {
        std::fs::remove_dir_all(&d).unwrap();
    }
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The damped LSD collision time of a pair (mfix-semantics §5.1), by hand:
/// η = 2√(k m)|ln e|/√(π² + ln²e), t_c = π/√(k/m − (η/m)²/4).
fn t_c(m_eff: f64, e: f64, k: f64) -> f64 {
    let l = e.ln();
    let eta = 2.0 * (k * m_eff).sqrt() * l.abs() / (std::f64::consts::PI.powi(2) + l * l).sqrt();
    std::f64::consts::PI / (k / m_eff - (eta / m_eff).powi(2) / 4.0).sqrt()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(a.abs())
}

#[test]
fn our_fixture_reads_every_value_form_and_translates_field_by_field() {
    let t = load(&fixture("settle_box.mfx")).unwrap();
    let s = &t.scene;
    assert_eq!(s.title.as_deref(), Some("Two phases settling in a box"));
    assert_eq!(s.gravity, [0.0, 0.0, -9.81]);
    assert_eq!(s.domain.lo, [0.0; 3]);
    assert_eq!(s.domain.hi, [0.02, 0.02, 0.04]);
    assert_eq!(s.run.end_time, 0.02);
    assert_eq!(s.run.dt_factor, None);
    // DTSOLID: the shortest D_P0 collision time over the pairs (1,1) e = 0.9, (1,2) e = 0.8,
    // (2,2) e = 0.7, / 60.
    let m = |d: f64, rho: f64| std::f64::consts::FRAC_PI_6 * d.powi(3) * rho;
    let (m1, m2) = (m(2e-3, 2500.0), m(1.5e-3, 1000.0));
    let t_min = [
        t_c(m1 / 2.0, 0.9, 1000.0),
        t_c(m1 * m2 / (m1 + m2), 0.8, 1000.0),
        t_c(m2 / 2.0, 0.7, 1000.0),
    ]
    .into_iter()
    .fold(f64::INFINITY, f64::min);
    assert!(close(s.run.dt.unwrap(), t_min / 60.0, 1e-14));
    assert_eq!(s.output.frame_interval, 0.005);
    assert_eq!(s.phases.len(), 2);
    assert_eq!(s.phases[0].density, 2500.0);
    assert_eq!(s.phases[1].density, 1000.0);
    assert_eq!(s.phases[0].reference_diameter, Some(2e-3));
    assert_eq!(s.phases[0].psd, "uniform:min=0.0018,max=0.0022");
    assert_eq!(s.phases[1].psd, "mono:d=0.0015");
    // LSD with MFiX's D_P0 damping; pair restitutions in MFiX's order e11, e12, e22.
    let c = &s.contact;
    assert_eq!((c.normal, c.damping), (NormalKw::Hooke, DampingKw::Mfix));
    assert_eq!(c.tangential, Some(TangentialKw::LinearHistory));
    assert_eq!(c.particles.kn, Some(1000.0));
    assert_eq!(c.particles.kt_fac, Some(0.25));
    assert_eq!(c.particles.etat_fac, Some(0.4));
    assert_eq!(c.particles.friction, Some(0.3));
    let w = c.wall.unwrap();
    assert_eq!(
        (w.kn, w.kt_fac, w.etat_fac, w.friction, w.restitution),
        (Some(2000.0), Some(0.3), Some(0.45), Some(0.2), Some(0.6))
    );
    let e: Vec<([u32; 2], Option<f64>)> =
        c.pairs.iter().map(|p| (p.phases, p.restitution)).collect();
    assert_eq!(
        e,
        vec![
            ([1, 1], Some(0.9)),
            ([1, 2], Some(0.8)),
            ([2, 2], Some(0.7))
        ]
    );
    assert!(
        c.phase_walls.is_empty(),
        "equal wall restitutions need no override"
    );
    // IC 1 is gas only (skipped); IC 2 seeds phase 1 by count and phase 2 by mass.
    assert_eq!(s.inits.len(), 2);
    let (a, b) = (&s.inits[0], &s.inits[1]);
    assert_eq!(
        (a.phase, a.count, a.lattice),
        (1, Some(40), LatticeKw::Cubic)
    );
    assert_eq!((b.phase, b.mass), (2, Some(2e-5)));
    assert_eq!(a.region_box, Some([0.0, 0.0, 0.0, 0.02, 0.02, 0.03]));
    assert_eq!((a.spacing, a.randomness), (0.1, 0.5));
    assert_eq!(a.rand_factor, [1.0, 1.0, 0.5]);
    assert_eq!(a.velocity, [0.0, 0.0, -0.1]);
    assert_eq!(a.granular_temperature, Some(1e-4));
    assert_eq!(b.granular_temperature, None);
    // The inlet: the top face, into the domain, by mass flow from 5 ms.
    assert_eq!(s.inlets.len(), 1);
    let i = &s.inlets[0];
    assert_eq!((i.phase, i.shape), (2, ShapeKw::Rectangle));
    assert_eq!(i.normal, [0.0, 0.0, -1.0]);
    assert_eq!(i.center, [0.01, 0.01, 0.04]);
    assert_eq!(i.size, Some([0.02, 0.02]));
    assert_eq!((i.mass_rate, i.start), (Some(1e-3), 0.005));
    // Six domain-face walls; the floor BC is the z_min face.
    assert_eq!(s.geometry.planes.len(), 6);
    assert!(
        s.geometry.planes[4]
            .name
            .as_deref()
            .unwrap()
            .contains("BC 1 NSW")
    );
    assert!(
        t.notes
            .iter()
            .any(|n| n.contains("momentum equations are off"))
    );
    // Irrelevant keywords are reported by group, never silently dropped.
    let flat: Vec<&String> = t.irrelevant.iter().flat_map(|g| &g.1).collect();
    for k in [
        "dt",
        "mu_g0",
        "imax",
        "neighbor_search_n",
        "res_dt",
        "nodesi",
        "ic_t_s",
    ] {
        assert!(flat.iter().any(|x| *x == k), "{k} not reported: {flat:?}");
    }
    // The scene validates, builds and runs; the counts are the deck's.
    let scene = t.to_scene().unwrap();
    let mut run = scene.build(None).unwrap();
    let out = run.run_to(0.01, &mut (), &mut |_| true).unwrap();
    assert!(out.steps > 0);
    let f = run.solver().frame();
    assert_eq!(f.phase.iter().filter(|p| **p == 1).count(), 40);
    // floor(2e-5 kg / (1000 kg/m³ · π/6 · (1.5 mm)³)) = 11.
    let m2 = 1000.0 * std::f64::consts::FRAC_PI_6 * 1.5e-3_f64.powi(3);
    assert_eq!((2e-5 / m2).floor(), 11.0);
    assert!(f.phase.iter().filter(|p| **p == 2).count() >= 11);
}

fn scene_toml(path: &Path) -> SceneFile {
    toml_from(&std::fs::read_to_string(path).unwrap())
}

fn toml_from(text: &str) -> SceneFile {
    polydem_scene::Scene::parse(text, Path::new("."))
        .map(|s| s.file().clone())
        .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_tutorial_deck_gives_the_tutorial_scene() {
    let deck = repo().join("../shared/mfix/hopper_mass_inflow.mfx");
    let t = load(&deck).unwrap();
    let s = &t.scene;
    let want = scene_toml(&repo().join("data/scenes/hopper_mass_inflow.toml"));
    // The STL comes from the GUI section (no geometry.stl beside the deck).
    assert_eq!(s.geometry.stl.as_deref(), Some("hopper.stl"));
    assert!(t.notes.iter().any(|n| n.contains("geometry_dict")));
    assert!(t.notes.iter().any(|n| n.contains("ro_g0 = 0")));
    assert_eq!(s.gravity, want.gravity);
    assert_eq!(s.domain, want.domain);
    assert_eq!(s.run.end_time, want.run.end_time);
    assert_eq!(s.output.frame_interval, want.output.frame_interval);
    assert_eq!(s.run.integrator, want.run.integrator);
    // Phases: densities, D_P0 and PSDs equal.
    assert_eq!(s.phases, want.phases);
    // Contact parameters equal (the scene writes 2/7 to 16 digits, the deck to 14).
    let c = &s.contact;
    assert_eq!((c.normal, c.damping, c.tangential, c.rolling), {
        let w = &want.contact;
        (w.normal, w.damping, w.tangential, w.rolling)
    });
    for (got, exp) in [
        (c.particles, want.contact.particles),
        (c.wall.unwrap(), want.contact.wall.unwrap()),
    ] {
        assert_eq!(got.kn, exp.kn);
        assert!(close(got.kt_fac.unwrap(), exp.kt_fac.unwrap(), 1e-13));
        assert_eq!(
            (got.restitution, got.etat_fac, got.friction),
            (exp.restitution, exp.etat_fac, exp.friction)
        );
    }
    assert!(c.pairs.is_empty() && c.phase_walls.is_empty());
    // The bed: IC 2 (IC 1 is gas only), HEXA, 0.05 spacing, 1.05·MAX_RADIUS = 4.2 mm.
    assert_eq!(s.inits.len(), 1);
    let (a, b) = (&s.inits[0], &want.inits[0]);
    assert_eq!(
        (
            a.phase,
            a.lattice,
            a.spacing,
            a.solids_fraction,
            a.region_box
        ),
        (
            b.phase,
            b.lattice,
            b.spacing,
            b.solids_fraction,
            b.region_box
        )
    );
    assert!(close(a.wall_clearance.unwrap(), 4.2e-3, 1e-12));
    // The inlet: the 52-gon opening of MFiX's hopper.stl at y = 0.16, its true area.
    let (i, j) = (&s.inlets[0], &want.inlets[0]);
    assert_eq!((i.phase, i.shape, i.normal), (j.phase, j.shape, j.normal));
    assert_eq!(
        (i.velocity, i.solids_fraction),
        (j.velocity, j.solids_fraction)
    );
    for k in 0..3 {
        assert!((i.center[k] - j.center[k]).abs() < 1e-7, "{:?}", i.center);
    }
    // The scene rounds to 5 digits: 0.062386 m and 0.012242 m².
    assert!(
        close(i.radius.unwrap(), j.radius.unwrap(), 1e-5),
        "{:?}",
        i.radius
    );
    assert!(
        close(i.area.unwrap(), j.area.unwrap(), 5e-5),
        "{:?}",
        i.area
    );
    // dt: MFiX's DTSOLID = t_c(1–1)/50 = 4.656e-6 s (mfix-semantics §6.3), the scene's
    // fixed dt to its 4 digits.
    let dt = s.run.dt.unwrap();
    assert!(close(dt, want.run.dt.unwrap(), 1e-4), "{dt}");
    // By hand: m = π/6·(2 mm)³·2500, m_eff = m/2, η = 2√(k m_eff)|ln e|/√(π² + ln²e),
    // t_c = π/√(k/m_eff − (η/m_eff)²/4).
    let m_eff = std::f64::consts::FRAC_PI_6 * 0.002_f64.powi(3) * 2500.0 / 2.0;
    let tc = t_c(m_eff, 0.5, 1000.0);
    assert!(close(dt, tc / 50.0, 1e-14), "{dt} vs {}", tc / 50.0);
    t.to_scene().unwrap();
    // Irrelevant keywords of the deck are listed.
    let flat: Vec<&String> = t.irrelevant.iter().flat_map(|g| &g.1).collect();
    for k in [
        "drag_type",
        "imax",
        "tol_small_cell",
        "ks_model",
        "vtk_filebase",
        "desgridsearch_imax",
    ] {
        assert!(flat.iter().any(|x| *x == k), "{k}");
    }
}

/// Our own small deck around our own hopper STL (data/geometry/hopper.stl), with the STL
/// and a custom PSD named only in the GUI section.
fn gui_deck(dir: &Path, geometry_json: &str) -> PathBuf {
    std::fs::copy(
        repo().join("data/geometry/hopper.stl"),
        dir.join("my_hopper.stl"),
    )
    .unwrap();
    std::fs::copy(
        repo().join("data/psd/bimodal_cdf.txt"),
        dir.join("two_sizes.txt"),
    )
    .unwrap();
    let text = format!(
        "tstop = 0.01\nro_g0 = 0.0\nx_min = 0 x_max = 0.125\ny_min = -0.013 y_max = 0.16\n\
         z_min = 0 z_max = 0.125\ncartesian_grid = .T.\nuse_stl = .T.\nmmax = 1\n\
         solids_model(1) = 'DEM'\nd_p0(1) = 2e-3\nro_s0(1) = 2000\nkn = 100 kn_w = 100\n\
         mew = 0.5 mew_w = 0.5\ndes_en_input(1) = 0.5\ndes_en_wall_input(1) = 0.5\n\
         gener_part_config = .T.\n\
         ic_x_w(1) = 0 ic_x_e(1) = 0.125 ic_y_s(1) = -0.013 ic_y_n(1) = 0.16\n\
         ic_z_b(1) = 0 ic_z_t(1) = 0.125\nic_ep_g(1) = 0.99\nic_ep_s(1,1) = 0.01\n\
         ic_psd_type(1,1) = 'CUSTOM'\n\
         bc_type(1) = 'MI'\nbc_x_w(1) = 0 bc_x_e(1) = 0.125 bc_y_s(1) = 0.16 bc_y_n(1) = 0.16\n\
         bc_z_b(1) = 0 bc_z_t(1) = 0.125\nbc_ep_s(1,1) = 0.0\nbc_type(2) = 'CG_NSW'\n\
         #!MFIX-GUI geometry = {geometry_json}\n\
         #!MFIX-GUI psd = {{\"Two sizes\": {{\"type\": \"Custom\", \"filename\":\n\
         #!MFIX-GUI   \"${{proj_dir}}/two_sizes.txt\"}}}}\n\
         #!MFIX-GUI ic_distributions = [[1, [[1, \"Two sizes\"]]]]\n"
    );
    let p = dir.join("gui.mfx");
    std::fs::write(&p, text).unwrap();
    p
}

const STL_GEOMETRY: &str = r#"{"geometry_dict": {"my_hopper.stl": {"geo_type": "stl",
#!MFIX-GUI   "filename": "${proj_dir}/my_hopper.stl", "centerx": 0.0625}}, "tree":
#!MFIX-GUI   {"my_hopper.stl": []}}"#;

#[test]
fn the_gui_section_gives_the_stl_and_the_custom_psd_file() {
    let dir = scratch("gui");
    let t = load(&gui_deck(&dir, STL_GEOMETRY)).unwrap();
    assert_eq!(t.scene.geometry.stl.as_deref(), Some("my_hopper.stl"));
    assert_eq!(t.scene.phases[0].psd, "custom:file=two_sizes.txt");
    assert!(
        t.notes.iter().any(|n| n.contains("\"Two sizes\"")),
        "{:?}",
        t.notes
    );
    // An IC_PSD_0001_0001.txt beside the deck takes precedence, as in MFiX's solver.
    std::fs::copy(dir.join("two_sizes.txt"), dir.join("IC_PSD_0001_0001.txt")).unwrap();
    let t = load(&dir.join("gui.mfx")).unwrap();
    assert_eq!(t.scene.phases[0].psd, "custom:file=IC_PSD_0001_0001.txt");
    // So does geometry.stl.
    std::fs::copy(dir.join("my_hopper.stl"), dir.join("geometry.stl")).unwrap();
    let t = load(&dir.join("gui.mfx")).unwrap();
    assert_eq!(t.scene.geometry.stl.as_deref(), Some("geometry.stl"));
    let scene = t.to_scene().unwrap();
    let (p, _) = scene
        .seed_initial(Some(
            &polydem_geometry::WallMesh::from_stl(&dir.join("geometry.stl")).unwrap(),
        ))
        .unwrap();
    assert!(p.len() > 100, "{} seeded", p.len());
}

#[test]
fn gui_geometry_polydem_cannot_build_is_refused_by_name_with_how_to_export_it() {
    let dir = scratch("gui-implicit");
    let g = r#"{"geometry_dict": {"cylinder": {"geo_type": "procedural", "type": "cylinder", "radius": 0.05}}, "tree": {"cylinder": []}}"#;
    let e = load(&gui_deck(&dir, g)).unwrap_err().to_string();
    assert!(e.contains("`cylinder`") && e.contains("procedural"), "{e}");
    assert!(e.contains("export the geometry from the MFiX GUI"), "{e}");
    // A GUI transform of an STL is applied (tests/gui_geometry.rs); a missing file is named.
    let g =
        r#"{"geometry_dict": {"a.stl": {"geo_type": "stl", "filename": "a.stl", "scale": 2.0}}}"#;
    let e = load(&gui_deck(&dir, g)).unwrap_err().to_string();
    assert!(e.contains("a.stl"), "{e}");
}

/// A valid pure-DEM deck to break one line at a time.
const BASE: &str = "tstop = 0.01\nro_g0 = 0.0\nx_max = 0.01 y_max = 0.01 z_max = 0.01\n\
mmax = 1\nsolids_model(1) = 'DEM'\nd_p0(1) = 1e-3\nro_s0(1) = 2500\n\
kn = 100 kn_w = 100\nmew = 0.3 mew_w = 0.3\ndes_en_input(1) = 0.5\ndes_en_wall_input(1) = 0.5\n\
gener_part_config = .T.\n\
ic_x_w(1) = 0 ic_x_e(1) = 0.01 ic_y_s(1) = 0 ic_y_n(1) = 0.01 ic_z_b(1) = 0 ic_z_t(1) = 0.01\n\
ic_ep_g(1) = 0.9\nic_des_np(1,1) = 5\n";

/// The base deck with `from` replaced by `to`.
fn replaced(from: &str, to: &str) -> Result<polydem_mfix::Translation, DeckError> {
    assert!(BASE.contains(from), "{from}");
    translate(
        &parse_deck(&BASE.replace(from, to), "t.mfx")?,
        Path::new("."),
    )
}

fn with(extra: &str) -> Result<polydem_mfix::Translation, DeckError> {
    let deck = parse_deck(&format!("{BASE}{extra}"), "t.mfx")?;
    translate(&deck, Path::new("."))
}

fn without(key: &str) -> Result<polydem_mfix::Translation, DeckError> {
    let text: String = BASE
        .lines()
        .map(|l| {
            // Drop `key = value` wherever it is on the line.
            let mut out = Vec::new();
            let mut skip = 0;
            for w in l.split_whitespace() {
                if skip > 0 {
                    skip -= 1;
                    continue;
                }
                if w == key {
                    skip = 2;
                    continue;
                }
                out.push(w);
            }
            out.join(" ") + "\n"
        })
        .collect();
    translate(&parse_deck(&text, "t.mfx")?, Path::new("."))
}

#[test]
fn the_base_deck_is_valid() {
    let t = with("").unwrap();
    assert_eq!(t.scene.inits[0].count, Some(5));
    t.to_scene().unwrap();
}

#[test]
fn decks_that_need_the_fluid_are_refused_by_name() {
    let base_gas = BASE.replace("ro_g0 = 0.0\n", "");
    let coupled = |extra: &str| {
        translate(
            &parse_deck(&format!("{base_gas}{extra}"), "t.mfx").unwrap(),
            Path::new("."),
        )
    };
    refused(
        coupled("ro_g0 = 1.2\nmomentum_x_eq(0) = .True.\n"),
        &["t.mfx: CFD–DEM coupling is not supported (momentum_x_eq(0) = .True., ro_g0 = 1.2)"],
    );
    refused(
        coupled("ro_g0 = 1.2\n"),
        &["CFD–DEM coupling is not supported (momentum_x_eq(0) = .True. by default, ro_g0 = 1.2)"],
    );
    refused(coupled(""), &["ro_g0 undefined: ideal-gas density"]);
    refused(
        with("energy_eq = .True.\n"),
        &["coupling", "energy_eq = .True. on line 16"],
    );
    refused(
        with("species_eq(1) = .T.\n"),
        &["coupling", "species_eq(1)"],
    );
    refused(
        with("des_oneway_coupled = .T.\n"),
        &["coupling", "des_oneway_coupled"],
    );
    // A gas that cannot move: runs, with one note.
    let t = coupled(
        "ro_g0 = 1.2\nmomentum_x_eq(0) = .F.\nmomentum_y_eq(0) = .F.\nmomentum_z_eq(0) = .F.\n",
    )
    .unwrap();
    assert!(t.notes[0].contains("momentum equations are off"));
    let t = with("").unwrap();
    assert!(t.notes[0].contains("gas phase skipped: ro_g0 = 0"));
}

#[test]
fn unknown_keywords_name_their_line_and_the_nearest_key() {
    refused(
        with("tsotp = 1\n"),
        &["t.mfx:16: unknown keyword `tsotp` (nearest known keyword: `tstop`)"],
    );
    refused(
        with("des_en_inptu(1) = 0.5\n"),
        &["`des_en_inptu(1)`", "`des_en_input`"],
    );
}

#[test]
fn each_unsupported_feature_is_refused_by_name() {
    let cases: &[(&str, &[&str])] = &[
        (
            "monitor_type(1) = 1\n",
            &["t.mfx:16", "monitor_type(1) = 1", "types 101–110"],
        ),
        ("units = 'CGS'\n", &["units = 'CGS'", "SI"]),
        ("run_type = 'restart_1'\n", &["run_type", "restart"]),
        ("time = 0.1\n", &["`time = 0.1`"]),
        ("no_k = .T.\n", &["no_k", "2-D"]),
        ("cyclic_x_pd = .T.\n", &["cyclic_x_pd", "drives the gas"]),
        (
            "des_intg_method = 'ADAMS_BASHFORTH'\n",
            &["des_intg_method", "EULER"],
        ),
        ("mew_r = 0.01\n", &["mew_r = 0.01", "rolling"]),
        ("use_cohesion = .T.\n", &["use_cohesion"]),
        ("call_usr = .T.\n", &["call_usr", "user routines"]),
        (
            "cartesian_grid = .T.\n",
            &["cartesian_grid", "export it as STL"],
        ),
        ("cgp_stat_wt(1) = 8\n", &["CGDEM"]),
        (
            "bc_type(1) = 'PO'\nbc_x_w(1) = 0 bc_x_e(1) = 0.005 bc_y_s(1) = 0 bc_y_n(1) = 0.01 bc_z_b(1) = 0 bc_z_t(1) = 0\n",
            &["bc_type(1) = 'PO'", "part of the domain face"],
        ),
        (
            "bc_type(1) = 'CG_MI'\n",
            &["bc_type(1) = 'CG_MI'", "MFiX itself refuses"],
        ),
        (
            "bc_type(1) = 'NSW'\nbc_x_w(1) = 0 bc_x_e(1) = 0.01 bc_y_s(1) = 0 bc_y_n(1) = 0.01 bc_z_b(1) = 0.005 bc_z_t(1) = 0.005\n",
            &["inside the domain"],
        ),
        (
            "ic_psd_type(1,1) = 'GAMMA'\n",
            &["ic_psd_type(1,1)", "unknown PSD type 'GAMMA'"],
        ),
        (
            "ic_psd_type(1,1) = 'NORMAL'\nic_psd_mean_dp(1,1) = 1e-3\n",
            &["ic_psd_stdev(1,1)", "required"],
        ),
        ("ic_psd_type(1,1) = 'CUSTOM'\n", &["IC_PSD_0001_0001.txt"]),
        ("ic_ep_s(1,1) = 0.1\n", &["Error 1005"]),
        ("ic_des_lattice(1) = 'FCC'\n", &["'FCC'", "HEXA, CUBIC"]),
        ("kt_fac = 1.5\n", &["kt_fac", "[0, 1]"]),
        (
            "des_coll_model = 'HOOKE'\n",
            &["des_coll_model", "LSD, HERTZIAN"],
        ),
        ("dtsolid_factor = 5\n", &["dtsolid_factor", "≥ 10"]),
    ];
    for (extra, needles) in cases {
        refused(with(extra), needles);
    }
    refused(
        replaced("solids_model(1) = 'DEM'", "solids_model(1) = 'TFM'"),
        &["solids_model(1) = 'TFM'", "t.mfx:5"],
    );
    refused(
        replaced("gener_part_config = .T.", "gener_part_config = .F."),
        &[
            "`gener_part_config`",
            "particle_input.dat, which does not exist",
        ],
    );
    refused(without("kn"), &["`kn`", "is required"]);
    refused(without("mew_w"), &["`mew_w`", "is required"]);
    refused(with("").and_then(|_| with("kn = 'soft'\n")), &["set twice"]);
    refused(
        replaced("kn = 100", "kn = 'soft'"),
        &["t.mfx:8", "`kn`", "must be a number (got a string: 'soft')"],
    );
}

#[test]
fn one_phase_with_two_different_psds_is_refused() {
    let extra = "ic_x_w(2) = 0 ic_x_e(2) = 0.01 ic_y_s(2) = 0 ic_y_n(2) = 0.01 ic_z_b(2) = 0.005 ic_z_t(2) = 0.01\n\
                 ic_ep_g(2) = 0.9\nic_des_np(2,1) = 3\nic_psd_type(2,1) = 'UNIFORM'\n\
                 ic_psd_min_dp(2,1) = 1e-3\nic_psd_max_dp(2,1) = 1.2e-3\n";
    refused(
        with(extra),
        &["ic_psd_type(2,1)", "ic_psd_type(1,1)", "one PSD"],
    );
}

#[test]
fn readme_lists_exactly_the_irrelevant_keywords_table() {
    let readme = std::fs::read_to_string(repo().join("README.md")).unwrap();
    let start = "<!-- irrelevant-table: generated from crates/mfix/src/keywords/irrelevant.rs, checked by its tests -->\n";
    let a = readme
        .find(start)
        .expect("README has the table's start marker")
        + start.len();
    let b = readme[a..]
        .find("<!-- end irrelevant-table -->")
        .expect("README has the table's end marker")
        + a;
    let want = polydem_mfix::keywords::irrelevant_table_markdown();
    assert!(
        readme[a..b] == want,
        "README's table differs from keywords.rs; it should read:\n{want}"
    );
}

#[test]
fn particle_input_dat_gives_the_initial_particles() {
    let dir = scratch("pinput");
    let text = BASE.replace(
        "gener_part_config = .T.",
        "gener_part_config = .F.\nparticles = 2",
    );
    std::fs::write(dir.join("p.mfx"), &text).unwrap();
    // Version 1.0: x y z radius density u v w.
    std::fs::write(
        dir.join("particle_input.dat"),
        "0.002 0.002 0.002 5.0d-4 2500.0 0.0 0.0 -0.1\n0.006 0.006 0.006 5e-4 2500 0 0 0\n",
    )
    .unwrap();
    let t = load(&dir.join("p.mfx")).unwrap();
    let init = t.initial.clone().unwrap();
    assert_eq!((init.len(), init.phase.clone()), (2, vec![1, 1]));
    assert_eq!((init.d[0], init.vz[0]), (1e-3, -0.1));
    assert!(
        t.scene.inits.is_empty(),
        "IC solids do not seed with particle_input.dat"
    );
    assert!(
        t.notes
            .iter()
            .any(|n| n.contains("2 from particle_input.dat"))
    );
    let mut run = t.to_scene().unwrap().build(t.initial.clone()).unwrap();
    run.run_to(1e-3, &mut (), &mut |_| true).unwrap();
    assert_eq!(run.solver().len(), 2);
    // A density that matches no phase names the file and line.
    std::fs::write(
        dir.join("particle_input.dat"),
        "0.002 0.002 0.002 5.0d-4 2500.0 0.0 0.0 -0.1\n0.006 0.006 0.006 5e-4 1200 0 0 0\n",
    )
    .unwrap();
    let e = load(&dir.join("p.mfx")).unwrap_err().to_string();
    assert!(
        e.contains("particle_input.dat:2") && e.contains("match no phase"),
        "{e}"
    );
    // Missing: named, with the way out.
    std::fs::remove_file(dir.join("particle_input.dat")).unwrap();
    let e = load(&dir.join("p.mfx")).unwrap_err().to_string();
    assert!(
        e.contains("does not exist") && e.contains("particles = 0"),
        "{e}"
    );
}

/// MFiX's van der Waals cohesion (issue 24): translated onto the scene's `vdw` cohesion, the
/// particle constants on the pairs and the `wall_` ones on the walls; MFiX's own checks are
/// errors naming the keyword.
#[test]
fn van_der_waals_cohesion_translates_and_mfix_checks_name_their_keyword() {
    let vdw = "use_cohesion = .T.\nvan_der_waals = .T.\nhamaker_constant = 1e-19\n\
               vdw_inner_cutoff = 4e-10\nvdw_outer_cutoff = 1e-7\nwall_hamaker_constant = 2e-19\n\
               wall_vdw_inner_cutoff = 5e-10\nwall_vdw_outer_cutoff = 2e-7\nasperities = 1e-8\n";
    let t = with(vdw).unwrap_or_else(|e| panic!("{e}"));
    let c = &t.scene.contact;
    assert_eq!(c.cohesion, polydem_scene::schema::CohesionKw::Vdw);
    assert_eq!(c.particles.hamaker_constant, Some(1e-19));
    assert_eq!(c.particles.vdw_outer_cutoff, Some(1e-7));
    let w = c.wall.as_ref().unwrap();
    assert_eq!(w.hamaker_constant, Some(2e-19));
    assert_eq!(w.vdw_inner_cutoff, Some(5e-10));
    assert_eq!(w.asperities, Some(1e-8));
    assert!(
        t.notes.iter().any(|n| n.contains("factor_rlm")),
        "{:?}",
        t.notes
    );
    // Off unless use_cohesion: MFiX turns van_der_waals off.
    let t = with("van_der_waals = .T.\n").unwrap();
    assert_eq!(
        t.scene.contact.cohesion,
        polydem_scene::schema::CohesionKw::None
    );
    // MFiX's checks, by keyword.
    refused(
        with("use_cohesion = .T.\n"),
        &["use_cohesion", "van_der_waals"],
    );
    refused(
        with(&vdw.replace("vdw_inner_cutoff = 4e-10\n", "")),
        &["vdw_inner_cutoff", "UNDEFINED"],
    );
    refused(
        with(&vdw.replace("wall_hamaker_constant = 2e-19\n", "")),
        &["wall_hamaker_constant"],
    );
    refused(
        with(&vdw.replace("asperities = 1e-8", "asperities = -1e-8")),
        &["asperities", "≥ 0"],
    );
}
