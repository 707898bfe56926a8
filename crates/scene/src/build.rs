//! Validation of a scene and building a run from it.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use polydem_core::rng::{self, StreamRng};
use polydem_core::{MeshData, ParticleTable, Vec3};
use polydem_geometry::{HopperParams, WallMesh, hopper, read_stl};
use polydem_psd::{Psd, PsdSpec, Sampler};
use polydem_seed::{
    DEFAULT_GRAVITY, Diameters, Fill, LatticeKind, LatticeParams, PhaseSpec, Quantity, Region,
    SeedReport, Seeder,
};
use polydem_solver::{
    ContactConfig, Inlet, InletConfig, InletRandom, InletRate, InletShape, IntegratorKind,
    Interaction, MeshWallConfig, OutletConfig, OutletShape, PeriodicBox, PhaseMaterial, PlaneWall,
    Solver, SolverConfig, SolverError, TimeStepRule,
};
use rand_core::Rng as _;

use crate::run::Run;
use crate::schema::{
    DampingKw, FillKw, IntegratorKw, LatticeKw, NormalKw, OutletShapeKw, Params, RollingKw,
    SceneFile, ShapeKw, TangentialKw,
};
use crate::{SceneError, invalid};

/// A validated scene.
#[derive(Debug, Clone)]
pub struct Scene {
    file: SceneFile,
    name: String,
    base: PathBuf,
    psds: Vec<Psd>,
}

/// The random source of one inlet: its PSD on one named stream, placements on another.
#[derive(Debug, Clone)]
pub struct InletRng {
    sampler: Sampler,
    pub(crate) psd: StreamRng,
    pub(crate) place: StreamRng,
}

impl InletRng {
    /// Inlet `k` (0-based) of a run seeded with `seed`, drawing diameters from `psd`.
    pub fn new(psd: &Psd, seed: u64, k: usize) -> Self {
        InletRng {
            sampler: psd.sampler(),
            psd: rng::stream(seed, &format!("inlet/{k}/psd")),
            place: rng::stream(seed, &format!("inlet/{k}/place")),
        }
    }
}

impl InletRandom for InletRng {
    fn diameter(&mut self) -> f64 {
        self.sampler.sample(&mut self.psd)
    }
    fn uniform(&mut self) -> f64 {
        (self.place.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

fn finite3(v: &[f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn nonzero3(v: &[f64; 3]) -> bool {
    finite3(v) && v.iter().any(|x| *x != 0.0)
}

fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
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

fn check_params(key: &str, p: &Params, hooke: bool) -> Result<(), SceneError> {
    if let Some(k) = p.kn
        && !(k.is_finite() && k > 0.0)
    {
        return Err(invalid(
            format!("{key}.kn"),
            format!("must be > 0 N/m (got {k})"),
        ));
    }
    if !hooke && p.kn.is_some() {
        return Err(invalid(
            format!("{key}.kn"),
            "applies to normal = \"hooke\" only (hertz takes its stiffness from young_modulus and poisson_ratio)",
        ));
    }
    check_range(&format!("{key}.kt_fac"), p.kt_fac, 0.0, 1.0)?;
    check_range(&format!("{key}.restitution"), p.restitution, 0.0, 1.0)?;
    check_range(&format!("{key}.etat_fac"), p.etat_fac, 0.0, 1.0)?;
    check_range(&format!("{key}.friction"), p.friction, 0.0, f64::INFINITY)?;
    check_range(
        &format!("{key}.rolling_friction"),
        p.rolling_friction,
        0.0,
        f64::INFINITY,
    )?;
    Ok(())
}

fn apply(base: Interaction, p: &Params) -> Interaction {
    Interaction {
        kn: p.kn.unwrap_or(base.kn),
        kt_fac: p.kt_fac.unwrap_or(base.kt_fac),
        restitution: p.restitution.unwrap_or(base.restitution),
        etat_fac: p.etat_fac.unwrap_or(base.etat_fac),
        friction: p.friction.unwrap_or(base.friction),
        rolling_friction: p.rolling_friction.unwrap_or(base.rolling_friction),
    }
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

/// The largest diameter any phase can hold, m.
fn largest_diameter(psds: &[Psd]) -> f64 {
    psds.iter().map(Psd::max).fold(0.0, f64::max)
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

impl Scene {
    /// Read and validate a scene file; relative paths in it are relative to its folder.
    ///
    /// # Errors
    /// [`SceneError::Read`], [`SceneError::Parse`], [`SceneError::Invalid`],
    /// [`SceneError::Psd`].
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Read {
            path: path.to_owned(),
            err: source,
        })?;
        let base = path
            .parent()
            .map_or_else(|| PathBuf::from("."), Path::to_owned);
        Self::parse_named(&text, &base, &path.display().to_string())
    }

    /// Parse and validate scene text; relative paths are relative to `base`.
    ///
    /// # Errors
    /// As [`Scene::load`].
    pub fn parse(text: &str, base: &Path) -> Result<Scene, SceneError> {
        Self::parse_named(text, base, "<scene>")
    }

    fn parse_named(text: &str, base: &Path, name: &str) -> Result<Scene, SceneError> {
        let file: SceneFile = toml::from_str(text).map_err(|e| SceneError::Parse {
            path: name.to_owned(),
            msg: e.to_string(),
        })?;
        Self::validate(file, base.to_owned(), name.to_owned())
    }

    /// Validate a parsed scene.
    ///
    /// # Errors
    /// [`SceneError::Invalid`] naming the key, [`SceneError::Psd`].
    pub fn validate(file: SceneFile, base: PathBuf, name: String) -> Result<Scene, SceneError> {
        let f = &file;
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
        let n_ph = f.phases.len() as u32;
        let phase_ok = |key: String, m: u32| -> Result<(), SceneError> {
            if m == 0 || m > n_ph {
                Err(invalid(
                    key,
                    format!("phase {m} is not defined (phases 1..={n_ph})"),
                ))
            } else {
                Ok(())
            }
        };
        let c = &f.contact;
        let hooke = c.normal == NormalKw::Hooke;
        match (c.normal, c.damping) {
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
            _ => {}
        }
        check_params("contact.particles", &c.particles, hooke)?;
        if hooke && c.particles.kn.is_none() {
            return Err(invalid(
                "contact.particles.kn",
                "is required with normal = \"hooke\" (N/m)",
            ));
        }
        if let Some(w) = &c.wall {
            check_params("contact.wall", w, hooke)?;
        }
        for (k, p) in c.pairs.iter().enumerate() {
            let key = format!("contact.pair[{}]", k + 1);
            phase_ok(format!("{key}.phases"), p.phases[0])?;
            phase_ok(format!("{key}.phases"), p.phases[1])?;
            check_params(&key, &pair_params(p), hooke)?;
        }
        for (k, p) in c.phase_walls.iter().enumerate() {
            let key = format!("contact.phase_wall[{}]", k + 1);
            phase_ok(format!("{key}.phase"), p.phase)?;
            check_params(&key, &wall_params(p), hooke)?;
        }
        for (k, i) in f.inits.iter().enumerate() {
            let key = format!("init[{}]", k + 1);
            phase_ok(format!("{key}.phase"), i.phase)?;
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
        for (k, s) in f.inlets.iter().enumerate() {
            let key = format!("inlet[{}]", k + 1);
            phase_ok(format!("{key}.phase"), s.phase)?;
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
        let mut monitor_names = Vec::new();
        for (k, m) in f.monitors.iter().enumerate() {
            crate::monitor::Monitor::new(m, k + 1, f.phases.len())?;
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
        let o = &f.output;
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
        let r = &f.run;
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
        check_periodic(f, &psds)?;
        Ok(Scene {
            file,
            name,
            base,
            psds,
        })
    }

    /// The scene as parsed (defaults filled in).
    pub fn file(&self) -> &SceneFile {
        &self.file
    }

    /// The scene's name (its path).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The number-basis PSD of phase `m` (1-based).
    ///
    /// # Panics
    /// If `m` is not a phase of the scene.
    pub fn psd(&self, m: u32) -> &Psd {
        &self.psds[m as usize - 1]
    }

    /// The number of phases.
    pub fn phases(&self) -> usize {
        self.psds.len()
    }

    /// Override the end time, thread count and seed (command-line flags), re-validated.
    ///
    /// # Errors
    /// [`SceneError::Invalid`] for an out-of-range value.
    pub fn set_run(
        &mut self,
        end_time: Option<f64>,
        threads: Option<usize>,
        seed: Option<u64>,
    ) -> Result<(), SceneError> {
        let mut f = self.file.clone();
        if let Some(t) = end_time {
            f.run.end_time = t;
        }
        if let Some(n) = threads {
            f.run.threads = n;
        }
        if let Some(s) = seed {
            f.run.seed = s;
        }
        *self = Scene::validate(f, self.base.clone(), self.name.clone())?;
        Ok(())
    }

    /// The scene with every default filled in, as TOML (the recording's text document).
    pub fn effective_toml(&self) -> String {
        toml::to_string(&self.file)
            .unwrap_or_else(|e| format!("# cannot serialise the scene: {e}\n"))
    }

    /// The STL path, resolved against the scene's folder.
    pub fn stl_path(&self) -> Option<PathBuf> {
        self.file.geometry.stl.as_ref().map(|s| self.base.join(s))
    }

    /// The wall mesh of the geometry, if any.
    ///
    /// # Errors
    /// [`SceneError::Geometry`] when the STL cannot be read.
    pub fn mesh(&self) -> Result<Option<MeshData>, SceneError> {
        let g = &self.file.geometry;
        if let Some(p) = self.stl_path() {
            return read_stl(&p)
                .map(Some)
                .map_err(|source| SceneError::Geometry {
                    key: "geometry.stl".into(),
                    err: Box::new(source),
                });
        }
        Ok(g.hopper.map(|_| hopper(&HopperParams::mfix_tutorial())))
    }

    /// Seed the scene's `[[init]]` regions (the run's initial particles without `--init`),
    /// with the seeding reports.
    ///
    /// # Errors
    /// [`SceneError::Seed`], [`SceneError::Invalid`] for a region inside a missing mesh.
    pub fn seed_initial(
        &self,
        wall: Option<&WallMesh>,
    ) -> Result<(ParticleTable, Vec<SeedReport>), SceneError> {
        let f = &self.file;
        let mut seeder = Seeder::new();
        let mut reports = Vec::new();
        for (k, i) in f.inits.iter().enumerate() {
            let key = format!("init[{}]", k + 1);
            let seed_err = |source| SceneError::Seed {
                key: key.clone(),
                err: Box::new(source),
            };
            let density = f.phases[i.phase as usize - 1].density;
            let lattice = LatticeParams::new(
                lattice_kind(i.lattice),
                i.spacing,
                i.space_factor,
                i.randomness,
                i.rand_factor,
            )
            .map_err(seed_err)?;
            let quantity =
                Quantity::from_options(i.solids_fraction, i.count, i.mass, Some(density))
                    .map_err(seed_err)?;
            let mut spec = PhaseSpec::new(i.phase, lattice, quantity);
            if f.gravity.iter().any(|g| *g != 0.0) {
                spec.gravity = f.gravity;
            } else {
                spec.gravity = DEFAULT_GRAVITY;
            }
            spec.fill = match i.fill {
                FillKw::BottomUp => Fill::BottomUp,
                FillKw::Spread => Fill::Spread,
            };
            spec.wall_clearance = i.wall_clearance;
            spec.density = Some(density);
            let (lo, hi) = match i.region_box {
                Some(b) => ([b[0], b[1], b[2]], [b[3], b[4], b[5]]),
                None => (f.domain.lo, f.domain.hi),
            };
            let region = match (i.inside_geometry, wall) {
                (true, Some(w)) => Region::in_wall(lo, hi, w).map_err(seed_err)?,
                _ => Region::new_box(lo, hi).map_err(seed_err)?,
            };
            let region = match i.region_volume {
                Some(v) => region.with_volume(v).map_err(seed_err)?,
                None => region,
            };
            let (psd_name, jit_name) = if k == 0 {
                ("psd-sample".to_owned(), "seed-lattice/jitter".to_owned())
            } else {
                (format!("init/{k}/psd"), format!("init/{k}/jitter"))
            };
            let sampler = self.psd(i.phase).sampler();
            let mut prng = rng::stream(f.run.seed, &psd_name);
            let mut jit = rng::stream(f.run.seed, &jit_name);
            let first = seeder.particles().len();
            let report = seeder
                .seed(
                    &spec,
                    &region,
                    Diameters::Sampled {
                        dist: &sampler,
                        rng: &mut prng,
                    },
                    &mut jit,
                )
                .map_err(seed_err)?;
            reports.push(report);
            let theta = i.granular_temperature.unwrap_or(0.0);
            if i.velocity != [0.0; 3] || theta > 0.0 {
                // The seeder writes zero velocities; set the region's own.
                let mut t = seeder.particles().clone();
                let fluct = thermal_velocities(
                    t.len() - first,
                    theta,
                    &mut rng::stream(f.run.seed, &format!("init/{k}/theta")),
                );
                for (r, dv) in (first..t.len()).zip(fluct) {
                    t.vx[r] = i.velocity[0] + dv[0];
                    t.vy[r] = i.velocity[1] + dv[1];
                    t.vz[r] = i.velocity[2] + dv[2];
                }
                seeder = Seeder::from_particles(t);
            }
        }
        Ok((seeder.into_particles(), reports))
    }

    /// The solver configuration (walls from `mesh`).
    pub fn solver_config(&self, mesh: Option<&MeshData>) -> SolverConfig {
        let f = &self.file;
        let phases = f
            .phases
            .iter()
            .zip(&self.psds)
            .map(|(p, psd)| PhaseMaterial {
                density: p.density,
                young_modulus: p.young_modulus,
                poisson_ratio: p.poisson_ratio,
                reference_diameter: p.reference_diameter,
                min_diameter: Some(psd.min()),
            })
            .collect();
        let c = &f.contact;
        let pd = apply(Interaction::default(), &c.particles);
        let wd = c.wall.as_ref().map_or(pd, |w| apply(pd, w));
        let any_mu = std::iter::once(pd.friction)
            .chain(std::iter::once(wd.friction))
            .chain(c.pairs.iter().filter_map(|p| p.friction))
            .chain(c.phase_walls.iter().filter_map(|p| p.friction))
            .any(|m| m > 0.0);
        let tangential = c.tangential.unwrap_or(match (any_mu, c.normal) {
            (false, _) => TangentialKw::None,
            (true, NormalKw::Hooke) => TangentialKw::LinearHistory,
            (true, NormalKw::Hertz) => TangentialKw::Mindlin,
        });
        let contact = ContactConfig {
            normal: match c.normal {
                NormalKw::Hooke => "hooke",
                NormalKw::Hertz => "hertz",
            }
            .into(),
            damping: match c.damping {
                DampingKw::Restitution => "restitution",
                DampingKw::Mfix => "mfix",
                DampingKw::Tsuji => "tsuji",
            }
            .into(),
            tangential: match tangential {
                TangentialKw::None => "none",
                TangentialKw::LinearHistory => "linear_history",
                TangentialKw::Mindlin => "mindlin",
            }
            .into(),
            rolling: match c.rolling {
                RollingKw::None => "none",
                RollingKw::Constant => "constant",
                RollingKw::Epsd => "epsd",
            }
            .into(),
            pair_default: pd,
            pairs: c
                .pairs
                .iter()
                .map(|p| (p.phases[0], p.phases[1], apply(pd, &pair_params(p))))
                .collect(),
            wall_default: wd,
            walls: c
                .phase_walls
                .iter()
                .map(|p| (p.phase, apply(wd, &wall_params(p))))
                .collect(),
            wall_young_modulus: c.wall_young_modulus,
            wall_poisson_ratio: c.wall_poisson_ratio,
        };
        let mut cfg = SolverConfig::new(phases, contact);
        cfg.gravity = v3(f.gravity);
        cfg.integrator = match f.run.integrator {
            IntegratorKw::SymplecticEuler => IntegratorKind::SymplecticEuler,
            IntegratorKw::VelocityVerlet => IntegratorKind::VelocityVerlet,
        };
        cfg.time_step = match f.run.dt {
            Some(dt) => TimeStepRule::Fixed {
                dt,
                force: f.run.force_dt,
            },
            None => TimeStepRule::Auto {
                factor: f.run.dt_factor.unwrap_or(50.0),
            },
        };
        cfg.threads = f.run.threads;
        cfg.skin = f.run.skin;
        // Renumber the particles in cell order every 1000 steps (as LIGGGHTS' `atom_modify
        // sort` does by default): outputs go by id, so only the speed shows it.
        cfg.sort_every = 1000;
        let mut axes = [false; 3];
        for a in &f.domain.periodic {
            axes[a.index()] = true;
        }
        if axes.iter().any(|&a| a) {
            cfg.periodic = Some(PeriodicBox {
                lo: v3(f.domain.lo),
                hi: v3(f.domain.hi),
                periodic: axes,
                max_diameter: Some(largest_diameter(&self.psds)),
            });
        }
        cfg.planes = f
            .geometry
            .planes
            .iter()
            .map(|p| PlaneWall {
                point: v3(p.point),
                normal: v3(p.normal),
            })
            .collect();
        if let Some(m) = mesh {
            cfg.meshes.push(MeshWallConfig {
                mesh: m.clone(),
                one_sided: f.geometry.one_sided,
            });
        }
        cfg.outlets = f
            .outlets
            .iter()
            .enumerate()
            .map(|(k, o)| OutletConfig {
                name: o
                    .name
                    .clone()
                    .unwrap_or_else(|| format!("outlet {}", k + 1)),
                shape: match o.shape {
                    OutletShapeKw::Plane => OutletShape::Plane {
                        point: v3(o.point.unwrap_or_default()),
                        normal: v3(o.normal.unwrap_or_default()),
                    },
                    OutletShapeKw::Box => {
                        let b = o.region_box.unwrap_or_default();
                        OutletShape::Box {
                            min: Vec3::new(b[0], b[1], b[2]),
                            max: Vec3::new(b[3], b[4], b[5]),
                        }
                    }
                },
            })
            .collect();
        cfg
    }

    /// Check initial particles: known phase, finite, centre in the domain, no overlaps.
    ///
    /// # Errors
    /// [`SceneError::Particle`], [`SceneError::Overlap`].
    pub fn check_initial(&self, t: &ParticleTable) -> Result<(), SceneError> {
        let (lo, hi) = (self.file.domain.lo, self.file.domain.hi);
        let n_ph = self.phases() as u32;
        for k in 0..t.len() {
            let p = t.pos(k);
            let id = t.id[k];
            if t.phase[k] == 0 || t.phase[k] > n_ph {
                return Err(SceneError::Particle {
                    id,
                    problem: format!("phase {} is not defined (phases 1..={n_ph})", t.phase[k]),
                });
            }
            if !(t.d[k].is_finite() && t.d[k] > 0.0) {
                return Err(SceneError::Particle {
                    id,
                    problem: format!("diameter {} must be > 0 m", t.d[k]),
                });
            }
            if !(0..3).all(|a| p[a] >= lo[a] && p[a] <= hi[a]) {
                return Err(SceneError::Particle {
                    id,
                    problem: format!("centre {p:?} m is outside the domain [{lo:?}, {hi:?}] m"),
                });
            }
        }
        if let Some((a, b, dist, radii, count)) = overlaps(t) {
            return Err(SceneError::Overlap {
                a,
                b,
                distance: dist,
                radii,
                count,
            });
        }
        Ok(())
    }

    /// Build the run: walls, initial particles (`init`, or the scene's own `[[init]]`
    /// seeding), the solver and the inlets.
    ///
    /// # Errors
    /// [`SceneError::Geometry`], [`SceneError::Seed`], [`SceneError::Particle`],
    /// [`SceneError::Overlap`], [`SceneError::Solver`] (e.g. a dt above the stability
    /// limit), [`SceneError::Invalid`] for an inlet the solver refuses (key named).
    pub fn build(&self, init: Option<ParticleTable>) -> Result<Run, SceneError> {
        let mesh = self.mesh()?;
        let wall = match &mesh {
            Some(m) => Some(WallMesh::new(m).map_err(|source| SceneError::Geometry {
                key: "geometry".into(),
                err: Box::new(source),
            })?),
            None => None,
        };
        let (particles, reports) = match init {
            Some(t) => (t, Vec::new()),
            None => self.seed_initial(wall.as_ref())?,
        };
        self.check_initial(&particles)?;
        let cfg = self.solver_config(mesh.as_ref());
        let solver = Solver::new(&cfg, &particles)?;
        let next_id = particles.id.iter().max().map_or(0, |m| m + 1);
        let mut inlets = Vec::new();
        for (k, s) in self.file.inlets.iter().enumerate() {
            let psd = self.psd(s.phase);
            let mut r = InletRng::new(psd, self.file.run.seed, k);
            let cfg = InletConfig {
                phase: s.phase,
                density: self.file.phases[s.phase as usize - 1].density,
                shape: inlet_shape(s),
                velocity: v3(s.velocity),
                rate: match (s.solids_fraction, s.volume_rate, s.mass_rate) {
                    (Some(e), _, _) => InletRate::SolidsFraction(e),
                    (_, Some(q), _) => InletRate::VolumeRate(q),
                    (_, _, Some(m)) => InletRate::MassRate(m),
                    _ => unreachable!("validated: exactly one rate"),
                },
                start: s.start,
                end: s.end.unwrap_or(f64::INFINITY),
                area: s.area,
                max_diameter: psd.max(),
                attempts: s.attempts,
            };
            let inlet = Inlet::new(cfg, &mut r).map_err(|e| match e {
                SolverError::Config { key, problem } => invalid(
                    key.replacen("inlet.", &format!("inlet[{}].", k + 1), 1),
                    problem,
                ),
                other => SceneError::Solver(other),
            })?;
            inlets.push((inlet, r));
        }
        let mut monitors = Vec::new();
        for (k, m) in self.file.monitors.iter().enumerate() {
            let mut m = crate::monitor::Monitor::new(m, k + 1, self.file.phases.len())?;
            m.next = solver.time();
            monitors.push(m);
        }
        let densities = self.file.phases.iter().map(|p| p.density).collect();
        let contain = if self.file.geometry.contain {
            wall
        } else {
            None
        };
        Ok(Run::new(
            solver,
            inlets,
            next_id,
            contain,
            (self.file.domain.lo, self.file.domain.hi),
            self.file.output.frame_interval,
            reports,
        )
        .with_monitors(monitors, densities))
    }
}

/// `n` velocity fluctuations of granular temperature `theta` (m²/s²): Gaussian per
/// component, shifted to zero mean and scaled so that (1/3n)·Σ|v|² = `theta` exactly
/// (all zero when `theta` is 0 or `n` < 2, where a zero-mean fluctuation cannot exist).
pub(crate) fn thermal_velocities(n: usize, theta: f64, rng: &mut StreamRng) -> Vec<[f64; 3]> {
    use rand_distr::{Distribution as _, StandardNormal};
    let mut v: Vec<[f64; 3]> = vec![[0.0; 3]; n];
    if !(theta > 0.0) || n < 2 {
        return v;
    }
    for x in &mut v {
        for c in x.iter_mut() {
            *c = StandardNormal.sample(rng);
        }
    }
    let mut mean = [0.0; 3];
    for x in &v {
        for a in 0..3 {
            mean[a] += x[a] / n as f64;
        }
    }
    let mut sq = 0.0;
    for x in &mut v {
        for a in 0..3 {
            x[a] -= mean[a];
            sq += x[a] * x[a];
        }
    }
    let scale = (theta / (sq / (3.0 * n as f64))).sqrt();
    for x in &mut v {
        for c in x.iter_mut() {
            *c *= scale;
        }
    }
    v
}

fn lattice_kind(k: LatticeKw) -> LatticeKind {
    match k {
        LatticeKw::Hex => LatticeKind::Hex,
        LatticeKw::Cubic => LatticeKind::Cubic,
    }
}

fn pair_params(p: &crate::schema::PairOverride) -> Params {
    Params {
        kn: p.kn,
        kt_fac: p.kt_fac,
        restitution: p.restitution,
        etat_fac: p.etat_fac,
        friction: p.friction,
        rolling_friction: p.rolling_friction,
    }
}

fn wall_params(p: &crate::schema::PhaseWallOverride) -> Params {
    Params {
        kn: p.kn,
        kt_fac: p.kt_fac,
        restitution: p.restitution,
        etat_fac: p.etat_fac,
        friction: p.friction,
        rolling_friction: p.rolling_friction,
    }
}

fn inlet_shape(s: &crate::schema::InletSpec) -> InletShape {
    match s.shape {
        ShapeKw::Circle => InletShape::Circle {
            center: v3(s.center),
            normal: v3(s.normal),
            radius: s.radius.unwrap_or(f64::NAN),
        },
        ShapeKw::Rectangle => InletShape::Rectangle {
            center: v3(s.center),
            normal: v3(s.normal),
            u_axis: v3(s.u_axis.unwrap_or([f64::NAN; 3])),
            size: s.size.unwrap_or([f64::NAN; 2]),
        },
    }
}

/// Overlapping pairs of a table: the first pair found (ids, distance, radii sum) and the
/// count, or `None`. A pair overlaps when its centre distance is below the sum of radii by
/// more than 1e-9 of it (round-off in written coordinates is far smaller: CSV floats are
/// exact).
pub(crate) fn overlaps(t: &ParticleTable) -> Option<(u64, u64, f64, f64, usize)> {
    let n = t.len();
    let dmax = t.d.iter().copied().fold(0.0, f64::max);
    if n < 2 || !(dmax > 0.0) {
        return None;
    }
    let cell = |k: usize| -> [i64; 3] { t.pos(k).map(|x| (x / dmax).floor() as i64) };
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    for k in 0..n {
        grid.entry(cell(k)).or_default().push(k);
    }
    let mut first = None;
    let mut count = 0;
    for i in 0..n {
        let c = cell(i);
        let pi = t.pos(i);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(list) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) else {
                        continue;
                    };
                    for &j in list {
                        if j <= i {
                            continue;
                        }
                        let pj = t.pos(j);
                        let d2: f64 = (0..3).map(|a| (pi[a] - pj[a]).powi(2)).sum();
                        let rs = 0.5 * (t.d[i] + t.d[j]);
                        if d2 < (rs * (1.0 - 1e-9)).powi(2) {
                            count += 1;
                            if first.is_none() {
                                first = Some((t.id[i], t.id[j], d2.sqrt(), rs));
                            }
                        }
                    }
                }
            }
        }
    }
    first.map(|(a, b, d, r)| (a, b, d, r, count))
}
