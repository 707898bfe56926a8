//! The time step: shortest collision time over the pairs that can occur, and the rule.

use super::*;

impl Solver {
    /// Smallest diameter per phase that can occur (present or declared).
    pub(super) fn min_diameters(&self) -> Vec<f64> {
        let mut m: Vec<f64> = self
            .phases_min_d
            .iter()
            .map(|d| d.unwrap_or(f64::INFINITY))
            .collect();
        for (ph, d) in self.phase1.iter().zip(&self.diameter) {
            let s = &mut m[*ph as usize - 1];
            *s = s.min(*d);
        }
        if let Some(dom) = &self.domain
            && dom.ranks() > 1
        {
            dom.min_f64(&mut m);
        }
        m
    }

    /// Shortest collision time over the pairs that can occur, walls included, s.
    #[allow(clippy::needless_range_loop)]
    pub(super) fn shortest_collision_time(&self, dmin: &[f64]) -> f64 {
        let n = self.table.n;
        let hertz = self.spec.normal == NormalKind::Hertz;
        let mfix = self.spec.normal == NormalKind::HookeMfix;
        let tc = |p: &PairParams, m: f64, r: f64| -> f64 {
            if hertz {
                hertz_contact_time(m, r, p.e_star, self.hertz_v_ref)
            } else {
                let eta = if mfix {
                    p.eta_n_nominal
                } else {
                    2.0 * p.damping_ratio * (p.kn * m).sqrt()
                };
                lsd_contact_time(p.kn, m, eta)
            }
        };
        let mut best = f64::INFINITY;
        let has_walls = !self.planes.is_empty() || !self.meshes.is_empty();
        for a in 0..n {
            if !dmin[a].is_finite() {
                continue;
            }
            let ma = sphere_mass(self.phases_density[a], dmin[a]);
            let ra = 0.5 * dmin[a];
            for b in a..n {
                if !dmin[b].is_finite() {
                    continue;
                }
                let mb = sphere_mass(self.phases_density[b], dmin[b]);
                let rb = 0.5 * dmin[b];
                best = best.min(tc(
                    &self.table.pp[a * n + b],
                    ma * mb / (ma + mb),
                    ra * rb / (ra + rb),
                ));
            }
            if has_walls {
                best = best.min(tc(&self.table.pw[a], ma, ra));
            }
        }
        best
    }

    pub(super) fn set_time_step(&mut self, initial: bool) -> Result<(), SolverError> {
        let dmin = self.min_diameters();
        if !self.skin_fixed {
            let d = dmin.iter().copied().fold(f64::INFINITY, f64::min);
            if d.is_finite() && (self.skin == 0.0 || 0.2 * d < self.skin) {
                self.skin = 0.2 * d;
                self.need_rebuild = true;
            }
        }
        self.summary.skin = self.skin;
        let t_c = self.shortest_collision_time(&dmin);
        self.t_c = t_c;
        let old = self.dt;
        match self.rule {
            TimeStepRule::Auto { factor } => {
                if !(factor.is_finite() && factor > 0.0) {
                    return Err(config_err(
                        "time_step.factor",
                        format!("must be > 0 (got {factor})"),
                    ));
                }
                if !t_c.is_finite() {
                    // No particle and nothing declared yet: decided when particles arrive.
                    self.dt = 0.0;
                } else {
                    self.dt = t_c / factor;
                }
                if !initial && old > 0.0 && self.dt < old {
                    self.warnings
                        .push(SolverWarning::TimeStepReduced { old, new: self.dt });
                }
            }
            TimeStepRule::Fixed { dt, force } => {
                if !(dt.is_finite() && dt > 0.0) {
                    return Err(config_err(
                        "time_step.dt",
                        format!("must be > 0 s (got {dt})"),
                    ));
                }
                self.dt = dt;
                if t_c.is_finite() {
                    let ratio = dt / t_c;
                    let limit = stability_limit(self.integrator);
                    if ratio > limit {
                        if !force {
                            return Err(SolverError::TimeStepTooLarge {
                                dt,
                                t_c,
                                ratio,
                                limit,
                                integrator: self.integrator.name(),
                            });
                        }
                        self.warnings
                            .push(SolverWarning::ForcedTimeStep { dt, t_c });
                    } else if ratio > 0.1 {
                        self.warnings.push(SolverWarning::LargeTimeStep { dt, t_c });
                    }
                }
            }
        }
        self.dt_sized_for = dmin;
        self.v_pred = 0.5 * self.dt;
        self.guard_every = if self.dt > 0.0 && self.t_c.is_finite() {
            let per_contact = (0.5 * self.t_c / self.dt).floor().max(1.0);
            self.guard.check_interval.min(per_contact as u64)
        } else {
            self.guard.check_interval
        };
        Ok(())
    }
}
