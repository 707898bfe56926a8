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
use crate::error::{SolverError, config_err};
use crate::kin::Kin;
use crate::neighbor;
use crate::outlet::OutletStats;

use super::Solver;
use super::checkpoint::SolverState;
use super::migrate::{HEAD, WALL_WORDS};
use super::pairs::PartnerOut;

/// Words after the migration record (with no pair springs): packed velocity and spin (6),
/// build position (3), half-skin (1), then the count of pair entries.
const EXTRA: usize = 11;
/// Words per pair entry: owner id, partner id, tangential (3), rolling (3), touch.
const PAIR: usize = 9;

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
        let bad = |p: String| config_err("checkpoint", p);
        let n_ph = self.phases_density.len();
        if s.dt_sized_for.len() != n_ph
            || s.outlets.len() != self.outlets.len()
            || s.outlets
                .iter()
                .any(|o| o.count.len() != n_ph || o.mass.len() != n_ph)
        {
            return Err(bad(
                "its phases or outlets do not match the scene's".to_owned()
            ));
        }
        // Parse every record first: a damaged one leaves the solver as it was.
        let mut recs: Vec<&[u64]> = Vec::new();
        let mut k = 0;
        let w = &s.particles;
        let n_walls = self.walls.count() as u64;
        while k < w.len() {
            let len = w[k] as usize;
            let r = w
                .get(k + 1..k + 1 + len)
                .ok_or_else(|| bad("a particle record is cut short".to_owned()))?;
            let (head, ww) = (HEAD, WALL_WORDS);
            let ok = r.len() >= head
                && (1..=n_ph as u64).contains(&r[1])
                && r[23] == 0
                && (r[22] as usize)
                    .checked_mul(ww)
                    .and_then(|x| x.checked_add(head))
                    .filter(|&base| r.len() >= base + EXTRA)
                    .is_some_and(|base| {
                        (0..r[22] as usize).all(|h| r[head + h * ww] < n_walls)
                            && (r[base + EXTRA - 1] as usize)
                                .checked_mul(PAIR)
                                .and_then(|x| x.checked_add(base + EXTRA))
                                == Some(r.len())
                            && v3(&r[base + 6..]).iter().all(|x| x.is_finite())
                    });
            if !ok {
                return Err(bad(format!(
                    "particle record {} is inconsistent",
                    recs.len()
                )));
            }
            recs.push(r);
            k += 1 + len;
        }
        // Over every record (each rank reads them all): the same answer on every rank.
        let all_ids: HashSet<u64> = recs.iter().map(|r| r[0]).collect();
        if all_ids.len() != recs.len() {
            return Err(bad("duplicate particle ids".to_owned()));
        }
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
