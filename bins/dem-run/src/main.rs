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

use std::fs::File;
use std::io::{BufReader, BufWriter, IsTerminal as _, Read, Write as _};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

#[cfg(feature = "mpi")]
mod parallel;

use anyhow::{Context as _, Result, bail};
use clap::Parser;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use polydem_cli::{main_with, usage};
use polydem_core::ParticleTable;
use polydem_core::observer::Observer;
use polydem_record::Recording;
use polydem_record::layout::Layout;
use polydem_record::monitor::MonitorCsv;
use polydem_record::observer::{Fanout, HistSpec, HistogramCsv, RerunObserver, SnapshotCsv};
use polydem_record::vtk::{VtkOutput, plane_patch};
use polydem_scene::{Outcome, Scene};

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

fn read_init(p: &Path) -> Result<ParticleTable> {
    if p.as_os_str() == "-" {
        let stdin = std::io::stdin();
        if stdin.is_terminal() {
            return Err(usage(
                "--init -: pipe a particles CSV in (seed-lattice … | dem-run SCENE --init -)",
            ));
        }
        let mut text = Vec::new();
        stdin
            .lock()
            .read_to_end(&mut text)
            .context("reading particles from stdin")?;
        Ok(ParticleTable::read_csv(&text[..], "<stdin>")?)
    } else {
        let f = File::open(p).with_context(|| format!("opening {}", p.display()))?;
        Ok(ParticleTable::read_csv(
            BufReader::new(f),
            &p.display().to_string(),
        )?)
    }
}

fn hist_specs(scene: &Scene) -> Vec<HistSpec> {
    let bins = scene.file().output.hist_bins;
    (1..=scene.phases() as u32)
        .map(|m| {
            let psd = scene.psd(m).clone();
            let (lo, hi) = (psd.min(), psd.max());
            HistSpec {
                phase: m,
                lo,
                hi,
                // A monodisperse phase has lo == hi: one bin.
                bins: if hi > lo { bins } else { 1 },
                probability: Some(Box::new(move |a, b| psd.prob(a, b))),
            }
        })
        .collect()
}

/// A TOML scene, or an MFiX deck (by extension) with its log lines, its translation as
/// TOML and its particle_input.dat particles.
struct Loaded {
    scene: Scene,
    lines: Vec<String>,
    toml: Option<String>,
    initial: Option<ParticleTable>,
    /// The deck says `ppo = .True.` (MFiX's pre-processing only).
    preprocess_only: bool,
}

fn load_scene(path: &Path) -> Result<Loaded> {
    let is_deck = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("mfx"));
    if !is_deck {
        return Ok(Loaded {
            scene: Scene::load(path)?,
            lines: Vec::new(),
            toml: None,
            initial: None,
            preprocess_only: false,
        });
    }
    let t = polydem_mfix::load(path)?;
    let mut lines: Vec<String> = t.notes.iter().map(|n| format!("deck: {n}")).collect();
    for (why, keys) in &t.irrelevant {
        lines.push(format!("deck: not used ({why}): {}", keys.join(", ")));
    }
    Ok(Loaded {
        scene: t.to_scene()?,
        lines,
        toml: Some(t.scene_toml()?),
        initial: t.initial,
        preprocess_only: t.preprocess_only,
    })
}

/// The walls for ParaView: the scene's mesh and each plane cut to the domain box.
fn wall_meshes(scene: &Scene) -> Result<Vec<polydem_core::MeshData>> {
    let f = scene.file();
    let mut walls: Vec<_> = scene.mesh()?.into_iter().collect();
    walls.extend(
        f.geometry
            .planes
            .iter()
            .filter_map(|p| plane_patch(p.point, p.normal, f.domain.lo, f.domain.hi)),
    );
    Ok(walls)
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
    if let Some(ck) = &resume {
        run.restore_state(ck.run.clone())?;
    }
    if cli.checkpoint.is_some() {
        run.set_checkpoint_interval(ck_every)?;
    }
    let end = scene.file().run.end_time;
    let say = |s: String| {
        if !cli.quiet {
            eprintln!("dem-run: {s}");
        }
    };
    let solver = run.solver();
    say(format!(
        "scene {} ({})",
        scene.name(),
        scene.file().title.as_deref().unwrap_or("untitled")
    ));
    for l in deck_lines {
        say(l);
    }
    if let Some(s) = &shared {
        say(s.clone());
    }
    say(format!("model: {}", solver.model_summary()));
    // What the model leaves out, and why (the solver's own list first).
    let mut left_out: Vec<String> = solver.model_summary().left_out.clone();
    left_out.push("fluid phase (pure granular run, as the MFiX tutorial's ro_g0 = 0)".into());
    if scene.file().contact.rolling == polydem_scene::schema::RollingKw::None
        && !left_out.iter().any(|l| l.starts_with("rolling"))
    {
        left_out.push("rolling resistance (contact.rolling = \"none\")".into());
    }
    let g = &scene.file().geometry;
    if g.planes.is_empty() && g.stl.is_none() && g.hopper.is_none() {
        left_out.push("wall queries (the scene has no walls)".into());
    } else {
        left_out.push(
            "wall queries away from walls (only particles within r + skin of a wall test it)"
                .into(),
        );
    }
    for l in &left_out {
        say(format!("left out: {l}"));
    }
    say(format!(
        "dt {:e} s = shortest collision time {:e} s / {:.1}; {} steps to t = {end} s",
        solver.dt(),
        solver.collision_time(),
        solver.collision_time() / solver.dt(),
        if solver.dt() > 0.0 {
            ((end - solver.time()) / solver.dt()).ceil() as u64
        } else {
            0
        }
    ));
    for w in solver.warnings() {
        say(format!("warning: {w}"));
    }
    if let Some(p) = &cli.restart {
        say(format!(
            "restarted from checkpoint {} at t = {} s, step {} ({} particles)",
            p.display(),
            solver.time(),
            solver.steps(),
            solver.global_len()
        ));
    }
    if from_init {
        say(format!(
            "{} initial particles from {}",
            solver.global_len(),
            cli.init
                .as_ref()
                .map_or("the deck's particle_input.dat".into(), |p| p
                    .display()
                    .to_string())
        ));
    }
    for r in run.seed_reports() {
        say(format!("seeded: {r}"));
    }
    for (k, i) in run.inlets().enumerate() {
        let psd = scene.psd(i.config().phase);
        say(format!(
            "inlet {}: phase {}, {:e} m³/s over {:e} m² at {} m/s: {:.1} particles/s (mean volume {:e} m³)",
            k + 1,
            i.config().phase,
            i.volume_rate(),
            i.area(),
            i.normal_speed(),
            i.volume_rate() / psd.mean_volume(),
            psd.mean_volume()
        ));
    }

    for o in &scene.file().outlets {
        let name = o.name.as_deref().unwrap_or("outlet");
        match (o.point, o.normal, o.region_box) {
            (Some(p), Some(n), _) => say(format!(
                "outlet '{name}': removes particles whose centre is behind the plane through {p:?} m with normal {n:?} (into the domain)"
            )),
            (_, _, Some(b)) => say(format!(
                "outlet '{name}': removes particles whose centre enters the box {b:?} m"
            )),
            _ => {}
        }
    }
    // Monitors write into --monitors, or the current folder (as MFiX writes into its run
    // folder).
    let monitor_dir = cli
        .monitors
        .clone()
        .or_else(|| (root && !scene.file().monitors.is_empty()).then(|| PathBuf::from(".")));
    for m in &scene.file().monitors {
        let file = monitor_dir
            .as_ref()
            .map_or_else(PathBuf::new, |d| d.join(format!("{}.csv", m.name)));
        say(format!(
            "monitor '{}': {} every {} s ({}) -> {}",
            m.name,
            polydem_scene::monitor::kind_name(m.kind),
            m.interval,
            m.variables.join(", "),
            file.display()
        ));
    }

    // Outputs.
    let d_range = (1..=scene.phases() as u32).fold((f64::INFINITY, 0.0_f64), |(a, b), m| {
        (a.min(scene.psd(m).min()), b.max(scene.psd(m).max()))
    });
    // On a restart each output continues where the checkpoint left it.
    let from = resume.as_ref().map(|ck| &ck.outputs);
    let missing = |flag: &str| {
        anyhow::anyhow!(
            "{flag}: the checkpoint was written by a run without {flag}, so its earlier frames do not exist to continue"
        )
    };
    let mut rrd = match &cli.rrd {
        Some(p) if from.is_some() => {
            let (len, id) = from
                .and_then(|o| o.rrd.clone())
                .ok_or_else(|| missing("--rrd"))?;
            let rec = Recording::resume(p, "polydem-dem-run", &id, len)?;
            Some(RerunObserver::new(rec, hist_specs(&scene), d_range))
        }
        Some(p) => {
            let rec = Recording::create_with(
                p,
                "polydem-dem-run",
                scene.file().title.as_deref().unwrap_or(scene.name()),
                &Layout::DemRun {
                    phases: (1..=scene.phases() as u32).collect(),
                    monitors: scene
                        .file()
                        .monitors
                        .iter()
                        .map(|m| m.name.clone())
                        .collect(),
                },
            )?;
            rec.log_text(
                polydem_record::entity::SCENE,
                &format!("```toml\n{}```\n", scene.effective_toml()),
            )?;
            if let Some(m) = scene.mesh()? {
                let name = scene
                    .stl_path()
                    .and_then(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
                    .unwrap_or_else(|| "hopper".into());
                rec.log_mesh(
                    &polydem_record::entity::world::geometry(&name),
                    &m,
                    [160, 160, 170, 90],
                )?;
            }
            rec.flush()?;
            Some(RerunObserver::new(rec, hist_specs(&scene), d_range))
        }
        None => None,
    };
    let mut hist = match (&cli.hist, from) {
        (Some(p), Some(o)) => Some(
            HistogramCsv::resume(
                p,
                hist_specs(&scene),
                o.hist_bytes.ok_or_else(|| missing("--hist"))?,
            )
            .with_context(|| format!("continuing {}", p.display()))?,
        ),
        (Some(p), None) => Some(
            HistogramCsv::create(p, hist_specs(&scene))
                .with_context(|| format!("creating {}", p.display()))?,
        ),
        (None, _) => None,
    };
    let mut snaps = match (&cli.snapshots, from) {
        (Some(d), Some(o)) => {
            let (frames, len) = o.snapshots.ok_or_else(|| missing("--snapshots"))?;
            Some(
                SnapshotCsv::resume(d, frames, len)
                    .with_context(|| format!("continuing {}", d.display()))?,
            )
        }
        (Some(d), None) => {
            Some(SnapshotCsv::create(d).with_context(|| format!("creating {}", d.display()))?)
        }
        (None, _) => None,
    };
    let mut vtk = match (&cli.vtk, from) {
        (Some(d), Some(o)) => Some(
            VtkOutput::resume(d, o.vtk.clone().ok_or_else(|| missing("--vtk"))?)
                .with_context(|| format!("continuing {}", d.display()))?,
        ),
        (Some(d), None) => Some(
            VtkOutput::create(d, &wall_meshes(&scene)?)
                .with_context(|| format!("creating {}", d.display()))?,
        ),
        (None, _) => None,
    };

    let mut monitors = match (&monitor_dir, from) {
        (Some(d), Some(o)) => Some(
            MonitorCsv::resume(
                d,
                o.monitors.as_deref().ok_or_else(|| missing("--monitors"))?,
            )
            .with_context(|| format!("continuing the monitors in {}", d.display()))?,
        ),
        (Some(d), None) => {
            Some(MonitorCsv::create(d).with_context(|| format!("creating {}", d.display()))?)
        }
        (None, _) => None,
    };

    let stop = Arc::new(AtomicBool::new(false));
    // On MPI ranks Ctrl-C ends them all (mpirun's default): a rank that stopped alone at
    // its own chunk would leave the others waiting.
    if ranks.size == 1 {
        let stop = Arc::clone(&stop);
        ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst))
            .context("installing the Ctrl-C handler")?;
    }
    let bar = if cli.quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::with_draw_target(
            Some((end * 1e6).round() as u64),
            ProgressDrawTarget::stderr(),
        );
        b.set_style(
            ProgressStyle::with_template("{bar:30} {msg} ETA {eta}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b
    };
    let t0 = Instant::now();
    let mut tick = |p: &polydem_scene::Progress| {
        bar.set_position((p.time * 1e6).round() as u64);
        let sps = if p.wall_seconds > 0.0 {
            p.steps as f64 / p.wall_seconds
        } else {
            0.0
        };
        bar.set_message(format!(
            "t = {:.4} / {} s, {} particles, {:.0} steps/s",
            p.time, p.end, p.particles, sps
        ));
        !stop.load(Ordering::SeqCst)
    };
    let mut checkpoints = (0u64, 0u64, 0.0f64); // written, bytes of the last, seconds in all
    let result = loop {
        let mut fan = Fanout::default();
        let outs: [Option<&mut dyn Observer>; 5] = [
            rrd.as_mut().map(|o| o as &mut dyn Observer),
            hist.as_mut().map(|o| o as &mut dyn Observer),
            snaps.as_mut().map(|o| o as &mut dyn Observer),
            vtk.as_mut().map(|o| o as &mut dyn Observer),
            monitors.as_mut().map(|o| o as &mut dyn Observer),
        ];
        fan.observers.extend(outs.into_iter().flatten());
        let r = run.run_to(end, &mut fan, &mut tick);
        drop(fan);
        match (r, &cli.checkpoint, &hash) {
            // Due, or stopped by Ctrl-C (between chunks, so the state is one a run passes
            // through): a checkpoint to continue from.
            (Ok(o), Some(p), Some(h)) if o.checkpoint_due || o.interrupted => {
                let t = Instant::now();
                // Every rank takes part; rank 0 writes the whole run's state.
                let Some(state) = run.capture_gathered() else {
                    if o.interrupted {
                        break Ok(o);
                    }
                    continue;
                };
                // Monitor scalars logged since the last frame are in the recording too.
                if let Some(r) = rrd.as_ref()
                    && let Err(e) = r.recording().flush()
                {
                    break Err(anyhow::Error::new(e));
                }
                let mut outputs = polydem_checkpoint::Outputs::of(
                    rrd.as_ref().map(RerunObserver::recording),
                    hist.as_ref(),
                    snaps.as_ref(),
                    vtk.as_ref(),
                );
                outputs.monitors = monitors.as_ref().map(MonitorCsv::written);
                let ck = polydem_checkpoint::Checkpoint {
                    run: state,
                    outputs,
                };
                match polydem_checkpoint::write(p, h, &ck) {
                    Ok(n) => {
                        checkpoints = (
                            checkpoints.0 + 1,
                            n,
                            checkpoints.2 + t.elapsed().as_secs_f64(),
                        )
                    }
                    Err(e) => break Err(anyhow::Error::new(e)),
                }
                if o.interrupted {
                    break Ok(o);
                }
            }
            (r, ..) => break r.map_err(anyhow::Error::new),
        }
    };
    bar.finish_and_clear();
    // Flush every output before reporting (also on error: the frames so far stay valid).
    drop(rrd);
    drop(hist);
    drop(snaps);
    drop(vtk);
    drop(monitors);
    let out = result?;
    if checkpoints.0 > 0 && !cli.quiet {
        eprintln!(
            "dem-run: {} checkpoints written to {} ({} bytes each at the last, {:.3} s each on average)",
            checkpoints.0,
            cli.checkpoint
                .as_ref()
                .map_or(String::new(), |p| p.display().to_string()),
            checkpoints.1,
            checkpoints.2 / checkpoints.0 as f64
        );
    }
    let wall = t0.elapsed().as_secs_f64();
    // Every rank takes part in the totals; rank 0 reports them.
    let totals = Totals::of(&run, &out);
    if !cli.quiet {
        summary(&scene, &run, &out, &totals, wall, &cli);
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

/// What the summary and `-o` report, over every rank (gathered on rank 0).
struct Totals {
    /// The final particles, in id order (empty on ranks other than 0).
    particles: ParticleTable,
    stats: polydem_core::observer::StepStats,
    listed_pairs: u64,
    wraps: u64,
    migrations: u64,
    ghosts: u64,
    particle_steps: u64,
    /// Particles per rank: the largest and the mean.
    per_rank: (u64, f64),
    ranks: usize,
    /// Per outlet, the particles that left per phase, and their mass, kg.
    outlet_counts: Vec<Vec<u64>>,
    outlet_masses: Vec<Vec<f64>>,
    /// Per outlet, when the last particle left.
    outlet_last: Vec<Option<f64>>,
}

impl Totals {
    /// Every rank must call this at the same point.
    fn of(run: &polydem_scene::Run, out: &Outcome) -> Self {
        let s = run.solver();
        let stats = s.stats();
        let frame = s.root_frame();
        let sum = |x: u64| s.sum_over_ranks(x);
        let n = s.global_len() as u64;
        // Counts are exact as f64 below 2^53.
        let most = s.max_over_ranks(s.len() as f64);
        let outlet_counts = out
            .outlets
            .iter()
            .map(|(_, st)| st.count.iter().map(|&c| sum(c)).collect())
            .collect();
        let outlet_last = out
            .outlets
            .iter()
            .map(|(_, st)| {
                let t = s.max_over_ranks(st.last.unwrap_or(f64::NEG_INFINITY));
                t.is_finite().then_some(t)
            })
            .collect();
        let outlet_masses = out
            .outlets
            .iter()
            .map(|(_, st)| st.mass.iter().map(|&m| s.exact_sum_over_ranks(m)).collect())
            .collect();
        let particles = frame.map_or_else(ParticleTable::default, |f| f.to_table());
        Self {
            particles,
            stats,
            listed_pairs: sum(s.listed_pairs() as u64),
            wraps: sum(s.wraps()),
            migrations: sum(s.migrations()),
            ghosts: sum(s.ghosts() as u64),
            particle_steps: sum(u64::try_from(out.particle_steps).unwrap_or(u64::MAX)),
            per_rank: (most as u64, n as f64 / s.ranks() as f64),
            ranks: s.ranks(),
            outlet_counts,
            outlet_masses,
            outlet_last,
        }
    }
}

fn summary(
    scene: &Scene,
    run: &polydem_scene::Run,
    out: &Outcome,
    tot: &Totals,
    wall: f64,
    cli: &Cli,
) {
    let s = run.solver();
    eprintln!(
        "dem-run: t = {:.6} s after {} steps, {} frames; wall {:.2} s; {:.3e} particle-steps/s ({:.0} steps/s)",
        out.time,
        out.steps,
        out.frames,
        out.wall_seconds,
        tot.particle_steps as f64 / out.wall_seconds.max(1e-12),
        out.steps as f64 / out.wall_seconds.max(1e-12)
    );
    let _ = wall;
    eprintln!(
        "dem-run: {} neighbour-list rebuilds (one every {:.1} steps), {} pairs listed now, {} contacts",
        s.rebuilds(),
        out.steps as f64 / s.rebuilds().max(1) as f64,
        tot.listed_pairs,
        tot.stats.contacts
    );
    if s.periodic_axes().iter().any(|&p| p) {
        eprintln!(
            "dem-run: periodic: {} crossings shifted back, {} ghosts now",
            tot.wraps, tot.ghosts
        );
    }
    if tot.ranks > 1 {
        eprintln!(
            "dem-run: {} ranks: {} ghosts now, {} moves between ranks; particles per rank: max {} / mean {:.1} = {:.3} (pairs across a cut are listed on both sides)",
            tot.ranks,
            tot.ghosts,
            tot.migrations,
            tot.per_rank.0,
            tot.per_rank.1,
            tot.per_rank.0 as f64 / tot.per_rank.1.max(1e-300)
        );
    }
    eprintln!("dem-run: {} particles", tot.particles.len());
    for m in 1..=scene.phases() as u32 {
        let ds: Vec<f64> = tot
            .particles
            .d
            .iter()
            .zip(&tot.particles.phase)
            .filter(|(_, p)| **p == m)
            .map(|(d, _)| *d)
            .collect();
        if ds.is_empty() {
            eprintln!("dem-run:   phase {m}: 0 particles");
            continue;
        }
        let n = ds.len() as f64;
        let mean = ds.iter().sum::<f64>() / n;
        let sd = (ds.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
        let (lo, hi) = ds
            .iter()
            .fold((f64::INFINITY, 0.0_f64), |(a, b), d| (a.min(*d), b.max(*d)));
        let psd = scene.psd(m);
        eprintln!(
            "dem-run:   phase {m}: {} particles, d mean {:.4} mm (PSD {:.4}), sd {:.4} mm (PSD {:.4}), range [{:.4}, {:.4}] mm (PSD [{:.4}, {:.4}])",
            ds.len(),
            mean * 1e3,
            psd.mean() * 1e3,
            sd * 1e3,
            psd.stdev() * 1e3,
            lo * 1e3,
            hi * 1e3,
            psd.min() * 1e3,
            psd.max() * 1e3
        );
    }
    for (k, st) in out.inlets.iter().enumerate() {
        eprintln!(
            "dem-run: inlet {}: {} particles, {:e} m³ of {:e} m³ requested (deficit {:e} m³, under one particle unless blocked); {} blocked attempts, longest wait {:.4} s",
            k + 1,
            st.injected,
            st.injected_volume,
            st.requested_volume,
            st.deficit_volume(),
            st.blocked,
            st.max_wait
        );
    }
    for ((((name, _), counts), masses), last) in out
        .outlets
        .iter()
        .zip(&tot.outlet_counts)
        .zip(&tot.outlet_masses)
        .zip(&tot.outlet_last)
    {
        let per: Vec<String> = counts
            .iter()
            .zip(masses)
            .enumerate()
            .map(|(k, (n, m))| format!("phase {}: {n} ({m:e} kg)", k + 1))
            .collect();
        eprintln!(
            "dem-run: outlet '{name}': {} particles left ({:e} kg): {}{}",
            counts.iter().sum::<u64>(),
            masses.iter().sum::<f64>(),
            per.join(", "),
            last.map_or(String::new(), |t| format!("; last at t = {t:.6} s"))
        );
    }
    if out.monitor_samples > 0 {
        eprintln!(
            "dem-run: {} monitor samples written ({})",
            out.monitor_samples,
            run.monitor_names()
                .iter()
                .map(|n| format!("{n}.csv"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    eprintln!(
        "dem-run: leaks: {} frames with particles outside the geometry (at most {})",
        out.leak_frames, out.max_leaks
    );
    for (flag, p) in [
        ("--rrd", &cli.rrd),
        ("--hist", &cli.hist),
        ("--snapshots", &cli.snapshots),
        ("--vtk", &cli.vtk),
        ("--monitors", &cli.monitors),
        ("--output", &cli.output),
    ] {
        if let Some(p) = p {
            eprintln!("dem-run: {flag} {}", p.display());
        }
    }
}
