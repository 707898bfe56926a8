//! Particles changing ranks: the start of a distributed run (each rank keeps the particles
//! whose centres are in its sub-domain) and, at each rebuild, the owned particles whose
//! centres have moved into another rank's, sent there with their whole state: as LAMMPS'
//! `fix_neigh_history` packs them, the springs of every listed pair they are in (keyed by
//! the two global ids, owner first), and their wall springs. The new list takes the
//! arrivals' copies where the pair's owner is the arrival, or where it is a ghost and the
//! arrival its partner — the copies the spring carry gives a particle that stayed.

use std::sync::Arc;

use polydem_core::Vec3;

use crate::domain::Domain;
use crate::error::{SolverError, config_err};
use crate::exact::ExactSum;

use super::Solver;
use super::wall_contacts::{PairHist, WallHist};

/// A spring carried with a particle: (owner id, partner id, tangential, rolling).
type Carried = (u64, u64, Vec3, Vec3);

/// A particle that arrived at a rebuild: its index then, and its pair springs.
#[derive(Debug, Clone)]
pub(super) struct Arrival {
    pub(super) index: usize,
    springs: Vec<Carried>,
}

/// Fixed words of a record before its wall and pair springs.
pub(super) const HEAD: usize = 24;
/// Words per wall spring (object, contact point, tangential, rolling, JKR formed flag) and per pair spring.
pub(super) const WALL_WORDS: usize = 11;
const PAIR_WORDS: usize = 8;

fn f(x: u64) -> f64 {
    f64::from_bits(x)
}

fn v3(w: &[u64]) -> Vec3 {
    Vec3::new(f(w[0]), f(w[1]), f(w[2]))
}

fn push3(out: &mut Vec<u64>, v: &Vec3) {
    out.extend([v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]);
}

impl Solver {
    /// Hand the solver to a sub-domain of several ranks: every rank built the same scene and
    /// keeps the particles whose centres its sub-domain owns. Call before the first step.
    /// `max_diameter`: the largest diameter the run can hold (its inlets' and distributions'
    /// included), m: the ghost width is that plus the skin.
    ///
    /// # Errors
    /// [`SolverError::Config`] when the run already stepped, or when a sub-domain is
    /// narrower than the ghost width (the message names the rank count that would fit).
    pub fn distribute(
        &mut self,
        domain: Box<dyn Domain>,
        max_diameter: f64,
    ) -> Result<(), SolverError> {
        if self.step != 0 {
            return Err(config_err(
                "decomposition",
                "a run is shared among ranks before its first step only",
            ));
        }
        let me = domain.rank();
        let keep: Vec<bool> = self.pos.iter().map(|p| domain.owner_of(p) == me).collect();
        self.domain = Some(domain);
        if max_diameter.is_finite() {
            self.max_diameter = self.max_diameter.max(max_diameter);
        }
        self.remove_where(&keep);
        self.check_ghost_width(0.0)?;
        let pool = Arc::clone(&self.pool);
        let sort = self.lists.sort_every > 0;
        pool.install(|| self.rebuild(sort));
        Ok(())
    }

    /// The box of the sub-domain the solver runs in (the periodic box), if any.
    pub fn domain_box(&self) -> Option<(Vec3, Vec3)> {
        self.domain.as_ref().map(|d| d.global_box())
    }

    /// Particles this rank sent to other ranks so far (at rebuilds).
    pub fn migrations(&self) -> u64 {
        self.migrations
    }

    /// Rebuilds whose migration was exchanged among every rank rather than the neighbours
    /// alone (a particle had moved beyond them; the same count on every rank).
    pub fn migration_fallbacks(&self) -> u64 {
        self.domain.as_ref().map_or(0, |d| d.migration_fallbacks())
    }

    /// Number of ranks the run is shared among (1: serial).
    pub fn ranks(&self) -> usize {
        self.domain.as_ref().map_or(1, |d| d.ranks())
    }

    /// This rank (0 when serial).
    pub fn rank(&self) -> usize {
        self.domain.as_ref().map_or(0, |d| d.rank())
    }

    /// Particles over every rank (the same as [`Solver::len`] when serial). Every rank must
    /// call it at the same point.
    pub fn global_len(&self) -> usize {
        let mut n = [self.len() as u64];
        if let Some(d) = &self.domain {
            d.sum_u64(&mut n);
        }
        n[0] as usize
    }

    /// `x` summed over every rank (every rank must call it at the same point).
    pub fn sum_over_ranks(&self, x: u64) -> u64 {
        let mut v = [x];
        if let Some(d) = &self.domain {
            d.sum_u64(&mut v);
        }
        v[0]
    }

    /// The largest `x` over every rank (every rank must call it at the same point).
    pub fn max_over_ranks(&self, x: f64) -> f64 {
        let mut v = [x];
        if let Some(d) = &self.domain {
            d.max_f64(&mut v);
        }
        v[0]
    }

    /// `x` summed over every rank, exactly, then rounded (every rank must call it at the
    /// same point).
    pub fn exact_sum_over_ranks(&self, x: f64) -> f64 {
        let mut e = ExactSum::new();
        e.add(x);
        self.global_sum(&e)
    }

    /// An exact sum over every rank, rounded.
    pub(super) fn global_sum(&self, s: &ExactSum) -> f64 {
        let mut w = s.to_wire();
        if let Some(d) = &self.domain {
            d.sum_i64(&mut w);
        }
        ExactSum::from_wire(&w).value()
    }

    /// At a rebuild on several ranks: send the owned particles that another rank now owns,
    /// take the ones sent here. `old_id`/`old_owned`: the current list's ids and owned count
    /// (its springs are still indexed by them).
    pub(super) fn migrate(&mut self, old_id: &[u64], old_owned: usize) -> Vec<Arrival> {
        if self.ranks() == 1 {
            return Vec::new();
        }
        let width = self.ghost_width(0.0);
        let Some(mut d) = self.domain.take() else {
            return Vec::new();
        };
        let (me, n) = (d.rank(), self.len());
        // The list's index of each particle now (u32::MAX: not in it).
        let mut old_of = vec![u32::MAX; n];
        match &self.lists.removed_map {
            None => (0..n.min(old_owned)).for_each(|i| old_of[i] = i as u32),
            Some(m) => {
                for (o, &c) in m.iter().enumerate() {
                    if c != u32::MAX {
                        old_of[c as usize] = o as u32;
                    }
                }
            }
        }
        // The balancer's load: each particle and the pairs it owns in the current list.
        let l = &self.lists.pairs;
        let weight: Vec<u64> = old_of
            .iter()
            .map(|&o| {
                1 + if o == u32::MAX {
                    0
                } else {
                    u64::from(l.start[o as usize + 1] - l.start[o as usize])
                }
            })
            .collect();
        d.rebalance(&self.pos, &weight, width);
        let mut out = Vec::new();
        let mut keep = vec![true; n];
        for i in 0..n {
            let to = d.owner_of(&self.pos[i]);
            if to != me {
                keep[i] = false;
                out.push((to, self.pack_record(i, old_of[i], old_id)));
            }
        }
        if !out.is_empty() {
            // The forces stay valid: the leavers take theirs along (the flags are the same
            // on every rank).
            let valid = self.forces_valid;
            self.remove_where(&keep);
            self.forces_valid = valid;
        }
        self.migrations += out.len() as u64;
        let came = d.migrate(out);
        self.domain = Some(d);
        came.iter().map(|w| self.unpack_record(w)).collect()
    }

    /// Particle `i`'s record; `o`: its index in the current list (u32::MAX: none).
    pub(super) fn pack_record(&self, i: usize, o: u32, old_id: &[u64]) -> Vec<u64> {
        let mut w = Vec::with_capacity(HEAD + 4 * PAIR_WORDS);
        w.extend([self.id[i], u64::from(self.phase1[i])]);
        w.extend(
            [
                self.diameter[i],
                self.radius[i],
                self.mass[i],
                self.inv_mass[i],
                self.inv_inertia[i],
            ]
            .map(f64::to_bits),
        );
        for v in [
            &self.pos[i],
            &self.vel[i],
            &self.omega[i],
            &self.force[i],
            &self.torque[i],
        ] {
            push3(&mut w, v);
        }
        let mut springs: Vec<Carried> = Vec::new();
        if o != u32::MAX {
            let (l, o) = (&self.lists.pairs, o as usize);
            let at = |p: usize| self.springs.at(p);
            for p in l.start[o] as usize..l.start[o + 1] as usize {
                let (xi, roll) = at(p);
                if xi != Vec3::zeros() || roll != Vec3::zeros() {
                    springs.push((old_id[o], old_id[l.pj[p] as usize], xi, roll));
                }
            }
            for &p in &l.rev_pair[l.rev_start[o] as usize..l.rev_start[o + 1] as usize] {
                let p = p as usize;
                let (xi, roll) = at(p);
                if xi != Vec3::zeros() || roll != Vec3::zeros() {
                    springs.push((old_id[l.pi[p] as usize], old_id[o], xi, roll));
                }
            }
        }
        w.extend([self.walls.hist[i].len() as u64, springs.len() as u64]);
        debug_assert_eq!(w.len(), HEAD);
        for h in &self.walls.hist[i] {
            w.push(u64::from(h.obj));
            push3(&mut w, &h.point);
            push3(&mut w, &h.h.xi);
            push3(&mut w, &h.h.roll);
            w.push(u64::from(h.h.formed));
        }
        for (a, b, xi, roll) in &springs {
            w.extend([*a, *b]);
            push3(&mut w, xi);
            push3(&mut w, roll);
        }
        w
    }

    /// Append the particle of record `w` (sent by [`Solver::pack_record`]).
    pub(super) fn unpack_record(&mut self, w: &[u64]) -> Arrival {
        let index = self.len();
        self.id.push(w[0]);
        self.ids.insert(w[0]);
        self.phase1.push(w[1] as u32);
        self.diameter.push(f(w[2]));
        self.radius.push(f(w[3]));
        self.mass.push(f(w[4]));
        self.inv_mass.push(f(w[5]));
        self.inv_inertia.push(f(w[6]));
        self.pos.push(v3(&w[7..]));
        self.vel.push(v3(&w[10..]));
        self.omega.push(v3(&w[13..]));
        self.force.push(v3(&w[16..]));
        self.torque.push(v3(&w[19..]));
        let (nw, ns) = (w[22] as usize, w[23] as usize);
        let mut k = HEAD;
        let mut walls = Vec::with_capacity(nw);
        for _ in 0..nw {
            let r = &w[k..k + WALL_WORDS];
            walls.push(WallHist {
                obj: r[0] as u32,
                point: v3(&r[1..]),
                h: PairHist {
                    xi: v3(&r[4..]),
                    roll: v3(&r[7..]),
                    formed: r[10] != 0,
                },
            });
            k += WALL_WORDS;
        }
        self.walls.hist.push(walls);
        let springs = (0..ns)
            .map(|s| {
                let r = &w[k + s * PAIR_WORDS..k + (s + 1) * PAIR_WORDS];
                (r[0], r[1], v3(&r[2..]), v3(&r[5..]))
            })
            .collect();
        Arrival { index, springs }
    }

    /// After the new list is built and the staying particles' springs carried: the arrivals'
    /// copies (`at`: each arrival's index in the new list).
    pub(super) fn take_arrival_springs(&mut self, arrivals: &[Arrival], at: &[usize]) {
        for (a, &x) in arrivals.iter().zip(at) {
            for &(owner, partner, xi, roll) in &a.springs {
                if let Some(p) = self.lists.copy_slot(x, owner, partner) {
                    self.springs.set(p, xi, roll);
                }
            }
        }
    }
}
