//! One step: kick, drift, rebuild decision, forces, guard.

use super::*;

impl Solver {
    pub(super) fn step_inner(&mut self) -> Result<(), SolverError> {
        if self.dt <= 0.0 {
            // Nothing to size a step from (no particles): time still advances by nothing.
            return Ok(());
        }
        if !self.forces_valid {
            self.compute_forces();
        }
        if !self.energy_ready {
            let m = self.measure();
            self.energy_budget += m.kinetic + m.potential + m.elastic;
            let fall: f64 = self
                .mass
                .iter()
                .zip(&self.diameter)
                .map(|(m, d)| m * self.gravity.norm() * d)
                .sum();
            self.energy_scale = self
                .energy_scale
                .max(m.internal_kinetic + m.elastic)
                .max(fall)
                .max(1e-300);
            self.energy_ready = true;
        }
        let dt = self.dt;
        let rot = self.rotation;
        let vv = self.integrator == IntegratorKind::VelocityVerlet;
        let kick = if vv { 0.5 * dt } else { dt };
        // Kick (full for Euler, half for Verlet) and drift; find whether any particle has
        // outrun its half-skin, and the first non-finite particle.
        self.forward_ghosts_sized();
        let c = self.v_pred;
        let look = self.look_ahead;
        let (force, torque, inv_mass, inv_inertia, x_build, half_skin) = (
            &self.force,
            &self.torque,
            &self.inv_mass,
            &self.inv_inertia,
            &self.x_build,
            &self.half_skin,
        );
        let (mass, phase1, radius) = (&self.mass, &self.phase1, &self.radius);
        let n = self.pos.len();
        // One pass: kick, drift, and the packed copy the force kernel reads (`Kin`).
        let (excess, bad, v2max, drift2) = self
            .pos
            .par_iter_mut()
            .zip(self.vel.par_iter_mut())
            .zip(self.omega.par_iter_mut())
            .zip(self.kin[..n].par_iter_mut())
            .zip(self.kp[..n].par_iter_mut())
            .enumerate()
            .with_max_len(GRAIN)
            .map(|(i, ((((x, v), w), k), q))| {
                let (f, im) = (force[i], inv_mass[i]);
                *v += f * (im * kick);
                *x += *v * dt;
                if rot {
                    *w += torque[i] * (inv_inertia[i] * kick);
                }
                *k = Kin {
                    v: *v + f * (c * im),
                    w: *w + torque[i] * (c * inv_inertia[i]),
                    m: mass[i],
                    phase: phase1[i] - 1,
                };
                *q = [x.x, x.y, x.z, radius[i]];
                // NaN and ±inf propagate through the sum.
                let ok = (x.x + x.y + x.z + v.x + v.y + v.z).is_finite();
                (
                    // > 0: moved beyond its half-skin (less the pair pass's look-ahead).
                    (*x - x_build[i]).norm_squared() - (half_skin[i] - look).max(0.0).powi(2),
                    if ok { usize::MAX } else { i },
                    k.v.norm_squared(),
                    v.norm_squared(),
                )
            })
            .reduce(
                || (0.0, usize::MAX, 0.0, 0.0),
                |a, b| {
                    (
                        if a.0 >= b.0 { a.0 } else { b.0 },
                        a.1.min(b.1),
                        if a.2 >= b.2 { a.2 } else { b.2 },
                        if a.3 >= b.3 { a.3 } else { b.3 },
                    )
                },
            );
        self.v_max = v2max.sqrt();
        self.forward_ghosts();
        if self.pending_gap.is_finite() {
            // Particles added since the rebuild have no pairs: rebuild before any pair with
            // one of them could come within the kernel's reach (the dashpot looks dt·v_max
            // ahead).
            self.pending_gap -= 2.0 * drift2.sqrt() * dt;
            if !(self.pending_gap > 1.01 * dt * self.v_max) {
                self.need_rebuild = true;
            }
        }
        self.time += dt;
        self.step += 1;
        if bad != usize::MAX {
            return Err(self.unstable(
                format!("non-finite position or velocity of particle index {bad}"),
                vec![self.id[bad]],
                "time step too large for the stiffest contact, or a non-finite input",
            ));
        }
        if !(excess <= 0.0) {
            self.need_rebuild = true;
        }
        self.compute_forces_with(true, if vv { 0.5 * dt } else { 0.0 });
        if self.step.is_multiple_of(self.guard.check_interval) {
            self.check_guard(false)?;
        } else if self.step.is_multiple_of(self.guard_every) {
            self.check_guard(true)?;
        }
        Ok(())
    }
}
