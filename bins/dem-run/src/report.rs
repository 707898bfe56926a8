//! What `dem-run` tells its user on stderr: the lines before the run (scene, model, what it
//! leaves out, time step, initial particles, inlets, outlets, monitors) and the summary
//! after it.

use std::path::{Path, PathBuf};

use polydem_scene::{GuardLimit, Outcome, Run, Scene, SceneError, Totals};

use crate::Cli;
use crate::checkpoints::Tally;

/// The lines before the run, without their `dem-run: ` prefix. Every rank must call it at
/// the same point (it counts the particles over the ranks), printing or not.
pub fn start(
    cli: &Cli,
    scene: &Scene,
    run: &Run,
    deck_lines: Vec<String>,
    shared: Option<String>,
    from_init: bool,
    monitor_dir: Option<&Path>,
) -> Vec<String> {
    let end = scene.file().run.end_time;
    let solver = run.solver();
    let mut lines = vec![format!(
        "scene {} ({})",
        scene.name(),
        scene.file().title.as_deref().unwrap_or("untitled")
    )];
    lines.extend(deck_lines);
    lines.extend(shared);
    lines.push(format!("model: {}", solver.model_summary()));
    // What the model leaves out, and why (the solver's own list first).
    for l in scene.left_out(solver.model_summary()) {
        lines.push(format!("left out: {l}"));
    }
    lines.push(format!(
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
        lines.push(format!("warning: {w}"));
    }
    if let Some(p) = &cli.restart {
        lines.push(format!(
            "restarted from checkpoint {} at t = {} s, step {} ({} particles)",
            p.display(),
            solver.time(),
            solver.steps(),
            solver.global_len()
        ));
    }
    if from_init {
        lines.push(format!(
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
        lines.push(format!("seeded: {r}"));
    }
    for (k, i) in run.inlets().enumerate() {
        let psd = scene.psd(i.config().phase);
        lines.push(format!(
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
            (Some(p), Some(n), _) => lines.push(format!(
                "outlet '{name}': removes particles whose centre is behind the plane through {p:?} m with normal {n:?} (into the domain)"
            )),
            (_, _, Some(b)) => lines.push(format!(
                "outlet '{name}': removes particles whose centre enters the box {b:?} m"
            )),
            _ => {}
        }
    }
    for m in &scene.file().monitors {
        let file = monitor_dir.map_or_else(PathBuf::new, |d| d.join(format!("{}.csv", m.name)));
        lines.push(format!(
            "monitor '{}': {} every {} s ({}) -> {}",
            m.name,
            polydem_scene::monitor::kind_name(m.kind),
            m.interval,
            m.variables.join(", "),
            file.display()
        ));
    }
    lines
}

/// The checkpoints' line, when any was written.
pub fn checkpoints(tally: &Tally, path: Option<&Path>) {
    if tally.written > 0 {
        eprintln!(
            "dem-run: {} checkpoints written to {} ({} bytes each at the last, {:.3} s each on average)",
            tally.written,
            path.map_or(String::new(), |p| p.display().to_string()),
            tally.last_bytes,
            tally.mean_seconds()
        );
    }
}

/// The summary after the run (on rank 0).
pub fn summary(scene: &Scene, run: &Run, out: &Outcome, tot: &Totals, cli: &Cli) {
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
            "dem-run: {} ranks: {} ghosts now, {} moves between ranks ({} rebuilds exchanged with every rank, the others with neighbours only); particles per rank: max {} / mean {:.1} = {:.3} (pairs across a cut are listed on both sides)",
            tot.ranks,
            tot.ghosts,
            tot.migrations,
            tot.migration_fallbacks,
            tot.most_per_rank,
            tot.mean_per_rank,
            tot.most_per_rank as f64 / tot.mean_per_rank.max(1e-300)
        );
    }
    eprintln!("dem-run: {} particles", tot.particles.len());
    for m in 1..=scene.phases() as u32 {
        let Some(d) = tot.particles.diameter_stats(m) else {
            eprintln!("dem-run:   phase {m}: 0 particles");
            continue;
        };
        let psd = scene.psd(m);
        eprintln!(
            "dem-run:   phase {m}: {} particles, d mean {:.4} mm (PSD {:.4}), sd {:.4} mm (PSD {:.4}), range [{:.4}, {:.4}] mm (PSD [{:.4}, {:.4}])",
            d.count,
            d.mean * 1e3,
            psd.mean() * 1e3,
            d.sd * 1e3,
            psd.stdev() * 1e3,
            d.min * 1e3,
            d.max * 1e3,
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
    for (name, o) in &tot.outlets {
        let per: Vec<String> = o
            .count
            .iter()
            .zip(&o.mass)
            .enumerate()
            .map(|(k, (n, m))| format!("phase {}: {n} ({m:e} kg)", k + 1))
            .collect();
        eprintln!(
            "dem-run: outlet '{name}': {} particles left ({:e} kg): {}{}",
            o.count.iter().sum::<u64>(),
            o.mass.iter().sum::<f64>(),
            per.join(", "),
            o.last
                .map_or(String::new(), |t| format!("; last at t = {t:.6} s"))
        );
    }
    // The load on each wall that moves (sums over every rank; the same on each).
    let (planes, meshes) = (s.model_summary().planes, s.model_summary().meshes);
    let rigid: Vec<u32> = scene.rigid_phases().collect();
    for (obj, l) in s.wall_loads() {
        let o = *obj as usize;
        let name = if o < planes {
            format!("plane {}", o + 1)
        } else if o < planes + meshes {
            format!("mesh {}", o - planes + 1)
        } else {
            format!(
                "rigid group rigid_{} (phase {0})",
                rigid.get(o - planes - meshes).copied().unwrap_or(0)
            )
        };
        eprintln!(
            "dem-run: moving wall {name} at the end: force ({:.4e}, {:.4e}, {:.4e}) N, torque ({:.4e}, {:.4e}, {:.4e}) N·m, power to the particles {:.4e} W",
            l.force.x, l.force.y, l.force.z, l.torque.x, l.torque.y, l.torque.z, l.power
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
    // The largest overlaps the guard saw (every rank's, the same on each), against its limit.
    let (peaks, guard) = (s.overlap_peaks(), s.guard_config());
    let since = if cli.restart.is_some() {
        " since the restart"
    } else {
        ""
    };
    eprintln!(
        "dem-run: largest overlap at the guard's checks{since}: particles {:.4} of the smaller diameter{}, walls {:.4} of the diameter{}; limit {} ({}, --max-overlap)",
        peaks.pair.ratio,
        at(peaks.pair),
        peaks.wall.ratio,
        at(peaks.wall),
        guard.max_overlap_fraction,
        Scene::guard_key(GuardLimit::MaxOverlap)
    );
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

/// When a peak was seen (nothing before any contact).
fn at(p: polydem_scene::OverlapPeak) -> String {
    if p.ratio > 0.0 {
        format!(" (t = {:.6} s, step {})", p.time, p.step)
    } else {
        String::new()
    }
}

/// A run stopped by the stability guard: its error with the scene key and the flag that set
/// the limit it exceeded, so the user can go on knowingly (other errors pass unchanged).
pub fn guard_hint(e: anyhow::Error) -> anyhow::Error {
    let Some(limit) = e
        .chain()
        .find_map(|c| c.downcast_ref::<SceneError>())
        .and_then(SceneError::guard_limit)
    else {
        return e;
    };
    let (flag, when) = match limit {
        GuardLimit::MaxOverlap => (
            "--max-overlap",
            "only for contacts soft by design (as MFiX runs such decks; the summary then reports the largest overlap reached)",
        ),
        GuardLimit::EnergyTolerance => (
            "--energy-tolerance",
            "only when the energy's growth is understood (a smaller time step is the usual cure)",
        ),
    };
    anyhow::anyhow!(
        "{}; this limit is {} in the scene and {flag} on dem-run's command line: raise it {when}",
        polydem_cli::error_line(&e),
        Scene::guard_key(limit)
    )
}
