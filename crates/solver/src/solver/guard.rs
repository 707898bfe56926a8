//! The stability guard and the energy and contact measurements it and the statistics use.

use super::*;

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
    pub(super) worst: (u32, u32), // particle indices; u32::MAX for a wall
}

#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Part {
    el: f64,
    contacts: usize,
    max_ratio: f64,
    worst: (u32, u32),
}

impl Part {
    pub(super) fn merge(mut self, o: Part) -> Part {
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
pub(super) const CHUNK: usize = 2048;

impl Solver {
    pub(super) fn unstable(&self, what: String, ids: Vec<u64>, cause: &str) -> SolverError {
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
    pub(super) fn check_guard(&mut self, extra: bool) -> Result<(), SolverError> {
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
                if let Some((g, _, _)) = pair_geometry(s, (qi[3], qj[3]), ki, kj, sep, rot, false) {
                    let pp = pair_params(s, ki, kj);
                    part.contacts += 1;
                    part.el += nm.energy(pp, g.overlap, g.r_eff);
                    if T::HISTORY && !s.pair_xi.is_empty() {
                        part.el += tm.energy(pp, &g, &s.pair_xi[p]);
                    }
                    let ratio = g.overlap / s.diameter[i].min(s.diameter[s.source_of(j)]);
                    if ratio > part.max_ratio {
                        part.max_ratio = ratio;
                        part.worst = (i as u32, s.source_of(j) as u32);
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
