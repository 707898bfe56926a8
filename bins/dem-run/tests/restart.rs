//! Checkpoints and restarts end to end, and the ParaView output read back by VTK itself.
//!
//! - The tutorial cut to 0.1 s, killed with SIGKILL at several random instants (and once
//!   stopped by Ctrl-C, which writes a checkpoint where it stops) and restarted from its last
//!   checkpoint each time, ends with `-o`, `--hist`, the snapshots and `--vtk`
//!   byte-identical to an uninterrupted run's, and a recording with every frame once.
//! - `--vtk`: each `.vtp` read by VTK's own XML reader (the `vtk` package from PyPI) holds
//!   the snapshot CSV's particles, arrays equal bit for bit; the `.pvd` lists the frames'
//!   times; `walls.vtp` holds the hopper mesh.
//! - Each stage's recording carries its layout (blueprint) and its name, as `rerun rrd print`
//!   reads them back.

use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use polydem_core::ParticleTable;

mod common;
use common::{dem_run, ok, rerun, rrd_rows, scratch, sibling};

const SCENE: &str = "data/scenes/hopper_mass_inflow.toml";

/// The outputs of a run into `dir`, as arguments.
fn outputs(dir: &Path) -> Vec<String> {
    let p = |s: &str| dir.join(s).display().to_string();
    vec![
        "-o".into(),
        p("final.csv"),
        "--hist".into(),
        p("hist.csv"),
        "--snapshots".into(),
        p("snaps"),
        "--rrd".into(),
        p("run.rrd"),
        "--vtk".into(),
        p("vtk"),
    ]
}

fn bytes(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The `step` of every `/world/particles` row of a recording, in order.
fn particle_steps(rrd: &Path) -> Vec<u64> {
    rrd_rows(rrd)
        .iter()
        .filter(|(e, _)| e == "/world/particles")
        .map(|(_, r)| r["step"].parse().unwrap())
        .collect()
}

#[test]
fn a_run_killed_at_random_instants_and_restarted_gives_the_uninterrupted_outputs() {
    let root = scratch("kill");
    let (full, cut) = (root.join("full"), root.join("cut"));
    std::fs::create_dir_all(&full).unwrap();
    std::fs::create_dir_all(&cut).unwrap();
    let end = ["--end-time", "0.1", "--seed", "5", "-q"];
    ok(&dem_run()
        .arg(SCENE)
        .args(end)
        .args(outputs(&full))
        .output()
        .unwrap());

    let ck = cut.join("run.ck");
    let mut rng = 0x2545_F491_4F6C_DD1Du64; // xorshift, fixed: the same instants every run
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng % 1000) as f64 / 1000.0
    };
    let mut restarts = 0;
    for kill in 0..=3 {
        let mut c = dem_run();
        c.arg(SCENE)
            .args(end)
            .args(outputs(&cut))
            .arg("--checkpoint")
            .arg(&ck)
            .args(["--checkpoint-interval", "0.004"]);
        if ck.exists() {
            c.arg("--restart").arg(&ck);
            restarts += 1;
        }
        if kill == 3 {
            ok(&c.output().unwrap());
            break;
        }
        let before = std::fs::metadata(&ck).ok().and_then(|m| m.modified().ok());
        let mut child = c.stderr(std::process::Stdio::null()).spawn().unwrap();
        // Wait for a new checkpoint, then kill at a random instant up to 1.5 s later.
        let t0 = Instant::now();
        while std::fs::metadata(&ck).ok().and_then(|m| m.modified().ok()) == before {
            assert!(
                t0.elapsed() < Duration::from_secs(300),
                "no checkpoint written"
            );
            if child.try_wait().unwrap().is_some() {
                panic!("dem-run ended before its kill {kill}");
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        std::thread::sleep(Duration::from_secs_f64(1.5 * next()));
        if kill == 1 {
            // Ctrl-C instead: dem-run stops between chunks and writes a checkpoint there.
            let k = Command::new("kill")
                .args(["-INT", &child.id().to_string()])
                .status()
                .unwrap();
            assert!(k.success());
            assert_eq!(child.wait().unwrap().code(), Some(1), "interrupted");
        } else {
            child.kill().unwrap(); // SIGKILL
            child.wait().unwrap();
        }
    }
    assert_eq!(restarts, 3);

    assert_eq!(
        bytes(&cut.join("final.csv")),
        bytes(&full.join("final.csv")),
        "-o"
    );
    assert_eq!(
        bytes(&cut.join("hist.csv")),
        bytes(&full.join("hist.csv")),
        "--hist"
    );
    let index = bytes(&full.join("snaps/frames.csv"));
    assert_eq!(bytes(&cut.join("snaps/frames.csv")), index, "frames.csv");
    let names: Vec<String> = String::from_utf8(index)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap().to_owned())
        .collect();
    assert_eq!(names.len(), 11, "frames at 0, 0.01, …, 0.1 s");
    for n in &names {
        assert_eq!(
            bytes(&cut.join("snaps").join(n)),
            bytes(&full.join("snaps").join(n)),
            "{n}"
        );
    }
    // ParaView: the same files, byte for byte.
    for n in (0..11)
        .map(|k| format!("particles_{k:05}.vtp"))
        .chain(["particles.pvd".to_owned(), "walls.vtp".to_owned()])
    {
        assert_eq!(
            bytes(&cut.join("vtk").join(&n)),
            bytes(&full.join("vtk").join(&n)),
            "{n}"
        );
    }
    // The recording: every frame in it once, in order; readable throughout. The uninterrupted
    // one has its footer (the chunk index); the restarted one holds the killed runs' streams
    // without one and continues without one, so its check skips footers.
    for (f, footers) in [(&full, "true"), (&cut, "false")] {
        let p = f.join("run.rrd");
        let v = rerun(&[
            "rrd",
            "verify",
            "--check-footers",
            footers,
            p.to_str().unwrap(),
        ]);
        assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stderr));
    }
    let steps = particle_steps(&full.join("run.rrd"));
    assert_eq!(steps.len(), 11);
    assert_eq!(particle_steps(&cut.join("run.rrd")), steps);
}

/// `SCENE` run quietly to `end` (s) with `args`.
fn run_to(end: &str, args: &[&str]) -> Output {
    dem_run()
        .arg(SCENE)
        .args(["--end-time", end, "-q"])
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn restarts_refuse_a_damaged_checkpoint_or_another_scene_by_name() {
    let dir = scratch("refuse");
    let ck = dir.join("a.ck");
    let go = |args: &[&str]| run_to("0.004", args);
    ok(&go(&[
        "--checkpoint",
        ck.to_str().unwrap(),
        "--checkpoint-interval",
        "0.002",
    ]));
    let good = bytes(&ck);
    let fails = |o: Output, needle: &str| {
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(
            err.contains(needle) && err.contains("a.ck"),
            "{needle}: {err}"
        );
    };
    std::fs::write(&ck, &good[..good.len() - 100]).unwrap();
    fails(go(&["--restart", ck.to_str().unwrap()]), "truncated");
    let mut b = good.clone();
    b[good.len() / 2] ^= 1;
    std::fs::write(&ck, &b).unwrap();
    fails(go(&["--restart", ck.to_str().unwrap()]), "corrupted");
    std::fs::write(&ck, &good).unwrap();
    fails(
        go(&["--restart", ck.to_str().unwrap(), "--seed", "99"]),
        "another scene",
    );
    // The intact file restarts.
    ok(&go(&["--restart", ck.to_str().unwrap()]));
}

#[test]
fn a_resealed_checkpoint_with_a_broken_field_exits_1_naming_it() {
    let dir = scratch("reseal");
    let ck = dir.join("a.ck");
    let go = |args: &[&str]| run_to("0.006", args);
    ok(&go(&[
        "--checkpoint",
        ck.to_str().unwrap(),
        "--checkpoint-interval",
        "0.004",
    ]));
    let good = bytes(&ck);
    let mut hash = [0u8; 32];
    hash.copy_from_slice(&good[12..44]);
    let intact = polydem_checkpoint::decode(&ck, &good, &hash).unwrap();
    type Edit = fn(&mut polydem_checkpoint::Checkpoint);
    let edits: [(&str, Edit); 5] = [
        ("pos[3]", |c| c.run.solver.pos[3][0] = f64::NAN),
        ("pos[3]", |c| c.run.solver.pos[3][2] = 1e308),
        ("pair_j[0]", |c| c.run.solver.pair_j[0] = u32::MAX - 22),
        ("diameter[0]", |c| c.run.solver.diameter[0] = -1.0),
        ("next_id", |c| c.run.next_id = 0),
    ];
    for (field, edit) in edits {
        let mut c = intact.clone();
        edit(&mut c);
        // Resealed: the header's length and the CRC-32 are right again.
        std::fs::write(&ck, polydem_checkpoint::encode(&hash, &c)).unwrap();
        let o = go(&["--restart", ck.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(1), "{field}: {err} {:?}", o.status);
        assert!(
            err.contains(&format!("`{field}`")) && err.contains("a.ck") && !err.contains("panic"),
            "{field}: {err}"
        );
    }
    std::fs::write(&ck, &good).unwrap();
    ok(&go(&["--restart", ck.to_str().unwrap()]));
}

const READ_VTK: &str = r#"
import json, sys
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
from vtkmodules.util.numpy_support import vtk_to_numpy
import numpy as np
def values(a):
    # Float64 as their bit patterns (exact through JSON), integers as they are.
    a = vtk_to_numpy(a)
    return (a.view(np.uint64) if a.dtype == np.float64 else a).tolist()
out = {}
for f in sys.argv[1:]:
    r = vtkXMLPolyDataReader()
    r.SetFileName(f)
    r.Update()
    if r.GetErrorCode() != 0:
        sys.exit("cannot read " + f)
    pd = r.GetOutput()
    d = {"points": values(pd.GetPoints().GetData()) if pd.GetNumberOfPoints() else [],
         "verts": pd.GetNumberOfVerts(), "polys": pd.GetNumberOfPolys()}
    for k in range(pd.GetPointData().GetNumberOfArrays()):
        a = pd.GetPointData().GetArray(k)
        d[a.GetName()] = values(a)
    out[f] = d
print(json.dumps(out))
"#;

#[test]
fn paraview_files_read_back_by_vtk_equal_the_snapshots() {
    let dir = scratch("vtk");
    let (vtk, snaps) = (dir.join("vtk"), dir.join("snaps"));
    ok(&dem_run()
        .arg(SCENE)
        .args(["--end-time", "0.02", "-q", "--vtk"])
        .arg(&vtk)
        .arg("--snapshots")
        .arg(&snaps)
        .output()
        .unwrap());
    let pvd = std::fs::read_to_string(vtk.join("particles.pvd")).unwrap();
    let index = std::fs::read_to_string(snaps.join("frames.csv")).unwrap();
    let frames: Vec<(String, String)> = index
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (c[1].to_owned(), c[4].to_owned())
        })
        .collect();
    assert_eq!(frames.len(), 3);
    let mut files = vec![vtk.join("walls.vtp").display().to_string()];
    for (k, (t, _)) in frames.iter().enumerate() {
        let f = format!("particles_{k:05}.vtp");
        assert!(
            pvd.contains(&format!(
                "timestep=\"{t}\" group=\"\" part=\"0\" file=\"{f}\""
            )),
            "{pvd}"
        );
        files.push(vtk.join(f).display().to_string());
    }
    let o = Command::new("python3")
        .arg("-c")
        .arg(READ_VTK)
        .args(&files)
        .output()
        .expect("python3 with the `vtk` package is needed: pip install vtk (scripts/test.sh does)");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let walls = &v[&files[0]];
    assert!(
        walls["polys"].as_u64().unwrap() > 100,
        "the hopper mesh's triangles"
    );
    for (k, (_, name)) in frames.iter().enumerate() {
        let t =
            ParticleTable::read_csv(std::fs::File::open(snaps.join(name)).unwrap(), name).unwrap();
        let p = &v[&files[k + 1]];
        let n = t.len();
        assert_eq!(p["verts"].as_u64().unwrap() as usize, n);
        let f = |x: &serde_json::Value| f64::from_bits(x.as_u64().unwrap());
        let int = |name: &str| -> Vec<u64> {
            p[name]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_u64().unwrap())
                .collect()
        };
        let col = |name: &str, c: usize| -> Vec<f64> {
            p[name]
                .as_array()
                .unwrap()
                .iter()
                .map(|r| if r.is_array() { f(&r[c]) } else { f(r) })
                .collect()
        };
        assert_eq!(col("points", 0), t.x);
        assert_eq!(col("points", 1), t.y);
        assert_eq!(col("points", 2), t.z);
        assert_eq!(col("velocity", 0), t.vx);
        assert_eq!(col("velocity", 2), t.vz);
        assert_eq!(col("diameter", 0), t.d);
        assert_eq!(
            col("radius", 0),
            t.d.iter().map(|d| 0.5 * d).collect::<Vec<_>>()
        );
        assert_eq!(int("id"), t.id);
        assert_eq!(
            int("phase"),
            t.phase.iter().map(|&i| u64::from(i)).collect::<Vec<_>>()
        );
        let spin = t.spin.as_ref().expect("the tutorial integrates rotation");
        assert_eq!(col("angular_velocity", 1), spin[1]);
    }
}

/// (view class, origin) of every view in a recording's blueprint, its recording name and its
/// time panel's timeline, as `rerun rrd print -vvv` reads them.
fn layout_of(rrd: &Path) -> (Vec<(String, String)>, Vec<String>, Vec<String>) {
    let rows = rrd_rows(rrd);
    let cell = |e: &str, c: &str| -> Vec<String> {
        rows.iter()
            .filter(|(entity, r)| entity.starts_with(e) && r.contains_key(c))
            .map(|(_, r)| r[c].trim_matches(['[', ']']).to_owned())
            .collect()
    };
    let views = cell("/view/", "ViewBlueprint:class_identifier")
        .into_iter()
        .zip(cell("/view/", "ViewBlueprint:space_origin"))
        .collect();
    (
        views,
        cell("/__properties", "RecordingInfo:name"),
        cell("/time_panel", "TimePanelBlueprint:timeline"),
    )
}

#[test]
fn each_recording_opens_on_its_layout_under_its_name() {
    let dir = scratch("layout");
    let rrd = dir.join("hopper.rrd");
    ok(&dem_run()
        .arg(SCENE)
        .args(["--end-time", "0.01", "-q", "--rrd"])
        .arg(&rrd)
        .output()
        .unwrap());
    let (views, name, timeline) = layout_of(&rrd);
    assert_eq!(
        name,
        [
            "MFiX hopper_mass_inflow: HEXA bed of phase 1, log-normal phase 2 raining in from the top"
        ]
    );
    assert_eq!(timeline, ["sim_time"]);
    for (class, origin) in [
        ("3D", "/world"),
        ("TextDocument", "/scene"),
        ("BarChart", "/histograms/phase_1"),
        ("BarChart", "/histograms/phase_2"),
        ("TimeSeries", "/stats/particles"),
        ("TimeSeries", "/stats/contacts"),
        ("TimeSeries", "/stats/kinetic_energy"),
        ("TimeSeries", "/stats/max_overlap_ratio"),
    ] {
        assert!(
            views.iter().any(|v| v.0 == class && v.1 == origin),
            "{class} view of {origin} missing: {views:?}"
        );
    }
    assert_eq!(views.len(), 8);
    // A scene with monitors gets one time series per monitor below the stats.
    let deck = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../crates/mfix/tests/fixtures/drain_box.mfx");
    let drained = dir.join("drain.rrd");
    ok(&dem_run()
        .arg(&deck)
        .args(["--end-time", "0.002", "-q", "--rrd"])
        .arg(&drained)
        .arg("--monitors")
        .arg(&dir)
        .output()
        .unwrap());
    let (views, _, _) = layout_of(&drained);
    for origin in [
        "/monitors/InBox",
        "/monitors/floor_flow",
        "/monitors/monitor_003",
    ] {
        assert!(
            views.iter().any(|v| v.0 == "TimeSeries" && v.1 == origin),
            "TimeSeries view of {origin} missing: {views:?}"
        );
    }
    // 3-D, scene, two phases' histograms, four stats, three monitors.
    assert_eq!(views.len(), 11);

    let psd = sibling("psd-sample").expect("psd-sample is built by cargo test --workspace");
    let p = dir.join("psd.rrd");
    ok(&Command::new(psd)
        .args([
            "normal", "--mean", "2e-3", "--stdev", "2e-4", "--count", "1000", "--rrd",
        ])
        .arg(&p)
        .output()
        .unwrap());
    let (views, name, timeline) = layout_of(&p);
    assert_eq!(name.len(), 1);
    assert!(
        name[0].starts_with("psd-sample normal:mean=0.002"),
        "{name:?}"
    );
    assert_eq!(timeline, ["step"]);
    let mut got: Vec<(String, String)> = views;
    got.sort();
    assert_eq!(
        got,
        [
            ("2D", "/psd/phase_1/pdf"),
            ("BarChart", "/psd/phase_1/expected"),
            ("BarChart", "/psd/phase_1/histogram"),
            ("TextDocument", "/psd/phase_1/summary"),
        ]
        .map(|(a, b)| (a.to_owned(), b.to_owned()))
    );

    let seed = sibling("seed-lattice").expect("seed-lattice is built by cargo test --workspace");
    let s = dir.join("seed.rrd");
    ok(&Command::new(seed)
        .current_dir(common::repo())
        .args([
            "--stl",
            "data/geometry/hopper.stl",
            "--solids-fraction",
            "0.01",
            "--psd",
            "normal",
            "--mean",
            "2e-3",
            "--stdev",
            "2e-4",
            "--min",
            "1e-3",
            "--max",
            "3e-3",
            "-q",
            "--rrd",
        ])
        .arg(&s)
        .stdout(std::process::Stdio::null())
        .output()
        .unwrap());
    let (views, name, _) = layout_of(&s);
    assert!(
        name[0].starts_with("seed-lattice: ") && name[0].ends_with(" particles"),
        "{name:?}"
    );
    let mut got = views;
    got.sort();
    assert_eq!(
        got,
        [("3D", "/"), ("TextDocument", "/seed/report")].map(|(a, b)| (a.to_owned(), b.to_owned()))
    );
}
