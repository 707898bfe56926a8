//! Mass inlets: particles of one phase entering through a plane patch (a rectangle, or a
//! disc such as the hopper's top cross-section) at a requested volume rate.
//!
//! An inlet works from outside the solver, through its public API only: between
//! [`Solver::run_until`] chunks the caller calls [`Inlet::inject`], which places what is owed
//! with [`Solver::has_room`] and [`Solver::add_particles`]; [`Inlet::next_event`] tells when
//! the next particle falls due.
//!
//! # Rate
//! The volume rate is, by precedence (MFiX `set_bc_dem_mi`): a mass rate ṁ/ρ, a volume rate
//! Q, or `u_n·A·ε_s` (normal inlet speed, patch area, solids fraction). MFiX converts it to a
//! particle rate with the mean particle volume V̄ and counts particles; here a deterministic
//! **volume** accumulator is used instead: the owed volume grows at the rate, the next
//! particle's diameter is drawn in advance from the PSD stream, and the particle is placed as
//! soon as the owed volume covers its volume. The injected volume then trails the requested
//! volume by less than one particle volume at every instant (not only on average), and the
//! mean particle rate is Q/V̄, MFiX's rate. Diameters are drawn in order and never redrawn,
//! so the injected sizes follow the PSD exactly (a particle that cannot be placed keeps its
//! diameter and waits).
//!
//! # Placement
//! MFiX places inlet particles without an overlap test (`DES_NEW_PARTICLE_TEST` is never
//! called), so wide PSDs overlap at entry. Here each due particle tries
//! [`InletConfig::attempts`] uniformly drawn centres on the patch, shrunk by its radius so
//! the sphere's cross-section lies on the patch, `r·(1 + 1e-6)` inside the plane (so a lid
//! plane in the inlet plane is not touched), with the inlet velocity. The first centre with
//! room (no particle, no wall within r, and none of this batch) is taken; if none has room the
//! particle stays owed and is tried again [`RETRY_TRAVEL`] diameters of inlet travel later.
//! [`InletStats`] reports the deficit. Entering particles are ordinary particles at once
//! (MFiX's "entering" state, which ignores gravity and contacts until one radius inside,
//! is not needed without overlaps).

use std::f64::consts::{FRAC_PI_6, PI};

use polydem_core::{ParticleTable, Vec3};

use crate::error::{SolverError, config_err};
use crate::solver::Solver;

/// After a blocked attempt, the particle is tried again once the inlet flow has advanced
/// this many of its diameters (at the normal inlet speed): 0.05 d, e.g. 2 ms for a 4 mm
/// particle at 0.1 m/s, about 430 steps at MFiX's hopper time step.
pub const RETRY_TRAVEL: f64 = 0.05;

/// The patch particles enter through.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InletShape {
    /// A rectangle centred at `center`, with sides `size[0]` along `u_axis` and `size[1]`
    /// along `normal × u_axis`.
    Rectangle {
        /// Centre, m.
        center: Vec3,
        /// Normal pointing into the domain (normalised here).
        normal: Vec3,
        /// An in-plane direction (its component along the normal is removed).
        u_axis: Vec3,
        /// Side lengths, m.
        size: [f64; 2],
    },
    /// A disc (the circular cross-section of a hopper's top).
    Circle {
        /// Centre, m.
        center: Vec3,
        /// Normal pointing into the domain.
        normal: Vec3,
        /// Radius, m.
        radius: f64,
    },
}

/// How much enters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InletRate {
    /// Solids volume fraction ε_s of the entering stream: Q = u_n·A·ε_s.
    SolidsFraction(f64),
    /// Solids volume rate Q, m³/s.
    VolumeRate(f64),
    /// Solids mass rate ṁ, kg/s (Q = ṁ/ρ).
    MassRate(f64),
}

/// One inlet.
#[derive(Debug, Clone, PartialEq)]
pub struct InletConfig {
    /// Phase of the injected particles (1-based).
    pub phase: u32,
    /// Density of that phase, kg/m³ (for a mass rate).
    pub density: f64,
    /// The patch.
    pub shape: InletShape,
    /// Velocity of the entering particles, m/s; its component along the normal must be > 0.
    pub velocity: Vec3,
    /// The rate.
    pub rate: InletRate,
    /// Injection starts at this time, s (no catch-up burst: nothing is owed before it).
    pub start: f64,
    /// And ends at this time, s (`f64::INFINITY` for never).
    pub end: f64,
    /// Open area used for `SolidsFraction`, m² (default: the patch's own area; MFiX uses
    /// the cut-cell BC area).
    pub area: Option<f64>,
    /// Largest diameter the PSD can give, m (must fit on the patch).
    pub max_diameter: f64,
    /// Candidate centres tried per due particle (default 8).
    pub attempts: u32,
}

/// Where an inlet's randomness comes from (the caller's named streams), so that the solver
/// needs no random-number or PSD crate.
pub trait InletRandom {
    /// The next diameter of the inlet's PSD, m.
    fn diameter(&mut self) -> f64;
    /// A uniform number in [0, 1) from the placement stream.
    fn uniform(&mut self) -> f64;
}

/// What an inlet has done so far.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct InletStats {
    /// Particles placed.
    pub injected: u64,
    /// Their total volume, m³.
    pub injected_volume: f64,
    /// Volume requested so far (rate × active time), m³.
    pub requested_volume: f64,
    /// Due particles that found no room at an attempt (each retried later).
    pub blocked: u64,
    /// Largest owed volume beyond the pending particle's own, m³ (0 when nothing ever waited).
    pub max_deficit_volume: f64,
    /// Longest wait of a due particle for room, s.
    pub max_wait: f64,
}

impl InletStats {
    /// Owed volume not yet placed, m³ (requested − injected).
    pub fn deficit_volume(&self) -> f64 {
        self.requested_volume - self.injected_volume
    }
}

/// A validated, running inlet.
#[derive(Debug, Clone)]
pub struct Inlet {
    cfg: InletConfig,
    center: Vec3,
    normal: Vec3,
    e1: Vec3,
    e2: Vec3,
    area: f64,
    u_n: f64,
    volume_rate: f64,
    owed: f64,
    t_last: f64,
    pending: f64,
    due_since: Option<f64>,
    retry_at: Option<f64>,
    stats: InletStats,
}

fn unit(v: Vec3) -> Option<Vec3> {
    let n = v.norm();
    (n.is_finite() && n > 0.0).then(|| v / n)
}

/// Two unit vectors completing `n` to a right-handed orthonormal basis (deterministic).
fn basis(n: &Vec3) -> (Vec3, Vec3) {
    let a = if n.x.abs() < 0.9 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    let e1 = (a - n * n.dot(&a)).normalize();
    (e1, n.cross(&e1))
}

impl Inlet {
    /// Validate `cfg` and draw the first particle's diameter from `rng`.
    ///
    /// # Errors
    /// [`SolverError::Config`] naming the key (`inlet.velocity`, `inlet.rate`, …) for a
    /// velocity not entering the domain, a non-positive rate or area, an empty time window,
    /// or a patch too small for the largest diameter.
    pub fn new(cfg: InletConfig, rng: &mut dyn InletRandom) -> Result<Self, SolverError> {
        let (center, normal, e1, e2, area, fits) = match cfg.shape {
            InletShape::Rectangle {
                center,
                normal,
                u_axis,
                size,
            } => {
                let n =
                    unit(normal).ok_or_else(|| config_err("inlet.normal", "must be non-zero"))?;
                let u = unit(u_axis - n * n.dot(&u_axis)).ok_or_else(|| {
                    config_err("inlet.u_axis", "must not be parallel to the normal")
                })?;
                if !(size[0] > 0.0 && size[1] > 0.0 && size.iter().all(|s| s.is_finite())) {
                    return Err(config_err("inlet.size", "both sides must be > 0 m"));
                }
                (
                    center,
                    n,
                    u,
                    n.cross(&u),
                    size[0] * size[1],
                    size[0].min(size[1]),
                )
            }
            InletShape::Circle {
                center,
                normal,
                radius,
            } => {
                let n =
                    unit(normal).ok_or_else(|| config_err("inlet.normal", "must be non-zero"))?;
                if !(radius.is_finite() && radius > 0.0) {
                    return Err(config_err("inlet.radius", "must be > 0 m"));
                }
                let (e1, e2) = basis(&n);
                (center, n, e1, e2, PI * radius * radius, 2.0 * radius)
            }
        };
        if !center.iter().all(|x| x.is_finite()) {
            return Err(config_err("inlet.center", "must be finite"));
        }
        if !(cfg.max_diameter > 0.0 && cfg.max_diameter < fits) {
            return Err(config_err(
                "inlet.psd",
                format!(
                    "the largest diameter {:e} m does not fit on the inlet patch ({fits:e} m across)",
                    cfg.max_diameter
                ),
            ));
        }
        let u_n = cfg.velocity.dot(&normal);
        if !(cfg.velocity.iter().all(|x| x.is_finite()) && u_n > 0.0) {
            return Err(config_err(
                "inlet.velocity",
                format!(
                    "must point into the domain (its component along the inlet normal is {u_n} m/s, needs > 0)"
                ),
            ));
        }
        let area = match cfg.area {
            Some(a) if !(a.is_finite() && a > 0.0) => {
                return Err(config_err(
                    "inlet.area",
                    format!("must be > 0 m² (got {a})"),
                ));
            }
            Some(a) => a,
            None => area,
        };
        let volume_rate = match cfg.rate {
            InletRate::SolidsFraction(e) => {
                if !(e > 0.0 && e <= 0.74) {
                    return Err(config_err(
                        "inlet.solids_fraction",
                        format!("must be in (0, 0.74] (got {e})"),
                    ));
                }
                u_n * area * e
            }
            InletRate::VolumeRate(q) => {
                if !(q.is_finite() && q > 0.0) {
                    return Err(config_err(
                        "inlet.volume_rate",
                        format!("must be > 0 m³/s (got {q})"),
                    ));
                }
                q
            }
            InletRate::MassRate(m) => {
                if !(m.is_finite() && m > 0.0 && cfg.density > 0.0) {
                    return Err(config_err(
                        "inlet.mass_rate",
                        format!("must be > 0 kg/s with a positive phase density (got {m})"),
                    ));
                }
                m / cfg.density
            }
        };
        if !(cfg.start.is_finite() && cfg.start >= 0.0 && cfg.end > cfg.start) {
            return Err(config_err(
                "inlet.end",
                format!("the window [{}, {}] s is empty", cfg.start, cfg.end),
            ));
        }
        if cfg.attempts == 0 {
            return Err(config_err("inlet.attempts", "must be ≥ 1"));
        }
        let pending = rng.diameter();
        Ok(Inlet {
            center,
            normal,
            e1,
            e2,
            area,
            u_n,
            volume_rate,
            owed: 0.0,
            t_last: cfg.start,
            pending,
            due_since: None,
            retry_at: None,
            stats: InletStats::default(),
            cfg,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &InletConfig {
        &self.cfg
    }
    /// Requested solids volume rate, m³/s.
    pub fn volume_rate(&self) -> f64 {
        self.volume_rate
    }
    /// Open area, m².
    pub fn area(&self) -> f64 {
        self.area
    }
    /// Normal inlet speed, m/s.
    pub fn normal_speed(&self) -> f64 {
        self.u_n
    }
    /// Unit normal into the domain.
    pub fn normal(&self) -> Vec3 {
        self.normal
    }
    /// What it has done so far.
    pub fn stats(&self) -> &InletStats {
        &self.stats
    }

    fn volume(d: f64) -> f64 {
        FRAC_PI_6 * d * d * d
    }

    /// Time at which the next particle falls due (or is retried), s; `INFINITY` after the end.
    pub fn next_event(&self) -> f64 {
        let need = Self::volume(self.pending) - self.owed;
        let due = if need <= 0.0 {
            self.t_last
        } else {
            self.t_last.max(self.cfg.start) + need / self.volume_rate
        };
        let t = match self.retry_at {
            Some(r) => due.max(r),
            None => due,
        };
        if t > self.cfg.end && self.owed < Self::volume(self.pending) {
            f64::INFINITY
        } else {
            t
        }
    }

    fn candidate(&self, r: f64, rng: &mut dyn InletRandom) -> Vec3 {
        let (a, b) = match self.cfg.shape {
            InletShape::Rectangle { size, .. } => (
                (rng.uniform() - 0.5) * (size[0] - 2.0 * r),
                (rng.uniform() - 0.5) * (size[1] - 2.0 * r),
            ),
            InletShape::Circle { radius, .. } => {
                let rho = (radius - r) * rng.uniform().sqrt();
                let th = 2.0 * PI * rng.uniform();
                (rho * th.cos(), rho * th.sin())
            }
        };
        self.center + self.e1 * a + self.e2 * b + self.normal * (r * (1.0 + 1e-6))
    }

    /// Accrue the volume owed up to the solver's current time and place every particle that
    /// is due and finds room; ids are taken from `next_id` (incremented). Returns how many
    /// were placed.
    ///
    /// # Errors
    /// Whatever [`Solver::add_particles`] returns (nothing is added then).
    pub fn inject(
        &mut self,
        solver: &mut Solver,
        rng: &mut dyn InletRandom,
        next_id: &mut u64,
    ) -> Result<usize, SolverError> {
        let t = solver.time();
        let (t0, t1) = (self.t_last.max(self.cfg.start), t.min(self.cfg.end));
        if t1 > t0 {
            let dv = self.volume_rate * (t1 - t0);
            self.owed += dv;
            self.stats.requested_volume += dv;
        }
        self.t_last = self.t_last.max(t);
        if self.retry_at.is_some_and(|r| t < r) {
            return Ok(0);
        }
        self.retry_at = None;
        let mut batch = ParticleTable::default();
        let mut placed: Vec<(Vec3, f64)> = Vec::new();
        let v = self.cfg.velocity;
        loop {
            let d = self.pending;
            let vol = Self::volume(d);
            // Relative slack: the runner steps to the due time computed from the same numbers.
            if self.owed < vol * (1.0 - 1e-9) {
                break;
            }
            let r = 0.5 * d;
            let mut spot = None;
            for _ in 0..self.cfg.attempts {
                let p = self.candidate(r, rng);
                if placed
                    .iter()
                    .all(|(q, rq)| (p - q).norm_squared() >= (r + rq) * (r + rq))
                    && solver.has_room(&p, r)
                {
                    spot = Some(p);
                    break;
                }
            }
            let due = *self.due_since.get_or_insert(t);
            let Some(p) = spot else {
                self.stats.blocked += 1;
                self.stats.max_deficit_volume = self.stats.max_deficit_volume.max(self.owed - vol);
                self.retry_at = Some(t + RETRY_TRAVEL * d / self.u_n);
                break;
            };
            self.stats.max_wait = self.stats.max_wait.max(t - due);
            self.due_since = None;
            batch.push_moving(
                *next_id,
                self.cfg.phase,
                d,
                [p.x, p.y, p.z],
                [v.x, v.y, v.z],
            );
            *next_id += 1;
            placed.push((p, r));
            self.owed -= vol;
            self.stats.injected += 1;
            self.stats.injected_volume += vol;
            self.pending = rng.diameter();
        }
        if !batch.is_empty() {
            solver.add_particles(&batch)?;
        }
        Ok(batch.len())
    }
}

/// An inlet's state: what it owes, when it last accounted, the diameter drawn for its next
/// particle, its waits and its statistics.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[allow(missing_docs)]
pub struct InletState {
    pub owed: f64,
    pub t_last: f64,
    pub pending: f64,
    pub due_since: Option<f64>,
    pub retry_at: Option<f64>,
    pub stats: InletStats,
}

impl Inlet {
    /// The state (see [`InletState`]).
    pub fn capture_state(&self) -> InletState {
        InletState {
            owed: self.owed,
            t_last: self.t_last,
            pending: self.pending,
            due_since: self.due_since,
            retry_at: self.retry_at,
            stats: self.stats,
        }
    }

    /// Continue from `s`, captured from an inlet of the same configuration.
    pub fn restore_state(&mut self, s: InletState) {
        self.owed = s.owed;
        self.t_last = s.t_last;
        self.pending = s.pending;
        self.due_since = s.due_since;
        self.retry_at = s.retry_at;
        self.stats = s.stats;
    }
}
