//! `psd-sample` as users run it: outputs, determinism, pipes, exit codes.

use std::io::{BufRead as _, BufReader, Read as _};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_psd-sample"))
}

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("psd-sample-cli");
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

const NORMAL: [&str; 9] = [
    "normal", "--mean", "2e-3", "--stdev", "2e-4", "--min", "1e-3", "--max", "3e-3",
];

fn run(args: &[&str]) -> std::process::Output {
    bin().args(args).output().unwrap()
}

fn diameters(stdout: &[u8]) -> Vec<f64> {
    let text = std::str::from_utf8(stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("d"));
    lines.map(|l| l.parse().unwrap()).collect()
}

#[test]
fn same_seed_gives_byte_identical_stdout() {
    let a = run(&[&NORMAL[..], &["--count", "5000", "--seed", "7"]].concat());
    let b = run(&[&NORMAL[..], &["--count", "5000", "--seed", "7"]].concat());
    let c = run(&[&NORMAL[..], &["--count", "5000", "--seed", "8"]].concat());
    assert!(a.status.success());
    assert_eq!(a.stdout, b.stdout);
    assert_ne!(a.stdout, c.stdout);
    let d = diameters(&a.stdout);
    assert_eq!(d.len(), 5000);
    assert!(d.iter().all(|&x| (1e-3..=3e-3).contains(&x)));
    // Every value reads back as written: shortest round-trip form, float syntax.
    let text = String::from_utf8(a.stdout).unwrap();
    assert!(
        text.lines()
            .skip(1)
            .all(|l| l.contains('.') || l.contains('e'))
    );
}

#[test]
fn a_closed_pipe_ends_the_stream_quietly() {
    let mut child = bin()
        .args([&NORMAL[..], &["--count", "0"]].concat())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    {
        let out = child.stdout.take().unwrap();
        let mut r = BufReader::new(out);
        let mut line = String::new();
        for _ in 0..1000 {
            line.clear();
            r.read_line(&mut line).unwrap();
        }
        // Dropping the reader closes the pipe.
    }
    let status = child.wait().unwrap();
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    assert!(status.success(), "exit {status:?}, stderr {err}");
    assert!(!err.contains("error"), "{err}");
}

#[test]
fn usage_errors_exit_2_and_data_errors_exit_1() {
    let o = run(&["normal", "--mean", "2e-3", "--count", "10"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--stdev is required"));
    assert_eq!(run(&["normal", "--bogus"]).status.code(), Some(2));
    assert_eq!(run(&["weibull"]).status.code(), Some(2));
    assert_eq!(
        run(&[&NORMAL[..], &[]].concat()).status.code(),
        Some(2),
        "no quantity given"
    );
    // Invalid distribution (min ≥ max) and a broken custom file: runtime data errors.
    let o = run(&[
        "normal", "--mean", "2e-3", "--stdev", "2e-4", "--min", "3e-3", "--max", "1e-3", "--count",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("must be below the maximum"));
    let bad = repo().join("data/psd/invalid/decreasing_cdf.txt");
    let o = run(&["custom", "--file", bad.to_str().unwrap(), "--count", "1"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("decreasing_cdf.txt:6: a CDF cannot decrease"),
        "{err}"
    );
    // Default lower bound ≤ 0: MFiX Error 1500 equivalent.
    let o = run(&[
        "normal", "--mean", "1e-3", "--stdev", "5e-4", "--count", "1",
    ]);
    assert_eq!(o.status.code(), Some(1));
}

#[test]
fn volume_and_mass_quotas_stop_at_the_crossing_particle() {
    let o = run(&[&NORMAL[..], &["--volume", "1e-6", "--seed", "3"]].concat());
    assert!(o.status.success());
    let d = diameters(&o.stdout);
    let v: Vec<f64> = d
        .iter()
        .map(|x| std::f64::consts::PI / 6.0 * x * x * x)
        .collect();
    let total: f64 = v.iter().sum();
    assert!(total >= 1e-6 && total - v[v.len() - 1] < 1e-6);
    // Mass 2.5e-3 kg at 2500 kg/m³ is the same volume: same output.
    let m = run(&[
        &NORMAL[..],
        &["--mass", "2.5e-3", "--density", "2500", "--seed", "3"],
    ]
    .concat());
    assert_eq!(m.stdout, o.stdout);
}

#[test]
fn histogram_and_recording_are_written() {
    let h = tmp("h.csv");
    let r = tmp("h.rrd");
    let o = run(&[
        &NORMAL[..],
        &[
            "--count",
            "20000",
            "--hist",
            h.to_str().unwrap(),
            "--bins",
            "30",
            "--rrd",
            r.to_str().unwrap(),
        ],
    ]
    .concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&h).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(
        rows[0],
        "time_s,phase,bin_lo_m,bin_hi_m,count,expected,sum_d_m,sum_d2_m2"
    );
    assert_eq!(rows.len(), 31);
    let total: u64 = rows[1..]
        .iter()
        .map(|l| l.split(',').nth(4).unwrap().parse::<u64>().unwrap())
        .sum();
    assert_eq!(total, 20_000);
    let expected: f64 = rows[1..]
        .iter()
        .map(|l| l.split(',').nth(5).unwrap().parse::<f64>().unwrap())
        .sum();
    assert!((expected - 20_000.0).abs() < 1e-6);
    assert!(std::fs::metadata(&r).unwrap().len() > 1000);
    // The independent reader (rerun-sdk 0.36.3's CLI; scripts/test.sh installs it).
    let v = Command::new("rerun")
        .env("RERUN_ANALYTICS", "off")
        .args(["rrd", "verify", r.to_str().unwrap()])
        .output();
    let v =
        v.expect("the `rerun` CLI is needed: pip install rerun-sdk==0.36.3 (scripts/test.sh does)");
    assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stderr));
    let p = Command::new("rerun")
        .env("RERUN_ANALYTICS", "off")
        .args(["rrd", "print", r.to_str().unwrap()])
        .output()
        .unwrap();
    let listing =
        String::from_utf8_lossy(&p.stdout).to_string() + &String::from_utf8_lossy(&p.stderr);
    for entity in [
        "psd/phase_1/histogram",
        "psd/phase_1/expected",
        "psd/phase_1/pdf",
        "psd/phase_1/summary",
    ] {
        assert!(
            listing.contains(entity),
            "{entity} not in the recording:\n{listing}"
        );
    }
}

#[test]
fn stats_print_exact_properties_and_mfix_keywords() {
    let o = run(&[
        "stats",
        "lognormal",
        "--mean",
        "4.1e-3",
        "--stdev",
        "1e-3",
        "--min",
        "2e-3",
        "--max",
        "8e-3",
        "--bc",
        "--id",
        "2",
        "--phase",
        "2",
    ]);
    assert!(o.status.success());
    let s = String::from_utf8(o.stdout).unwrap();
    let get = |k: &str| -> f64 {
        s.lines()
            .find_map(|l| l.strip_prefix(&format!("{k} = ")))
            .unwrap()
            .parse()
            .unwrap()
    };
    assert!((get("mean_volume_m3") - 4.244976e-8).abs() < 1e-13);
    assert!(s.contains("BC_PSD_TYPE(2,2) = 'LOG_NORMAL'"));
    assert!(s.contains("BC_PSD_MAX_DP(2,2) = 0.008"));
}

#[test]
fn convert_writes_the_conventional_name_and_reads_back() {
    let dir = tmp("convert");
    std::fs::create_dir_all(&dir).unwrap();
    let args = [
        "convert",
        "normal",
        "--mean",
        "2e-3",
        "--stdev",
        "2e-4",
        "--min",
        "1e-3",
        "--max",
        "3e-3",
        "--ic",
        "2",
        "--phase",
        "1",
        "--dir",
        dir.to_str().unwrap(),
    ];
    let o = run(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let f = dir.join("IC_PSD_0002_0001.txt");
    let text = std::fs::read_to_string(&f).unwrap();
    let n: usize = text.split(',').next().unwrap().parse().unwrap();
    assert!(
        (90..=100).contains(&n) && text.starts_with(&format!("{n}, 1\nCDF\n")),
        "{n}"
    );
    // Sample it back through the custom path: mean within 0.1 % of 2 mm.
    let s = run(&["custom", "--file", f.to_str().unwrap(), "--count", "50000"]);
    let d = diameters(&s.stdout);
    let mean = d.iter().sum::<f64>() / d.len() as f64;
    assert!((mean - 2e-3).abs() < 2e-6, "{mean}");
}

#[test]
fn fit_recovers_the_sampled_distribution() {
    let data = tmp("fit.csv");
    let o = run(&[
        "lognormal",
        "--mean",
        "4.1e-3",
        "--stdev",
        "1e-3",
        "--min",
        "2e-3",
        "--max",
        "8e-3",
        "--count",
        "20000",
        "-o",
        data.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let table = tmp("fit_table.txt");
    let o = run(&[
        "fit",
        "-i",
        data.to_str().unwrap(),
        "--min",
        "2e-3",
        "--max",
        "8e-3",
        "--out-table",
        table.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = String::from_utf8(o.stdout).unwrap();
    assert!(s.contains("best = lognormal:"), "{s}");
    assert!(
        std::fs::read_to_string(&table)
            .unwrap()
            .contains(", 1\nCDF\n")
    );
    // A file without a `d` column: data error naming the file.
    let bad = tmp("nod.csv");
    std::fs::write(&bad, "x\n1.0\n").unwrap();
    let o = run(&["fit", "-i", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no `d` column"));
}

#[test]
fn the_demo_writes_its_outputs() {
    let dir = tmp("demo");
    let o = run(&[
        "demo",
        "--out-dir",
        dir.to_str().unwrap(),
        "--count",
        "2000",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["phase1_d.csv", "phase2_d.csv", "hist.csv", "psd.rrd"] {
        assert!(dir.join(f).exists(), "{f}");
    }
}

#[test]
fn the_mfix_tutorial_bimodal_file_samples_within_its_rows() {
    let f = repo().join("../shared/mfix/bimodal_psd.txt");
    let o = run(&["custom", "--file", f.to_str().unwrap(), "--count", "10000"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let d = diameters(&o.stdout);
    assert!(d.iter().all(|&x| (0.29156e-3..=3.3356e-3).contains(&x)));
}
