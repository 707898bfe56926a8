//! The neighbour lists (the Verlet pair list over the owned particles and the ghosts after
//! them, its ids, the build positions and per-particle half-skins, the rebuild trigger and
//! the spatial sort's cadence), their rebuilds, the spatial sort, and the packed copies the
//! kernels read (`Kin`, `kp`).

use polydem_core::Vec3;
use rayon::prelude::*;

use crate::config::SolverConfig;
use crate::contact::CohesionModel;
use crate::contact::cohesion::jkr_separation;
use crate::domain::GhostTable;
use crate::kin::Kin;
use crate::neighbor::{self, PairList};

use super::Solver;
use super::pairs::PartnerOut;

/// The neighbour lists and when to build them again.
#[derive(Debug, Clone)]
pub(super) struct Lists {
    /// The Verlet half list: owned particles first, then the ghosts.
    pub(super) pairs: PairList,
    /// Global ids of the particles `pairs` indexes, as at its build (a later sort renumbers
    /// the particles; the springs are carried by these ids): owned, then ghosts.
    pub(super) id: Vec<u64>,
    /// Owned particles when `pairs` was built (the rest of `id` are ghosts).
    pub(super) owned: usize,
    /// After outlets removed particles since `pairs` was built: each of its owned particles'
    /// index now (`u32::MAX`: removed), for the rebuild's spring carry.
    pub(super) removed_map: Option<Vec<u32>>,
    /// Positions at the last build.
    pub(super) x_build: Vec<Vec3>,
    /// Each particle's half-skin since the last rebuild (see `half_skins`).
    pub(super) half_skin: Vec<f64>,
    /// The pair pass's look-ahead at the last force evaluation (the linear dashpot's dt·v_max,
    /// 0 for Hertz): a particle triggers a rebuild once it has moved more than its half-skin
    /// less this, so that no left-out pair can come within the look-ahead either (twice the
    /// half-look-ahead each of two particles needs: margin for v_max growing by a step).
    pub(super) look_ahead: f64,
    /// Verlet skin, m.
    pub(super) skin: f64,
    /// Whether the skin was configured (else it follows the smallest diameter).
    pub(super) skin_fixed: bool,
    /// The lists must be built again before the next force evaluation.
    pub(super) need_rebuild: bool,
    /// Closing distance left before a particle added since the last rebuild (it has no pairs
    /// listed yet) could touch anything: infinite when none is pending. Every step removes
    /// twice the largest displacement; the list is rebuilt before it runs out.
    pub(super) pending_gap: f64,
    /// Rebuilds so far.
    pub(super) rebuilds: u64,
    /// Steps between spatial sorts (0: never) and the step of the last one (None: not yet).
    pub(super) sort_every: u64,
    pub(super) last_sort: Option<u64>,
}

impl Lists {
    /// No list yet (the first build is due), with the configured skin and sort cadence.
    pub(super) fn new(cfg: &SolverConfig) -> Self {
        Self {
            pairs: PairList::default(),
            id: Vec::new(),
            owned: 0,
            removed_map: None,
            x_build: Vec::new(),
            half_skin: Vec::new(),
            look_ahead: 0.0,
            skin: cfg.skin.unwrap_or(0.0),
            skin_fixed: cfg.skin.is_some(),
            need_rebuild: true,
            pending_gap: f64::INFINITY,
            rebuilds: 0,
            sort_every: cfg.sort_every,
            last_sort: None,
        }
    }

    /// The pair of the current list that owned particle `x` holds a copy of, for the spring
    /// of (owner id, partner id): its own pair when it is the owner (in its run, by the
    /// partner's id), or the pair it is the partner of when the owner is a ghost (in its
    /// reverse run, by the owner's id), as the spring carry gives them.
    pub(super) fn copy_slot(&self, x: usize, owner: u64, partner: u64) -> Option<usize> {
        let (l, n, id) = (&self.pairs, self.owned, &self.id);
        if owner == id[x] {
            let (s, e) = (l.start[x] as usize, l.start[x + 1] as usize);
            l.pj[s..e]
                .binary_search_by_key(&partner, |&j| id[j as usize])
                .ok()
                .map(|k| s + k)
        } else {
            let run = &l.rev_pair[l.rev_start[x] as usize..l.rev_start[x + 1] as usize];
            run.binary_search_by_key(&owner, |&r| id[l.pi[r as usize] as usize])
                .ok()
                .map(|k| run[k] as usize)
                .filter(|&r| l.pi[r] as usize >= n)
        }
    }
}

impl Solver {
    /// Half-skins for the next list: skin/2, widened for the particles faster than the 90th
    /// percentile speed v_q in proportion to their speed, up to 4× (h = skin/2 · clamp(|v|/v_q,
    /// 1, 4)). The list is rebuilt when any particle has moved more than its own half-skin, so
    /// with one skin the fastest few set the rebuild rate (the tutorial's inlet particles
    /// falling onto a bed at rest: one rebuild per 30 steps); with these, a particle at v_q
    /// and one at up to 4 v_q use up their skins at the same time. Which pairs are listed
    /// changes, not which touch: results are identical to a uniform skin's.
    pub(super) fn half_skins(&self) -> Vec<f64> {
        let s0 = 0.5 * self.lists.skin;
        let speed: Vec<f64> = self.vel.iter().map(|v| v.norm()).collect();
        let n = self.global_len();
        if n < 10 {
            return vec![s0; speed.len()];
        }
        let vq = match &self.domain {
            // Over the ranks: exact radix selection, the histograms summed.
            Some(d) if d.ranks() > 1 => {
                crate::exact::nth_smallest(&speed, ((9 * n) / 10) as u64, |h| d.sum_u64(h))
            }
            _ => {
                let mut order = speed.clone();
                *order.select_nth_unstable_by((9 * n) / 10, f64::total_cmp).1
            }
        };
        if !(vq > 0.0 && vq.is_finite()) {
            return vec![s0; speed.len()];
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
    pub(super) fn sort_particles(&mut self) -> Option<Vec<u32>> {
        self.lists.last_sort = Some(self.step);
        let order = neighbor::cell_order(&self.pos, &self.radius, 0.5 * self.lists.skin);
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
        permute(&mut self.walls.hist, &order);
        // `kin`, `kp`, `x_build`, `half_skin` and the wall candidates are rewritten by the
        // rebuild; the springs are carried into its list.
        let mut new_of_old = vec![0u32; order.len()];
        for (k, &o) in order.iter().enumerate() {
            new_of_old[o as usize] = k as u32;
        }
        Some(new_of_old)
    }

    /// Rebuild the lists; with `sort`, renumber the particles in cell order first. In a
    /// periodic box, particles past a periodic face are first shifted back into it, and the
    /// ghost layer (their images near the faces) is made anew and listed after them.
    pub(super) fn rebuild(&mut self, sort: bool) {
        // The ids the current list indexes, before a sort renumbers the particles.
        let old_id = std::mem::take(&mut self.lists.id);
        let old_owned = self.lists.owned;
        self.wrap_periodic();
        // On several ranks: particles whose centre is now another rank's move there, with
        // their springs (kept here until the new list takes them).
        let arrivals = self.migrate(&old_id, old_owned);
        let renumbered = if sort { self.sort_particles() } else { None };
        self.coh_reach = self.cohesion_reach();
        self.summary.cohesion_reach = self.coh_reach;
        self.lists.half_skin = self.half_skins();
        self.cap_half_skins();
        let n = self.pos.len();
        self.ghosts = if self.domain.is_some() {
            let pos = self.pos.clone();
            self.ghost_layer_at(&pos)
        } else {
            GhostTable::default()
        };
        let mut list_id = self.id.clone();
        let new = if self.ghosts.is_empty() && self.coh_reach == 0.0 {
            neighbor::build(&self.pos, &self.radius, &self.lists.half_skin, &self.id, n)
        } else {
            // Owned particles, then the ghosts, as the pair pass will see them.
            let (mut p, mut r, mut h) = (
                self.pos.clone(),
                self.radius.clone(),
                self.lists.half_skin.clone(),
            );
            p.extend_from_slice(&self.ghosts.pos);
            r.extend_from_slice(&self.ghosts.radius);
            h.extend_from_slice(&self.ghosts.half_skin);
            list_id.extend_from_slice(&self.ghosts.id);
            // Cohesion acting up to a gap `coh_reach`: every pair is listed as if each radius
            // were half that larger, so a pair within the reach is listed while no particle
            // outruns its half-skin.
            if self.coh_reach > 0.0 {
                for x in &mut r {
                    *x += 0.5 * self.coh_reach;
                }
            }
            neighbor::build(&p, &r, &h, &list_id, n)
        };
        let sorted = renumbered
            .clone()
            .unwrap_or_else(|| (0..n as u32).collect::<Vec<u32>>());
        // Particles removed since the last build: old index → index before the sort → now.
        let new_of_old = match self.lists.removed_map.take() {
            None => sorted,
            Some(m) => super::remove::then(&m, &sorted),
        };
        let (old_l, new_l) = (
            neighbor::Listed {
                list: &self.lists.pairs,
                id: &old_id,
                owned: old_owned,
            },
            neighbor::Listed {
                list: &new,
                id: &list_id,
                owned: n,
            },
        );
        self.springs.carry(old_l, new_l, &new_of_old, new.pj.len());
        self.lists.pairs = new;
        self.lists.id = list_id;
        self.lists.owned = n;
        if !arrivals.is_empty() {
            let at: Vec<usize> = arrivals
                .iter()
                .map(|a| renumbered.as_ref().map_or(a.index, |r| r[a.index] as usize))
                .collect();
            self.take_arrival_springs(&arrivals, &at);
        }
        self.partner_out.clear();
        self.partner_out
            .resize_with(self.lists.pairs.pj.len(), PartnerOut::default);
        // `touch` also tells the pair pass which springs may be set (it reads a spring only
        // where the pair touched last step): mark the carried ones.
        self.springs.mark_carried(self.lists.pairs.pj.len());
        self.lists.x_build.clone_from(&self.pos);
        // Moving meshes: found in their poses now, with the run's skin to move in before
        // the next search (`WallContacts::outran_skin`).
        self.walls.mark_built(self.time, self.lists.skin);
        self.find_wall_candidates();
        self.lists.need_rebuild = false;
        self.lists.pending_gap = f64::INFINITY;
        self.lists.rebuilds += 1;
        self.fold_energy_events();
        self.update_kin();
    }

    /// Wall candidates at the build positions `x_build`: planes and triangles within r +
    /// skin.
    pub(super) fn find_wall_candidates(&mut self) {
        let l = &self.lists;
        if self.coh_reach > 0.0 {
            // Walls within the cohesion's reach too.
            let r: Vec<f64> = self.radius.iter().map(|r| r + self.coh_reach).collect();
            self.walls.find_candidates(&l.x_build, &r, &l.half_skin);
        } else {
            self.walls
                .find_candidates(&l.x_build, &self.radius, &l.half_skin);
        }
    }

    /// How far apart the cohesion may act at the current sizes, m: the largest outer cutoff
    /// (`vdw`), JKR's largest separation |δ_c| at the largest radius present or declared
    /// (over every rank; |δ_c| grows with R*, and R* ≤ R), else 0.
    pub(super) fn cohesion_reach(&self) -> f64 {
        match self.spec.cohesion {
            CohesionModel::Vdw => self.table.max_vdw_outer(),
            CohesionModel::Jkr => {
                let mut r = [self
                    .radius
                    .iter()
                    .copied()
                    .fold(0.5 * self.max_diameter, f64::max)];
                if let Some(d) = &self.domain
                    && d.ranks() > 1
                {
                    d.max_f64(&mut r);
                }
                let t = &self.table;
                t.cp.iter()
                    .zip(&t.pp)
                    .chain(t.cw.iter().zip(&t.pw))
                    .map(|(c, p)| jkr_separation(c.work, p.e_star, r[0]))
                    .fold(0.0, f64::max)
            }
            _ => 0.0,
        }
    }

    pub(super) fn update_kin(&mut self) {
        let n = self.len();
        self.forward_ghosts_sized();
        let c = self.v_pred;
        let (pos, vel, om, f, t) = (&self.pos, &self.vel, &self.omega, &self.force, &self.torque);
        let (r, m, im, ii, ph) = (
            &self.radius,
            &self.mass,
            &self.inv_mass,
            &self.inv_inertia,
            &self.phase1,
        );
        self.v_max = self.kin[..n]
            .par_iter_mut()
            .zip(self.kp[..n].par_iter_mut())
            .enumerate()
            .map(|(i, (k, q))| {
                *k = Kin {
                    v: vel[i] + f[i] * (c * im[i]),
                    w: om[i] + t[i] * (c * ii[i]),
                    m: m[i],
                    phase: u64::from(ph[i] - 1),
                };
                *q = [pos[i].x, pos[i].y, pos[i].z, r[i]];
                k.v.norm_squared()
            })
            .reduce(|| 0.0, f64::max)
            .sqrt();
        if let Some(d) = &self.domain
            && d.ranks() > 1
        {
            let mut v = [self.v_max];
            d.max_f64(&mut v);
            self.v_max = v[0];
        }
        self.forward_ghosts();
    }

    /// Size `kp` and `kin` for the owned particles and the ghosts.
    pub(super) fn forward_ghosts_sized(&mut self) {
        let m = self.len() + self.ghosts.len();
        self.kp.resize(m, [0.0; 4]);
        self.kin.resize(m, Kin::default());
    }
}
