//! The time step: the shortest collision time over the pairs that can occur, the rule that
//! turns it into dt, and the integrators' stability limits (public as
//! `polydem_solver::timestep`).
//!
//! # Stability limits
//!
//! `stability_limit` is the largest dt/t_c (t_c: the shortest collision time over the pairs
//! that can occur) accepted for a user time step without `force`. Measured with
//! `examples/stability_map.rs` and re-checked by `tests/validation/stability.rs` (dt/t_c
//! raised by ×1.15 from 0.02; binary LSD collisions at e = 0.1, 0.5, 0.9 and a 200-sphere
//! pack poured into a box of planes, μ = 0.5): the guard first trips at dt/t_c = 0.433 for
//! both integrators (in the pack, where several contacts per sphere stiffen it, and for
//! Euler also the e = 0.1 collision); no step before that gives e_out > 1 or NaN. (Verlet
//! gives e_out = 1.006 at 0.498, past the boundary.) Restitution errors stay
//! below 3 % up to 0.1 and grow irregularly beyond 0.15 (e = 0.1 returns 0.19 at 0.19). The
//! limit is set at 0.15 for both: the accuracy knee, a factor 2.5 below the measured
//! boundary, which leaves room for a sphere pressed into a corner (three walls: √3 × t_c⁻¹).

use crate::config::{IntegratorKind, TimeStepRule};
use crate::contact::registry::LawVisitor;
use crate::contact::{CohesionModel, NormalModel, TangentialModel};
use crate::error::{SolverError, config_err};

use super::summary::SolverWarning;
use super::{Solver, sphere_mass};

/// Largest accepted dt/t_c for a user time step.
pub fn stability_limit(i: IntegratorKind) -> f64 {
    match i {
        IntegratorKind::SymplecticEuler => 0.15,
        IntegratorKind::VelocityVerlet => 0.15,
    }
}

/// The guard-trip boundaries of dt/t_c measured by the stability map (see the module doc).
pub fn measured_boundary(i: IntegratorKind) -> f64 {
    match i {
        IntegratorKind::SymplecticEuler => 0.433,
        IntegratorKind::VelocityVerlet => 0.433,
    }
}

/// The shortest collision time with the law's concrete normal model.
struct CollisionTime<'a> {
    s: &'a Solver,
    dmin: &'a [f64],
}

impl LawVisitor for CollisionTime<'_> {
    type Output = f64;
    fn visit<N: NormalModel, T: TangentialModel>(self, normal: N, _: T) -> f64 {
        self.s.shortest_collision_time_of(&normal, self.dmin)
    }
}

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
        // A rigid group's particles are on every rank.
        for g in &self.walls.groups {
            let s = &mut m[g.phase as usize - 1];
            *s = g.diameter.iter().copied().fold(*s, f64::min);
        }
        if let Some(dom) = &self.domain
            && dom.ranks() > 1
        {
            dom.min_f64(&mut m);
        }
        m
    }

    /// Shortest collision time over the pairs that can occur, walls included, s.
    pub(super) fn shortest_collision_time(&self, dmin: &[f64]) -> f64 {
        let spec = self.spec;
        spec.dispatch(CollisionTime { s: self, dmin })
    }

    /// [`Solver::shortest_collision_time`] under the normal model `nm`.
    #[allow(clippy::needless_range_loop)]
    fn shortest_collision_time_of<N: NormalModel>(&self, nm: &N, dmin: &[f64]) -> f64 {
        let n = self.table.n;
        let v = self.hertz_v_ref;
        let mut best = f64::INFINITY;
        let has_walls = !self.walls.is_empty();
        // The cohesion's own bound (`CohesionModel::contact_time`: JKR's bond at rest).
        let coh = self.spec.cohesion;
        for a in 0..n {
            if !dmin[a].is_finite() {
                continue;
            }
            let ma = sphere_mass(self.phases_density[a], dmin[a]);
            let ra = 0.5 * dmin[a];
            let rigid_a = self.walls.is_rigid_phase(a as u32 + 1);
            for b in a..n {
                if !dmin[b].is_finite() {
                    continue;
                }
                let rigid_b = self.walls.is_rigid_phase(b as u32 + 1);
                let mb = sphere_mass(self.phases_density[b], dmin[b]);
                let rb = 0.5 * dmin[b];
                // A rigid group meets free particles only, as an infinite mass.
                let m_eff = match (rigid_a, rigid_b) {
                    (true, true) => continue,
                    (true, false) => mb,
                    (false, true) => ma,
                    (false, false) => ma * mb / (ma + mb),
                };
                best = best.min(nm.contact_time(
                    &self.table.pp[a * n + b],
                    m_eff,
                    ra * rb / (ra + rb),
                    v,
                ));
                if coh != CohesionModel::None {
                    best = best.min(coh.contact_time(
                        &self.table.cp[a * n + b],
                        self.table.pp[a * n + b].e_star,
                        ma * mb / (ma + mb),
                        ra * rb / (ra + rb),
                    ));
                }
            }
            if has_walls && !rigid_a {
                best = best.min(nm.contact_time(&self.table.pw[a], ma, ra, v));
                if coh != CohesionModel::None {
                    best = best.min(coh.contact_time(
                        &self.table.cw[a],
                        self.table.pw[a].e_star,
                        ma,
                        ra,
                    ));
                }
            }
        }
        best
    }

    pub(super) fn set_time_step(&mut self, initial: bool) -> Result<(), SolverError> {
        let dmin = self.min_diameters();
        if !self.lists.skin_fixed {
            let d = dmin.iter().copied().fold(f64::INFINITY, f64::min);
            if d.is_finite() && (self.lists.skin == 0.0 || 0.2 * d < self.lists.skin) {
                self.lists.skin = 0.2 * d;
                self.lists.need_rebuild = true;
            }
        }
        self.summary.skin = self.lists.skin;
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
        self.guard.size_checks(self.dt, self.t_c);
        Ok(())
    }
}
