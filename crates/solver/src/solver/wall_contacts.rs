//! The solver's walls: the planes, triangle meshes and rigid particle groups (their geometry
//! and contact rules are `crate::walls`), each particle's wall candidates (found at the
//! neighbour-list rebuilds) and the springs of its wall contacts; the contacts of one particle
//! with its candidates, the spring each contact continues, and the force of one wall contact.
//!
//! A rigid particle group (`SolverConfig::rigid`) is a wall object made of spheres: it moves
//! with its `MotionChain` as a moving mesh does (candidates in its pose at the search, found
//! again when it may have outrun the skin, springs kept in its frame, its load summed exactly),
//! and its contacts are two spheres' (the pair parameters of the two phases, the pair
//! kernel's lever arm and effective radius, the free particle's mass: the group is driven).

use std::sync::OnceLock;

use polydem_core::Vec3;
use polydem_core::observer::WallFrame;
use rayon::prelude::*;

use crate::config::{SolverConfig, WallRef};
use crate::contact::{
    CohesionModel, ContactGeometry, NormalForce, NormalModel, Partner, RollingModel,
    TangentialModel,
};
use crate::domain::Domain;
use crate::error::{SolverError, config_err};
use crate::exact::{ExactSum, LIMBS};
use crate::motion::{MotionChain, Pose, SurfaceVelocity, Twist};
use crate::walls::{Plane, RawBuf, SphereGroup, TriMesh, WallContact, mesh_contacts};

use super::{GRAIN, Solver};

/// One contact's springs (tangential and rolling) and JKR's formed flag.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct PairHist {
    pub(super) xi: Vec3,
    pub(super) roll: Vec3,
    /// JKR: the contact formed (touched) and has not broken since.
    pub(super) formed: bool,
}

/// A wall contact's springs, matched step to step by wall object and contact point.
#[derive(Debug, Clone, Copy)]
pub(super) struct WallHist {
    pub(super) obj: u32,
    pub(super) point: Vec3,
    pub(super) h: PairHist,
}

/// The walls and each particle's dealings with them. Wall objects are numbered planes first,
/// then meshes, then rigid particle groups.
#[derive(Debug, Clone)]
pub(super) struct WallContacts {
    pub(super) planes: Vec<Plane>,
    pub(super) meshes: Vec<TriMesh>,
    /// The rigid particle groups (wall objects after the meshes).
    pub(super) groups: Vec<SphereGroup>,
    /// Per particle, its wall candidates at the last rebuild (planes and triangles within
    /// r + skin of its build position): offsets into `obj`/`tri` (len n + 1).
    pub(super) start: Vec<u32>,
    /// Each candidate's wall object.
    pub(super) obj: Vec<u32>,
    /// Each candidate's triangle (0 for a plane; a group's sphere); a mesh's (a group's)
    /// candidates are consecutive.
    pub(super) tri: Vec<u32>,
    /// Per particle, the springs of its wall contacts.
    pub(super) hist: Vec<Vec<WallHist>>,
    /// Per wall object, its prescribed motion and surface velocity (None: at rest).
    pub(super) kin: Vec<Option<WallKin>>,
    /// Some wall's geometry moves (not only its surface).
    pub(super) any_moving: bool,
    /// Some wall moves or has a moving surface.
    any_kin: bool,
    /// The wall objects that move or have a moving surface, in order, with their torque
    /// centres.
    kin_objs: Vec<(u32, Vec3)>,
    /// The time the candidates were found at (every moving wall's pose then is
    /// `pose_build`), s, and the skin they leave a moving mesh, m.
    pub(super) built_at: f64,
    pub(super) built_skin: f64,
    /// The load of the particles on each wall that moves or has a moving surface, at the
    /// last force computation (summed exactly over every rank).
    pub(super) loads: Vec<(u32, WallLoad)>,
    /// Each kinematic wall's pose and load at the last force computation, for frames:
    /// made when a frame first asks for them after the time or the loads changed.
    frames: OnceLock<Vec<WallFrame>>,
}

/// A wall's prescribed motion and where it stands.
#[derive(Debug, Clone)]
pub(super) struct WallKin {
    chain: MotionChain,
    surface: Option<SurfaceVelocity>,
    /// The wall's reference geometry lies in this sphere (a mesh; a plane is unbounded), m.
    center: Vec3,
    radius: f64,
    torque_center: Vec3,
    /// The pose at `built_at` (the candidates were found in it).
    pose_build: Pose,
    /// The pose and velocity field at `time` (the forces' time).
    pose: Pose,
    twist: Twist,
    time: f64,
}

impl WallKin {
    fn moves(&self) -> bool {
        !self.chain.is_static()
    }
}

/// The load of the particles on one wall: force, torque about its torque centre, and the
/// power it gives the particles (Σ F·v_wall at the contact points), summed exactly.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WallLoad {
    /// Force on the wall, N.
    pub force: Vec3,
    /// Torque on the wall about its torque centre, N·m.
    pub torque: Vec3,
    /// Power the wall gives the particles, W (what drives it).
    pub power: f64,
}

impl WallContacts {
    /// The walls of `cfg` and the rigid groups `groups` (those of `cfg.rigid`, in its order),
    /// with no particle.
    ///
    /// # Errors
    /// [`SolverError::Config`] for a degenerate plane or a second motion of one wall,
    /// [`SolverError::Mesh`] for an unusable mesh.
    pub(super) fn new(cfg: &SolverConfig, groups: Vec<SphereGroup>) -> Result<Self, SolverError> {
        let mut planes = Vec::new();
        for (k, p) in cfg.planes.iter().enumerate() {
            planes.push(Plane::new(p).ok_or_else(|| {
                config_err(
                    format!("planes[{k}]"),
                    "needs a finite point and a non-zero normal",
                )
            })?);
        }
        let mut meshes = Vec::new();
        for (k, m) in cfg.meshes.iter().enumerate() {
            meshes.push(TriMesh::new(m).map_err(|source| SolverError::Mesh { index: k, source })?);
        }
        let np = planes.len();
        let mut kin: Vec<Option<WallKin>> = vec![None; np + meshes.len() + groups.len()];
        for (k, wm) in cfg.wall_motion.iter().enumerate() {
            let (obj, center, radius) = match wm.wall {
                WallRef::Plane(p) if p < np => (p, planes[p].point, f64::INFINITY),
                WallRef::Mesh(m) if m < meshes.len() => {
                    let (c, r) = meshes[m].bounding_sphere();
                    (np + m, c, r)
                }
                _ => {
                    return Err(config_err(
                        format!("wall_motion[{k}]"),
                        "names a wall that does not exist",
                    ));
                }
            };
            if kin[obj].is_some() {
                return Err(config_err(
                    format!("wall_motion[{k}]"),
                    "a second motion for the same wall (compose motions in one chain)",
                ));
            }
            kin[obj] = Some(WallKin {
                chain: wm.motion.clone(),
                surface: wm.surface.clone(),
                center,
                radius,
                torque_center: wm.torque_center,
                pose_build: Pose::IDENTITY,
                pose: Pose::IDENTITY,
                twist: Twist::ZERO,
                time: 0.0,
            });
        }
        for (g, (rg, grp)) in cfg.rigid.iter().zip(&groups).enumerate() {
            let (center, radius) = grp.bounding_sphere();
            kin[np + meshes.len() + g] = Some(WallKin {
                chain: rg.motion.clone(),
                surface: None,
                center,
                radius,
                torque_center: rg.torque_center,
                pose_build: Pose::IDENTITY,
                pose: Pose::IDENTITY,
                twist: Twist::ZERO,
                time: 0.0,
            });
        }
        let any_moving = kin.iter().flatten().any(WallKin::moves);
        let kin_objs = kin
            .iter()
            .enumerate()
            .filter_map(|(o, k)| k.as_ref().map(|k| (o as u32, k.torque_center)))
            .collect();
        let mut w = Self {
            planes,
            meshes,
            groups,
            start: vec![0],
            obj: Vec::new(),
            tri: Vec::new(),
            hist: Vec::new(),
            any_kin: kin.iter().any(Option::is_some),
            kin_objs,
            kin,
            any_moving,
            built_at: 0.0,
            built_skin: 0.0,
            loads: Vec::new(),
            frames: OnceLock::new(),
        };
        w.set_time(0.0);
        w.mark_built(0.0, 0.0);
        Ok(w)
    }

    /// Whether any wall moves or has a moving surface.
    pub(super) fn any_kinematics(&self) -> bool {
        self.any_kin
    }

    /// Every moving wall's pose and velocity at time `t` (before the forces at `t`).
    pub(super) fn set_time(&mut self, t: f64) {
        for k in self.kin.iter_mut().flatten() {
            if k.moves() {
                (k.pose, k.twist) = k.chain.pose_and_twist(t);
            }
            k.time = t;
        }
        self.frames.take();
    }

    /// The candidates are found now, at time `t`, leaving moving meshes `skin` to move in.
    pub(super) fn mark_built(&mut self, t: f64, skin: f64) {
        self.built_at = t;
        self.built_skin = skin;
        for k in self.kin.iter_mut().flatten() {
            k.pose_build = if k.moves() {
                k.chain.pose(t)
            } else {
                Pose::IDENTITY
            };
        }
    }

    /// Whether a moving mesh may have moved, since the candidates were found, by more than
    /// the skin they leave it (its poses at the forces' time and at the build, bounded over
    /// its reference geometry): the candidates must be found again before the forces.
    pub(super) fn outran_skin(&self) -> bool {
        self.any_moving
            && self.kin.iter().flatten().any(|k| {
                k.moves()
                    && k.radius.is_finite()
                    && k.pose
                        .displacement_bound(&k.pose_build, &k.center, k.radius)
                        > self.built_skin
            })
    }

    /// The rotation of wall object `obj` at the forces' time, when it moves.
    #[inline]
    pub(super) fn rotation_of(&self, obj: u32) -> Option<&Pose> {
        if !self.any_moving {
            return None;
        }
        match self.kin.get(obj as usize) {
            Some(Some(k)) if k.moves() => Some(&k.pose),
            _ => None,
        }
    }

    /// Wall objects that move or have a moving surface, in order, with their torque centres.
    pub(super) fn kinematic_objects(&self) -> &[(u32, Vec3)] {
        &self.kin_objs
    }

    /// The point wall object `obj`'s torque is reported about.
    #[inline]
    pub(super) fn torque_center(&self, obj: u32) -> Vec3 {
        self.kin[obj as usize]
            .as_ref()
            .map_or_else(Vec3::zeros, |k| k.torque_center)
    }

    /// The loads from the per-run terms `parts` (each a contact's wall object and its
    /// [`load_terms`](super::particle_pass)), summed exactly (so in any order, on any rank
    /// count, the same bits), over every rank of `domain`.
    pub(super) fn sum_loads(
        &mut self,
        parts: &[Vec<(u32, [f64; 7])>],
        domain: Option<&dyn Domain>,
    ) {
        let objs = &self.kin_objs;
        let mut sums: Vec<[ExactSum; 7]> = objs
            .iter()
            .map(|_| std::array::from_fn(|_| ExactSum::new()))
            .collect();
        for (o, terms) in parts.iter().flatten() {
            if let Ok(k) = objs.binary_search_by_key(o, |&(x, _)| x) {
                for (acc, x) in sums[k].iter_mut().zip(terms) {
                    acc.add(*x);
                }
            }
        }
        let mut wire: Vec<i64> = Vec::new();
        for e in sums.iter().flatten() {
            wire.extend(e.to_wire());
        }
        if let Some(d) = domain
            && d.ranks() > 1
        {
            d.sum_i64(&mut wire);
        }
        let w = LIMBS + 1;
        let total = |k: usize| ExactSum::from_wire(&wire[k * w..(k + 1) * w]).value();
        self.loads = objs
            .iter()
            .enumerate()
            .map(|(k, &(o, _))| {
                let b = 7 * k;
                (
                    o,
                    WallLoad {
                        force: Vec3::new(total(b), total(b + 1), total(b + 2)),
                        torque: Vec3::new(total(b + 3), total(b + 4), total(b + 5)),
                        power: total(b + 6),
                    },
                )
            })
            .collect();
        self.frames.take();
    }

    /// Each kinematic wall's pose now and its load at the last force computation (zero
    /// before the first), for frames: made on the first call after the time or the loads
    /// changed.
    pub(super) fn frames(&self) -> &[WallFrame] {
        self.frames.get_or_init(|| {
            self.kin_objs
                .iter()
                .map(|&(o, _)| self.frame_of(o))
                .collect()
        })
    }

    /// Wall object `obj`'s pose now and its load at the last force computation.
    fn frame_of(&self, o: u32) -> WallFrame {
        let p = self.pose(o as usize);
        let r = p.rotation;
        let l = self
            .loads
            .iter()
            .find(|(x, _)| *x == o)
            .map_or_else(WallLoad::default, |(_, l)| *l);
        WallFrame {
            wall: o,
            rotation: [0, 1, 2].map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]),
            translation: p.translation.into(),
            force: l.force.into(),
            torque: l.torque.into(),
            power: l.power,
        }
    }

    /// The rigid groups' particles as given (per particle: phase, id, the bits of its
    /// diameter and reference position), for checkpoints.
    pub(super) fn group_reference_words(&self) -> Vec<u64> {
        let mut w = Vec::new();
        for grp in &self.groups {
            for s in 0..grp.len() {
                let c = grp.center[s];
                w.extend([u64::from(grp.phase), grp.ids[s]]);
                w.extend([grp.diameter[s], c.x, c.y, c.z].map(f64::to_bits));
            }
        }
        w
    }

    /// Whether phase `ph` (1-based) is a rigid group's.
    pub(super) fn is_rigid_phase(&self, ph: u32) -> bool {
        self.groups.iter().any(|g| g.phase == ph)
    }

    /// Whether `id` is a rigid group's particle.
    pub(super) fn is_rigid_id(&self, id: u64) -> bool {
        !self.groups.is_empty() && self.groups.iter().any(|g| g.ids.contains(&id))
    }

    /// The wall object of rigid group `g`.
    fn group_obj(&self, g: usize) -> usize {
        self.planes.len() + self.meshes.len() + g
    }

    /// The rigid groups' particles where their motion has them at the forces' time, as frame
    /// words ([`crate::domain::FRAME_WORDS`] each: id, phase, d, x, v, ω): the position is the
    /// pose of the given one, the velocity the motion's there, the spin its angular velocity.
    pub(super) fn group_frame_words(&self) -> Vec<u64> {
        let mut w = Vec::new();
        for (g, grp) in self.groups.iter().enumerate() {
            let (pose, twist) = match &self.kin[self.group_obj(g)] {
                Some(k) if k.moves() => (k.pose, k.twist),
                _ => (Pose::IDENTITY, Twist::ZERO),
            };
            for s in 0..grp.len() {
                let x = pose.apply(&grp.center[s]);
                let v = twist.velocity_at(&x);
                let o = twist.omega;
                w.extend([grp.ids[s], u64::from(grp.phase), grp.diameter[s].to_bits()]);
                w.extend([x.x, x.y, x.z, v.x, v.y, v.z, o.x, o.y, o.z].map(f64::to_bits));
            }
        }
        w
    }

    /// The pose of wall object `obj` at the forces' time (the identity for one at rest).
    pub fn pose(&self, obj: usize) -> Pose {
        match self.kin.get(obj) {
            Some(Some(k)) if k.moves() => k.pose,
            _ => Pose::IDENTITY,
        }
    }

    /// The wall's velocity at `c` (world) for the contact normal `n`: its rigid motion's
    /// velocity there, plus the tangential part of its surface velocity.
    fn velocity_at(k: &WallKin, c: &Vec3, n: &Vec3) -> (Vec3, Vec3) {
        let mut v = Vec3::zeros();
        let mut w = Vec3::zeros();
        if k.moves() {
            v = k.twist.velocity_at(c);
            w = k.twist.omega;
        }
        if let Some(sv) = &k.surface {
            let u = sv.velocity_at(k.time, c);
            v += u - n * u.dot(n);
        }
        (v, w)
    }

    /// Wall objects (planes, meshes and rigid groups).
    pub(super) fn count(&self) -> usize {
        self.planes.len() + self.meshes.len() + self.groups.len()
    }

    /// No plane or mesh (rigid groups are not walls the particles' phase–wall parameters
    /// apply to).
    pub(super) fn is_empty(&self) -> bool {
        self.planes.is_empty() && self.meshes.is_empty()
    }

    /// Triangles over every mesh.
    pub(super) fn triangles(&self) -> usize {
        self.meshes.iter().map(|m| m.tris.len()).sum()
    }

    /// Planes and mesh triangles within r + 2h of a sphere at `p` with half-skin `h`, as
    /// (wall object, triangle).
    pub(super) fn near(&self, p: &Vec3, r: f64, h: f64, buf: &mut Vec<u32>) -> Vec<(u32, u32)> {
        let skin = 2.0 * h;
        let np = self.planes.len() as u32;
        let mut out = Vec::new();
        for (k, pl) in self.planes.iter().enumerate() {
            // A moving plane is every particle's candidate (one distance a step).
            let moving = matches!(&self.kin[k], Some(w) if w.moves());
            if moving || pl.signed_distance(p) < r + skin {
                out.push((k as u32, 0));
            }
        }
        for (m, mesh) in self.meshes.iter().enumerate() {
            match &self.kin[np as usize + m] {
                Some(w) if w.moves() => {
                    // In the mesh's frame at the build, with the skin it may move in.
                    let q = w.pose_build.inverse_apply(p);
                    mesh.triangles_within(&q, r + skin + self.built_skin, buf);
                }
                _ => mesh.triangles_within(p, r + skin, buf),
            }
            out.extend(buf.iter().map(|&t| (np + m as u32, t)));
        }
        for (g, grp) in self.groups.iter().enumerate() {
            let o = self.group_obj(g);
            match &self.kin[o] {
                Some(w) if w.moves() => {
                    let q = w.pose_build.inverse_apply(p);
                    grp.within(&q, r + skin + self.built_skin, buf);
                }
                _ => grp.within(p, r + skin, buf),
            }
            out.extend(buf.iter().map(|&s| (o as u32, s)));
        }
        out
    }

    /// Whether a sphere of radius `r` centred at `p` touches a wall.
    pub(super) fn touch(&self, p: &Vec3, r: f64) -> bool {
        let np = self.planes.len();
        for (k, pl) in self.planes.iter().enumerate() {
            let q = self.pose(k).inverse_apply(p);
            if pl.signed_distance(&q) < r {
                return true;
            }
        }
        let mut buf = Vec::new();
        for (m, mesh) in self.meshes.iter().enumerate() {
            let q = self.pose(np + m).inverse_apply(p);
            mesh.triangles_within(&q, r, &mut buf);
            if !buf.is_empty() {
                return true;
            }
        }
        for (g, grp) in self.groups.iter().enumerate() {
            let q = self.pose(self.group_obj(g)).inverse_apply(p);
            grp.within(&q, r, &mut buf);
            if !buf.is_empty() {
                return true;
            }
        }
        false
    }

    /// Every particle's candidates anew, at build positions `x` (radii `r`, half-skins `h`).
    pub(super) fn find_candidates(&mut self, x: &[Vec3], r: &[f64], h: &[f64]) {
        let me: &Self = self;
        let cands: Vec<Vec<(u32, u32)>> = x
            .par_iter()
            .zip(r.par_iter())
            .zip(h.par_iter())
            .with_max_len(GRAIN)
            .map_init(Vec::new, |buf, ((p, r), h)| me.near(p, *r, *h, buf))
            .collect();
        self.start.clear();
        self.start.push(0);
        self.obj.clear();
        self.tri.clear();
        for c in cands {
            for (o, t) in c {
                self.obj.push(o);
                self.tri.push(t);
            }
            self.start.push(self.obj.len() as u32);
        }
    }

    /// Append the candidates of one more particle (at `p`, radius `r`, half-skin `h`).
    pub(super) fn push_candidates(&mut self, p: &Vec3, r: f64, h: f64, buf: &mut Vec<u32>) {
        for (o, t) in self.near(p, r, h, buf) {
            self.obj.push(o);
            self.tri.push(t);
        }
        self.start.push(self.obj.len() as u32);
    }

    /// The contacts of a sphere at `p` of radius `r` with candidates `ws..we`, into `out`:
    /// each plane within r + `margin`, and each mesh's (one per touching patch,
    /// [`mesh_contacts`]).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn contacts(
        &self,
        p: Vec3,
        r: f64,
        ws: usize,
        we: usize,
        margin: f64,
        raw: &mut Vec<RawBuf>,
        out: &mut Vec<WallContact>,
    ) {
        out.clear();
        let np = self.planes.len() as u32;
        let ng = np + self.meshes.len() as u32;
        let mut k = ws;
        while k < we {
            let obj = self.obj[k];
            let first = out.len();
            // Walls at rest (every wall of most scenes) skip the lookup.
            let wk = if self.any_kin {
                self.kin[obj as usize].as_ref()
            } else {
                None
            };
            let pose = wk.filter(|w| w.moves()).map(|w| &w.pose);
            // A moving wall's contacts are found in its own frame.
            let q = pose.map_or(p, |ps| ps.inverse_apply(&p));
            if obj < np {
                let pl = &self.planes[obj as usize];
                let sd = pl.signed_distance(&q);
                if sd < r + margin {
                    out.push(WallContact::at_rest(
                        obj,
                        -pl.normal,
                        r - sd,
                        q - pl.normal * sd,
                    ));
                }
                k += 1;
            } else if obj >= ng {
                // A rigid group's spheres: found in its frame, turned into the world here.
                let mut e = k;
                while e < we && self.obj[e] == obj {
                    e += 1;
                }
                self.groups[(obj - ng) as usize].contacts(obj, &q, r, margin, &self.tri[k..e], out);
                k = e;
                if let Some(w) = wk {
                    for c in &mut out[first..] {
                        if let Some(ps) = pose {
                            c.normal = ps.rotate(&c.normal);
                        }
                        c.point = p + c.normal * c.sphere.map_or(0.0, |sc| sc.arm);
                        (c.vel, c.spin) = Self::velocity_at(w, &c.point, &c.normal);
                    }
                }
                continue;
            } else {
                let mut e = k;
                while e < we && self.obj[e] == obj {
                    e += 1;
                }
                mesh_contacts(
                    &self.meshes[(obj - np) as usize],
                    obj,
                    &q,
                    r,
                    margin,
                    &self.tri[k..e],
                    raw,
                    out,
                );
                k = e;
            }
            if let Some(w) = wk {
                for c in &mut out[first..] {
                    if let Some(ps) = pose {
                        c.normal = ps.rotate(&c.normal);
                        c.point = ps.apply(&c.key);
                    }
                    (c.vel, c.spin) = Self::velocity_at(w, &c.point, &c.normal);
                }
            }
        }
    }
}

/// Take the spring of the previous contact with the same wall nearest to this one (within the
/// radius), so a sphere rolling across triangles keeps its spring as on one plane. Points are
/// compared in the wall's own frame (`WallContact::key`), so a moving wall's springs stay with
/// the facet they formed on.
pub(super) fn take_wall_hist(old: &mut [WallHist], wc: &WallContact, r: f64) -> PairHist {
    let mut best: Option<(usize, f64)> = None;
    // A rigid group's sphere keeps its own spring only (its key is the sphere's reference
    // centre, the same bits every step), as a particle pair does.
    let reach2 = if wc.sphere.is_some() { 0.0 } else { r * r };
    for (k, o) in old.iter().enumerate() {
        if o.obj != wc.obj {
            continue;
        }
        let d2 = (o.point - wc.key).norm_squared();
        if (d2 < reach2 || d2 == 0.0) && best.is_none_or(|(_, b)| d2 < b) {
            best = Some((k, d2));
        }
    }
    match best {
        Some((k, _)) => {
            let h = old[k].h;
            old[k].obj = u32::MAX; // used
            h
        }
        None => PairHist::default(),
    }
}

/// Force and torque on particle `i` (velocities `vi`, `wi` at the force's time) of wall
/// contact `wc`, continuing its springs `h`.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(super) fn wall_force<N: NormalModel, T: TangentialModel>(
    s: &Solver,
    nm: &N,
    tm: &T,
    rolling: RollingModel,
    rot: bool,
    i: usize,
    (vi, wi): (Vec3, Vec3),
    wc: &WallContact,
    h: &mut PairHist,
) -> (Vec3, Vec3) {
    let ph = s.phase1[i] as usize - 1;
    // A plane or a mesh: the phase–wall parameters, the particle's radius and the arm to the
    // wall's surface; a rigid group's sphere: the two phases' pair parameters and two spheres'
    // geometry (the group's mass is infinite: the effective mass stays the particle's).
    let (pw, arm, r_eff) = match &wc.sphere {
        None => (&s.table.pw[ph], s.radius[i] - wc.overlap, s.radius[i]),
        Some(sc) => (
            &s.table.pp[ph * s.table.n + sc.phase as usize],
            sc.arm,
            sc.r_eff,
        ),
    };
    let n = wc.normal;
    // The relative velocity at the contact point: the wall's own there is zero for a wall at
    // rest (x − 0 = x bit for bit).
    let mut v = vi - wc.vel;
    if rot {
        v += (wi * arm).cross(&n);
    }
    let v_n = v.dot(&n);
    let g = ContactGeometry {
        normal: n,
        overlap: wc.overlap,
        r_eff,
        m_eff: s.mass[i],
        v_n,
        v_t: v - n * v_n,
        dt: s.dt,
    };
    let nf = nm.force(pw, &g);
    let coh = s.spec.cohesion;
    // The cohesion's attraction, and the normal force the friction limit sees.
    let (total, nf) = if coh == CohesionModel::None {
        (nf.total, nf)
    } else {
        // A wall's cohesion is the phase–wall one; a rigid group sphere's, the two phases'
        // pair one with both radii (as between free particles).
        let (cw, partner) = match &wc.sphere {
            None => (&s.table.cw[ph], Partner::Wall),
            Some(sc) => (
                &s.table.cp[ph * s.table.n + sc.phase as usize],
                Partner::Particle(s.radius[i], sc.radius),
            ),
        };
        let formed = h.formed;
        let c = coh.force(cw, pw, &g, &nf, partner, formed);
        if coh.has_bond() {
            h.formed = g.overlap > 0.0 || (formed && g.overlap > -coh.reach(cw, pw, g.r_eff, true));
        }
        (nf.total - c.attraction, NormalForce { total: c.cap, ..nf })
    };
    let mut f = n * (-total);
    let mut t = Vec3::zeros();
    if wc.overlap <= 0.0 {
        if coh != CohesionModel::None && !coh.has_bond() {
            h.xi = Vec3::zeros();
            h.roll = Vec3::zeros();
        }
        return (f, t);
    }
    if T::ACTIVE {
        let ft = tm.force(pw, &g, &nf, &mut h.xi);
        f += ft;
        if rot {
            t += n.cross(&ft) * arm;
        }
    }
    if rolling != RollingModel::None && rot {
        t += rolling.torque(
            pw.mu_roll,
            g.r_eff,
            nf.total.abs(),
            nf.stiffness,
            &n,
            &(wi - wc.spin),
            g.dt,
            &mut h.roll,
        );
    }
    (f, t)
}
