//! `polydem-check`: check histogram CSVs with polars; exit 0 when every check passes, 1 when
//! one fails (the report names it), 2 on bad usage.
//!
//! ```text
//! polydem-check hist.csv --psd 1=normal:mean=2e-3,stdev=2e-4,min=1e-3,max=3e-3 --count 1=100000
//! ```

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context as _, Result, bail};
use clap::Parser;
use polydem_analysis::{Expectations, check_histograms};
use polydem_cli::{main_with, usage};
use polydem_psd::PsdSpec;

#[derive(Parser)]
#[command(
    name = "polydem-check",
    version,
    about = "Check polydem histogram CSVs against their distributions"
)]
struct Cli {
    /// Histogram CSV files.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Distribution of a phase: PHASE=SPEC (e.g. 2=lognormal:mean=4.1e-3,stdev=1e-3,min=2e-3,max=8e-3).
    #[arg(long)]
    psd: Vec<String>,
    /// Expected particle count of a phase: PHASE=N.
    #[arg(long)]
    count: Vec<String>,
}

fn split(s: &str, flag: &str) -> Result<(u32, String)> {
    let (p, v) = s
        .split_once('=')
        .ok_or_else(|| usage(format!("--{flag} takes PHASE=VALUE (got {s:?})")))?;
    let p: u32 = p
        .trim()
        .parse()
        .map_err(|_| usage(format!("--{flag}: {p:?} is not a phase number")))?;
    Ok((p, v.to_owned()))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    main_with("polydem-check", || {
        let mut exp = Expectations::default();
        for s in &cli.psd {
            let (p, spec) = split(s, "psd")?;
            let spec = PsdSpec::parse(&spec).map_err(|e| usage(e.to_string()))?;
            exp.psd
                .push((p, spec.build().with_context(|| format!("phase {p}"))?));
        }
        for s in &cli.count {
            let (p, n) = split(s, "count")?;
            exp.count.push((
                p,
                n.parse()
                    .map_err(|_| usage(format!("--count: {n:?} is not a count")))?,
            ));
        }
        let mut failed = 0;
        for f in &cli.files {
            let r = check_histograms(f, &exp)?;
            println!("{r}");
            if !r.passed() {
                failed += 1;
            }
        }
        if failed > 0 {
            bail!("{failed} of {} files failed their checks", cli.files.len());
        }
        Ok(())
    })
}
