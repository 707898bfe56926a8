//! Neighbour-list rebuilds, the spatial sort and the packed copies the kernels read.

use super::*;

impl Solver {
    /// Half-skins for the next list: skin/2, widened for the particles faster than the 90th
    /// percentile speed v_q in proportion to their speed, up to 4× (h = skin/2 · clamp(|v|/v_q,
    /// 1, 4)). The list is rebuilt when any particle has moved more than its own half-skin, so
    /// with one skin the fastest few set the rebuild rate (the tutorial's inlet particles
    /// falling onto a bed at rest: one rebuild per 30 steps); with these, a particle at v_q
    /// and one at up to 4 v_q use up their skins at the same time. Which pairs are listed
    /// changes, not which touch: results are identical to a uniform skin's.
    pub(super) fn half_skins(&self) -> Vec<f64> {
        let s0 = 0.5 * self.skin;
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

    /// Rebuild the lists; with `sort`, renumber the particles in cell order first. In a
    /// periodic box, particles past a periodic face are first shifted back into it, and the
    /// ghost layer (their images near the faces) is made anew and listed after them.
    pub(super) fn rebuild(&mut self, sort: bool) {
        // The ids the current list indexes, before a sort renumbers the particles.
        let old_id = std::mem::take(&mut self.list_id);
        let old_owned = self.list_owned;
        self.wrap_periodic();
        // On several ranks: particles whose centre is now another rank's move there, with
        // their springs (kept here until the new list takes them).
        let arrivals = self.migrate(&old_id, old_owned);
        let renumbered = if sort { self.sort_particles() } else { None };
        self.half_skin = self.half_skins();
        self.cap_half_skins();
        let n = self.pos.len();
        self.ghosts = if self.domain.is_some() {
            let pos = self.pos.clone();
            self.ghost_layer_at(&pos)
        } else {
            GhostTable::default()
        };
        let mut list_id = self.id.clone();
        let new = if self.ghosts.is_empty() {
            neighbor::build(&self.pos, &self.radius, &self.half_skin, &self.id, n)
        } else {
            // Owned particles, then the ghosts, as the pair pass will see them.
            let (mut p, mut r, mut h) = (
                self.pos.clone(),
                self.radius.clone(),
                self.half_skin.clone(),
            );
            p.extend_from_slice(&self.ghosts.pos);
            r.extend_from_slice(&self.ghosts.radius);
            h.extend_from_slice(&self.ghosts.half_skin);
            list_id.extend_from_slice(&self.ghosts.id);
            neighbor::build(&p, &r, &h, &list_id, n)
        };
        let sorted = renumbered
            .clone()
            .unwrap_or_else(|| (0..n as u32).collect::<Vec<u32>>());
        // Particles removed since the last build: old index → index before the sort → now.
        let new_of_old = match self.removed_map.take() {
            None => sorted,
            Some(m) => super::remove::then(&m, &sorted),
        };
        let (old_l, new_l) = (
            neighbor::Listed {
                list: &self.list,
                id: &old_id,
                owned: old_owned,
            },
            neighbor::Listed {
                list: &new,
                id: &list_id,
                owned: n,
            },
        );
        let carry = |old: &[Vec3]| neighbor::carry_history(old_l, old, new_l, &new_of_old);
        if self.spec.tangential != TangentialKind::None {
            self.pair_xi = carry(&self.pair_xi);
            self.pair_xi.resize(new.pj.len(), Vec3::zeros());
        }
        if self.spec.rolling.has_history() {
            self.pair_roll = carry(&self.pair_roll);
            self.pair_roll.resize(new.pj.len(), Vec3::zeros());
        }
        self.list = new;
        self.list_id = list_id;
        self.list_owned = n;
        if !arrivals.is_empty() {
            let at: Vec<usize> = arrivals
                .iter()
                .map(|a| renumbered.as_ref().map_or(a.index, |r| r[a.index] as usize))
                .collect();
            self.take_arrival_springs(&arrivals, &at);
        }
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
        self.find_wall_candidates();
        self.need_rebuild = false;
        self.pending_gap = f64::INFINITY;
        self.rebuilds += 1;
        self.fold_energy_events();
        self.update_kin();
    }

    /// Wall candidates at the build positions `x_build`: planes and triangles within r +
    /// skin.
    pub(super) fn find_wall_candidates(&mut self) {
        let me: &Solver = self;
        let cands: Vec<Vec<(u32, u32)>> = self
            .x_build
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
