//! One step: kick, drift, rebuild decision, forces, guard.

use rayon::prelude::*;

use crate::config::IntegratorKind;
use crate::error::SolverError;
use crate::kin::Kin;

use super::{GRAIN, Solver};

impl Solver {
    pub(super) fn step_inner(&mut self) -> Result<(), SolverError> {
        if self.dt <= 0.0 {
            // Nothing to size a step from (no particles): time still advances by nothing.
            return Ok(());
        }
        if !self.forces_valid {
            self.compute_forces();
        }
        if !self.guard.ready {
            self.open_energy_budget();
        }
        let dt = self.dt;
        let rot = self.rotation;
        let vv = self.integrator == IntegratorKind::VelocityVerlet;
        let kick = if vv { 0.5 * dt } else { dt };
        // Kick (full for Euler, half for Verlet) and drift; find whether any particle has
        // outrun its half-skin, and the first non-finite particle.
        self.forward_ghosts_sized();
        let c = self.v_pred;
        let look = self.lists.look_ahead;
        let (force, torque, inv_mass, inv_inertia, x_build, half_skin) = (
            &self.force,
            &self.torque,
            &self.inv_mass,
            &self.inv_inertia,
            &self.lists.x_build,
            &self.lists.half_skin,
        );
        let (mass, phase1, radius) = (&self.mass, &self.phase1, &self.radius);
        // `kp`/`kin` hold the owned particles, then the ghosts (refreshed after the drift).
        let n = self.pos.len();
        // One pass: kick, drift, and the packed copy the force kernel reads (`Kin`). Runs of
        // GRAIN particles, each a plain loop over slices of one length (no per-element bounds
        // checks or iterator plumbing); the maxima and the first bad index are exact, so the
        // runs' order does not matter.
        let combine = |a: (f64, usize, f64, f64), b: (f64, usize, f64, f64)| {
            (
                if a.0 >= b.0 { a.0 } else { b.0 },
                a.1.min(b.1),
                if a.2 >= b.2 { a.2 } else { b.2 },
                if a.3 >= b.3 { a.3 } else { b.3 },
            )
        };
        let (excess, bad, v2max, drift2) = self
            .pos
            .par_chunks_mut(GRAIN)
            .zip(self.vel.par_chunks_mut(GRAIN))
            .zip(self.omega.par_chunks_mut(GRAIN))
            .zip(self.kin[..n].par_chunks_mut(GRAIN))
            .zip(self.kp[..n].par_chunks_mut(GRAIN))
            .enumerate()
            .with_max_len(1)
            .map(|(b, ((((xs, vs), ws), ks), qs))| {
                let (i0, m) = (b * GRAIN, xs.len());
                let r = i0..i0 + m;
                let (f, t) = (&force[r.clone()], &torque[r.clone()]);
                let (im, ii) = (&inv_mass[r.clone()], &inv_inertia[r.clone()]);
                let (xb, hs) = (&x_build[r.clone()], &half_skin[r.clone()]);
                let (ms, ph, rad) = (&mass[r.clone()], &phase1[r.clone()], &radius[r]);
                let (vs, ws, ks, qs) = (&mut vs[..m], &mut ws[..m], &mut ks[..m], &mut qs[..m]);
                let mut acc = (0.0, usize::MAX, 0.0, 0.0);
                for l in 0..m {
                    let (x, v, w) = (&mut xs[l], &mut vs[l], &mut ws[l]);
                    *v += f[l] * (im[l] * kick);
                    *x += *v * dt;
                    if rot {
                        *w += t[l] * (ii[l] * kick);
                    }
                    let k = Kin {
                        v: *v + f[l] * (c * im[l]),
                        w: *w + t[l] * (c * ii[l]),
                        m: ms[l],
                        phase: u64::from(ph[l] - 1),
                    };
                    ks[l] = k;
                    qs[l] = [x.x, x.y, x.z, rad[l]];
                    // NaN and ±inf propagate through the sum.
                    let ok = (x.x + x.y + x.z + v.x + v.y + v.z).is_finite();
                    acc = combine(
                        acc,
                        (
                            // > 0: moved beyond its half-skin (less the pair pass's look-ahead).
                            (*x - xb[l]).norm_squared() - (hs[l] - look).max(0.0).powi(2),
                            if ok { usize::MAX } else { i0 + l },
                            k.v.norm_squared(),
                            v.norm_squared(),
                        ),
                    );
                }
                acc
            })
            .reduce(|| (0.0, usize::MAX, 0.0, 0.0), combine);
        self.forward_ghosts();
        self.time += dt;
        self.step += 1;
        // On several ranks the others learn of a non-finite particle through the reduction
        // below and stop with it.
        let bad_elsewhere = match &self.domain {
            Some(d) if d.ranks() > 1 => {
                let mut b = [f64::from(u8::from(bad != usize::MAX))];
                d.max_f64(&mut b);
                b[0] > 0.0
            }
            _ => false,
        };
        if bad == usize::MAX && bad_elsewhere {
            return Err(self.unstable(
                "non-finite position or velocity of a particle on another rank".into(),
                Vec::new(),
                "time step too large for the stiffest contact, or a non-finite input",
                None,
            ));
        }
        if bad != usize::MAX {
            return Err(self.unstable(
                format!("non-finite position or velocity of particle index {bad}"),
                vec![self.id[bad]],
                "time step too large for the stiffest contact, or a non-finite input",
                None,
            ));
        }
        if !(excess <= 0.0) {
            self.lists.need_rebuild = true;
        }
        // A moving mesh that may have moved beyond the skin its candidates leave it: found
        // again at this step's pose, before its forces (the same on every rank).
        if self.walls.any_moving {
            self.walls.set_time(self.time);
            if self.walls.outran_skin() {
                self.lists.need_rebuild = true;
            }
        }
        // Outlets remove what reached them; the lists are rebuilt below.
        self.apply_outlets();
        // On several ranks: one reduction decides the rebuild and gives the largest speeds.
        let (v2max, drift2) = match &self.domain {
            Some(d) if d.ranks() > 1 => {
                let mut g = [f64::from(u8::from(self.lists.need_rebuild)), v2max, drift2];
                d.max_f64(&mut g);
                self.lists.need_rebuild = g[0] > 0.0;
                (g[1], g[2])
            }
            _ => (v2max, drift2),
        };
        self.v_max = v2max.sqrt();
        // The closing distance is the same on every rank (`insert_pending` reduces it), as
        // are the largest speeds: so is this trigger.
        if self.lists.pending_gap.is_finite() {
            // Particles added since the rebuild have no pairs: rebuild before any pair with
            // one of them could come within the kernel's reach (the dashpot looks dt·v_max
            // ahead).
            self.lists.pending_gap -= 2.0 * drift2.sqrt() * dt;
            if !(self.lists.pending_gap > 1.01 * dt * self.v_max) {
                self.lists.need_rebuild = true;
            }
        }
        self.compute_forces_with(true, if vv { 0.5 * dt } else { 0.0 });
        self.check_guard_if_due()
    }
}
