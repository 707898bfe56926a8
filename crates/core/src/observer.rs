//! How a running solver reports: the [`Observer`] trait.
//!
//! The solver knows nothing of files or Rerun. At every frame time it hands a borrowed
//! [`FrameView`] of its particles to [`Observer::on_frame`], and a [`StepStats`] summary to
//! [`Observer::on_stats`]. Recorders (Rerun `.rrd`, CSV histograms, snapshots) implement the
//! trait; `()` is the observer that ignores everything.
//!
//! ```
//! use polydem_core::observer::{FrameView, Observer, ObserverError, StepStats};
//! struct CountFrames(usize);
//! impl Observer for CountFrames {
//!     fn on_frame(&mut self, _f: &FrameView<'_>) -> Result<(), ObserverError> {
//!         self.0 += 1;
//!         Ok(())
//!     }
//! }
//! let mut c = CountFrames(0);
//! let f = FrameView { time: 0.0, step: 0, ids: &[], phase: &[], diameter: &[],
//!     position: &[], velocity: &[], angular_velocity: None, walls: &[] };
//! c.on_frame(&f).unwrap();
//! c.on_stats(&StepStats::default()).unwrap();
//! assert_eq!(c.0, 1);
//! ```

use crate::Vec3;

/// A borrowed view of the particles at one instant. All slices have the same length and
/// the same order (index `k` is one particle).
#[derive(Debug, Clone, Copy)]
pub struct FrameView<'a> {
    /// Simulated time, s.
    pub time: f64,
    /// Step index (number of steps taken so far).
    pub step: u64,
    /// Stable global ids.
    pub ids: &'a [u64],
    /// Phase index of each particle (1-based, as in the particle table).
    pub phase: &'a [u32],
    /// Diameters, m.
    pub diameter: &'a [f64],
    /// Positions, m.
    pub position: &'a [Vec3],
    /// Velocities, m/s.
    pub velocity: &'a [Vec3],
    /// Angular velocities, rad/s, when the run integrates rotation.
    pub angular_velocity: Option<&'a [Vec3]>,
    /// The walls that move or whose surface moves: where each stands and its load (empty
    /// when none does).
    pub walls: &'a [WallFrame],
}

/// A moving wall at one instant: its pose (a point X of its configured geometry is at
/// `rotation · X + translation`) and the load of the particles on it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WallFrame {
    /// The wall's number in the solver (planes first, then meshes).
    pub wall: u32,
    /// Rotation, row-major.
    pub rotation: [[f64; 3]; 3],
    /// Translation, m.
    pub translation: [f64; 3],
    /// Force of the particles on the wall, N.
    pub force: [f64; 3],
    /// Torque of the particles on the wall about its torque centre, N·m.
    pub torque: [f64; 3],
    /// Power the wall gives the particles, W.
    pub power: f64,
}

impl WallFrame {
    /// Where the configured point `x` of the wall stands.
    pub fn apply(&self, x: [f64; 3]) -> [f64; 3] {
        let r = &self.rotation;
        let t = &self.translation;
        [0, 1, 2].map(|i| r[i][0] * x[0] + r[i][1] * x[1] + r[i][2] * x[2] + t[i])
    }
}

/// Summary numbers of one step (the `stats/<name>` scalars of the recording layout).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepStats {
    /// Step index.
    pub step: u64,
    /// Simulated time, s.
    pub time: f64,
    /// Number of particles the solver holds.
    pub particles: usize,
    /// Translational plus rotational kinetic energy, J.
    pub kinetic_energy: f64,
    /// Number of touching pairs and particle–wall contacts.
    pub contacts: usize,
    /// Largest overlap divided by the smaller diameter of its pair (or the particle's
    /// diameter for a wall contact); dimensionless.
    pub max_overlap_ratio: f64,
    /// Time step, s.
    pub dt: f64,
    /// Wall-clock seconds per step, averaged since the previous report.
    pub wall_seconds_per_step: f64,
}

/// One sample of a monitor: a statistic of the particles in a region or through a plane
/// (MFiX's particle monitors), taken every monitor interval.
#[derive(Debug, Clone, Copy)]
pub struct MonitorSample<'a> {
    /// The monitor's index in its scene (0-based).
    pub index: usize,
    /// Its name (the CSV file is `<name>.csv`).
    pub name: &'a str,
    /// What it measures, in words (the CSV's comment line).
    pub description: &'a str,
    /// Simulated time, s.
    pub time: f64,
    /// Step index.
    pub step: u64,
    /// The variables' names, one per value.
    pub columns: &'a [String],
    /// The values (NaN for an average over no particle).
    pub values: &'a [f64],
}

/// Why an observer could not take a frame. The solver stops and passes it on.
///
/// The I/O error is printed in the message and not chained as the
/// [`source`](std::error::Error::source), so a chain of causes names it once.
#[derive(Debug, thiserror::Error)]
pub enum ObserverError {
    /// Writing an output failed.
    #[error("observer output failed: {0}")]
    Io(std::io::Error),
    /// Any other reason, in words.
    #[error("observer failed: {0}")]
    Other(String),
}

impl From<std::io::Error> for ObserverError {
    fn from(e: std::io::Error) -> Self {
        ObserverError::Io(e)
    }
}

/// Receives frames and statistics from a running solver.
pub trait Observer {
    /// Called at each frame time (and at the start of a run).
    ///
    /// # Errors
    /// Whatever the implementation fails with; the solver stops the run and returns it.
    fn on_frame(&mut self, frame: &FrameView<'_>) -> Result<(), ObserverError>;

    /// Called with the statistics of the step at each frame time. The default ignores them.
    ///
    /// # Errors
    /// Whatever the implementation fails with; the solver stops the run and returns it.
    fn on_stats(&mut self, stats: &StepStats) -> Result<(), ObserverError> {
        let _ = stats;
        Ok(())
    }

    /// Called with each monitor sample. The default ignores them.
    ///
    /// # Errors
    /// Whatever the implementation fails with; the run stops and returns it.
    fn on_monitor(&mut self, sample: &MonitorSample<'_>) -> Result<(), ObserverError> {
        let _ = sample;
        Ok(())
    }
}

/// The observer that ignores everything.
impl Observer for () {
    fn on_frame(&mut self, _frame: &FrameView<'_>) -> Result<(), ObserverError> {
        Ok(())
    }
}

impl<O: Observer + ?Sized> Observer for &mut O {
    fn on_frame(&mut self, frame: &FrameView<'_>) -> Result<(), ObserverError> {
        (**self).on_frame(frame)
    }
    fn on_stats(&mut self, stats: &StepStats) -> Result<(), ObserverError> {
        (**self).on_stats(stats)
    }
    fn on_monitor(&mut self, sample: &MonitorSample<'_>) -> Result<(), ObserverError> {
        (**self).on_monitor(sample)
    }
}
