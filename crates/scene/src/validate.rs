//! Validation of a parsed scene, section by section in the file's order, each error naming
//! the scene's key. The contact law is resolved here, once, into the solver's typed
//! [`ContactSpec`] (the solver reads no keyword); the contact parameters are checked by the
//! rules of their one list ([`polydem_solver::contact_parameters!`]), the same rules the
//! solver holds a configuration built by hand to. What the solver checks of an inlet (its
//! velocity into the domain, its rate) is left to it: `inlets.rs` names the scene's key.

use std::path::PathBuf;

use polydem_psd::{Psd, PsdSpec};
use polydem_seed::{LatticeParams, Quantity};
use polydem_solver::contact::registry::{ContactSpec, NormalKind, TangentialKind};
use polydem_solver::contact::{CohesionModel, RollingModel};
use polydem_solver::{InletShape, Interaction};

use crate::inlets::inlet_shape;
use crate::motion::{SceneWall, WallKinematics, wall_kinematics};
use crate::scene::{Scene, largest_diameter};
use crate::schema::{
    CohesionKw, Contact, DampingKw, NormalKw, OutletShapeKw, Output, Params, RollingKw, Run,
    SceneFile, ShapeKw, TangentialKw,
};
use crate::seeding::lattice_kind;
use crate::{SceneError, invalid};

impl Scene {
    /// Validate a parsed scene.
    ///
    /// # Errors
    /// [`SceneError::Invalid`] naming the key, [`SceneError::Psd`].
    pub fn validate(file: SceneFile, base: PathBuf, name: String) -> Result<Scene, SceneError> {
        let f = &file;
        space(f)?;
        let wall_motion = wall_motion(f, &base)?;
        let psds = phases(f, &base)?;
        let rigid = crate::motion::rigid_groups(f, &base)?;
        let law = contact(f)?;
        inits(f)?;
        inlets(f)?;
        outlets(f)?;
        let mut names = crate::motion::moving_wall_names(f, &wall_motion);
        names.extend(crate::motion::rigid_group_names(f, &rigid));
        monitors(f, &names)?;
        output(&f.output)?;
        run(&f.run)?;
        check_periodic(f, &psds)?;
        Ok(Scene {
            file,
            name,
            base,
            psds,
            law,
            wall_motion,
            rigid,
        })
    }
}

fn finite3(v: &[f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn nonzero3(v: &[f64; 3]) -> bool {
    finite3(v) && v.iter().any(|x| *x != 0.0)
}

fn check_range(key: &str, v: Option<f64>, lo: f64, hi: f64) -> Result<(), SceneError> {
    match v {
        Some(x) if !(x >= lo && x <= hi) => Err(invalid(
            key,
            if hi.is_finite() {
                format!("must be in [{lo}, {hi}] (got {x})")
            } else {
                format!("must be ≥ {lo} (got {x})")
            },
        )),
        _ => Ok(()),
    }
}

/// Phase `m` of a pair, an init or an inlet is one of the scene's `n_ph`.
fn phase_ok(key: String, m: u32, n_ph: u32) -> Result<(), SceneError> {
    if m == 0 || m > n_ph {
        Err(invalid(
            key,
            format!("phase {m} is not defined (phases 1..={n_ph})"),
        ))
    } else {
        Ok(())
    }
}

/// Gravity, the domain box, the geometry's walls.
fn space(f: &SceneFile) -> Result<(), SceneError> {
    if !finite3(&f.gravity) {
        return Err(invalid("gravity", "must be three finite numbers (m/s²)"));
    }
    let (lo, hi) = (f.domain.lo, f.domain.hi);
    if !(finite3(&lo) && finite3(&hi) && (0..3).all(|k| lo[k] < hi[k])) {
        return Err(invalid(
            "domain",
            format!("needs finite lo < hi on every axis (got lo {lo:?}, hi {hi:?})"),
        ));
    }
    let g = &f.geometry;
    if g.stl.is_some() && g.hopper.is_some() {
        return Err(invalid("geometry", "give `stl` or `hopper`, not both"));
    }
    for (k, p) in g.planes.iter().enumerate() {
        if !finite3(&p.point) || !nonzero3(&p.normal) {
            return Err(invalid(
                format!("geometry.plane[{}]", k + 1),
                "needs a finite point and a non-zero normal",
            ));
        }
    }
    Ok(())
}

/// The walls that move or have a moving surface: each plane, then the mesh.
fn wall_motion(
    f: &SceneFile,
    base: &std::path::Path,
) -> Result<Vec<(SceneWall, WallKinematics)>, SceneError> {
    let mut out = Vec::new();
    for (k, p) in f.geometry.planes.iter().enumerate() {
        let key = format!("geometry.plane[{}]", k + 1);
        if let Some(w) =
            wall_kinematics(&key, &p.motion, p.surface.as_ref(), p.torque_center, base)?
        {
            out.push((SceneWall::Plane(k), w));
        }
    }
    let g = &f.geometry;
    if let Some(w) = wall_kinematics(
        "geometry",
        &g.motion,
        g.surface.as_ref(),
        g.torque_center,
        base,
    )? {
        if g.stl.is_none() && g.hopper.is_none() {
            return Err(invalid(
                "geometry.motion",
                "moves the mesh, but the scene has none (`stl` or `hopper`)",
            ));
        }
        out.push((SceneWall::Main, w));
    }
    let mut names: Vec<&str> = Vec::new();
    for (j, m) in g.meshes.iter().enumerate() {
        let key = format!("geometry.mesh[{}]", j + 1);
        if m.name.is_empty() || names.contains(&m.name.as_str()) {
            return Err(invalid(
                format!("{key}.name"),
                format!("must be non-empty and unique (got `{}`)", m.name),
            ));
        }
        names.push(&m.name);
        if let Some(w) =
            wall_kinematics(&key, &m.motion, m.surface.as_ref(), m.torque_center, base)?
        {
            out.push((SceneWall::Extra(j), w));
        }
    }
    Ok(out)
}

/// Each phase: its number, density, PSD (built; a custom file relative to the scene's
/// folder) and reference diameter.
fn phases(f: &SceneFile, base: &std::path::Path) -> Result<Vec<Psd>, SceneError> {
    if f.phases.is_empty() {
        return Err(invalid("phase", "at least one [[phase]] is needed"));
    }
    let mut psds = Vec::new();
    for (k, ph) in f.phases.iter().enumerate() {
        let key = format!("phase[{}]", k + 1);
        if ph.id as usize != k + 1 {
            return Err(invalid(
                format!("{key}.id"),
                format!(
                    "phases are numbered 1, 2, … in order: expected {} (got {})",
                    k + 1,
                    ph.id
                ),
            ));
        }
        if !(ph.density.is_finite() && ph.density > 0.0) {
            return Err(invalid(
                format!("{key}.density"),
                format!("must be > 0 kg/m³ (got {})", ph.density),
            ));
        }
        let spec = PsdSpec::parse(&ph.psd).map_err(|source| SceneError::Psd {
            key: format!("{key}.psd"),
            err: Box::new(source),
        })?;
        // A custom file is relative to the scene file.
        let spec = match spec.kind {
            polydem_psd::SpecKind::Custom { file } if file.is_relative() => PsdSpec {
                kind: polydem_psd::SpecKind::Custom {
                    file: base.join(file),
                },
                basis: spec.basis,
            },
            _ => spec,
        };
        psds.push(spec.build().map_err(|source| SceneError::Psd {
            key: format!("{key}.psd"),
            err: Box::new(source),
        })?);
        if let Some(d) = ph.reference_diameter
            && !(d.is_finite() && d > 0.0)
        {
            return Err(invalid(
                format!("{key}.reference_diameter"),
                format!("must be > 0 m (got {d})"),
            ));
        }
        if f.contact.damping == DampingKw::Mfix && ph.reference_diameter.is_none() {
            return Err(invalid(
                format!("{key}.reference_diameter"),
                "is required with contact.damping = \"mfix\" (MFiX's D_P0)",
            ));
        }
    }
    Ok(psds)
}

/// The parameters a table gives, each by its rule, and only where the normal model uses it.
fn check_params(key: &str, p: &Params, law: &ContactSpec) -> Result<(), SceneError> {
    for (name, v, rule) in p.given() {
        if let Some(problem) = rule.problem(v) {
            return Err(invalid(format!("{key}.{name}"), problem));
        }
        if let Some(why) = rule.unused_by(law) {
            return Err(invalid(format!("{key}.{name}"), why));
        }
    }
    Ok(())
}

/// The contact law as the solver's type (the damping a normal model takes; the tangential
/// part, when not given, by whether any friction is > 0), then each table's parameters and
/// the phases the overrides name.
fn contact(f: &SceneFile) -> Result<ContactSpec, SceneError> {
    let n_ph = f.phases.len() as u32;
    let c = &f.contact;
    let hooke = c.normal == NormalKw::Hooke;
    let normal = match (c.normal, c.damping) {
        (NormalKw::Hooke, DampingKw::Restitution) => NormalKind::Hooke,
        (NormalKw::Hooke, DampingKw::Mfix) => NormalKind::HookeMfix,
        (NormalKw::Hertz, DampingKw::Tsuji | DampingKw::Restitution) => NormalKind::Hertz,
        (NormalKw::Hooke, DampingKw::Tsuji) => {
            return Err(invalid(
                "contact.damping",
                "\"tsuji\" needs normal = \"hertz\"; hooke takes \"restitution\" or \"mfix\"",
            ));
        }
        (NormalKw::Hertz, DampingKw::Mfix) => {
            return Err(invalid(
                "contact.damping",
                "\"mfix\" needs normal = \"hooke\"; hertz takes \"tsuji\" or \"restitution\"",
            ));
        }
    };
    let law = ContactSpec {
        normal,
        tangential: tangential(c),
        rolling: match c.rolling {
            RollingKw::None => RollingModel::None,
            RollingKw::Constant => RollingModel::ConstantTorque,
            RollingKw::Epsd => RollingModel::Epsd,
        },
        cohesion: match c.cohesion {
            CohesionKw::None => CohesionModel::None,
            CohesionKw::Vdw => CohesionModel::Vdw,
            CohesionKw::Sjkr => CohesionModel::Sjkr,
            CohesionKw::Sjkr2 => CohesionModel::Sjkr2,
            CohesionKw::Dmt => CohesionModel::Dmt,
            CohesionKw::Jkr => CohesionModel::Jkr,
        },
    };
    if law.cohesion.needs_hertz() && normal != NormalKind::Hertz {
        return Err(invalid(
            "contact.cohesion",
            "\"dmt\" and \"jkr\" need normal = \"hertz\" (their E*), as LAMMPS' adhesive models",
        ));
    }
    check_params("contact.particles", &c.particles, &law)?;
    if hooke && c.particles.kn.is_none() {
        return Err(invalid(
            "contact.particles.kn",
            "is required with normal = \"hooke\" (N/m)",
        ));
    }
    if let Some(w) = &c.wall {
        check_params("contact.wall", w, &law)?;
    }
    for (k, p) in c.pairs.iter().enumerate() {
        let key = format!("contact.pair[{}]", k + 1);
        phase_ok(format!("{key}.phases"), p.phases[0], n_ph)?;
        phase_ok(format!("{key}.phases"), p.phases[1], n_ph)?;
        check_params(&key, &p.params(), &law)?;
    }
    for (k, p) in c.phase_walls.iter().enumerate() {
        let key = format!("contact.phase_wall[{}]", k + 1);
        phase_ok(format!("{key}.phase"), p.phase, n_ph)?;
        check_params(&key, &p.params(), &law)?;
    }
    Ok(law)
}

/// The tangential part: as given, else `linear_history` for `hooke` and `mindlin` for
/// `hertz` where some friction coefficient is > 0, else none.
fn tangential(c: &Contact) -> TangentialKind {
    let pd = c.particles.over(Interaction::default());
    let wd = c.wall.as_ref().map_or(pd, |w| w.over(pd));
    let any_mu = std::iter::once(pd.friction)
        .chain(std::iter::once(wd.friction))
        .chain(c.pairs.iter().filter_map(|p| p.friction))
        .chain(c.phase_walls.iter().filter_map(|p| p.friction))
        .any(|m| m > 0.0);
    let kw = c.tangential.unwrap_or(match (any_mu, c.normal) {
        (false, _) => TangentialKw::None,
        (true, NormalKw::Hooke) => TangentialKw::LinearHistory,
        (true, NormalKw::Hertz) => TangentialKw::Mindlin,
    });
    match kw {
        TangentialKw::None => TangentialKind::None,
        TangentialKw::LinearHistory => TangentialKind::LinearHistory,
        TangentialKw::Mindlin => TangentialKind::Mindlin,
    }
}

/// Each `[[init]]`: its phase, quantity, lattice, box, velocity and granular temperature.
fn inits(f: &SceneFile) -> Result<(), SceneError> {
    let n_ph = f.phases.len() as u32;
    for (k, i) in f.inits.iter().enumerate() {
        let key = format!("init[{}]", k + 1);
        phase_ok(format!("{key}.phase"), i.phase, n_ph)?;
        Quantity::from_options(
            i.solids_fraction,
            i.count,
            i.mass,
            Some(f.phases[i.phase as usize - 1].density),
        )
        .map_err(|source| SceneError::Seed {
            key: key.clone(),
            err: Box::new(source),
        })?;
        LatticeParams::new(
            lattice_kind(i.lattice),
            i.spacing,
            i.space_factor,
            i.randomness,
            i.rand_factor,
        )
        .map_err(|source| SceneError::Seed {
            key: key.clone(),
            err: Box::new(source),
        })?;
        if let Some(b) = i.region_box
            && !(b.iter().all(|x| x.is_finite()) && (0..3).all(|a| b[a] < b[a + 3]))
        {
            return Err(invalid(
                format!("{key}.box"),
                "needs [xlo, ylo, zlo, xhi, yhi, zhi] with lo < hi",
            ));
        }
        if !finite3(&i.velocity) {
            return Err(invalid(format!("{key}.velocity"), "must be finite"));
        }
        check_range(
            &format!("{key}.granular_temperature"),
            i.granular_temperature,
            0.0,
            f64::INFINITY,
        )?;
    }
    Ok(())
}

/// Each `[[inlet]]`: its phase, patch (inside the domain), velocity and one rate.
fn inlets(f: &SceneFile) -> Result<(), SceneError> {
    let n_ph = f.phases.len() as u32;
    let (lo, hi) = (f.domain.lo, f.domain.hi);
    for (k, s) in f.inlets.iter().enumerate() {
        let key = format!("inlet[{}]", k + 1);
        phase_ok(format!("{key}.phase"), s.phase, n_ph)?;
        if f.phases[s.phase as usize - 1].rigid_motion.is_some() {
            return Err(invalid(
                format!("{key}.phase"),
                format!(
                    "phase {} is a rigid group (`rigid_motion`): its particles are the initial ones, none can be injected",
                    s.phase
                ),
            ));
        }
        if !finite3(&s.center) {
            return Err(invalid(format!("{key}.center"), "must be finite (m)"));
        }
        if !nonzero3(&s.normal) {
            return Err(invalid(
                format!("{key}.normal"),
                "must be a finite non-zero vector into the domain",
            ));
        }
        match s.shape {
            ShapeKw::Circle => {
                if s.radius.is_none() {
                    return Err(invalid(
                        format!("{key}.radius"),
                        "is required with shape = \"circle\"",
                    ));
                }
                if s.size.is_some() || s.u_axis.is_some() {
                    return Err(invalid(
                        format!("{key}.size"),
                        "size and u_axis apply to shape = \"rectangle\" only",
                    ));
                }
            }
            ShapeKw::Rectangle => {
                if s.size.is_none() || s.u_axis.is_none() {
                    return Err(invalid(
                        format!("{key}.size"),
                        "shape = \"rectangle\" needs size = [a, b] and u_axis",
                    ));
                }
                if s.radius.is_some() {
                    return Err(invalid(
                        format!("{key}.radius"),
                        "applies to shape = \"circle\" only",
                    ));
                }
            }
        }
        let given = [s.solids_fraction, s.volume_rate, s.mass_rate]
            .iter()
            .filter(|x| x.is_some())
            .count();
        if given != 1 {
            return Err(invalid(
                format!("{key}.solids_fraction"),
                format!(
                    "give exactly one of solids_fraction, volume_rate, mass_rate (got {given})"
                ),
            ));
        }
        let shape = inlet_shape(s);
        if let InletShape::Circle { radius, .. } = shape
            && !(radius.is_finite() && radius > 0.0)
        {
            return Err(invalid(
                format!("{key}.radius"),
                format!("must be > 0 m (got {radius})"),
            ));
        }
        if let InletShape::Rectangle { size, .. } = shape
            && !(size.iter().all(|x| x.is_finite() && *x > 0.0))
        {
            return Err(invalid(format!("{key}.size"), "both sides must be > 0 m"));
        }
        let (plo, phi) = patch_bounds(&shape);
        let tol = 1e-9 * (0..3).map(|a| hi[a] - lo[a]).fold(0.0, f64::max);
        if !(0..3).all(|a| plo[a] >= lo[a] - tol && phi[a] <= hi[a] + tol) {
            return Err(invalid(
                format!("{key}.center"),
                format!(
                    "the inlet patch spans [{plo:?}, {phi:?}] m, outside the domain [{lo:?}, {hi:?}] m"
                ),
            ));
        }
    }
    Ok(())
}

/// Each `[[outlet]]`: a unique name and the keys of its shape.
fn outlets(f: &SceneFile) -> Result<(), SceneError> {
    let mut outlet_names = Vec::new();
    for (k, o) in f.outlets.iter().enumerate() {
        let key = format!("outlet[{}]", k + 1);
        let name = o
            .name
            .clone()
            .unwrap_or_else(|| format!("outlet {}", k + 1));
        if outlet_names.contains(&name) {
            return Err(invalid(
                format!("{key}.name"),
                format!("'{name}' is used twice"),
            ));
        }
        outlet_names.push(name);
        match o.shape {
            OutletShapeKw::Plane => {
                if o.region_box.is_some() {
                    return Err(invalid(
                        format!("{key}.box"),
                        "applies to shape = \"box\" only",
                    ));
                }
                if !o.point.as_ref().is_some_and(finite3) {
                    return Err(invalid(
                        format!("{key}.point"),
                        "shape = \"plane\" needs a finite point (m)",
                    ));
                }
                if !o.normal.as_ref().is_some_and(nonzero3) {
                    return Err(invalid(
                        format!("{key}.normal"),
                        "shape = \"plane\" needs a finite non-zero normal into the domain",
                    ));
                }
            }
            OutletShapeKw::Box => {
                if o.point.is_some() || o.normal.is_some() {
                    return Err(invalid(
                        format!("{key}.point"),
                        "point and normal apply to shape = \"plane\" only",
                    ));
                }
                let ok = o.region_box.is_some_and(|b| {
                    b.iter().all(|x| !x.is_nan()) && (0..3).all(|a| b[a] < b[a + 3])
                });
                if !ok {
                    return Err(invalid(
                        format!("{key}.box"),
                        "shape = \"box\" needs [xlo, ylo, zlo, xhi, yhi, zhi] with lo < hi",
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Each `[[monitor]]` (as it will be built) and a unique name.
fn monitors(f: &SceneFile, walls: &[(String, u32)]) -> Result<(), SceneError> {
    let mut monitor_names = Vec::new();
    for (k, m) in f.monitors.iter().enumerate() {
        crate::monitor::Monitor::new(m, k + 1, f.phases.len(), walls)?;
        if monitor_names.contains(&m.name) {
            return Err(invalid(
                format!("monitor[{}].name", k + 1),
                format!(
                    "'{}' is used twice (each monitor writes <name>.csv)",
                    m.name
                ),
            ));
        }
        monitor_names.push(m.name.clone());
    }
    Ok(())
}

/// `[output]`.
fn output(o: &Output) -> Result<(), SceneError> {
    if !(o.frame_interval.is_finite() && o.frame_interval > 0.0) {
        return Err(invalid(
            "output.frame_interval",
            format!("must be > 0 s (got {})", o.frame_interval),
        ));
    }
    if o.hist_bins == 0 || o.hist_bins > 10_000 {
        return Err(invalid(
            "output.hist_bins",
            format!("must be in 1..=10000 (got {})", o.hist_bins),
        ));
    }
    if let Some(ci) = o.checkpoint_interval
        && !(ci.is_finite() && ci > 0.0)
    {
        return Err(invalid(
            "output.checkpoint_interval",
            format!("must be > 0 s (got {ci})"),
        ));
    }
    Ok(())
}

/// `[run]`.
fn run(r: &Run) -> Result<(), SceneError> {
    if !(r.end_time.is_finite() && r.end_time >= 0.0) {
        return Err(invalid(
            "run.end_time",
            format!("must be ≥ 0 s (got {})", r.end_time),
        ));
    }
    if r.dt.is_some() && r.dt_factor.is_some() {
        return Err(invalid("run.dt", "give dt or dt_factor, not both"));
    }
    if let Some(dt) = r.dt
        && !(dt.is_finite() && dt > 0.0)
    {
        return Err(invalid("run.dt", format!("must be > 0 s (got {dt})")));
    }
    if let Some(fa) = r.dt_factor
        && !(fa.is_finite() && fa >= 1.0)
    {
        return Err(invalid(
            "run.dt_factor",
            format!("must be ≥ 1 (got {fa}; MFiX requires ≥ 10)"),
        ));
    }
    if r.threads == 0 {
        return Err(invalid("run.threads", "must be ≥ 1"));
    }
    if let Some(s) = r.skin
        && !(s.is_finite() && s > 0.0)
    {
        return Err(invalid("run.skin", format!("must be > 0 m (got {s})")));
    }
    // Above 1 a small particle may sit wholly inside a large one, as MFiX lets soft decks
    // run: allowed, knowingly.
    if let Some(m) = r.max_overlap
        && !(m.is_finite() && m > 0.0)
    {
        return Err(invalid(
            "run.max_overlap",
            format!("must be > 0 (a fraction of the smaller diameter; got {m})"),
        ));
    }
    if let Some(e) = r.energy_tolerance
        && !(e.is_finite() && e > 0.0)
    {
        return Err(invalid(
            "run.energy_tolerance",
            format!("must be > 0 (a fraction of the energy scale; got {e})"),
        ));
    }
    if r.guard_interval == Some(0) {
        return Err(invalid("run.guard_interval", "must be ≥ 1 step"));
    }
    Ok(())
}

/// The axis-aligned bounds of an inlet patch.
fn patch_bounds(shape: &InletShape) -> ([f64; 3], [f64; 3]) {
    let (c, ext) = match *shape {
        InletShape::Circle {
            center,
            normal,
            radius,
        } => {
            let n = normal.normalize();
            // A disc of radius R with unit normal n extends R·√(1 − n_k²) along axis k.
            (
                center,
                [0, 1, 2].map(|k| radius * (1.0 - n[k] * n[k]).max(0.0).sqrt()),
            )
        }
        InletShape::Rectangle {
            center,
            normal,
            u_axis,
            size,
        } => {
            let n = normal.normalize();
            let u = (u_axis - n * n.dot(&u_axis)).normalize();
            let w = n.cross(&u);
            (
                center,
                [0, 1, 2].map(|k| 0.5 * (size[0] * u[k].abs() + size[1] * w[k].abs())),
            )
        }
    };
    (
        [0, 1, 2].map(|k| c[k] - ext[k]),
        [0, 1, 2].map(|k| c[k] + ext[k]),
    )
}

/// A periodic axis must be longer than two ghost widths, the ghost width being the largest
/// diameter the scene can hold plus the skin (`run.skin`, default 0.2 × the smallest
/// diameter); planes beside a periodic axis must be parallel to it, and a mesh cannot be
/// periodic.
fn check_periodic(f: &SceneFile, psds: &[Psd]) -> Result<(), SceneError> {
    let axes = &f.domain.periodic;
    if axes.is_empty() {
        return Ok(());
    }
    for (k, a) in axes.iter().enumerate() {
        if axes[..k].contains(a) {
            return Err(invalid(
                "domain.periodic",
                format!("names the {a:?} axis twice").to_lowercase(),
            ));
        }
    }
    let d_max = largest_diameter(psds);
    let d_min = psds.iter().map(Psd::min).fold(f64::INFINITY, f64::min);
    let skin = f.run.skin.unwrap_or(0.2 * d_min);
    let w = d_max + skin;
    let name = |a: usize| ["x", "y", "z"][a];
    for a in axes.iter().map(|a| a.index()) {
        let l = f.domain.hi[a] - f.domain.lo[a];
        if !(l > 2.0 * w) {
            return Err(invalid(
                "domain.periodic",
                format!(
                    "the periodic {} axis is {l} m long, not longer than two ghost widths 2 × {w} m \
                     (largest diameter {d_max} m + skin {skin} m)",
                    name(a)
                ),
            ));
        }
        for (k, p) in f.geometry.planes.iter().enumerate() {
            if p.normal[a] != 0.0 {
                return Err(invalid(
                    format!("geometry.plane[{}]", k + 1),
                    format!(
                        "cuts the periodic {} faces (normal {:?}): a plane beside a periodic axis \
                         must be parallel to it",
                        name(a),
                        p.normal
                    ),
                ));
            }
        }
    }
    if f.geometry.stl.is_some() || f.geometry.hopper.is_some() {
        return Err(invalid(
            "domain.periodic",
            "a periodic domain takes plane walls only (a mesh beside a periodic face is not \
             supported yet)",
        ));
    }
    Ok(())
}
