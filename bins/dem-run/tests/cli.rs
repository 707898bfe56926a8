//! `dem-run` end to end: the MFiX hopper tutorial reduced to 0.05 s with the analysis
//! checks, the recording read back with the `rerun` CLI, determinism, the pipeline from
//! `seed-lattice`, Ctrl-C, and the error paths with their exit codes.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use polydem_analysis::{Expectations, check_histograms};
use polydem_core::ParticleTable;
use polydem_psd::PsdSpec;

mod common;
use common::{dem_run, ok, repo, rerun, rrd_rows, scratch, sibling};

const SCENE: &str = "data/scenes/hopper_mass_inflow.toml";
const NORMAL: &str = "normal:mean=0.002,stdev=0.0002,min=0.001,max=0.003";
const LOGNORMAL: &str = "lognormal:mean=0.0041,stdev=0.001,min=0.002,max=0.008";

fn read_particles(p: &Path) -> ParticleTable {
    ParticleTable::read_csv(std::fs::File::open(p).unwrap(), &p.display().to_string()).unwrap()
}
/// `frames.csv` rows: (time, particles, file, step).
fn frames(dir: &Path) -> Vec<(f64, usize, String, u64)> {
    std::fs::read_to_string(dir.join("frames.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (
                c[1].parse().unwrap(),
                c[3].parse().unwrap(),
                c[4].to_owned(),
                c[2].parse().unwrap(),
            )
        })
        .collect()
}
/// Entries of a printed list cell (`[1, 1, 2]`), or `None` when the printer truncated it.
fn list_len(cell: &str) -> Option<usize> {
    if cell.contains('…') {
        return None;
    }
    let inner = cell
        .trim()
        .trim_start_matches('[')
        .trim_end_matches(']')
        .trim();
    Some(if inner.is_empty() {
        0
    } else {
        inner.split(',').count()
    })
}

#[test]
fn the_reduced_hopper_tutorial_passes_the_analysis_checks_and_its_recording_reads_back() {
    let dir = scratch("hopper");
    let (rrd, hist, snaps) = (
        dir.join("hopper.rrd"),
        dir.join("hist.csv"),
        dir.join("snaps"),
    );
    let o = dem_run()
        .arg(SCENE)
        .args(["--end-time", "0.05", "--seed", "3", "--rrd"])
        .arg(&rrd)
        .arg("--hist")
        .arg(&hist)
        .arg("--snapshots")
        .arg(&snaps)
        .output()
        .unwrap();
    let err = ok(&o);
    assert!(o.stdout.is_empty(), "stdout carries data only");
    assert!(
        err.contains("left out:") && err.contains("particle-steps/s"),
        "{err}"
    );
    assert!(err.contains("leaks: 0 frames"), "{err}");

    let normal = PsdSpec::parse(NORMAL).unwrap().build().unwrap();
    let lognormal = PsdSpec::parse(LOGNORMAL).unwrap().build().unwrap();
    // Phase 1: MFiX's count floor(ε V / V̄) with V = 1.7178e-3 m³ and the exact truncated
    // V̄ = π/6·E[d³] (mfix-semantics §6.3: 3 981).
    let n1 = (0.01 * 1.7178e-3 / normal.mean_volume()).floor() as u64;
    assert_eq!(n1, 3981);
    let report = check_histograms(
        &hist,
        &Expectations {
            psd: vec![(1, normal), (2, lognormal.clone())],
            count: vec![(1, n1)],
        },
    )
    .unwrap();
    assert!(report.passed(), "{report}");

    // Frames every 0.01 s from 0 to 0.05 s.
    let fr = frames(&snaps);
    assert_eq!(fr.len(), 6);
    for (k, (t, ..)) in fr.iter().enumerate() {
        assert!((t - 0.01 * k as f64).abs() < 5e-6, "frame {k} at {t}");
    }
    // Inflow: 2 884 particles/s (0.1 · 0.1 m/s · 0.012242 m² / V̄₂) for 0.05 s ≈ 144; the
    // count of a volume budget fluctuates by about CV(V)/√N ≈ 8 %: allow 30 %.
    let last = read_particles(&snaps.join(&fr[5].2));
    let n2 = last.phase.iter().filter(|&&p| p == 2).count() as f64;
    let n2_exp = 0.1 * 0.1 * 0.012242 / lognormal.mean_volume() * fr[5].0;
    assert!(
        (n2 - n2_exp).abs() < 0.3 * n2_exp,
        "{n2} phase-2 particles, expected ≈ {n2_exp:.0}"
    );
    assert_eq!(last.phase.iter().filter(|&&p| p == 1).count() as u64, n1);
    for k in 0..last.len() {
        let p = last.pos(k);
        assert!(
            p[0] >= 0.0
                && p[0] <= 0.125
                && p[1] >= -0.013
                && p[1] <= 0.16
                && p[2] >= 0.0
                && p[2] <= 0.125
        );
    }

    // The recording: valid; one world/particles row per frame at the frame's step; the
    // stats/particles scalar of each frame equals the snapshot's count (4 000-entry point
    // lists are truncated by the printer: the small-scene test counts those).
    let v = rerun(&["rrd", "verify", rrd.to_str().unwrap()]);
    assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stderr));
    let rows = rrd_rows(&rrd);
    let steps: Vec<u64> = rows
        .iter()
        .filter(|(e, _)| e == "/world/particles")
        .map(|(_, r)| r["step"].parse().unwrap())
        .collect();
    assert_eq!(steps, fr.iter().map(|f| f.3).collect::<Vec<_>>());
    let counts: Vec<usize> = rows
        .iter()
        .filter(|(e, _)| e == "/stats/particles")
        .map(|(_, r)| {
            r["Scalars:scalars"]
                .trim_matches(['[', ']'])
                .parse::<f64>()
                .unwrap() as usize
        })
        .collect();
    assert_eq!(counts, fr.iter().map(|f| f.1).collect::<Vec<_>>());
    let listing = String::from_utf8_lossy(&rerun(&["rrd", "print", rrd.to_str().unwrap()]).stdout)
        .into_owned();
    for e in [
        "/world/geometry/hopper",
        "/histograms/phase_1",
        "/histograms/phase_2",
        "/stats/particles",
        "/stats/kinetic_energy",
        "/scene",
    ] {
        assert!(listing.contains(e), "{e} missing:\n{listing}");
    }
}

#[test]
fn same_seed_gives_byte_identical_csv_outputs_on_any_thread_count() {
    let dir = scratch("determinism");
    let go = |name: &str, threads: &str, seed: &str| {
        let (h, s) = (dir.join(format!("{name}.csv")), dir.join(name));
        ok(&dem_run()
            .arg(SCENE)
            .args([
                "--end-time",
                "0.02",
                "--threads",
                threads,
                "--seed",
                seed,
                "--hist",
            ])
            .arg(&h)
            .arg("--snapshots")
            .arg(&s)
            .output()
            .unwrap());
        let mut bytes = std::fs::read(&h).unwrap();
        for (_, _, f, _) in frames(&s) {
            bytes.extend(std::fs::read(s.join(f)).unwrap());
        }
        bytes
    };
    let a = go("a", "2", "5");
    assert_eq!(a, go("b", "2", "5"), "same seed, same bytes");
    assert_eq!(
        a,
        go("c", "1", "5"),
        "thread count does not change the results"
    );
    assert_ne!(a, go("d", "2", "6"), "another seed, another run");
}

#[test]
fn the_periodic_box_scene_crosses_its_faces_with_byte_identical_outputs_on_any_thread_count() {
    // data/scenes/periodic_box.toml (10^4 spheres, periodic in x and y) to 0.01 s: particles
    // cross the periodic faces, and --hist and -o are the same bytes on 1 and 2 threads.
    let dir = scratch("periodic");
    let go = |name: &str, threads: &str| {
        let (h, o) = (
            dir.join(format!("{name}-hist.csv")),
            dir.join(format!("{name}.csv")),
        );
        let log = ok(&dem_run()
            .arg("data/scenes/periodic_box.toml")
            .args(["--end-time", "0.01", "--threads", threads, "--hist"])
            .arg(&h)
            .arg("-o")
            .arg(&o)
            .output()
            .unwrap());
        let crossings: u64 = log
            .lines()
            .find_map(|l| l.strip_prefix("dem-run: periodic: "))
            .and_then(|l| l.split(' ').next())
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("no periodic line in the log:\n{log}"));
        assert!(crossings > 10, "only {crossings} crossings");
        let mut bytes = std::fs::read(&h).unwrap();
        bytes.extend(std::fs::read(&o).unwrap());
        bytes
    };
    assert!(go("one", "1") == go("two", "2"), "1 and 2 threads differ");
}

/// The tutorial scene's own run to 0.01 s, seed 4, snapshots in `dir/own`.
fn own_run(dir: &Path) -> PathBuf {
    let own = dir.join("own");
    ok(&dem_run()
        .arg(SCENE)
        .args(["--end-time", "0.01", "--seed", "4", "--snapshots"])
        .arg(&own)
        .output()
        .unwrap());
    own
}

/// The same run with its particles from `init` (`--init -` reads `stdin`), snapshots in
/// `dir/via`.
fn via_run(dir: &Path, init: &Path, stdin: Stdio) -> (PathBuf, Output) {
    let via = dir.join("via");
    let o = dem_run()
        .arg(SCENE)
        .args(["--end-time", "0.01", "--seed", "4", "--init"])
        .arg(init)
        .arg("--snapshots")
        .arg(&via)
        .stdin(stdin)
        .output()
        .unwrap();
    (via, o)
}

/// Every snapshot of `a` and `b` byte-identical, frame for frame (at least two frames).
fn assert_same_frames(a: &Path, b: &Path) {
    let (fa, fb) = (frames(a), frames(b));
    assert_eq!(fa.len(), fb.len());
    assert!(fa.len() >= 2);
    for ((_, _, x, _), (_, _, y, _)) in fa.iter().zip(&fb) {
        assert_eq!(
            std::fs::read(a.join(x)).unwrap(),
            std::fs::read(b.join(y)).unwrap(),
            "{x}"
        );
    }
}

/// seed-lattice's arguments for the scene's bed (after the diameter source).
const BED_ARGS: [&str; 11] = [
    "--seed",
    "4",
    "--stl",
    "data/geometry/hopper.stl",
    "--lattice",
    "hex",
    "--region-volume",
    "1.7178e-3",
    "--wall-clearance",
    "4.2e-3",
    "--quiet",
];

#[test]
fn the_pipeline_from_seed_lattice_gives_the_scenes_own_result() {
    let dir = scratch("pipeline");
    let own = own_run(&dir);
    let Some(seed_lattice) = sibling("seed-lattice") else {
        // Built by `cargo test --workspace`; with `-p dem-run` alone, test `--init FILE`
        // with the scene's own seeding (frame 0) instead.
        let fr_own = frames(&own);
        let init = own.join(&fr_own[0].2);
        let (via, o) = via_run(&dir, &init, Stdio::null());
        ok(&o);
        let fr_via = frames(&via);
        assert_eq!(
            std::fs::read(own.join(&fr_own[1].2)).unwrap(),
            std::fs::read(via.join(&fr_via[1].2)).unwrap()
        );
        return;
    };
    // seed-lattice samples the PSD on the same stream ("psd-sample") and counts MFiX's way.
    let mut seed = Command::new(seed_lattice)
        .current_dir(repo())
        .args([
            "--psd", "normal", "--mean", "2e-3", "--stdev", "2e-4", "--min", "1e-3", "--max",
            "3e-3",
        ])
        .args(BED_ARGS)
        .args(["--solids-fraction", "0.01"])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let (via, o) = via_run(&dir, Path::new("-"), seed.stdout.take().unwrap().into());
    assert!(seed.wait().unwrap().success());
    ok(&o);
    assert_same_frames(&own, &via);
}

#[test]
fn the_three_stage_pipeline_with_counts_gives_the_scenes_own_result() {
    // psd-sample --count N | seed-lattice --count N | dem-run --init -: the diameters come
    // from the same stream ("psd-sample", seed 4) as the scene's own seeding, and N = 3 981 is
    // the count the scene's solids fraction gives (floor(φ V / V̄) with the exact mean volume),
    // so every frame must be byte-identical. (A stream cut by volume instead, `--volume`,
    // ends at the shortest run reaching it — one particle fewer or more than the floor.)
    let (Some(psd_sample), Some(seed_lattice)) = (sibling("psd-sample"), sibling("seed-lattice"))
    else {
        // Only built by `cargo test --workspace`.
        return;
    };
    let dir = scratch("pipeline3");
    let own = own_run(&dir);
    let mut sample = Command::new(psd_sample)
        .args([
            "normal", "--mean", "2e-3", "--stdev", "2e-4", "--min", "1e-3", "--max", "3e-3",
            "--count", "3981", "--seed", "4",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut seed = Command::new(seed_lattice)
        .current_dir(repo())
        .args(BED_ARGS)
        .args(["--count", "3981", "--d-max", "3e-3"])
        .stdin(sample.stdout.take().unwrap())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let (via, o) = via_run(&dir, Path::new("-"), seed.stdout.take().unwrap().into());
    assert!(sample.wait().unwrap().success());
    assert!(seed.wait().unwrap().success());
    ok(&o);
    assert_same_frames(&own, &via);
}

#[test]
fn ctrl_c_stops_cleanly_with_valid_outputs() {
    let dir = scratch("ctrl-c");
    let (rrd, hist) = (dir.join("r.rrd"), dir.join("h.csv"));
    let child = dem_run()
        .arg(SCENE)
        .arg("--rrd")
        .arg(&rrd)
        .arg("--hist")
        .arg(&hist)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until at least two frames are written, then interrupt.
    let t0 = std::time::Instant::now();
    let frames_written = |p: &Path| -> usize {
        std::fs::read_to_string(p).map_or(0, |s| {
            let mut ts: Vec<String> = s
                .lines()
                .skip(1)
                .filter_map(|l| l.split(',').next().map(str::to_owned))
                .collect();
            ts.dedup();
            ts.len()
        })
    };
    while frames_written(&hist) < 2 {
        assert!(t0.elapsed().as_secs() < 60, "no frame after 60 s");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let k = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(k.success());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("dem-run: error: interrupted at t ="), "{err}");
    let v = rerun(&["rrd", "verify", rrd.to_str().unwrap()]);
    assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stderr));
    // The histogram file is complete: every group's structure passes.
    let report = check_histograms(&hist, &Expectations::default()).unwrap();
    assert!(report.passed(), "{report}");
}

fn scene_with(dir: &Path, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo().join(SCENE)).unwrap();
    assert!(text.contains(from), "{from}");
    let text = text.replacen(from, to, 1).replace(
        "../geometry/hopper.stl",
        &repo()
            .join("data/geometry/hopper.stl")
            .display()
            .to_string(),
    );
    let p = dir.join("scene.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn fails(o: &Output, code: i32, needle: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(code), "{err}");
    assert!(o.stdout.is_empty());
    assert!(
        err.starts_with("dem-run: error:") && err.contains(needle),
        "{needle}: {err}"
    );
}

#[test]
fn error_paths_have_clear_messages_and_exit_codes() {
    let dir = scratch("errors");
    // Usage errors: exit 2.
    let o = dem_run().args([SCENE, "--no-such-flag"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    fails(
        &dem_run().args([SCENE, "--threads", "0"]).output().unwrap(),
        2,
        "--threads",
    );
    // Data errors: exit 1, naming the key.
    fails(
        &dem_run().arg("no/such/scene.toml").output().unwrap(),
        1,
        "no/such/scene.toml",
    );
    let s = scene_with(&dir, "hist_bins = 20", "hist_bins = 20\nhist_binz = 3");
    fails(
        &dem_run().arg(&s).output().unwrap(),
        1,
        "unknown field `hist_binz`",
    );
    let s = scene_with(
        &dir,
        "stl = \"../geometry/hopper.stl\"",
        "stl = \"missing.stl\"",
    );
    fails(&dem_run().arg(&s).output().unwrap(), 1, "geometry.stl");
    let s = scene_with(
        &dir,
        "center = [0.0625, 0.16, 0.0625]",
        "center = [0.0625, 0.20, 0.0625]",
    );
    fails(&dem_run().arg(&s).output().unwrap(), 1, "inlet[1].center");
    let s = scene_with(&dir, "dt = 4.656e-6", "dt = 5e-5");
    fails(
        &dem_run().arg(&s).output().unwrap(),
        1,
        "above the stability limit",
    );
    // Overlapping particles given with --init.
    let init = dir.join("overlap.csv");
    std::fs::write(&init, "id,phase,d,x,y,z,vx,vy,vz\n0,1,0.002,0.06,0.1,0.06,0.0,0.0,0.0\n1,1,0.002,0.061,0.1,0.06,0.0,0.0,0.0\n").unwrap();
    fails(
        &dem_run()
            .arg(SCENE)
            .arg("--init")
            .arg(&init)
            .output()
            .unwrap(),
        1,
        "overlap",
    );
}

#[test]
fn the_recording_holds_as_many_points_per_frame_as_the_snapshots() {
    // A small box fed by an inlet: about 20 particles by 0.02 s, few enough that the printer
    // shows every point's class id.
    let dir = scratch("small-rrd");
    let scene = dir.join("box.toml");
    std::fs::write(
        &scene,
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
[[inlet]]
phase = 1
shape = "rectangle"
center = [0.01, 0.05, 0.01]
normal = [0.0, -1.0, 0.0]
size = [0.02, 0.02]
u_axis = [1.0, 0.0, 0.0]
velocity = [0.0, -1.0, 0.0]
solids_fraction = 0.005
[output]
frame_interval = 0.005
[run]
end_time = 0.02
"#,
    )
    .unwrap();
    let (rrd, snaps) = (dir.join("box.rrd"), dir.join("snaps"));
    ok(&dem_run()
        .arg(&scene)
        .arg("--rrd")
        .arg(&rrd)
        .arg("--snapshots")
        .arg(&snaps)
        .output()
        .unwrap());
    let fr = frames(&snaps);
    assert_eq!(fr.len(), 5);
    assert!(fr[4].1 >= 10, "{fr:?}");
    let counts: Vec<usize> = rrd_rows(&rrd)
        .iter()
        .filter(|(e, _)| e == "/world/particles")
        .map(|(_, r)| list_len(&r["Points3D:class_ids"]).expect("short list printed in full"))
        .collect();
    assert_eq!(counts, fr.iter().map(|f| f.1).collect::<Vec<_>>());
}
