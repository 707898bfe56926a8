//! `dem-run`: run a DEM scene file (TOML, design.md §3) or an MFiX deck (`.mfx`, translated
//! by polydem-mfix; `--print-scene` prints the translation as a scene).
//!
//! ```text
//! dem-run ../shared/mfix/hopper_mass_inflow.mfx --end-time 0.5 --hist hist.csv
//! dem-run ../shared/mfix/hopper_mass_inflow.mfx --print-scene > hopper_mass_inflow.toml
//! dem-run data/scenes/hopper_mass_inflow.toml --rrd hopper.rrd --hist hist.csv --snapshots snaps/
//! seed-lattice --psd normal … | dem-run data/scenes/hopper_mass_inflow.toml --init - --hist hist.csv
//! ```
//!
//! The initial particles are the scene's own `[[init]]` lattices, or `--init FILE` (`-` for
//! stdin: a particles CSV `id,phase,d,x,y,z,vx,vy,vz`), which replaces them. Progress goes
//! to stderr (a bar on a terminal), then a summary; stdout carries data only (the final
//! particles with `--output -`). Ctrl-C stops at the next chunk of steps with every output
//! flushed and valid (exit 1, "interrupted"). Exit codes: 0 ok, 1 runtime or input-data
//! error (scene file included), 2 usage error.
//!
//! This file parses the flags and wires the libraries: the scene (polydem-scene, or a deck
//! through polydem-mfix), the outputs (polydem-output's `OutputSet`), checkpoints
//! (polydem-checkpoint). Beside it: `input.rs` (the scene or deck, `--init`), `report.rs`
//! (the lines on stderr before and after the run), `checkpoints.rs` (running to the end
//! with checkpoints), `progress.rs` (the bar and Ctrl-C), `parallel.rs` (MPI ranks, with
//! `--features mpi`).

use std::fs::File;
use std::io::{BufWriter, Write as _};
use std::path::PathBuf;
use std::process::ExitCode;

mod checkpoints;
mod input;
#[cfg(feature = "mpi")]
mod parallel;
mod progress;
mod report;

use anyhow::{Context as _, Result, bail};
use clap::Parser;
use polydem_cli::{main_with, usage};
use polydem_output::{OutputPaths, OutputSet};

use crate::input::{Loaded, load_scene, read_init};

const EXAMPLES: &str = "\
Examples:
  dem-run data/scenes/hopper_mass_inflow.toml --rrd hopper.rrd --hist hist.csv
  dem-run data/scenes/hopper_mass_inflow.toml --end-time 0.05 --snapshots snaps/ --threads 2
  seed-lattice --psd normal --mean 2e-3 --stdev 2e-4 --min 1e-3 --max 3e-3 --stl data/geometry/hopper.stl \\
      --solids-fraction 0.01 --region-volume 1.7178e-3 --wall-clearance 4.2e-3 \\
    | dem-run data/scenes/hopper_mass_inflow.toml --init - --hist hist.csv";

#[derive(Parser)]
#[command(
    name = "dem-run",
    version,
    about = "Run a DEM scene: seeded or given particles, mass inlets, Rerun recording, CSV histograms and snapshots",
    after_long_help = EXAMPLES,
    allow_negative_numbers = true,
    max_term_width = 100
)]
struct Cli {
    /// The scene file (TOML), or an MFiX deck (.mfx).
    scene: PathBuf,
    /// Print the scene as TOML on stdout (for a deck: its translation) and exit.
    #[arg(long)]
    print_scene: bool,
    /// Initial particles CSV (`-` for stdin), replacing the scene's [[init]] seeding.
    #[arg(long)]
    init: Option<PathBuf>,
    /// Write a Rerun recording (.rrd) here.
    #[arg(long)]
    rrd: Option<PathBuf>,
    /// Write the diameter histograms of every frame (CSV) here.
    #[arg(long)]
    hist: Option<PathBuf>,
    /// Write every frame as a particles CSV into this folder (with an index frames.csv).
    #[arg(long)]
    snapshots: Option<PathBuf>,
    /// Write the particles of every frame for ParaView into this folder (`.vtp` per frame,
    /// `particles.pvd`, `walls.vtp`).
    #[arg(long)]
    vtk: Option<PathBuf>,
    /// Write each monitor's samples as `<name>.csv` into this folder (default: the current
    /// folder, when the scene has monitors).
    #[arg(long)]
    monitors: Option<PathBuf>,
    /// Write a checkpoint here every --checkpoint-interval (atomically: a kill leaves the
    /// previous one intact).
    #[arg(long)]
    checkpoint: Option<PathBuf>,
    /// Simulated time between checkpoints, s (default: the scene's [output].checkpoint_interval).
    #[arg(long, requires = "checkpoint")]
    checkpoint_interval: Option<f64>,
    /// Continue the run of this checkpoint to the end time (same scene and --seed; the
    /// outputs continue where the checkpoint left them).
    #[arg(long)]
    restart: Option<PathBuf>,
    /// Write the final particles CSV here (`-` for stdout).
    #[arg(long, short = 'o')]
    output: Option<PathBuf>,
    /// Threads of the solver (default: the scene's [run].threads).
    #[arg(long)]
    threads: Option<usize>,
    /// Seed of every random stream (default: the scene's [run].seed).
    #[arg(long)]
    seed: Option<u64>,
    /// End time, s (default: the scene's [run].end_time).
    #[arg(long)]
    end_time: Option<f64>,
    /// The stability guard's overlap limit, a fraction of the smaller diameter (default: the
    /// scene's [run] max_overlap, else 0.2). Raise it knowingly for soft contacts (MFiX
    /// decks that run so): the summary reports the largest overlap reached.
    #[arg(long)]
    max_overlap: Option<f64>,
    /// The stability guard's energy limit, a fraction of the energy scale (default: the
    /// scene's [run] energy_tolerance, else 0.1).
    #[arg(long)]
    energy_tolerance: Option<f64>,
    /// Steps between the stability guard's checks (default: the scene's [run]
    /// guard_interval, else 25; never fewer than two checks per collision time).
    #[arg(long)]
    guard_interval: Option<u64>,
    /// No progress bar and no summary on stderr.
    #[arg(long, short = 'q')]
    quiet: bool,
    /// On MPI ranks: neighbour-list rebuilds between moves of the cut planes by measured
    /// load (particles and their pairs); 0 never moves them. Results do not depend on it.
    #[arg(long, default_value_t = 10)]
    balance_every: u64,
}

/// Where this process stands among MPI ranks (rank 0 of 1 when serial).
#[derive(Debug, Clone, Copy)]
struct Ranks {
    rank: usize,
    size: usize,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    #[cfg(feature = "mpi")]
    let par = parallel::start();
    #[cfg(feature = "mpi")]
    let ranks = par.as_ref().map_or(Ranks { rank: 0, size: 1 }, |p| Ranks {
        rank: p.rank,
        size: p.size,
    });
    #[cfg(not(feature = "mpi"))]
    let ranks = Ranks { rank: 0, size: 1 };
    main_with("dem-run", || {
        #[cfg(feature = "mpi")]
        let r = run(cli, ranks, par.as_ref());
        #[cfg(not(feature = "mpi"))]
        let r = run(cli, ranks);
        #[cfg(feature = "mpi")]
        if let (Err(e), Some(p)) = (&r, &par)
            && p.size > 1
        {
            // Every rank ends, with this rank's error named.
            eprintln!(
                "dem-run (rank {} of {}): error: {}",
                p.rank,
                p.size,
                polydem_cli::error_line(e)
            );
            let usage = e
                .chain()
                .any(|c| c.downcast_ref::<polydem_cli::UsageError>().is_some());
            p.abort(if usage { 2 } else { 1 });
        }
        r
    })
}

fn run(
    mut cli: Cli,
    ranks: Ranks,
    #[cfg(feature = "mpi")] par: Option<&parallel::Parallel>,
) -> Result<()> {
    let root = ranks.rank == 0;
    if !root {
        // The other ranks compute; rank 0 gathers and writes every output.
        cli.quiet = true;
        for o in [
            &mut cli.rrd,
            &mut cli.hist,
            &mut cli.snapshots,
            &mut cli.vtk,
            &mut cli.monitors,
            &mut cli.output,
        ] {
            *o = None;
        }
    }
    let Loaded {
        mut scene,
        lines: deck_lines,
        toml: deck_toml,
        initial: deck_initial,
        preprocess_only,
    } = load_scene(&cli.scene)?;
    if cli.print_scene {
        let text = deck_toml.unwrap_or_else(|| scene.effective_toml());
        let stdout = std::io::stdout();
        let mut w = stdout.lock();
        w.write_all(text.as_bytes())
            .and_then(|()| w.flush())
            .context("writing the scene to stdout")?;
        return Ok(());
    }
    if preprocess_only {
        // MFiX's ppo: translate, report, stop.
        if !cli.quiet {
            for l in &deck_lines {
                eprintln!("dem-run: {l}");
            }
            eprintln!("dem-run: not run (ppo = .True.)");
        }
        return Ok(());
    }
    if cli.threads == Some(0) {
        return Err(usage("--threads must be ≥ 1"));
    }
    if let Some(t) = cli.end_time
        && !(t.is_finite() && t >= 0.0)
    {
        return Err(usage(format!("--end-time must be ≥ 0 s (got {t})")));
    }
    // On several ranks each rank runs one thread unless --threads asks for more (ranks ×
    // threads: the scene's count is meant for one process).
    let threads = cli.threads.or((ranks.size > 1).then_some(1));
    scene.set_run(cli.end_time, threads, cli.seed)?;
    scene.set_guard(cli.max_overlap, cli.energy_tolerance, cli.guard_interval)?;
    let init = match cli.init.as_deref() {
        Some(p) => Some(read_init(p)?),
        None => deck_initial,
    };
    let from_init = init.is_some();
    let ck_every = cli
        .checkpoint_interval
        .or(scene.file().output.checkpoint_interval);
    if cli.checkpoint.is_some() && ck_every.is_none() {
        return Err(usage(
            "--checkpoint needs --checkpoint-interval SECONDS or [output].checkpoint_interval",
        ));
    }
    let hash = (cli.checkpoint.is_some() || cli.restart.is_some())
        .then(|| polydem_checkpoint::scene_hash(&scene))
        .transpose()?;
    let resume = match (&cli.restart, &hash) {
        (Some(p), Some(h)) => Some(polydem_checkpoint::read(p, h)?),
        _ => None,
    };
    let mut run = scene.build(init)?;
    #[cfg(feature = "mpi")]
    let shared = match par {
        // One rank runs as a serial run does.
        Some(p) if p.size > 1 => {
            // The ghost width holds the largest particle any phase can bring.
            let d_max = (1..=scene.phases() as u32).fold(0.0_f64, |d, m| d.max(scene.psd(m).max()));
            Some(p.distribute(&mut run, d_max, cli.balance_every)?)
        }
        _ => None,
    };
    #[cfg(not(feature = "mpi"))]
    let shared: Option<String> = None;
    // On several ranks each takes its share of the checkpoint (written on any number).
    if let (Some(ck), Some(path)) = (&resume, &cli.restart) {
        run.restore_state(ck.run.clone())
            .with_context(|| format!("checkpoint {}", path.display()))?;
    }
    if cli.checkpoint.is_some() {
        run.set_checkpoint_interval(ck_every)?;
    }
    // Monitors write into --monitors, or the current folder (as MFiX writes into its run
    // folder).
    let monitor_dir = cli
        .monitors
        .clone()
        .or_else(|| (root && !scene.file().monitors.is_empty()).then(|| PathBuf::from(".")));
    let lines = report::start(
        &cli,
        &scene,
        &run,
        deck_lines,
        shared,
        from_init,
        monitor_dir.as_deref(),
    );
    if !cli.quiet {
        for l in lines {
            eprintln!("dem-run: {l}");
        }
    }

    // On a restart each output continues where the checkpoint left it.
    let paths = OutputPaths {
        rrd: cli.rrd.clone(),
        hist: cli.hist.clone(),
        snapshots: cli.snapshots.clone(),
        vtk: cli.vtk.clone(),
        monitors: monitor_dir,
    };
    let mut outputs = match &resume {
        Some(ck) => OutputSet::resume(&scene, &paths, &ck.outputs)?,
        None => OutputSet::create(&scene, &paths)?,
    };
    let end = scene.file().run.end_time;
    let bar = progress::Bar::start(cli.quiet, end, ranks.size)?;
    let target = cli
        .checkpoint
        .as_deref()
        .zip(hash.as_ref())
        .map(|(path, hash)| checkpoints::Target { path, hash });
    let (result, tally) =
        checkpoints::run_to_end(&mut run, end, &mut outputs, target, &mut |p| bar.tick(p));
    bar.finish();
    // Flush every output before reporting (also on error: the frames so far stay valid).
    drop(outputs);
    let out = result.map_err(report::guard_hint)?;
    if !cli.quiet {
        report::checkpoints(&tally, cli.checkpoint.as_deref());
    }
    // Every rank takes part in the totals; rank 0 reports them.
    let totals = run.totals(&out);
    if !cli.quiet {
        report::summary(&scene, &run, &out, &totals, &cli);
    }
    if let Some(p) = &cli.output {
        let t = &totals.particles;
        if p.as_os_str() == "-" {
            let stdout = std::io::stdout();
            let mut w = BufWriter::new(stdout.lock());
            t.write_csv(&mut w).context("writing particles to stdout")?;
            w.flush().context("writing particles to stdout")?;
        } else {
            let f = File::create(p).with_context(|| format!("creating {}", p.display()))?;
            t.write_csv(BufWriter::new(f))
                .with_context(|| format!("writing {}", p.display()))?;
        }
    }
    if out.interrupted {
        bail!(
            "interrupted at t = {:.6} s ({} frames written; every output is complete up to its last frame)",
            out.time,
            out.frames
        );
    }
    Ok(())
}
