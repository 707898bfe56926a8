//! Particles leaving the run through outlets: the mirror of `inject.rs`. Every per-particle
//! array is compacted in order (so the survivors keep their relative order and the spatial
//! sort stays as good as it was), the id set forgets the removed ids, wall springs go with
//! their particle, and the pair springs of surviving pairs are carried by the rebuild that
//! follows at once, through the map of old to new indices (pairs with a removed particle are
//! dropped). `kp`/`kin` (owned particles, then ghosts) are rewritten by that rebuild.

use polydem_core::Vec3;
use rayon::prelude::*;

use crate::outlet::OutletStats;

use super::{GRAIN, Solver};

impl Solver {
    /// Check the outlets after a drift: remove the particles that reached one and count them.
    /// True when any was removed (the lists then need the rebuild that `need_rebuild` asks).
    pub(super) fn apply_outlets(&mut self) -> bool {
        if self.outlets.is_empty() {
            return false;
        }
        let outlets = &self.outlets;
        // In a periodic box, a centre past a face (it is wrapped at the next rebuild only) is
        // tested where it is in the period: one shift back, exact as the wrap's.
        let fold = self.domain.as_ref().map(|d| (d.global_box(), d.periodic()));
        let folded = |p: &Vec3| -> Vec3 {
            let Some(((lo, hi), per)) = fold else {
                return *p;
            };
            let mut q = *p;
            for k in (0..3).filter(|&k| per[k]) {
                let l = hi[k] - lo[k];
                if q[k] < lo[k] {
                    q[k] += l;
                } else if q[k] >= hi[k] {
                    q[k] -= l;
                }
            }
            q
        };
        // Most steps remove nothing: look before building the per-particle list.
        if !self
            .pos
            .par_iter()
            .with_max_len(GRAIN)
            .any(|p| outlets.iter().any(|o| o.0.contains(&folded(p))))
        {
            return false;
        }
        // The first outlet (in the configuration's order) that holds each centre.
        let hit: Vec<u32> = self
            .pos
            .par_iter()
            .with_max_len(GRAIN)
            .map(|p| {
                let p = folded(p);
                outlets
                    .iter()
                    .position(|o| o.0.contains(&p))
                    .map_or(u32::MAX, |k| k as u32)
            })
            .collect();
        let keep: Vec<bool> = hit.iter().map(|&h| h == u32::MAX).collect();
        for (i, &h) in hit.iter().enumerate() {
            if h != u32::MAX {
                let ph = self.phase1[i] as usize - 1;
                let st = &mut self.outlets[h as usize].1;
                st.count[ph] += 1;
                st.mass[ph] += self.mass[i];
                st.last = Some(self.time);
                // The energy it carries leaves the guard's budget with it.
                let (m, r) = (self.mass[i], self.radius[i]);
                self.guard.events.add(
                    -(0.5 * m * self.vel[i].norm_squared()
                        + 0.2 * m * r * r * self.omega[i].norm_squared()
                        - m * self.gravity.dot(&self.pos[i])),
                );
            }
        }
        self.remove_where(&keep);
        true
    }

    /// Remove the particles with `keep[i] == false`; the lists are left for the next rebuild,
    /// which `need_rebuild` asks for (nothing may read them before it).
    pub(super) fn remove_where(&mut self, keep: &[bool]) {
        let n = self.len();
        debug_assert_eq!(keep.len(), n);
        // New index of each old one (u32::MAX: removed).
        let mut new_of_old = vec![u32::MAX; n];
        let mut next = 0u32;
        for (i, &k) in keep.iter().enumerate() {
            if k {
                new_of_old[i] = next;
                next += 1;
            }
        }
        for i in (0..n).filter(|&i| !keep[i]) {
            self.ids.remove(&self.id[i]);
        }
        fn compact<T>(v: &mut Vec<T>, keep: &[bool]) {
            let mut k = keep.iter();
            v.retain(|_| *k.next().unwrap_or(&true));
        }
        compact(&mut self.id, keep);
        compact(&mut self.phase1, keep);
        compact(&mut self.diameter, keep);
        compact(&mut self.radius, keep);
        compact(&mut self.mass, keep);
        compact(&mut self.inv_mass, keep);
        compact(&mut self.inv_inertia, keep);
        compact(&mut self.pos, keep);
        compact(&mut self.vel, keep);
        compact(&mut self.omega, keep);
        compact(&mut self.force, keep);
        compact(&mut self.torque, keep);
        compact(&mut self.walls.hist, keep);
        // Pair springs stay with the old list, which keeps indexing the particles as they were
        // (its ids in `lists.id`); the rebuild carries them through this map, composed with any
        // earlier removal since that list was built (removed particles map to nothing, so their
        // pairs are dropped; their ghosts vanish with the new ghost layer).
        let map = match self.lists.removed_map.take() {
            None => new_of_old,
            Some(prev) => then(&prev, &new_of_old),
        };
        self.lists.removed_map = Some(map);
        self.springs.touch.clear();
        self.partner_out.clear();
        // Rewritten by the rebuild.
        self.lists.x_build.clear();
        self.lists.half_skin.clear();
        self.lists.need_rebuild = true;
        self.forces_valid = false;
    }

    /// What left through each outlet so far, in the configuration's order.
    pub fn outlet_stats(&self) -> Vec<(&str, &OutletStats)> {
        self.outlets
            .iter()
            .zip(&self.outlet_names)
            .map(|(o, n)| (n.as_str(), &o.1))
            .collect()
    }
}

/// The index map `first` followed by `second` (`u32::MAX`, removed, stays removed).
pub(super) fn then(first: &[u32], second: &[u32]) -> Vec<u32> {
    first
        .iter()
        .map(|&k| {
            if k == u32::MAX {
                u32::MAX
            } else {
                second[k as usize]
            }
        })
        .collect()
}
