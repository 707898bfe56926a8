//! Particles entering the run: validation, appending, and taking them into the lists.

use std::sync::Arc;

use polydem_core::{ParticleTable, Vec3};

use crate::error::SolverError;
use crate::kin::Kin;

use super::{Solver, sphere_mass};

/// Row `k`'s position, velocity and spin (zero without a spin column).
fn row_motion(t: &ParticleTable, k: usize) -> (Vec3, Vec3, Vec3) {
    let w = t
        .spin
        .as_ref()
        .map_or(Vec3::zeros(), |s| Vec3::new(s[0][k], s[1][k], s[2][k]));
    (
        Vec3::new(t.x[k], t.y[k], t.z[k]),
        Vec3::new(t.vx[k], t.vy[k], t.vz[k]),
        w,
    )
}

impl Solver {
    /// Check the rows of `t` (phases, sizes, finite motion, new ids, inside a periodic box)
    /// without adding them. On several ranks every rank checks the whole batch, so a bad
    /// row stops every rank at once (ids are checked against this rank's particles only).
    pub(super) fn validate(&self, t: &ParticleTable) -> Result<(), SolverError> {
        let n_ph = self.phases_density.len();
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
            let (p, v, w) = row_motion(t, k);
            if !(p
                .iter()
                .chain(v.iter())
                .chain(w.iter())
                .all(|x| x.is_finite()))
            {
                return Err(bad("position, velocity and spin must be finite".into()));
            }
            if self.ids.contains(&id) || self.walls.is_rigid_id(id) {
                return Err(bad("duplicate id".into()));
            }
            if self.walls.is_rigid_phase(ph) {
                return Err(bad(format!(
                    "phase {ph} is a rigid group's: its particles are the ones given when the \
                     solver is built"
                )));
            }
            if let Some(problem) = self.outside_periodic_box(&p) {
                return Err(bad(problem));
            }
        }
        Ok(())
    }

    /// Validate and append particles (no rebuild yet).
    pub(super) fn append(&mut self, t: &ParticleTable) -> Result<(), SolverError> {
        // Only new ids are inserted: an error leaves the state unchanged below.
        self.validate(t)?;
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
            let (p, v, w) = row_motion(t, k);
            if w != Vec3::zeros() {
                self.has_spin = true;
            }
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
            self.walls.hist.push(Vec::new());
        }
        if !t.is_empty() {
            self.lists.need_rebuild = true;
            self.forces_valid = false;
        }
        Ok(())
    }

    /// Kinetic and potential energy of the particles of `t` (valid rows), summed in row
    /// order: on several ranks every rank sums the whole batch, so the budget it adds is
    /// the same bits everywhere.
    pub(super) fn batch_energy(&self, t: &ParticleTable) -> (f64, f64) {
        let mut e = (0.0, 0.0);
        for k in 0..t.len() {
            let ph = t.phase[k] as usize - 1;
            let d = t.d[k];
            let m = sphere_mass(self.phases_density[ph], d);
            let r = 0.5 * d;
            let (p, v, w) = row_motion(t, k);
            e.0 += 0.5 * m * v.norm_squared() + 0.2 * m * r * r * w.norm_squared();
            e.1 += -m * self.gravity.dot(&p);
        }
        e
    }

    /// The rows of `t` this rank owns (all of them when serial), and whether any row spins.
    pub(super) fn share_of(&self, t: &ParticleTable) -> (Option<ParticleTable>, bool) {
        let spins = t
            .spin
            .as_ref()
            .is_some_and(|s| s.iter().any(|c| c.iter().any(|&x| x != 0.0)));
        match &self.domain {
            Some(d) if d.ranks() > 1 => {
                let me = d.rank();
                let keep: Vec<bool> = (0..t.len())
                    .map(|k| d.owner_of(&Vec3::new(t.x[k], t.y[k], t.z[k])) == me)
                    .collect();
                (Some(t.select(&keep)), spins)
            }
            _ => (None, spins),
        }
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
        let (listed, skin) = (!self.lists.need_rebuild, self.lists.skin);
        self.check_ghost_width(t.d.iter().copied().fold(0.0, f64::max))?;
        // On several ranks every rank is handed the whole batch (the inlets draw the same
        // stream everywhere) and keeps its share; what the run gains is the whole batch's.
        let (share, spins) = self.share_of(t);
        if share.is_some() {
            self.validate(t)?;
        }
        self.append(share.as_ref().unwrap_or(t))?;
        self.has_spin |= spins;
        if !t.is_empty() {
            // On every rank, whether its share is empty or not.
            self.lists.need_rebuild = true;
            self.forces_valid = false;
        }
        let (ke, pe) = self.batch_energy(t);
        self.guard.budget += ke + pe;
        self.guard.scale = self.guard.scale.max(ke + self.fall_scale(t));
        let dmin = self.min_diameters();
        if dmin.iter().zip(&self.dt_sized_for).any(|(a, b)| a < b) {
            self.set_time_step(false)?;
        }
        if listed && self.lists.skin == skin && self.insert_pending(n_old, t) {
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
    /// not clear (a full rebuild is needed). `batch`: the particles added, all of them on
    /// every rank (this rank appended those it owns, in the batch's order).
    ///
    /// The clearance is the serial one on any number of ranks: each row of the batch against
    /// this rank's particles before it (those it held, and its own rows earlier in the
    /// batch), the smallest over the ranks. The other ranks' ghosts lack the new particles
    /// until the next rebuild, which comes before any pair with one of them could touch.
    pub(super) fn insert_pending(&mut self, n_old: usize, batch: &ParticleTable) -> bool {
        // A removal's rebuild runs in the step that removed: none is pending between steps
        // (and a rank-local early return here would split the ranks' collectives).
        debug_assert!(self.lists.removed_map.is_none());
        let n = self.len();
        let (me, ranks) = (self.rank(), self.ranks());
        let mut gap = self.lists.pending_gap;
        let mut mine = 0usize;
        for b in 0..batch.len() {
            let p = Vec3::new(batch.x[b], batch.y[b], batch.z[b]);
            let r = 0.5 * batch.d[b];
            gap = gap.min(self.clearance(&p, r, n_old + mine));
            if ranks == 1 || self.domain.as_ref().is_some_and(|d| d.owner_of(&p) == me) {
                mine += 1;
            }
        }
        debug_assert_eq!(n_old + mine, n);
        if ranks > 1
            && let Some(d) = &self.domain
        {
            let mut g = [gap];
            d.min_f64(&mut g);
            gap = g[0];
        }
        if self.coh_reach > 0.0 {
            // The new pairs must be listed before they come within the cohesion's reach.
            gap -= self.coh_reach;
        }
        if !(gap > 0.0) {
            return false;
        }
        self.lists.pending_gap = gap;
        // Owned particles come first in the list's indexing, the ghosts after them: the new
        // owners (with no pairs) go between, and the ghosts' indices move up.
        let k = n - n_old;
        // The packed copies too, with what `update_kin` would write for the new particles,
        // so that everything between steps (statistics, checkpoints) reads them in place.
        let c = self.v_pred;
        let new_kp: Vec<[f64; 4]> = (n_old..n)
            .map(|i| {
                let q = self.pos[i];
                [q.x, q.y, q.z, self.radius[i]]
            })
            .collect();
        let new_kin: Vec<Kin> = (n_old..n)
            .map(|i| Kin {
                v: self.vel[i] + self.force[i] * (c * self.inv_mass[i]),
                w: self.omega[i] + self.torque[i] * (c * self.inv_inertia[i]),
                m: self.mass[i],
                phase: u64::from(self.phase1[i] - 1),
            })
            .collect();
        let at = n_old.min(self.kp.len());
        self.kp.splice(at..at, new_kp);
        let at = n_old.min(self.kin.len());
        self.kin.splice(at..at, new_kin);
        let l = &mut self.lists.pairs;
        let (s0, r0) = (l.start[n_old], l.rev_start[n_old]);
        l.start.splice(n_old..n_old, std::iter::repeat_n(s0, k));
        l.rev_start.splice(n_old..n_old, std::iter::repeat_n(r0, k));
        for j in l.pi.iter_mut().chain(l.pj.iter_mut()) {
            if *j as usize >= n_old {
                *j += k as u32;
            }
        }
        let new_ids: Vec<u64> = self.id[n_old..n].to_vec();
        self.lists.id.splice(n_old..n_old, new_ids);
        self.lists.owned = n;
        let mut buf = Vec::new();
        for k in n_old..n {
            self.lists.x_build.push(self.pos[k]);
            let h = 0.5 * self.lists.skin;
            self.lists.half_skin.push(h);
            self.walls
                .push_candidates(&self.pos[k], self.radius[k] + self.coh_reach, h, &mut buf);
        }
        self.lists.need_rebuild = false;
        true
    }

    pub(super) fn fall_scale(&self, t: &ParticleTable) -> f64 {
        let g = self.gravity.norm();
        (0..t.len())
            .map(|k| sphere_mass(self.phases_density[t.phase[k] as usize - 1], t.d[k]) * g * t.d[k])
            .sum()
    }

    /// Whether a sphere of radius `r` centred at `p` overlaps no particle and no wall.
    ///
    /// On several ranks every rank must ask the same questions in the same order (the
    /// clearance is the smallest over every rank's particles).
    pub fn has_room(&self, p: &Vec3, r: f64) -> bool {
        let mut c = [self.clearance(p, r, self.len())];
        if let Some(d) = &self.domain
            && d.ranks() > 1
        {
            d.min_f64(&mut c);
        }
        if !(c[0] >= 0.0) {
            return false;
        }
        !self.walls.touch(p, r)
    }

    /// Smallest surface gap between a sphere (centre `p`, radius `r`) and the first `upto`
    /// particles, m (negative when overlapping; infinite when there are none).
    pub(super) fn clearance(&self, p: &Vec3, r: f64, upto: usize) -> f64 {
        self.pos[..upto]
            .iter()
            .zip(&self.radius)
            .map(|(q, rq)| self.nearest_image(q - p).norm() - r - rq)
            .fold(f64::INFINITY, f64::min)
    }
}
