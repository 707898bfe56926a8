//! The solver: state, one step, the run loop, injection, the stability guard.

use std::collections::HashSet;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
use std::time::Instant;

use polydem_core::observer::{FrameView, Observer, StepStats};
use polydem_core::{ParticleTable, Vec3};
use rayon::prelude::*;

use crate::config::{IntegratorKind, SolverConfig, TimeStepRule};
use crate::contact::registry::{ContactSpec, LawVisitor, NormalKind, TangentialKind};
use crate::contact::{
    ContactGeometry, NormalModel, PairParams, RollingModel, TangentialModel, hertz_contact_time,
    lsd_contact_time,
};
use crate::error::{SolverError, config_err};
use crate::neighbor::{self, PairList};
use crate::params::{ParamTable, resolve};
use crate::timestep::stability_limit;
use crate::walls::{Plane, RawBuf, TriMesh, WallContact, mesh_contacts};

/// Capture and restore of the whole state (`checkpoint.rs`, beside this file).
#[path = "checkpoint.rs"]
pub(crate) mod checkpoint;

/// Per-contact springs (tangential and rolling).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct PairHist {
    xi: Vec3,
    roll: Vec3,
}

/// What the pair kernel reads of a particle, packed in one cache line (aligned, so a
/// partner's never straddles two): velocities at the force's time, mass, phase (0-based);
/// position and radius are in `kp`.
#[derive(Debug, Clone, Copy, Default)]
#[repr(align(64))]
struct Kin {
    v: Vec3,
    w: Vec3,
    m: f64,
    phase: u32,
}

/// What the partner of a pair receives: the force on the owner (the partner gets its
/// opposite) and the partner's torque, zeros while apart. It is stored in the pair's slot of
/// the reverse index (`PairList::rev_pos`), so each particle sums its shares as one contiguous
/// run, with no flag to test. Each slot is written only by its own pair, during the pair pass;
/// relaxed atomic moves (plain moves on x86) let owner blocks on any thread write those
/// scattered slots without `unsafe`, and the pass's join orders them before the sum reads.
#[derive(Debug, Default)]
struct PartnerOut([AtomicU64; 6]);

impl PartnerOut {
    #[inline(always)]
    fn set(&self, f: &Vec3, tj: &Vec3) {
        for (a, v) in self.0.iter().zip([f.x, f.y, f.z, tj.x, tj.y, tj.z]) {
            a.store(v.to_bits(), Relaxed);
        }
    }

    #[inline(always)]
    fn get(&self) -> (Vec3, Vec3) {
        let v = |k: usize| f64::from_bits(self.0[k].load(Relaxed));
        (Vec3::new(v(0), v(1), v(2)), Vec3::new(v(3), v(4), v(5)))
    }
}

/// A wall contact's springs, matched step to step by wall object and contact point.
#[derive(Debug, Clone, Copy)]
struct WallHist {
    obj: u32,
    point: Vec3,
    h: PairHist,
}

/// Something the solver wants the caller to know, without stopping.
#[derive(Debug, Clone, PartialEq)]
pub enum SolverWarning {
    /// A user time step above a tenth of the shortest collision time.
    LargeTimeStep {
        /// The step, s.
        dt: f64,
        /// Shortest collision time, s.
        t_c: f64,
    },
    /// A user time step above the stability limit, run anyway because it was forced.
    ForcedTimeStep {
        /// The step, s.
        dt: f64,
        /// Shortest collision time, s.
        t_c: f64,
    },
    /// Smaller particles arrived than the automatic time step was sized for; it shrank.
    TimeStepReduced {
        /// Old step, s.
        old: f64,
        /// New step, s.
        new: f64,
    },
}

impl std::fmt::Display for SolverWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SolverWarning::LargeTimeStep { dt, t_c } => {
                write!(
                    f,
                    "time step {dt:e} s is above t_c/10 ({:e} s): contacts are poorly resolved",
                    t_c / 10.0
                )
            }
            SolverWarning::ForcedTimeStep { dt, t_c } => {
                write!(
                    f,
                    "time step {dt:e} s is above the stability limit for t_c = {t_c:e} s; forced"
                )
            }
            SolverWarning::TimeStepReduced { old, new } => write!(
                f,
                "smaller particles arrived: time step reduced from {old:e} s to {new:e} s (declare the phase's \
                 min_diameter to size it from the start)"
            ),
        }
    }
}

/// Which parts of the model are active, for logs.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelSummary {
    /// Normal model keyword.
    pub normal: &'static str,
    /// Damping keyword.
    pub damping: &'static str,
    /// Tangential keyword actually used (`none` when every μ is 0).
    pub tangential: &'static str,
    /// Rolling keyword actually used.
    pub rolling: &'static str,
    /// Whether rotation is integrated.
    pub rotation: bool,
    /// Whether per-contact springs are kept.
    pub contact_history: bool,
    /// Integrator name.
    pub integrator: &'static str,
    /// Number of plane walls.
    pub planes: usize,
    /// Number of mesh walls and their triangles in total.
    pub meshes: usize,
    /// Total triangles over all meshes.
    pub mesh_triangles: usize,
    /// Threads of the solver's pool.
    pub threads: usize,
    /// Verlet skin, m.
    pub skin: f64,
    /// What was left out and why, in words.
    pub left_out: Vec<String>,
}

impl std::fmt::Display for ModelSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "contact {}/{} + {} + rolling {}; rotation {}; history {}; {}; {} planes, {} meshes ({} triangles); {} threads; skin {:e} m",
            self.normal,
            self.damping,
            self.tangential,
            self.rolling,
            if self.rotation { "on" } else { "off" },
            if self.contact_history { "on" } else { "off" },
            self.integrator,
            self.planes,
            self.meshes,
            self.mesh_triangles,
            self.threads,
            self.skin
        )?;
        for l in &self.left_out {
            write!(f, "; left out: {l}")?;
        }
        Ok(())
    }
}

/// Energy and contact measurements (guard and statistics).
#[derive(Debug, Clone, Copy, Default)]
struct Measure {
    kinetic: f64,
    /// Kinetic energy in the frame of the walls, or with no walls in the centre-of-mass frame,
    /// KE − |Σ m v|²/(2 Σ m): what collisions can exchange (a translating pair's common
    /// motion cannot hide a gain in their rebound).
    internal_kinetic: f64,
    potential: f64,
    elastic: f64,
    contacts: usize,
    max_ratio: f64,
    worst: (u32, u32), // particle indices; u32::MAX for a wall
}

#[derive(Debug, Clone, Copy, Default)]
struct Part {
    el: f64,
    contacts: usize,
    max_ratio: f64,
    worst: (u32, u32),
}

impl Part {
    fn merge(mut self, o: Part) -> Part {
        self.el += o.el;
        self.contacts += o.contacts;
        if o.max_ratio > self.max_ratio {
            self.max_ratio = o.max_ratio;
            self.worst = o.worst;
        }
        self
    }
}

/// Fixed chunk for deterministic reductions (sums do not depend on the thread count).
const CHUNK: usize = 2048;

/// The DEM solver. Build it with [`Solver::new`], step it with [`Solver::step`] or
/// [`Solver::run_until`].
pub struct Solver {
    spec: ContactSpec,
    table: ParamTable,
    gravity: Vec3,
    integrator: IntegratorKind,
    rule: TimeStepRule,
    hertz_v_ref: f64,
    guard: crate::config::GuardConfig,
    /// Steps between guard checks: the configured interval, or fewer when a contact lasts
    /// fewer than twice that many steps (at least two checks per collision time, so energy
    /// gained in one short contact is caught as soon as it ends).
    guard_every: u64,
    phases_density: Vec<f64>,
    phases_min_d: Vec<Option<f64>>,
    // particle state
    id: Vec<u64>,
    ids: HashSet<u64>,
    phase1: Vec<u32>,
    diameter: Vec<f64>,
    radius: Vec<f64>,
    mass: Vec<f64>,
    inv_mass: Vec<f64>,
    inv_inertia: Vec<f64>,
    pos: Vec<Vec3>,
    vel: Vec<Vec3>,
    omega: Vec<Vec3>,
    force: Vec<Vec3>,
    torque: Vec<Vec3>,
    has_spin: bool,
    // neighbours and walls
    list: PairList,
    /// Tangential springs per listed pair (empty without tangential history).
    pair_xi: Vec<Vec3>,
    /// Rolling springs per listed pair (empty without EPSD).
    pair_roll: Vec<Vec3>,
    /// The partners' shares, in reverse-index order (see [`PartnerOut`]).
    partner_out: Vec<PartnerOut>,
    pair_touch: Vec<u8>,
    kin: Vec<Kin>,
    /// Position and radius, packed: all a non-touching listed pair reads.
    kp: Vec<[f64; 4]>,
    /// Largest |v| in `kin` (bounds the dashpot reach of any pair).
    v_max: f64,
    x_build: Vec<Vec3>,
    /// Each particle's half-skin since the last rebuild (see `half_skins`).
    half_skin: Vec<f64>,
    /// The pair pass's look-ahead at the last force evaluation (the linear dashpot's dt·v_max,
    /// 0 for Hertz): a particle triggers a rebuild once it has moved more than its half-skin
    /// less this, so that no left-out pair can come within the look-ahead either (twice the
    /// half-look-ahead each of two particles needs: margin for v_max growing by a step).
    look_ahead: f64,
    skin: f64,
    skin_fixed: bool,
    wall_start: Vec<u32>,
    wall_obj: Vec<u32>,
    wall_tri: Vec<u32>,
    wall_hist: Vec<Vec<WallHist>>,
    planes: Vec<Plane>,
    meshes: Vec<TriMesh>,
    // run control
    pool: Arc<rayon::ThreadPool>,
    rotation: bool,
    history: bool,
    /// ½dt: contact velocities are taken at the force's time, v + ½dt·a_prev (`Kin`).
    v_pred: f64,
    dt: f64,
    t_c: f64,
    /// Smallest diameter per phase the current dt was sized for.
    dt_sized_for: Vec<f64>,
    time: f64,
    step: u64,
    next_frame: Option<f64>,
    need_rebuild: bool,
    /// Closing distance left before a particle added since the last rebuild (it has no pairs
    /// listed yet) could touch anything: infinite when none is pending. Every step removes
    /// twice the largest displacement; the list is rebuilt before it runs out.
    pending_gap: f64,
    forces_valid: bool,
    energy_budget: f64,
    energy_scale: f64,
    energy_ready: bool,
    rebuilds: u64,
    /// Steps between spatial sorts (0: never) and the step of the last one (None: not yet).
    sort_every: u64,
    last_sort: Option<u64>,
    warnings: Vec<SolverWarning>,
    summary: ModelSummary,
    stats_clock: (Instant, u64),
}

impl std::fmt::Debug for Solver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Solver")
            .field("particles", &self.id.len())
            .field("time", &self.time)
            .field("step", &self.step)
            .field("dt", &self.dt)
            .field("summary", &self.summary)
            .finish_non_exhaustive()
    }
}

fn sphere_mass(rho: f64, d: f64) -> f64 {
    rho * std::f64::consts::PI / 6.0 * d * d * d
}

impl Solver {
    /// Build a solver from a configuration and the initial particles (may be empty).
    ///
    /// # Errors
    /// [`SolverError::Config`] for an invalid configuration, [`SolverError::Particle`] for an
    /// unusable particle, [`SolverError::Mesh`] for an unusable mesh,
    /// [`SolverError::TimeStepTooLarge`] for a user dt above the stability limit (not forced),
    /// [`SolverError::ThreadPool`].
    pub fn new(cfg: &SolverConfig, particles: &ParticleTable) -> Result<Self, SolverError> {
        let c = &cfg.contact;
        let mut spec =
            ContactSpec::from_keywords(&c.normal, &c.damping, &c.tangential, &c.rolling)?;
        let table = resolve(cfg, &spec)?;
        let mut left_out = Vec::new();
        let any_mu = table.pp.iter().chain(&table.pw).any(|p| p.mu > 0.0);
        let any_mur = table.pp.iter().chain(&table.pw).any(|p| p.mu_roll > 0.0);
        if spec.tangential != TangentialKind::None && !any_mu {
            spec.tangential = TangentialKind::None;
            left_out.push("tangential springs (every friction coefficient is 0)".to_owned());
        }
        if spec.rolling != RollingModel::None && !any_mur {
            spec.rolling = RollingModel::None;
            left_out.push("rolling resistance (every rolling coefficient is 0)".to_owned());
        }
        let rotation =
            spec.tangential != TangentialKind::None || spec.rolling != RollingModel::None;
        if !rotation {
            left_out.push("rotation (no torque can arise)".to_owned());
        }
        let history = spec.tangential != TangentialKind::None || spec.rolling.has_history();
        if !cfg.gravity.iter().all(|g| g.is_finite()) {
            return Err(config_err("gravity", "must be finite"));
        }
        let threads = cfg.threads.max(1);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| SolverError::ThreadPool {
                threads,
                reason: e.to_string(),
            })?;
        let mut planes = Vec::new();
        for (k, p) in cfg.planes.iter().enumerate() {
            planes.push(Plane::new(p).ok_or_else(|| {
                config_err(
                    format!("planes[{k}]"),
                    "needs a finite point and a non-zero normal",
                )
            })?);
        }
        let mut meshes = Vec::new();
        for (k, m) in cfg.meshes.iter().enumerate() {
            meshes
                .push(TriMesh::new(m).map_err(|problem| SolverError::Mesh { index: k, problem })?);
        }
        let g = &cfg.guard;
        if !(g.max_overlap_fraction > 0.0 && g.energy_tolerance > 0.0 && g.check_interval > 0) {
            return Err(config_err(
                "guard",
                "max_overlap_fraction and energy_tolerance must be > 0, check_interval ≥ 1",
            ));
        }
        if let Some(s) = cfg.skin
            && !(s.is_finite() && s > 0.0)
        {
            return Err(config_err("skin", format!("must be > 0 m (got {s})")));
        }
        let (n_, d_, t_, r_) = spec.names();
        let summary = ModelSummary {
            normal: n_,
            damping: d_,
            tangential: t_,
            rolling: r_,
            rotation,
            contact_history: history,
            integrator: cfg.integrator.name(),
            planes: planes.len(),
            meshes: meshes.len(),
            mesh_triangles: meshes.iter().map(|m| m.tris.len()).sum(),
            threads,
            skin: 0.0,
            left_out,
        };
        let mut s = Solver {
            spec,
            table,
            gravity: cfg.gravity,
            integrator: cfg.integrator,
            rule: cfg.time_step,
            hertz_v_ref: cfg.hertz_reference_speed.unwrap_or(0.0),
            guard: cfg.guard,
            guard_every: cfg.guard.check_interval,
            phases_density: cfg.phases.iter().map(|p| p.density).collect(),
            phases_min_d: cfg.phases.iter().map(|p| p.min_diameter).collect(),
            id: Vec::new(),
            ids: HashSet::new(),
            phase1: Vec::new(),
            diameter: Vec::new(),
            radius: Vec::new(),
            mass: Vec::new(),
            inv_mass: Vec::new(),
            inv_inertia: Vec::new(),
            pos: Vec::new(),
            vel: Vec::new(),
            omega: Vec::new(),
            force: Vec::new(),
            torque: Vec::new(),
            has_spin: false,
            list: PairList::default(),
            pair_xi: Vec::new(),
            pair_roll: Vec::new(),
            partner_out: Vec::new(),
            pair_touch: Vec::new(),
            kin: Vec::new(),
            kp: Vec::new(),
            v_max: 0.0,
            x_build: Vec::new(),
            half_skin: Vec::new(),
            look_ahead: 0.0,
            skin: cfg.skin.unwrap_or(0.0),
            skin_fixed: cfg.skin.is_some(),
            wall_start: vec![0],
            wall_obj: Vec::new(),
            wall_tri: Vec::new(),
            wall_hist: Vec::new(),
            planes,
            meshes,
            pool: Arc::new(pool),
            rotation,
            history,
            v_pred: 0.0,
            dt: 0.0,
            t_c: f64::INFINITY,
            dt_sized_for: vec![f64::INFINITY; cfg.phases.len()],
            time: 0.0,
            step: 0,
            next_frame: None,
            need_rebuild: true,
            pending_gap: f64::INFINITY,
            forces_valid: false,
            energy_budget: 0.0,
            energy_scale: 0.0,
            energy_ready: false,
            rebuilds: 0,
            sort_every: cfg.sort_every,
            last_sort: None,
            warnings: Vec::new(),
            summary,
            stats_clock: (Instant::now(), 0),
        };
        s.append(particles)?;
        if cfg.hertz_reference_speed.is_none() {
            // Two particles at the top speed can meet head on: twice the speed.
            let vmax = s.vel.iter().map(|v| v.norm()).fold(0.0, f64::max);
            s.hertz_v_ref = 2.0 * vmax.max(1.0);
        } else if !(s.hertz_v_ref.is_finite() && s.hertz_v_ref > 0.0) {
            return Err(config_err("hertz_reference_speed", "must be > 0 m/s"));
        }
        s.set_time_step(true)?;
        let pool = Arc::clone(&s.pool);
        let sort = s.sort_every > 0;
        pool.install(|| s.rebuild(sort));
        Ok(s)
    }

    /// Validate and append particles (no rebuild yet).
    fn append(&mut self, t: &ParticleTable) -> Result<(f64, f64), SolverError> {
        let n_ph = self.phases_density.len();
        let mut e_new = (0.0, 0.0);
        for k in 0..t.len() {
            let id = t.id[k];
            let bad = |problem: String| SolverError::Particle {
                id,
                row: k,
                problem,
            };
            let ph = t.phase[k];
            if ph == 0 || ph as usize > n_ph {
                return Err(bad(format!("phase {ph} is not configured (1..={n_ph})")));
            }
            let d = t.d[k];
            if !(d.is_finite() && d > 0.0) {
                return Err(bad(format!("diameter {d} must be finite and > 0")));
            }
            let p = Vec3::new(t.x[k], t.y[k], t.z[k]);
            let v = Vec3::new(t.vx[k], t.vy[k], t.vz[k]);
            let w = t
                .spin
                .as_ref()
                .map_or(Vec3::zeros(), |s| Vec3::new(s[0][k], s[1][k], s[2][k]));
            if !(p
                .iter()
                .chain(v.iter())
                .chain(w.iter())
                .all(|x| x.is_finite()))
            {
                return Err(bad("position, velocity and spin must be finite".into()));
            }
            if self.ids.contains(&id) {
                return Err(bad("duplicate id".into()));
            }
            // Only new ids are inserted: an error leaves the state unchanged below.
            let _ = p;
        }
        for k in 0..t.len() {
            if !self.ids.insert(t.id[k]) {
                // Duplicate inside `t` itself.
                for j in 0..k {
                    self.ids.remove(&t.id[j]);
                }
                return Err(SolverError::Particle {
                    id: t.id[k],
                    row: k,
                    problem: "duplicate id".into(),
                });
            }
        }
        for k in 0..t.len() {
            let ph = t.phase[k] as usize - 1;
            let d = t.d[k];
            let m = sphere_mass(self.phases_density[ph], d);
            let r = 0.5 * d;
            let p = Vec3::new(t.x[k], t.y[k], t.z[k]);
            let v = Vec3::new(t.vx[k], t.vy[k], t.vz[k]);
            let w = t
                .spin
                .as_ref()
                .map_or(Vec3::zeros(), |s| Vec3::new(s[0][k], s[1][k], s[2][k]));
            if w != Vec3::zeros() {
                self.has_spin = true;
            }
            e_new.0 += 0.5 * m * v.norm_squared() + 0.2 * m * r * r * w.norm_squared();
            e_new.1 += -m * self.gravity.dot(&p);
            self.id.push(t.id[k]);
            self.phase1.push(t.phase[k]);
            self.diameter.push(d);
            self.radius.push(r);
            self.mass.push(m);
            self.inv_mass.push(1.0 / m);
            self.inv_inertia.push(1.0 / (0.4 * m * r * r));
            self.pos.push(p);
            self.vel.push(v);
            self.omega.push(w);
            self.force.push(Vec3::zeros());
            self.torque.push(Vec3::zeros());
            self.wall_hist.push(Vec::new());
        }
        if !t.is_empty() {
            self.need_rebuild = true;
            self.forces_valid = false;
        }
        Ok(e_new)
    }

    /// Smallest diameter per phase that can occur (present or declared).
    fn min_diameters(&self) -> Vec<f64> {
        let mut m: Vec<f64> = self
            .phases_min_d
            .iter()
            .map(|d| d.unwrap_or(f64::INFINITY))
            .collect();
        for (ph, d) in self.phase1.iter().zip(&self.diameter) {
            let s = &mut m[*ph as usize - 1];
            *s = s.min(*d);
        }
        m
    }

    /// Shortest collision time over the pairs that can occur, walls included, s.
    #[allow(clippy::needless_range_loop)]
    fn shortest_collision_time(&self, dmin: &[f64]) -> f64 {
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

    fn set_time_step(&mut self, initial: bool) -> Result<(), SolverError> {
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

    /// Add particles mid-run (mass inlets). Ids must be new. Neighbour structures grow and
    /// are rebuilt before the next step; a bigger diameter than any before is handled (the
    /// search reach follows the largest diameter present). If a particle is smaller than the
    /// automatic time step was sized for, the step shrinks and a warning is recorded.
    ///
    /// # Errors
    /// [`SolverError::Particle`] (nothing is added then), or
    /// [`SolverError::TimeStepTooLarge`] when a user dt is now above the stability limit.
    pub fn add_particles(&mut self, t: &ParticleTable) -> Result<(), SolverError> {
        let n_old = self.len();
        // The current lists can take the new particles unless a rebuild was due anyway or
        // the new time step changes the skin.
        let (listed, skin) = (!self.need_rebuild, self.skin);
        let (ke, pe) = self.append(t)?;
        self.energy_budget += ke + pe;
        self.energy_scale = self.energy_scale.max(ke + self.fall_scale(t));
        let dmin = self.min_diameters();
        if dmin.iter().zip(&self.dt_sized_for).any(|(a, b)| a < b) {
            self.set_time_step(false)?;
        }
        if listed && self.skin == skin && self.insert_pending(n_old) {
            return Ok(());
        }
        let pool = Arc::clone(&self.pool);
        pool.install(|| self.rebuild(false));
        Ok(())
    }

    /// Take particles `n_old..` into the current lists without a rebuild, when each is clear
    /// of every other particle: they get their wall candidates now and no pairs, and the
    /// smallest clearance becomes the closing distance [`Solver::step`] may use up before it
    /// rebuilds (pairs close at most at twice the largest speed). False when some particle is
    /// not clear (a full rebuild is needed).
    fn insert_pending(&mut self, n_old: usize) -> bool {
        let n = self.len();
        let gap = (n_old..n).fold(self.pending_gap, |g, k| {
            g.min(self.clearance(&self.pos[k], self.radius[k], k))
        });
        if !(gap > 0.0) {
            return false;
        }
        self.pending_gap = gap;
        let last = *self.list.start.last().unwrap_or(&0);
        let last_rev = *self.list.rev_start.last().unwrap_or(&0);
        let mut buf = Vec::new();
        for k in n_old..n {
            self.list.start.push(last);
            self.list.rev_start.push(last_rev);
            self.x_build.push(self.pos[k]);
            let h = 0.5 * self.skin;
            self.half_skin.push(h);
            for (o, t) in self.walls_near(&self.pos[k], self.radius[k], h, &mut buf) {
                self.wall_obj.push(o);
                self.wall_tri.push(t);
            }
            self.wall_start.push(self.wall_obj.len() as u32);
        }
        self.need_rebuild = false;
        true
    }

    /// Planes and mesh triangles within r + 2h of a sphere at `p` with half-skin `h`.
    fn walls_near(&self, p: &Vec3, r: f64, h: f64, buf: &mut Vec<u32>) -> Vec<(u32, u32)> {
        let skin = 2.0 * h;
        let np = self.planes.len() as u32;
        let mut out = Vec::new();
        for (k, pl) in self.planes.iter().enumerate() {
            if pl.signed_distance(p) < r + skin {
                out.push((k as u32, 0));
            }
        }
        for (m, mesh) in self.meshes.iter().enumerate() {
            mesh.triangles_within(p, r + skin, buf);
            out.extend(buf.iter().map(|&t| (np + m as u32, t)));
        }
        out
    }

    fn fall_scale(&self, t: &ParticleTable) -> f64 {
        let g = self.gravity.norm();
        (0..t.len())
            .map(|k| sphere_mass(self.phases_density[t.phase[k] as usize - 1], t.d[k]) * g * t.d[k])
            .sum()
    }

    /// Whether a sphere of radius `r` centred at `p` overlaps no particle and no wall.
    pub fn has_room(&self, p: &Vec3, r: f64) -> bool {
        if !(self.clearance(p, r, self.len()) >= 0.0) {
            return false;
        }
        if self.planes.iter().any(|pl| pl.signed_distance(p) < r) {
            return false;
        }
        let mut buf = Vec::new();
        for m in &self.meshes {
            m.triangles_within(p, r, &mut buf);
            if !buf.is_empty() {
                return false;
            }
        }
        true
    }

    /// Smallest surface gap between a sphere (centre `p`, radius `r`) and the first `upto`
    /// particles, m (negative when overlapping; infinite when there are none).
    fn clearance(&self, p: &Vec3, r: f64, upto: usize) -> f64 {
        self.pos[..upto]
            .iter()
            .zip(&self.radius)
            .map(|(q, rq)| (q - p).norm() - r - rq)
            .fold(f64::INFINITY, f64::min)
    }

    /// Current time step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// Shortest collision time over the pairs that can occur (walls included), s.
    pub fn collision_time(&self) -> f64 {
        self.t_c
    }
    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.id.len()
    }
    /// True without particles.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }
    /// Neighbour-list rebuilds so far.
    pub fn rebuilds(&self) -> u64 {
        self.rebuilds
    }
    /// Pairs in the Verlet list (touching or within the skin).
    pub fn listed_pairs(&self) -> usize {
        self.list.pj.len()
    }
    /// Warnings recorded so far.
    pub fn warnings(&self) -> &[SolverWarning] {
        &self.warnings
    }
    /// The active model.
    pub fn model_summary(&self) -> &ModelSummary {
        &self.summary
    }
    /// Ids, in the solver's order: the per-particle accessors below index the same way. It is
    /// the input's order (added particles last) unless `SolverConfig::sort_every` renumbers
    /// the particles spatially.
    pub fn ids(&self) -> &[u64] {
        &self.id
    }
    /// Positions, m.
    pub fn positions(&self) -> &[Vec3] {
        &self.pos
    }
    /// Velocities, m/s.
    pub fn velocities(&self) -> &[Vec3] {
        &self.vel
    }
    /// Angular velocities, rad/s.
    pub fn angular_velocities(&self) -> &[Vec3] {
        &self.omega
    }
    /// Diameters, m.
    pub fn diameters(&self) -> &[f64] {
        &self.diameter
    }
    /// Total force on each particle from the last force evaluation (gravity included), N.
    pub fn forces(&self) -> &[Vec3] {
        &self.force
    }

    /// Compute the forces of the current state now (without stepping), e.g. to read
    /// [`Solver::forces`] or report statistics before the first step.
    pub fn refresh_forces(&mut self) {
        let pool = Arc::clone(&self.pool);
        pool.install(|| self.compute_forces());
    }

    /// Rebuild the neighbour and wall-candidate lists now (benchmarks; the solver rebuilds
    /// by itself when needed).
    pub fn rebuild_neighbors(&mut self) {
        let pool = Arc::clone(&self.pool);
        pool.install(|| self.rebuild(false));
    }

    /// Wall candidates (planes and triangles within r + skin) of particle index `k`: only
    /// these are tested for contact, so particles away from walls never query them.
    pub fn wall_candidates(&self, k: usize) -> usize {
        (self.wall_start[k + 1] - self.wall_start[k]) as usize
    }

    /// Set the velocity of particle at index `k` (tests and scripted scenes).
    pub fn set_velocity(&mut self, k: usize, v: Vec3) {
        self.vel[k] = v;
        self.forces_valid = false;
    }

    /// Set the angular velocity of particle at index `k`.
    pub fn set_angular_velocity(&mut self, k: usize, w: Vec3) {
        self.omega[k] = w;
        self.forces_valid = false;
    }

    /// The particles as a table (spins included when rotation is integrated or was given).
    pub fn particles(&self) -> ParticleTable {
        let n = self.len();
        let mut t = ParticleTable {
            id: self.id.clone(),
            phase: self.phase1.clone(),
            d: self.diameter.clone(),
            x: self.pos.iter().map(|p| p.x).collect(),
            y: self.pos.iter().map(|p| p.y).collect(),
            z: self.pos.iter().map(|p| p.z).collect(),
            vx: self.vel.iter().map(|p| p.x).collect(),
            vy: self.vel.iter().map(|p| p.y).collect(),
            vz: self.vel.iter().map(|p| p.z).collect(),
            spin: None,
            extra: Default::default(),
        };
        if self.rotation || self.has_spin {
            t.spin = Some([0, 1, 2].map(|k| (0..n).map(|i| self.omega[i][k]).collect()));
        }
        t
    }

    /// The borrowed frame of the current state.
    pub fn frame(&self) -> FrameView<'_> {
        FrameView {
            time: self.time,
            step: self.step,
            ids: &self.id,
            phase: &self.phase1,
            diameter: &self.diameter,
            position: &self.pos,
            velocity: &self.vel,
            angular_velocity: (self.rotation || self.has_spin).then_some(&self.omega[..]),
        }
    }

    /// Half-skins for the next list: skin/2, widened for the particles faster than the 90th
    /// percentile speed v_q in proportion to their speed, up to 4× (h = skin/2 · clamp(|v|/v_q,
    /// 1, 4)). The list is rebuilt when any particle has moved more than its own half-skin, so
    /// with one skin the fastest few set the rebuild rate (the tutorial's inlet particles
    /// falling onto a bed at rest: one rebuild per 30 steps); with these, a particle at v_q
    /// and one at up to 4 v_q use up their skins at the same time. Which pairs are listed
    /// changes, not which touch: results are identical to a uniform skin's.
    fn half_skins(&self) -> Vec<f64> {
        let s0 = 0.5 * self.skin;
        let speed: Vec<f64> = self.vel.iter().map(|v| v.norm()).collect();
        let n = speed.len();
        if n < 10 {
            return vec![s0; n];
        }
        let mut order = speed.clone();
        let (_, &mut vq, _) = order.select_nth_unstable_by((9 * n) / 10, f64::total_cmp);
        if !(vq > 0.0 && vq.is_finite()) {
            return vec![s0; n];
        }
        // A NaN speed (caught by the guard) keeps skin/2.
        speed
            .iter()
            .map(|&v| {
                let f = v / vq;
                s0 * if f > 1.0 { f.min(4.0) } else { 1.0 }
            })
            .collect()
    }

    /// Renumber the particles in cell order, carrying every per-particle array along (the
    /// rest is rebuilt by [`Solver::rebuild`], which must follow). Returns each old index's
    /// new index, or None when the order is unchanged.
    fn sort_particles(&mut self) -> Option<Vec<u32>> {
        self.last_sort = Some(self.step);
        let order = neighbor::cell_order(&self.pos, &self.radius, 0.5 * self.skin);
        if order.iter().enumerate().all(|(k, &o)| o as usize == k) {
            return None;
        }
        fn permute<T: Default>(v: &mut Vec<T>, order: &[u32]) {
            let mut old = std::mem::take(v);
            *v = order
                .iter()
                .map(|&o| std::mem::take(&mut old[o as usize]))
                .collect();
        }
        permute(&mut self.id, &order);
        permute(&mut self.phase1, &order);
        permute(&mut self.diameter, &order);
        permute(&mut self.radius, &order);
        permute(&mut self.mass, &order);
        permute(&mut self.inv_mass, &order);
        permute(&mut self.inv_inertia, &order);
        permute(&mut self.pos, &order);
        permute(&mut self.vel, &order);
        permute(&mut self.omega, &order);
        permute(&mut self.force, &order);
        permute(&mut self.torque, &order);
        permute(&mut self.wall_hist, &order);
        // `kin`, `kp`, `x_build`, `half_skin` and the wall candidates are rewritten by the
        // rebuild; the springs are carried into its list.
        let mut new_of_old = vec![0u32; order.len()];
        for (k, &o) in order.iter().enumerate() {
            new_of_old[o as usize] = k as u32;
        }
        Some(new_of_old)
    }

    /// Rebuild the lists; with `sort`, renumber the particles in cell order first.
    fn rebuild(&mut self, sort: bool) {
        let renumbered = if sort { self.sort_particles() } else { None };
        self.half_skin = self.half_skins();
        let new = neighbor::build(&self.pos, &self.radius, &self.half_skin);
        let new_of_old =
            renumbered.unwrap_or_else(|| (0..self.pos.len() as u32).collect::<Vec<u32>>());
        let carry = |old: &[Vec3]| {
            neighbor::carry_history(&self.list, old, &new, &new_of_old, &self.radius)
        };
        if self.spec.tangential != TangentialKind::None {
            self.pair_xi = carry(&self.pair_xi);
            self.pair_xi.resize(new.pj.len(), Vec3::zeros());
        }
        if self.spec.rolling.has_history() {
            self.pair_roll = carry(&self.pair_roll);
            self.pair_roll.resize(new.pj.len(), Vec3::zeros());
        }
        self.list = new;
        self.partner_out.clear();
        self.partner_out
            .resize_with(self.list.pj.len(), PartnerOut::default);
        // `touch` also tells the pair pass which springs may be set (it reads a spring only
        // where the pair touched last step): mark the carried ones.
        self.pair_touch.clear();
        self.pair_touch.resize(self.list.pj.len(), 0);
        let set = |v: Option<&Vec3>| v.is_some_and(|v| *v != Vec3::zeros());
        for (k, t) in self.pair_touch.iter_mut().enumerate() {
            *t = u8::from(set(self.pair_xi.get(k)) || set(self.pair_roll.get(k)));
        }
        self.x_build.clone_from(&self.pos);
        // Wall candidates: planes and triangles within r + skin.
        let me: &Solver = self;
        let cands: Vec<Vec<(u32, u32)>> = self
            .pos
            .par_iter()
            .zip(self.radius.par_iter())
            .zip(self.half_skin.par_iter())
            .with_max_len(GRAIN)
            .map_init(Vec::new, |buf, ((p, r), h)| me.walls_near(p, *r, *h, buf))
            .collect();
        self.wall_start.clear();
        self.wall_start.push(0);
        self.wall_obj.clear();
        self.wall_tri.clear();
        for c in cands {
            for (o, t) in c {
                self.wall_obj.push(o);
                self.wall_tri.push(t);
            }
            self.wall_start.push(self.wall_obj.len() as u32);
        }
        self.need_rebuild = false;
        self.pending_gap = f64::INFINITY;
        self.rebuilds += 1;
        self.update_kin();
    }

    fn update_kin(&mut self) {
        let n = self.len();
        self.kin.resize(n, Kin::default());
        let c = self.v_pred;
        let (pos, vel, om, f, t) = (&self.pos, &self.vel, &self.omega, &self.force, &self.torque);
        let (r, m, im, ii, ph) = (
            &self.radius,
            &self.mass,
            &self.inv_mass,
            &self.inv_inertia,
            &self.phase1,
        );
        self.kp.resize(n, [0.0; 4]);
        self.v_max = self
            .kin
            .par_iter_mut()
            .zip(self.kp.par_iter_mut())
            .enumerate()
            .map(|(i, (k, q))| {
                *k = Kin {
                    v: vel[i] + f[i] * (c * im[i]),
                    w: om[i] + t[i] * (c * ii[i]),
                    m: m[i],
                    phase: ph[i] - 1,
                };
                *q = [pos[i].x, pos[i].y, pos[i].z, r[i]];
                k.v.norm_squared()
            })
            .reduce(|| 0.0, f64::max)
            .sqrt();
    }

    fn compute_forces(&mut self) {
        self.compute_forces_with(false, 0.0);
    }

    /// `kin_fresh`: the step's drift pass already wrote `kin`/`kp`; `kick`: velocity
    /// Verlet's second half-kick, applied with the new forces (0: none).
    fn compute_forces_with(&mut self, kin_fresh: bool, kick: f64) {
        if self.need_rebuild {
            // Sorts only here, inside a step: particles just added stay last until then.
            let sort = self.sort_every > 0
                && self
                    .last_sort
                    .is_none_or(|l| self.step >= l + self.sort_every);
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

    fn step_inner(&mut self) -> Result<(), SolverError> {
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
        self.kin.resize(self.pos.len(), Kin::default());
        self.kp.resize(self.pos.len(), [0.0; 4]);
        // One pass: kick, drift, and the packed copy the force kernel reads (`Kin`).
        let (excess, bad, v2max, drift2) = self
            .pos
            .par_iter_mut()
            .zip(self.vel.par_iter_mut())
            .zip(self.omega.par_iter_mut())
            .zip(self.kin.par_iter_mut())
            .zip(self.kp.par_iter_mut())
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

    fn unstable(&self, what: String, ids: Vec<u64>, cause: &str) -> SolverError {
        SolverError::Unstable {
            step: self.step,
            time: self.time,
            what,
            ids,
            cause: cause.to_owned(),
        }
    }

    /// `extra`: a check between the configured ones (short contacts, see `guard_every`):
    /// overlap is checked, energy only while almost nothing is compressed (between contacts,
    /// where no shadow-energy oscillation hides a gain).
    fn check_guard(&mut self, extra: bool) -> Result<(), SolverError> {
        let m = self.measure();
        if m.max_ratio > self.guard.max_overlap_fraction {
            let (a, b) = m.worst;
            let mut ids = vec![self.id[a as usize]];
            if b != u32::MAX {
                ids.push(self.id[b as usize]);
            }
            return Err(self.unstable(
                format!(
                    "overlap {:.3} of the smaller diameter exceeds the limit {}{}",
                    m.max_ratio,
                    self.guard.max_overlap_fraction,
                    if b == u32::MAX { " (particle–wall)" } else { "" }
                ),
                ids,
                "contacts too soft for the impact speeds (raise kn / E), time step too large, or particles \
                 injected overlapping",
            ));
        }
        if extra && m.elastic > 1e-3 * self.energy_scale {
            return Ok(());
        }
        let e = m.kinetic + m.potential + m.elastic;
        self.energy_scale = self.energy_scale.max(m.internal_kinetic + m.elastic);
        let growth = e - self.energy_budget;
        // Inside contacts a symplectic step's energy oscillates by about ω dt √(E_el E) (the
        // shadow-energy term ½dt·F·v); allowing for it keeps the guard from tripping on that
        // bounded oscillation while it still catches growth once the contacts release. ω is
        // that of the stiffest pair, ×√3 for a sphere pressed by three neighbours or walls.
        let w_dt = std::f64::consts::PI * (self.dt / self.t_c) * 3f64.sqrt();
        let allow = self.guard.energy_tolerance * self.energy_scale
            + 2.0 * w_dt * (m.elastic.max(0.0) * self.energy_scale).sqrt();
        if !(growth <= allow) {
            // The fastest particle is the likeliest culprit.
            let (k, _) = self.vel.iter().enumerate().fold((0, -1.0), |b, (k, v)| {
                if v.norm_squared() > b.1 {
                    (k, v.norm_squared())
                } else {
                    b
                }
            });
            return Err(self.unstable(
                format!(
                    "mechanical energy grew by {growth:e} J with no source ({:.1} % of the energy scale {:e} J); \
                     dt/t_c = {:.3}",
                    100.0 * growth / self.energy_scale,
                    self.energy_scale,
                    self.dt / self.t_c
                ),
                vec![self.id[k]],
                "time step too large for the stiffest contact",
            ));
        }
        // Dissipation lowers the budget: energy lost is not allowed to come back.
        if e < self.energy_budget {
            self.energy_budget = e;
        }
        Ok(())
    }

    fn measure(&self) -> Measure {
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
            particles: self.len(),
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

    fn report<O: Observer>(&mut self, observer: &mut O) -> Result<(), SolverError> {
        let st = self.stats();
        observer.on_frame(&self.frame())?;
        observer.on_stats(&st)?;
        self.stats_clock = (Instant::now(), self.step);
        Ok(())
    }
}

struct ForceVisitor<'a> {
    s: &'a mut Solver,
    kick: f64,
}

impl LawVisitor for ForceVisitor<'_> {
    type Output = ();
    fn visit<N: NormalModel, T: TangentialModel>(self, nm: N, tm: T) {
        forces::<N, T>(self.s, &nm, &tm, self.kick);
    }
}

struct MeasureVisitor<'a> {
    s: &'a Solver,
}

impl LawVisitor for MeasureVisitor<'_> {
    type Output = Measure;
    fn visit<N: NormalModel, T: TangentialModel>(self, nm: N, tm: T) -> Measure {
        measure::<N, T>(self.s, &nm, &tm)
    }
}

// Velocities at the time of the force being computed (`Kin::v`, `Kin::w`): both integrators
// hold a velocity half a step behind the positions when forces are evaluated (symplectic
// Euler's v is (x_n − x_{n−1})/dt; Verlet's is v_{n+1/2}); adding ½dt·a_prev removes that lag,
// which otherwise makes the dashpot's restitution wrong to first order in dt (13 % at e = 0.1,
// dt = t_c/50, measured).

/// Centre-to-centre vector from `i` to `j` and its squared length (from `kp`).
#[inline]
fn separation(qi: &[f64; 4], qj: &[f64; 4]) -> (Vec3, f64) {
    let d = Vec3::new(qj[0] - qi[0], qj[1] - qi[1], qj[2] - qi[2]);
    (d, d.norm_squared())
}

// The pair kernel's parts are `inline(always)`: left to LLVM, `pair_geometry` and the spring
// stayed out-of-line calls returning a 15-f64 struct through memory (11 % more instructions on
// the 10⁴ bed, callgrind; 9 % more wall time on the tutorial).

/// Geometry of a pair given its separation, or None when apart. With `margin`, pairs up to ½|v_rel| dt apart are
/// returned too (negative overlap), for the linear dashpot's start/end fraction.
#[inline(always)]
fn pair_geometry(
    s: &Solver,
    (ri, rj): (f64, f64),
    ki: &Kin,
    kj: &Kin,
    (d, dist2): (Vec3, f64),
    rot: bool,
    margin: bool,
) -> Option<(ContactGeometry, f64, f64)> {
    let rs = ri + rj;
    let mut v = ki.v - kj.v;
    let dist = dist2.sqrt();
    if dist == 0.0 {
        return None;
    }
    let overlap = rs - dist;
    // Apart by less than ½|v| dt (squares: no second square root).
    if overlap <= 0.0 && (!margin || overlap * overlap * 4.0 >= s.dt * s.dt * v.norm_squared()) {
        return None;
    }
    let inv = 1.0 / dist;
    let n = d * inv;
    let (mi, mj) = (ki.m, kj.m);
    let (mut ai, mut aj) = (ri, rj);
    if rot {
        ai = 0.5 * (dist2 + ri * ri - rj * rj) * inv;
        aj = dist - ai;
        v += (ki.w * ai + kj.w * aj).cross(&n);
    }
    let v_n = v.dot(&n);
    Some((
        ContactGeometry {
            normal: n,
            overlap,
            r_eff: ri * rj / rs,
            m_eff: mi * mj / (mi + mj),
            v_n,
            v_t: v - n * v_n,
            dt: s.dt,
        },
        ai,
        aj,
    ))
}

#[inline(always)]
fn pair_params<'a>(s: &'a Solver, ki: &Kin, kj: &Kin) -> &'a PairParams {
    let n = s.table.n;
    &s.table.pp[ki.phase as usize * n + kj.phase as usize]
}

/// Force on the owner, owner torque and partner torque of pair `p`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pair_kernel<N: NormalModel, T: TangentialModel>(
    s: &Solver,
    nm: &N,
    tm: &T,
    rolling: RollingModel,
    rot: bool,
    radii: (f64, f64),
    (ki, kj): (&Kin, &Kin),
    sep: (Vec3, f64),
    xi: &mut Vec3,
    roll: &mut Vec3,
) -> Option<(Vec3, Vec3, Vec3)> {
    let z = Vec3::zeros();
    // Apart: None (the caller resets the springs).
    let (g, ai, aj) = pair_geometry(s, radii, ki, kj, sep, rot, N::DASHPOT_JUMPS)?;
    let pp = pair_params(s, ki, kj);
    let nf = nm.force(pp, &g);
    let mut f = g.normal * (-nf.total);
    if g.overlap <= 0.0 {
        // Dashpot fraction only (about to touch or just parted): springs are kept.
        return Some((f, z, z));
    }
    let (mut ti, mut tj) = (z, z);
    if T::ACTIVE {
        let ft = tm.force(pp, &g, &nf, xi);
        f += ft;
        if rot {
            let c = g.normal.cross(&ft);
            ti = c * ai;
            tj = c * aj;
        }
    }
    if rolling != RollingModel::None && rot {
        let w_rel = ki.w - kj.w;
        let mr = rolling.torque(
            pp.mu_roll,
            g.r_eff,
            nf.total.abs(),
            nf.stiffness,
            &g.normal,
            &w_rel,
            g.dt,
            roll,
        );
        ti += mr;
        tj -= mr;
    }
    Some((f, ti, tj))
}

/// Owners per block of the pair pass (fixed, so results do not depend on the threads).
const BLOCK: usize = 256;

/// Largest run of particles one thread takes at a time in the per-particle passes (rayon's
/// default splitting leaves about four pieces for two threads, too few to even out a bed
/// beside free-falling particles).
const GRAIN: usize = 256;

/// Split `v` into consecutive slices of the lengths given by CSR offsets `start`.
fn split_by<'a, T>(mut v: &'a mut [T], start: &[u32]) -> Vec<&'a mut [T]> {
    let mut out = Vec::with_capacity(start.len().saturating_sub(1));
    for w in start.windows(2) {
        let (a, b) = std::mem::take(&mut v).split_at_mut((w[1] - w[0]) as usize);
        out.push(a);
        v = b;
    }
    out
}

/// Compute forces; with `kick > 0`, also advance v += kick·F/m (and ω) with the new forces
/// (the second half-kick of velocity Verlet, fused into the last pass).
fn forces<N: NormalModel, T: TangentialModel>(s: &mut Solver, nm: &N, tm: &T, kick: f64) {
    let rot = s.rotation;
    let rolling = s.spec.rolling;
    let pad = if N::DASHPOT_JUMPS {
        s.dt * s.v_max
    } else {
        0.0
    };
    s.look_ahead = pad;
    let mut touch = std::mem::take(&mut s.pair_touch);
    let mut xis = std::mem::take(&mut s.pair_xi);
    let mut rolls = std::mem::take(&mut s.pair_roll);
    let mut force = std::mem::take(&mut s.force);
    let mut torque = std::mem::take(&mut s.torque);
    // Pairs, per owner, owners in fixed blocks: the owner's sums go straight into its force
    // and torque; what the partner receives goes to the pair's reverse-index slot (written
    // while touching and once more, as zeros, when it parts; `touch` flags which pairs touched
    // last step) and is summed in the second pass in a fixed order.
    {
        let sr: &Solver = s;
        let start = &sr.list.start;
        let n = force.len();
        let nb = n.div_ceil(BLOCK);
        let bstart: Vec<u32> = (0..=nb).map(|b| start[(b * BLOCK).min(n)]).collect();
        let touches = split_by(&mut touch, &bstart);
        let empty =
            |nb: usize| -> Vec<&mut [Vec3]> { (0..nb).map(|_| <&mut [Vec3]>::default()).collect() };
        let xi_b = if xis.is_empty() {
            empty(nb)
        } else {
            split_by(&mut xis, &bstart)
        };
        let roll_b = if rolls.is_empty() {
            empty(nb)
        } else {
            split_by(&mut rolls, &bstart)
        };
        force
            .par_chunks_mut(BLOCK)
            .zip(torque.par_chunks_mut(BLOCK))
            .zip(touches)
            .zip(xi_b)
            .zip(roll_b)
            .enumerate()
            .with_max_len(1)
            .for_each(|(b, ((((fs, ts), tch), xi), rl))| {
                let (mut d1, mut d2) = (Vec3::zeros(), Vec3::zeros());
                let b0 = bstart[b] as usize;
                let (has_xi, has_roll) = (!xi.is_empty(), !rl.is_empty());
                for (li, (f, t)) in fs.iter_mut().zip(ts.iter_mut()).enumerate() {
                    let i = b * BLOCK + li;
                    let (mut fi, mut ti) = (Vec3::zeros(), Vec3::zeros());
                    let (qi, ki) = (sr.kp[i], &sr.kin[i]);
                    let (a, e) = (start[i] as usize, start[i + 1] as usize);
                    let owned = sr.list.pj[a..e]
                        .iter()
                        .zip(&sr.list.rev_pos[a..e])
                        .zip(&mut tch[a - b0..e - b0]);
                    for (k, ((&j, &slot), tch)) in (a - b0..).zip(owned) {
                        let j = j as usize;
                        // Most listed pairs are apart: reject them here, with the largest
                        // reach any pair can have, before anything else is read.
                        let qj = &sr.kp[j];
                        let sep = separation(&qi, qj);
                        let reach = qi[3] + qj[3] + pad;
                        let hit = if sep.1 < reach * reach {
                            let x = if has_xi { &mut xi[k] } else { &mut d1 };
                            let r = if has_roll { &mut rl[k] } else { &mut d2 };
                            let kj = &sr.kin[j];
                            pair_kernel(
                                sr,
                                nm,
                                tm,
                                rolling,
                                rot,
                                (qi[3], qj[3]),
                                (ki, kj),
                                sep,
                                x,
                                r,
                            )
                        } else {
                            None
                        };
                        match hit {
                            Some((fij, tii, tjj)) => {
                                fi += fij;
                                ti += tii;
                                sr.partner_out[slot as usize].set(&fij, &tjj);
                                *tch = 1;
                            }
                            // Apart; if it touched last step, its springs are reset (a spring
                            // is only ever set while `tch` is 1).
                            None if *tch != 0 => {
                                *tch = 0;
                                let z = Vec3::zeros();
                                sr.partner_out[slot as usize].set(&z, &z);
                                if has_xi {
                                    xi[k] = Vec3::zeros();
                                }
                                if has_roll {
                                    rl[k] = Vec3::zeros();
                                }
                            }
                            None => {}
                        }
                    }
                    *f = fi;
                    *t = ti;
                }
            });
    }
    s.pair_touch = touch;
    s.pair_xi = xis;
    s.pair_roll = rolls;
    // Sum per particle, in a fixed order, with gravity and walls.
    let mut wall_hist = std::mem::take(&mut s.wall_hist);
    let mut vel = std::mem::take(&mut s.vel);
    let mut omega = std::mem::take(&mut s.omega);
    {
        let sr: &Solver = s;
        let keep_hist = sr.history;
        force
            .par_iter_mut()
            .zip(torque.par_iter_mut())
            .zip(wall_hist.par_iter_mut())
            .zip(vel.par_iter_mut())
            .zip(omega.par_iter_mut())
            .enumerate()
            .with_max_len(GRAIN)
            .for_each_init(
                || {
                    (
                        Vec::<RawBuf>::new(),
                        Vec::<WallContact>::new(),
                        Vec::<WallHist>::new(),
                    )
                },
                |(raw, wcs, newh), (i, ((((f, t), wh), v), w))| {
                    let mut fi = *f + sr.gravity * sr.mass[i];
                    let mut ti = *t;
                    let (a, b) = (
                        sr.list.rev_start[i] as usize,
                        sr.list.rev_start[i + 1] as usize,
                    );
                    for o in &sr.partner_out[a..b] {
                        let (f, tj) = o.get();
                        fi -= f;
                        ti += tj;
                    }
                    let (ws, we) = (sr.wall_start[i] as usize, sr.wall_start[i + 1] as usize);
                    if ws < we {
                        let vw = (sr.kin[i].v, sr.kin[i].w);
                        let margin = if N::DASHPOT_JUMPS {
                            0.5 * sr.dt * vw.0.norm()
                        } else {
                            0.0
                        };
                        wall_contacts(sr, i, ws, we, margin, raw, wcs);
                        newh.clear();
                        for wc in wcs.iter() {
                            let mut h = if keep_hist {
                                take_wall_hist(wh, wc, sr.radius[i])
                            } else {
                                PairHist::default()
                            };
                            let (fw, tw) = wall_force(sr, nm, tm, rolling, rot, i, vw, wc, &mut h);
                            fi += fw;
                            ti += tw;
                            if keep_hist {
                                newh.push(WallHist {
                                    obj: wc.obj,
                                    point: wc.point,
                                    h,
                                });
                            }
                        }
                        if keep_hist {
                            std::mem::swap(wh, newh);
                        }
                    } else if !wh.is_empty() {
                        wh.clear();
                    }
                    *f = fi;
                    *t = ti;
                    if kick > 0.0 {
                        *v += fi * (kick * sr.inv_mass[i]);
                        if rot {
                            *w += ti * (kick * sr.inv_inertia[i]);
                        }
                    }
                },
            );
    }
    s.force = force;
    s.torque = torque;
    s.wall_hist = wall_hist;
    s.vel = vel;
    s.omega = omega;
}

/// Take the spring of the previous contact with the same wall nearest to this one (within the
/// radius), so a sphere rolling across triangles keeps its spring as on one plane.
fn take_wall_hist(old: &mut [WallHist], wc: &WallContact, r: f64) -> PairHist {
    let mut best: Option<(usize, f64)> = None;
    for (k, o) in old.iter().enumerate() {
        if o.obj != wc.obj {
            continue;
        }
        let d2 = (o.point - wc.point).norm_squared();
        if d2 < r * r && best.is_none_or(|(_, b)| d2 < b) {
            best = Some((k, d2));
        }
    }
    match best {
        Some((k, _)) => {
            let h = old[k].h;
            old[k].obj = u32::MAX; // used
            h
        }
        None => PairHist::default(),
    }
}

fn wall_contacts(
    s: &Solver,
    i: usize,
    ws: usize,
    we: usize,
    margin: f64,
    raw: &mut Vec<RawBuf>,
    out: &mut Vec<WallContact>,
) {
    out.clear();
    let p = s.pos[i];
    let r = s.radius[i];
    let np = s.planes.len() as u32;
    let mut k = ws;
    while k < we {
        let obj = s.wall_obj[k];
        if obj < np {
            let pl = &s.planes[obj as usize];
            let sd = pl.signed_distance(&p);
            if sd < r + margin {
                out.push(WallContact {
                    obj,
                    normal: -pl.normal,
                    overlap: r - sd,
                    point: p - pl.normal * sd,
                });
            }
            k += 1;
        } else {
            let mut e = k;
            while e < we && s.wall_obj[e] == obj {
                e += 1;
            }
            mesh_contacts(
                &s.meshes[(obj - np) as usize],
                obj,
                &p,
                r,
                margin,
                &s.wall_tri[k..e],
                raw,
                out,
            );
            k = e;
        }
    }
}

#[inline]
#[allow(clippy::too_many_arguments)]
fn wall_force<N: NormalModel, T: TangentialModel>(
    s: &Solver,
    nm: &N,
    tm: &T,
    rolling: RollingModel,
    rot: bool,
    i: usize,
    (vi, wi): (Vec3, Vec3),
    wc: &WallContact,
    h: &mut PairHist,
) -> (Vec3, Vec3) {
    let pw = &s.table.pw[s.phase1[i] as usize - 1];
    let n = wc.normal;
    let arm = s.radius[i] - wc.overlap;
    let mut v = vi;
    if rot {
        v += (wi * arm).cross(&n);
    }
    let v_n = v.dot(&n);
    let g = ContactGeometry {
        normal: n,
        overlap: wc.overlap,
        r_eff: s.radius[i],
        m_eff: s.mass[i],
        v_n,
        v_t: v - n * v_n,
        dt: s.dt,
    };
    let nf = nm.force(pw, &g);
    let mut f = n * (-nf.total);
    let mut t = Vec3::zeros();
    if wc.overlap <= 0.0 {
        return (f, t);
    }
    if T::ACTIVE {
        let ft = tm.force(pw, &g, &nf, &mut h.xi);
        f += ft;
        if rot {
            t += n.cross(&ft) * arm;
        }
    }
    if rolling != RollingModel::None && rot {
        t += rolling.torque(
            pw.mu_roll,
            g.r_eff,
            nf.total.abs(),
            nf.stiffness,
            &n,
            &wi,
            g.dt,
            &mut h.roll,
        );
    }
    (f, t)
}

fn measure<N: NormalModel, T: TangentialModel>(s: &Solver, nm: &N, tm: &T) -> Measure {
    let n = s.len();
    let np = s.list.pj.len();
    let rot = s.rotation;
    let nchunks = np.div_ceil(CHUNK);
    let pair_parts: Vec<Part> = (0..nchunks)
        .into_par_iter()
        .map(|c| {
            let mut part = Part::default();
            for p in c * CHUNK..((c + 1) * CHUNK).min(np) {
                let i = s.list.pi[p] as usize;
                let j = s.list.pj[p] as usize;
                let (qi, qj) = (&s.kp[i], &s.kp[j]);
                let sep = separation(qi, qj);
                // Apart (most listed pairs): nothing more to read.
                if sep.1 >= (qi[3] + qj[3]) * (qi[3] + qj[3]) {
                    continue;
                }
                let (ki, kj) = (&s.kin[i], &s.kin[j]);
                if let Some((g, _, _)) = pair_geometry(s, (qi[3], qj[3]), ki, kj, sep, rot, false) {
                    let pp = pair_params(s, ki, kj);
                    part.contacts += 1;
                    part.el += nm.energy(pp, g.overlap, g.r_eff);
                    if T::HISTORY && !s.pair_xi.is_empty() {
                        part.el += tm.energy(pp, &g, &s.pair_xi[p]);
                    }
                    let ratio = g.overlap / s.diameter[i].min(s.diameter[j]);
                    if ratio > part.max_ratio {
                        part.max_ratio = ratio;
                        part.worst = (i as u32, j as u32);
                    }
                }
            }
            part
        })
        .collect();
    let pchunks = n.div_ceil(CHUNK);
    let particle_parts: Vec<(f64, f64, Vec3, f64, Part)> = (0..pchunks)
        .into_par_iter()
        .map_init(
            || (Vec::<RawBuf>::new(), Vec::<WallContact>::new()),
            |(raw, wcs), c| {
                let (mut ke, mut pe, mut part) = (0.0, 0.0, Part::default());
                let (mut mom, mut mass) = (Vec3::zeros(), 0.0);
                for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                    let m = s.mass[i];
                    ke += 0.5 * m * s.vel[i].norm_squared();
                    mom += s.vel[i] * m;
                    mass += m;
                    if rot || s.has_spin {
                        ke += 0.5 / s.inv_inertia[i] * s.omega[i].norm_squared();
                    }
                    pe -= m * s.gravity.dot(&s.pos[i]);
                    let (ws, we) = (s.wall_start[i] as usize, s.wall_start[i + 1] as usize);
                    if ws < we {
                        wall_contacts(s, i, ws, we, 0.0, raw, wcs);
                        let pw = &s.table.pw[s.phase1[i] as usize - 1];
                        for wc in wcs.iter() {
                            part.contacts += 1;
                            part.el += nm.energy(pw, wc.overlap, s.radius[i]);
                            let ratio = wc.overlap / s.diameter[i];
                            if ratio > part.max_ratio {
                                part.max_ratio = ratio;
                                part.worst = (i as u32, u32::MAX);
                            }
                        }
                        if T::HISTORY {
                            for h in &s.wall_hist[i] {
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
                                part.el += tm.energy(pw, &g, &h.h.xi);
                            }
                        }
                    }
                }
                (ke, pe, mom, mass, part)
            },
        )
        .collect();
    let mut m = Measure::default();
    let mut part = Part::default();
    for p in pair_parts {
        part = part.merge(p);
    }
    let (mut mom, mut mass) = (Vec3::zeros(), 0.0);
    for (ke, pe, pm, pmass, p) in particle_parts {
        m.kinetic += ke;
        m.potential += pe;
        mom += pm;
        mass += pmass;
        part = part.merge(p);
    }
    // Walls at rest set the frame; without walls, the centre of mass does.
    m.internal_kinetic = if !(s.planes.is_empty() && s.meshes.is_empty()) {
        m.kinetic
    } else if mass > 0.0 {
        (m.kinetic - 0.5 * mom.norm_squared() / mass).max(0.0)
    } else {
        0.0
    };
    m.elastic = part.el;
    m.contacts = part.contacts;
    m.max_ratio = part.max_ratio;
    m.worst = part.worst;
    m
}
