//! The solver's complete state as plain data, for checkpoints: [`Solver::capture_state`] and
//! [`Solver::restore_state`] (an inlet's is `InletState`, in `inlet.rs`).
//!
//! A solver restored into one built from the same configuration continues bit for bit as
//! the one captured would have: every array that a later step reads is carried in its
//! current order (the spatial sort's), with the pair list in its order and its springs, the
//! wall springs and wall candidates, the neighbour list's reference positions and
//! half-skins, the packed copies the kernels read (`kin`, `kp`), the look-ahead, the
//! rebuild and sort counters, the stability guard's energy budget, time and step. What is
//! rewritten before it is read (the partners' force shares, the scratch buffers) and what
//! only describes the run (warnings, wall-clock clocks) is not carried. The solver knows
//! nothing of files: `serde` derives let a caller choose the encoding.
//!
//! Fields captured, by solver field: `time step dt t_c v_pred dt_sized_for hertz_v_ref
//! has_spin`, the guard's `every budget scale ready`; per particle `id phase1 diameter radius
//! mass inv_mass inv_inertia pos vel omega force torque`, the lists' `x_build half_skin` and
//! the wall springs `walls.hist`; `kin` (v, w; m and phase are re-derived from `mass` and
//! `phase1`), `kp`, `v_max`; the pair list `lists.pairs` (`start pi pj rev_start rev_pos`)
//! with its springs and touch flags (`springs.xi roll touch`); the wall candidates
//! (`walls.start obj tri`) and when they were found (`walls.built_at`: a moving wall's pose
//! then is a function of it); the lists' `skin look_ahead need_rebuild pending_gap rebuilds
//! last_sort`, `forces_valid next_frame`, what left through each outlet (`outlets`), and the
//! rigid groups' particles as given (`rigid`: checked, not restored; their poses follow from
//! the time).
//! Re-derived on restore: `ids` (the id set), `summary.skin`, `partner_out` (sized to the
//! pair list), the lists' ids and owned count.

use std::collections::HashSet;
use std::sync::Arc;
use std::time::Instant;

use polydem_core::Vec3;
use serde::{Deserialize, Serialize};

use crate::domain::GhostTable;
use crate::error::{SolverError, state_err};
use crate::exact::ExactSum;
use crate::kin::Kin;
use crate::neighbor::PairList;
use crate::outlet::OutletStats;

use super::Solver;
use super::pairs::PartnerOut;
use super::wall_contacts::{PairHist, WallHist};

fn a3(v: &Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn v3(a: &[f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

fn a3s(v: &[Vec3]) -> Vec<[f64; 3]> {
    v.iter().map(a3).collect()
}

fn v3s(v: &[[f64; 3]]) -> Vec<Vec3> {
    v.iter().map(v3).collect()
}

/// One wall contact's springs: the wall object, the contact point (m) it is matched by, the
/// tangential and the rolling spring.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WallSpring {
    /// Wall object (planes first, then meshes).
    pub obj: u32,
    /// Contact point, m.
    pub point: [f64; 3],
    /// Tangential spring, m.
    pub xi: [f64; 3],
    /// Rolling spring.
    pub roll: [f64; 3],
    /// JKR: the contact formed and holds (a bond in tension has no spring to show it).
    pub formed: bool,
}

/// The solver's state (see the module docs for what is carried).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct SolverState {
    pub time: f64,
    pub step: u64,
    pub dt: f64,
    pub t_c: f64,
    pub v_pred: f64,
    pub dt_sized_for: Vec<f64>,
    pub guard_every: u64,
    pub skin: f64,
    pub hertz_v_ref: f64,
    pub has_spin: bool,
    pub id: Vec<u64>,
    pub phase: Vec<u32>,
    pub diameter: Vec<f64>,
    pub radius: Vec<f64>,
    pub mass: Vec<f64>,
    pub inv_mass: Vec<f64>,
    pub inv_inertia: Vec<f64>,
    pub pos: Vec<[f64; 3]>,
    pub vel: Vec<[f64; 3]>,
    pub omega: Vec<[f64; 3]>,
    pub force: Vec<[f64; 3]>,
    pub torque: Vec<[f64; 3]>,
    pub kin_v: Vec<[f64; 3]>,
    pub kin_w: Vec<[f64; 3]>,
    pub kp: Vec<[f64; 4]>,
    pub v_max: f64,
    pub look_ahead: f64,
    pub x_build: Vec<[f64; 3]>,
    pub half_skin: Vec<f64>,
    pub pair_start: Vec<u32>,
    pub pair_i: Vec<u32>,
    pub pair_j: Vec<u32>,
    pub pair_rev_start: Vec<u32>,
    pub pair_rev_pos: Vec<u32>,
    pub pair_xi: Vec<[f64; 3]>,
    pub pair_roll: Vec<[f64; 3]>,
    pub pair_touch: Vec<u8>,
    pub wall_start: Vec<u32>,
    pub wall_obj: Vec<u32>,
    pub wall_tri: Vec<u32>,
    /// Offsets of each particle's wall springs in `wall_springs` (len n + 1).
    pub wall_spring_start: Vec<u32>,
    pub wall_springs: Vec<WallSpring>,
    pub need_rebuild: bool,
    pub pending_gap: f64,
    pub forces_valid: bool,
    pub energy_budget: f64,
    pub energy_scale: f64,
    pub energy_ready: bool,
    pub rebuilds: u64,
    /// When the wall candidates were found (a moving mesh's pose then bounds how far it has
    /// moved since), s.
    pub wall_built_at: f64,
    pub last_sort: Option<u64>,
    pub next_frame: Option<f64>,
    /// What left through each outlet.
    pub outlets: Vec<OutletStats>,
    /// A run shared among ranks, gathered (`Solver::capture_gathered`): every particle as a
    /// record (its length, then its words: state, wall springs, packed velocities, build
    /// position and half-skin, pair springs and touch flags keyed by ids), in id order; the
    /// per-particle and list arrays above are then empty. Empty for a one-process state.
    pub particles: Vec<u64>,
    /// Whether this is a gathered state (`particles` holds the particles, maybe none).
    pub gathered: bool,
    /// The rigid groups' particles as the solver was built with them (per particle: phase,
    /// id, and the bits of its diameter and given position; their pose is a function of the
    /// time): a restore refuses a state whose groups differ from the solver's.
    pub rigid: Vec<u64>,
}

impl SolverState {
    /// The largest particle id the state holds (None when it holds none); a damaged gathered
    /// state is read as far as its records go (its restore refuses it).
    pub fn max_id(&self) -> Option<u64> {
        if !self.gathered {
            return self.id.iter().copied().max();
        }
        let (w, mut k, mut best) = (&self.particles, 0usize, None);
        while let Some(&len) = w.get(k) {
            best = w.get(k + 1).copied().max(best);
            k = match usize::try_from(len).ok().and_then(|l| k.checked_add(1 + l)) {
                Some(next) => next,
                None => break,
            };
        }
        best
    }
}

impl Solver {
    /// The complete state (see [`SolverState`]). With a sub-domain and particles taken in
    /// since the last rebuild, the gathered form (the ghosts of the last build cannot be
    /// told from the positions alone then; the gathered restore lists the particles again).
    pub fn capture_state(&self) -> SolverState {
        if self.ranks() == 1 && self.domain.is_some() && self.lists.pending_gap.is_finite() {
            return self
                .capture_gathered()
                .expect("one rank holds the whole run");
        }
        self.capture_plain()
    }

    /// The state in this solver's own order (one process).
    pub(super) fn capture_plain(&self) -> SolverState {
        let n = self.id.len();
        let mut wall_spring_start = vec![0u32];
        let mut wall_springs = Vec::new();
        for hs in &self.walls.hist {
            wall_springs.extend(hs.iter().map(|w| WallSpring {
                obj: w.obj,
                point: a3(&w.point),
                xi: a3(&w.h.xi),
                roll: a3(&w.h.roll),
                formed: w.h.formed,
            }));
            wall_spring_start.push(wall_springs.len() as u32);
        }
        SolverState {
            time: self.time,
            step: self.step,
            dt: self.dt,
            t_c: self.t_c,
            v_pred: self.v_pred,
            dt_sized_for: self.dt_sized_for.clone(),
            guard_every: self.guard.every,
            skin: self.lists.skin,
            hertz_v_ref: self.hertz_v_ref,
            has_spin: self.has_spin,
            id: self.id.clone(),
            phase: self.phase1.clone(),
            diameter: self.diameter.clone(),
            radius: self.radius.clone(),
            mass: self.mass.clone(),
            inv_mass: self.inv_mass.clone(),
            inv_inertia: self.inv_inertia.clone(),
            pos: a3s(&self.pos),
            vel: a3s(&self.vel),
            omega: a3s(&self.omega),
            force: a3s(&self.force),
            torque: a3s(&self.torque),
            // The owned particles' entries: the ghosts' are re-derived on restore.
            kin_v: self.kin.iter().take(n).map(|k| a3(&k.v)).collect(),
            kin_w: self.kin.iter().take(n).map(|k| a3(&k.w)).collect(),
            kp: self.kp.iter().take(n).copied().collect(),
            v_max: self.v_max,
            look_ahead: self.lists.look_ahead,
            x_build: a3s(&self.lists.x_build),
            half_skin: self.lists.half_skin.clone(),
            pair_start: self.lists.pairs.start.clone(),
            pair_i: self.lists.pairs.pi.clone(),
            pair_j: self.lists.pairs.pj.clone(),
            pair_rev_start: self.lists.pairs.rev_start.clone(),
            pair_rev_pos: self.lists.pairs.rev_pos.clone(),
            pair_xi: a3s(&self.springs.xi),
            pair_roll: a3s(&self.springs.roll),
            pair_touch: self.springs.touch.clone(),
            wall_start: self.walls.start.clone(),
            wall_obj: self.walls.obj.clone(),
            wall_tri: self.walls.tri.clone(),
            wall_spring_start,
            wall_springs,
            need_rebuild: self.lists.need_rebuild,
            pending_gap: self.lists.pending_gap,
            forces_valid: self.forces_valid,
            energy_budget: self.guard.budget,
            energy_scale: self.guard.scale,
            energy_ready: self.guard.ready,
            rebuilds: self.lists.rebuilds,
            wall_built_at: self.walls.built_at,
            last_sort: self.lists.last_sort,
            next_frame: self.next_frame,
            outlets: self.outlets.iter().map(|o| o.1.clone()).collect(),
            particles: Vec::new(),
            gathered: false,
            rigid: self.walls.group_reference_words(),
        }
    }

    /// The run-wide values of `s` (time, step, time step, skin, guard, counters), the same on
    /// every rank.
    pub(super) fn restore_scalars(&mut self, s: &SolverState) {
        self.time = s.time;
        self.step = s.step;
        self.dt = s.dt;
        self.t_c = s.t_c;
        self.v_pred = s.v_pred;
        self.dt_sized_for.clone_from(&s.dt_sized_for);
        self.guard.every = s.guard_every;
        self.lists.skin = s.skin;
        self.summary.skin = s.skin;
        self.hertz_v_ref = s.hertz_v_ref;
        self.has_spin = s.has_spin;
        self.v_max = s.v_max;
        self.lists.look_ahead = s.look_ahead;
        self.lists.need_rebuild = s.need_rebuild;
        self.lists.pending_gap = s.pending_gap;
        self.forces_valid = s.forces_valid;
        self.guard.budget = s.energy_budget;
        self.guard.events = ExactSum::new();
        self.guard.scale = s.energy_scale;
        self.guard.ready = s.energy_ready;
        self.lists.rebuilds = s.rebuilds;
        self.walls.mark_built(s.wall_built_at, s.skin);
        self.walls.set_time(s.time);
        self.lists.last_sort = s.last_sort;
        self.next_frame = s.next_frame;
        for (o, st) in self.outlets.iter_mut().zip(&s.outlets) {
            o.1 = st.clone();
        }
        self.stats_clock = (Instant::now(), self.step);
    }

    /// Replace this solver's state by `s`, captured from a solver built from the same
    /// configuration (same phases, walls and contact law; the thread count may differ).
    ///
    /// # Errors
    /// [`SolverError::State`] naming the field when the state does not fit this solver or
    /// breaks an invariant a later step relies on (`state_check.rs` lists them: array
    /// lengths, phases, walls and triangles, duplicate ids, non-finite or far-off values,
    /// the pair list's and the wall lists' indices, the time step); the solver is
    /// unchanged then.
    pub fn restore_state(&mut self, s: SolverState) -> Result<(), SolverError> {
        if s.rigid != self.walls.group_reference_words() {
            return Err(state_err(
                "rigid",
                "its rigid groups' particles differ from the ones this run was built with",
            ));
        }
        if s.gathered {
            let pool = Arc::clone(&self.pool);
            return pool.install(|| self.restore_gathered(s));
        }
        if self.ranks() > 1 {
            return Err(state_err(
                "gathered",
                "was written by a run on one process: it continues on one rank only (a run \
                 on several ranks writes one that continues on any number)",
            ));
        }
        // Everything the ghosts of the build positions are made from first, then the list
        // that indexes them.
        let d_max = s.diameter.iter().copied().fold(0.0, f64::max);
        self.check_scalars(&s, d_max)?;
        self.check_plain(&s)?;
        let n = s.id.len();
        let m = s.pair_j.len();
        // In a periodic box the list also indexes the ghosts of the last build: they are a
        // function of the positions then (`x_build`), the diameters and the skin.
        let ghosts = if self.domain.is_some() && s.x_build.len() == n {
            let (d, r, id, h, skin) = (
                std::mem::replace(&mut self.diameter, s.diameter.clone()),
                std::mem::replace(
                    &mut self.radius,
                    s.diameter.iter().map(|d| 0.5 * d).collect(),
                ),
                std::mem::replace(&mut self.id, s.id.clone()),
                std::mem::replace(&mut self.lists.half_skin, s.half_skin.clone()),
                std::mem::replace(&mut self.lists.skin, s.skin),
            );
            let g = self.ghost_layer_at(&v3s(&s.x_build));
            self.diameter = d;
            self.radius = r;
            self.id = id;
            self.lists.half_skin = h;
            self.lists.skin = skin;
            g
        } else {
            GhostTable::default()
        };
        Self::check_pair_list(&s, n + ghosts.len())?;
        let ids: HashSet<u64> = s.id.iter().copied().collect();
        let wall_hist = (0..n)
            .map(|k| {
                let (a, b) = (
                    s.wall_spring_start[k] as usize,
                    s.wall_spring_start[k + 1] as usize,
                );
                s.wall_springs[a..b]
                    .iter()
                    .map(|w| WallHist {
                        obj: w.obj,
                        point: v3(&w.point),
                        h: PairHist {
                            xi: v3(&w.xi),
                            roll: v3(&w.roll),
                            formed: w.formed,
                        },
                    })
                    .collect()
            })
            .collect();
        self.kin = s
            .kin_v
            .iter()
            .zip(&s.kin_w)
            .enumerate()
            .map(|(i, (v, w))| Kin {
                v: v3(v),
                w: v3(w),
                m: s.mass[i],
                phase: u64::from(s.phase[i] - 1),
            })
            .collect();
        self.restore_scalars(&s);
        self.ids = ids;
        self.id = s.id;
        self.phase1 = s.phase;
        self.diameter = s.diameter;
        self.radius = s.radius;
        self.mass = s.mass;
        self.inv_mass = s.inv_mass;
        self.inv_inertia = s.inv_inertia;
        self.pos = v3s(&s.pos);
        self.vel = v3s(&s.vel);
        self.omega = v3s(&s.omega);
        self.force = v3s(&s.force);
        self.torque = v3s(&s.torque);
        self.kp = s.kp;
        self.lists.x_build = v3s(&s.x_build);
        self.lists.half_skin = s.half_skin;
        let mut rev_pair = vec![0u32; m];
        for (p, &slot) in s.pair_rev_pos.iter().enumerate() {
            rev_pair[slot as usize] = p as u32;
        }
        self.lists.pairs = PairList {
            start: s.pair_start,
            pi: s.pair_i,
            pj: s.pair_j,
            rev_start: s.pair_rev_start,
            rev_pos: s.pair_rev_pos,
            rev_pair,
        };
        // The list indexes the particles as they are now (captured in the list's order),
        // then the ghosts.
        self.lists.id.clone_from(&self.id);
        self.lists.id.extend_from_slice(&ghosts.id);
        self.lists.owned = n;
        self.lists.removed_map = None;
        self.ghosts = ghosts;
        if self.kin.len() >= n && self.kp.len() >= n {
            self.forward_ghosts();
        }
        self.springs.xi = v3s(&s.pair_xi);
        self.springs.roll = v3s(&s.pair_roll);
        self.springs.touch = s.pair_touch;
        self.partner_out.clear();
        self.partner_out.resize_with(m, PartnerOut::default);
        self.walls.start = s.wall_start;
        self.walls.obj = s.wall_obj;
        self.walls.tri = s.wall_tri;
        self.walls.hist = wall_hist;
        Ok(())
    }
}
