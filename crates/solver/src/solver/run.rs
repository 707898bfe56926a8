//! The run loop: steps, frames and force evaluation.

use std::sync::Arc;
use std::time::Instant;

use polydem_core::observer::Observer;

use crate::contact::registry::LawVisitor;
use crate::contact::{NormalModel, TangentialModel};
use crate::error::{SolverError, config_err};

use super::{Solver, pairs, particle_pass};

impl Solver {
    pub(super) fn compute_forces(&mut self) {
        self.compute_forces_with(false, 0.0);
    }

    /// `kin_fresh`: the step's drift pass already wrote `kin`/`kp`; `kick`: velocity
    /// Verlet's second half-kick, applied with the new forces (0: none).
    pub(super) fn compute_forces_with(&mut self, kin_fresh: bool, kick: f64) {
        if self.walls.any_kinematics() {
            self.walls.set_time(self.time);
        }
        if self.lists.need_rebuild {
            // Sorts only here, inside a step: particles just added stay last until then.
            let sort = self.lists.sort_every > 0
                && self
                    .lists
                    .last_sort
                    .is_none_or(|l| self.step >= l + self.lists.sort_every);
            self.rebuild(sort); // refreshes kin
        } else if !kin_fresh {
            self.update_kin();
        }
        let spec = self.spec;
        spec.dispatch(ForceVisitor { s: self, kick });
        self.forces_valid = true;
    }

    /// Take one step.
    ///
    /// # Errors
    /// [`SolverError::Unstable`] when the guard trips; the state is then not advanced further.
    pub fn step(&mut self) -> Result<(), SolverError> {
        let pool = Arc::clone(&self.pool);
        pool.install(|| self.step_inner())
    }

    /// Take `n` steps inside the solver's pool (one hand-over to the pool for all of them;
    /// [`Solver::step`] hands over once per step, which costs a thread wake-up each).
    ///
    /// # Errors
    /// [`SolverError::Unstable`] when the guard trips.
    pub fn run_steps(&mut self, n: u64) -> Result<(), SolverError> {
        let pool = Arc::clone(&self.pool);
        pool.install(|| (0..n).try_for_each(|_| self.step_inner()))
    }

    /// Run `f` on the solver inside its own thread pool (nested calls then run directly):
    /// for benchmarks and callers that make many small calls.
    pub fn in_pool<R: Send>(&mut self, f: impl FnOnce(&mut Self) -> R + Send) -> R {
        let pool = Arc::clone(&self.pool);
        pool.install(|| f(self))
    }

    /// Run until `t_end`, calling the observer at the start (if this run has not reported yet)
    /// and every `frame_interval` seconds of simulated time (none if `None`). The last step is
    /// not shortened (as MFiX): the run stops at the first step that reaches `t_end` within
    /// half a step.
    ///
    /// # Errors
    /// [`SolverError::Unstable`] from the guard or [`SolverError::Observer`]; frames reported
    /// before the error stay valid.
    pub fn run_until<O: Observer>(
        &mut self,
        t_end: f64,
        frame_interval: Option<f64>,
        observer: &mut O,
    ) -> Result<(), SolverError> {
        if let Some(fi) = frame_interval {
            if !(fi.is_finite() && fi > 0.0) {
                return Err(config_err(
                    "frame_interval",
                    format!("must be > 0 s (got {fi})"),
                ));
            }
            if self.next_frame.is_none() {
                self.report(observer)?;
                self.next_frame = Some(self.time + fi);
            }
        }
        if self.dt <= 0.0 {
            self.time = self.time.max(t_end);
            return Ok(());
        }
        while self.time < t_end - 0.5 * self.dt {
            // Steps to the next frame or the end, taken in one hand-over to the pool.
            let target = match (frame_interval, self.next_frame) {
                (Some(_), Some(nf)) => nf.min(t_end),
                _ => t_end,
            };
            let pool = Arc::clone(&self.pool);
            pool.install(|| -> Result<(), SolverError> {
                while self.time < target - 0.5 * self.dt {
                    self.step_inner()?;
                }
                Ok(())
            })?;
            if self.time >= t_end - 0.5 * self.dt && frame_interval.is_none() {
                break;
            }
            if let (Some(fi), Some(nf)) = (frame_interval, self.next_frame)
                && self.time >= nf - 0.5 * self.dt
            {
                self.report(observer)?;
                self.next_frame = Some(nf + fi);
            }
            if self.dt <= 0.0 {
                break;
            }
        }
        Ok(())
    }

    pub(super) fn report<O: Observer>(&mut self, observer: &mut O) -> Result<(), SolverError> {
        let st = self.stats();
        if let Some(f) = self.root_frame() {
            observer.on_frame(&f.view())?;
            observer.on_stats(&st)?;
        }
        self.stats_clock = (Instant::now(), self.step);
        Ok(())
    }
}

pub(super) struct ForceVisitor<'a> {
    s: &'a mut Solver,
    kick: f64,
}

impl LawVisitor for ForceVisitor<'_> {
    type Output = ();
    fn visit<N: NormalModel, T: TangentialModel>(self, nm: N, tm: T) {
        pairs::pair_pass::<N, T>(self.s, &nm, &tm);
        particle_pass::particle_pass::<N, T>(self.s, &nm, &tm, self.kick);
    }
}
