//! dem-run on MPI ranks (built with `--features mpi`; `scripts/test.sh` builds it so when the
//! system's MPI is there, and installs it when it is not). `cargo test` cannot start ranks:
//! these tests run `mpirun` (OpenMPI: as root it needs `OMPI_ALLOW_RUN_AS_ROOT=1` and its
//! confirmation; more ranks than cores need `--oversubscribe`).
//!
//! - The periodic box (10⁴ polydisperse spheres settling, periodic in x and y: particles
//!   cross the periodic faces and, settling, the rank cuts along z) and the MFiX tutorial to
//!   0.1 s (a mass inlet, STL walls, two phases): serial, `-np 1`, `-np 2`, `-np 4` and 2
//!   ranks × 2 threads give byte-identical `-o`, `--hist`, snapshots and ParaView files.
//! - The rotating drum (the whole mesh turning) to 0.1 s, and the rigid paddle (a rigid
//!   particle group) to 0.15 s: the same, and the same drive load.
//! - A bad scene under `-np 2` ends every rank with exit 1 and the named error, in seconds.
//! - A decomposition whose sub-domains would be narrower than the ghost width is refused by
//!   name, with the rank count that fits.
#![cfg(feature = "mpi")]

use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

mod common;
use common::{dem_run, ok, repo, rerun, scratch};

/// `mpirun -np n dem-run args…`, from the repository root.
fn mpirun(n: usize, args: &[String]) -> Output {
    Command::new("mpirun")
        .current_dir(repo())
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .args(["--oversubscribe", "-np", &n.to_string()])
        .arg(env!("CARGO_BIN_EXE_dem-run"))
        .args(args)
        .output()
        .expect("mpirun (OpenMPI's openmpi-bin) on PATH")
}

fn outputs(dir: &Path, tag: &str) -> Vec<String> {
    let p = |s: String| dir.join(s).display().to_string();
    vec![
        "-o".into(),
        p(format!("{tag}.csv")),
        "--hist".into(),
        p(format!("{tag}_hist.csv")),
        "--snapshots".into(),
        p(format!("{tag}_snaps")),
        "--vtk".into(),
        p(format!("{tag}_vtk")),
        "--monitors".into(),
        p(format!("{tag}_monitors")),
    ]
}

/// `-o`, `--hist`, every snapshot and every ParaView file of runs `a` and `b` are the same
/// bytes.
fn same_files(dir: &Path, a: &str, b: &str) {
    let mut files: Vec<String> = vec![".csv".into(), "_hist.csv".into()];
    for folder in ["_snaps", "_vtk"] {
        let mut names: Vec<String> = std::fs::read_dir(dir.join(format!("{a}{folder}")))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert!(names.len() > 2, "{a}{folder}: {names:?}");
        files.extend(names.into_iter().map(|n| format!("{folder}/{n}")));
    }
    for suffix in files {
        let (pa, pb) = (
            dir.join(format!("{a}{suffix}")),
            dir.join(format!("{b}{suffix}")),
        );
        let (x, y) = (std::fs::read(&pa).unwrap(), std::fs::read(&pb).unwrap());
        assert!(x.len() > 100, "{} is too short", pa.display());
        assert!(x == y, "{} and {} differ", pa.display(), pb.display());
    }
}

/// The number after `key` in the summary line that holds it.
fn number_after(err: &str, key: &str) -> u64 {
    let at = err
        .find(key)
        .unwrap_or_else(|| panic!("no '{key}' in\n{err}"));
    err[..at]
        .rsplit(|c: char| !c.is_ascii_digit())
        .find(|s| !s.is_empty())
        .unwrap_or_else(|| panic!("no number before '{key}' in\n{err}"))
        .parse()
        .unwrap()
}

/// Serial, then 1, 2 and 4 ranks: the same bytes.
fn same_bytes_on_every_rank_count(scene: &str, end: &str, dir: &Path) -> Vec<String> {
    let mut args = vec![scene.to_string(), "--end-time".into(), end.into()];
    args.extend(outputs(dir, "serial"));
    ok(&dem_run().args(&args).output().unwrap());
    let mut logs = Vec::new();
    // Ranks × threads too: 2 ranks of 2 threads.
    for (n, threads) in [(1, None), (2, None), (4, None), (2, Some("2"))] {
        let tag = format!("np{n}_t{}", threads.unwrap_or("1"));
        let mut a = vec![scene.to_string(), "--end-time".into(), end.into()];
        if let Some(t) = threads {
            a.extend(["--threads".into(), t.into()]);
        }
        a.extend(outputs(dir, &tag));
        let err = ok(&mpirun(n, &a));
        same_files(dir, "serial", &tag);
        // Migration went to the neighbours alone.
        assert!(
            n == 1 || err.contains("(0 rebuilds exchanged with every rank"),
            "{tag}: {err}"
        );
        logs.push(err);
    }
    logs
}

#[test]
fn the_periodic_box_gives_the_same_bytes_serial_and_on_1_2_4_ranks() {
    let dir = scratch("mpi_periodic");
    let logs = same_bytes_on_every_rank_count("data/scenes/periodic_box.toml", "0.02", &dir);
    for (err, n) in logs.iter().zip([1, 2, 4, 2]).skip(1) {
        // Particles crossed both the periodic faces and the rank cuts.
        let wraps = number_after(err, " crossings shifted back");
        let moves = number_after(err, " moves between ranks");
        assert!(
            wraps > 50 && moves > 50,
            "np {n}: {wraps} wraps, {moves} moves\n{err}"
        );
        assert!(err.contains(&format!("{n} MPI ranks")), "{err}");
    }
}

#[test]
fn the_recording_holds_the_same_data_serial_and_on_2_ranks() {
    // Read back by Rerun's own tools: the recordings of a serial run and of 2 ranks hold the
    // same chunks (`rerun rrd compare`, which ignores the log_time timeline), once the
    // wall-clock scalar (seconds per step, different in every run) is dropped. One thread
    // serially: the scene text the recording carries names the thread count, and each rank
    // runs one.
    let dir = scratch("mpi_rrd");
    let p = |s: &str| dir.join(s).display().to_string();
    let scene = "data/scenes/periodic_box.toml";
    ok(&dem_run()
        .args([
            scene,
            "--end-time",
            "0.01",
            "--threads",
            "1",
            "--rrd",
            &p("serial.rrd"),
        ])
        .output()
        .unwrap());
    ok(&mpirun(
        2,
        &[
            scene.into(),
            "--end-time".into(),
            "0.01".into(),
            "--rrd".into(),
            p("np2.rrd"),
        ],
    ));
    for tag in ["serial", "np2"] {
        let o = rerun(&[
            "rrd",
            "filter",
            "--drop-entity",
            "/stats/wall_seconds_per_step",
            &p(&format!("{tag}.rrd")),
            "-o",
            &p(&format!("{tag}_data.rrd")),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let o = rerun(&[
        "rrd",
        "compare",
        "--unordered",
        &p("serial_data.rrd"),
        &p("np2_data.rrd"),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success(),
        "the recordings differ:\n{}",
        &err[..err.len().min(4000)]
    );
    // And the comparison can fail: the unfiltered recordings differ in the wall-clock scalar.
    let o = rerun(&[
        "rrd",
        "compare",
        "--unordered",
        &p("serial.rrd"),
        &p("np2.rrd"),
    ]);
    assert!(
        !o.status.success(),
        "the wall-clock scalars cannot be equal"
    );
}

#[test]
fn the_rigid_paddle_gives_the_same_bytes_serial_and_on_1_2_4_ranks() {
    // Every rank holds the whole paddle (a rigid group: its pose a function of time) and sums
    // its load exactly over all of them; rank 0 adds its particles to the gathered frames.
    let dir = scratch("mpi_paddle");
    let logs = same_bytes_on_every_rank_count("data/scenes/rigid_paddle.toml", "0.15", &dir);
    let load = |e: &str| {
        e.lines()
            .find(|l| l.contains("moving wall rigid group rigid_2"))
            .unwrap_or_else(|| panic!("no load line in\n{e}"))
            .to_owned()
    };
    for e in &logs[1..] {
        assert_eq!(load(e), load(&logs[0]));
    }
}

#[test]
fn the_turning_drum_gives_the_same_bytes_serial_and_on_1_2_4_ranks() {
    // Every rank moves the same drum (its pose a function of time) and sums its load exactly
    // over all of them: the particles, histograms and ParaView files (the drum per frame
    // included) are the serial run's bytes.
    let dir = scratch("mpi_drum");
    let logs = same_bytes_on_every_rank_count("data/scenes/rotating_drum.toml", "0.1", &dir);
    // The drum's summary line (its load over every rank) is the serial run's too.
    let load = |e: &str| {
        e.lines()
            .find(|l| l.contains("moving wall mesh 1"))
            .unwrap_or_else(|| panic!("no load line in\n{e}"))
            .to_owned()
    };
    for e in &logs[1..] {
        assert_eq!(load(e), load(&logs[0]));
    }
}

#[test]
fn the_tutorial_gives_the_same_bytes_serial_and_on_1_2_4_ranks() {
    let dir = scratch("mpi_tutorial");
    let logs = same_bytes_on_every_rank_count("data/scenes/hopper_mass_inflow.toml", "0.1", &dir);
    // The inlet's particles arrive on the ranks that own where they are placed; the bed
    // particles cross the cuts as it drains.
    let moves = number_after(&logs[2], " moves between ranks");
    assert!(moves > 10, "{}", logs[2]);
}

#[test]
fn a_bad_scene_ends_every_rank_with_exit_1_and_the_named_error() {
    let dir = scratch("mpi_bad");
    let bad = dir.join("bad.toml");
    let text = std::fs::read_to_string(repo().join("data/scenes/periodic_box.toml"))
        .unwrap()
        .replace("density = 2500.0", "density = -2500.0");
    std::fs::write(&bad, text).unwrap();
    let t = Instant::now();
    let o = mpirun(2, &[bad.display().to_string()]);
    assert!(
        t.elapsed() < Duration::from_secs(60),
        "took {:?}",
        t.elapsed()
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("density"), "{err}");
}

#[test]
fn sub_domains_narrower_than_the_ghost_width_are_refused_with_the_count_that_fits() {
    // A box 12 mm long and 4 mm across: four ranks cut it along x into 3 mm slabs, under
    // the ghost width of 3 mm spheres + 0.4 mm skin; three would fit.
    let dir = scratch("mpi_narrow");
    let narrow = dir.join("narrow.toml");
    let text = std::fs::read_to_string(repo().join("data/scenes/periodic_box.toml"))
        .unwrap()
        .replace("hi = [0.06, 0.06, 0.12]", "hi = [0.012, 0.004, 0.004]")
        .replace("periodic = [\"x\", \"y\"]", "")
        .replace("count = 10000", "count = 3");
    std::fs::write(&narrow, text).unwrap();
    let o = mpirun(
        4,
        &[
            narrow.display().to_string(),
            "--end-time".into(),
            "0.001".into(),
        ],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("narrower than the ghost width"), "{err}");
    assert!(err.contains("ranks fit along"), "{err}");
}

#[test]
fn a_guard_trip_stops_every_rank_at_the_serial_step_with_rank_0s_outputs_complete() {
    // A time step forced above the stability limit: the guard trips at the same step on
    // every rank count (its overlap and energy are exact reductions). Rank 0 has flushed
    // the frames before that when every rank ends: its histograms equal the serial run's.
    let dir = scratch("mpi_trip");
    let trip = dir.join("trip.toml");
    let text = std::fs::read_to_string(repo().join("data/scenes/periodic_box.toml"))
        .unwrap()
        .replace("skin = 0.0004", "skin = 0.0004\ndt = 7e-5\nforce_dt = true")
        .replace("frame_interval = 0.01", "frame_interval = 0.002");
    std::fs::write(&trip, text).unwrap();
    let hist = |tag: &str| dir.join(format!("{tag}.csv")).display().to_string();
    let scene = trip.display().to_string();
    let serial = dem_run()
        .args([&scene, "--end-time", "0.1", "--hist", &hist("serial")])
        .output()
        .unwrap();
    let err_serial = String::from_utf8_lossy(&serial.stderr);
    assert_eq!(serial.status.code(), Some(1), "{err_serial}");
    let at = |e: &str| {
        let k = e
            .find("stability guard tripped at step")
            .unwrap_or_else(|| panic!("{e}"));
        e[k..].split_whitespace().nth(5).unwrap().to_owned()
    };
    let step = at(&err_serial);
    let t = Instant::now();
    let o = mpirun(
        2,
        &[
            scene,
            "--end-time".into(),
            "0.1".into(),
            "--hist".into(),
            hist("np2"),
        ],
    );
    assert!(
        t.elapsed() < Duration::from_secs(60),
        "took {:?}",
        t.elapsed()
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(at(&err), step, "{err}");
    let (a, b) = (
        std::fs::read(hist("serial")).unwrap(),
        std::fs::read(hist("np2")).unwrap(),
    );
    assert!(a.len() > 1000 && a == b, "{} vs {} bytes", a.len(), b.len());
}

#[test]
fn a_checkpoint_of_2_ranks_continues_on_1_3_ranks_and_serially_with_the_same_bytes() {
    // The periodic box (springs across faces and cuts, wraps that depend on the rebuild
    // steps): checkpointed at 0.01 s on 2 ranks, continued to 0.02 s on 1 and 3 ranks and
    // by a plain serial run, against a serial run straight to 0.02 s.
    let dir = scratch("mpi_restart");
    let scene = "data/scenes/periodic_box.toml".to_string();
    let p = |s: &str| dir.join(s).display().to_string();
    ok(&dem_run()
        .args([&scene, "--end-time", "0.02", "-o", &p("straight.csv")])
        .args(["--hist", &p("straight_hist.csv")])
        .output()
        .unwrap());
    let first: Vec<String> = [
        &scene,
        "--end-time",
        "0.01",
        "--checkpoint",
        &p("ck.bin"),
        "--checkpoint-interval",
        "0.01",
        "--hist",
        &p("first_hist.csv"),
    ]
    .map(String::from)
    .to_vec();
    let err = ok(&mpirun(2, &first));
    assert!(err.contains("1 checkpoints written"), "{err}");
    for n in [0, 1, 3] {
        let tag = format!("cont{n}");
        std::fs::copy(p("first_hist.csv"), p(&format!("{tag}_hist.csv"))).unwrap();
        let args: Vec<String> = [
            scene.as_str(),
            "--end-time",
            "0.02",
            "--restart",
            &p("ck.bin"),
            "-o",
            &p(&format!("{tag}.csv")),
            "--hist",
            &p(&format!("{tag}_hist.csv")),
        ]
        .map(String::from)
        .to_vec();
        let err = if n == 0 {
            ok(&dem_run().args(&args).output().unwrap())
        } else {
            ok(&mpirun(n, &args))
        };
        assert!(err.contains("restarted from checkpoint"), "{err}");
        assert!(err.contains("(10000 particles)"), "{err}");
        for suffix in [".csv", "_hist.csv"] {
            let a = std::fs::read(p(&format!("straight{suffix}"))).unwrap();
            let b = std::fs::read(p(&format!("{tag}{suffix}"))).unwrap();
            assert!(a.len() > 1000 && a == b, "{tag}{suffix} differs");
        }
    }
    // A serial run's checkpoint (its lists in its own order) continues on one rank only.
    let serial_ck = [
        &scene,
        "--end-time",
        "0.005",
        "--checkpoint",
        &p("serial.bin"),
        "--checkpoint-interval",
        "0.005",
    ];
    ok(&dem_run().args(serial_ck).output().unwrap());
    let o = mpirun(
        2,
        &[
            scene.clone(),
            "--end-time".into(),
            "0.01".into(),
            "--restart".into(),
            p("serial.bin"),
        ],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("continues on one rank only"), "{err}");
}
