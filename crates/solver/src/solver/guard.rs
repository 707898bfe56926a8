//! The stability guard (its settings, the energy budget it holds the run to, its checks) and
//! the energy and contact measurements it and the statistics use.

use std::sync::Arc;

use polydem_core::Vec3;
use polydem_core::observer::StepStats;
use rayon::prelude::*;

use crate::config::{GuardConfig, GuardLimit, OverlapPeak, OverlapPeaks};
use crate::contact::registry::LawVisitor;
use crate::contact::{CohesionModel, ContactGeometry, NormalModel, TangentialModel};
use crate::error::{SolverError, config_err};
use crate::exact::{ExactSum, LIMBS};
use crate::walls::{RawBuf, WallContact};

use super::Solver;
use super::kernel::{pair_geometry, pair_params, separation};

/// The guard's settings and the energy budget it holds the run to.
#[derive(Debug, Clone)]
pub(super) struct Guard {
    pub(super) config: GuardConfig,
    /// Steps between guard checks: the configured interval, or fewer when a contact lasts
    /// fewer than twice that many steps (at least two checks per collision time, so energy
    /// gained in one short contact is caught as soon as it ends).
    pub(super) every: u64,
    /// The mechanical energy the run may hold: the first measurement, plus what inlets
    /// brought and what wraps and outlets moved, lowered by dissipation, J.
    pub(super) budget: f64,
    /// Energy that entered or left with this rank's particles since the last rebuild (wraps
    /// along gravity, outlets): exact, so the budget folds them (summed over the ranks) in an
    /// order that does not depend on the decomposition.
    pub(super) events: ExactSum,
    /// The energy scale the tolerance is a fraction of, J (see [`GuardConfig`]).
    pub(super) scale: f64,
    /// Whether the budget and scale were measured (at the first step).
    pub(super) ready: bool,
    /// The largest overlaps the checks saw since the solver was built (or restored: not
    /// part of a checkpoint, it changes nothing the run computes).
    pub(super) peaks: OverlapPeaks,
}

impl Guard {
    /// The guard of `config`, before the first measurement.
    ///
    /// # Errors
    /// [`SolverError::Config`] (key `guard`) for settings that cannot work.
    pub(super) fn new(config: &GuardConfig) -> Result<Self, SolverError> {
        let g = config;
        if !(g.max_overlap_fraction > 0.0 && g.energy_tolerance > 0.0 && g.check_interval > 0) {
            return Err(config_err(
                "guard",
                "max_overlap_fraction and energy_tolerance must be > 0, check_interval ≥ 1",
            ));
        }
        Ok(Self {
            config: *config,
            every: config.check_interval,
            budget: 0.0,
            events: ExactSum::new(),
            scale: 0.0,
            ready: false,
            peaks: OverlapPeaks::default(),
        })
    }

    /// Size the checks for time step `dt` and shortest collision time `t_c` ([`Guard::every`]).
    pub(super) fn size_checks(&mut self, dt: f64, t_c: f64) {
        self.every = if dt > 0.0 && t_c.is_finite() {
            let per_contact = (0.5 * t_c / dt).floor().max(1.0);
            self.config.check_interval.min(per_contact as u64)
        } else {
            self.config.check_interval
        };
    }
}

/// Energy and contact measurements (guard and statistics).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Measure {
    pub(super) kinetic: f64,
    /// Kinetic energy in the frame of the walls, or with no walls in the centre-of-mass frame,
    /// KE − |Σ m v|²/(2 Σ m): what collisions can exchange (a translating pair's common
    /// motion cannot hide a gain in their rebound).
    pub(super) internal_kinetic: f64,
    pub(super) potential: f64,
    pub(super) elastic: f64,
    pub(super) contacts: usize,
    pub(super) max_ratio: f64,
    /// The largest particle–particle overlap / smaller diameter.
    pub(super) max_pair: f64,
    /// The largest particle–wall overlap / diameter.
    pub(super) max_wall: f64,
    /// Global ids of the worst pair (u64::MAX for a wall); None when this rank does not
    /// hold it.
    pub(super) worst: Option<(u64, u64)>,
}

#[derive(Debug, Clone, Default)]
pub(super) struct Part {
    el: ExactSum,
    contacts: usize,
    max_ratio: f64,
    worst: (u64, u64),
    max_pair: f64,
    max_wall: f64,
}

impl Part {
    pub(super) fn merge(mut self, o: Part) -> Part {
        self.el.merge(&o.el);
        self.contacts += o.contacts;
        self.max_pair = self.max_pair.max(o.max_pair);
        self.max_wall = self.max_wall.max(o.max_wall);
        if o.max_ratio > self.max_ratio {
            self.max_ratio = o.max_ratio;
            self.worst = o.worst;
        }
        self
    }
}

/// The exact per-particle sums of a measurement: kinetic, potential, momentum (3), mass.
#[derive(Debug, Clone, Default)]
struct Sums {
    ke: ExactSum,
    pe: ExactSum,
    mom: [ExactSum; 3],
    mass: ExactSum,
}

impl Sums {
    fn merge(mut self, o: &Sums) -> Sums {
        self.ke.merge(&o.ke);
        self.pe.merge(&o.pe);
        for k in 0..3 {
            self.mom[k].merge(&o.mom[k]);
        }
        self.mass.merge(&o.mass);
        self
    }
}

/// Fixed chunk for deterministic reductions (sums do not depend on the thread count).
pub(super) const CHUNK: usize = 2048;

impl Solver {
    /// At the first step: the energy budget and scale from the state as it is.
    pub(super) fn open_energy_budget(&mut self) {
        let m = self.measure();
        self.guard.budget += m.kinetic + m.potential + m.elastic;
        let mut fall = ExactSum::new();
        let g = self.gravity.norm();
        fall.extend(self.mass.iter().zip(&self.diameter).map(|(m, d)| m * g * d));
        let fall = self.global_sum(&fall);
        self.guard.scale = self
            .guard
            .scale
            .max(m.internal_kinetic + m.elastic)
            .max(fall)
            .max(1e-300);
        self.guard.ready = true;
    }

    /// After a step: the configured check when due, or an extra one (see [`Guard::every`]).
    pub(super) fn check_guard_if_due(&mut self) -> Result<(), SolverError> {
        if self.step.is_multiple_of(self.guard.config.check_interval) {
            self.check_guard(false)?;
        } else if self.step.is_multiple_of(self.guard.every) {
            self.check_guard(true)?;
        }
        Ok(())
    }

    /// The energy that came or went with this rank's particles since the last rebuild,
    /// summed over the ranks, into the guard's budget.
    pub(super) fn fold_energy_events(&mut self) {
        let e = std::mem::take(&mut self.guard.events);
        let v = self.global_sum(&e);
        if v != 0.0 {
            self.guard.budget += v;
        }
    }

    pub(super) fn unstable(
        &self,
        what: String,
        ids: Vec<u64>,
        cause: &str,
        limit: Option<GuardLimit>,
    ) -> SolverError {
        SolverError::Unstable {
            step: self.step,
            time: self.time,
            what,
            ids,
            cause: cause.to_owned(),
            limit,
        }
    }

    /// The guard's settings.
    pub fn guard_config(&self) -> GuardConfig {
        self.guard.config
    }

    /// The largest overlaps the guard's checks saw (pair and wall), over every rank.
    pub fn overlap_peaks(&self) -> OverlapPeaks {
        self.guard.peaks
    }

    /// `extra`: a check between the configured ones (short contacts, see `Guard::every`):
    /// overlap is checked, energy only while almost nothing is compressed (between contacts,
    /// where no shadow-energy oscillation hides a gain).
    pub(super) fn check_guard(&mut self, extra: bool) -> Result<(), SolverError> {
        let m = self.measure();
        let at = |ratio| OverlapPeak {
            ratio,
            step: self.step,
            time: self.time,
        };
        if m.max_pair > self.guard.peaks.pair.ratio {
            self.guard.peaks.pair = at(m.max_pair);
        }
        if m.max_wall > self.guard.peaks.wall.ratio {
            self.guard.peaks.wall = at(m.max_wall);
        }
        if m.max_ratio > self.guard.config.max_overlap_fraction {
            // The rank that holds the worst contact names it; the others name none.
            let (a, b) = m.worst.unwrap_or((u64::MAX, u64::MAX));
            let ids: Vec<u64> = [a, b].into_iter().filter(|&i| i != u64::MAX).collect();
            return Err(self.unstable(
                format!(
                    "overlap {:.3} of the smaller diameter exceeds the limit {}{}",
                    m.max_ratio,
                    self.guard.config.max_overlap_fraction,
                    if a != u64::MAX && b == u64::MAX { " (particle–wall)" } else { "" }
                ),
                ids,
                "contacts too soft for the impact speeds (raise kn / E), time step too large, or particles \
                 injected overlapping",
                Some(GuardLimit::MaxOverlap),
            ));
        }
        if extra && m.elastic > 1e-3 * self.guard.scale {
            return Ok(());
        }
        // A moving wall or surface works on the particles: no energy budget holds. The
        // overlap check above still catches a blow-up.
        // Nor does the cohesion's attraction, whose potential energy is not measured.
        if self.walls.any_kinematics() || self.spec.cohesion != CohesionModel::None {
            return Ok(());
        }
        let e = m.kinetic + m.potential + m.elastic;
        self.guard.scale = self.guard.scale.max(m.internal_kinetic + m.elastic);
        let growth = e - self.guard.budget;
        // Inside contacts a symplectic step's energy oscillates by about ω dt √(E_el E) (the
        // shadow-energy term ½dt·F·v); allowing for it keeps the guard from tripping on that
        // bounded oscillation while it still catches growth once the contacts release. ω is
        // that of the stiffest pair, ×√3 for a sphere pressed by three neighbours or walls.
        let w_dt = std::f64::consts::PI * (self.dt / self.t_c) * 3f64.sqrt();
        let allow = self.guard.config.energy_tolerance * self.guard.scale
            + 2.0 * w_dt * (m.elastic.max(0.0) * self.guard.scale).sqrt();
        if !(growth <= allow) {
            // The fastest particle is the likeliest culprit (the fastest of this rank's).
            let (k, _) = self.vel.iter().enumerate().fold((0, -1.0), |b, (k, v)| {
                if v.norm_squared() > b.1 {
                    (k, v.norm_squared())
                } else {
                    b
                }
            });
            let culprit: Vec<u64> = self.id.get(k).copied().into_iter().collect();
            return Err(self.unstable(
                format!(
                    "mechanical energy grew by {growth:e} J with no source ({:.1} % of the energy scale {:e} J); \
                     dt/t_c = {:.3}",
                    100.0 * growth / self.guard.scale,
                    self.guard.scale,
                    self.dt / self.t_c
                ),
                culprit,
                "time step too large for the stiffest contact",
                Some(GuardLimit::EnergyTolerance),
            ));
        }
        // Dissipation lowers the budget: energy lost is not allowed to come back.
        if e < self.guard.budget {
            self.guard.budget = e;
        }
        Ok(())
    }

    pub(super) fn measure(&self) -> Measure {
        let spec = self.spec;
        spec.dispatch(MeasureVisitor { s: self })
    }

    /// Statistics of the current state.
    pub fn stats(&self) -> StepStats {
        let pool = Arc::clone(&self.pool);
        let m = pool.install(|| self.measure());
        let (t0, s0) = self.stats_clock;
        let steps = self.step.saturating_sub(s0);
        StepStats {
            step: self.step,
            time: self.time,
            particles: self.global_len(),
            kinetic_energy: m.kinetic,
            contacts: m.contacts,
            max_overlap_ratio: m.max_ratio,
            dt: self.dt,
            wall_seconds_per_step: if steps > 0 {
                t0.elapsed().as_secs_f64() / steps as f64
            } else {
                0.0
            },
        }
    }

    /// Total mechanical energy (kinetic + gravitational potential + elastic), J.
    pub fn mechanical_energy(&self) -> f64 {
        let pool = Arc::clone(&self.pool);
        let m = pool.install(|| self.measure());
        m.kinetic + m.potential + m.elastic
    }

    /// Kinetic energy (translation + rotation), J.
    pub fn kinetic_energy(&self) -> f64 {
        let pool = Arc::clone(&self.pool);
        pool.install(|| self.measure().kinetic)
    }
}

pub(super) struct MeasureVisitor<'a> {
    s: &'a Solver,
}

impl LawVisitor for MeasureVisitor<'_> {
    type Output = Measure;
    fn visit<N: NormalModel, T: TangentialModel>(self, nm: N, tm: T) -> Measure {
        measure::<N, T>(self.s, &nm, &tm)
    }
}

pub(super) fn measure<N: NormalModel, T: TangentialModel>(s: &Solver, nm: &N, tm: &T) -> Measure {
    let n = s.len();
    let np = s.lists.pairs.pj.len();
    let rot = s.rotation;
    let nchunks = np.div_ceil(CHUNK);
    let pair_parts: Vec<Part> = (0..nchunks)
        .into_par_iter()
        .map(|c| {
            let mut part = Part::default();
            for p in c * CHUNK..((c + 1) * CHUNK).min(np) {
                let i = s.lists.pairs.pi[p] as usize;
                let j = s.lists.pairs.pj[p] as usize;
                if i >= n {
                    // A ghost's pair: counted from the side where the owner is owned.
                    continue;
                }
                let (qi, qj) = (&s.kp[i], &s.kp[j]);
                let sep = separation(qi, qj);
                // Apart (most listed pairs): nothing more to read.
                if sep.1 >= (qi[3] + qj[3]) * (qi[3] + qj[3]) {
                    continue;
                }
                let (ki, kj) = (&s.kin[i], &s.kin[j]);
                if let Some((g, _, _)) =
                    pair_geometry(s, (qi[3], qj[3]), ki, kj, sep, rot, false, 0.0)
                {
                    let pp = pair_params(s, ki, kj);
                    part.contacts += 1;
                    part.el.add(nm.energy(pp, g.overlap, g.r_eff));
                    if T::HISTORY && !s.springs.xi.is_empty() {
                        part.el.add(tm.energy(pp, &g, &s.springs.xi[p]));
                    }
                    // Diameters as twice the packed radii (exact), ghosts' included.
                    let ratio = g.overlap / (2.0 * qi[3]).min(2.0 * qj[3]);
                    part.max_pair = part.max_pair.max(ratio);
                    if ratio > part.max_ratio {
                        part.max_ratio = ratio;
                        part.worst = (s.id[i], s.id_of(j));
                    }
                }
            }
            part
        })
        .collect();
    let pchunks = n.div_ceil(CHUNK);
    let particle_parts: Vec<(Sums, Part)> = (0..pchunks)
        .into_par_iter()
        .map_init(
            || (Vec::<RawBuf>::new(), Vec::<WallContact>::new()),
            |(raw, wcs), c| {
                let (mut sums, mut part) = (Sums::default(), Part::default());
                for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                    let m = s.mass[i];
                    sums.ke.add(0.5 * m * s.vel[i].norm_squared());
                    let mv = s.vel[i] * m;
                    for k in 0..3 {
                        sums.mom[k].add(mv[k]);
                    }
                    sums.mass.add(m);
                    if rot || s.has_spin {
                        sums.ke
                            .add(0.5 / s.inv_inertia[i] * s.omega[i].norm_squared());
                    }
                    sums.pe.add(-(m * s.gravity.dot(&s.pos[i])));
                    let (ws, we) = (s.walls.start[i] as usize, s.walls.start[i + 1] as usize);
                    if ws < we {
                        s.walls
                            .contacts(s.pos[i], s.radius[i], ws, we, 0.0, raw, wcs);
                        let pw = &s.table.pw[s.phase1[i] as usize - 1];
                        for wc in wcs.iter() {
                            part.contacts += 1;
                            // A rigid group's sphere: the two phases' pair and radii.
                            let (pe, re) = match &wc.sphere {
                                None => (pw, s.radius[i]),
                                Some(sc) => (
                                    &s.table.pp[(s.phase1[i] as usize - 1) * s.table.n
                                        + sc.phase as usize],
                                    sc.r_eff,
                                ),
                            };
                            part.el.add(nm.energy(pe, wc.overlap, re));
                            let ratio = wc.overlap / s.diameter[i];
                            part.max_wall = part.max_wall.max(ratio);
                            if ratio > part.max_ratio {
                                part.max_ratio = ratio;
                                part.worst = (s.id[i], u64::MAX);
                            }
                        }
                        if T::HISTORY {
                            for h in &s.walls.hist[i] {
                                let g = ContactGeometry {
                                    normal: Vec3::zeros(),
                                    overlap: 0.0,
                                    r_eff: s.radius[i],
                                    m_eff: m,
                                    v_n: 0.0,
                                    v_t: Vec3::zeros(),
                                    dt: 0.0,
                                };
                                // Linear springs only; Mindlin's stiffness needs the overlap,
                                // which a wall spring does not store (a lower bound then).
                                part.el.add(tm.energy(pw, &g, &h.h.xi));
                            }
                        }
                    }
                }
                (sums, part)
            },
        )
        .collect();
    let mut m = Measure::default();
    let mut part = Part::default();
    for p in pair_parts {
        part = part.merge(p);
    }
    let mut sums = Sums::default();
    for (ps, p) in particle_parts {
        sums = sums.merge(&ps);
        part = part.merge(p);
    }
    // Over the ranks: the exact sums' limbs, the counts, the largest overlap.
    let mut wire: Vec<i64> = Vec::new();
    for e in [
        &sums.ke,
        &sums.pe,
        &sums.mom[0],
        &sums.mom[1],
        &sums.mom[2],
        &sums.mass,
        &part.el,
    ] {
        wire.extend(e.to_wire());
    }
    wire.push(part.contacts as i64);
    let mut top = [part.max_ratio, part.max_pair, part.max_wall];
    if let Some(d) = &s.domain {
        d.sum_i64(&mut wire);
        d.max_f64(&mut top);
    }
    let w = LIMBS + 1;
    let total = |k: usize| ExactSum::from_wire(&wire[k * w..(k + 1) * w]).value();
    m.kinetic = total(0);
    m.potential = total(1);
    let mom = Vec3::new(total(2), total(3), total(4));
    let mass = total(5);
    // Walls at rest set the frame; without walls, the centre of mass does.
    m.internal_kinetic = if !s.walls.is_empty() {
        m.kinetic
    } else if mass > 0.0 {
        (m.kinetic - 0.5 * mom.norm_squared() / mass).max(0.0)
    } else {
        0.0
    };
    m.elastic = total(6);
    m.contacts = wire[7 * w] as usize;
    m.max_ratio = top[0];
    m.max_pair = top[1];
    m.max_wall = top[2];
    m.worst = (part.max_ratio == top[0] && top[0] > 0.0).then_some(part.worst);
    m
}
