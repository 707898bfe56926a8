//! A validated scene: reading and parsing a file, and what the run, the binaries and the
//! checkpoints ask of it. Validation is in `validate.rs`, seeding in `seeding.rs`, the solver
//! configuration in `solver_config.rs`, building the run in `build.rs`.

use std::path::{Path, PathBuf};

use polydem_core::MeshData;
use polydem_geometry::{HopperParams, hopper, read_stl};
use polydem_psd::Psd;
use polydem_solver::WallRef;
use polydem_solver::contact::registry::ContactSpec;

use crate::motion::{SceneWall, WallKinematics};

use crate::SceneError;
use crate::schema::SceneFile;

/// A validated scene.
#[derive(Debug, Clone)]
pub struct Scene {
    pub(crate) file: SceneFile,
    pub(crate) name: String,
    pub(crate) base: PathBuf,
    pub(crate) psds: Vec<Psd>,
    /// The contact law, resolved from the `[contact]` keywords once, at validation.
    pub(crate) law: ContactSpec,
    /// The walls that move or have a moving surface, translated once, at validation.
    pub(crate) wall_motion: Vec<(SceneWall, WallKinematics)>,
    /// The rigid particle groups: each one's phase (1-based) and motion, in phase order.
    pub(crate) rigid: Vec<(u32, WallKinematics)>,
}

/// The largest diameter any phase can hold, m.
pub(crate) fn largest_diameter(psds: &[Psd]) -> f64 {
    psds.iter().map(Psd::max).fold(0.0, f64::max)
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

    /// Override the stability guard's limits (command-line flags: `--max-overlap`,
    /// `--energy-tolerance`, `--guard-interval`), re-validated as the `[run]` keys they
    /// replace. The limits change no result of a run that does not trip, so a checkpoint's
    /// scene hash leaves them out: a run stopped by the guard continues from its last
    /// checkpoint with a raised limit.
    ///
    /// # Errors
    /// [`SceneError::Invalid`] naming the `[run]` key of an out-of-range value.
    pub fn set_guard(
        &mut self,
        max_overlap: Option<f64>,
        energy_tolerance: Option<f64>,
        guard_interval: Option<u64>,
    ) -> Result<(), SceneError> {
        if max_overlap.is_none() && energy_tolerance.is_none() && guard_interval.is_none() {
            return Ok(());
        }
        let mut f = self.file.clone();
        f.run.max_overlap = max_overlap.or(f.run.max_overlap);
        f.run.energy_tolerance = energy_tolerance.or(f.run.energy_tolerance);
        f.run.guard_interval = guard_interval.or(f.run.guard_interval);
        *self = Scene::validate(f, self.base.clone(), self.name.clone())?;
        Ok(())
    }

    /// The `[run]` key that sets a limit of the stability guard (named when it trips).
    pub fn guard_key(limit: polydem_solver::GuardLimit) -> &'static str {
        match limit {
            polydem_solver::GuardLimit::MaxOverlap => "[run] max_overlap",
            polydem_solver::GuardLimit::EnergyTolerance => "[run] energy_tolerance",
        }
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

    /// The solver's wall for a wall of the scene: planes in order, then the `[geometry]`
    /// mesh (when there is one), then the `[[geometry.mesh]]` ones.
    pub(crate) fn solver_wall(&self, w: SceneWall) -> Option<WallRef> {
        let np = self.file.geometry.planes.len() as u32;
        w.number(&self.file).map(|n| {
            if n < np {
                WallRef::Plane(n as usize)
            } else {
                WallRef::Mesh((n - np) as usize)
            }
        })
    }

    /// The walls that move or whose surface moves, by their number in the solver (planes
    /// first, then the meshes: the `[geometry]` one, then `[[geometry.mesh]]`).
    pub fn kinematic_walls(&self) -> impl Iterator<Item = u32> + '_ {
        self.wall_motion
            .iter()
            .filter_map(|(w, _)| w.number(&self.file))
    }

    /// The moving walls' names (as logs, monitors and the recording call them) and their
    /// numbers in the solver.
    pub fn moving_wall_names(&self) -> Vec<(String, u32)> {
        let mut names = crate::motion::moving_wall_names(&self.file, &self.wall_motion);
        names.extend(crate::motion::rigid_group_names(&self.file, &self.rigid));
        names
    }

    /// The rigid particle groups' phases (1-based), in order.
    pub fn rigid_phases(&self) -> impl Iterator<Item = u32> + '_ {
        self.rigid.iter().map(|(ph, _)| *ph)
    }

    /// The `[geometry]` mesh's name (its STL's stem, or `hopper` for the procedural one), as
    /// the logs, the monitors and the recording call it.
    pub fn mesh_name(&self) -> String {
        crate::motion::SceneWall::Main.name(&self.file)
    }

    /// The `[[geometry.mesh]]` walls, read from their STLs.
    ///
    /// # Errors
    /// [`SceneError::Geometry`] naming the mesh's `stl` key.
    pub fn extra_meshes(&self) -> Result<Vec<MeshData>, SceneError> {
        self.file
            .geometry
            .meshes
            .iter()
            .enumerate()
            .map(|(j, m)| {
                read_stl(&self.base.join(&m.stl)).map_err(|source| SceneError::Geometry {
                    key: format!("geometry.mesh[{}].stl", j + 1),
                    err: Box::new(source),
                })
            })
            .collect()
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
}
