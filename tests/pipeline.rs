//! The binaries chained as users chain them.

use std::io::Write as _;
use std::process::Stdio;

use polydem_tests::{bin, scratch};

const NORMAL: &str = "normal:mean=0.002,stdev=0.0002,min=0.001,max=0.003";
const LOGNORMAL: &str = "lognormal:mean=0.0041,stdev=0.001,min=0.002,max=0.008";

#[test]
fn psd_sample_histogram_passes_the_polars_checker() {
    let dir = scratch("psd-check");
    let h = dir.join("hist.csv");
    let o = bin("psd-sample")
        .args([
            "lognormal",
            "--mean",
            "4.1e-3",
            "--stdev",
            "1e-3",
            "--min",
            "2e-3",
            "--max",
            "8e-3",
        ])
        .args([
            "--count", "100000", "--seed", "11", "--phase", "2", "--hist",
        ])
        .arg(&h)
        .stdout(Stdio::null())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let c = bin("polydem-check")
        .arg(&h)
        .args(["--psd", &format!("2={LOGNORMAL}"), "--count", "2=100000"])
        .output()
        .unwrap();
    let report = String::from_utf8_lossy(&c.stdout);
    assert!(
        c.status.success(),
        "{report}{}",
        String::from_utf8_lossy(&c.stderr)
    );
    assert!(
        report.contains("chi-square") && report.contains("PASS"),
        "{report}"
    );
}

#[test]
fn the_checker_fails_a_histogram_checked_against_the_wrong_distribution() {
    let dir = scratch("psd-check-wrong");
    let h = dir.join("hist.csv");
    let o = bin("psd-sample")
        .args([
            "normal", "--mean", "2.02e-3", "--stdev", "2e-4", "--min", "1e-3", "--max", "3e-3",
        ])
        .args(["--count", "100000", "--hist"])
        .arg(&h)
        .stdout(Stdio::null())
        .output()
        .unwrap();
    assert!(o.status.success());
    let c = bin("polydem-check")
        .arg(&h)
        .args(["--psd", &format!("1={NORMAL}")])
        .output()
        .unwrap();
    assert_eq!(
        c.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&c.stdout)
    );
    assert!(String::from_utf8_lossy(&c.stdout).contains("[FAIL]"));
}

#[test]
fn psd_sample_pipes_into_fit() {
    // psd-sample … | psd-sample fit -i -
    let mut sample = bin("psd-sample")
        .args([
            "normal", "--mean", "2e-3", "--stdev", "2e-4", "--min", "1e-3", "--max", "3e-3",
            "--count", "20000",
        ])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let fit = bin("psd-sample")
        .args([
            "fit", "-i", "-", "--min", "1e-3", "--max", "3e-3", "--family", "normal",
        ])
        .stdin(sample.stdout.take().unwrap())
        .output()
        .unwrap();
    assert!(sample.wait().unwrap().success());
    assert!(
        fit.status.success(),
        "{}",
        String::from_utf8_lossy(&fit.stderr)
    );
    let s = String::from_utf8(fit.stdout).unwrap();
    let mean: f64 = s
        .lines()
        .find_map(|l| l.strip_prefix("mean = "))
        .and_then(|v| v.split(" ± ").next())
        .unwrap()
        .parse()
        .unwrap();
    assert!((mean - 2e-3).abs() < 1e-5, "{s}");
}

#[test]
fn the_checker_reads_a_hand_written_csv_with_integer_looking_times() {
    // MFiX-style integer times (`0`) are a polars type-inference trap for floats; our
    // checker casts, so a user's own CSV still checks.
    let dir = scratch("hand");
    let p = dir.join("h.csv");
    let mut f = std::fs::File::create(&p).unwrap();
    writeln!(f, "time_s,phase,bin_lo_m,bin_hi_m,count").unwrap();
    writeln!(f, "0,1,0.001,0.002,5").unwrap();
    writeln!(f, "0,1,0.002,0.003,5").unwrap();
    drop(f);
    let c = bin("polydem-check")
        .arg(&p)
        .args(["--count", "1=10"])
        .output()
        .unwrap();
    assert!(c.status.success(), "{}", String::from_utf8_lossy(&c.stdout));
}
