//! Scene validation, error paths, and inlets (rate, overlap freedom, deficit).

use std::f64::consts::FRAC_PI_6;
use std::path::Path;

use polydem_core::ParticleTable;
use polydem_scene::{InletRng, Scene, SceneError};
use polydem_solver::{Inlet, Solver, SolverError};

/// A small box with a floor, one phase, one rectangular inlet at the top; `{extra}` is
/// appended (more keys).
fn box_scene(inlet: &str, run: &str) -> String {
    format!(
        r#"
gravity = [0.0, -9.81, 0.0]
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.02, 0.05, 0.02]
[[geometry.plane]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
[[phase]]
id = 1
density = 2500.0
psd = "uniform:min=0.001,max=0.002"
[contact]
normal = "hooke"
[contact.particles]
kn = 100.0
restitution = 0.5
friction = 0.3
{inlet}
[output]
frame_interval = 0.01
[run]
end_time = 0.02
{run}
"#
    )
}

const INLET: &str = r#"
[[inlet]]
phase = 1
shape = "rectangle"
center = [0.01, 0.05, 0.01]
normal = [0.0, -1.0, 0.0]
size = [0.02, 0.02]
u_axis = [1.0, 0.0, 0.0]
velocity = [0.0, -1.0, 0.0]
solids_fraction = 0.07
"#;

fn parse(text: &str) -> Result<Scene, SceneError> {
    Scene::parse(text, Path::new("."))
}

#[test]
fn the_box_scene_is_valid_and_its_defaults_are_filled_in() {
    let s = parse(&box_scene(INLET, "")).unwrap();
    let eff = s.effective_toml();
    // Defaults appear in the effective scene (the recording's text document).
    assert!(eff.contains("attempts = 8"), "{eff}");
    assert!(eff.contains("integrator = \"symplectic_euler\""), "{eff}");
    // And it parses back to the same scene.
    let again = parse(&eff).unwrap();
    assert_eq!(again.file(), s.file());
}

#[test]
fn an_unknown_key_is_an_error_naming_it_and_the_allowed_keys() {
    let text = box_scene(INLET, "").replace("end_time = 0.02", "end_time = 0.02\nend_tme = 1.0");
    let e = parse(&text).unwrap_err();
    let m = e.to_string();
    assert!(matches!(e, SceneError::Parse { .. }), "{m}");
    assert!(
        m.contains("unknown field `end_tme`") && m.contains("end_time"),
        "{m}"
    );
}

#[test]
fn an_unknown_keyword_value_lists_the_allowed_values() {
    let text = box_scene(INLET, "").replace("normal = \"hooke\"", "normal = \"hook\"");
    let m = parse(&text).unwrap_err().to_string();
    assert!(
        m.contains("hook") && m.contains("`hooke`") && m.contains("`hertz`"),
        "{m}"
    );
}

#[test]
fn out_of_range_values_name_their_key() {
    let cases = [
        (
            "solids_fraction = 0.07",
            "solids_fraction = 0.07\nvolume_rate = 1e-5",
            "inlet[1].solids_fraction",
        ),
        (
            "restitution = 0.5",
            "restitution = 1.5",
            "contact.particles.restitution",
        ),
        (
            "frame_interval = 0.01",
            "frame_interval = -1.0",
            "output.frame_interval",
        ),
        ("density = 2500.0", "density = 0.0", "phase[1].density"),
        (
            "velocity = [0.0, -1.0, 0.0]",
            "velocity = [0.0, 1.0, 0.0]",
            "inlet[1].velocity",
        ),
    ];
    for (from, to, key) in cases {
        let text = box_scene(INLET, "").replacen(from, to, 1);
        let e = match parse(&text) {
            Err(e) => e,
            Ok(s) => s.build(None).unwrap_err(),
        };
        let m = e.to_string();
        assert!(m.contains(&format!("`{key}`")), "{key}: {m}");
    }
    let m = parse(&box_scene(INLET, "").replace("uniform:min=0.001", "uniform:min=0.003"))
        .unwrap_err()
        .to_string();
    assert!(m.contains("phase[1].psd"), "{m}");
}

#[test]
fn a_missing_stl_is_an_error_naming_the_key_and_the_path() {
    let text = box_scene(INLET, "").replace(
        "[[geometry.plane]]",
        "[geometry]\nstl = \"no/such.stl\"\n[[geometry.plane]]",
    );
    let s = parse(&text).unwrap();
    let m = s.build(None).unwrap_err().to_string();
    assert!(
        m.contains("geometry.stl") && m.contains("no/such.stl"),
        "{m}"
    );
}

#[test]
fn a_wrapped_error_is_in_the_message_once_and_not_chained() {
    use std::error::Error as _;
    // A chain of causes (the binaries' error line) then names the OS error once.
    let missing = Path::new("/nonexistent/polydem/scene.toml");
    let os = std::fs::read_to_string(missing).unwrap_err().to_string();
    let e = Scene::load(missing).unwrap_err();
    assert!(matches!(e, SceneError::Read { .. }), "{e:?}");
    assert_eq!(e.to_string().matches(&os).count(), 1, "{e}");
    assert!(e.source().is_none(), "{e:?}");
    let text = box_scene(INLET, "").replace(
        "[[geometry.plane]]",
        "[geometry]\nstl = \"/nonexistent/polydem/no.stl\"\n[[geometry.plane]]",
    );
    let e = parse(&text).unwrap().build(None).unwrap_err();
    assert!(matches!(e, SceneError::Geometry { .. }), "{e:?}");
    assert_eq!(e.to_string().matches(&os).count(), 1, "{e}");
    assert!(e.source().is_none(), "{e:?}");
}

#[test]
fn an_inlet_outside_the_domain_is_refused() {
    let text = box_scene(
        &INLET.replace(
            "center = [0.01, 0.05, 0.01]",
            "center = [0.015, 0.05, 0.01]",
        ),
        "",
    );
    let m = parse(&text).unwrap_err().to_string();
    assert!(
        m.contains("`inlet[1].center`") && m.contains("outside the domain"),
        "{m}"
    );
    let text = box_scene(
        &INLET.replace("center = [0.01, 0.05, 0.01]", "center = [0.01, 0.06, 0.01]"),
        "",
    );
    assert!(parse(&text).is_err());
}

#[test]
fn overlapping_initial_particles_are_refused() {
    let s = parse(&box_scene("", "")).unwrap();
    let mut t = ParticleTable::default();
    t.push(0, 1, 2e-3, [0.01, 0.01, 0.01]);
    t.push(1, 1, 2e-3, [0.01, 0.0115, 0.01]); // 1.5 mm apart < 2 mm
    t.push(2, 1, 2e-3, [0.005, 0.01, 0.005]);
    match s.build(Some(t.clone())) {
        Err(SceneError::Overlap { a, b, count, .. }) => assert_eq!((a, b, count), (0, 1, 1)),
        other => panic!("expected an overlap error, got {other:?}"),
    }
    // Touching exactly is fine.
    t.y[1] = 0.012;
    s.build(Some(t.clone())).unwrap();
    // Outside the domain is refused.
    t.y[1] = 0.07;
    assert!(matches!(
        s.build(Some(t)),
        Err(SceneError::Particle { id: 1, .. })
    ));
}

#[test]
fn a_time_step_above_the_stability_limit_is_refused() {
    // t_c of two 1 mm particles (the PSD's min) at kn = 100 N/m, e = 0.5 is ≈ 2.6e-4 s: the
    // limit 0.15·t_c is ≈ 3.9e-5 s, so 1e-4 s is refused and 1e-5 s accepted.
    let s = parse(&box_scene(INLET, "dt = 1e-4")).unwrap();
    match s.build(None) {
        Err(SceneError::Solver(SolverError::TimeStepTooLarge { ratio, limit, .. })) => {
            assert!(ratio > limit)
        }
        other => panic!("expected TimeStepTooLarge, got {other:?}"),
    }
    parse(&box_scene(INLET, "dt = 1e-5"))
        .unwrap()
        .build(None)
        .unwrap();
    // Forcing it runs.
    parse(&box_scene(INLET, "dt = 1e-4\nforce_dt = true"))
        .unwrap()
        .build(None)
        .unwrap();
}

/// Step an inlet alone through a solver built from the scene, checking every injected
/// particle against every other one and the walls at the moment it appears.
fn drive(scene: &Scene, t_end: f64) -> (Inlet, Solver, usize) {
    let cfg = scene.solver_config(None, &[]);
    let mut solver = Solver::new(&cfg, &ParticleTable::default()).unwrap();
    let run = scene.build(None).unwrap();
    let mut inlet = run.inlets().next().unwrap().clone();
    let mut rng = InletRng::new(scene.psd(1), scene.file().run.seed, 0);
    // The inlet of `run` has drawn its first diameter from the same stream: redo it here.
    let cfg_in = inlet.config().clone();
    inlet = Inlet::new(cfg_in, &mut rng).unwrap();
    let mut next_id = 0;
    let mut checked = 0;
    while solver.time() < t_end {
        let target = inlet
            .next_event()
            .min(t_end)
            .max(solver.time() + solver.dt());
        solver.run_until(target, None, &mut ()).unwrap();
        let before = solver.len();
        inlet.inject(&mut solver, &mut rng, &mut next_id).unwrap();
        let (p, d) = (solver.positions(), solver.diameters());
        for k in before..solver.len() {
            for j in 0..solver.len() {
                if j != k {
                    let gap = (p[k] - p[j]).norm() - 0.5 * (d[k] + d[j]);
                    assert!(
                        gap >= 0.0,
                        "particle {k} overlaps {j} by {:e} m at injection",
                        -gap
                    );
                }
            }
            // Floor at y = 0, and inside the inlet plane y = 0.05 by its radius.
            assert!(p[k].y + 0.5 * d[k] <= 0.05 && p[k].y - 0.5 * d[k] >= 0.0);
            assert!(p[k].x >= 0.5 * d[k] - 1e-12 && p[k].x <= 0.02 - 0.5 * d[k] + 1e-12);
            checked += 1;
        }
    }
    (inlet, solver, checked)
}

#[test]
fn the_inlet_delivers_its_volume_rate_within_one_particle_and_never_overlaps() {
    let scene = parse(&box_scene(INLET, "")).unwrap();
    let t_end = 0.02;
    let (inlet, solver, checked) = drive(&scene, t_end);
    let st = inlet.stats();
    // Closed form: Q = u_n·A·ε = 1 m/s · 4e-4 m² · 0.07 = 2.8e-5 m³/s.
    let q = 1.0 * 4e-4 * 0.07;
    assert!((inlet.volume_rate() - q).abs() < 1e-18);
    let requested = q * solver.time();
    assert!((st.requested_volume - requested).abs() < 1e-12 * requested);
    // The accumulator places a particle as soon as its volume is owed: the injected volume
    // trails the request by less than one particle (2 mm: 4.19e-9 m³), here 0.75 % of it.
    let v_max = FRAC_PI_6 * 8e-9;
    let lag = requested - st.injected_volume;
    assert!(
        lag >= -1e-18 && lag < v_max,
        "lag {lag:e} m³ (blocked {})",
        st.blocked
    );
    assert!(lag / requested < 0.01);
    assert_eq!(st.injected as usize, solver.len());
    assert_eq!(checked, solver.len());
    // Count: Q·T/V̄ with V̄ = π/6·E[d³] = π/6·(2⁴ − 1)/(4·1)·1e-9 m³; the count of a volume
    // budget has a relative sd of about CV(V)/√N ≈ 0.5/√286 ≈ 3 %: allow 5 sd.
    let vbar = FRAC_PI_6 * 15.0 / 4.0 * 1e-9;
    let n_exp = requested / vbar;
    let n = st.injected as f64;
    assert!((n - n_exp).abs() < 0.15 * n_exp, "count {n} vs {n_exp:.1}");
}

#[test]
fn an_overdriven_inlet_waits_for_room_reports_its_deficit_and_still_never_overlaps() {
    // ε = 0.7 at 0.05 m/s: far denser than particles can be placed without overlap.
    let inlet = INLET
        .replace("solids_fraction = 0.07", "solids_fraction = 0.7")
        .replace(
            "velocity = [0.0, -1.0, 0.0]",
            "velocity = [0.0, -0.05, 0.0]",
        );
    let scene = parse(&box_scene(&inlet, "")).unwrap();
    let (inlet, solver, checked) = drive(&scene, 0.02);
    let st = inlet.stats();
    assert!(st.blocked > 0, "{st:?}");
    assert!(st.deficit_volume() > 0.0 && st.max_wait > 0.0, "{st:?}");
    assert_eq!(checked, solver.len());
    assert!(solver.len() > 10);
}

#[test]
fn the_scene_seeds_its_init_regions_without_overlap_and_exactly() {
    let text = box_scene("", "").replace(
        "[output]",
        "[[init]]\nphase = 1\ncount = 200\nlattice = \"cubic\"\n[output]",
    );
    let s = parse(&text).unwrap();
    let mut run = s.build(None).unwrap();
    assert_eq!(run.solver().len(), 200);
    let out = run.run_to(0.01, &mut (), &mut |_| true).unwrap();
    // Frames at 0 and 0.01 s.
    assert_eq!(out.frames, 2);
    assert!(out.particle_steps >= 200 * u128::from(out.steps) - 1);
    assert_eq!(out.max_leaks, 0);
}

#[test]
fn periodic_axes_reach_the_solver_and_bad_ones_are_refused_by_name() {
    let periodic = |hi: &str, axes: &str| {
        box_scene("", "").replace(
            "hi = [0.02, 0.05, 0.02]",
            &format!("hi = {hi}\nperiodic = {axes}"),
        )
    };
    let s = parse(&periodic("[0.02, 0.05, 0.02]", r#"["x", "z"]"#)).unwrap();
    let b = s.solver_config(None, &[]).periodic.expect("a periodic box");
    assert_eq!(b.periodic, [true, false, true]);
    assert_eq!(b.max_diameter, Some(0.002));
    assert!(s.build(None).is_ok());
    // Ghost width: the PSD's 2 mm + the default skin 0.2 × 1 mm; 4.4 mm is not longer than
    // two of them.
    let m = parse(&periodic("[0.0044, 0.05, 0.02]", r#"["x"]"#))
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("domain.periodic") && m.contains("periodic x axis is 0.0044 m long"),
        "{m}"
    );
    // The floor (normal y) cuts the periodic y faces.
    let m = parse(&periodic("[0.02, 0.05, 0.02]", r#"["y"]"#))
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("geometry.plane[1]") && m.contains("cuts the periodic y faces"),
        "{m}"
    );
    let m = parse(&periodic("[0.02, 0.05, 0.02]", r#"["x", "x"]"#))
        .unwrap_err()
        .to_string();
    assert!(m.contains("names the x axis twice"), "{m}");
    assert!(parse(&periodic("[0.02, 0.05, 0.02]", r#"["w"]"#)).is_err());
}

#[test]
fn the_periodic_box_scene_is_valid() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/scenes/periodic_box.toml");
    let s = Scene::load(&path).unwrap();
    let b = s.solver_config(None, &[]).periodic.expect("a periodic box");
    assert_eq!(b.periodic, [true, true, false]);
}
