//! `seed-lattice` end to end: diameters piped in (as `psd-sample` writes them) in all three
//! quantity modes, a sampled PSD, the MFiX hopper, exit codes and messages.

use std::io::Write as _;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

use polydem_core::ParticleTable;
use polydem_core::csv_schema::write_diameters;
use polydem_core::rng;
use polydem_psd::Psd;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_seed-lattice"))
}

fn run(args: &[&str], stdin: Option<&[u8]>) -> Output {
    let mut c = bin();
    c.args(args).stdout(Stdio::piped()).stderr(Stdio::piped());
    c.stdin(if stdin.is_some() {
        Stdio::piped()
    } else {
        Stdio::null()
    });
    let mut child = c.spawn().unwrap();
    // Feed stdin from another thread while stdout is drained here, so that neither side
    // blocks on a full pipe. The binary may stop reading early (quantity reached): a broken
    // pipe on our side is expected then.
    let feeder = stdin.map(|data| {
        let mut pipe = child.stdin.take().unwrap();
        let data = data.to_vec();
        std::thread::spawn(move || {
            let _ = pipe.write_all(&data);
        })
    });
    let out = child.wait_with_output().unwrap();
    if let Some(f) = feeder {
        f.join().unwrap();
    }
    out
}

/// What `psd-sample normal --mean 2e-3 --stdev 2e-4 --min 1e-3 --max 3e-3 --seed 7
/// --count n` writes: the same sampler on the same named stream.
fn diameters(n: usize) -> (Vec<f64>, Vec<u8>) {
    let psd = Psd::normal(2e-3, 2e-4, Some(1e-3), Some(3e-3)).unwrap();
    let s = psd.sampler();
    let mut r = rng::stream(7, "psd-sample");
    let ds: Vec<f64> = (0..n).map(|_| s.sample(&mut r)).collect();
    let mut csv = Vec::new();
    write_diameters(&mut csv, &ds).unwrap();
    (ds, csv)
}

fn table(o: &Output) -> ParticleTable {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    ParticleTable::read_csv(o.stdout.as_slice(), "stdout").unwrap()
}

fn vol(d: f64) -> f64 {
    std::f64::consts::FRAC_PI_6 * d * d * d
}

const BOX: &str = "0,0,0,0.04,0.06,0.04";

#[test]
fn piped_diameters_in_all_three_quantity_modes() {
    let (ds, csv) = diameters(20000);
    // Count: exactly N, in stream order.
    let t = table(&run(&["--box", BOX, "--count", "777", "-q"], Some(&csv)));
    assert_eq!(t.len(), 777);
    assert_eq!(t.d, ds[..777].to_vec());
    assert_eq!(t.id, (0..777).collect::<Vec<u64>>());
    assert!(t.phase.iter().all(|&p| p == 1));
    // Solids fraction: the smallest prefix reaching φ·V (V = 9.6e-5 m³).
    let t = table(&run(
        &[
            "--box",
            BOX,
            "--solids-fraction",
            "0.05",
            "--d-max",
            "3e-3",
            "-q",
        ],
        Some(&csv),
    ));
    let target = 0.05 * 0.04 * 0.06 * 0.04;
    let n = t.len();
    let acc = |m: usize| ds[..m].iter().map(|&d| vol(d)).sum::<f64>();
    assert!(acc(n) >= target && acc(n - 1) < target, "{n}");
    // Mass.
    let t = table(&run(
        &[
            "--box",
            BOX,
            "--mass",
            "0.02",
            "--density",
            "2500",
            "--phase",
            "2",
            "-q",
        ],
        Some(&csv),
    ));
    let n = t.len();
    assert!(2500.0 * acc(n) >= 0.02 && 2500.0 * acc(n - 1) < 0.02, "{n}");
    assert!(t.phase.iter().all(|&p| p == 2));
}

#[test]
fn sampled_psd_equals_piped_stream_and_is_deterministic() {
    let (_, csv) = diameters(500);
    let piped = run(
        &[
            "--box",
            BOX,
            "--count",
            "500",
            "--d-max",
            "3e-3",
            "--seed",
            "7",
            "--randomness",
            "1",
            "-q",
        ],
        Some(&csv),
    );
    let args = [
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
        "--box",
        BOX,
        "--count",
        "500",
        "--seed",
        "7",
        "--randomness",
        "1",
        "-q",
    ];
    let sampled = run(&args, None);
    assert!(
        sampled.status.success(),
        "{}",
        String::from_utf8_lossy(&sampled.stderr)
    );
    assert_eq!(piped.stdout, sampled.stdout);
    assert_eq!(run(&args, None).stdout, sampled.stdout);
    let text = String::from_utf8(sampled.stdout).unwrap();
    assert!(text.starts_with("id,phase,d,x,y,z,vx,vy,vz\n"));
    assert!(text.lines().nth(1).unwrap().ends_with(",0.0,0.0,0.0"));
}

#[test]
fn short_stream_says_how_many_more() {
    let (_, csv) = diameters(100);
    let o = run(&["--box", BOX, "--count", "130"], Some(&csv));
    assert_eq!(o.status.code(), Some(1));
    assert!(o.stdout.is_empty());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.starts_with("seed-lattice: error:") && err.contains("30 more"),
        "{err}"
    );
    let o = run(&["--box", BOX, "--solids-fraction", "0.3"], Some(&csv));
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("more particle volume"), "{err}");
}

#[test]
fn usage_and_runtime_errors_have_their_exit_codes() {
    let (_, csv) = diameters(10);
    for args in [
        vec!["--box", BOX, "--count", "5", "--solids-fraction", "0.1"],
        vec!["--box", BOX, "--count", "5", "--lattice", "fcc"],
        vec!["--box", BOX, "--count", "5", "--randomness", "1.5"],
        vec!["--box", BOX, "--count", "5", "--spacing", "-0.1"],
        vec!["--count", "5"],
    ] {
        let o = run(&args, Some(&csv));
        assert_eq!(
            o.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(o.stdout.is_empty());
    }
    let o = run(
        &["--box", "0,0,0,0.005,0.005,0.005", "--count", "10"],
        Some(&csv),
    );
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("region holds at most"), "{err}");
}

#[test]
fn mfix_hopper_bed_with_recording() {
    let stl = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/mfix/hopper.stl");
    let rrd = std::env::temp_dir().join(format!("seed-lattice-test-{}.rrd", std::process::id()));
    let (stl_s, rrd_s) = (stl.display().to_string(), rrd.display().to_string());
    let args = [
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
        "--stl",
        &stl_s,
        "--solids-fraction",
        "0.01",
        "--wall-clearance",
        "4.2e-3",
        "--seed",
        "7",
        "--rrd",
        &rrd_s,
    ];
    let o = run(&args, None);
    let t = table(&o);
    // ⌊0.01 · 1.713190e-3 / 4.3145e-9⌋ (see polydem-seed's tutorial test).
    assert_eq!(t.len(), 3970);
    assert!(t.y.iter().all(|&y| y < 0.035));
    assert!(std::fs::metadata(&rrd).unwrap().len() > 1000);
    let _ = std::fs::remove_file(&rrd);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("particles        3970"), "{err}");
}
