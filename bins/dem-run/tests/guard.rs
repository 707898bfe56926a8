//! The stability guard's limits, set by scene keys and flags and named when it trips:
//!
//! - A 2 mm sphere meeting a floor at 1 m/s on a soft spring (kn = 16 N/m, no damping, no
//!   gravity) overlaps it by v·√(m/kn) = 0.4045 of its diameter at the deepest (the undamped
//!   linear spring's amplitude). At the default limit 0.2 the run stops with an error that
//!   names `[run] max_overlap` and `--max-overlap`; with the limit raised it runs to the end
//!   and the summary reports that largest overlap.
//! - The key and the flag give the same bytes; out-of-range values name their key.
//! - A run the guard stopped continues from its last checkpoint with the limit raised, to
//!   the bytes of a run that had the raised limit from the start (the limits are not part of
//!   the checkpoint's scene hash).

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::{dem_run, ok, scratch};

/// The sphere's mass, kg: 2500 kg/m³ × π/6 × (2 mm)³.
const MASS: f64 = 2500.0 * std::f64::consts::PI / 6.0 * 8e-9;

fn scene(dir: &Path, extra_run: &str) -> PathBuf {
    let text = format!(
        r#"
gravity = [0.0, 0.0, 0.0]
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.02, 0.02, 0.02]
[[geometry.plane]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
[[phase]]
id = 1
density = 2500.0
psd = "mono:d=0.002"
[contact]
normal = "hooke"
tangential = "none"
[contact.particles]
kn = 16.0
restitution = 1.0
[output]
frame_interval = 0.001
[run]
end_time = 0.01
{extra_run}
"#
    );
    let p = dir.join(format!("scene{}.toml", extra_run.len()));
    std::fs::write(&p, text).unwrap();
    p
}

/// One sphere 3 mm above the floor, moving onto it at 1 m/s (it meets the floor at 3 ms).
fn init(dir: &Path) -> PathBuf {
    let p = dir.join("init.csv");
    std::fs::write(
        &p,
        "id,phase,d,x,y,z,vx,vy,vz\n0,1,0.002,0.01,0.01,0.004,0.0,0.0,-1.0\n",
    )
    .unwrap();
    p
}

fn run(scene: &Path, init: &Path, args: &[&str]) -> Output {
    dem_run()
        .arg(scene)
        .arg("--init")
        .arg(init)
        .args(args)
        .output()
        .unwrap()
}

fn failed(o: &Output, needles: &[&str]) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "{err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
    err
}

/// The summary's largest wall overlap.
fn wall_peak(err: &str) -> f64 {
    let line = err
        .lines()
        .find(|l| l.contains("largest overlap at the guard's checks"))
        .unwrap_or_else(|| panic!("no peak line in: {err}"));
    let after = line.split("walls ").nth(1).unwrap();
    after.split(' ').next().unwrap().parse().unwrap()
}

#[test]
fn the_guard_names_its_key_and_flag_and_a_raised_limit_runs_on_reporting_the_peak() {
    let dir = scratch("guard");
    let init = init(&dir);
    let closed = 1.0 * (MASS / 16.0).sqrt() / 0.002;
    assert!((closed - 0.4045).abs() < 1e-4, "{closed}");
    // The default limit: stopped, with the way on named.
    let plain = scene(&dir, "");
    failed(
        &run(&plain, &init, &["-q"]),
        &[
            "stability guard tripped",
            "exceeds the limit 0.2 (particle–wall)",
            "[run] max_overlap",
            "--max-overlap",
        ],
    );
    // Raised by the flag, checked every step: the summary's peak is the closed form's. Each
    // step's overlap is sampled (ω dt = 0.044: the sampled maximum is within 1 − cos(ω dt/2)
    // = 2.5e-4 of the continuous one) and symplectic Euler keeps a shadow energy whose
    // amplitude differs from the exact one by O((ω dt)²) ≈ 2e-3, so 1 %.
    let a = dir.join("a.csv");
    let err = ok(&run(
        &plain,
        &init,
        &[
            "--max-overlap",
            "0.5",
            "--guard-interval",
            "1",
            "-o",
            a.to_str().unwrap(),
        ],
    ));
    let peak = wall_peak(&err);
    assert!((peak / closed - 1.0).abs() < 0.01, "{peak} vs {closed}");
    assert!(
        err.contains("particles 0.0000 of the smaller diameter") && err.contains("limit 0.5"),
        "{err}"
    );
    // The keys give the flags' bytes.
    let keyed = scene(&dir, "max_overlap = 0.5\nguard_interval = 1");
    let b = dir.join("b.csv");
    ok(&run(&keyed, &init, &["-q", "-o", b.to_str().unwrap()]));
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    // The energy limit: symplectic Euler's rebound off the undamped spring gains 1.9 % of
    // the energy scale (the contact starts and ends between steps, ω dt = 0.044), inside the
    // default 10 %; a 1 % limit stops the run, naming its key and flag.
    failed(
        &run(
            &plain,
            &init,
            &["-q", "--max-overlap", "0.5", "--energy-tolerance", "0.01"],
        ),
        &[
            "mechanical energy grew",
            "[run] energy_tolerance",
            "--energy-tolerance",
        ],
    );
    // Out of range: the key named, exit 1.
    for (flag, v, key) in [
        ("--max-overlap", "0", "run.max_overlap"),
        ("--max-overlap", "inf", "run.max_overlap"),
        ("--energy-tolerance", "-1", "run.energy_tolerance"),
        ("--guard-interval", "0", "run.guard_interval"),
    ] {
        failed(&run(&plain, &init, &["-q", flag, v]), &[key]);
    }
    let bad = scene(&dir, "max_overlap = -0.5");
    failed(
        &run(&bad, &init, &["-q"]),
        &["run.max_overlap", "must be > 0"],
    );
}

#[test]
fn a_run_the_guard_stopped_continues_from_its_checkpoint_with_a_raised_limit() {
    let dir = scratch("guard-restart");
    let init = init(&dir);
    let plain = scene(&dir, "");
    let ck = dir.join("run.ck");
    let ck_s = ck.to_str().unwrap();
    // Checkpoints every 0.5 ms: the guard sees the overlap past 0.2 d at 3.6 ms, after six.
    failed(
        &run(
            &plain,
            &init,
            &[
                "-q",
                "--checkpoint",
                ck_s,
                "--checkpoint-interval",
                "0.0005",
            ],
        ),
        &["stability guard tripped", "--max-overlap"],
    );
    assert!(ck.exists());
    let resumed = dir.join("resumed.csv");
    ok(&run(
        &plain,
        &init,
        &[
            "-q",
            "--checkpoint",
            ck_s,
            "--checkpoint-interval",
            "0.0005",
            "--restart",
            ck_s,
            "--max-overlap",
            "0.5",
            "-o",
            resumed.to_str().unwrap(),
        ],
    ));
    let straight = dir.join("straight.csv");
    ok(&run(
        &plain,
        &init,
        &[
            "-q",
            "--max-overlap",
            "0.5",
            "-o",
            straight.to_str().unwrap(),
        ],
    ));
    assert_eq!(
        std::fs::read(&resumed).unwrap(),
        std::fs::read(&straight).unwrap()
    );
}
