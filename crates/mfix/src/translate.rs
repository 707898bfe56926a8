//! A deck as a polydem scene.
//!
//! | MFiX | scene |
//! |---|---|
//! | `tstop`, `dtsolid_factor`, `gravity_x/y/z`, `des_intg_method = 'EULER'` | `[run]` end_time, dt_factor, `gravity`, symplectic Euler |
//! | `x_min` … `z_max` | `[domain]`, and MFiX's default wall on every domain face (`[[geometry.plane]]`) |
//! | `use_stl`, `geometry.stl` or the GUI's `geometry_dict` STL | `[geometry] stl` (normals into the fluid) |
//! | `solids_model = 'DEM'`, `d_p0`, `ro_s0`, IC/BC PSD keywords | `[[phase]]` density, reference_diameter, psd (one PSD per phase) |
//! | `des_coll_model = 'LSD'`, `kn`, `kt_fac`, `des_en_input`, `des_etat_fac`, `mew` (and `_w`) | `hooke` + `mfix` damping (D_P0 masses), `linear_history` |
//! | `des_coll_model = 'HERTZIAN'`, `e_young`, `v_poisson`, `ew_young`, `vw_poisson` | `hertz` + `restitution` damping |
//! | IC box with `ic_ep_s` / `ic_des_np` / `ic_des_sm`, lattice keywords, velocities, `ic_theta_m` | `[[init]]` box ∩ geometry, MFiX's 1.05·MAX_RADIUS wall clearance |
//! | `MI` with `bc_ep_s` (or `bc_massflow_s`, `bc_volflow_s`), velocities, start/end | `[[inlet]]` on the opening of the STL in that plane (its true area), or the BC rectangle |
//! | `NSW`/`FSW`/`PSW` on a domain face; `CG_NSW`/`CG_FSW`/`CG_PSW` | that face's plane; the STL |
//! | `cyclic_x/y/z` | `[domain] periodic` (those faces are not walls; a BC on one is refused) |
//! | `vtk_dt` | `[output] frame_interval` |

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use polydem_geometry::WallMesh;
use polydem_psd::{PsdSpec, fmt_real};
use polydem_scene::Scene;
use polydem_scene::schema::{
    Axis, Contact, DampingKw, Domain, FillKw, Geometry, Init, InletSpec, IntegratorKw, LatticeKw,
    MonitorKind, MonitorSpec, NormalKw, OutletShapeKw, OutletSpec, Output, PairOverride, Params,
    Phase, PhaseWallOverride, Plane, RollingKw, SceneFile, ShapeKw, TangentialKw,
};

use crate::parse::{Deck, Entry, Value, parse_deck};
use crate::{DeckError, display_key, gui, keywords};

/// A translated deck.
#[derive(Debug, Clone)]
pub struct Translation {
    /// The scene; relative paths in it are relative to [`Translation::base`].
    pub scene: SceneFile,
    /// The initial particles of `particle_input.dat` (`gener_part_config = .False.`),
    /// which replace the scene's seeding.
    pub initial: Option<polydem_core::ParticleTable>,
    /// The deck's folder.
    pub base: PathBuf,
    /// The deck's name, for logs.
    pub name: String,
    /// What a run logs once: the gas skipped, MFiX defaults applied, derived values.
    pub notes: Vec<String>,
    /// The irrelevant keywords the deck sets, grouped by reason (for one log line each).
    pub irrelevant: Vec<(&'static str, Vec<String>)>,
}

impl Translation {
    /// The validated scene.
    ///
    /// # Errors
    /// [`DeckError::Scene`] if the scene refuses a translated value.
    pub fn to_scene(&self) -> Result<Scene, DeckError> {
        Scene::validate(self.scene.clone(), self.base.clone(), self.name.clone()).map_err(
            |source| DeckError::Scene {
                file: self.name.clone(),
                err: Box::new(source),
            },
        )
    }

    /// The equivalent scene as TOML, with a header naming the deck.
    ///
    /// # Errors
    /// As [`Translation::to_scene`].
    pub fn scene_toml(&self) -> Result<String, DeckError> {
        let s = self.to_scene()?;
        let mut out = format!(
            "# polydem scene translated from the MFiX deck {} by dem-run --print-scene.\n\
             # Relative paths are relative to the deck's folder: save this file there.\n",
            self.name
        );
        for n in &self.notes {
            out.push_str(&format!("# {n}\n"));
        }
        out.push_str(&s.effective_toml());
        Ok(out)
    }
}

/// Read and translate a deck file.
///
/// # Errors
/// Every [`DeckError`].
pub fn load(path: &Path) -> Result<Translation, DeckError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| DeckError::Read {
        path: name.clone(),
        err: source,
    })?;
    let deck = parse_deck(&text, &name)?;
    let base = path
        .parent()
        .map(|p| {
            if p.as_os_str().is_empty() {
                PathBuf::from(".")
            } else {
                p.to_owned()
            }
        })
        .unwrap_or_else(|| PathBuf::from("."));
    translate(&deck, &base)
}

const UNDEFINED_NOTE: &str = "MFiX default";

struct Ctx<'a> {
    deck: &'a Deck,
    dir: &'a Path,
}

impl Ctx<'_> {
    fn file(&self) -> String {
        self.deck.file.clone()
    }
    fn entry(&self, key: &str, idx: &[u32]) -> Option<&Entry> {
        self.deck.keys.get(key).and_then(|m| m.get(idx))
    }
    fn line(&self, key: &str, idx: &[u32]) -> usize {
        self.entry(key, idx).map_or(0, |e| e.line)
    }
    fn invalid(&self, key: &str, idx: &[u32], msg: impl Into<String>) -> DeckError {
        DeckError::Invalid {
            file: self.file(),
            line: self.line(key, idx),
            key: display_key(key, idx),
            msg: msg.into(),
        }
    }
    fn refused(&self, key: &str, idx: &[u32], reason: impl Into<String>) -> DeckError {
        let k = match self.entry(key, idx) {
            Some(e) => format!("{} = {}", display_key(key, idx), e.value),
            None => format!("{} ({UNDEFINED_NOTE})", display_key(key, idx)),
        };
        DeckError::Refused {
            file: self.file(),
            line: self.line(key, idx),
            key: k,
            reason: reason.into(),
        }
    }
    /// `key(idx)` read by `get`, or an error naming what it must be (`want`).
    fn typed<T>(
        &self,
        key: &str,
        idx: &[u32],
        want: &str,
        get: impl Fn(&Value) -> Option<T>,
    ) -> Result<Option<T>, DeckError> {
        match self.entry(key, idx) {
            None => Ok(None),
            Some(e) => get(&e.value).map(Some).ok_or_else(|| {
                self.invalid(
                    key,
                    idx,
                    format!("must be {want} (got {}: {})", e.value.kind(), e.value),
                )
            }),
        }
    }
    fn real(&self, key: &str, idx: &[u32]) -> Result<Option<f64>, DeckError> {
        self.typed(key, idx, "a number", |v| match v {
            Value::Number(x) => Some(*x),
            _ => None,
        })
    }
    fn need(&self, key: &str, idx: &[u32], what: &str) -> Result<f64, DeckError> {
        self.real(key, idx)?
            .ok_or_else(|| self.invalid(key, idx, format!("is required ({what})")))
    }
    fn text(&self, key: &str, idx: &[u32]) -> Result<Option<String>, DeckError> {
        self.typed(key, idx, "a quoted string", |v| match v {
            Value::Text(s) => Some(s.trim().to_ascii_uppercase()),
            _ => None,
        })
    }
    fn logical(&self, key: &str, idx: &[u32]) -> Result<Option<bool>, DeckError> {
        self.typed(key, idx, "a logical, .True. or .False.", |v| match v {
            Value::Logical(b) => Some(*b),
            _ => None,
        })
    }
    /// The first indices used with `key` (IC/BC numbers), sorted.
    fn first_indices(&self, key: &str) -> Vec<u32> {
        let mut v: Vec<u32> = self
            .deck
            .keys
            .get(key)
            .map(|m| m.keys().filter_map(|i| i.first().copied()).collect())
            .unwrap_or_default();
        v.sort_unstable();
        v.dedup();
        v
    }
    /// A per-(region, phase) value that decks write as `key(r,m)` or, for one phase or
    /// one value per region, `key(r)`.
    fn real_rm(&self, key: &str, r: u32, m: u32) -> Result<Option<f64>, DeckError> {
        match self.real(key, &[r, m])? {
            Some(x) => Ok(Some(x)),
            None => self.real(key, &[r]),
        }
    }
    fn text_rm(&self, key: &str, r: u32, m: u32) -> Result<Option<String>, DeckError> {
        match self.text(key, &[r, m])? {
            Some(x) => Ok(Some(x)),
            None => self.text(key, &[r]),
        }
    }
}

/// Check every keyword is known and none is refused; collect the irrelevant ones.
fn check_keywords(cx: &Ctx) -> Result<Vec<(&'static str, Vec<String>)>, DeckError> {
    let mut groups: BTreeMap<&'static str, Vec<String>> = BTreeMap::new();
    for (key, slots) in &cx.deck.keys {
        let (idx, first) = slots
            .iter()
            .next()
            .map(|(i, e)| (i.clone(), e.line))
            .unzip();
        let idx = idx.unwrap_or_default();
        let line = first.unwrap_or(0);
        if let Some(reason) = keywords::refusal(key) {
            return Err(DeckError::Refused {
                file: cx.file(),
                line,
                key: display_key(key, &idx),
                reason: reason.to_owned(),
            });
        }
        if let Some(reason) = keywords::irrelevant_reason(key) {
            groups.entry(reason).or_default().push(key.clone());
            continue;
        }
        if !keywords::is_known(key) {
            return Err(DeckError::Unknown {
                file: cx.file(),
                line,
                key: display_key(key, &idx),
                nearest: keywords::nearest(key).to_owned(),
            });
        }
    }
    // In the table's order.
    Ok(keywords::IRRELEVANT
        .iter()
        .filter_map(|g| groups.remove(g.reason).map(|k| (g.reason, k)))
        .collect())
}

/// Refuse decks that need the fluid; return the note for a skipped gas phase.
fn check_gas(cx: &Ctx) -> Result<Option<String>, DeckError> {
    for key in ["energy_eq"] {
        if cx.logical(key, &[])? == Some(true) {
            return Err(DeckError::Coupling {
                file: cx.file(),
                why: format!("{key} = .True. on line {}", cx.line(key, &[])),
            });
        }
    }
    if let Some(m) = cx.deck.keys.get("species_eq") {
        for (idx, e) in m {
            if e.value == Value::Logical(true) {
                return Err(DeckError::Coupling {
                    file: cx.file(),
                    why: format!(
                        "{} = .True. on line {}",
                        display_key("species_eq", idx),
                        e.line
                    ),
                });
            }
        }
    }
    if cx.logical("des_oneway_coupled", &[])? == Some(true) {
        return Err(DeckError::Coupling {
            file: cx.file(),
            why: format!(
                "des_oneway_coupled = .True. on line {}: the gas drives the particles",
                cx.line("des_oneway_coupled", &[])
            ),
        });
    }
    let ro_g0 = cx.real("ro_g0", &[])?;
    let mut on = Vec::new();
    for key in ["momentum_x_eq", "momentum_y_eq", "momentum_z_eq"] {
        match cx.logical(key, &[0])? {
            Some(true) => on.push(format!("{key}(0) = .True.")),
            None => on.push(format!("{key}(0) = .True. by default")),
            Some(false) => {}
        }
    }
    let gas_moves = match ro_g0 {
        Some(r) => r != 0.0,
        None => true,
    };
    if gas_moves && !on.is_empty() {
        let ro = match ro_g0 {
            Some(r) => format!("ro_g0 = {r}"),
            None => "ro_g0 undefined: ideal-gas density".to_owned(),
        };
        return Err(DeckError::Coupling {
            file: cx.file(),
            why: format!("{}, {ro}", on[0]),
        });
    }
    if ro_g0 == Some(0.0) {
        Ok(Some(
            "gas phase skipped: ro_g0 = 0, so the gas cannot move the particles (a pure granular run, as MFiX runs it)".to_owned(),
        ))
    } else {
        Ok(Some(
            "gas phase skipped: the gas momentum equations are off".to_owned(),
        ))
    }
}

fn psd_spec_text(
    cx: &Ctx,
    prefix: &str,
    r: u32,
    m: u32,
    d_p0: f64,
) -> Result<(String, Option<String>), DeckError> {
    let k = |s: &str| format!("{prefix}_psd_{s}");
    let ty = cx
        .text(&k("type"), &[r, m])?
        .unwrap_or_else(|| "MONO".into());
    let key = display_key(&k("type"), &[r, m]);
    let get = |s: &str| cx.real(&k(s), &[r, m]);
    let need = |s: &str| -> Result<f64, DeckError> {
        get(s)?.ok_or_else(|| {
            cx.invalid(
                &k(s),
                &[r, m],
                format!("is required with {key} = '{ty}' (MFiX Error 1000)"),
            )
        })
    };
    let opt = |name: &str, v: Option<f64>| v.map(|x| format!(",{name}={}", fmt_real(x)));
    let spec = match ty.as_str() {
        "MONO" => (format!("mono:d={}", fmt_real(d_p0)), None),
        "NORMAL" | "LOG_NORMAL" => {
            let fam = if ty == "NORMAL" {
                "normal"
            } else {
                "lognormal"
            };
            (
                format!(
                    "{fam}:mean={},stdev={}{}{}",
                    fmt_real(need("mean_dp")?),
                    fmt_real(need("stdev")?),
                    opt("min", get("min_dp")?).unwrap_or_default(),
                    opt("max", get("max_dp")?).unwrap_or_default()
                ),
                None,
            )
        }
        "UNIFORM" => (
            format!(
                "uniform:min={},max={}",
                fmt_real(need("min_dp")?),
                fmt_real(need("max_dp")?)
            ),
            None,
        ),
        "CUSTOM" => {
            let region = if prefix == "ic" {
                polydem_psd::mfix::Region::Ic
            } else {
                polydem_psd::mfix::Region::Bc
            };
            let canonical = polydem_psd::mfix::PsdFileName::new(region, r, m)
                .map_err(|e| cx.invalid(&k("type"), &[r, m], e.to_string()))?
                .to_string();
            let beside = cx.dir.join(&canonical);
            let (file, note) = if beside.is_file() {
                (canonical.clone(), None)
            } else {
                let which = format!("{prefix}_distributions");
                let g = gui::distribution(cx.deck, &which, r, m, cx.dir)?;
                match g.and_then(|g| g.file.map(|f| (g.name, f))) {
                    Some((name, f)) if f.is_file() => {
                        let rel = f
                            .strip_prefix(cx.dir)
                            .map_or_else(|_| f.clone(), Path::to_owned);
                        let rel = rel.display().to_string();
                        (
                            rel.clone(),
                            Some(format!(
                                "{key}: no {canonical} beside the deck; the GUI's PSD \"{name}\" file {rel} is used"
                            )),
                        )
                    }
                    _ => {
                        return Err(cx.invalid(
                            &k("type"),
                            &[r, m],
                            format!(
                                "'CUSTOM' needs the file {canonical} beside the deck (or a GUI {which} entry naming an existing file)"
                            ),
                        ));
                    }
                }
            };
            (format!("custom:file={file}"), note)
        }
        other => {
            return Err(cx.invalid(
                &k("type"),
                &[r, m],
                format!("unknown PSD type '{other}' (MONO, NORMAL, LOG_NORMAL, UNIFORM, CUSTOM)"),
            ));
        }
    };
    Ok(spec)
}

fn build_psd(cx: &Ctx, spec: &str, key: &str) -> Result<polydem_psd::Psd, DeckError> {
    let psd_err = |source| DeckError::Psd {
        file: cx.file(),
        key: key.to_owned(),
        err: Box::new(source),
    };
    let mut s = PsdSpec::parse(spec).map_err(psd_err)?;
    if let polydem_psd::SpecKind::Custom { file } = &s.kind
        && file.is_relative()
    {
        s.kind = polydem_psd::SpecKind::Custom {
            file: cx.dir.join(file),
        };
    }
    s.build().map_err(psd_err)
}

/// A planar BC/IC box: the axis with zero extent.
fn flat_axis(lo: [f64; 3], hi: [f64; 3]) -> Option<usize> {
    (0..3).find(|&a| lo[a] == hi[a])
}

/// An axis-aligned box as (low corner, high corner), m.
type Corners = ([f64; 3], [f64; 3]);

fn region_box(cx: &Ctx, p: &str, r: u32) -> Result<Option<Corners>, DeckError> {
    let keys = [
        ["x_w", "y_s", "z_b"].map(|s| format!("{p}_{s}")),
        ["x_e", "y_n", "z_t"].map(|s| format!("{p}_{s}")),
    ];
    let mut got = [[f64::NAN; 3]; 2];
    let mut any = false;
    for (side, ks) in keys.iter().enumerate() {
        for (a, k) in ks.iter().enumerate() {
            if let Some(x) = cx.real(k, &[r])? {
                got[side][a] = x;
                any = true;
            }
        }
    }
    if !any {
        return Ok(None);
    }
    for (side, ks) in keys.iter().enumerate() {
        for (a, k) in ks.iter().enumerate() {
            if got[side][a].is_nan() {
                return Err(cx.invalid(
                    k,
                    &[r],
                    format!(
                        "is required: {} {r} is given by {p}_x_w … {p}_z_t (coordinates)",
                        p.to_ascii_uppercase()
                    ),
                ));
            }
            if side == 1 && got[1][a] < got[0][a] {
                return Err(cx.invalid(
                    k,
                    &[r],
                    format!("is below {} ({})", keys[0][a], got[0][a]),
                ));
            }
        }
    }
    Ok(Some((got[0], got[1])))
}

/// The opening of `wall` in the plane `axis = c` inside [lo, hi]: (area, centroid,
/// inscribed radius about the centroid).
fn opening(
    wall: &WallMesh,
    axis: usize,
    c: f64,
    lo: [f64; 3],
    hi: [f64; 3],
    tol: f64,
) -> Option<(f64, [f64; 3], f64)> {
    let verts = &wall.mesh_data().vertices;
    let diag = wall.diagnostics();
    for lp in &diag.boundary_loops {
        let pts: Vec<[f64; 3]> = lp.vertices.iter().map(|&v| verts[v as usize]).collect();
        let in_plane = pts.iter().all(|p| (p[axis] - c).abs() <= tol);
        let in_box = pts
            .iter()
            .all(|p| (0..3).all(|a| a == axis || (p[a] >= lo[a] - tol && p[a] <= hi[a] + tol)));
        if !(in_plane && in_box) || pts.len() < 3 {
            continue;
        }
        let n = pts.len() as f64;
        let mut cen = [0.0; 3];
        for p in &pts {
            for a in 0..3 {
                cen[a] += p[a] / n;
            }
        }
        cen[axis] = c;
        let (u, w) = match axis {
            0 => (1, 2),
            1 => (2, 0),
            _ => (0, 1),
        };
        let mut r = f64::INFINITY;
        for k in 0..pts.len() {
            let (p, q) = (pts[k], pts[(k + 1) % pts.len()]);
            let (px, py, qx, qy) = (p[u] - cen[u], p[w] - cen[w], q[u] - cen[u], q[w] - cen[w]);
            let (dx, dy) = (qx - px, qy - py);
            let l2 = dx * dx + dy * dy;
            let t = if l2 > 0.0 {
                (-(px * dx + py * dy) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (ex, ey) = (px + t * dx, py + t * dy);
            r = r.min((ex * ex + ey * ey).sqrt());
        }
        return Some((lp.cap_area, cen, r));
    }
    None
}

const AXES: [&str; 3] = ["x", "y", "z"];

/// A domain face's name: `x_min` (side 0) or `x_max` (side 1).
fn face_name(axis: usize, side: usize) -> String {
    format!("{}_{}", AXES[axis], if side == 0 { "min" } else { "max" })
}

/// A point on a domain face and its normal into the domain.
fn face_plane(lo: [f64; 3], hi: [f64; 3], axis: usize, side: usize) -> ([f64; 3], [f64; 3]) {
    let (mut point, mut normal) = (lo, [0.0; 3]);
    if side == 0 {
        normal[axis] = 1.0;
    } else {
        point[axis] = hi[axis];
        normal[axis] = -1.0;
    }
    (point, normal)
}

/// Translate a parsed deck; `dir` is its folder (STL and PSD files are found there).
///
/// # Errors
/// Every [`DeckError`] but [`DeckError::Read`].
pub fn translate(deck: &Deck, dir: &Path) -> Result<Translation, DeckError> {
    let cx = Ctx { deck, dir };
    let irrelevant = check_keywords(&cx)?;
    let mut notes = Vec::new();
    if let Some(n) = check_gas(&cx)? {
        notes.push(n);
    }
    // Run control.
    if let Some(u) = cx.text("units", &[])?
        && u != "SI"
    {
        return Err(cx.refused("units", &[], "polydem works in SI units: convert the deck"));
    }
    if let Some(t) = cx.text("run_type", &[])?
        && t != "NEW"
    {
        return Err(cx.refused(
            "run_type",
            &[],
            "restarts from MFiX restart files are not supported; run_type = 'new' only",
        ));
    }
    if let Some(t) = cx.real("time", &[])?
        && t != 0.0
    {
        return Err(cx.refused("time", &[], "runs start at t = 0"));
    }
    if let Some(c) = cx.text("coordinates", &[])?
        && c != "CARTESIAN"
    {
        return Err(cx.refused("coordinates", &[], "only CARTESIAN coordinates"));
    }
    if cx.logical("no_k", &[])? == Some(true) {
        return Err(cx.refused("no_k", &[], "2-D runs are not supported (polydem is 3-D)"));
    }
    // Cyclic axes are periodic for the particles (contacts and springs across the faces,
    // through ghost images); the pressure-driven forms drive the gas, which is not solved.
    let mut periodic = Vec::new();
    for (a, axis) in [Axis::X, Axis::Y, Axis::Z].into_iter().enumerate() {
        let pd = format!("cyclic_{}_pd", AXES[a]);
        if cx.logical(&pd, &[])? == Some(true) {
            return Err(cx.refused(
                &pd,
                &[],
                "a pressure-driven cyclic axis drives the gas, which polydem does not solve (cyclic_x/y/z without _pd is periodic for the particles)",
            ));
        }
        if cx.logical(&format!("cyclic_{}", AXES[a]), &[])? == Some(true) {
            periodic.push((a, axis));
        }
    }
    if cx.logical("call_usr", &[])? == Some(true) {
        return Err(cx.refused(
            "call_usr",
            &[],
            "MFiX user routines (usr*.f) cannot run in polydem",
        ));
    }
    if cx.logical("use_cohesion", &[])? == Some(true) {
        return Err(cx.refused("use_cohesion", &[], "cohesion is not supported"));
    }
    let tstop = cx.need("tstop", &[], "the end time, s")?;
    let integrator = match cx.text("des_intg_method", &[])?.as_deref() {
        None | Some("EULER") => IntegratorKw::SymplecticEuler,
        Some(_) => {
            return Err(cx.refused(
                "des_intg_method",
                &[],
                "only 'EULER' (MFiX's symplectic Euler); a scene can use integrator = \"velocity_verlet\"",
            ));
        }
    };
    let dt_factor = match cx.real("dtsolid_factor", &[])? {
        Some(f) if f < 10.0 => {
            return Err(cx.invalid(
                "dtsolid_factor",
                &[],
                format!("must be ≥ 10 as in MFiX (got {f})"),
            ));
        }
        Some(f) => f,
        None => 50.0,
    };
    let gravity = {
        let g = [
            cx.real("gravity_x", &[])?,
            cx.real("gravity_y", &[])?,
            cx.real("gravity_z", &[])?,
        ];
        if g.iter().any(Option::is_some) {
            g.map(|x| x.unwrap_or(0.0))
        } else {
            let mag = cx.real("gravity", &[])?.unwrap_or(9.80665);
            notes.push(format!(
                "gravity: no gravity_x/y/z, so MFiX's −{mag} m/s² along y"
            ));
            [0.0, -mag, 0.0]
        }
    };
    // Domain.
    let mut lo = [0.0; 3];
    let mut hi = [0.0; 3];
    for a in 0..3 {
        let ax = AXES[a];
        lo[a] = cx.real(&format!("{ax}_min"), &[])?.unwrap_or(0.0);
        hi[a] = match (
            cx.real(&format!("{ax}_max"), &[])?,
            cx.real(&format!("{ax}length"), &[])?,
        ) {
            (Some(h), _) => h,
            (None, Some(l)) => lo[a] + l,
            (None, None) => {
                return Err(cx.invalid(
                    &format!("{ax}_max"),
                    &[],
                    format!("is required (or {ax}length): the domain box"),
                ));
            }
        };
        if !(hi[a] > lo[a]) {
            return Err(cx.invalid(
                &format!("{ax}_max"),
                &[],
                format!("must exceed {ax}_min ({} ≤ {})", hi[a], lo[a]),
            ));
        }
    }
    let span = (0..3).map(|a| hi[a] - lo[a]).fold(0.0, f64::max);
    let tol = 1e-9 * span;
    // Geometry.
    let use_stl = cx.logical("use_stl", &[])?.unwrap_or(false);
    if cx.logical("cartesian_grid", &[])? == Some(true) && !use_stl {
        return Err(cx.refused(
            "cartesian_grid",
            &[],
            "cut-cell geometry without an STL (quadrics or GUI shapes) cannot be read: export it as STL and set use_stl = .True.",
        ));
    }
    for (k, d) in [
        ("scale_stl", 1.0),
        ("tx_stl", 0.0),
        ("ty_stl", 0.0),
        ("tz_stl", 0.0),
    ] {
        if let Some(v) = cx.real(k, &[])?
            && v != d
        {
            return Err(cx.refused(
                k,
                &[],
                "polydem reads the STL as it is: transform the file instead",
            ));
        }
    }
    let stl: Option<String> = if use_stl {
        let beside = dir.join("geometry.stl");
        if beside.is_file() {
            Some("geometry.stl".into())
        } else {
            match gui::stl(deck, dir)? {
                Some(p) if p.is_file() => {
                    let rel = p
                        .strip_prefix(dir)
                        .map_or_else(|_| p.clone(), Path::to_owned);
                    let rel = rel.display().to_string();
                    notes.push(format!(
                        "geometry: no geometry.stl beside the deck; the GUI's geometry_dict names {rel}"
                    ));
                    Some(rel)
                }
                Some(p) => {
                    return Err(cx.invalid(
                        "use_stl",
                        &[],
                        format!(
                            "no geometry.stl beside the deck, and the GUI's STL {} does not exist",
                            p.display()
                        ),
                    ));
                }
                None => {
                    return Err(cx.invalid(
                        "use_stl",
                        &[],
                        "no geometry.stl beside the deck and no STL in the GUI's geometry_dict",
                    ));
                }
            }
        }
    } else {
        None
    };
    let wall = match &stl {
        Some(s) => {
            let p = dir.join(s);
            Some(
                WallMesh::from_stl(&p).map_err(|source| DeckError::Geometry {
                    file: cx.file(),
                    stl: p.display().to_string(),
                    err: Box::new(source),
                })?,
            )
        }
        None => None,
    };
    // Phases.
    let mmax = match cx.real("mmax", &[])? {
        Some(m) if m >= 1.0 && m.fract() == 0.0 && m <= 100.0 => m as u32,
        Some(m) => {
            return Err(cx.invalid(
                "mmax",
                &[],
                format!("must be an integer in 1..=100 (got {m})"),
            ));
        }
        None => 1,
    };
    let mut d_p0 = Vec::new();
    let mut rho = Vec::new();
    for m in 1..=mmax {
        match cx.text("solids_model", &[m])?.as_deref() {
            Some("DEM") => {}
            Some(other) => {
                return Err(cx.refused(
                    "solids_model",
                    &[m],
                    format!("only 'DEM' solids (got '{other}')"),
                ));
            }
            None => {
                return Err(cx.refused(
                    "solids_model",
                    &[m],
                    "MFiX's default is 'TFM'; polydem runs 'DEM' solids only: set solids_model = 'DEM'",
                ));
            }
        }
        let d = cx.need("d_p0", &[m], "the phase's reference diameter, m")?;
        if !(d > 0.0) {
            return Err(cx.invalid("d_p0", &[m], format!("must be > 0 m (got {d})")));
        }
        let r = cx.real("ro_s0", &[m])?.ok_or_else(|| {
            cx.refused(
                "ro_s0",
                &[m],
                "a variable solids density (from species) needs the species equations; give ro_s0",
            )
        })?;
        if !(r > 0.0) {
            return Err(cx.invalid("ro_s0", &[m], format!("must be > 0 kg/m³ (got {r})")));
        }
        d_p0.push(d);
        rho.push(r);
    }
    // Initial conditions and boundary conditions carrying each phase, with their PSDs.
    let mut psd_of: Vec<Option<(String, String)>> = vec![None; mmax as usize];
    // The PSD of (IC or BC `r`, phase `m`), kept as the phase's PSD; a second, different
    // one for the same phase is refused.
    let take_psd = |prefix: &str,
                    r: u32,
                    m: u32,
                    notes: &mut Vec<String>,
                    psd_of: &mut Vec<Option<(String, String)>>|
     -> Result<(), DeckError> {
        let (spec, note) = psd_spec_text(&cx, prefix, r, m, d_p0[m as usize - 1])?;
        notes.extend(note);
        let key = display_key(&format!("{prefix}_psd_type"), &[r, m]);
        let slot = &mut psd_of[m as usize - 1];
        match slot {
            Some((s, k)) if *s != spec => Err(DeckError::Refused {
                file: cx.file(),
                line: 0,
                key: key.clone(),
                reason: format!(
                    "phase {m} has a different PSD in {k} ({s}) than in {key} ({spec}); a polydem phase has one PSD: make them separate phases"
                ),
            }),
            Some(_) => Ok(()),
            None => {
                *slot = Some((spec, key));
                Ok(())
            }
        }
    };
    let gener = cx.logical("gener_part_config", &[])?.unwrap_or(false);
    struct IcPhase {
        ic: u32,
        m: u32,
        box_: ([f64; 3], [f64; 3]),
        quantity: (Option<f64>, Option<u64>, Option<f64>),
    }
    let mut ic_phases = Vec::new();
    let mut ics: Vec<u32> = Vec::new();
    for key in [
        "ic_x_w", "ic_x_e", "ic_y_s", "ic_y_n", "ic_z_b", "ic_z_t", "ic_ep_s",
    ] {
        ics.extend(cx.first_indices(key));
    }
    ics.sort_unstable();
    ics.dedup();
    for &ic in &ics {
        let Some(b) = region_box(&cx, "ic", ic)? else {
            return Err(cx.invalid(
                "ic_x_w",
                &[ic],
                format!("IC {ic} has solids keywords but no region (ic_x_w … ic_z_t)"),
            ));
        };
        if cx.text("ic_type", &[ic])?.is_some() {
            return Err(cx.refused("ic_type", &[ic], "IC patches (restarts) are not supported"));
        }
        if cx.real("ic_ep_g", &[ic])? == Some(1.0) {
            continue;
        }
        for m in 1..=mmax {
            let ep = cx.real("ic_ep_s", &[ic, m])?.filter(|x| *x > 0.0);
            let np = cx.real("ic_des_np", &[ic, m])?.filter(|x| *x > 0.0);
            let sm = cx.real("ic_des_sm", &[ic, m])?.filter(|x| *x > 0.0);
            let given = [ep, np, sm].iter().filter(|x| x.is_some()).count();
            if given == 0 {
                continue;
            }
            if given > 1 {
                return Err(cx.invalid(
                    "ic_ep_s",
                    &[ic, m],
                    "give one of ic_ep_s, ic_des_np, ic_des_sm per IC and phase (MFiX Error 1005)",
                ));
            }
            if let Some(e) = ep
                && e > 0.7
            {
                return Err(cx.invalid(
                    "ic_ep_s",
                    &[ic, m],
                    format!("must be in [0, 0.7] (MFiX Error 1012; got {e})"),
                ));
            }
            if let Some(n) = np
                && n.fract() != 0.0
            {
                return Err(cx.invalid("ic_des_np", &[ic, m], "must be an integer"));
            }
            if !gener {
                // MFiX reads particle_input.dat instead; IC solids do not seed.
                continue;
            }
            take_psd("ic", ic, m, &mut notes, &mut psd_of)?;
            ic_phases.push(IcPhase {
                ic,
                m,
                box_: b,
                quantity: (ep, np.map(|n| n as u64), sm),
            });
        }
    }
    // particle_input.dat (gener_part_config = .False.).
    let mut initial = None;
    let n_particles = cx.real("particles", &[])?;
    if !gener && n_particles != Some(0.0) {
        let path = dir.join("particle_input.dat");
        let name = path.display().to_string();
        let text = std::fs::read_to_string(&path).map_err(|source| {
            if source.kind() == std::io::ErrorKind::NotFound {
                cx.invalid(
                    "gener_part_config",
                    &[],
                    format!(
                        "is .False., so the particles come from {name}, which does not exist (MFiX Error 1100; set particles = 0 to start empty)"
                    ),
                )
            } else {
                DeckError::Read {
                    path: name.clone(),
                    err: source,
                }
            }
        })?;
        let refs: Vec<crate::particles::PhaseRef> = (0..mmax as usize)
            .map(|k| crate::particles::PhaseRef {
                d_p0: d_p0[k],
                density: rho[k],
            })
            .collect();
        let t = crate::particles::read_particle_input(
            &text,
            &name,
            n_particles.map(|n| n.max(0.0) as u64),
            &refs,
        )?;
        notes.push(format!(
            "initial particles: {} from particle_input.dat (gener_part_config = .False.); a scene cannot hold them: run the TOML with --init and a particles CSV",
            t.len()
        ));
        initial = Some(t);
    }
    // Boundary conditions.
    let mut planes: Vec<Plane> = Vec::new();
    let mut face_names: [[Vec<String>; 2]; 3] = Default::default();
    struct InletPhase {
        bc: u32,
        m: u32,
        axis: usize,
        sign: f64,
        at: f64,
        box_: ([f64; 3], [f64; 3]),
    }
    let mut inlet_phases = Vec::new();
    let mut cg_walls = Vec::new();
    let mut outlets: Vec<OutletSpec> = Vec::new();
    let mut open_faces: [[Option<(u32, String)>; 2]; 3] = Default::default();
    for bc in cx.first_indices("bc_type") {
        let ty = cx.text("bc_type", &[bc])?.unwrap_or_default();
        let box_ = region_box(&cx, "bc", bc)?;
        let face_of = |b: ([f64; 3], [f64; 3])| -> Option<(usize, usize)> {
            let a = flat_axis(b.0, b.1)?;
            if (b.0[a] - lo[a]).abs() <= tol {
                Some((a, 0))
            } else if (b.0[a] - hi[a]).abs() <= tol {
                Some((a, 1))
            } else {
                None
            }
        };
        match ty.as_str() {
            "NSW" | "FSW" | "PSW" | "NO_SLIP_WALL" | "FREE_SLIP_WALL" | "PAR_SLIP_WALL" => {
                let b = box_.ok_or_else(|| {
                    cx.invalid(
                        "bc_x_w",
                        &[bc],
                        format!("BC {bc} ('{ty}') needs its region"),
                    )
                })?;
                match face_of(b) {
                    Some((a, s)) => face_names[a][s].push(format!("BC {bc} {ty}")),
                    None => {
                        return Err(cx.refused(
                            "bc_type",
                            &[bc],
                            "a wall BC inside the domain (not on a domain face): make it part of the STL (a CG_ wall)",
                        ));
                    }
                }
            }
            "CG_NSW" | "CG_FSW" | "CG_PSW" => {
                if wall.is_none() {
                    return Err(cx.refused(
                        "bc_type",
                        &[bc],
                        "a cut-cell wall needs the STL (use_stl = .True.)",
                    ));
                }
                cg_walls.push(bc);
            }
            "MI" | "MASS_INFLOW" => {
                let b = box_.ok_or_else(|| {
                    cx.invalid(
                        "bc_x_w",
                        &[bc],
                        format!("BC {bc} ('{ty}') needs its region"),
                    )
                })?;
                let Some((axis, side)) = face_of(b) else {
                    return Err(cx.refused(
                        "bc_type",
                        &[bc],
                        "a mass inlet must lie on a domain face (its plane sets the direction into the domain)",
                    ));
                };
                face_names[axis][side].push(format!("BC {bc} MI: a lid above the inlet"));
                let sign = if side == 0 { 1.0 } else { -1.0 };
                for m in 1..=mmax {
                    let ep = cx.real("bc_ep_s", &[bc, m])?.unwrap_or(0.0);
                    let mf = cx.real("bc_massflow_s", &[bc, m])?;
                    let vf = cx.real("bc_volflow_s", &[bc, m])?;
                    let carries = match (mf, vf) {
                        (Some(q), _) => q > 0.0,
                        (None, Some(q)) => q > 0.0,
                        (None, None) => ep > 0.0,
                    };
                    if !carries {
                        continue;
                    }
                    take_psd("bc", bc, m, &mut notes, &mut psd_of)?;
                    inlet_phases.push(InletPhase {
                        bc,
                        m,
                        axis,
                        sign,
                        at: b.0[axis],
                        box_: b,
                    });
                }
            }
            "PO" | "MO" | "P_OUTFLOW" | "MASS_OUTFLOW" => {
                if cx.logical("bc_po_apply_to_des", &[bc])? == Some(false) {
                    // Not an outlet for the particles, but still a BC: none may sit on a
                    // cyclic face.
                    if let Some((axis, side)) = box_.and_then(face_of)
                        && periodic.iter().any(|&(p, _)| p == axis)
                    {
                        return Err(cx.refused(
                            &format!("cyclic_{}", AXES[axis]),
                            &[],
                            format!(
                                "BC {bc} {ty} is on the domain face {} of the cyclic {} axis (a cyclic face takes no BC)",
                                face_name(axis, side),
                                AXES[axis]
                            ),
                        ));
                    }
                    continue;
                }
                let b = box_.ok_or_else(|| {
                    cx.invalid(
                        "bc_x_w",
                        &[bc],
                        format!("BC {bc} ('{ty}') needs its region"),
                    )
                })?;
                let Some((axis, side)) = face_of(b) else {
                    return Err(cx.refused(
                        "bc_type",
                        &[bc],
                        "an outlet must lie on a domain face (its plane says which side is outside)",
                    ));
                };
                let whole =
                    (0..3).all(|a| a == axis || (b.0[a] <= lo[a] + tol && b.1[a] >= hi[a] - tol));
                if !whole {
                    return Err(cx.refused(
                        "bc_type",
                        &[bc],
                        format!(
                            "an outlet on part of the domain face {}: polydem's domain walls are whole planes, so the rest of the face cannot stay a wall; make the outlet the whole face (an STL can close the rest)",
                            face_name(axis, side)
                        ),
                    ));
                }
                let (point, normal) = face_plane(lo, hi, axis, side);
                let name = format!("BC {bc} {ty}");
                open_faces[axis][side] = Some((bc, name.clone()));
                if ty == "MO" || ty == "MASS_OUTFLOW" {
                    notes.push(format!(
                        "{name}: removes particles as a PO does; MFiX's MO also sets the velocity of particles in their last radius before the plane to the BC's solids velocity"
                    ));
                }
                outlets.push(OutletSpec {
                    name: Some(name),
                    shape: OutletShapeKw::Plane,
                    point: Some(point),
                    normal: Some(normal),
                    region_box: None,
                });
            }
            "CG_MI" | "CG_PO" | "OUTFLOW" | "P_INFLOW" | "PI" | "OF" => {
                return Err(cx.refused(
                    "bc_type",
                    &[bc],
                    "MFiX itself refuses this BC type with DEM solids (check_bc_dem)",
                ));
            }
            "DUMMY" => {}
            other => {
                return Err(cx.invalid(
                    "bc_type",
                    &[bc],
                    format!(
                        "unknown BC type '{other}' (NSW, FSW, PSW, CG_NSW, CG_FSW, CG_PSW, MI, PO, MO, DUMMY)"
                    ),
                ));
            }
        }
    }
    // Every domain face is a wall, as MFiX's default walls, except those an outlet opens and
    // those of cyclic axes (MFiX allows no BC on them).
    for (a, faces) in face_names.iter().enumerate() {
        if periodic.iter().any(|&(p, _)| p == a) {
            for (s, bcs) in faces.iter().enumerate() {
                let claimed = bcs.first().or(open_faces[a][s].as_ref().map(|(_, n)| n));
                if let Some(name) = claimed {
                    return Err(cx.refused(
                        &format!("cyclic_{}", AXES[a]),
                        &[],
                        format!(
                            "{name} is on the domain face {} of the cyclic {} axis (a cyclic face takes no BC)",
                            face_name(a, s),
                            AXES[a]
                        ),
                    ));
                }
            }
            continue;
        }
        for (s, bcs) in faces.iter().enumerate() {
            if let Some((bc, name)) = &open_faces[a][s] {
                if !bcs.is_empty() {
                    return Err(cx.refused(
                        "bc_type",
                        &[*bc],
                        format!(
                            "{name} opens the domain face {} that {} also claims",
                            face_name(a, s),
                            bcs.join(", ")
                        ),
                    ));
                }
                continue;
            }
            let (point, normal) = face_plane(lo, hi, a, s);
            let mut name = format!("domain {}", face_name(a, s));
            if !bcs.is_empty() {
                name = format!("{name} ({})", bcs.join(", "));
            }
            planes.push(Plane {
                name: Some(name),
                point,
                normal,
            });
        }
    }
    if !periodic.is_empty() {
        let names: Vec<&str> = periodic.iter().map(|&(a, _)| AXES[a]).collect();
        notes.push(format!(
            "cyclic {}: periodic for the particles (contacts and springs act across the faces, through ghost images); those faces are not walls",
            names.join(", ")
        ));
    }
    // Walls of the whole domain are MFiX's default walls; note once.
    notes.push(
        "walls: every domain face is a wall (MFiX's default walls) unless a PO/MO opens it; wall BCs on a face are that wall, not a second one".to_owned(),
    );
    if !outlets.is_empty() {
        notes.push("outlets (PO/MO): a particle is removed once its centre is on or beyond the outlet plane, as MFiX; MFiX's EXITING state in the last radius (PO: tangential velocity zeroed, no wall contacts) is not modelled".to_owned());
    }
    // PSDs: a phase carried by no IC or BC is monodisperse at D_P0.
    let mut phases = Vec::new();
    let mut psds = Vec::new();
    for m in 1..=mmax {
        // A phase given only by particle_input.dat: its diameters' range (for histograms
        // and the solver's smallest diameter), or D_P0.
        let from_file = initial.as_ref().map(|t: &polydem_core::ParticleTable| {
            t.d.iter()
                .zip(&t.phase)
                .filter(|(_, p)| **p == m)
                .fold((f64::INFINITY, 0.0_f64), |(a, b), (d, _)| {
                    (a.min(*d), b.max(*d))
                })
        });
        let spec = psd_of[m as usize - 1].as_ref().map_or_else(
            || match from_file {
                Some((a, b)) if a < b => {
                    notes.push(format!(
                        "phase {m}: its PSD is the range of its particle_input.dat diameters, uniform on [{a:e}, {b:e}] m (for the histograms only)"
                    ));
                    format!("uniform:min={},max={}", fmt_real(a), fmt_real(b))
                }
                _ => format!("mono:d={}", fmt_real(d_p0[m as usize - 1])),
            },
            |s| s.0.clone(),
        );
        let key = psd_of[m as usize - 1]
            .as_ref()
            .map_or_else(|| display_key("d_p0", &[m]), |s| s.1.clone());
        psds.push(build_psd(&cx, &spec, &key)?);
        phases.push(Phase {
            id: m,
            density: rho[m as usize - 1],
            psd: spec,
            reference_diameter: Some(d_p0[m as usize - 1]),
            young_modulus: None,
            poisson_ratio: None,
        });
    }
    // MFiX's MAX_RADIUS at seeding: D_P0/2 of every phase and the max of every IC and BC PSD
    // (a CUSTOM BC max excepted, which MFiX never adds).
    let max_radius = (0..mmax as usize)
        .map(|k| {
            let custom_bc_only = phases[k].psd.starts_with("custom:")
                && psd_of[k].as_ref().is_some_and(|s| s.1.starts_with("bc_"));
            let psd_max = if custom_bc_only { 0.0 } else { psds[k].max() };
            (0.5 * d_p0[k]).max(0.5 * psd_max)
        })
        .fold(0.0, f64::max);
    // Contact.
    let model = cx
        .text("des_coll_model", &[])?
        .unwrap_or_else(|| "LSD".into());
    let n_pairs = (mmax * (mmax + 1) / 2) as usize;
    let pair_index = |a: u32, b: u32| -> u32 {
        // MFiX's order: (1,1), (1,2), …, (1,N), (2,2), …
        let (a, b) = (a.min(b), a.max(b));
        (1..a).map(|i| mmax - i + 1).sum::<u32>() + (b - a) + 1
    };
    let mut en = Vec::new();
    for k in 1..=n_pairs as u32 {
        let e = cx.need(
            "des_en_input",
            &[k],
            &format!(
                "the normal restitution of each phase pair, {n_pairs} values in MFiX's order (1,1), (1,2), …, (2,2), …"
            ),
        )?;
        if !(0.0..=1.0).contains(&e) {
            return Err(cx.invalid("des_en_input", &[k], format!("must be in [0, 1] (got {e})")));
        }
        en.push(e);
    }
    let mut enw = Vec::new();
    for m in 1..=mmax {
        let e = cx.need(
            "des_en_wall_input",
            &[m],
            "the phase–wall normal restitution",
        )?;
        if !(0.0..=1.0).contains(&e) {
            return Err(cx.invalid(
                "des_en_wall_input",
                &[m],
                format!("must be in [0, 1] (got {e})"),
            ));
        }
        enw.push(e);
    }
    let unit = |key: &str, v: Option<f64>| -> Result<Option<f64>, DeckError> {
        match v {
            Some(x) if !(0.0..=1.0).contains(&x) => {
                Err(cx.invalid(key, &[], format!("must be in [0, 1] (got {x})")))
            }
            _ => Ok(v),
        }
    };
    let mew = cx.need("mew", &[], "the particle–particle friction coefficient")?;
    let mew_w = cx.need("mew_w", &[], "the particle–wall friction coefficient")?;
    for (k, v) in [("mew", mew), ("mew_w", mew_w)] {
        if v < 0.0 {
            return Err(cx.invalid(k, &[], format!("must be ≥ 0 (got {v})")));
        }
    }
    for k in ["mew_r", "mew_rw"] {
        if let Some(v) = cx.real(k, &[])?
            && v != 0.0
        {
            return Err(cx.refused(
                k,
                &[],
                "MFiX's rolling torque −mew_r·k_n·δ·ω̂ (a length, no radius factor) has no polydem equivalent; a scene has rolling = \"constant\" (μ_r·R*·F_n)",
            ));
        }
    }
    let etat = unit("des_etat_fac", cx.real("des_etat_fac", &[])?)?;
    let etat_w = unit("des_etat_w_fac", cx.real("des_etat_w_fac", &[])?)?;
    if etat.is_none() || etat_w.is_none() {
        notes.push(
            "des_etat_fac / des_etat_w_fac undefined: 0.5, as MFiX sets them (with its warning)"
                .into(),
        );
    }
    let e_all = en[0];
    let ew_all = enw[0];
    let mut pairs = Vec::new();
    if en.iter().any(|e| *e != e_all) {
        for a in 1..=mmax {
            for b in a..=mmax {
                pairs.push(PairOverride {
                    phases: [a, b],
                    kn: None,
                    kt_fac: None,
                    restitution: Some(en[pair_index(a, b) as usize - 1]),
                    etat_fac: None,
                    friction: None,
                    rolling_friction: None,
                });
            }
        }
    }
    let mut phase_walls = Vec::new();
    if enw.iter().any(|e| *e != ew_all) {
        for m in 1..=mmax {
            phase_walls.push(PhaseWallOverride {
                phase: m,
                kn: None,
                kt_fac: None,
                restitution: Some(enw[m as usize - 1]),
                etat_fac: None,
                friction: None,
                rolling_friction: None,
            });
        }
    }
    let mut contact = Contact {
        normal: NormalKw::Hooke,
        damping: DampingKw::Mfix,
        tangential: Some(TangentialKw::LinearHistory),
        rolling: RollingKw::None,
        wall_young_modulus: None,
        wall_poisson_ratio: None,
        particles: Params {
            kn: None,
            kt_fac: None,
            restitution: Some(e_all),
            etat_fac: Some(etat.unwrap_or(0.5)),
            friction: Some(mew),
            rolling_friction: None,
        },
        wall: Some(Params {
            kn: None,
            kt_fac: None,
            restitution: Some(ew_all),
            etat_fac: Some(etat_w.unwrap_or(0.5)),
            friction: Some(mew_w),
            rolling_friction: None,
        }),
        pairs,
        phase_walls,
    };
    match model.as_str() {
        "LSD" => {
            let kn = cx.need("kn", &[], "the LSD normal stiffness, N/m")?;
            let kn_w = cx.need("kn_w", &[], "the LSD wall normal stiffness, N/m")?;
            let kt = unit("kt_fac", cx.real("kt_fac", &[])?)?.unwrap_or(2.0 / 7.0);
            let kt_w = unit("kt_w_fac", cx.real("kt_w_fac", &[])?)?.unwrap_or(2.0 / 7.0);
            contact.particles.kn = Some(kn);
            contact.particles.kt_fac = Some(kt);
            if let Some(w) = contact.wall.as_mut() {
                w.kn = Some(kn_w);
                w.kt_fac = Some(kt_w);
            }
            for k in ["des_et_input", "des_et_wall_input"] {
                if cx.deck.keys.contains_key(k) {
                    notes.push(format!("{k}: ignored with LSD, as MFiX ignores it"));
                }
            }
        }
        "HERTZIAN" => {
            contact.normal = NormalKw::Hertz;
            contact.damping = DampingKw::Restitution;
            contact.tangential = Some(TangentialKw::Mindlin);
            for (m, ph) in phases.iter_mut().enumerate() {
                let m = m as u32 + 1;
                ph.young_modulus =
                    Some(cx.need("e_young", &[m], "Young's modulus of the phase, Pa")?);
                let nu = cx.need("v_poisson", &[m], "Poisson's ratio of the phase")?;
                if !(nu > -1.0 && nu <= 0.5) {
                    return Err(cx.invalid(
                        "v_poisson",
                        &[m],
                        format!("must be in (−1, 0.5] (got {nu})"),
                    ));
                }
                ph.poisson_ratio = Some(nu);
            }
            contact.wall_young_modulus =
                Some(cx.need("ew_young", &[], "the wall's Young's modulus, Pa")?);
            contact.wall_poisson_ratio =
                Some(cx.need("vw_poisson", &[], "the wall's Poisson ratio")?);
            notes.push("des_coll_model = 'HERTZIAN': polydem's Hertz–Mindlin with damping from each pair's actual masses (MFiX uses the D_P0 masses and des_et_input; the tangential damping here is etat_fac·η_n)".into());
        }
        other => {
            return Err(cx.invalid(
                "des_coll_model",
                &[],
                format!("unknown model '{other}' (LSD, HERTZIAN)"),
            ));
        }
    }
    // DTSOLID (LSD): MFiX's shortest damped collision time over the phase pairs, with the
    // D_P0 masses (mfix-semantics §5.1), / dtsolid_factor. Hertz: polydem's automatic rule.
    let mut dt = None;
    if model == "LSD" {
        let kn = contact.particles.kn.unwrap_or(f64::NAN);
        let mass = |m: usize| std::f64::consts::FRAC_PI_6 * d_p0[m].powi(3) * rho[m];
        let mut t_min = f64::INFINITY;
        for a in 1..=mmax {
            for b in a..=mmax {
                let (ma, mb) = (mass(a as usize - 1), mass(b as usize - 1));
                let m_eff = ma * mb / (ma + mb);
                let e = en[pair_index(a, b) as usize - 1];
                let eta = if e > 0.0 {
                    2.0 * (kn * m_eff).sqrt() * e.ln().abs()
                        / (std::f64::consts::PI.powi(2) + e.ln().powi(2)).sqrt()
                } else {
                    2.0 * (kn * m_eff).sqrt()
                };
                let w2 = kn / m_eff - (eta / m_eff).powi(2) / 4.0;
                if w2 > 0.0 {
                    t_min = t_min.min(std::f64::consts::PI / w2.sqrt());
                }
            }
        }
        if t_min.is_finite() {
            let v = t_min / dt_factor;
            notes.push(format!(
                "dt = MFiX's DTSOLID {v:e} s: the shortest collision time of two D_P0 particles over the phase pairs ({t_min:e} s) / dtsolid_factor {dt_factor}"
            ));
            dt = Some(v);
        }
    }
    // [[init]].
    let mut inits = Vec::new();
    for icp in &ic_phases {
        let (ic, m) = (icp.ic, icp.m);
        let lattice = match cx.text_rm("ic_des_lattice", ic, m)?.as_deref() {
            None | Some("HEXA") => LatticeKw::Hex,
            Some("CUBIC") => LatticeKw::Cubic,
            Some(o) => {
                return Err(cx.invalid(
                    "ic_des_lattice",
                    &[ic],
                    format!("'{o}' is not a lattice (HEXA, CUBIC; MFiX Error 1015)"),
                ));
            }
        };
        let f3 = |stem: &str, d: f64| -> Result<[f64; 3], DeckError> {
            let mut v = [d; 3];
            for (a, ax) in AXES.iter().enumerate() {
                if let Some(x) = cx.real_rm(&format!("{stem}_{ax}"), ic, m)? {
                    v[a] = x;
                }
            }
            Ok(v)
        };
        let (b_lo, b_hi) = icp.box_;
        let whole =
            (0..3).all(|a| (b_lo[a] - lo[a]).abs() <= tol && (b_hi[a] - hi[a]).abs() <= tol);
        let mut velocity = [0.0; 3];
        for (a, k) in ["ic_u_s", "ic_v_s", "ic_w_s"].iter().enumerate() {
            velocity[a] = cx.real(k, &[ic, m])?.unwrap_or(0.0);
        }
        let theta = cx.real("ic_theta_m", &[ic, m])?;
        if let Some(t) = theta
            && t < 0.0
        {
            return Err(cx.invalid(
                "ic_theta_m",
                &[ic, m],
                format!("must be ≥ 0 m²/s² (got {t})"),
            ));
        }
        inits.push(Init {
            phase: m,
            lattice,
            spacing: cx.real_rm("ic_des_spacing", ic, m)?.unwrap_or(0.05),
            space_factor: f3("ic_des_space_factor", 1.0)?,
            randomness: cx.real_rm("ic_des_rand", ic, m)?.unwrap_or(0.0),
            rand_factor: f3("ic_des_rand_factor", 1.0)?,
            fill: FillKw::BottomUp,
            solids_fraction: icp.quantity.0,
            count: icp.quantity.1,
            mass: icp.quantity.2,
            region_box: if whole {
                None
            } else {
                Some([b_lo[0], b_lo[1], b_lo[2], b_hi[0], b_hi[1], b_hi[2]])
            },
            inside_geometry: wall.is_some(),
            wall_clearance: if wall.is_some() {
                Some(1.05 * max_radius)
            } else {
                None
            },
            region_volume: None,
            velocity,
            granular_temperature: theta.filter(|t| *t > 0.0),
        });
    }
    if !inits.is_empty() && wall.is_some() {
        notes.push(format!(
            "seeding: lattice sites within 1.05·MAX_RADIUS = {:e} m of the walls are dropped (MFiX's STL overlap check, MAX_RADIUS = {max_radius:e} m over D_P0 and the IC/BC PSDs); ic_ep_s is a fraction of the exact IC box ∩ STL volume (MFiX: its cut-cell volume)",
            1.05 * max_radius
        ));
    }
    // [[inlet]].
    let mut inlets = Vec::new();
    for ip in &inlet_phases {
        let (bc, m) = (ip.bc, ip.m);
        let mut velocity = [0.0; 3];
        for (a, k) in ["bc_u_s", "bc_v_s", "bc_w_s"].iter().enumerate() {
            velocity[a] = cx.real(k, &[bc, m])?.unwrap_or(0.0);
        }
        let un = velocity[ip.axis] * ip.sign;
        let vel_key = ["bc_u_s", "bc_v_s", "bc_w_s"][ip.axis];
        if !(un > 0.0) {
            return Err(cx.invalid(
                vel_key,
                &[bc, m],
                format!(
                    "a mass inlet needs a velocity into the domain ({} {} 0 here; got {})",
                    vel_key,
                    if ip.sign > 0.0 { ">" } else { "<" },
                    velocity[ip.axis]
                ),
            ));
        }
        let mut normal = [0.0; 3];
        normal[ip.axis] = ip.sign;
        let (b_lo, b_hi) = ip.box_;
        let mut spec = InletSpec {
            phase: m,
            shape: ShapeKw::Rectangle,
            center: [0, 1, 2].map(|a| 0.5 * (b_lo[a] + b_hi[a])),
            normal,
            radius: None,
            size: None,
            u_axis: None,
            velocity,
            solids_fraction: None,
            volume_rate: None,
            mass_rate: None,
            start: cx.real("bc_mi_start_time", &[bc])?.unwrap_or(0.0),
            end: cx.real("bc_mi_end_time", &[bc])?,
            area: None,
            attempts: 8,
        };
        let mf = cx.real("bc_massflow_s", &[bc, m])?;
        let vf = cx.real("bc_volflow_s", &[bc, m])?;
        match (mf, vf) {
            (Some(q), _) => spec.mass_rate = Some(q),
            (None, Some(q)) => spec.volume_rate = Some(q),
            (None, None) => spec.solids_fraction = cx.real("bc_ep_s", &[bc, m])?,
        }
        let open = wall
            .as_ref()
            .and_then(|w| opening(w, ip.axis, ip.at, b_lo, b_hi, 1e-6 * span));
        match open {
            Some((area, cen, r)) => {
                spec.shape = ShapeKw::Circle;
                spec.center = cen;
                spec.radius = Some(r);
                spec.area = Some(area);
                notes.push(format!(
                    "inlet BC {bc} phase {m}: the STL's opening in the plane {} = {} has area {area:e} m² (MFiX's cut-cell BC_AREA); particles enter on the largest disc about its centroid, radius {r:e} m, so none touches a wall facet",
                    AXES[ip.axis], ip.at
                ));
            }
            None => {
                let (u, w) = match ip.axis {
                    0 => (1, 2),
                    1 => (2, 0),
                    _ => (0, 1),
                };
                let mut u_axis = [0.0; 3];
                u_axis[u] = 1.0;
                spec.size = Some([b_hi[u] - b_lo[u], b_hi[w] - b_lo[w]]);
                spec.u_axis = Some(u_axis);
                if wall.is_some() {
                    notes.push(format!(
                        "inlet BC {bc}: the STL has no opening in its plane; the whole BC rectangle injects"
                    ));
                }
            }
        }
        inlets.push(spec);
    }
    if cg_walls.is_empty() && wall.is_some() {
        notes.push("the STL is a wall although no CG_ wall BC names it (MFiX makes every STL facet a DEM wall)".into());
    }
    // Particle monitors (types 101–110).
    let mut monitors = Vec::new();
    for i in cx.first_indices("monitor_type") {
        let t = cx.need("monitor_type", &[i], "the monitor's type")?;
        let Some(kind) = MonitorKind::from_mfix(t as u32).filter(|_| t.fract() == 0.0) else {
            return Err(cx.refused(
                "monitor_type",
                &[i],
                "only particle monitors (types 101–110) are supported; cell-field monitors (0–14) need MFiX's Eulerian fields",
            ));
        };
        let name = match cx.entry("monitor_name", &[i]) {
            Some(Entry {
                value: Value::Text(s),
                ..
            }) => s.trim().to_owned(),
            Some(_) => {
                return Err(cx.invalid("monitor_name", &[i], "must be a quoted string"));
            }
            None => format!("monitor_{i:03}"),
        };
        let interval = cx.need("monitor_dt", &[i], "the time between samples, s")?;
        let b = region_box(&cx, "monitor", i)?.ok_or_else(|| {
            cx.invalid(
                "monitor_x_w",
                &[i],
                format!("is required: monitor {i} is given by monitor_x_w … monitor_z_t"),
            )
        })?;
        let mut phases = Vec::new();
        for m in 1..=mmax {
            if cx.logical("monitor_part_phase", &[i, m])? == Some(true) {
                phases.push(m);
            }
        }
        let mut variables = Vec::new();
        for (key, var) in [
            ("monitor_radius", "r_p"),
            ("monitor_pmass", "pmass"),
            ("monitor_pcount", "pcount"),
            ("monitor_pvol", "pvol"),
            ("monitor_ro_p", "ro_p"),
            ("monitor_vel_x", "vel_x"),
            ("monitor_vel_y", "vel_y"),
            ("monitor_vel_z", "vel_z"),
            ("monitor_pos_x", "pos_x"),
            ("monitor_pos_y", "pos_y"),
            ("monitor_pos_z", "pos_z"),
            ("monitor_rot_x", "rot_x"),
            ("monitor_rot_y", "rot_y"),
            ("monitor_rot_z", "rot_z"),
        ] {
            if cx.logical(key, &[i])? == Some(true) {
                variables.push(var.to_owned());
            }
        }
        if variables.is_empty() {
            return Err(cx.invalid(
                "monitor_type",
                &[i],
                "the monitor selects no variable (monitor_pmass, monitor_pcount, monitor_vel_x, …)",
            ));
        }
        if phases.is_empty() {
            notes.push(format!(
                "monitor {i} ('{name}'): no monitor_part_phase({i},m) set, so every phase counts"
            ));
        }
        monitors.push(MonitorSpec {
            name,
            kind,
            region_box: [b.0[0], b.0[1], b.0[2], b.1[0], b.1[1], b.1[2]],
            interval,
            phases,
            variables,
        });
    }
    if !monitors.is_empty() {
        notes.push("monitors: region monitors use the given coordinates (MFiX snaps them to the fluid grid's cell faces); written as <monitor_name>.csv by dem-run --monitors DIR".to_owned());
    }
    // Output.
    let mut frame = None;
    if cx.logical("write_vtk_files", &[])? != Some(false) {
        for k in cx.first_indices("vtk_dt") {
            let dt = cx.need("vtk_dt", &[k], "")?;
            if !(dt > 0.0) {
                return Err(cx.invalid("vtk_dt", &[k], format!("must be > 0 s (got {dt})")));
            }
            frame = Some(frame.map_or(dt, |f: f64| f.min(dt)));
        }
    }
    let frame_interval = frame.unwrap_or_else(|| {
        notes.push(format!(
            "output: no vtk_dt, so frames every tstop/10 = {} s",
            tstop / 10.0
        ));
        tstop / 10.0
    });
    if cx.real("particles", &[])? == Some(0.0) && !inits.is_empty() {
        return Err(cx.invalid(
            "particles",
            &[],
            "is 0 (start empty) but an IC seeds particles",
        ));
    }
    let title = cx
        .entry("description", &[])
        .map(|e| e.value.to_string().trim_matches('\'').to_owned())
        .or_else(|| cx.text("run_name", &[]).ok().flatten());
    let scene = SceneFile {
        title,
        gravity,
        domain: Domain {
            lo,
            hi,
            periodic: periodic.iter().map(|&(_, axis)| axis).collect(),
        },
        geometry: Geometry {
            stl,
            hopper: None,
            one_sided: true,
            contain: true,
            planes,
        },
        phases,
        contact,
        inits,
        inlets,
        outlets,
        monitors,
        output: Output {
            frame_interval,
            hist_bins: 20,
            checkpoint_interval: None,
        },
        run: polydem_scene::schema::Run {
            end_time: tstop,
            dt,
            dt_factor: if dt.is_some() { None } else { Some(dt_factor) },
            force_dt: false,
            integrator,
            threads: 1,
            seed: 0,
            skin: None,
        },
    };
    Ok(Translation {
        scene,
        initial,
        base: dir.to_owned(),
        name: deck.file.clone(),
        notes,
        irrelevant,
    })
}
