//! The state of a run shared among ranks, for checkpoints that continue on any number of
//! ranks: [`Solver::capture_gathered`] gathers every particle on rank 0 as a record in id
//! order (its state, wall springs, packed velocities, the position and half-skin of the last
//! neighbour-list build, and its pair springs and touch flags keyed by the two ids);
//! `restore_gathered` (through [`Solver::restore_state`]) has each rank keep the particles
//! whose build position it owns and list them again at their build positions. The list is a
//! function of those positions, radii, half-skins and ids alone, so it holds the pairs the
//! captured run's lists held, and with the springs and touch flags taken by id the run
//! continues bit for bit, the index order (which results do not depend on) aside.

use std::collections::HashSet;

use polydem_core::Vec3;

use crate::domain::GhostTable;
use crate::error::{SolverError, state_err};
use crate::kin::Kin;
use crate::neighbor;
use crate::outlet::OutletStats;

use super::Solver;
use super::checkpoint::SolverState;
use super::migrate::{HEAD, WALL_WORDS};
use super::pairs::PartnerOut;
use super::state_check::{EXTRA, PAIR};

type Entry = (u64, u64, Vec3, Vec3, u8);

fn f(x: u64) -> f64 {
    f64::from_bits(x)
}

fn v3(w: &[u64]) -> Vec3 {
    Vec3::new(f(w[0]), f(w[1]), f(w[2]))
}

impl Solver {
    /// Particle `i`'s record for a gathered state (the current list indexes particles as
    /// they are: taken between steps, after any removal's rebuild).
    fn gathered_record(&self, i: usize) -> Vec<u64> {
        let mut w = self.pack_record(i, u32::MAX, &self.lists.id);
        let k = &self.kin[i];
        let x = self.lists.x_build[i];
        w.extend([k.v.x, k.v.y, k.v.z, k.w.x, k.w.y, k.w.z, x.x, x.y, x.z].map(f64::to_bits));
        w.push(self.lists.half_skin[i].to_bits());
        let (l, id) = (&self.lists.pairs, &self.lists.id);
        let mut entries: Vec<Entry> = Vec::new();
        let mut take = |p: usize| {
            let (xi, roll) = self.springs.at(p);
            let t = self.springs.touch.get(p).copied().unwrap_or(0);
            if t != 0 || xi != Vec3::zeros() || roll != Vec3::zeros() {
                entries.push((id[l.pi[p] as usize], id[l.pj[p] as usize], xi, roll, t));
            }
        };
        for p in l.start[i] as usize..l.start[i + 1] as usize {
            take(p);
        }
        for &p in &l.rev_pair[l.rev_start[i] as usize..l.rev_start[i + 1] as usize] {
            take(p as usize);
        }
        w.push(entries.len() as u64);
        for (a, b, xi, roll, t) in entries {
            w.extend([a, b]);
            w.extend([xi.x, xi.y, xi.z, roll.x, roll.y, roll.z].map(f64::to_bits));
            w.push(u64::from(t));
        }
        w
    }

    /// The state of the whole run, gathered on rank 0 (None on the other ranks). Every rank
    /// must call it at the same point, between steps.
    pub fn capture_gathered(&self) -> Option<SolverState> {
        debug_assert!(
            self.lists.removed_map.is_none(),
            "a removal's rebuild is pending"
        );
        let mut words = Vec::new();
        for i in 0..self.len() {
            let r = self.gathered_record(i);
            words.push(r.len() as u64);
            words.extend(r);
        }
        // What left through the outlets, over the ranks.
        let outlets: Vec<OutletStats> = self
            .outlets
            .iter()
            .map(|(_, st)| {
                let mut s = st.clone();
                for c in &mut s.count {
                    *c = self.sum_over_ranks(*c);
                }
                for m in &mut s.mass {
                    *m = self.exact_sum_over_ranks(*m);
                }
                let last = self.max_over_ranks(st.last.unwrap_or(f64::NEG_INFINITY));
                s.last = last.is_finite().then_some(last);
                s
            })
            .collect();
        let all = match &self.domain {
            Some(d) if d.ranks() > 1 => d.gather_frame(&words)?,
            _ => words,
        };
        let mut recs: Vec<&[u64]> = Vec::new();
        let mut k = 0;
        while k < all.len() {
            let len = all[k] as usize;
            recs.push(&all[k + 1..k + 1 + len]);
            k += 1 + len;
        }
        recs.sort_unstable_by_key(|r| r[0]);
        let mut s = self.capture_plain();
        s.gathered = true;
        // Only the run-wide values of the local capture stay.
        s.id.clear();
        s.phase.clear();
        for v in [
            &mut s.diameter,
            &mut s.radius,
            &mut s.mass,
            &mut s.inv_mass,
            &mut s.inv_inertia,
            &mut s.half_skin,
        ] {
            v.clear();
        }
        for v in [
            &mut s.pos,
            &mut s.vel,
            &mut s.omega,
            &mut s.force,
            &mut s.torque,
            &mut s.kin_v,
            &mut s.kin_w,
            &mut s.x_build,
            &mut s.pair_xi,
            &mut s.pair_roll,
        ] {
            v.clear();
        }
        s.kp.clear();
        for v in [
            &mut s.pair_start,
            &mut s.pair_i,
            &mut s.pair_j,
            &mut s.pair_rev_start,
            &mut s.pair_rev_pos,
            &mut s.wall_start,
            &mut s.wall_obj,
            &mut s.wall_tri,
            &mut s.wall_spring_start,
        ] {
            v.clear();
        }
        s.pair_touch.clear();
        s.wall_springs.clear();
        s.outlets = outlets;
        for r in recs {
            s.particles.push(r.len() as u64);
            s.particles.extend_from_slice(r);
        }
        Some(s)
    }

    /// Continue from a gathered state (see the module docs), on any number of ranks.
    pub(super) fn restore_gathered(&mut self, s: SolverState) -> Result<(), SolverError> {
        // Parse and check every record first: a damaged one leaves the solver as it was.
        // Every rank reads them all, so each gives the same answer.
        let mut recs: Vec<&[u64]> = Vec::new();
        let mut k = 0;
        let w = &s.particles;
        let mut d_max = 0.0_f64;
        let mut all_ids: HashSet<u64> = HashSet::new();
        while k < w.len() {
            let len = usize::try_from(w[k]).unwrap_or(usize::MAX);
            let r = k
                .checked_add(1 + len)
                .and_then(|end| w.get(k + 1..end))
                .ok_or_else(|| {
                    state_err(
                        format!("particles[{}].length", recs.len()),
                        "the record runs past the end of the state",
                    )
                })?;
            let p = self.check_record(recs.len(), r)?;
            if !all_ids.insert(p.id) {
                return Err(state_err(
                    format!("particles[{}].id", recs.len()),
                    format!("particle id {} appears twice", p.id),
                ));
            }
            d_max = d_max.max(p.diameter);
            recs.push(r);
            k += 1 + len;
        }
        for (k, r) in recs.iter().enumerate() {
            Self::check_record_partners(k, r, &all_ids)?;
        }
        self.check_scalars(&s, d_max)?;
        let me = self.rank();
        let owned: Vec<&[u64]> = recs
            .into_iter()
            .filter(|r| {
                let base = HEAD + r[22] as usize * WALL_WORDS;
                let x = v3(&r[base + 6..]);
                self.domain
                    .as_ref()
                    .is_none_or(|d| d.ranks() == 1 || d.owner_of(&x) == me)
            })
            .collect();
        self.restore_scalars(&s);
        if me != 0 {
            // Rank 0 carries the run's totals; the others count from zero.
            for (_, st) in &mut self.outlets {
                st.count.iter_mut().for_each(|c| *c = 0);
                st.mass.iter_mut().for_each(|m| *m = 0.0);
            }
        }
        for v in [
            &mut self.diameter,
            &mut self.radius,
            &mut self.mass,
            &mut self.inv_mass,
            &mut self.inv_inertia,
            &mut self.lists.half_skin,
        ] {
            v.clear();
        }
        for v in [
            &mut self.pos,
            &mut self.vel,
            &mut self.omega,
            &mut self.force,
            &mut self.torque,
            &mut self.lists.x_build,
        ] {
            v.clear();
        }
        self.id.clear();
        self.ids.clear();
        self.phase1.clear();
        self.walls.hist.clear();
        self.kin.clear();
        let mut entries: Vec<Vec<Entry>> = Vec::with_capacity(owned.len());
        for r in owned {
            // No pair springs in the migration part: they follow as entries with touch flags.
            let _ = self.unpack_record(r);
            let base = HEAD + r[22] as usize * WALL_WORDS;
            let e = &r[base..];
            let i = self.len() - 1;
            self.kin.push(Kin {
                v: v3(&e[0..]),
                w: v3(&e[3..]),
                m: self.mass[i],
                phase: u64::from(self.phase1[i] - 1),
            });
            self.lists.x_build.push(v3(&e[6..]));
            self.lists.half_skin.push(f(e[9]));
            let np = e[10] as usize;
            entries.push(
                (0..np)
                    .map(|q| {
                        let p = &e[EXTRA + q * PAIR..EXTRA + (q + 1) * PAIR];
                        (p[0], p[1], v3(&p[2..]), v3(&p[5..]), p[8] as u8)
                    })
                    .collect(),
            );
        }
        self.relist_at_build(&entries);
        Ok(())
    }

    /// List the particles again at their build positions (`x_build`, `half_skin` as they
    /// are), with the ghosts of those positions, and take each pair's springs and touch flag
    /// from `entries` (per owned particle, keyed by ids) as the spring carry would: the
    /// owner's copy where the owner is owned, the partner's where it is a ghost.
    fn relist_at_build(&mut self, entries: &[Vec<Entry>]) {
        let n = self.len();
        let xb = self.lists.x_build.clone();
        self.ghosts = if self.domain.is_some() {
            self.ghost_layer_at(&xb)
        } else {
            GhostTable::default()
        };
        let mut list_id = self.id.clone();
        let (mut p, mut r, mut h) = (xb, self.radius.clone(), self.lists.half_skin.clone());
        p.extend_from_slice(&self.ghosts.pos);
        r.extend_from_slice(&self.ghosts.radius);
        h.extend_from_slice(&self.ghosts.half_skin);
        list_id.extend_from_slice(&self.ghosts.id);
        self.lists.pairs = neighbor::build(&p, &r, &h, &list_id, n);
        self.lists.id = list_id;
        self.lists.owned = n;
        self.lists.removed_map = None;
        let m = self.lists.pairs.pj.len();
        self.springs.reset(m);
        for (x, es) in entries.iter().enumerate() {
            for &(owner, partner, xi, roll, touch) in es {
                if let Some(q) = self.lists.copy_slot(x, owner, partner) {
                    self.springs.set(q, xi, roll);
                    self.springs.touch[q] = touch;
                }
            }
        }
        self.partner_out.clear();
        self.partner_out.resize_with(m, PartnerOut::default);
        // Wall candidates at the build positions, as the rebuild found them.
        self.find_wall_candidates();
        self.kp = (0..n)
            .map(|i| {
                let q = self.pos[i];
                [q.x, q.y, q.z, self.radius[i]]
            })
            .collect();
        self.forward_ghosts();
    }
}
