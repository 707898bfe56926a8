//! Draw the charts of `docs/validation/` (the page `docs/validation.md`):
//!
//! ```sh
//! cargo build --release --locked --workspace --all-targets
//! ./target/release/examples/validation_charts docs/validation            # every chart
//! ./target/release/examples/validation_charts docs/validation chung_ooi  # or one group:
//! #   chung_ooi (tests 1–8, computed: seconds), beverloo, peer, drum (from the committed CSVs)
//! ./target/release/examples/validation_charts docs/validation drum RUNS  # measure the drum's
//! #   snapshots RUNS/seedN/{polydem,liggghts,polydem_restitution}/ into drum.csv first
//! ```
//!
//! The Beverloo and peer charts read `beverloo_runs.csv` and `silo_peer.csv` from the same
//! folder (written by `scripts/validate_beverloo.sh` and `scripts/validate_silo_vs_liggghts.sh`),
//! the drum's `drum.csv` (written here from the snapshots of `scripts/validate_drum_vs_liggghts.sh`).
//! The fitted and summarised numbers are printed on stdout.

use std::path::PathBuf;
use std::process::ExitCode;

use polydem_study::validation::{ValidationError, beverloo, charts, drum, peer};

fn run(
    dir: &std::path::Path,
    only: Option<&str>,
    runs: Option<&std::path::Path>,
) -> Result<(), ValidationError> {
    let want = |g: &str| only.is_none_or(|o| o == g);
    if want("chung_ooi") {
        use polydem_study::validation::chung_ooi as co;
        for (test, m, refs) in [
            (1, co::GLASS, (274e-6, 10.7e3, 40.4e-6)),
            (1, co::LIMESTONE, (368e-6, 7.11e3, 54.2e-6)),
            (2, co::AL_ALLOY_T2, (49.7e-6, 11.4e3, 732e-6)),
            (2, co::MG_ALLOY, (52.1e-6, 7.23e3, 768e-6)),
        ] {
            let tr = if test == 1 {
                co::test1(&m)?.0
            } else {
                co::test2(&m)?
            };
            println!(
                "chung_ooi test {test} {}: δmax {:.4} µm ({:.1}), Fmax {:.4} kN ({}), tc {:.4} µs ({:.1})",
                m.name,
                tr.max_overlap * 1e6,
                refs.0 * 1e6,
                tr.max_force * 1e-3,
                refs.1 * 1e-3,
                tr.duration * 1e6,
                refs.2 * 1e6
            );
        }
        for p in charts::chung_ooi(dir)? {
            eprintln!("validation_charts: wrote {}", p.display());
        }
    }
    if want("beverloo") {
        let csv = dir.join("beverloo_runs.csv");
        let rates = beverloo::rates(&beverloo::read_csv(&csv)?)?;
        let fit = beverloo::fit(&rates)?;
        println!("orifice_d_m,silo_d_m,seed,rate_kg_s,bulk_density_kg_m3,window_s,halves_rel");
        for r in &rates {
            println!(
                "{:.6},{:.6},{},{:.6},{:.1},{:.3}-{:.3},{:.3}",
                r.orifice, r.silo, r.seed, r.rate, r.bulk_density, r.window.0, r.window.1, r.halves
            );
        }
        println!(
            "beverloo fit: C = {:.4}, k = {:.3}, rms deviation {:.4}, max {:.4}",
            fit.c, fit.k, fit.rms_rel, fit.max_rel
        );
        println!("{}", beverloo::summary_table(&rates, &fit));
        let p = charts::beverloo_chart(&csv, dir)?;
        eprintln!("validation_charts: wrote {}", p.display());
    }
    if want("peer") {
        let csv = dir.join("silo_peer.csv");
        let samples = peer::read_csv(&csv)?;
        for (code, v) in peer::rates_by_code(&samples) {
            let r: Vec<f64> = v.iter().map(|x| x.1).collect();
            let (m, sd) = peer::mean_sd(&r);
            let each: Vec<String> = v
                .iter()
                .map(|(s, r)| format!("{s}: {:.3}", r * 1e3))
                .collect();
            println!(
                "{code}: steady rate {:.3} ± {:.3} g/s over {} seeds ({})",
                m * 1e3,
                sd * 1e3,
                r.len(),
                each.join(", ")
            );
        }
        println!("{}", peer::summary_table(&samples));
        let p = charts::peer_chart(&csv, dir)?;
        eprintln!("validation_charts: wrote {}", p.display());
    }
    if want("drum") {
        let csv = dir.join("drum.csv");
        if let Some(runs) = runs {
            let mut frames = Vec::new();
            let mut seeds: Vec<(u64, PathBuf)> = std::fs::read_dir(runs)
                .map_err(|e| ValidationError::Open {
                    path: runs.display().to_string(),
                    msg: e.to_string(),
                })?
                .filter_map(Result::ok)
                .filter_map(|e| {
                    let n = e.file_name().to_string_lossy().into_owned();
                    Some((n.strip_prefix("seed")?.parse().ok()?, e.path()))
                })
                .collect();
            seeds.sort();
            for (seed, path) in seeds {
                for (code, _) in peer::CODES {
                    let d = path.join(code);
                    if d.join("frames.csv").exists() {
                        frames.extend(drum::measure_series(&d, code, seed, &drum::DRUM)?);
                    }
                }
            }
            std::fs::write(&csv, drum::to_csv(&frames)).map_err(|e| ValidationError::Open {
                path: csv.display().to_string(),
                msg: e.to_string(),
            })?;
            eprintln!("validation_charts: wrote {}", csv.display());
        }
        let frames = drum::read_csv(&csv)?;
        for (code, seed) in drum::runs(&frames) {
            let Some((m, sd, n)) = drum::steady_angle(&frames, &code, seed) else {
                continue;
            };
            let (s0, s1) = drum::segregation_change(&frames, &code, seed, 5).unwrap_or_default();
            println!(
                "{code} seed {seed}: dynamic angle {m:.2} ± {sd:.2}° over {n} frames from t = {} s; segregation index {s0:.4} at t = 0, {s1:.4} over the last 5 frames",
                drum::STEADY_FROM
            );
        }
        let p = charts::drum_chart(&csv, dir)?;
        eprintln!("validation_charts: wrote {}", p.display());
    }
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(dir) = args.first().map(PathBuf::from) else {
        eprintln!("usage: validation_charts DIR [chung_ooi|beverloo|peer|drum [RUNS]]");
        return ExitCode::from(2);
    };
    let only = args.get(1).map(String::as_str);
    if let Some(o) = only
        && !["chung_ooi", "beverloo", "peer", "drum"].contains(&o)
    {
        eprintln!("validation_charts: unknown group `{o}` (chung_ooi, beverloo, peer or drum)");
        return ExitCode::from(2);
    }
    let runs = args.get(2).map(PathBuf::from);
    if runs.is_some() && only != Some("drum") {
        eprintln!("validation_charts: a RUNS folder goes with the group `drum` only");
        return ExitCode::from(2);
    }
    match run(&dir, only, runs.as_deref()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("validation_charts: error: {e}");
            ExitCode::FAILURE
        }
    }
}
