//! Sampling throughput, one thread, no I/O: `cargo run --release -p polydem-psd --example
//! bench_sampling [N] [custom-file]`. Prints one CSV line per distribution:
//! `case,samples,seconds,samples_per_s,checksum`.

use std::time::Instant;

use polydem_core::rng;
use polydem_psd::{Psd, mfix};

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args
        .next()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000_000);
    let custom = args
        .next()
        .unwrap_or_else(|| "data/psd/bimodal_cdf.txt".to_owned());
    let cases: Vec<(&str, Psd)> = vec![
        (
            "normal_untruncated_6sigma",
            Psd::normal(2e-3, 2e-4, None, None).expect("psd"),
        ),
        (
            "normal_tutorial_1_3mm",
            Psd::normal(2e-3, 2e-4, Some(1e-3), Some(3e-3)).expect("psd"),
        ),
        (
            "lognormal_tutorial_2_8mm",
            Psd::lognormal(4.1e-3, 1e-3, Some(2e-3), Some(8e-3)).expect("psd"),
        ),
        (
            "normal_window_0.1pct",
            Psd::normal(2e-3, 2e-4, Some(2e-3 + 3.0902 * 2e-4), Some(3.6e-3)).expect("psd"),
        ),
        (
            "custom_table",
            Psd::tabulated(
                mfix::read_custom(std::path::Path::new(&custom))
                    .expect("custom file")
                    .table,
            )
            .expect("psd"),
        ),
    ];
    println!("case,samples,seconds,samples_per_s,checksum");
    for (name, psd) in cases {
        let s = psd.sampler();
        let mut r = rng::stream(1, "bench");
        let t = Instant::now();
        let mut acc = 0.0;
        for _ in 0..n {
            acc += s.sample(&mut r);
        }
        let dt = t.elapsed().as_secs_f64();
        println!("{name},{n},{dt:.4},{:.4e},{acc:.6e}", n as f64 / dt);
    }
}
