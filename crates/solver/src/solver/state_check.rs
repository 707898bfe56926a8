//! What a restored state must satisfy before any of it is taken: every invariant a later
//! step relies on, checked on the plain data of a [`SolverState`] against the solver it goes
//! into, each refusal a [`SolverError::State`] naming the field (`pos[12]`,
//! `particles[3].diameter`, `pair_rev_pos`) and what is wrong. A checkpoint passes the file's
//! own checks (length, CRC-32) when it was edited and resealed, or written by a buggy
//! writer; without these a wrong index panics in the neighbour grid, a NaN spreads through
//! every contact and a far-off position loops the cell sizing.
//!
//! Checked: the run-wide values (time, time step against the time-step rule and the
//! collision time of the diameters it was sized for, skin, guard, counters, outlets); per
//! particle its phase, a finite positive diameter with the radius, mass and inertia the
//! solver derives from it (bit for bit), finite motion, positions whose differences stay
//! finite (the grid spans them) and, in a periodic box, build positions inside the box and
//! positions within one period of it, a ghost width the decomposition holds; the pair
//! list's offsets, owners, partners and reverse index (a permutation consistent with the
//! partners); the wall candidates (each a wall and a triangle of it) and the wall springs;
//! in a gathered state each record's layout and its pair springs naming existing ids, one
//! of them its own.

use std::collections::HashSet;

use polydem_core::Vec3;

use crate::config::TimeStepRule;
use crate::error::{SolverError, state_err};

use super::checkpoint::SolverState;
use super::migrate::{HEAD, WALL_WORDS};
use super::{Solver, sphere_mass};

/// The largest |coordinate| a restored position may have: the difference of any two stays
/// finite, so the neighbour grid's extent does.
pub(super) const MAX_COORD: f64 = f64::MAX / 4.0;

/// Words after a gathered record's migration part: packed velocity and spin (6), build
/// position (3), half-skin (1), the count of pair entries (1).
pub(super) const EXTRA: usize = 11;
/// Words per pair entry of a gathered record: owner id, partner id, tangential (3), rolling
/// (3), touch.
pub(super) const PAIR: usize = 9;

/// One particle of a state, in either form.
pub(super) struct Particle {
    pub(super) id: u64,
    pub(super) phase: u64,
    pub(super) diameter: f64,
    pub(super) radius: f64,
    pub(super) mass: f64,
    pub(super) inv_mass: f64,
    pub(super) inv_inertia: f64,
    pub(super) pos: Vec3,
    pub(super) vel: Vec3,
    pub(super) omega: Vec3,
    pub(super) force: Vec3,
    pub(super) torque: Vec3,
    pub(super) x_build: Vec3,
    pub(super) half_skin: f64,
    /// The packed velocity and spin, where the state carries them.
    pub(super) kin: Option<(Vec3, Vec3)>,
}

fn finite3(v: &Vec3) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn v3(a: &[f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

fn w3(w: &[u64]) -> Vec3 {
    Vec3::new(
        f64::from_bits(w[0]),
        f64::from_bits(w[1]),
        f64::from_bits(w[2]),
    )
}

/// Whether `v` are CSR offsets over `len` entries: from 0, never decreasing, ending at `len`.
fn offsets(v: &[u32], rows: usize, len: usize) -> bool {
    v.len() == rows + 1
        && v[0] == 0
        && v.windows(2).all(|w| w[0] <= w[1])
        && v[rows] as usize == len
}

impl Solver {
    /// The run-wide values of `s`, and the ghost width its largest diameter `d_max` needs.
    pub(super) fn check_scalars(&mut self, s: &SolverState, d_max: f64) -> Result<(), SolverError> {
        let n_ph = self.phases_density.len();
        if !(s.time.is_finite() && s.time >= 0.0) {
            return Err(state_err("time", format!("{} is not a time ≥ 0 s", s.time)));
        }
        if !(s.dt.is_finite() && s.dt >= 0.0) {
            return Err(state_err(
                "dt",
                format!("{} is not a time step ≥ 0 s", s.dt),
            ));
        }
        if s.dt_sized_for.len() != n_ph {
            return Err(state_err(
                "dt_sized_for",
                format!(
                    "{} entries for the scene's {n_ph} phases",
                    s.dt_sized_for.len()
                ),
            ));
        }
        for (k, (&d, declared)) in s.dt_sized_for.iter().zip(&self.phases_min_d).enumerate() {
            if !(d > 0.0) || declared.is_some_and(|m| d > m) {
                return Err(state_err(
                    format!("dt_sized_for[{k}]"),
                    format!(
                        "{d} m is not a diameter > 0 at most phase {}'s smallest ({declared:?})",
                        k + 1
                    ),
                ));
            }
        }
        if !(s.hertz_v_ref.is_finite() && s.hertz_v_ref > 0.0) {
            return Err(state_err(
                "hertz_v_ref",
                format!("{} is not a speed > 0 m/s", s.hertz_v_ref),
            ));
        }
        // The collision time is a function of those diameters (and the Hertz reference speed).
        let own = std::mem::replace(&mut self.hertz_v_ref, s.hertz_v_ref);
        let t_c = self.shortest_collision_time(&s.dt_sized_for);
        self.hertz_v_ref = own;
        if s.t_c.to_bits() != t_c.to_bits() {
            return Err(state_err(
                "t_c",
                format!(
                    "{} s is not the shortest collision time {t_c} s of the diameters in \
                     dt_sized_for",
                    s.t_c
                ),
            ));
        }
        let dt = match self.rule {
            TimeStepRule::Auto { factor } if t_c.is_finite() => t_c / factor,
            TimeStepRule::Auto { .. } => 0.0,
            TimeStepRule::Fixed { dt, .. } => dt,
        };
        if s.dt.to_bits() != dt.to_bits() {
            return Err(state_err(
                "dt",
                format!(
                    "{} s is not the scene's time step {dt} s for that collision time",
                    s.dt
                ),
            ));
        }
        if s.v_pred.to_bits() != (0.5 * s.dt).to_bits() {
            return Err(state_err("v_pred", format!("{} is not dt / 2", s.v_pred)));
        }
        if s.guard_every == 0 {
            return Err(state_err("guard_every", "0 steps between checks"));
        }
        if !(s.skin.is_finite() && s.skin >= 0.0)
            || (self.lists.skin_fixed && s.skin.to_bits() != self.lists.skin.to_bits())
        {
            return Err(state_err(
                "skin",
                format!("{} m is not the scene's neighbour skin", s.skin),
            ));
        }
        for (name, x) in [("v_max", s.v_max), ("look_ahead", s.look_ahead)] {
            if !(x.is_finite() && x >= 0.0) {
                return Err(state_err(name, format!("{x} is not finite and ≥ 0")));
            }
        }
        for (name, x) in [
            ("pending_gap", s.pending_gap),
            ("energy_budget", s.energy_budget),
            ("energy_scale", s.energy_scale),
        ] {
            if x.is_nan() || (name != "pending_gap" && !x.is_finite()) {
                return Err(state_err(name, format!("{x} is not a number")));
            }
        }
        if !(s.wall_built_at.is_finite() && s.wall_built_at <= s.time) {
            return Err(state_err(
                "wall_built_at",
                format!(
                    "{} s is not a time at or before the state's {} s",
                    s.wall_built_at, s.time
                ),
            ));
        }
        if let Some(k) = s.last_sort
            && k > s.step
        {
            return Err(state_err(
                "last_sort",
                format!("step {k} is after the state's step {}", s.step),
            ));
        }
        if let Some(t) = s.next_frame
            && !t.is_finite()
        {
            return Err(state_err("next_frame", format!("{t} is not a time")));
        }
        if s.outlets.len() != self.outlets.len() {
            return Err(state_err(
                "outlets",
                format!(
                    "{} outlets, the scene has {}",
                    s.outlets.len(),
                    self.outlets.len()
                ),
            ));
        }
        for (k, o) in s.outlets.iter().enumerate() {
            if o.count.len() != n_ph || o.mass.len() != n_ph {
                return Err(state_err(
                    format!("outlets[{k}]"),
                    format!("counts for other than the scene's {n_ph} phases"),
                ));
            }
            if o.mass.iter().any(|m| !(m.is_finite() && *m >= 0.0))
                || o.last.is_some_and(|t| !(t.is_finite() && t <= s.time))
            {
                return Err(state_err(
                    format!("outlets[{k}]"),
                    "a mass that is not finite and ≥ 0, or a last removal that is not a time \
                     at or before the state's",
                ));
            }
        }
        // The ghost width the particles need, in the decomposition the solver runs in.
        if let Some(d) = &self.domain {
            let w = d_max.max(self.max_diameter) + s.skin;
            d.check_width(w).map_err(|why| state_err("diameter", why))?;
            let (lo, hi) = d.global_box();
            for k in (0..3).filter(|&k| d.periodic()[k]) {
                let l = hi[k] - lo[k];
                if !(l > 2.0 * w) {
                    return Err(state_err(
                        "diameter",
                        format!(
                            "the largest diameter {d_max} m with the skin {} m is a ghost \
                             width {w} m, more than half the periodic box ({l} m)",
                            s.skin
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// One particle; `name` spells a field of it as the state does.
    pub(super) fn check_particle(
        &self,
        p: &Particle,
        name: &dyn Fn(&str) -> String,
    ) -> Result<(), SolverError> {
        let id = p.id;
        let n_ph = self.phases_density.len() as u64;
        if !(1..=n_ph).contains(&p.phase) {
            return Err(state_err(
                name("phase"),
                format!(
                    "particle {id}: phase {} is not configured (1..={n_ph})",
                    p.phase
                ),
            ));
        }
        let d = p.diameter;
        if !(d.is_finite() && d > 0.0) {
            return Err(state_err(
                name("diameter"),
                format!("particle {id}: {d} m is not a diameter > 0"),
            ));
        }
        let m = sphere_mass(self.phases_density[p.phase as usize - 1], d);
        let r = 0.5 * d;
        for (field, got, want) in [
            ("radius", p.radius, r),
            ("mass", p.mass, m),
            ("inv_mass", p.inv_mass, 1.0 / m),
            ("inv_inertia", p.inv_inertia, 1.0 / (0.4 * m * r * r)),
        ] {
            if got.to_bits() != want.to_bits() {
                return Err(state_err(
                    name(field),
                    format!("particle {id}: {got} is not the {want} its diameter and phase give"),
                ));
            }
        }
        for (field, v) in [("pos", &p.pos), ("x_build", &p.x_build)] {
            if !v.iter().all(|x| x.abs() <= MAX_COORD) {
                return Err(state_err(
                    name(field),
                    format!(
                        "particle {id}: {:?} is not a position (finite, |x| ≤ {MAX_COORD:e} m)",
                        [v.x, v.y, v.z]
                    ),
                ));
            }
        }
        for (field, v) in [
            ("vel", &p.vel),
            ("omega", &p.omega),
            ("force", &p.force),
            ("torque", &p.torque),
        ] {
            if !finite3(v) {
                return Err(state_err(
                    name(field),
                    format!("particle {id}: {:?} is not finite", [v.x, v.y, v.z]),
                ));
            }
        }
        if let Some((v, w)) = &p.kin
            && !(finite3(v) && finite3(w))
        {
            return Err(state_err(
                name("kin"),
                format!("particle {id}: a packed velocity that is not finite"),
            ));
        }
        if !(p.half_skin.is_finite() && p.half_skin >= 0.0) {
            return Err(state_err(
                name("half_skin"),
                format!("particle {id}: {} m is not a half-skin ≥ 0", p.half_skin),
            ));
        }
        // In a periodic box: built inside it (the wrap put it there), and within one period
        // of it now (the next wrap shifts by one period).
        if let Some(dom) = &self.domain {
            let (lo, hi) = dom.global_box();
            for k in (0..3).filter(|&k| dom.periodic()[k]) {
                let l = hi[k] - lo[k];
                let (b, x) = (p.x_build[k], p.pos[k]);
                if !(lo[k] <= b && b <= hi[k]) {
                    return Err(state_err(
                        name("x_build"),
                        format!(
                            "particle {id}: {b} m is outside the periodic box {}..{} m",
                            lo[k], hi[k]
                        ),
                    ));
                }
                if !(lo[k] - l <= x && x <= hi[k] + l) {
                    return Err(state_err(
                        name("pos"),
                        format!(
                            "particle {id}: {x} m is more than one period from the periodic \
                             box {}..{} m",
                            lo[k], hi[k]
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// A wall spring: an existing wall, finite values.
    fn check_wall_spring(
        &self,
        obj: u64,
        vals: [&Vec3; 3],
        field: &str,
        id: u64,
    ) -> Result<(), SolverError> {
        let n_walls = self.walls.count() as u64;
        if obj >= n_walls {
            return Err(state_err(
                field,
                format!("particle {id}: wall {obj} beyond the scene's {n_walls} walls"),
            ));
        }
        if !vals.iter().all(|v| finite3(v)) {
            return Err(state_err(
                field,
                format!("particle {id}: a contact point or spring that is not finite"),
            ));
        }
        Ok(())
    }

    /// Every per-particle array and the wall lists of a one-process state (the pair list
    /// after the ghosts of its build positions: [`Solver::check_pair_list`]).
    pub(super) fn check_plain(&self, s: &SolverState) -> Result<(), SolverError> {
        let n = s.id.len();
        let per_particle = [
            ("phase", s.phase.len()),
            ("diameter", s.diameter.len()),
            ("radius", s.radius.len()),
            ("mass", s.mass.len()),
            ("inv_mass", s.inv_mass.len()),
            ("inv_inertia", s.inv_inertia.len()),
            ("pos", s.pos.len()),
            ("vel", s.vel.len()),
            ("omega", s.omega.len()),
            ("force", s.force.len()),
            ("torque", s.torque.len()),
            ("x_build", s.x_build.len()),
            ("half_skin", s.half_skin.len()),
        ];
        for (name, len) in per_particle {
            if len != n {
                return Err(state_err(name, format!("{len} entries for {n} particles")));
            }
        }
        if s.kin_v.len() != s.kin_w.len() || s.kin_v.len() > n {
            return Err(state_err(
                "kin_v",
                format!(
                    "{} packed velocities and {} spins for {n} particles",
                    s.kin_v.len(),
                    s.kin_w.len()
                ),
            ));
        }
        if s.kp.len() > n {
            return Err(state_err(
                "kp",
                format!("{} entries for {n} particles", s.kp.len()),
            ));
        }
        if let Some(i) = s.kp.iter().position(|k| !k.iter().all(|x| x.is_finite())) {
            return Err(state_err(format!("kp[{i}]"), "not finite"));
        }
        let mut ids = HashSet::with_capacity(n);
        for i in 0..n {
            if !ids.insert(s.id[i]) {
                return Err(state_err(
                    format!("id[{i}]"),
                    format!("particle id {} appears twice", s.id[i]),
                ));
            }
            let p = Particle {
                id: s.id[i],
                phase: u64::from(s.phase[i]),
                diameter: s.diameter[i],
                radius: s.radius[i],
                mass: s.mass[i],
                inv_mass: s.inv_mass[i],
                inv_inertia: s.inv_inertia[i],
                pos: v3(&s.pos[i]),
                vel: v3(&s.vel[i]),
                omega: v3(&s.omega[i]),
                force: v3(&s.force[i]),
                torque: v3(&s.torque[i]),
                x_build: v3(&s.x_build[i]),
                half_skin: s.half_skin[i],
                kin: (i < s.kin_v.len()).then(|| (v3(&s.kin_v[i]), v3(&s.kin_w[i]))),
            };
            self.check_particle(&p, &|f| format!("{f}[{i}]"))?;
        }
        // Wall candidates: a wall, and a triangle of it (a plane's is 0).
        if !offsets(&s.wall_start, n, s.wall_obj.len()) {
            return Err(state_err(
                "wall_start",
                format!("not the offsets of {n} particles' wall candidates"),
            ));
        }
        if s.wall_tri.len() != s.wall_obj.len() {
            return Err(state_err(
                "wall_tri",
                format!(
                    "{} triangles for {} wall candidates",
                    s.wall_tri.len(),
                    s.wall_obj.len()
                ),
            ));
        }
        let planes = self.walls.planes.len();
        for (c, (&o, &t)) in s.wall_obj.iter().zip(&s.wall_tri).enumerate() {
            let o = o as usize;
            // A candidate's second index: a plane's 0, a mesh's triangle, a rigid group's sphere.
            let meshes = self.walls.meshes.len();
            let tris = match o.checked_sub(planes) {
                None => Some(1),
                Some(m) if m < meshes => Some(self.walls.meshes[m].tris.len()),
                Some(m) => self.walls.groups.get(m - meshes).map(|g| g.ids.len()),
            };
            let Some(tris) = tris else {
                return Err(state_err(
                    format!("wall_obj[{c}]"),
                    format!("wall {o} beyond the scene's {} walls", self.walls.count()),
                ));
            };
            if t as usize >= tris {
                return Err(state_err(
                    format!("wall_tri[{c}]"),
                    format!(
                        "triangle (or sphere) {t} of wall {o}, which has {tris} (a plane's is 0)"
                    ),
                ));
            }
        }
        if !offsets(&s.wall_spring_start, n, s.wall_springs.len()) {
            return Err(state_err(
                "wall_spring_start",
                format!("not the offsets of {n} particles' wall springs"),
            ));
        }
        for i in 0..n {
            let (a, b) = (
                s.wall_spring_start[i] as usize,
                s.wall_spring_start[i + 1] as usize,
            );
            for (k, w) in s.wall_springs[a..b].iter().enumerate() {
                self.check_wall_spring(
                    u64::from(w.obj),
                    [&v3(&w.point), &v3(&w.xi), &v3(&w.roll)],
                    &format!("wall_springs[{}]", a + k),
                    s.id[i],
                )?;
            }
        }
        Ok(())
    }

    /// The pair list of a one-process state: CSR by owner over `n_all` particles and ghosts,
    /// owners and partners in range, the reverse index a permutation grouping the pairs by
    /// partner, springs and flags one per pair.
    pub(super) fn check_pair_list(s: &SolverState, n_all: usize) -> Result<(), SolverError> {
        let m = s.pair_j.len();
        let lens = [
            ("pair_i", s.pair_i.len()),
            ("pair_rev_pos", s.pair_rev_pos.len()),
            ("pair_touch", s.pair_touch.len()),
        ];
        for (name, len) in lens {
            if len != m {
                return Err(state_err(name, format!("{len} entries for {m} pairs")));
            }
        }
        for (name, len) in [
            ("pair_xi", s.pair_xi.len()),
            ("pair_roll", s.pair_roll.len()),
        ] {
            if len != 0 && len != m {
                return Err(state_err(name, format!("{len} springs for {m} pairs")));
            }
        }
        for (name, v) in [
            ("pair_start", &s.pair_start),
            ("pair_rev_start", &s.pair_rev_start),
        ] {
            if !offsets(v, n_all, m) {
                return Err(state_err(
                    name,
                    format!(
                        "not the offsets of {m} pairs over {n_all} particles and ghosts (its \
                         {} entries)",
                        v.len()
                    ),
                ));
            }
        }
        for i in 0..n_all {
            for p in s.pair_start[i] as usize..s.pair_start[i + 1] as usize {
                if s.pair_i[p] as usize != i {
                    return Err(state_err(
                        format!("pair_i[{p}]"),
                        format!("owner {} in owner {i}'s row", s.pair_i[p]),
                    ));
                }
            }
        }
        if let Some(p) = s.pair_j.iter().position(|&j| j as usize >= n_all) {
            return Err(state_err(
                format!("pair_j[{p}]"),
                format!(
                    "partner {} beyond {n_all} particles and ghosts",
                    s.pair_j[p]
                ),
            ));
        }
        let mut pair_of = vec![u32::MAX; m];
        for (p, &slot) in s.pair_rev_pos.iter().enumerate() {
            match pair_of.get_mut(slot as usize) {
                Some(q) if *q == u32::MAX => *q = p as u32,
                _ => {
                    return Err(state_err(
                        format!("pair_rev_pos[{p}]"),
                        format!("slot {slot} is out of range or taken twice"),
                    ));
                }
            }
        }
        for j in 0..n_all {
            let slots = s.pair_rev_start[j] as usize..s.pair_rev_start[j + 1] as usize;
            for &p in &pair_of[slots] {
                let p = p as usize;
                if s.pair_j[p] as usize != j {
                    return Err(state_err(
                        format!("pair_rev_pos[{p}]"),
                        format!(
                            "pair {p} of partner {} is in partner {j}'s slots",
                            s.pair_j[p]
                        ),
                    ));
                }
            }
        }
        for (name, v) in [("pair_xi", &s.pair_xi), ("pair_roll", &s.pair_roll)] {
            if let Some(p) = v.iter().position(|a| !a.iter().all(|x| x.is_finite())) {
                return Err(state_err(format!("{name}[{p}]"), "not finite"));
            }
        }
        Ok(())
    }

    /// Record `k` of a gathered state (`r`: its words), as a particle.
    pub(super) fn check_record(&self, k: usize, r: &[u64]) -> Result<Particle, SolverError> {
        let field = |f: &str| format!("particles[{k}].{f}");
        let cut = |what: &str| state_err(field(what), "the record is cut short or too long");
        if r.len() < HEAD {
            return Err(cut("length"));
        }
        let id = r[0];
        if r[23] != 0 {
            return Err(state_err(
                field("pair_springs"),
                format!("particle {id}: a gathered record carries its springs after its build"),
            ));
        }
        let nw = usize::try_from(r[22]).unwrap_or(usize::MAX);
        let base = nw
            .checked_mul(WALL_WORDS)
            .and_then(|x| x.checked_add(HEAD))
            .filter(|&b| r.len() >= b + EXTRA)
            .ok_or_else(|| cut("wall_springs"))?;
        let np = usize::try_from(r[base + EXTRA - 1]).unwrap_or(usize::MAX);
        if np
            .checked_mul(PAIR)
            .and_then(|x| x.checked_add(base + EXTRA))
            != Some(r.len())
        {
            return Err(cut("pairs"));
        }
        for h in 0..nw {
            let w = &r[HEAD + h * WALL_WORDS..];
            self.check_wall_spring(
                w[0],
                [&w3(&w[1..]), &w3(&w[4..]), &w3(&w[7..])],
                &format!("particles[{k}].wall_springs[{h}]"),
                id,
            )?;
        }
        let e = &r[base..];
        let p = Particle {
            id,
            phase: r[1],
            diameter: f64::from_bits(r[2]),
            radius: f64::from_bits(r[3]),
            mass: f64::from_bits(r[4]),
            inv_mass: f64::from_bits(r[5]),
            inv_inertia: f64::from_bits(r[6]),
            pos: w3(&r[7..]),
            vel: w3(&r[10..]),
            omega: w3(&r[13..]),
            force: w3(&r[16..]),
            torque: w3(&r[19..]),
            x_build: w3(&e[6..]),
            half_skin: f64::from_bits(e[9]),
            kin: Some((w3(&e[0..]), w3(&e[3..]))),
        };
        self.check_particle(&p, &field)?;
        for q in 0..np {
            let w = &e[EXTRA + q * PAIR..EXTRA + (q + 1) * PAIR];
            if !(finite3(&w3(&w[2..])) && finite3(&w3(&w[5..]))) || w[8] > u64::from(u8::MAX) {
                return Err(state_err(
                    format!("particles[{k}].pairs[{q}]"),
                    format!("particle {id}: a spring that is not finite or a touch flag > 255"),
                ));
            }
            if w[0] != id && w[1] != id {
                return Err(state_err(
                    format!("particles[{k}].pairs[{q}]"),
                    format!(
                        "particle {id}: a spring of the pair ({}, {}) it is not in",
                        w[0], w[1]
                    ),
                ));
            }
        }
        Ok(p)
    }

    /// The pair springs of gathered record `k` name particles of the state (`ids`).
    pub(super) fn check_record_partners(
        k: usize,
        r: &[u64],
        ids: &HashSet<u64>,
    ) -> Result<(), SolverError> {
        let base = HEAD + r[22] as usize * WALL_WORDS;
        let e = &r[base..];
        for q in 0..e[EXTRA - 1] as usize {
            let w = &e[EXTRA + q * PAIR..];
            if let Some(x) = [w[0], w[1]].into_iter().find(|x| !ids.contains(x)) {
                return Err(state_err(
                    format!("particles[{k}].pairs[{q}]"),
                    format!(
                        "particle {}: a spring with particle {x}, which the state lacks",
                        r[0]
                    ),
                ));
            }
        }
        Ok(())
    }
}
