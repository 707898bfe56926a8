//! A run's complete state, for checkpoints ([`RunState`]), and the checkpoint cadence.
//!
//! [`Run::capture_state`] holds the solver's state ([`SolverState`]), each inlet's state and
//! the positions of its two random streams, the next particle id, the frame and checkpoint
//! cadence and the run's counters. [`Run::restore_state`] puts it into a run built from the
//! same scene, which then continues bit for bit as the captured one would have.
//!
//! Checkpoints fall between chunks of steps ([`Run::set_checkpoint_interval`]): a chunk ends
//! at the same steps whether or not checkpoints are written (chunks end at frame times,
//! inlet events, the end time and every 500 steps), so writing one changes nothing that
//! follows.

use polydem_core::rng::StreamRng;
use polydem_solver::{InletState, SolverState};
use serde::{Deserialize, Serialize};

use super::Run;
use crate::{SceneError, invalid};

/// Everything a run needs to continue (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunState {
    /// The solver.
    pub solver: SolverState,
    /// Per inlet: its state, and its diameter and placement streams.
    pub inlets: Vec<(InletState, StreamRng, StreamRng)>,
    /// The id the next injected particle gets.
    pub next_id: u64,
    /// Time of the next frame, s (None before the first).
    pub next_frame: Option<f64>,
    /// Time of the next checkpoint, s.
    pub next_checkpoint: Option<f64>,
    /// Frames reported.
    pub frames: u64,
    /// Σ over steps of the particle count.
    pub particle_steps: u128,
    /// Most particles outside at a frame, frames with any, and those of the last frame.
    pub leaks: (u64, u64, u64),
    /// Wall-clock seconds spent stepping before the capture.
    pub wall_seconds: f64,
    /// Per monitor: the time of its next sample, s; and the samples taken.
    pub monitors: (Vec<f64>, u64),
}

impl Run {
    /// Write checkpoints every `interval` seconds of simulated time from now: [`Run::run_to`]
    /// then returns with [`crate::Outcome::checkpoint_due`] set at the first chunk boundary
    /// at or after each checkpoint time, and continues when called again. None: never.
    ///
    /// # Errors
    /// [`SceneError::Invalid`] (`output.checkpoint_interval`) unless `interval` is > 0.
    pub fn set_checkpoint_interval(&mut self, interval: Option<f64>) -> Result<(), SceneError> {
        if let Some(ci) = interval
            && !(ci.is_finite() && ci > 0.0)
        {
            return Err(invalid(
                "output.checkpoint_interval",
                format!("must be > 0 s (got {ci})"),
            ));
        }
        self.checkpoint_interval = interval;
        self.next_checkpoint = interval.map(|ci| self.solver.time() + ci);
        Ok(())
    }

    /// Whether a checkpoint is due now, and if so the next one scheduled.
    pub(super) fn checkpoint_due(&mut self) -> bool {
        let (Some(ci), Some(next)) = (self.checkpoint_interval, self.next_checkpoint) else {
            return false;
        };
        let t = self.solver.time();
        if t < next - 0.5 * self.solver.dt() {
            return false;
        }
        let mut n = next;
        while n < t + 0.5 * self.solver.dt() {
            n += ci;
        }
        self.next_checkpoint = Some(n);
        true
    }

    /// The state of a run on several ranks, gathered on rank 0 (None on the others; every
    /// rank must call it at the same point); on one process, [`Run::capture_state`]. It
    /// continues on any number of ranks.
    pub fn capture_gathered(&self) -> Option<RunState> {
        if self.solver.ranks() == 1 {
            return Some(self.capture_state());
        }
        let steps = self
            .solver
            .sum_over_ranks(u64::try_from(self.particle_steps).unwrap_or(u64::MAX));
        let solver = self.solver.capture_gathered()?;
        let mut s = self.capture_state_with(solver);
        s.particle_steps = u128::from(steps);
        Some(s)
    }

    /// The complete state (see [`RunState`]).
    pub fn capture_state(&self) -> RunState {
        self.capture_state_with(self.solver.capture_state())
    }

    fn capture_state_with(&self, solver: polydem_solver::SolverState) -> RunState {
        RunState {
            solver,
            inlets: self
                .inlets
                .iter()
                .map(|(i, r)| (i.capture_state(), r.psd.clone(), r.place.clone()))
                .collect(),
            next_id: self.next_id,
            next_frame: self.next_frame,
            next_checkpoint: self.next_checkpoint,
            frames: self.frames,
            particle_steps: self.particle_steps,
            leaks: (
                self.max_leaks as u64,
                self.leak_frames,
                self.last_leaks as u64,
            ),
            wall_seconds: self.wall_time.as_secs_f64(),
            monitors: (
                self.monitors.iter().map(|m| m.next).collect(),
                self.monitor_samples,
            ),
        }
    }

    /// Continue from `s`, captured from a run of the same scene.
    ///
    /// # Errors
    /// [`SceneError::State`] naming the field when the inlets or monitors do not match the
    /// scene's or a value breaks what the run relies on ([`Run::check_state`]), or the
    /// solver's refusal ([`SceneError::Solver`], [`polydem_solver::SolverError::State`]);
    /// the run is unchanged then.
    pub fn restore_state(&mut self, s: RunState) -> Result<(), SceneError> {
        self.check_state(&s)?;
        self.solver.restore_state(s.solver)?;
        for (m, next) in self.monitors.iter_mut().zip(&s.monitors.0) {
            m.next = *next;
        }
        self.monitor_samples = s.monitors.1;
        for ((inlet, rng), (st, psd, place)) in self.inlets.iter_mut().zip(s.inlets) {
            inlet.restore_state(st);
            rng.psd = psd;
            rng.place = place;
        }
        self.next_id = s.next_id;
        self.next_frame = s.next_frame;
        self.next_checkpoint = s.next_checkpoint;
        self.frames = s.frames;
        // On several ranks rank 0 carries the run's total; the others count from zero.
        self.particle_steps = if self.solver.rank() == 0 {
            s.particle_steps
        } else {
            0
        };
        self.max_leaks = s.leaks.0 as usize;
        self.leak_frames = s.leaks.1;
        self.last_leaks = s.leaks.2 as usize;
        self.wall_time = std::time::Duration::from_secs_f64(s.wall_seconds.max(0.0));
        self.frame_clock = (std::time::Instant::now(), self.solver.steps());
        Ok(())
    }

    /// What [`Run::restore_state`] checks before the solver's own checks: the inlets and
    /// monitors the scene has, each inlet's state finite with a pending diameter > 0, an id
    /// for the next particle above every id in the state, the next frame within a frame
    /// interval of the state's time and each monitor's next sample no earlier than one of
    /// its intervals before it (an earlier one would never catch up), finite counters of
    /// time.
    fn check_state(&self, s: &RunState) -> Result<(), SceneError> {
        let bad = |field: String, problem: String| SceneError::State { field, problem };
        if s.inlets.len() != self.inlets.len() {
            return Err(bad(
                "inlets".into(),
                format!(
                    "{} inlets, the scene has {}",
                    s.inlets.len(),
                    self.inlets.len()
                ),
            ));
        }
        if s.monitors.0.len() != self.monitors.len() {
            return Err(bad(
                "monitors".into(),
                format!(
                    "{} monitors, the scene has {}",
                    s.monitors.0.len(),
                    self.monitors.len()
                ),
            ));
        }
        // A time that is not one is the solver's to refuse (`time`); what is measured from
        // it waits for that.
        let t = s.solver.time;
        let t_ok = t.is_finite() && t >= 0.0;
        for (k, (st, _, _)) in s.inlets.iter().enumerate() {
            let times = [
                ("t_last", Some(st.t_last)),
                ("due_since", st.due_since),
                ("retry_at", st.retry_at),
            ];
            let stats = &st.stats;
            let finite = [
                ("owed", st.owed),
                ("stats.injected_volume", stats.injected_volume),
                ("stats.requested_volume", stats.requested_volume),
                ("stats.max_deficit_volume", stats.max_deficit_volume),
                ("stats.max_wait", stats.max_wait),
            ];
            for (name, x) in finite
                .into_iter()
                .chain(times.into_iter().filter_map(|(n, x)| x.map(|x| (n, x))))
            {
                if !x.is_finite() {
                    return Err(bad(
                        format!("inlets[{k}].{name}"),
                        format!("{x} is not finite"),
                    ));
                }
            }
            if !(st.pending.is_finite() && st.pending > 0.0) {
                return Err(bad(
                    format!("inlets[{k}].pending"),
                    format!("{} m is not a diameter > 0", st.pending),
                ));
            }
            if t_ok && st.due_since.is_some_and(|d| d > t) {
                return Err(bad(
                    format!("inlets[{k}].due_since"),
                    format!("after the state's time {t} s"),
                ));
            }
        }
        if let Some(max) = s.solver.max_id()
            && s.next_id <= max
        {
            return Err(bad(
                "next_id".into(),
                format!(
                    "{} is not above the state's largest particle id {max}",
                    s.next_id
                ),
            ));
        }
        let fi = self.frame_interval;
        if let Some(nf) = s.next_frame
            && t_ok
            && !(nf >= t - fi && nf <= t + 2.0 * fi)
        {
            return Err(bad(
                "next_frame".into(),
                format!("{nf} s is not within a frame interval ({fi} s) of the state's time {t} s"),
            ));
        }
        for (k, (m, &next)) in self.monitors.iter().zip(&s.monitors.0).enumerate() {
            if t_ok && !(next.is_finite() && next >= t - m.interval) {
                return Err(bad(
                    format!("monitors[{k}]"),
                    format!(
                        "next sample at {next} s, not a time after {t} s less its interval {} s",
                        m.interval
                    ),
                ));
            }
        }
        if let Some(c) = s.next_checkpoint
            && !c.is_finite()
        {
            return Err(bad("next_checkpoint".into(), format!("{c} is not a time")));
        }
        if !(s.wall_seconds.is_finite() && (0.0..1e12).contains(&s.wall_seconds)) {
            return Err(bad(
                "wall_seconds".into(),
                format!("{} is not a duration in seconds", s.wall_seconds),
            ));
        }
        Ok(())
    }
}
