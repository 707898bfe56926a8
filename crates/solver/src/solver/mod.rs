//! The solver: its state and construction; each responsibility of a step lives in a file of
//! its own (see the module list below), and each group of the state that one file owns is a
//! struct of that file (`Lists`, `PairSprings`, `WallContacts`, `Guard`).

use std::collections::HashSet;
use std::sync::Arc;
use std::time::Instant;

use polydem_core::observer::FrameView;
use polydem_core::{ParticleTable, Vec3};

use crate::config::{IntegratorKind, SolverConfig, TimeStepRule};
use crate::contact::registry::{ContactSpec, TangentialKind};
use crate::contact::{CohesionModel, RollingModel};
use crate::domain::{Domain, GhostTable, OwnedFrame};
use crate::error::{SolverError, config_err};
use crate::kin::Kin;
use crate::outlet::{OutletShape, OutletStats};
use crate::params::{ParamTable, resolve};

/// Capture and restore of the whole state, for checkpoints.
pub(crate) mod checkpoint;
mod gathered;
mod guard;
mod inject;
mod integrate;
mod kernel;
#[cfg(test)]
mod kernel_tests;
mod migrate;
#[cfg(test)]
mod order_tests;
mod pairs;
mod particle_pass;
mod periodic;
mod rebuild;
mod remove;
mod run;
mod simd;
mod springs;
mod state_check;
mod summary;
/// The time step and the integrators' stability limits (public as `crate::timestep`).
pub mod time_step;
mod wall_contacts;

use guard::Guard;
use pairs::PartnerOut;
use periodic::check_periodic;
use rebuild::Lists;
use simd::Lanes;
use springs::PairSprings;
pub use summary::{LeftOut, ModelSummary, SolverWarning};
use wall_contacts::WallContacts;
pub use wall_contacts::WallLoad;

/// Largest run of particles one thread takes at a time in the per-particle passes (rayon's
/// default splitting leaves about four pieces for two threads, too few to even out a bed
/// beside free-falling particles).
const GRAIN: usize = 256;

/// The DEM solver. Build it with [`Solver::new`], step it with [`Solver::step`] or
/// [`Solver::run_until`].
pub struct Solver {
    // the model
    spec: ContactSpec,
    table: ParamTable,
    gravity: Vec3,
    integrator: IntegratorKind,
    rule: TimeStepRule,
    hertz_v_ref: f64,
    phases_density: Vec<f64>,
    phases_min_d: Vec<Option<f64>>,
    rotation: bool,
    history: bool,
    /// How far apart (a gap, m) the cohesion may still act at the current sizes: the lists,
    /// the wall candidates and the ghost layer reach this much further (0 without cohesion).
    coh_reach: f64,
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
    /// What the pair kernel reads per particle (owned, then ghosts): velocities at the force's
    /// time, mass, phase.
    kin: Vec<Kin>,
    /// Position and radius, packed: all a non-touching listed pair reads.
    kp: Vec<[f64; 4]>,
    /// Largest |v| in `kin` (bounds the dashpot reach of any pair).
    v_max: f64,
    // neighbours, springs and walls
    lists: Lists,
    springs: PairSprings,
    /// The partners' shares, in reverse-index order (see [`PartnerOut`]).
    partner_out: Vec<PartnerOut>,
    walls: WallContacts,
    // the sub-domain
    /// The sub-domain (None: open space, no ghosts).
    domain: Option<Box<dyn Domain>>,
    /// Largest diameter the run declared it can hold (the ghost width's base), m.
    max_diameter: f64,
    /// The ghosts, after the owned particles in `kp` and `kin`, from the last rebuild.
    ghosts: GhostTable,
    /// Particles shifted back into the box across a periodic face so far.
    wraps: u64,
    /// Particles sent to another rank so far.
    migrations: u64,
    /// Outlets (unit normals) and what left through each; their names apart.
    outlets: Vec<(OutletShape, OutletStats)>,
    outlet_names: Vec<String>,
    // run control
    pool: Arc<rayon::ThreadPool>,
    /// The contact kernel's lanes.
    lanes: Lanes,
    /// ½dt: contact velocities are taken at the force's time, v + ½dt·a_prev (`Kin`).
    v_pred: f64,
    dt: f64,
    t_c: f64,
    /// Smallest diameter per phase the current dt was sized for.
    dt_sized_for: Vec<f64>,
    time: f64,
    step: u64,
    next_frame: Option<f64>,
    forces_valid: bool,
    guard: Guard,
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

/// The particles of `t` less those of the rigid groups of `cfg`, and each group's spheres (its
/// particles' ids, diameters and given positions: the group's reference geometry).
///
/// # Errors
/// [`SolverError::Config`] (`rigid[k]`) for a phase that does not exist or is named twice,
/// (`rigid`) in a periodic box or for two rigid particles sharing an id.
fn rigid_groups(
    cfg: &SolverConfig,
    t: &ParticleTable,
) -> Result<(ParticleTable, Vec<crate::walls::SphereGroup>), SolverError> {
    if cfg.rigid.is_empty() {
        return Ok((t.clone(), Vec::new()));
    }
    if cfg.periodic.is_some() {
        // A group is a wall, whole on every rank, without periodic images: a free particle
        // across a periodic face from it would not see it.
        return Err(config_err(
            "rigid",
            "rigid particle groups in a periodic box are not supported",
        ));
    }
    let n_ph = cfg.phases.len() as u32;
    let mut groups = Vec::new();
    for (k, g) in cfg.rigid.iter().enumerate() {
        if g.phase == 0 || g.phase > n_ph {
            return Err(config_err(
                format!("rigid[{k}].phase"),
                format!("phase {} is not configured (1..={n_ph})", g.phase),
            ));
        }
        if cfg.rigid[..k].iter().any(|o| o.phase == g.phase) {
            return Err(config_err(
                format!("rigid[{k}].phase"),
                format!("phase {} is already a rigid group", g.phase),
            ));
        }
        let rows: Vec<usize> = (0..t.len()).filter(|&r| t.phase[r] == g.phase).collect();
        for &r in &rows {
            let d = t.d[r];
            let p = Vec3::new(t.x[r], t.y[r], t.z[r]);
            if !(d.is_finite() && d > 0.0 && p.iter().all(|x| x.is_finite())) {
                return Err(SolverError::Particle {
                    id: t.id[r],
                    row: r,
                    problem: "a rigid group's particle needs a finite diameter > 0 and a \
                              finite position"
                        .into(),
                });
            }
        }
        groups.push(crate::walls::SphereGroup::new(
            g.phase,
            rows.iter().map(|&r| t.id[r]).collect(),
            rows.iter().map(|&r| t.d[r]).collect(),
            rows.iter()
                .map(|&r| Vec3::new(t.x[r], t.y[r], t.z[r]))
                .collect(),
        ));
    }
    let keep: Vec<bool> = t
        .phase
        .iter()
        .map(|p| !cfg.rigid.iter().any(|g| g.phase == *p))
        .collect();
    let free = t.select(&keep);
    // A free particle may not share an id with a rigid one.
    let rigid_ids: HashSet<u64> = groups.iter().flat_map(|g| g.ids.iter().copied()).collect();
    if rigid_ids.len() != groups.iter().map(|g| g.len()).sum::<usize>() {
        return Err(config_err("rigid", "two rigid particles share an id"));
    }
    if let Some(r) = (0..free.len()).find(|&r| rigid_ids.contains(&free.id[r])) {
        return Err(SolverError::Particle {
            id: free.id[r],
            row: r,
            problem: "duplicate id".into(),
        });
    }
    Ok((free, groups))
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
        let mut spec = c.spec;
        spec.check()?;
        let table = resolve(cfg, &spec)?;
        let mut left_out = Vec::new();
        let any_mu = table.pp.iter().chain(&table.pw).any(|p| p.mu > 0.0);
        let any_mur = table.pp.iter().chain(&table.pw).any(|p| p.mu_roll > 0.0);
        if spec.tangential != TangentialKind::None && !any_mu {
            spec.tangential = TangentialKind::None;
            left_out.push(LeftOut::TangentialSprings);
        }
        if spec.rolling != RollingModel::None && !any_mur {
            spec.rolling = RollingModel::None;
            left_out.push(LeftOut::RollingResistance);
        }
        if spec.cohesion != CohesionModel::None && !table.any_cohesion(spec.cohesion) {
            spec.cohesion = CohesionModel::None;
            left_out.push(LeftOut::Cohesion);
        }
        let rotation =
            spec.tangential != TangentialKind::None || spec.rolling != RollingModel::None;
        if !rotation {
            left_out.push(LeftOut::Rotation);
        }
        // JKR's formed flag of a wall contact lives with its springs.
        let history = spec.tangential != TangentialKind::None
            || spec.rolling.has_history()
            || spec.cohesion.has_bond();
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
        let (particles, groups) = rigid_groups(cfg, particles)?;
        let particles = &particles;
        let walls = WallContacts::new(cfg, groups)?;
        let mut outlets = Vec::new();
        for (k, o) in cfg.outlets.iter().enumerate() {
            let shape = o.shape.checked(&format!("outlets[{k}]"))?;
            outlets.push((shape, OutletStats::new(cfg.phases.len())));
        }
        let guard = Guard::new(&cfg.guard)?;
        if let Some(s) = cfg.skin
            && !(s.is_finite() && s > 0.0)
        {
            return Err(config_err("skin", format!("must be > 0 m (got {s})")));
        }
        let lanes = Lanes::resolve(cfg.kernel)?;
        let (n_, d_, t_, r_) = spec.names();
        let summary = ModelSummary {
            normal: n_,
            damping: d_,
            tangential: t_,
            rolling: r_,
            rotation,
            contact_history: history,
            integrator: cfg.integrator.name(),
            planes: walls.planes.len(),
            meshes: walls.meshes.len(),
            mesh_triangles: walls.triangles(),
            moving_walls: walls.kinematic_objects().len(),
            threads,
            kernel: lanes.name(),
            skin: 0.0,
            cohesion: spec.cohesion_name(),
            cohesion_reach: 0.0,
            left_out,
        };
        let mut s = Solver {
            spec,
            table,
            gravity: cfg.gravity,
            integrator: cfg.integrator,
            rule: cfg.time_step,
            hertz_v_ref: cfg.hertz_reference_speed.unwrap_or(0.0),
            phases_density: cfg.phases.iter().map(|p| p.density).collect(),
            phases_min_d: cfg.phases.iter().map(|p| p.min_diameter).collect(),
            rotation,
            history,
            coh_reach: 0.0,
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
            kin: Vec::new(),
            kp: Vec::new(),
            v_max: 0.0,
            lists: Lists::new(cfg),
            springs: PairSprings::new(
                spec.tangential != TangentialKind::None,
                spec.rolling.has_history(),
                spec.cohesion.has_bond(),
            ),
            partner_out: Vec::new(),
            walls,
            domain: None,
            max_diameter: 0.0,
            ghosts: GhostTable::default(),
            wraps: 0,
            migrations: 0,
            outlets,
            outlet_names: cfg.outlets.iter().map(|o| o.name.clone()).collect(),
            pool: Arc::new(pool),
            lanes,
            v_pred: 0.0,
            dt: 0.0,
            t_c: f64::INFINITY,
            dt_sized_for: vec![f64::INFINITY; cfg.phases.len()],
            time: 0.0,
            step: 0,
            next_frame: None,
            forces_valid: false,
            guard,
            warnings: Vec::new(),
            summary,
            stats_clock: (Instant::now(), 0),
        };
        if let Some(b) = &cfg.periodic {
            s.domain = Some(Box::new(check_periodic(cfg, b)?));
            s.max_diameter = b.max_diameter.unwrap_or(0.0);
        }
        s.append(particles)?;
        s.coh_reach = s.cohesion_reach();
        if cfg.hertz_reference_speed.is_none() {
            // Two particles at the top speed can meet head on: twice the speed.
            let vmax = s.vel.iter().map(|v| v.norm()).fold(0.0, f64::max);
            s.hertz_v_ref = 2.0 * vmax.max(1.0);
        } else if !(s.hertz_v_ref.is_finite() && s.hertz_v_ref > 0.0) {
            return Err(config_err("hertz_reference_speed", "must be > 0 m/s"));
        }
        s.set_time_step(true)?;
        s.check_ghost_width(0.0)?;
        let pool = Arc::clone(&s.pool);
        let sort = s.lists.sort_every > 0;
        pool.install(|| s.rebuild(sort));
        Ok(s)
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
    /// The load of the particles on each wall that moves or has a moving surface, at the
    /// last force computation: (wall object — planes first, then meshes — and its load),
    /// summed exactly over every particle and rank. Empty when no wall moves.
    pub fn wall_loads(&self) -> &[(u32, WallLoad)] {
        &self.walls.loads
    }
    /// The pose of wall object `obj` (planes first, then meshes) at the last force
    /// computation: where its configured geometry stands now (the identity for a wall at
    /// rest).
    pub fn wall_pose(&self, obj: usize) -> crate::motion::Pose {
        self.walls.pose(obj)
    }
    /// Neighbour-list rebuilds so far.
    pub fn rebuilds(&self) -> u64 {
        self.lists.rebuilds
    }
    /// Pairs in the Verlet list (touching or within the skin; a pair across a periodic face
    /// is listed from both sides).
    pub fn listed_pairs(&self) -> usize {
        self.lists.pairs.pj.len()
    }
    /// Ghosts (periodic images) at the last rebuild.
    pub fn ghosts(&self) -> usize {
        self.ghosts.len()
    }
    /// Which axes are periodic (none without a periodic box).
    pub fn periodic_axes(&self) -> [bool; 3] {
        self.domain.as_ref().map_or([false; 3], |d| d.periodic())
    }
    /// Particles shifted back into the box across a periodic face so far (at rebuilds).
    pub fn wraps(&self) -> u64 {
        self.wraps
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

    /// Total torque on each particle from the last force evaluation, N·m.
    pub fn torques(&self) -> &[Vec3] {
        &self.torque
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
        (self.walls.start[k + 1] - self.walls.start[k]) as usize
    }

    /// Set the velocity of particle at index `k` (tests and scripted scenes).
    ///
    /// # Panics
    /// On several ranks (an index is this rank's; the others would not know the forces
    /// changed).
    pub fn set_velocity(&mut self, k: usize, v: Vec3) {
        assert_eq!(self.ranks(), 1, "set_velocity on one rank only");
        self.vel[k] = v;
        self.forces_valid = false;
    }

    /// Set the angular velocity of particle at index `k`.
    ///
    /// # Panics
    /// On several ranks, as [`Solver::set_velocity`].
    pub fn set_angular_velocity(&mut self, k: usize, w: Vec3) {
        assert_eq!(self.ranks(), 1, "set_angular_velocity on one rank only");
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

    /// The frame of the whole run, in id order, on rank 0 (None on the other ranks; every
    /// rank must call it at the same point). Serial: this solver's particles, in id order.
    pub fn root_frame(&self) -> Option<OwnedFrame> {
        let spin = self.rotation || self.has_spin;
        let local = OwnedFrame::encode(&self.frame());
        let all = match &self.domain {
            Some(d) if d.ranks() > 1 => d.gather_frame(&local)?,
            _ => local,
        };
        let mut all = all;
        // The rigid groups' particles, the same on every rank, join on rank 0.
        all.extend(self.walls.group_frame_words());
        let mut f = OwnedFrame::decode(self.time, self.step, spin, &all);
        f.walls = self.walls.frames().to_vec();
        Some(f)
    }

    /// The borrowed frame of the current state (this rank's particles; a rigid group's are
    /// in [`Solver::root_frame`] only).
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
            walls: self.walls.frames(),
        }
    }
}
