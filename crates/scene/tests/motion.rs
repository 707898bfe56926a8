//! Moving walls in scenes: `motion` and `surface` on planes and on the mesh, translated into
//! the solver's configuration (tables read relative to the scene), refused by key when wrong,
//! and a rotating drum whose pose follows its rate.

use std::path::{Path, PathBuf};

use polydem_scene::{Scene, SceneError};
use polydem_solver::WallRef;

/// One sphere above a floor plane; `plane` is appended to the plane's table, `extra` to the
/// file.
fn scene(plane: &str, extra: &str) -> String {
    format!(
        r#"
gravity = [0.0, 0.0, -9.81]
[domain]
lo = [-0.05, -0.05, 0.0]
hi = [0.05, 0.05, 0.05]
[[geometry.plane]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
{plane}
[[phase]]
id = 1
density = 2500.0
psd = "mono:d=0.002"
[contact]
normal = "hooke"
tangential = "linear_history"
[contact.particles]
kn = 1000.0
restitution = 0.5
friction = 0.3
[output]
frame_interval = 0.01
[run]
end_time = 0.02
{extra}
"#
    )
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "polydem-scene-motion-{name}-{}",
        std::process::id()
    ));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn parse_in(text: &str, base: &Path) -> Result<Scene, SceneError> {
    Scene::parse(text, base)
}

#[track_caller]
fn invalid(plane: &str, extra: &str, key: &str, needle: &str) {
    let e = parse_in(&scene(plane, extra), Path::new("."))
        .unwrap_err()
        .to_string();
    assert!(e.contains(key) && e.contains(needle), "{e}");
}

#[test]
fn a_belt_and_a_tabulated_turntable_reach_the_solver() {
    let d = scratch("ok");
    std::fs::write(d.join("omega.csv"), "time,omega\n0.0,0.0\n1.0,2.0\n").unwrap();
    let text = scene(
        r#"surface = { velocity = [0.5, 0.0, 0.0] }
[[geometry.plane]]
name = "table"
point = [0.0, 0.0, 0.01]
normal = [0.0, 0.0, 1.0]
motion = [{ rotate = { center = [0.0, 0.0, 0.0], axis = [0.0, 0.0, 2.0], omega = { table = "omega.csv", column = 1, scale = 3.0 } } },
          { wiggle = { amplitude = [0.001, 0.0, 0.0], frequency = 10.0 } }]"#,
        "",
    );
    let s = parse_in(&text, &d).unwrap();
    let cfg = s.solver_config(None, &[]);
    assert_eq!(cfg.wall_motion.len(), 2);
    let belt = &cfg.wall_motion[0];
    assert_eq!(belt.wall, WallRef::Plane(0));
    assert!(belt.motion.is_static());
    let u = belt
        .surface
        .as_ref()
        .unwrap()
        .velocity_at(0.3, &polydem_core::Vec3::zeros());
    assert_eq!(u, polydem_core::Vec3::new(0.5, 0.0, 0.0));
    let table = &cfg.wall_motion[1];
    assert_eq!(table.wall, WallRef::Plane(1));
    assert_eq!(table.motion.motions.len(), 2);
    // The rate is 3 × the table's linear ramp: 3 rad/s at 0.5 s; the axis is normalised;
    // the torque is about the rotation's centre.
    let (_, tw) = table.motion.pose_and_twist(0.5);
    assert!((tw.omega.z - 3.0).abs() < 1e-12, "{tw:?}");
    assert_eq!(table.torque_center, polydem_core::Vec3::zeros());
    // The scene as written round-trips through its TOML.
    let again = parse_in(&s.effective_toml(), &d).unwrap();
    assert_eq!(again.file(), s.file());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn bad_motions_are_refused_by_their_key() {
    invalid(
        "motion = [{ rotate = { center = [0.0, 0.0, 0.0], axis = [0.0, 0.0, 0.0], omega = 1.0 } }]",
        "",
        "geometry.plane[1].motion[1].rotate.axis",
        "non-zero",
    );
    invalid(
        "motion = [{ wiggle = { amplitude = [0.001, 0.0, 0.0], period = 0.1, frequency = 10.0 } }]",
        "",
        "geometry.plane[1].motion[1].wiggle",
        "not both",
    );
    invalid(
        "motion = [{ riggle = { center = [0.0, 0.0, 0.0], axis = [0.0, 0.0, 1.0], amplitude_deg = 5.0 } }]",
        "",
        "geometry.plane[1].motion[1].riggle",
        "period",
    );
    invalid(
        r#"motion = [{ translate = { velocity = [0.0, { table = "missing.csv", column = 1 }, 0.0] } }]"#,
        "",
        "geometry.plane[1].motion[1].translate.velocity[2].table",
        "missing.csv",
    );
    invalid(
        "surface = { velocity = [1.0, 0.0, 0.0], center = [0.0, 0.0, inf] }",
        "",
        "geometry.plane[1].surface.center",
        "finite",
    );
    invalid(
        "",
        "[geometry]\nmotion = [{ translate = { velocity = [1.0, 0.0, 0.0] } }]",
        "geometry.motion",
        "has none",
    );
    // A motion that is not one of the four is a parse error naming the allowed ones.
    let e = parse_in(
        &scene("motion = [{ spin = { omega = 1.0 } }]", ""),
        Path::new("."),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("rotate") && e.contains("riggle"), "{e}");
}

#[test]
fn a_wall_monitor_names_a_moving_wall() {
    let belt = "name = \"belt\"\nsurface = { velocity = [0.5, 0.0, 0.0] }";
    let mon =
        |body: &str| format!("[[monitor]]\nname = \"m\"\nkind = \"wall\"\ninterval = 0.01\n{body}");
    parse_in(
        &scene(
            belt,
            &mon("wall = \"belt\"\nvariables = [\"force_x\", \"power\"]"),
        ),
        Path::new("."),
    )
    .unwrap();
    invalid(
        belt,
        &mon("wall = \"floor\"\nvariables = [\"power\"]"),
        "monitor[1].wall",
        "'belt'",
    );
    invalid(
        "",
        &mon("wall = \"plane_1\"\nvariables = [\"power\"]"),
        "monitor[1].wall",
        "has none",
    );
    invalid(
        belt,
        &mon("wall = \"belt\"\nvariables = [\"pmass\"]"),
        "monitor[1].variables",
        "torque_z",
    );
    invalid(
        belt,
        &mon("wall = \"belt\"\nbox = [0.0, 0.0, 0.0, 1.0, 1.0, 1.0]\nvariables = [\"power\"]"),
        "monitor[1].box",
        "no box",
    );
}

#[test]
fn a_bad_table_names_its_file_row_and_column() {
    let d = scratch("bad");
    std::fs::write(d.join("v.csv"), "t,v\n0.0,1.0\n0.5,x\n").unwrap();
    std::fs::write(d.join("back.csv"), "t,v\n0.0,1.0\n0.5,2.0\n0.4,3.0\n").unwrap();
    let m = |f: &str, c: usize| {
        format!(
            r#"motion = [{{ translate = {{ velocity = [{{ table = "{f}", column = {c} }}, 0.0, 0.0] }} }}]"#
        )
    };
    let e = parse_in(&scene(&m("v.csv", 1), ""), &d)
        .unwrap_err()
        .to_string();
    assert!(e.contains("v.csv:3") && e.contains("`x`"), "{e}");
    let e = parse_in(&scene(&m("v.csv", 2), ""), &d)
        .unwrap_err()
        .to_string();
    assert!(e.contains("v.csv:2") && e.contains("no column 2"), "{e}");
    let e = parse_in(&scene(&m("back.csv", 1), ""), &d)
        .unwrap_err()
        .to_string();
    assert!(e.contains("back.csv"), "{e}");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn the_rotating_drum_turns_at_its_rate_and_keeps_its_charge() {
    // data/scenes/rotating_drum.toml for 0.1 s: the mesh's pose is the rotation by ω t about
    // y (closed form, to rounding), nothing leaves the drum, the charge presses on it (force
    // down), the drum drags the settling charge along (the torque on the drum about its axis
    // opposes its turning) and gives it energy (power > 0).
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/scenes/rotating_drum.toml");
    let mut s = Scene::load(&path).unwrap();
    s.set_run(Some(0.1), None, None).unwrap();
    let mut run = s.build(None).unwrap();
    let out = run.run_to(0.1, &mut (), &mut |_| true).unwrap();
    let sol = run.solver();
    let planes = sol.model_summary().planes;
    let pose = sol.wall_pose(planes);
    let angle = 2.0 * sol.time();
    let (c, sn) = (angle.cos(), angle.sin());
    // Rotation about +y: x' = c x + s z, z' = −s x + c z.
    assert!(
        (pose.rotation[(0, 0)] - c).abs() < 1e-12,
        "{pose:?} at {angle}"
    );
    assert!(
        (pose.rotation[(0, 2)] - sn).abs() < 1e-12,
        "{pose:?} at {angle}"
    );
    assert_eq!(out.max_leaks, 0);
    assert!(sol.len() > 2500, "{} particles", sol.len());
    let loads = sol.wall_loads();
    assert_eq!(loads.len(), 1);
    let l = loads[0].1;
    assert!(
        l.force.z < 0.0 && l.torque.y < 0.0 && l.power > 0.0,
        "{l:?}"
    );
}

/// A second phase, 2, made a rigid group with the given `rigid_motion` (TOML) and `more` keys.
fn rigid_phase(motion: Option<&str>, more: &str) -> String {
    format!(
        "[[phase]]\nid = 2\ndensity = 7800.0\npsd = \"mono:d=0.002\"\n{}{more}\n",
        motion.map_or_else(String::new, |m| format!("rigid_motion = {m}\n"))
    )
}

#[test]
fn a_rigid_phase_reaches_the_solver_and_its_bad_keys_are_refused_by_name() {
    let s = parse_in(
        &scene(
            "",
            &rigid_phase(
                Some("[{ rotate = { center = [0.0, 0.01, 0.0], axis = [0.0, 0.0, 2.0], omega = 3.0 } }]"),
                "",
            ),
        ),
        Path::new("."),
    )
    .unwrap();
    let cfg = s.solver_config(None, &[]);
    assert_eq!(cfg.rigid.len(), 1);
    let g = &cfg.rigid[0];
    assert_eq!(g.phase, 2);
    // The torque centre defaults to the rotation's centre; the axis is normalised.
    assert_eq!(g.torque_center, polydem_core::Vec3::new(0.0, 0.01, 0.0));
    match &g.motion.motions[..] {
        [polydem_solver::motion::Motion::Rotate { axis, .. }] => {
            assert_eq!(*axis, polydem_core::Vec3::z());
        }
        m => panic!("{m:?}"),
    }
    // Named rigid_<phase>, numbered after the one plane: a wall monitor may name it.
    assert_eq!(s.moving_wall_names(), vec![("rigid_2".to_owned(), 1)]);
    assert_eq!(s.rigid_phases().collect::<Vec<_>>(), vec![2]);
    // The effective TOML reads back to the same scene.
    let again = parse_in(&s.effective_toml(), Path::new(".")).unwrap();
    assert_eq!(again.file(), s.file());
    // Refusals name the key.
    invalid(
        "",
        &rigid_phase(
            Some(
                "[{ rotate = { center = [0.0, 0.0, 0.0], axis = [0.0, 0.0, 0.0], omega = 1.0 } }]",
            ),
            "",
        ),
        "phase[2].rigid_motion[1].rotate.axis",
        "non-zero",
    );
    invalid(
        "",
        &rigid_phase(None, "rigid_torque_center = [0.0, 0.0, 0.0]"),
        "phase[2].rigid_torque_center",
        "rigid_motion",
    );
    invalid(
        "",
        &rigid_phase(
            Some("[]"),
            "[[inlet]]\nphase = 2\nshape = \"circle\"\ncenter = [0.0, 0.0, 0.04]\n\
             normal = [0.0, 0.0, -1.0]\nradius = 0.01\nvelocity = [0.0, 0.0, -0.1]\nsolids_fraction = 0.1",
        ),
        "inlet[1].phase",
        "rigid group",
    );
}
