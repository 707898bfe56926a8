//! `dem-study`: run a grid of DEM method choices on the study's benchmarks and write the tidy
//! CSV (stdout or `--csv`), the charts (`--charts DIR`) and a Rerun recording (`--rrd`);
//! or, with `--from-csv FILE`, redraw the charts, summary and recording of a study CSV
//! without running anything.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use clap::Parser;
use polydem_study::{Grid, Progress, output};

/// Speed against accuracy of DEM method choices, and where methods fail.
#[derive(Parser, Debug)]
#[command(name = "dem-study", version)]
struct Args {
    /// Grid preset: tiny (CI, < 1 min), default (a few minutes), full.
    #[arg(long, default_value = "default")]
    grid: String,
    /// Write the CSV here instead of stdout (`-` is stdout).
    #[arg(long, default_value = "-")]
    csv: String,
    /// Random seed of the settling column and hopper bed.
    #[arg(long)]
    seed: Option<u64>,
    /// Write `pareto_<benchmark>.png` and `stability_map.png` into this folder.
    #[arg(long)]
    charts: Option<PathBuf>,
    /// Write the charts, Pareto points and a summary into this Rerun recording (needs
    /// `--charts`).
    #[arg(long)]
    rrd: Option<PathBuf>,
    /// Write the markdown summary (fronts and suggested defaults) here.
    #[arg(long)]
    summary: Option<PathBuf>,
    /// Skip benchmark (c), the hopper.
    #[arg(long)]
    no_hopper: bool,
    /// Run only this benchmark (binary, settle or hopper).
    #[arg(long)]
    only: Option<String>,
    /// The hopper scene (default: the repository's data/scenes/hopper_mass_inflow.toml).
    #[arg(long)]
    hopper_scene: Option<PathBuf>,
    /// Run nothing: read this study CSV (as written by `--csv`) and write its charts,
    /// summary and recording (`--charts`, `--summary`, `--rrd`).
    #[arg(long, conflicts_with_all = ["grid", "csv", "seed", "no_hopper", "only", "hopper_scene"])]
    from_csv: Option<PathBuf>,
}

fn run() -> anyhow::Result<()> {
    let args = Args::parse();
    if let Some(csv) = &args.from_csv {
        if args.charts.is_none() && args.summary.is_none() {
            return Err(polydem_cli::usage(
                "--from-csv writes only charts and a summary: give --charts DIR and/or --summary FILE",
            ));
        }
        let points = output::read_csv(csv)?;
        eprintln!(
            "dem-study: {} points read from {}",
            points.len(),
            csv.display()
        );
        return write_reports(&args, &points);
    }
    let mut grid = Grid::preset(&args.grid).ok_or_else(|| {
        polydem_cli::usage(format!(
            "unknown grid `{}` (expected tiny, default or full)",
            args.grid
        ))
    })?;
    if let Some(s) = args.seed {
        grid.seed = s;
    }
    if args.no_hopper {
        grid.hopper = None;
    }
    match args.only.as_deref() {
        None => {}
        Some("binary") => {
            grid.settle.families.clear();
            grid.settle.variants.clear();
            grid.hopper = None;
        }
        Some("settle") => {
            grid.binary.families.clear();
            grid.hopper = None;
        }
        Some("hopper") => {
            grid.binary.families.clear();
            grid.settle.families.clear();
            grid.settle.variants.clear();
        }
        Some(o) => {
            return Err(polydem_cli::usage(format!(
                "unknown benchmark `{o}` (expected binary, settle or hopper)"
            )));
        }
    }
    if let (Some(h), Some(p)) = (grid.hopper.as_mut(), &args.hopper_scene) {
        h.scene = p.clone();
    }
    let mut log = |p: &Progress<'_>| {
        let pt = p.point;
        eprintln!(
            "[{} {}/{}] {} ratio {}: {} error {} wall {:.3} s",
            p.benchmark,
            p.index,
            p.total,
            pt.method.label(),
            pt.size_ratio,
            pt.status.name(),
            pt.error.map_or("-".to_string(), |e| format!("{e:.3e}")),
            pt.wall_s
        );
    };
    let points = polydem_study::run_grid(&grid, &mut log)?;
    let mut buf = Vec::new();
    output::write_csv(&mut buf, &points)?;
    if args.csv == "-" {
        std::io::stdout().lock().write_all(&buf)?;
    } else {
        std::fs::write(&args.csv, &buf).with_context(|| format!("writing {}", args.csv))?;
    }
    write_reports(&args, &points)
}

/// The summary, charts and recording of `points`, as the flags ask.
fn write_reports(args: &Args, points: &[polydem_study::Point]) -> anyhow::Result<()> {
    let summary = polydem_study::report::summary(points);
    if let Some(p) = &args.summary {
        std::fs::write(p, &summary).with_context(|| format!("writing {}", p.display()))?;
    }
    match (&args.charts, &args.rrd) {
        (Some(dir), rrd) => {
            let charts = polydem_study::report::write_charts(points, dir)?;
            eprintln!("dem-study: charts in {}", dir.display());
            if let Some(r) = rrd {
                polydem_study::report::write_rrd(r, &charts, points, &summary)?;
                eprintln!("dem-study: recording {}", r.display());
            }
        }
        (None, Some(_)) => return Err(polydem_cli::usage("--rrd needs --charts DIR")),
        (None, None) => {}
    }
    Ok(())
}

fn main() -> ExitCode {
    polydem_cli::main_with("dem-study", run)
}
