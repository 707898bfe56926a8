//! MFiX 25's moving walls on decks of our own: keyframes (`.KF/` or beside the deck,
//! LINEAR/STEP, the keyword each column drives, refusals by name), `omega_unit`, wall BCs'
//! surface velocities (one CG wall, or a static vessel and moving belts as separate meshes),
//! `is_type = 'STL'` internal surfaces that move, `particle_input.csv`, and rigid particle
//! groups (`des_rigid_motion`: a paddle of particles from `particle_input.csv` that turns, the
//! screw axis of a velocity across ω, a keyframed one refused by name).

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use polydem_mfix::load;
use polydem_scene::schema::{InterpKw, MotionKw, SignalKw, SurfaceKw, TableKw};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir()
        .join(format!("polydem-mfix-moving-{}", std::process::id()))
        .join(name);
    if d.exists() {
        std::fs::remove_dir_all(&d).unwrap();
    }
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The box [lo, hi]³ (m) as ASCII STL, normals inward.
fn cube_stl(lo: f64, hi: f64) -> String {
    let v = |i: u32| {
        [
            if i & 1 == 1 { hi } else { lo },
            if (i >> 1) & 1 == 1 { hi } else { lo },
            if (i >> 2) & 1 == 1 { hi } else { lo },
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
    s
}

/// A pure-DEM deck in a 1 cm box whose STL wall is BC 1 (CG_NSW), five particles seeded.
const BASE: &str = "tstop = 0.01\nro_g0 = 0.0\nx_max = 0.01 y_max = 0.01 z_max = 0.01\n\
mmax = 1\nsolids_model(1) = 'DEM'\nd_p0(1) = 1e-3\nro_s0(1) = 2500\n\
kn = 100 kn_w = 100\nmew = 0.3 mew_w = 0.3\ndes_en_input(1) = 0.5\ndes_en_wall_input(1) = 0.5\n\
cartesian_grid = .T.\nuse_stl = .T.\ngener_part_config = .T.\n\
ic_x_w(1) = 0 ic_x_e(1) = 0.01 ic_y_s(1) = 0 ic_y_n(1) = 0.01 ic_z_b(1) = 0 ic_z_t(1) = 0.01\n\
ic_ep_g(1) = 0.9\nic_des_np(1,1) = 5\n\
bc_type(1) = 'CG_NSW'\n";

/// Write the deck `BASE + extra` as `d.mfx` in `dir` with its geometry.stl.
fn write(dir: &Path, extra: &str) -> PathBuf {
    std::fs::write(dir.join("geometry.stl"), cube_stl(0.0, 0.01)).unwrap();
    let p = dir.join("d.mfx");
    std::fs::write(&p, format!("{BASE}{extra}")).unwrap();
    p
}

const OMEGA_TABLE: &str = "\"Time (s)\", \"Omega_z (rev/s)\"\n0.0, 0.0\n0.5, 2.0\n1.0, 0.0\n";

fn table(file: &str, column: usize, interp: InterpKw, scale: f64) -> SignalKw {
    SignalKw::Table(TableKw {
        table: file.into(),
        column,
        interp,
        scale,
    })
}

#[test]
fn a_keyframe_drives_the_wall_omega_in_rev_per_s_about_the_rot_center() {
    let dir = scratch("drum");
    std::fs::create_dir_all(dir.join(".KF")).unwrap();
    std::fs::write(dir.join(".KF/keyframe_0001.csv"), OMEGA_TABLE).unwrap();
    let deck = write(
        &dir,
        "keyframe(1) = .True.\nkf_keyword(1,1) = 'bc_wall_omega(1,3)'\nomega_unit = 'rev/s'\n\
         bc_wall_rot_center(1,1) = 0.005\nbc_wall_rot_center(1,2) = 0.005\n",
    );
    let t = load(&deck).unwrap();
    let s = t
        .scene
        .geometry
        .surface
        .clone()
        .expect("the wall's surface moves");
    assert_eq!(
        s,
        SurfaceKw {
            velocity: None,
            omega: Some([
                SignalKw::Const(0.0),
                SignalKw::Const(0.0),
                table(".KF/keyframe_0001.csv", 1, InterpKw::Linear, 2.0 * PI),
            ]),
            center: Some([0.005, 0.005, 0.0]),
        }
    );
    assert!(t.scene.geometry.meshes.is_empty());
    assert!(
        t.notes
            .iter()
            .any(|n| n.contains("BC 1") && n.contains("REV/S × 6.28")),
        "{:?}",
        t.notes
    );
    // The scene reads the table (MFiX's CSV with its quoted header) and runs.
    let mut run = t.to_scene().unwrap().build(None).unwrap();
    run.run_to(2e-3, &mut (), &mut |_| true).unwrap();
    assert_eq!(run.solver().len(), 5);
    // The printed scene names the table relative to the deck's folder.
    let toml = t.scene_toml().unwrap();
    assert!(toml.contains(".KF/keyframe_0001.csv"), "{toml}");
}

#[test]
fn a_keyframe_beside_the_deck_with_step_interpolation_drives_a_belt_velocity() {
    let dir = scratch("beside");
    std::fs::write(
        dir.join("keyframe_0002.csv"),
        "\"t\", \"unused\", \"v\"\n0, 9, 0\n1, 9, -3\n",
    )
    .unwrap();
    let deck = write(
        &dir,
        "keyframe(2) = .T.\nkf_keyword(2,1) = 'NONE'\nkf_keyword(2,2) = 'BC_WALL_VEL(1,1)'\n\
         kf_interp(2) = 'step'\nbc_wall_vel(1,2) = 0.25\n",
    );
    let t = load(&deck).unwrap();
    let s = t.scene.geometry.surface.clone().unwrap();
    assert_eq!(
        s.velocity,
        Some([
            table("keyframe_0002.csv", 2, InterpKw::Step, 1.0),
            SignalKw::Const(0.25),
            SignalKw::Const(0.0),
        ])
    );
    assert_eq!(s.omega, None);
    assert!(
        t.notes
            .iter()
            .any(|n| n.contains("no .KF/keyframe_0002.csv; keyframe_0002.csv beside the deck")),
        "{:?}",
        t.notes
    );
    t.to_scene().unwrap();
}

#[test]
fn keyframes_mfix_cannot_give_us_are_refused_by_name_with_file_and_line() {
    let dir = scratch("refusals");
    // No table anywhere.
    let e = load(&write(
        &dir,
        "keyframe(3) = .T.\nkf_keyword(3,1) = 'bc_wall_vel(1,1)'\n",
    ))
    .unwrap_err()
    .to_string();
    assert!(e.contains("d.mfx:") && e.contains("`keyframe(3)`"), "{e}");
    assert!(
        e.contains(".KF/keyframe_0003.csv") && e.contains("does not exist"),
        "{e}"
    );
    std::fs::create_dir_all(dir.join(".KF")).unwrap();
    std::fs::write(dir.join(".KF/keyframe_0003.csv"), OMEGA_TABLE).unwrap();
    // Line 20 of the deck: BASE has 18 lines, then keyframe(3), then kf_keyword(3,1).
    for (target, needles) in [
        (
            "bc_u_s(2,1)",
            &["d.mfx:20:", "`kf_keyword(3,1) = 'bc_u_s(2,1)'`", "bc_u_s"][..],
        ),
        (
            "bc_wall_rot_center(1,1)",
            &["d.mfx:20:", "rotation centre that moves"][..],
        ),
    ] {
        let e = load(&write(
            &dir,
            &format!("keyframe(3) = .T.\nkf_keyword(3,1) = '{target}'\n"),
        ))
        .unwrap_err()
        .to_string();
        for n in needles {
            assert!(e.contains(n), "`{n}` not in {e}");
        }
    }
    // A keyframe driving a BC that is not a CG wall.
    let e = load(&write(
        &dir,
        "keyframe(3) = .T.\nkf_keyword(3,1) = 'bc_wall_omega(7,3)'\n",
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("bc_wall_omega(7,3)") && e.contains("7 is not a CG_ wall BC"),
        "{e}"
    );
    // Bad values.
    let e = load(&write(&dir, "omega_unit = 'rpm'\n"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("d.mfx:19: `omega_unit`") && e.contains("'RPM' is not a unit"),
        "{e}"
    );
    let e = load(&write(
        &dir,
        "keyframe(3) = .T.\nkf_keyword(3,1) = 'bc_wall_vel(1,1)'\nkf_interp(3) = 'cubic'\n",
    ))
    .unwrap_err()
    .to_string();
    assert!(e.contains("d.mfx:21: `kf_interp(3)`"), "{e}");
    // A rigid motion set on a phase that is not rigid is ignored, as MFiX ignores it.
    let t = load(&write(&dir, "des_rigid_motion_vel(1,2) = 0.5\n")).unwrap();
    assert!(t.scene.phases[0].rigid_motion.is_none());
    assert!(
        t.notes
            .iter()
            .any(|n| n.contains("des_rigid_motion_vel(1,2)") && n.contains("ignored")),
        "{:?}",
        t.notes
    );
    // A keyframe driving a rigid motion of a phase that is not rigid.
    let e = load(&write(
        &dir,
        "keyframe(3) = .T.\nkf_keyword(3,1) = 'des_rigid_motion_vel(1,2)'\n",
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("des_rigid_motion_vel(1,2)")
            && e.contains("1 is not a solids phase with des_rigid_motion = .True."),
        "{e}"
    );
}

/// A deck of two phases from `particle_input.csv`: phase 1 (four free spheres above) and
/// phase 2, a paddle of seven 1 mm spheres along x at y = 5 mm, 2 mm above the floor, with
/// the rigid-motion keywords `rigid`.
fn paddle_deck(dir: &Path, rigid: &str) -> PathBuf {
    let mut rows = String::from("X,Y,Z,phase_id,diameter,density,U,V,W\n");
    for k in 0..7 {
        rows.push_str(&format!(
            "{},0.005,0.002,2,0.001,7800,0,0,0\n",
            0.002 + 0.001 * f64::from(k)
        ));
    }
    for (x, y) in [
        (0.003, 0.004),
        (0.007, 0.006),
        (0.004, 0.0065),
        (0.006, 0.0035),
    ] {
        rows.push_str(&format!("{x},{y},0.0035,1,0.001,2500,0,0,0\n"));
    }
    std::fs::write(dir.join("particle_input.csv"), rows).unwrap();
    let p = write(dir, &format!("particles = 11\ngravity_z = -9.81\n{rigid}"));
    let text = std::fs::read_to_string(&p)
        .unwrap()
        .replace("gener_part_config = .T.", "gener_part_config = .F.")
        .replace(
            "mmax = 1\nsolids_model(1) = 'DEM'\nd_p0(1) = 1e-3\nro_s0(1) = 2500\n",
            "mmax = 2\nsolids_model(1) = 'DEM' 'DEM'\nd_p0(1) = 1e-3 1e-3\nro_s0(1) = 2500 7800\n",
        )
        .replace("des_en_input(1) = 0.5\n", "des_en_input(1) = 0.5 0.5 0.5\n")
        .replace(
            "des_en_wall_input(1) = 0.5\n",
            "des_en_wall_input(1) = 0.5 0.5\n",
        );
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn des_rigid_motion_turns_a_paddle_of_particles() {
    // MFiX 25's rigid group: phase 2 turns at ω = 10 rad/s about z through its
    // des_rigid_motion_rot_center; in the limit of small steps MFiX's field is ω × (x − c), a
    // rotation about that fixed axis: our motion exactly.
    let dir = scratch("rigid");
    let p = paddle_deck(
        &dir,
        "des_rigid_motion(2) = .T.\ndes_rigid_motion_omega(2,3) = 10.0\n\
         des_rigid_motion_rot_center(2,1) = 0.005\ndes_rigid_motion_rot_center(2,2) = 0.005\n",
    );
    let t = load(&p).unwrap();
    let ph = &t.scene.phases;
    assert_eq!(ph[0].rigid_motion, None);
    assert_eq!(
        ph[1].rigid_motion,
        Some(vec![MotionKw::Rotate {
            center: [0.005, 0.005, 0.0],
            axis: [0.0, 0.0, 1.0],
            omega: SignalKw::Const(10.0),
        }])
    );
    assert_eq!(ph[1].rigid_torque_center, Some([0.005, 0.005, 0.0]));
    assert!(
        t.notes
            .iter()
            .any(|n| n.contains("solids phase 2: a rigid particle group")),
        "{:?}",
        t.notes
    );
    // It runs: the paddle's particles are where the rotation puts them (the frames carry
    // them), the free ones stay in the box.
    let scene = t.to_scene().unwrap();
    let mut run = scene.build(t.initial.clone()).unwrap();
    let out = run.run_to(0.01, &mut (), &mut |_| true).unwrap();
    assert!(out.steps > 0);
    let f = run.solver().root_frame().unwrap();
    let time = f.time;
    let mut paddle = 0;
    for k in 0..f.ids.len() {
        let x = f.position[k];
        if f.phase[k] == 2 {
            paddle += 1;
            // Its reference: particle_input's row, x0 = (2 + j) mm, y0 = 5 mm.
            let r = x - polydem_core::Vec3::new(0.005, 0.005, 0.002);
            let a = r.y.atan2(r.x).rem_euclid(PI);
            let expect = (10.0 * time).rem_euclid(PI);
            assert!(
                r.norm() < 1e-12 || (a - expect).abs() < 1e-9,
                "{a} vs {expect}"
            );
        } else {
            assert!(x.iter().all(|c| (0.0..=0.01).contains(c)), "{x:?}");
        }
    }
    assert_eq!(paddle, 7);
}

#[test]
fn des_rigid_motion_across_its_axis_is_a_screw_and_keyframed_is_refused() {
    // v = 0.01 x̂ m/s with ω = 2 ẑ rad/s about c: MFiX's field v + ω × (x − c) is the rotation
    // about the parallel axis through c + ω × v/|ω|² = c + (0, 0.005, 0) m.
    let dir = scratch("rigid_screw");
    let p = paddle_deck(
        &dir,
        "des_rigid_motion(2) = .T.\ndes_rigid_motion_omega(2,3) = 2.0\n\
         des_rigid_motion_vel(2,1) = 0.01\ndes_rigid_motion_rot_center(2,1) = 0.005\ndes_rigid_motion_rot_center(2,2) = 0.005\n",
    );
    let t = load(&p).unwrap();
    assert_eq!(
        t.scene.phases[1].rigid_motion,
        Some(vec![MotionKw::Rotate {
            center: [0.005, 0.01, 0.0],
            axis: [0.0, 0.0, 1.0],
            omega: SignalKw::Const(2.0),
        }])
    );
    // The same with a keyframed ω: the screw axis would move in time: refused by name.
    std::fs::write(dir.join("keyframe_0001.csv"), OMEGA_TABLE).unwrap();
    let p = paddle_deck(
        &dir,
        "des_rigid_motion(2) = .T.\nkeyframe(1) = .T.\n\
         kf_keyword(1,1) = 'des_rigid_motion_omega(2,3)'\n\
         des_rigid_motion_vel(2,1) = 0.01\n",
    );
    let e = load(&p).unwrap_err().to_string();
    assert!(
        e.contains("des_rigid_motion_vel(2,1)") && e.contains("across its rotation axis"),
        "{e}"
    );
}

#[test]
fn omega_unit_converts_a_constant_wall_omega() {
    let dir = scratch("units");
    for (unit, factor) in [
        ("RAD/S", 1.0),
        ("DEG/S", PI / 180.0),
        ("REV/S", 2.0 * PI),
        ("RAD/MIN", 1.0 / 60.0),
        ("DEG/MIN", PI / 180.0 / 60.0),
        ("REV/MIN", 2.0 * PI / 60.0),
    ] {
        let t = load(&write(
            &dir,
            &format!("omega_unit = '{unit}'\nbc_wall_omega(1,1) = 3.0\n"),
        ))
        .unwrap();
        let w = t.scene.geometry.surface.unwrap().omega.unwrap();
        // The factor applied once, exactly as 3·factor (no other rounding).
        assert_eq!(w[0], SignalKw::Const(3.0 * factor), "{unit}");
    }
}

#[test]
fn a_static_vessel_and_a_moving_belt_are_separate_meshes() {
    let dir = scratch("belt");
    std::fs::write(dir.join("geometry_0001.stl"), cube_stl(0.0, 0.01)).unwrap();
    std::fs::write(dir.join("geometry_0002.stl"), cube_stl(0.002, 0.004)).unwrap();
    let deck = write(&dir, "bc_type(2) = 'CG_NSW'\nbc_wall_vel(2,1) = 0.5\n");
    let t = load(&deck).unwrap();
    let g = &t.scene.geometry;
    assert_eq!(g.stl.as_deref(), Some("geometry_0001.stl"));
    assert_eq!(g.surface, None);
    assert_eq!(g.meshes.len(), 1);
    let m = &g.meshes[0];
    assert_eq!(
        (m.name.as_str(), m.stl.as_str()),
        ("bc_2", "geometry_0002.stl")
    );
    assert!(m.motion.is_empty());
    assert!(m.one_sided, "a CG wall's normals point into the fluid");
    assert_eq!(
        m.surface.as_ref().unwrap().velocity,
        Some([
            SignalKw::Const(0.5),
            SignalKw::Const(0.0),
            SignalKw::Const(0.0)
        ])
    );
    t.to_scene().unwrap();
    // Without its own STL the belt cannot be told from the vessel.
    std::fs::remove_file(dir.join("geometry_0002.stl")).unwrap();
    let e = load(&deck).unwrap_err().to_string();
    assert!(
        e.contains("`bc_type(2)`") && e.contains("geometry_0002.stl"),
        "{e}"
    );
    // A wall velocity on a BC that is not a CG wall.
    let e = load(&write(&dir, "bc_wall_vel(5,1) = 0.5\n"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("d.mfx:19: `bc_wall_vel(5,1) = 0.5`") && e.contains("not a CG_ wall"),
        "{e}"
    );
}

#[test]
fn an_stl_internal_surface_moves_as_mfix_composes_it() {
    let dir = scratch("paddle");
    std::fs::write(dir.join("is_0001.stl"), cube_stl(0.004, 0.006)).unwrap();
    let deck = write(
        &dir,
        "is_type(1) = 'STL'\nis_x_w(1) = 0\nis_rebin_n = 100\nomega_unit = 'deg/s'\n\
         is_wall_omega(1,3) = 90\nis_wall_omega(1,1) = 45\nis_wall_vel(1,2) = 0.1\n\
         is_wall_rot_center(1,1) = 0.005\nis_wall_rot_center(1,2) = 0.005\nis_wall_rot_center(1,3) = 0.005\n",
    );
    let t = load(&deck).unwrap();
    let m = &t.scene.geometry.meshes;
    assert_eq!(m.len(), 1);
    assert_eq!(
        (m[0].name.as_str(), m[0].stl.as_str()),
        ("is_1", "is_0001.stl")
    );
    assert!(!m[0].one_sided);
    let c = [0.005; 3];
    assert_eq!(
        m[0].motion,
        vec![
            MotionKw::Translate {
                velocity: [
                    SignalKw::Const(0.0),
                    SignalKw::Const(0.1),
                    SignalKw::Const(0.0)
                ]
            },
            MotionKw::Rotate {
                center: c,
                axis: [0.0, 0.0, 1.0],
                omega: SignalKw::Const(90.0 * PI / 180.0)
            },
            MotionKw::Rotate {
                center: c,
                axis: [1.0, 0.0, 0.0],
                omega: SignalKw::Const(45.0 * PI / 180.0)
            },
        ]
    );
    assert_eq!(m[0].torque_center, Some(c));
    // is_rebin_n and the region box are read and reported as irrelevant.
    let flat: Vec<&String> = t.irrelevant.iter().flat_map(|g| &g.1).collect();
    assert!(flat.iter().any(|k| *k == "is_rebin_n") && flat.iter().any(|k| *k == "is_x_w"));
    let mut run = t.to_scene().unwrap().build(None).unwrap();
    run.run_to(2e-3, &mut (), &mut |_| true).unwrap();
    // Other internal-surface types are refused by name; a missing STL is named.
    let e = load(&write(&dir, "is_type(1) = 'IMPERMEABLE'\n"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("d.mfx:19: `is_type(1) = 'IMPERMEABLE'`") && e.contains("'STL'"),
        "{e}"
    );
    let deck = write(&dir, "is_type(1) = 'STL'\n");
    std::fs::remove_file(dir.join("is_0001.stl")).unwrap();
    let e = load(&deck).unwrap_err().to_string();
    assert!(
        e.contains("`is_type(1)`") && e.contains("is_0001.stl"),
        "{e}"
    );
}

#[test]
fn particle_input_csv_gives_the_initial_particles() {
    let dir = scratch("csv");
    std::fs::write(
        dir.join("particle_input.csv"),
        "X,Y,Z,phase_id,diameter,density,U,V,W,usr_var1\n\
         0.002,0.003,0.004,1,0.001,2500,0.1,0,0,1\n\
         0.006,0.003,0.004,1,0.0012,2500,0,0,-0.2,1\n\
         0.006,0.007,0.004,1,0.001,2500,0,0,0,1\n",
    )
    .unwrap();
    let extra = "des_usr_var_size = 1\nparticles = 2\n";
    let p = write(&dir, extra);
    let text = std::fs::read_to_string(&p)
        .unwrap()
        .replace("gener_part_config = .T.", "gener_part_config = .F.");
    std::fs::write(&p, text).unwrap();
    let t = load(&p).unwrap();
    let init = t.initial.as_ref().unwrap();
    assert_eq!(init.len(), 2, "particles = 2: the first two rows");
    assert_eq!(init.d, vec![0.001, 0.0012]);
    assert_eq!((init.x[1], init.vz[1], init.vx[0]), (0.006, -0.2, 0.1));
    assert!(
        t.notes
            .iter()
            .any(|n| n.contains("2 from particle_input.csv")),
        "{:?}",
        t.notes
    );
    // More particles asked than the file has, and a short row, name the file and line.
    let short = std::fs::read_to_string(&p)
        .unwrap()
        .replace("particles = 2", "particles = 4");
    std::fs::write(&p, short).unwrap();
    let e = load(&p).unwrap_err().to_string();
    assert!(
        e.contains("particle_input.csv") && e.contains("only 3"),
        "{e}"
    );
    std::fs::write(
        dir.join("particle_input.csv"),
        "x,y,z,diameter\n0.002,0.003,0.004,0.001\n0.002,0.003\n",
    )
    .unwrap();
    let e = load(&p).unwrap_err().to_string();
    assert!(
        e.contains("particle_input.csv:3:") && e.contains("2 columns"),
        "{e}"
    );
}

#[test]
fn soft_contacts_for_the_decks_heights_raise_the_guard_with_a_warning() {
    // kn_w = 0.01 N/m: a 1 mm, 2500 kg/m³ sphere (m = 1.309e-6 kg) falling the 1 cm box
    // (v = √(2·9.80665·0.01) = 0.4429 m/s) overlaps a wall by v·√(m/kn_w) = 5.07 mm = 5.07 d
    // undamped, 3.76 d damped by des_en_wall_input = 0.5 (f = 0.742, softness.rs), so the
    // limit is capped at 0.9; with kn_w = 100 (the base deck) 0.004 d: no change.
    let dir = scratch("soft");
    let t = load(&write(&dir, "")).unwrap();
    assert_eq!(t.scene.run.max_overlap, None);
    let soft = std::fs::read_to_string(write(&dir, ""))
        .unwrap()
        .replace("kn_w = 100", "kn_w = 0.01");
    std::fs::write(dir.join("d.mfx"), soft).unwrap();
    let t = load(&dir.join("d.mfx")).unwrap();
    assert_eq!(t.scene.run.max_overlap, Some(0.9));
    assert!(
        t.notes
            .iter()
            .any(|n| n.starts_with("warning: the contacts are soft")
                && n.contains("overlaps it by 3.76")),
        "{:?}",
        t.notes
    );
}
