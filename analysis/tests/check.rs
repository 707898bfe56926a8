//! The checker passes correct histograms and fails wrong ones.

use std::path::PathBuf;

use polydem_analysis::{Expectations, check_histograms};
use polydem_core::{Histogram, rng};
use polydem_psd::Psd;

fn tmp(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name)
}

fn normal() -> Psd {
    Psd::normal(2e-3, 2e-4, Some(1e-3), Some(3e-3)).unwrap()
}

fn hist_of(sample_from: &Psd, range: &Psd, n: usize, seed: u64) -> Histogram {
    let s = sample_from.sampler();
    let mut r = rng::stream(seed, "check-test");
    let mut h = Histogram::new(range.min(), range.max(), 40);
    for _ in 0..n {
        h.add(s.sample(&mut r));
    }
    h
}

fn write(h: &Histogram, psd: &Psd, name: &str) -> PathBuf {
    let p = tmp(name);
    let n = h.total();
    let ex = move |a: f64, b: f64| n as f64 * psd.prob(a, b);
    h.write_csv(std::fs::File::create(&p).unwrap(), None, 1, Some(&ex))
        .unwrap();
    p
}

fn exp(psd: Psd, n: u64) -> Expectations {
    Expectations {
        psd: vec![(1, psd)],
        count: vec![(1, n)],
    }
}

#[test]
fn a_correct_histogram_passes() {
    let psd = normal();
    let p = write(&hist_of(&psd, &psd, 100_000, 1), &psd, "good.csv");
    let r = check_histograms(&p, &exp(psd, 100_000)).unwrap();
    assert!(r.passed(), "{r}");
    for name in [
        "bins contiguous",
        "count",
        "within bounds",
        "mean",
        "stdev",
        "chi-square",
    ] {
        assert!(
            r.checks.iter().any(|c| c.name == name),
            "{name} missing:\n{r}"
        );
    }
}

#[test]
fn a_shifted_distribution_fails_mean_and_chi_square() {
    let psd = normal();
    let wrong = Psd::normal(2.02e-3, 2e-4, Some(1e-3), Some(3e-3)).unwrap();
    let p = write(&hist_of(&wrong, &psd, 100_000, 2), &psd, "shifted.csv");
    let r = check_histograms(&p, &exp(psd, 100_000)).unwrap();
    assert!(!r.passed());
    let failed: Vec<&str> = r.failures().map(|c| c.name).collect();
    assert!(
        failed.contains(&"mean") && failed.contains(&"chi-square"),
        "{r}"
    );
}

#[test]
fn a_wider_distribution_fails_stdev() {
    let psd = normal();
    let wrong = Psd::normal(2e-3, 2.1e-4, Some(1e-3), Some(3e-3)).unwrap();
    let p = write(&hist_of(&wrong, &psd, 100_000, 3), &psd, "wide.csv");
    let r = check_histograms(&p, &exp(psd, 100_000)).unwrap();
    assert!(r.failures().any(|c| c.name == "stdev"), "{r}");
}

#[test]
fn wrong_count_and_values_outside_bounds_fail() {
    let psd = normal();
    let mut h = hist_of(&psd, &psd, 10_000, 4);
    h.add(3.5e-3); // outside [1, 3] mm: lands in an overflow row
    let p = write(&h, &psd, "outside.csv");
    let r = check_histograms(&p, &exp(psd, 10_000)).unwrap();
    let failed: Vec<&str> = r.failures().map(|c| c.name).collect();
    assert!(
        failed.contains(&"within bounds") && failed.contains(&"count"),
        "{r}"
    );
}

#[test]
fn gaps_between_bins_fail() {
    let psd = normal();
    let p = tmp("gap.csv");
    std::fs::write(
        &p,
        "time_s,phase,bin_lo_m,bin_hi_m,count\n,1,0.001,0.002,50\n,1,0.0021,0.003,50\n",
    )
    .unwrap();
    let r = check_histograms(&p, &exp(psd, 100)).unwrap();
    assert!(r.failures().any(|c| c.name == "bins contiguous"), "{r}");
}

#[test]
fn groups_by_time_and_phase() {
    // Two output times, two phases, the second without a distribution.
    let psd = normal();
    let h = hist_of(&psd, &psd, 5_000, 5);
    let mut out = polydem_core::histogram::HIST_HEADER.as_bytes().to_vec();
    out.push(b'\n');
    for t in [0.0, 0.01] {
        h.write_rows(&mut out, Some(t), 1, None);
        h.write_rows(&mut out, Some(t), 2, None);
    }
    let p = tmp("groups.csv");
    std::fs::write(&p, out).unwrap();
    let r = check_histograms(
        &p,
        &Expectations {
            psd: vec![(1, psd)],
            count: vec![],
        },
    )
    .unwrap();
    assert!(r.passed(), "{r}");
    let groups: std::collections::BTreeSet<&str> =
        r.checks.iter().map(|c| c.group.as_str()).collect();
    assert_eq!(groups.len(), 4, "{r}");
}

#[test]
fn unreadable_or_malformed_files_are_errors() {
    assert!(check_histograms(&tmp("does-not-exist.csv"), &Expectations::default()).is_err());
    let p = tmp("nocount.csv");
    std::fs::write(&p, "time_s,phase,bin_lo_m,bin_hi_m\n,1,0.001,0.002\n").unwrap();
    let e = check_histograms(&p, &Expectations::default()).unwrap_err();
    assert!(e.to_string().contains("count"), "{e}");
}
