//! Running a built scene: the solver stepped between inlet events and frame times.

use std::time::{Duration, Instant};

use polydem_core::observer::{MonitorSample, Observer};
use polydem_geometry::{Point3, WallMesh};
use polydem_seed::SeedReport;
use polydem_solver::{Inlet, InletStats, OutletStats, Solver};

use crate::SceneError;
use crate::inlets::InletRng;

/// Capture, restore and the checkpoint cadence (`resume.rs`, beside this file).
#[path = "resume.rs"]
pub(crate) mod resume;

/// Longest chunk between two progress callbacks, in steps.
const CHUNK_STEPS: f64 = 500.0;

/// Where a run stands, for a progress bar.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Simulated time, s.
    pub time: f64,
    /// Target time, s.
    pub end: f64,
    /// Particles in the solver.
    pub particles: usize,
    /// Steps taken.
    pub steps: u64,
    /// Wall-clock seconds spent stepping so far.
    pub wall_seconds: f64,
}

/// What a call of [`Run::run_to`] achieved (totals since the run was built).
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Simulated time reached, s.
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Frames reported.
    pub frames: u64,
    /// Stopped by the progress callback (Ctrl-C) before the target.
    pub interrupted: bool,
    /// Stopped before the target because a checkpoint is due ([`Run::set_checkpoint_interval`]):
    /// write it from [`Run::capture_state`] and call [`Run::run_to`] again.
    pub checkpoint_due: bool,
    /// Σ over steps of the particle count.
    pub particle_steps: u128,
    /// Wall-clock seconds spent stepping (frames and inlets included).
    pub wall_seconds: f64,
    /// Most particles outside the geometry (or the domain) at any frame.
    pub max_leaks: usize,
    /// Frames with at least one particle outside.
    pub leak_frames: u64,
    /// Per inlet: what it did.
    pub inlets: Vec<InletStats>,
    /// Per outlet: its name and what left through it.
    pub outlets: Vec<(String, OutletStats)>,
    /// Monitor samples taken.
    pub monitor_samples: u64,
}

/// A built scene, ready to step.
pub struct Run {
    solver: Solver,
    inlets: Vec<(Inlet, InletRng)>,
    next_id: u64,
    wall: Option<WallMesh>,
    domain: ([f64; 3], [f64; 3]),
    frame_interval: f64,
    next_frame: Option<f64>,
    frames: u64,
    particle_steps: u128,
    max_leaks: usize,
    leak_frames: u64,
    last_leaks: usize,
    wall_time: Duration,
    seed_reports: Vec<SeedReport>,
    frame_clock: (Instant, u64),
    checkpoint_interval: Option<f64>,
    next_checkpoint: Option<f64>,
    monitors: Vec<crate::monitor::Monitor>,
    /// Density per phase (the monitors' masses).
    densities: Vec<f64>,
    monitor_samples: u64,
}

impl std::fmt::Debug for Run {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Run")
            .field("particles", &self.solver.len())
            .field("time", &self.solver.time())
            .field("inlets", &self.inlets.len())
            .finish()
    }
}

impl Run {
    pub(crate) fn new(
        solver: Solver,
        inlets: Vec<(Inlet, InletRng)>,
        next_id: u64,
        wall: Option<WallMesh>,
        domain: ([f64; 3], [f64; 3]),
        frame_interval: f64,
        seed_reports: Vec<SeedReport>,
    ) -> Self {
        Run {
            solver,
            inlets,
            next_id,
            wall,
            domain,
            frame_interval,
            next_frame: None,
            frames: 0,
            particle_steps: 0,
            max_leaks: 0,
            leak_frames: 0,
            last_leaks: 0,
            wall_time: Duration::ZERO,
            seed_reports,
            frame_clock: (Instant::now(), 0),
            checkpoint_interval: None,
            next_checkpoint: None,
            monitors: Vec::new(),
            densities: Vec::new(),
            monitor_samples: 0,
        }
    }

    /// The monitors and the density of each phase (their masses).
    pub(crate) fn with_monitors(
        mut self,
        monitors: Vec<crate::monitor::Monitor>,
        densities: Vec<f64>,
    ) -> Self {
        self.monitors = monitors;
        self.densities = densities;
        self
    }

    /// The monitors' names, in the scene's order.
    pub fn monitor_names(&self) -> Vec<&str> {
        self.monitors.iter().map(|m| m.name.as_str()).collect()
    }

    /// Sample the monitors that are due (each at most once per call), reporting through `obs`.
    fn sample_monitors<O: Observer + ?Sized>(&mut self, obs: &mut O) -> Result<(), SceneError> {
        let t = self.solver.time();
        let half = 0.5 * self.solver.dt();
        // The particles of every rank, in id order, gathered once for all monitors due (on
        // rank 0; the other ranks only count the sample).
        let mut frame: Option<Option<polydem_solver::OwnedFrame>> = None;
        for (k, m) in self.monitors.iter_mut().enumerate() {
            if t < m.next - half {
                continue;
            }
            let f = frame.get_or_insert_with(|| self.solver.root_frame());
            if let Some(f) = f {
                let f = f.view();
                let values = m.sample(&f, &self.densities);
                obs.on_monitor(&MonitorSample {
                    index: k,
                    name: &m.name,
                    description: &m.description,
                    time: t,
                    step: f.step,
                    columns: &m.columns,
                    values: &values,
                })?;
            }
            self.monitor_samples += 1;
            while m.next < t + half {
                m.next += m.interval;
            }
        }
        Ok(())
    }

    fn next_monitor(&self) -> f64 {
        self.monitors
            .iter()
            .map(|m| m.next)
            .fold(f64::INFINITY, f64::min)
    }

    /// The scene's domain box, m.
    pub fn domain_box(&self) -> ([f64; 3], [f64; 3]) {
        self.domain
    }

    /// Share the run among ranks (see [`Solver::distribute`]): before its first step.
    ///
    /// # Errors
    /// [`SceneError::Solver`] when the solver refuses the decomposition.
    pub fn distribute(
        &mut self,
        domain: Box<dyn polydem_solver::Domain>,
        max_diameter: f64,
    ) -> Result<(), SceneError> {
        self.solver.distribute(domain, max_diameter)?;
        Ok(())
    }

    /// The solver.
    pub fn solver(&self) -> &Solver {
        &self.solver
    }

    /// The inlets.
    pub fn inlets(&self) -> impl Iterator<Item = &Inlet> {
        self.inlets.iter().map(|(i, _)| i)
    }

    /// Reports of the scene's own seeding (empty with given initial particles).
    pub fn seed_reports(&self) -> &[SeedReport] {
        &self.seed_reports
    }

    /// Particles outside the geometry's capped closure or the domain box at the last frame.
    pub fn last_leaks(&self) -> usize {
        self.last_leaks
    }

    /// Count particles whose centre is outside the domain box or the containing mesh. Along
    /// a periodic axis none is: a particle past a face is shifted back at the next rebuild.
    pub fn count_outside(&self) -> usize {
        let (lo, hi) = self.domain;
        let periodic = self.solver.periodic_axes();
        // A moving mesh contains its particles where it stands now: test in its own frame.
        let pose = self.solver.wall_pose(self.solver.model_summary().planes);
        let local = self
            .solver
            .positions()
            .iter()
            .filter(|p| {
                !(0..3).all(|a| periodic[a] || (p[a] >= lo[a] && p[a] <= hi[a]))
                    || self.wall.as_ref().is_some_and(|w| {
                        let q = pose.inverse_apply(p);
                        !w.is_inside(&Point3::new(q.x, q.y, q.z))
                    })
            })
            .count();
        self.solver.sum_over_ranks(local as u64) as usize
    }

    fn report<O: Observer + ?Sized>(&mut self, obs: &mut O) -> Result<(), SceneError> {
        let mut st = self.solver.stats();
        let (t0, s0) = self.frame_clock;
        let steps = self.solver.steps().saturating_sub(s0);
        st.wall_seconds_per_step = if steps > 0 {
            t0.elapsed().as_secs_f64() / steps as f64
        } else {
            0.0
        };
        // Every rank's particles in id order (on rank 0), serially too: the outputs, the
        // recording's points included, are then the same whatever the ranks and the order.
        if let Some(f) = self.solver.root_frame() {
            obs.on_frame(&f.view())?;
            obs.on_stats(&st)?;
        }
        let leaks = self.count_outside();
        self.last_leaks = leaks;
        if leaks > 0 {
            self.leak_frames += 1;
            self.max_leaks = self.max_leaks.max(leaks);
        }
        self.frames += 1;
        self.frame_clock = (Instant::now(), self.solver.steps());
        Ok(())
    }

    fn outcome(&self, interrupted: bool) -> Outcome {
        Outcome {
            time: self.solver.time(),
            steps: self.solver.steps(),
            frames: self.frames,
            interrupted,
            checkpoint_due: false,
            particle_steps: self.particle_steps,
            wall_seconds: self.wall_time.as_secs_f64(),
            max_leaks: self.max_leaks,
            leak_frames: self.leak_frames,
            inlets: self.inlets.iter().map(|(i, _)| *i.stats()).collect(),
            outlets: self
                .solver
                .outlet_stats()
                .into_iter()
                .map(|(n, s)| (n.to_owned(), s.clone()))
                .collect(),
            monitor_samples: self.monitor_samples,
        }
    }

    /// Run to `t_end`: a frame at the start (first call only) and every frame interval;
    /// inlets inject between chunks of steps. `tick` is called after every chunk (at most
    /// 500 steps) and stops the run cleanly by returning `false`; frames written until then
    /// stay valid.
    ///
    /// # Errors
    /// [`SceneError::Solver`] (guard trips, an inlet's particle refused) and
    /// [`SceneError::Observer`]; the frames before the error stay valid.
    pub fn run_to<O: Observer + ?Sized>(
        &mut self,
        t_end: f64,
        obs: &mut O,
        tick: &mut dyn FnMut(&Progress) -> bool,
    ) -> Result<Outcome, SceneError> {
        let start = Instant::now();
        let r = self.run_inner(t_end, obs, tick);
        self.wall_time += start.elapsed();
        r.map(|mut o| {
            o.wall_seconds = self.wall_time.as_secs_f64();
            o
        })
    }

    fn run_inner<O: Observer + ?Sized>(
        &mut self,
        t_end: f64,
        obs: &mut O,
        tick: &mut dyn FnMut(&Progress) -> bool,
    ) -> Result<Outcome, SceneError> {
        if self.next_frame.is_none() {
            // Inlets due at the start place their particles before the first frame.
            self.inject()?;
            self.report(obs)?;
            self.sample_monitors(obs)?;
            self.next_frame = Some(self.solver.time() + self.frame_interval);
        }
        let clock = Instant::now();
        let wall0 = self.wall_time.as_secs_f64();
        loop {
            let dt = self.solver.dt();
            let t = self.solver.time();
            if dt <= 0.0 {
                // Nothing to step yet (no particle, none due): jump to the next event (an
                // inlet's or a monitor's).
                let next = self.next_event().min(self.next_monitor()).min(t_end);
                if next <= t || t >= t_end {
                    break;
                }
                self.solver.run_until(next, None, &mut ())?;
                self.inject()?;
                self.sample_monitors(obs)?;
                continue;
            }
            if t >= t_end - 0.5 * dt {
                break;
            }
            let nf = self.next_frame.unwrap_or(f64::INFINITY);
            let target = t_end
                .min(nf)
                .min(self.next_event())
                .min(self.next_monitor())
                .min(t + CHUNK_STEPS * dt)
                .max(t + dt);
            let (s0, n0) = (self.solver.steps(), self.solver.len());
            self.solver.run_until(target, None, &mut ())?;
            self.particle_steps += u128::from(self.solver.steps() - s0) * n0 as u128;
            self.inject()?;
            self.sample_monitors(obs)?;
            let dt = self.solver.dt();
            if self.solver.time() >= nf - 0.5 * dt {
                self.report(obs)?;
                self.next_frame = Some(nf + self.frame_interval);
            }
            let p = Progress {
                time: self.solver.time(),
                end: t_end,
                particles: self.solver.len(),
                steps: self.solver.steps(),
                wall_seconds: wall0 + clock.elapsed().as_secs_f64(),
            };
            if !tick(&p) {
                return Ok(self.outcome(true));
            }
            if self.checkpoint_due() {
                let mut o = self.outcome(false);
                o.checkpoint_due = true;
                return Ok(o);
            }
        }
        Ok(self.outcome(false))
    }

    fn next_event(&self) -> f64 {
        self.inlets
            .iter()
            .map(|(i, _)| i.next_event())
            .fold(f64::INFINITY, f64::min)
    }

    fn inject(&mut self) -> Result<(), SceneError> {
        for (inlet, r) in &mut self.inlets {
            inlet.inject(&mut self.solver, r, &mut self.next_id)?;
        }
        Ok(())
    }
}
