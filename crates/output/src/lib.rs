//! polydem-output: the outputs of a `dem-run` as one set ([`OutputSet`]): the Rerun
//! recording (`--rrd`), the diameter histograms (`--hist`), the snapshots (`--snapshots`),
//! the ParaView files (`--vtk`) and the monitor CSVs (`--monitors`).
//!
//! - [`OutputSet::create`] opens each requested output anew (the recording with its layout,
//!   the scene's text and its mesh; the ParaView folder with its walls);
//! - [`OutputSet::resume`] continues each where a checkpoint's [`Outputs`] say it stood,
//!   cutting off what a killed run wrote after it; an output the checkpoint's run did not
//!   write is refused ([`OutputError::NotInCheckpoint`]), since its earlier frames do not
//!   exist;
//! - the set is the run's [`Observer`]: every frame, statistic and monitor sample goes to
//!   each open output, always in the order above;
//! - [`OutputSet::positions`] flushes the recording and says where each output stands, for
//!   the next checkpoint;
//! - dropping the set flushes and closes every output, in the order above.
//!
//! A new per-frame output plugs in here: a field of the set, its arm in [`OutputSet::create`]
//! and [`OutputSet::resume`], its entry in the fan-out (`members`) and in
//! [`OutputSet::positions`] (with its field in the checkpoint's [`Outputs`]). Moving walls
//! come with each frame ([`FrameView::walls`]: pose and load): the recording moves the
//! wall's mesh by a transform per frame and logs its load, the ParaView folder writes the
//! moving walls per frame.

use std::path::{Path, PathBuf};

use polydem_checkpoint::Outputs;
use polydem_core::MeshData;
use polydem_core::observer::{FrameView, MonitorSample, Observer, ObserverError, StepStats};
use polydem_record::layout::Layout;
use polydem_record::monitor::MonitorCsv;
use polydem_record::observer::{HistSpec, HistogramCsv, RerunObserver, SnapshotCsv, WallEntity};
use polydem_record::vtk::{VtkOutput, plane_patch};
use polydem_record::{RecordError, Recording};
use polydem_scene::{Scene, SceneError};

/// The application id of the recording.
const APP_ID: &str = "polydem-dem-run";

/// Where each output goes; None: not written.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct OutputPaths {
    /// The Rerun recording (`.rrd`).
    pub rrd: Option<PathBuf>,
    /// The histogram CSV.
    pub hist: Option<PathBuf>,
    /// The snapshots' folder.
    pub snapshots: Option<PathBuf>,
    /// The ParaView folder.
    pub vtk: Option<PathBuf>,
    /// The monitor CSVs' folder.
    pub monitors: Option<PathBuf>,
}

/// Why an output could not be opened, continued or flushed.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A restart asks for an output the checkpoint's run did not write (named by its
    /// `dem-run` flag).
    #[error(
        "{flag}: the checkpoint was written by a run without {flag}, so its earlier frames do not exist to continue"
    )]
    NotInCheckpoint {
        /// The output's flag (`--hist`, …).
        flag: &'static str,
    },
    /// An output file or folder could not be created.
    #[error("creating {path}")]
    Create {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// An output file or folder could not be continued after a restart.
    #[error("continuing {path}")]
    Continue {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The monitor CSVs could not be continued after a restart.
    #[error("continuing the monitors in {dir}")]
    ContinueMonitors {
        /// Their folder.
        dir: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The recording failed.
    #[error(transparent)]
    Record(#[from] RecordError),
    /// The scene's mesh could not be built (for the recording or the ParaView walls).
    #[error(transparent)]
    Scene(#[from] SceneError),
}

fn create(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Create {
        path: path.to_owned(),
        source,
    }
}

fn cont(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Continue {
        path: path.to_owned(),
        source,
    }
}

fn not_in(flag: &'static str) -> OutputError {
    OutputError::NotInCheckpoint { flag }
}

/// The outputs of one run (see the crate docs). Fields are in fan-out and closing order.
pub struct OutputSet {
    rrd: Option<RerunObserver>,
    hist: Option<HistogramCsv>,
    snapshots: Option<SnapshotCsv>,
    vtk: Option<VtkOutput>,
    monitors: Option<MonitorCsv>,
}

impl std::fmt::Debug for OutputSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OutputSet")
            .field("rrd", &self.rrd.is_some())
            .field("hist", &self.hist.is_some())
            .field("snapshots", &self.snapshots.is_some())
            .field("vtk", &self.vtk.is_some())
            .field("monitors", &self.monitors.is_some())
            .finish()
    }
}

/// One histogram per phase over its PSD's range, with the PSD's exact bin probabilities.
fn hist_specs(scene: &Scene) -> Vec<HistSpec> {
    let bins = scene.file().output.hist_bins;
    (1..=scene.phases() as u32)
        .map(|m| {
            let psd = scene.psd(m).clone();
            let (lo, hi) = (psd.min(), psd.max());
            HistSpec {
                phase: m,
                lo,
                hi,
                // A monodisperse phase has lo == hi: one bin.
                bins: if hi > lo { bins } else { 1 },
                probability: Some(Box::new(move |a, b| psd.prob(a, b))),
            }
        })
        .collect()
}

/// The diameters any phase can bring, m (the recording's colour scale).
fn diameter_range(scene: &Scene) -> (f64, f64) {
    (1..=scene.phases() as u32).fold((f64::INFINITY, 0.0_f64), |(a, b), m| {
        (a.min(scene.psd(m).min()), b.max(scene.psd(m).max()))
    })
}

/// The walls for ParaView: the scene's meshes and each plane cut to the domain box; those at
/// rest, then the moving ones with their number in the solver (planes first, then the
/// `[geometry]` mesh, then the `[[geometry.mesh]]` ones).
#[allow(clippy::type_complexity)]
fn wall_meshes(scene: &Scene) -> Result<(Vec<MeshData>, Vec<(u32, MeshData)>), SceneError> {
    let f = scene.file();
    let moving: Vec<u32> = scene.kinematic_walls().collect();
    let np = f.geometry.planes.len() as u32;
    let mut numbered: Vec<(u32, MeshData)> = Vec::new();
    let main = scene.mesh()?;
    let first_extra = np + u32::from(main.is_some());
    if let Some(m) = main {
        numbered.push((np, m));
    }
    for (j, m) in scene.extra_meshes()?.into_iter().enumerate() {
        numbered.push((first_extra + j as u32, m));
    }
    for (k, p) in f.geometry.planes.iter().enumerate() {
        if let Some(m) = plane_patch(p.point, p.normal, f.domain.lo, f.domain.hi) {
            numbered.push((k as u32, m));
        }
    }
    let (moves, at_rest): (Vec<_>, Vec<_>) =
        numbered.into_iter().partition(|(w, _)| moving.contains(w));
    Ok((at_rest.into_iter().map(|(_, m)| m).collect(), moves))
}

/// How the moving walls show in the recording: by name (`walls/<name>/…`); the meshes by
/// their entities too (moved by a transform per frame; planes are not drawn).
fn wall_entities(scene: &Scene) -> Vec<WallEntity> {
    let g = &scene.file().geometry;
    let np = g.planes.len() as u32;
    // Rigid particle groups come after every mesh: drawn as particles, not as a mesh.
    let end = np + u32::from(g.stl.is_some() || g.hopper.is_some()) + g.meshes.len() as u32;
    scene
        .moving_wall_names()
        .into_iter()
        .map(|(name, w)| WallEntity {
            wall: w,
            mesh: (w >= np && w < end).then(|| polydem_record::entity::world::geometry(&name)),
            name,
        })
        .collect()
}

/// A new recording of `scene`: its layout, the scene as TOML, its mesh; flushed.
fn new_recording(path: &Path, scene: &Scene) -> Result<Recording, OutputError> {
    let f = scene.file();
    let rec = Recording::create_with(
        path,
        APP_ID,
        f.title.as_deref().unwrap_or(scene.name()),
        &Layout::DemRun {
            phases: (1..=scene.phases() as u32).collect(),
            monitors: f.monitors.iter().map(|m| m.name.clone()).collect(),
        },
    )?;
    rec.log_text(
        polydem_record::entity::SCENE,
        &format!("```toml\n{}```\n", scene.effective_toml()),
    )?;
    if let Some(m) = scene.mesh()? {
        let name = scene.mesh_name();
        rec.log_mesh(
            &polydem_record::entity::world::geometry(&name),
            &m,
            [160, 160, 170, 90],
        )?;
    }
    for (m, spec) in scene.extra_meshes()?.iter().zip(&f.geometry.meshes) {
        rec.log_mesh(
            &polydem_record::entity::world::geometry(&spec.name),
            m,
            [170, 150, 120, 160],
        )?;
    }
    rec.flush()?;
    Ok(rec)
}

impl OutputSet {
    /// Open the outputs of `paths` anew for a run of `scene` (folders created as needed).
    ///
    /// # Errors
    /// The first output, in the set's order, that cannot be created.
    pub fn create(scene: &Scene, paths: &OutputPaths) -> Result<Self, OutputError> {
        let rrd = match &paths.rrd {
            Some(p) => Some(
                RerunObserver::new(
                    new_recording(p, scene)?,
                    hist_specs(scene),
                    diameter_range(scene),
                )
                .with_walls(wall_entities(scene)),
            ),
            None => None,
        };
        let hist = match &paths.hist {
            Some(p) => Some(HistogramCsv::create(p, hist_specs(scene)).map_err(create(p))?),
            None => None,
        };
        let snapshots = match &paths.snapshots {
            Some(d) => Some(SnapshotCsv::create(d).map_err(create(d))?),
            None => None,
        };
        let vtk = match &paths.vtk {
            Some(d) => {
                let (at_rest, moving) = wall_meshes(scene)?;
                Some(
                    VtkOutput::create(d, &at_rest)
                        .and_then(|v| v.with_moving_walls(moving))
                        .map_err(create(d))?,
                )
            }
            None => None,
        };
        let monitors = match &paths.monitors {
            Some(d) => Some(MonitorCsv::create(d).map_err(create(d))?),
            None => None,
        };
        Ok(OutputSet {
            rrd,
            hist,
            snapshots,
            vtk,
            monitors,
        })
    }

    /// Continue the outputs of `paths` where `from` (a checkpoint's) says they stood.
    ///
    /// # Errors
    /// [`OutputError::NotInCheckpoint`] for an output the checkpoint's run did not write;
    /// else the first output, in the set's order, that cannot be continued.
    pub fn resume(scene: &Scene, paths: &OutputPaths, from: &Outputs) -> Result<Self, OutputError> {
        let rrd = match &paths.rrd {
            Some(p) => {
                let (len, id) = from.rrd.clone().ok_or_else(|| not_in("--rrd"))?;
                let rec = Recording::resume(p, APP_ID, &id, len)?;
                Some(
                    RerunObserver::new(rec, hist_specs(scene), diameter_range(scene))
                        .with_walls(wall_entities(scene)),
                )
            }
            None => None,
        };
        let hist = match &paths.hist {
            Some(p) => {
                let len = from.hist_bytes.ok_or_else(|| not_in("--hist"))?;
                Some(HistogramCsv::resume(p, hist_specs(scene), len).map_err(cont(p))?)
            }
            None => None,
        };
        let snapshots = match &paths.snapshots {
            Some(d) => {
                let (frames, len) = from.snapshots.ok_or_else(|| not_in("--snapshots"))?;
                Some(SnapshotCsv::resume(d, frames, len).map_err(cont(d))?)
            }
            None => None,
        };
        let vtk = match &paths.vtk {
            Some(d) => {
                let frames = from.vtk.clone().ok_or_else(|| not_in("--vtk"))?;
                let (_, moving) = wall_meshes(scene)?;
                Some(
                    VtkOutput::resume(d, frames)
                        .and_then(|v| v.with_moving_walls(moving))
                        .map_err(cont(d))?,
                )
            }
            None => None,
        };
        let monitors = match &paths.monitors {
            Some(d) => {
                let files = from
                    .monitors
                    .as_deref()
                    .ok_or_else(|| not_in("--monitors"))?;
                Some(MonitorCsv::resume(d, files).map_err(|source| {
                    OutputError::ContinueMonitors {
                        dir: d.clone(),
                        source,
                    }
                })?)
            }
            None => None,
        };
        Ok(OutputSet {
            rrd,
            hist,
            snapshots,
            vtk,
            monitors,
        })
    }

    /// Where each output stands now, for a checkpoint; the recording is flushed first (so
    /// that the monitor scalars logged since the last frame are in it).
    ///
    /// # Errors
    /// [`OutputError::Record`] when the recording cannot be flushed.
    pub fn positions(&self) -> Result<Outputs, OutputError> {
        if let Some(r) = &self.rrd {
            r.recording().flush()?;
        }
        Ok(Outputs {
            hist_bytes: self.hist.as_ref().map(HistogramCsv::bytes_written),
            snapshots: self
                .snapshots
                .as_ref()
                .map(|s| (s.frames(), s.index_bytes())),
            vtk: self.vtk.as_ref().map(|v| v.frame_list().to_vec()),
            rrd: self.rrd.as_ref().map(|r| {
                let r = r.recording();
                (r.bytes_flushed(), r.recording_id())
            }),
            monitors: self.monitors.as_ref().map(MonitorCsv::written),
        })
    }

    /// The open outputs in the set's order: the fan-out.
    fn members(&mut self) -> impl Iterator<Item = &mut dyn Observer> {
        let all: [Option<&mut dyn Observer>; 5] = [
            self.rrd.as_mut().map(|o| o as &mut dyn Observer),
            self.hist.as_mut().map(|o| o as &mut dyn Observer),
            self.snapshots.as_mut().map(|o| o as &mut dyn Observer),
            self.vtk.as_mut().map(|o| o as &mut dyn Observer),
            self.monitors.as_mut().map(|o| o as &mut dyn Observer),
        ];
        all.into_iter().flatten()
    }
}

/// Each call goes to every open output in the set's order; the first error stops it.
impl Observer for OutputSet {
    fn on_frame(&mut self, frame: &FrameView<'_>) -> Result<(), ObserverError> {
        self.members().try_for_each(|o| o.on_frame(frame))
    }
    fn on_stats(&mut self, stats: &StepStats) -> Result<(), ObserverError> {
        self.members().try_for_each(|o| o.on_stats(stats))
    }
    fn on_monitor(&mut self, sample: &MonitorSample<'_>) -> Result<(), ObserverError> {
        self.members().try_for_each(|o| o.on_monitor(sample))
    }
}
