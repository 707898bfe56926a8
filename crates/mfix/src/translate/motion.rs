//! Moving walls (MFiX 24.2+): keyframes, `omega_unit`, the wall BCs' surface velocities and
//! the moving internal-surface STLs, as the scene's `surface` and `motion` (crate
//! polydem-scene, `motion.rs`).
//!
//! - **Keyframes**: `keyframe(n) = .True.` reads `.KF/keyframe_NNNN.csv` (MFiX's place; the
//!   file beside the deck is taken when `.KF/` has none). Its first column is time, column
//!   `col` drives the keyword `kf_keyword(n,col)`; `kf_interp(n)` is `LINEAR` (default) or
//!   `STEP`; clamped before the first and after the last row, as MFiX's `kf_interp`. Each
//!   driven keyword becomes a table signal (`{ table = ".KF/keyframe_NNNN.csv", column,
//!   interp, scale }`; `scale` carries `omega_unit`). A keyframe may drive `bc_wall_vel`,
//!   `bc_wall_omega`, `is_wall_vel`, `is_wall_omega` (and `'NONE'`); any other keyword MFiX
//!   lets a keyframe drive (gas and solids BC velocities, rotation centres, rigid particle
//!   groups) is refused by name.
//! - **`omega_unit`**: RAD/S (default), DEG/S (π/180), REV/S (2π), RAD/MIN (1/60), DEG/MIN
//!   (π/180/60), REV/MIN (2π/60): MFiX's factors to rad/s (`check_omega_unit`), applied to
//!   `bc_wall_omega` and `is_wall_omega`, constant or keyframed.
//! - **`bc_wall_vel(bc,1..3)`, `bc_wall_omega(bc,1..3)`, `bc_wall_rot_center(bc,1..3)`** on
//!   a CG_ wall: the wall stays and its surface moves at v + ω × (x − c) (MFiX 25 takes it at
//!   each facet's centroid, normal part included in the relative velocity; polydem at the
//!   contact point, exactly, its tangential part only: the same for the three decks' belts,
//!   shells and end plates, whose fields are tangent to them; see `SurfaceVelocity`). One CG wall: the
//!   `[geometry]` mesh's `surface`. Several CG walls with different velocities (a vessel and
//!   belts): each is its own STL (`geometry_NNNN.stl`, MFiX's STL of BC NNNN): the static
//!   one stays the `[geometry]` mesh and each moving one is a `[[geometry.mesh]]` (one-sided:
//!   a CG wall's normals point into the fluid).
//! - **`is_type(n) = 'STL'`** (`is_NNNN.stl`) with `is_wall_vel`, `is_wall_omega`,
//!   `is_wall_rot_center`: the geometry moves. MFiX 25 rebuilds the vertices as
//!   R·(X₀ − c) + c + d(t), R = R_z(θ_z)·R_y(θ_y)·R_x(θ_x) of the accumulated angles θ = ∫ω
//!   and d = ∫v: a `[[geometry.mesh]]` (both sides solid) with the motion
//!   `[translate v, rotate z, rotate y, rotate x]` about c (each later motion in the frame
//!   carried by the earlier ones, so the product is exactly MFiX's), the zero rates left out.
//! - **`des_rigid_motion(m) = .True.`** with `des_rigid_motion_vel(m,1..3)`,
//!   `des_rigid_motion_omega(m,1..3)` (× `omega_unit`'s factor, as MFiX's
//!   `omega_conv_fact`) and `des_rigid_motion_rot_center(m,1..3)`: phase m is a rigid
//!   particle group (the scene's `rigid_motion`). MFiX 25 (`DEM_SET_RIGID_MOTION`,
//!   cfnewvalues.f) sets each step every such particle's velocity to
//!   v + (R·(x − c) − (x − c))/dt, R = R_z·R_y·R_x of the step's angles ω·dt, about the fixed
//!   centre c, and moves it by velocity·dt: in the limit of small steps the constant velocity
//!   field v + ω × (x − c) about a fixed c. For constant rates polydem takes that field's
//!   exact motion: a screw about the fixed axis along ω̂ through
//!   c' = c + ω × v⊥/|ω|² (v⊥ the part of v across ω) at |ω|, with the translation v∥ along
//!   it (`[translate v∥, rotate]`; c' = c when v ∥ ω or v = 0, the usual screw feeder), a
//!   pose in closed form where MFiX adds a step's chord each step (its positions drift from
//!   the circle by O(dt) per revolution and its R_z·R_y·R_x per step rotates about ω̂ only to
//!   first order when ω has several components). With keyframed rates the axis c' would move
//!   in time: polydem takes `[translate v(t), rotate z, rotate y, rotate x]` about c (as an
//!   internal surface) when v is zero, ω is zero or v lies along ω's one axis — where it is
//!   MFiX's field — and refuses a keyframed group translating across its rotation axis.
//!   Contacts differ too: MFiX's pair force with a rigid particle uses the pair's effective
//!   mass (the rigid particle's own mass); polydem's the free particle's (a driven body has
//!   infinite mass), so the restitution holds against it.

use std::collections::BTreeMap;

use polydem_scene::schema::{ExtraMesh, InterpKw, MotionKw, SignalKw, SurfaceKw, TableKw};

use super::Noted;
use super::context::{AXES, Ctx};
use super::geometry::{self, Walls};
use crate::{DeckError, display_key};

/// The keywords a keyframe column may drive here.
const DRIVEN: [&str; 6] = [
    "bc_wall_vel",
    "bc_wall_omega",
    "is_wall_vel",
    "is_wall_omega",
    "des_rigid_motion_vel",
    "des_rigid_motion_omega",
];

/// `omega_unit`'s factor to rad/s, as MFiX's `check_omega_unit`.
pub fn omega_factor(unit: &str) -> Option<f64> {
    use std::f64::consts::PI;
    Some(match unit.trim().to_ascii_uppercase().as_str() {
        "RAD/S" => 1.0,
        "DEG/S" => PI / 180.0,
        "REV/S" => 2.0 * PI,
        "RAD/MIN" => 1.0 / 60.0,
        "DEG/MIN" => PI / 180.0 / 60.0,
        "REV/MIN" => 2.0 * PI / 60.0,
        _ => return None,
    })
}

/// The deck's keyframe columns: (keyword, indices) → the table column driving it.
struct Keyframes {
    driven: BTreeMap<(String, Vec<u32>), TableKw>,
}

/// `kf_keyword`'s value parsed: `bc_wall_omega(1,3)` → ("bc_wall_omega", [1, 3]).
fn parse_target(s: &str) -> Option<(String, Vec<u32>)> {
    let s = s.trim().to_ascii_lowercase();
    match s.split_once('(') {
        None => Some((s, Vec::new())),
        Some((k, rest)) => {
            let inner = rest.strip_suffix(')')?;
            let idx: Option<Vec<u32>> = inner.split(',').map(|i| i.trim().parse().ok()).collect();
            Some((k.trim().to_owned(), idx?))
        }
    }
}

fn keyframes(cx: &Ctx, factor: f64) -> Result<Noted<Keyframes>, DeckError> {
    let mut driven = BTreeMap::new();
    let mut notes = Vec::new();
    for n in cx.first_indices("keyframe") {
        if cx.logical("keyframe", &[n])? != Some(true) {
            continue;
        }
        let id = format!("keyframe_{n:04}.csv");
        let in_kf = format!(".KF/{id}");
        let table = if cx.dir.join(&in_kf).is_file() {
            in_kf
        } else if cx.dir.join(&id).is_file() {
            notes.push(format!(
                "keyframe({n}): no {in_kf}; {id} beside the deck is read instead"
            ));
            id.clone()
        } else {
            return Err(cx.invalid(
                "keyframe",
                &[n],
                format!(
                    "is .True. but its table {} does not exist (nor {id} beside the deck; MFiX error 9999)",
                    cx.dir.join(&in_kf).display()
                ),
            ));
        };
        let interp = match cx.text("kf_interp", &[n])?.as_deref() {
            None | Some("LINEAR") => InterpKw::Linear,
            Some("STEP") => InterpKw::Step,
            Some(o) => {
                return Err(cx.invalid(
                    "kf_interp",
                    &[n],
                    format!("'{o}' is not an interpolation (LINEAR, STEP)"),
                ));
            }
        };
        let columns: Vec<u32> = cx
            .deck
            .keys
            .get("kf_keyword")
            .map(|m| {
                m.keys()
                    .filter(|i| i.len() == 2 && i[0] == n)
                    .map(|i| i[1])
                    .collect()
            })
            .unwrap_or_default();
        let mut used = 0;
        for col in columns {
            let idx = [n, col];
            let raw = cx.text("kf_keyword", &idx)?.unwrap_or_default();
            if raw == "NONE" {
                continue;
            }
            let Some((key, kidx)) = parse_target(&raw) else {
                return Err(cx.invalid(
                    "kf_keyword",
                    &idx,
                    format!("'{raw}' is not a keyword with indices, e.g. 'bc_wall_omega(1,3)'"),
                ));
            };
            if !DRIVEN.contains(&key.as_str()) {
                let reason = if key.ends_with("rot_center") {
                    format!(
                        "a keyframe moving {key} (a rotation centre that moves in time) is not supported: polydem's rotation centres are fixed"
                    )
                } else {
                    format!(
                        "a keyframe may drive bc_wall_vel, bc_wall_omega, is_wall_vel, is_wall_omega, des_rigid_motion_vel and des_rigid_motion_omega here; {key} (a time-dependent BC value) is not supported"
                    )
                };
                return Err(cx.refused("kf_keyword", &idx, reason));
            }
            if kidx.len() != 2 || !(1..=3).contains(&kidx[1]) || kidx[0] == 0 {
                return Err(cx.invalid(
                    "kf_keyword",
                    &idx,
                    format!(
                        "'{raw}' needs two indices: ({}, axis 1..3)",
                        if key.starts_with("bc") {
                            "BC"
                        } else if key.starts_with("is") {
                            "IS"
                        } else {
                            "phase"
                        }
                    ),
                ));
            }
            let scale = if key.ends_with("omega") { factor } else { 1.0 };
            driven.insert(
                (key, kidx),
                TableKw {
                    table: table.clone(),
                    column: col as usize,
                    interp,
                    scale,
                },
            );
            used += 1;
        }
        if used == 0 {
            notes.push(format!(
                "keyframe({n}): {table} drives no keyword (no kf_keyword({n},…))"
            ));
        }
    }
    Ok((Keyframes { driven }, notes))
}

impl Keyframes {
    /// `key(i, axis)`: its keyframe, else its constant times `scale`; `None` when it is 0.
    fn rate(
        &self,
        cx: &Ctx,
        key: &str,
        i: u32,
        axis: u32,
        scale: f64,
    ) -> Result<Option<SignalKw>, DeckError> {
        if let Some(t) = self.driven.get(&(key.to_owned(), vec![i, axis])) {
            return Ok(Some(SignalKw::Table(t.clone())));
        }
        Ok(cx
            .real(key, &[i, axis])?
            .filter(|v| *v != 0.0)
            .map(|v| SignalKw::Const(v * scale)))
    }
    fn rates(
        &self,
        cx: &Ctx,
        key: &str,
        i: u32,
        scale: f64,
    ) -> Result<[Option<SignalKw>; 3], DeckError> {
        Ok([
            self.rate(cx, key, i, 1, scale)?,
            self.rate(cx, key, i, 2, scale)?,
            self.rate(cx, key, i, 3, scale)?,
        ])
    }
}

fn zero_or(s: &Option<SignalKw>) -> SignalKw {
    s.clone().unwrap_or(SignalKw::Const(0.0))
}

/// MFiX 25's composition of a keyframed motion: `translate v` (when any component is set),
/// then `rotate` about z, y and x through `c` for each set component of ω (each later motion
/// in the frame the earlier carry: R_z·R_y·R_x of the accumulated angles), with the names of
/// the axes that turn.
fn translate_then_rotate_zyx(
    v: &[Option<SignalKw>],
    w: &[Option<SignalKw>],
    c: [f64; 3],
) -> (Vec<MotionKw>, Vec<&'static str>) {
    let mut motion = Vec::new();
    if v.iter().any(Option::is_some) {
        motion.push(MotionKw::Translate {
            velocity: [zero_or(&v[0]), zero_or(&v[1]), zero_or(&v[2])],
        });
    }
    let mut axes = Vec::new();
    for a in [2usize, 1, 0] {
        if let Some(omega) = &w[a] {
            let mut axis = [0.0; 3];
            axis[a] = 1.0;
            motion.push(MotionKw::Rotate {
                center: c,
                axis,
                omega: omega.clone(),
            });
            axes.push(AXES[a]);
        }
    }
    (motion, axes)
}

fn center(cx: &Ctx, key: &str, i: u32) -> Result<[f64; 3], DeckError> {
    let mut c = [0.0; 3];
    for (a, v) in c.iter_mut().enumerate() {
        *v = cx.real(key, &[i, a as u32 + 1])?.unwrap_or(0.0);
    }
    Ok(c)
}

/// The moving walls of the deck.
pub(super) struct Moving {
    /// The `[geometry]` mesh's surface velocity.
    pub(super) surface: Option<SurfaceKw>,
    /// The extra meshes: moving BC walls and internal surfaces.
    pub(super) meshes: Vec<ExtraMesh>,
    /// Their walls, in the same order (at their poses at t = 0).
    pub(super) walls: Vec<polydem_geometry::WallMesh>,
    /// The rigid particle groups: phase, motion, torque centre (`des_rigid_motion_rot_center`).
    pub(super) rigid: Vec<(u32, Vec<MotionKw>, [f64; 3])>,
}

/// A CG wall's surface velocity (None when it does not move).
fn bc_surface(
    cx: &Ctx,
    kf: &Keyframes,
    bc: u32,
    factor: f64,
) -> Result<Option<SurfaceKw>, DeckError> {
    let v = kf.rates(cx, "bc_wall_vel", bc, 1.0)?;
    let w = kf.rates(cx, "bc_wall_omega", bc, factor)?;
    let moves_v = v.iter().any(Option::is_some);
    let moves_w = w.iter().any(Option::is_some);
    if !moves_v && !moves_w {
        return Ok(None);
    }
    Ok(Some(SurfaceKw {
        velocity: moves_v.then(|| [zero_or(&v[0]), zero_or(&v[1]), zero_or(&v[2])]),
        omega: moves_w.then(|| [zero_or(&w[0]), zero_or(&w[1]), zero_or(&w[2])]),
        center: moves_w
            .then(|| center(cx, "bc_wall_rot_center", bc))
            .transpose()?,
    }))
}

/// The indices `key` is set with, as (first, rest) pairs of the deck.
fn set_on(cx: &Ctx, key: &str) -> Vec<Vec<u32>> {
    cx.deck
        .keys
        .get(key)
        .map(|m| m.keys().cloned().collect())
        .unwrap_or_default()
}

/// Keyframes, `omega_unit`, moving CG walls and internal-surface STLs; `walls` may be
/// replaced by the static part of the walls.
pub(super) fn section(cx: &Ctx, walls: &mut Walls) -> Result<Noted<Moving>, DeckError> {
    let unit = cx
        .text("omega_unit", &[])?
        .unwrap_or_else(|| "RAD/S".into());
    let factor = omega_factor(&unit).ok_or_else(|| {
        cx.invalid(
            "omega_unit",
            &[],
            format!("'{unit}' is not a unit (RAD/S, DEG/S, REV/S, RAD/MIN, DEG/MIN, REV/MIN; MFiX Error 1000)"),
        )
    })?;
    let (kf, mut notes) = keyframes(cx, factor)?;
    // Every driven or set index must name a CG wall BC or an STL internal surface.
    let cg: Vec<u32> = cx
        .first_indices("bc_type")
        .into_iter()
        .filter(|&bc| {
            cx.text("bc_type", &[bc])
                .ok()
                .flatten()
                .is_some_and(|t| matches!(t.as_str(), "CG_NSW" | "CG_FSW" | "CG_PSW"))
        })
        .collect();
    let is_stl: Vec<u32> = cx
        .first_indices("is_type")
        .into_iter()
        .filter(|&n| cx.text("is_type", &[n]).ok().flatten().as_deref() == Some("STL"))
        .collect();
    let rigid_phases: Vec<u32> = cx
        .first_indices("des_rigid_motion")
        .into_iter()
        .filter(|&m| cx.logical("des_rigid_motion", &[m]).ok().flatten() == Some(true))
        .collect();
    for key in [
        "bc_wall_vel",
        "bc_wall_omega",
        "bc_wall_rot_center",
        "is_wall_vel",
        "is_wall_omega",
        "is_wall_rot_center",
        "des_rigid_motion_vel",
        "des_rigid_motion_omega",
        "des_rigid_motion_rot_center",
    ] {
        let mut idx: Vec<Vec<u32>> = set_on(cx, key);
        idx.extend(
            kf.driven
                .keys()
                .filter(|(k, _)| k == key)
                .map(|(_, i)| i.clone()),
        );
        for i in idx {
            let ok_axis = i.len() == 2 && (1..=3).contains(&i[1]);
            let (owner_ok, what) = if key.starts_with("bc") {
                (cg.contains(&i[0]), "a CG_ wall BC (CG_NSW, CG_FSW, CG_PSW)")
            } else if key.starts_with("des") {
                (
                    rigid_phases.contains(&i[0]),
                    "a solids phase with des_rigid_motion = .True.",
                )
            } else {
                (
                    is_stl.contains(&i[0]),
                    "an internal surface with is_type = 'STL'",
                )
            };
            if !ok_axis {
                return Err(cx.invalid(key, &i, "needs two indices: (BC, IS or phase, axis 1..3)"));
            }
            if !owner_ok && key.starts_with("des") && cx.entry(key, &i).is_some() {
                // MFiX reads a rigid motion only for a phase with des_rigid_motion = .True.
                // (the GUI writes zeros for the others).
                notes.push(format!(
                    "{} is ignored, as MFiX ignores it: phase {} is not a rigid group (des_rigid_motion({}) is not .True.)",
                    display_key(key, &i),
                    i[0],
                    i[0]
                ));
                continue;
            }
            if !owner_ok {
                let shown = display_key(key, &i);
                return Err(if cx.entry(key, &i).is_some() {
                    cx.refused(
                        key,
                        &i,
                        format!("{} is not {what}: in MFiX 25 only those move", i[0]),
                    )
                } else {
                    cx.invalid(
                        "kf_keyword",
                        &[],
                        format!("a keyframe drives {shown}, but {} is not {what}", i[0]),
                    )
                });
            }
        }
    }
    let mut moving = Moving {
        surface: None,
        meshes: Vec::new(),
        walls: Vec::new(),
        rigid: Vec::new(),
    };
    for m in rigid_phases {
        let (motion, c, note) = rigid_motion(cx, &kf, m, factor)?;
        notes.push(format!(
            "solids phase {m}: a rigid particle group (des_rigid_motion): {note}{}",
            omega_note(&unit)
        ));
        moving.rigid.push((m, motion, c));
    }
    // CG walls.
    let surfaces: Vec<(u32, Option<SurfaceKw>)> = cg
        .iter()
        .map(|&bc| Ok((bc, bc_surface(cx, &kf, bc, factor)?)))
        .collect::<Result<_, DeckError>>()?;
    let n_moving = surfaces.iter().filter(|s| s.1.is_some()).count();
    // MFiX 25 reads each CG wall's own STL, geometry_NNNN.stl, when there is one (and then
    // not geometry.stl, which the GUI writes as the union of every STL, moving ones too).
    let own = |bc: u32| format!("geometry_{bc:04}.stl");
    let multi = cg.iter().any(|&bc| cx.dir.join(own(bc)).is_file());
    if !multi && n_moving > 0 && surfaces.len() > 1 {
        let bc = surfaces
            .iter()
            .find(|s| s.1.is_some())
            .map_or(cg[0], |s| s.0);
        return Err(cx.invalid(
            "bc_type",
            &[bc],
            format!(
                "the CG walls move differently, so each needs its own STL as MFiX 25 reads it, and {} does not exist",
                cx.dir.join(own(bc)).display()
            ),
        ));
    }
    if !multi {
        if let Some((bc, Some(surf))) = surfaces.first() {
            moving.surface = Some(surf.clone());
            notes.push(format!(
                "BC {bc} ({}): the wall mesh stays and its surface moves (bc_wall_vel/bc_wall_omega{}): v + ω × (x − c) at each contact point (MFiX 25 takes it at the facet's centroid)",
                walls.stl.as_deref().unwrap_or("the STL"),
                omega_note(&unit)
            ));
        }
    } else {
        // The first static CG wall (else the first) is the [geometry] mesh; the others are
        // [[geometry.mesh]] walls.
        let main = surfaces
            .iter()
            .find(|s| s.1.is_none())
            .unwrap_or(&surfaces[0])
            .0;
        for (bc, surf) in &surfaces {
            let rel = own(*bc);
            if !cx.dir.join(&rel).is_file() {
                return Err(cx.invalid(
                    "bc_type",
                    &[*bc],
                    format!(
                        "the deck's CG walls have their own STLs (geometry_NNNN.stl, as MFiX 25 reads them), but {} does not exist",
                        cx.dir.join(&rel).display()
                    ),
                ));
            }
            let (stl, wall) = geometry::other_stl(cx, &rel, &mut notes)?;
            let moves = surf.as_ref().map_or_else(String::new, |_| {
                format!(
                    "; it stays and its surface moves (bc_wall_vel/bc_wall_omega{}): v + ω × (x − c) at each contact point (MFiX 25 takes it at the facet's centroid)",
                    omega_note(&unit)
                )
            });
            if *bc == main {
                notes.push(format!(
                    "BC {bc}: its own STL {rel} is the wall mesh ([geometry]; MFiX 25 reads geometry_NNNN.stl, not geometry.stl){moves}"
                ));
                walls.stl = Some(stl);
                walls.wall = Some(wall);
                moving.surface = surf.clone();
                continue;
            }
            notes.push(format!(
                "BC {bc}: its own STL {rel} is the mesh wall `bc_{bc}` (normals into the fluid, as MFiX's CG walls){moves}"
            ));
            moving.meshes.push(ExtraMesh {
                name: format!("bc_{bc}"),
                stl,
                // A CG wall's STL has its normals into the fluid, as the wall mesh.
                one_sided: true,
                motion: Vec::new(),
                surface: surf.clone(),
                torque_center: None,
            });
            moving.walls.push(wall);
        }
    }
    // Internal surfaces.
    for n in is_stl {
        let rel = format!("is_{n:04}.stl");
        if !cx.dir.join(&rel).is_file() {
            return Err(cx.invalid(
                "is_type",
                &[n],
                format!(
                    "is 'STL', so MFiX reads {}, which does not exist",
                    cx.dir.join(&rel).display()
                ),
            ));
        }
        let (stl, wall) = geometry::other_stl(cx, &rel, &mut notes)?;
        moving.walls.push(wall);
        let v = kf.rates(cx, "is_wall_vel", n, 1.0)?;
        let w = kf.rates(cx, "is_wall_omega", n, factor)?;
        let c = center(cx, "is_wall_rot_center", n)?;
        let (motion, axes) = translate_then_rotate_zyx(&v, &w, c);
        notes.push(format!(
            "internal surface {n}: {rel} is the mesh wall `is_{n}` (both sides solid){}",
            if motion.is_empty() {
                ", at rest".to_owned()
            } else {
                format!(
                    ", moving as MFiX 25 moves it, R_z·R_y·R_x(∫ω) about is_wall_rot_center = {c:?} plus ∫is_wall_vel: motion [{}{}]{}",
                    if v.iter().any(Option::is_some) { "translate, " } else { "" },
                    axes.iter().map(|a| format!("rotate {a}")).collect::<Vec<_>>().join(", "),
                    omega_note(&unit)
                )
            }
        ));
        moving.meshes.push(ExtraMesh {
            name: format!("is_{n}"),
            stl,
            one_sided: false,
            motion,
            surface: None,
            torque_center: Some(c),
        });
    }
    Ok((moving, notes))
}

/// Phase `m`'s rigid motion (see the module docs), its torque centre and a note.
fn rigid_motion(
    cx: &Ctx,
    kf: &Keyframes,
    m: u32,
    factor: f64,
) -> Result<(Vec<MotionKw>, [f64; 3], String), DeckError> {
    let v = kf.rates(cx, "des_rigid_motion_vel", m, 1.0)?;
    let w = kf.rates(cx, "des_rigid_motion_omega", m, factor)?;
    let c = center(cx, "des_rigid_motion_rot_center", m)?;
    let consts = |s: &[Option<SignalKw>; 3]| -> Option<[f64; 3]> {
        let mut out = [0.0; 3];
        for (o, x) in out.iter_mut().zip(s) {
            match x {
                None => {}
                Some(SignalKw::Const(c)) => *o = *c,
                Some(SignalKw::Table(_)) => return None,
            }
        }
        Some(out)
    };
    let wn: Vec<usize> = (0..3).filter(|&a| w[a].is_some()).collect();
    let vn: Vec<usize> = (0..3).filter(|&a| v[a].is_some()).collect();
    if let (Some(vc), Some(wc)) = (consts(&v), consts(&w)) {
        // Constant rates: the screw of the field v + ω × (x − c) about its fixed axis.
        let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let w2 = dot(wc, wc);
        let mut motion = Vec::new();
        if w2 == 0.0 {
            if !vn.is_empty() {
                motion.push(MotionKw::Translate {
                    velocity: vc.map(SignalKw::Const),
                });
            }
            let note = if motion.is_empty() {
                "held where it is placed".to_owned()
            } else {
                format!("translating at {vc:?} m/s")
            };
            return Ok((motion, c, note));
        }
        let wmag = w2.sqrt();
        let axis = wc.map(|x| x / wmag);
        let along = dot(vc, axis);
        let vpar = axis.map(|a| a * along);
        let vperp = [0, 1, 2].map(|k| vc[k] - vpar[k]);
        let cross = [
            wc[1] * vperp[2] - wc[2] * vperp[1],
            wc[2] * vperp[0] - wc[0] * vperp[2],
            wc[0] * vperp[1] - wc[1] * vperp[0],
        ];
        let c2 = [0, 1, 2].map(|k| c[k] + cross[k] / w2);
        if along != 0.0 {
            motion.push(MotionKw::Translate {
                velocity: vpar.map(SignalKw::Const),
            });
        }
        motion.push(MotionKw::Rotate {
            center: c2,
            axis,
            omega: SignalKw::Const(wmag),
        });
        let note = format!(
            "the velocity field v + ω × (x − c) of des_rigid_motion_vel = {vc:?} m/s, ω = {wc:?} rad/s about c = {c:?}: a screw at {wmag} rad/s about the axis {axis:?} through {c2:?}{}",
            if along != 0.0 {
                format!(", advancing at {along} m/s along it")
            } else {
                String::new()
            }
        );
        return Ok((motion, c, note));
    }
    // Keyframed: MFiX's field where the rotation centre need not move.
    let along_axis = wn.len() == 1 && vn.iter().all(|&a| a == wn[0]);
    if !(wn.is_empty() || vn.is_empty() || along_axis) {
        return Err(cx.refused(
            "des_rigid_motion_vel",
            &[m, vn[0] as u32 + 1],
            "a keyframed rigid group translating across its rotation axis: MFiX 25 turns it about a fixed centre, whose screw axis would then move in time, which polydem's motions do not express (give constant rates, or a velocity along the one rotation axis)",
        ));
    }
    let (motion, axes) = translate_then_rotate_zyx(&v, &w, c);
    let note = format!(
        "keyframed: motion [{}{}] about des_rigid_motion_rot_center = {c:?}",
        if vn.is_empty() { "" } else { "translate, " },
        axes.iter()
            .map(|a| format!("rotate {a}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok((motion, c, note))
}

fn omega_note(unit: &str) -> String {
    if unit == "RAD/S" {
        String::new()
    } else {
        format!(
            "; ω in {unit} × {} = rad/s",
            omega_factor(unit).unwrap_or(1.0)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn omega_units_have_mfix_factors() {
        use std::f64::consts::PI;
        assert_eq!(omega_factor("rad/s"), Some(1.0));
        assert_eq!(omega_factor("DEG/S"), Some(PI / 180.0));
        assert_eq!(omega_factor("rev/s"), Some(2.0 * PI));
        assert_eq!(omega_factor("RAD/MIN"), Some(1.0 / 60.0));
        // Equal to the closed forms within rounding (MFiX computes them in these orders).
        assert!((omega_factor("deg/min").unwrap() - PI / 10800.0).abs() < 1e-18);
        assert!((omega_factor("REV/MIN").unwrap() - PI / 30.0).abs() < 1e-16);
        assert_eq!(omega_factor("rpm"), None);
    }

    #[test]
    fn keyframe_targets_parse() {
        assert_eq!(
            parse_target("BC_WALL_OMEGA(1, 3)"),
            Some(("bc_wall_omega".into(), vec![1, 3]))
        );
        assert_eq!(parse_target("bc_u_g(2)"), Some(("bc_u_g".into(), vec![2])));
        assert_eq!(parse_target("x(1"), None);
    }
}
