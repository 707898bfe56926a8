//! Moving walls end to end: `data/scenes/rotating_drum.toml` (the whole drum mesh turning).
//!
//! - Killed with SIGKILL after a checkpoint and restarted, it ends with `-o`, `--hist`, the
//!   snapshots, every ParaView file (the moving drum per frame, `walls.pvd`) and the wall
//!   monitor's CSV byte-identical
//!   to an uninterrupted run's: the drum's pose is a function of time, and the checkpoint holds
//!   when its wall candidates were found.
//! - The rigid paddle (`data/scenes/rigid_paddle.toml`, a rigid particle group) the same; its
//!   particles are in `-o` where their motion has them, and its load is in the summary.
//! - The recording moves the drum's mesh by a transform per frame and logs its load
//!   (`walls/drum/…`), as `rerun rrd print` reads them back; the log's summary gives the drive
//!   torque and power.

use std::path::Path;
use std::time::{Duration, Instant};

mod common;
use common::{dem_run, ok, rerun, rrd_rows, scratch};

const DRUM: &str = "data/scenes/rotating_drum.toml";
const PADDLE: &str = "data/scenes/rigid_paddle.toml";

fn outputs(dir: &Path) -> Vec<String> {
    let p = |s: &str| dir.join(s).display().to_string();
    vec![
        "-o".into(),
        p("final.csv"),
        "--hist".into(),
        p("hist.csv"),
        "--snapshots".into(),
        p("snaps"),
        "--vtk".into(),
        p("vtk"),
        "--monitors".into(),
        p("monitors"),
    ]
}

fn bytes(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// `scene` to `end` s uninterrupted, and again killed with SIGKILL once a checkpoint exists
/// and restarted: `-o`, `--hist`, every snapshot, ParaView and monitor file byte-identical.
/// Returns the uninterrupted run's folder.
fn killed_and_restarted_gives_the_same_bytes(
    scene: &str,
    end: &str,
    tag: &str,
) -> std::path::PathBuf {
    let root = scratch(tag);
    let (full, cut) = (root.join("full"), root.join("cut"));
    std::fs::create_dir_all(&full).unwrap();
    std::fs::create_dir_all(&cut).unwrap();
    let end = ["--end-time", end, "-q"];
    ok(&dem_run()
        .arg(scene)
        .args(end)
        .args(outputs(&full))
        .output()
        .unwrap());
    let ck = cut.join("run.ck");
    let run = |restart: bool| {
        let mut c = dem_run();
        c.arg(scene)
            .args(end)
            .args(outputs(&cut))
            .arg("--checkpoint")
            .arg(&ck)
            .args(["--checkpoint-interval", "0.02"]);
        if restart {
            c.arg("--restart").arg(&ck);
        }
        c
    };
    // Kill it once a checkpoint exists (and some time after it), then restart to the end.
    let mut child = run(false)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while !ck.exists() {
        assert!(t0.elapsed() < Duration::from_secs(300), "no checkpoint");
        assert!(child.try_wait().unwrap().is_none(), "ended before the kill");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(700));
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    ok(&run(true).output().unwrap());

    for f in ["final.csv", "hist.csv"] {
        assert_eq!(bytes(&cut.join(f)), bytes(&full.join(f)), "{f}");
    }
    for folder in ["snaps", "vtk", "monitors"] {
        let n = names(&full.join(folder));
        assert_eq!(names(&cut.join(folder)), n, "{folder}");
        for f in &n {
            let p = Path::new(folder).join(f);
            assert_eq!(
                bytes(&cut.join(&p)),
                bytes(&full.join(&p)),
                "{}",
                p.display()
            );
        }
    }
    full
}

#[test]
fn a_turning_drum_killed_and_restarted_gives_the_uninterrupted_outputs() {
    let full = killed_and_restarted_gives_the_same_bytes(DRUM, "0.15", "drum_kill");
    // The drum moves in the ParaView files: one walls file per frame, the first at rest.
    let v = names(&full.join("vtk"));
    let frames = v.iter().filter(|f| f.starts_with("particles_")).count();
    let walls = v.iter().filter(|f| f.starts_with("walls_")).count();
    assert!(frames >= 4 && walls == frames, "{v:?}");
    assert!(v.contains(&"walls.pvd".to_owned()));
    assert!(
        !v.contains(&"walls.vtp".to_owned()),
        "no wall is at rest: {v:?}"
    );
    assert_ne!(
        bytes(&full.join("vtk/walls_00000.vtp")),
        bytes(&full.join("vtk/walls_00001.vtp"))
    );
}

#[test]
fn the_recording_turns_the_drum_and_logs_its_load() {
    let dir = scratch("drum_rrd");
    let rrd = dir.join("drum.rrd");
    let err = ok(&dem_run()
        .arg(DRUM)
        .args(["--end-time", "0.1", "--rrd"])
        .arg(&rrd)
        .arg("--monitors")
        .arg(dir.join("monitors"))
        .output()
        .unwrap());
    // The monitor's CSV: a comment line, the header, a row every 10 ms from t = 0.
    let csv = std::fs::read_to_string(dir.join("monitors/drive.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert!(
        lines[0].starts_with('#') && lines[1] == "time,step,torque_y,power",
        "{csv}"
    );
    assert!(lines.len() >= 2 + 10, "{csv}");
    let v = rerun(&["rrd", "verify", rrd.to_str().unwrap()]);
    assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stderr));
    let rows = rrd_rows(&rrd);
    let count = |e: &str| rows.iter().filter(|(x, _)| x == e).count();
    let frames = count("/world/particles");
    assert!(frames >= 3, "{frames} frames");
    // The mesh once (static), its transform at every frame; the load at every frame.
    assert!(count("/world/geometry/drum") > frames, "{rows:?}");
    for q in ["torque_y", "power", "force_z"] {
        assert_eq!(count(&format!("/walls/drum/{q}")), frames, "{q}");
    }
    // The wall monitor `drive`: every 10 ms into the recording too.
    assert!(count("/monitors/drive/torque_y") >= 10, "{rows:?}");
    assert!(err.contains("1 moving walls"), "{err}");
    assert!(
        err.contains("moving wall mesh 1 at the end: force"),
        "{err}"
    );
}

#[test]
fn a_rigid_paddle_killed_and_restarted_gives_the_uninterrupted_outputs() {
    // The paddle's pose is a function of time and the checkpoint checks its particles: the
    // restart continues bit for bit.
    let full = killed_and_restarted_gives_the_same_bytes(PADDLE, "0.12", "paddle_kill");
    // Its particles are in the final particles where the motion has them: 0.12 s at 4 rad/s
    // about z turns the slab's farthest sphere (a corner, atan(3/30) = 0.1 rad off its long
    // axis at t = 0) by 0.48 rad: 0.15 rad of tolerance takes the corner's offset.
    let text = std::fs::read_to_string(full.join("final.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let (ph, x, y) = (col("phase"), col("x"), col("y"));
    let paddle: Vec<(f64, f64)> = lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|r| r[ph] == "2")
        .map(|r| (r[x].parse().unwrap(), r[y].parse().unwrap()))
        .collect();
    assert_eq!(paddle.len(), 30, "the paddle's particles");
    let far = paddle.iter().copied().fold((0.0, 0.0), |a: (f64, f64), b| {
        if b.0.hypot(b.1) > a.0.hypot(a.1) {
            b
        } else {
            a
        }
    });
    let angle = far.1.atan2(far.0).rem_euclid(std::f64::consts::PI);
    assert!(
        (angle - 0.48).abs() < 0.15,
        "the slab's axis is at {angle} rad"
    );
}

#[test]
fn the_summary_reports_the_paddles_load() {
    let dir = scratch("paddle_load");
    let err = ok(&dem_run()
        .arg(PADDLE)
        .args(["--end-time", "0.2", "--monitors"])
        .arg(dir.join("monitors"))
        .output()
        .unwrap());
    let line = err
        .lines()
        .find(|l| l.contains("moving wall rigid group rigid_2"))
        .unwrap_or_else(|| panic!("no load line in\n{err}"));
    assert!(line.contains("power to the particles"), "{line}");
    let csv = std::fs::read_to_string(dir.join("monitors/drive.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(2)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    // The paddle's velocity field is ω × (x − c) about its torque centre c: the power it gives
    // the bed is −ω·T of the torque T on it, sample by sample (both summed exactly from the
    // same contacts; 1e-12 relative for the two sums' rounding).
    for r in &rows {
        assert!(
            (r[3] + 4.0 * r[2]).abs() <= 1e-12 * r[3].abs().max(1e-30),
            "{r:?}"
        );
    }
    // Once the bed has landed on it (≈ 0.05 s), the paddle drives it: on average the torque
    // on it opposes its turning (−z) and it gives the bed power (single samples may not: a
    // bed turned along can push the blade).
    let late: Vec<&Vec<f64>> = rows.iter().filter(|r| r[0] > 0.05).collect();
    let n = late.len() as f64;
    let mean = |k: usize| late.iter().map(|r| r[k]).sum::<f64>() / n;
    assert!(n > 10.0 && mean(2) < 0.0 && mean(3) > 0.0, "{late:?}");
}
