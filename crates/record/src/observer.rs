//! [`Observer`] implementations: what a running solver's frames turn into.
//!
//! - [`RerunObserver`]: `world/particles` (positions, radii, colour by diameter, class id =
//!   phase), `stats/<name>` scalars, `histograms/phase_<m>` bar charts, on the `step` and
//!   `sim_time` timelines; flushed after every frame, so a run cut short leaves a valid file.
//! - [`HistogramCsv`]: one histogram per phase per frame in the CSV form of
//!   `polydem_core::histogram` (design.md §5), flushed after every frame.
//! - [`SnapshotCsv`]: every frame as a particles CSV (`frame_00000.csv`, …) plus an index
//!   `frames.csv` (`frame,time_s,step,particles,file`).
//! - [`Fanout`]: several observers as one.
//!
//! Histogram bins are described by [`HistSpec`]: one phase, equal bins over [lo, hi], and
//! optionally the exact bin probability of the phase's distribution, written as the
//! `expected` column (count × probability).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use polydem_core::csv_schema::push_f64;
use polydem_core::histogram::HIST_HEADER;
use polydem_core::observer::{FrameView, MonitorSample, Observer, ObserverError, StepStats};
use polydem_core::{Histogram, ParticleTable};

use crate::entity::{self, stats};
use crate::{RecordError, Recording};

/// Exact probability of a bin [lo, hi] under a phase's distribution.
pub type BinProbability = Box<dyn Fn(f64, f64) -> f64 + Send + Sync>;

/// The histogram of one phase.
pub struct HistSpec {
    /// Phase (1-based).
    pub phase: u32,
    /// Lower edge, m.
    pub lo: f64,
    /// Upper edge, m.
    pub hi: f64,
    /// Number of equal bins.
    pub bins: usize,
    /// Exact bin probability, when the distribution is known.
    pub probability: Option<BinProbability>,
}

impl std::fmt::Debug for HistSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HistSpec")
            .field("phase", &self.phase)
            .field("lo", &self.lo)
            .field("hi", &self.hi)
            .field("bins", &self.bins)
            .field("probability", &self.probability.is_some())
            .finish()
    }
}

/// A frame's particle indices in id order: outputs follow ids, not the solver's order (which a
/// spatial sort changes, see `SolverConfig::sort_every`), so even their sums do not depend on it.
fn id_order(frame: &FrameView<'_>) -> Vec<usize> {
    let mut order: Vec<usize> = (0..frame.ids.len()).collect();
    order.sort_unstable_by_key(|&k| frame.ids[k]);
    order
}

/// The histograms of every spec'd phase of a frame, in the order of `specs`.
pub fn frame_histograms(specs: &[HistSpec], frame: &FrameView<'_>) -> Vec<Histogram> {
    let mut hs: Vec<Histogram> = specs
        .iter()
        .map(|s| Histogram::new(s.lo, s.hi, s.bins))
        .collect();
    for i in id_order(frame) {
        if let Some(k) = specs.iter().position(|s| s.phase == frame.phase[i]) {
            hs[k].add(frame.diameter[i]);
        }
    }
    hs
}

fn rec_err(e: RecordError) -> ObserverError {
    ObserverError::Other(e.to_string())
}

/// Frames into a [`Recording`].
pub struct RerunObserver {
    rec: Recording,
    specs: Vec<HistSpec>,
    d_range: (f64, f64),
    pos: Vec<[f64; 3]>,
    walls: Vec<WallEntity>,
}

/// How a moving wall shows in the recording: its name (for its load scalars,
/// `walls/<name>/…`) and the entity of its mesh, if one is logged (it gets a transform per
/// frame; the mesh itself is logged once).
#[derive(Debug, Clone, PartialEq)]
pub struct WallEntity {
    /// The wall's number in the solver (planes first, then meshes).
    pub wall: u32,
    /// Its name.
    pub name: String,
    /// The entity of its logged mesh.
    pub mesh: Option<String>,
}

impl RerunObserver {
    /// Log into `rec`; particles are coloured by diameter over `d_range` (m), histograms
    /// follow `specs`.
    pub fn new(rec: Recording, specs: Vec<HistSpec>, d_range: (f64, f64)) -> Self {
        RerunObserver {
            rec,
            specs,
            d_range,
            pos: Vec::new(),
            walls: Vec::new(),
        }
    }

    /// Name the moving walls (their frames' transforms and loads are logged).
    #[must_use]
    pub fn with_walls(mut self, walls: Vec<WallEntity>) -> Self {
        self.walls = walls;
        self
    }

    /// The recording (to log geometry or text before the run).
    pub fn recording(&self) -> &Recording {
        &self.rec
    }
}

impl Observer for RerunObserver {
    fn on_frame(&mut self, frame: &FrameView<'_>) -> Result<(), ObserverError> {
        self.rec.set_time(frame.step as i64, Some(frame.time));
        self.pos.clear();
        self.pos
            .extend(frame.position.iter().map(|p| [p.x, p.y, p.z]));
        self.rec
            .log_particles(
                entity::world::PARTICLES,
                &self.pos,
                frame.diameter,
                frame.phase,
                self.d_range,
            )
            .map_err(rec_err)?;
        for (s, h) in self.specs.iter().zip(frame_histograms(&self.specs, frame)) {
            self.rec
                .log_histogram(&entity::histograms::phase(s.phase), &h)
                .map_err(rec_err)?;
        }
        for w in frame.walls {
            let Some(e) = self.walls.iter().find(|e| e.wall == w.wall) else {
                continue;
            };
            if let Some(mesh) = &e.mesh {
                self.rec
                    .log_transform(mesh, &w.rotation, w.translation)
                    .map_err(rec_err)?;
            }
            let [fx, fy, fz] = w.force;
            let [tx, ty, tz] = w.torque;
            for (q, v) in [
                ("force_x", fx),
                ("force_y", fy),
                ("force_z", fz),
                ("torque_x", tx),
                ("torque_y", ty),
                ("torque_z", tz),
                ("power", w.power),
            ] {
                self.rec
                    .log_scalar(&entity::walls::quantity(&e.name, q), v)
                    .map_err(rec_err)?;
            }
        }
        self.rec.flush().map_err(rec_err)
    }

    fn on_stats(&mut self, st: &StepStats) -> Result<(), ObserverError> {
        self.rec.set_time(st.step as i64, Some(st.time));
        for (name, v) in [
            (stats::PARTICLES, st.particles as f64),
            (stats::KINETIC_ENERGY, st.kinetic_energy),
            (stats::CONTACTS, st.contacts as f64),
            (stats::MAX_OVERLAP_RATIO, st.max_overlap_ratio),
            (stats::DT, st.dt),
            (stats::WALL_SECONDS_PER_STEP, st.wall_seconds_per_step),
        ] {
            self.rec.log_scalar(name, v).map_err(rec_err)?;
        }
        self.rec.flush().map_err(rec_err)
    }

    fn on_monitor(&mut self, m: &MonitorSample<'_>) -> Result<(), ObserverError> {
        self.rec.set_time(m.step as i64, Some(m.time));
        for (c, v) in m.columns.iter().zip(m.values) {
            if v.is_finite() {
                self.rec
                    .log_scalar(&entity::monitors::variable(m.name, c), *v)
                    .map_err(rec_err)?;
            }
        }
        Ok(())
    }
}

/// Open `path` to continue it after its first `len` bytes (a restart): what follows them (the
/// rows of a run killed after its checkpoint) is cut off.
///
/// # Errors
/// The file cannot be opened, or holds fewer than `len` bytes (an error of kind
/// `InvalidData` naming the file).
pub fn continue_file(path: &Path, len: u64) -> std::io::Result<File> {
    let f = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open(path)?;
    let have = f.metadata()?.len();
    if have < len {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "{} holds {have} bytes, fewer than the {len} the checkpoint was written after",
                path.display()
            ),
        ));
    }
    f.set_len(len)?;
    let mut f = f;
    std::io::Seek::seek(&mut f, std::io::SeekFrom::End(0))?;
    Ok(f)
}

/// Histograms per frame into a CSV file.
pub struct HistogramCsv {
    out: BufWriter<File>,
    written: u64,
    specs: Vec<HistSpec>,
    buf: Vec<u8>,
    last: Vec<Histogram>,
    last_time: Option<f64>,
}

impl HistogramCsv {
    /// Create `path` (header written at once) for the histograms of `specs`.
    ///
    /// # Errors
    /// The file cannot be created or written.
    pub fn create(path: &Path, specs: Vec<HistSpec>) -> std::io::Result<Self> {
        let mut out = BufWriter::new(File::create(path)?);
        out.write_all(HIST_HEADER.as_bytes())?;
        out.write_all(b"\n")?;
        out.flush()?;
        Ok(HistogramCsv {
            out,
            written: HIST_HEADER.len() as u64 + 1,
            specs,
            buf: Vec::new(),
            last: Vec::new(),
            last_time: None,
        })
    }

    /// Continue `path` after its first `len` bytes (see [`continue_file`]).
    ///
    /// # Errors
    /// As [`continue_file`].
    pub fn resume(path: &Path, specs: Vec<HistSpec>, len: u64) -> std::io::Result<Self> {
        Ok(HistogramCsv {
            out: BufWriter::new(continue_file(path, len)?),
            written: len,
            specs,
            buf: Vec::new(),
            last: Vec::new(),
            last_time: None,
        })
    }

    /// Bytes written to the file (all flushed).
    pub fn bytes_written(&self) -> u64 {
        self.written
    }

    /// The histograms of the last frame written (in the order of the specs) and its time.
    pub fn last(&self) -> (&[Histogram], Option<f64>) {
        (&self.last, self.last_time)
    }

    /// The specs.
    pub fn specs(&self) -> &[HistSpec] {
        &self.specs
    }
}

impl Observer for HistogramCsv {
    fn on_frame(&mut self, frame: &FrameView<'_>) -> Result<(), ObserverError> {
        let hs = frame_histograms(&self.specs, frame);
        self.buf.clear();
        for (s, h) in self.specs.iter().zip(&hs) {
            let n = h.total() as f64;
            let exp = s
                .probability
                .as_ref()
                .map(|p| move |a: f64, b: f64| n * p(a, b));
            let e: Option<&dyn Fn(f64, f64) -> f64> =
                exp.as_ref().map(|f| f as &dyn Fn(f64, f64) -> f64);
            h.write_rows(&mut self.buf, Some(frame.time), s.phase, e);
        }
        self.out.write_all(&self.buf)?;
        self.out.flush()?;
        self.written += self.buf.len() as u64;
        self.last = hs;
        self.last_time = Some(frame.time);
        Ok(())
    }
}

/// Every frame as a particles CSV in a folder.
pub struct SnapshotCsv {
    dir: PathBuf,
    index: BufWriter<File>,
    index_written: u64,
    frame: u64,
}

const SNAPSHOT_INDEX_HEADER: &[u8] = b"frame,time_s,step,particles,file\n";

impl SnapshotCsv {
    /// Write into `dir` (created if missing, with its parents).
    ///
    /// # Errors
    /// The folder or the index cannot be created.
    pub fn create(dir: &Path) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        let mut index = BufWriter::new(File::create(dir.join("frames.csv"))?);
        index.write_all(SNAPSHOT_INDEX_HEADER)?;
        index.flush()?;
        Ok(SnapshotCsv {
            dir: dir.to_owned(),
            index,
            index_written: SNAPSHOT_INDEX_HEADER.len() as u64,
            frame: 0,
        })
    }

    /// Continue in `dir` after `frames` frames, whose index lines end at byte `index_len` of
    /// `frames.csv` (see [`continue_file`]); later frames are written anew.
    ///
    /// # Errors
    /// As [`continue_file`].
    pub fn resume(dir: &Path, frames: u64, index_len: u64) -> std::io::Result<Self> {
        Ok(SnapshotCsv {
            dir: dir.to_owned(),
            index: BufWriter::new(continue_file(&dir.join("frames.csv"), index_len)?),
            index_written: index_len,
            frame: frames,
        })
    }

    /// Bytes written to the index `frames.csv` (all flushed).
    pub fn index_bytes(&self) -> u64 {
        self.index_written
    }

    /// Frames written so far.
    pub fn frames(&self) -> u64 {
        self.frame
    }
}

/// The particles of a frame as a table, rows in id order; spins included when the frame has
/// them.
pub fn frame_table(f: &FrameView<'_>) -> ParticleTable {
    let n = f.ids.len();
    let order = id_order(f);
    let c =
        |k: usize, v: &[polydem_core::Vec3]| order.iter().map(|&i| v[i][k]).collect::<Vec<f64>>();
    ParticleTable {
        id: order.iter().map(|&i| f.ids[i]).collect(),
        phase: order.iter().map(|&i| f.phase[i]).collect(),
        d: order.iter().map(|&i| f.diameter[i]).collect(),
        x: c(0, f.position),
        y: c(1, f.position),
        z: c(2, f.position),
        vx: c(0, f.velocity),
        vy: c(1, f.velocity),
        vz: c(2, f.velocity),
        spin: f.angular_velocity.map(|w| {
            debug_assert_eq!(w.len(), n);
            [c(0, w), c(1, w), c(2, w)]
        }),
        extra: Default::default(),
    }
}

impl Observer for SnapshotCsv {
    fn on_frame(&mut self, frame: &FrameView<'_>) -> Result<(), ObserverError> {
        let name = format!("frame_{:05}.csv", self.frame);
        let mut w = BufWriter::new(File::create(self.dir.join(&name))?);
        frame_table(frame).write_csv(&mut w)?;
        w.flush()?;
        let mut line = Vec::new();
        line.extend_from_slice(format!("{},", self.frame).as_bytes());
        push_f64(&mut line, frame.time);
        line.extend_from_slice(format!(",{},{},{name}\n", frame.step, frame.ids.len()).as_bytes());
        self.index.write_all(&line)?;
        self.index.flush()?;
        self.index_written += line.len() as u64;
        self.frame += 1;
        Ok(())
    }
}

/// Several observers as one, called in order.
#[derive(Default)]
pub struct Fanout<'a> {
    /// The observers.
    pub observers: Vec<&'a mut dyn Observer>,
}

impl Observer for Fanout<'_> {
    fn on_frame(&mut self, frame: &FrameView<'_>) -> Result<(), ObserverError> {
        for o in &mut self.observers {
            o.on_frame(frame)?;
        }
        Ok(())
    }
    fn on_stats(&mut self, stats: &StepStats) -> Result<(), ObserverError> {
        for o in &mut self.observers {
            o.on_stats(stats)?;
        }
        Ok(())
    }
    fn on_monitor(&mut self, sample: &MonitorSample<'_>) -> Result<(), ObserverError> {
        for o in &mut self.observers {
            o.on_monitor(sample)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use polydem_core::Vec3;

    fn frame_of<'a>(
        ids: &'a [u64],
        ph: &'a [u32],
        d: &'a [f64],
        p: &'a [Vec3],
        v: &'a [Vec3],
    ) -> FrameView<'a> {
        FrameView {
            time: 0.25,
            step: 10,
            ids,
            phase: ph,
            diameter: d,
            position: p,
            velocity: v,
            angular_velocity: None,
            walls: &[],
        }
    }

    #[test]
    fn histogram_csv_rows_sum_to_the_phase_counts_with_expected_counts() {
        let dir = std::env::temp_dir().join(format!("polydem-record-obs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("h.csv");
        // Uniform on [1, 2] mm: P(bin) = width / 1 mm exactly.
        let specs = vec![
            HistSpec {
                phase: 1,
                lo: 1e-3,
                hi: 2e-3,
                bins: 4,
                probability: Some(Box::new(|a, b| (b - a) / 1e-3)),
            },
            HistSpec {
                phase: 2,
                lo: 1e-3,
                hi: 2e-3,
                bins: 2,
                probability: None,
            },
        ];
        let mut h = HistogramCsv::create(&path, specs).unwrap();
        let ids = [0, 1, 2, 3, 4];
        let ph = [1, 1, 2, 1, 1];
        let d = [1.1e-3, 1.3e-3, 1.5e-3, 1.9e-3, 2.5e-3];
        let p = [Vec3::zeros(); 5];
        h.on_frame(&frame_of(&ids, &ph, &d, &p, &p)).unwrap();
        drop(h);
        let text = std::fs::read_to_string(&path).unwrap();
        let rows: Vec<Vec<&str>> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect())
            .collect();
        assert_eq!(text.lines().next().unwrap(), HIST_HEADER);
        let sum = |phase: &str| -> u64 {
            rows.iter()
                .filter(|r| r[1] == phase)
                .map(|r| r[4].parse::<u64>().unwrap())
                .sum()
        };
        assert_eq!((sum("1"), sum("2")), (4, 1));
        // Phase 1: 4 bins + an overflow row for 2.5 mm; expected = 4 × 0.25 = 1.0 per bin.
        let p1: Vec<&Vec<&str>> = rows.iter().filter(|r| r[1] == "1").collect();
        assert_eq!(p1.len(), 5);
        assert_eq!(p1[0][5].parse::<f64>().unwrap(), 1.0);
        assert!(rows.iter().all(|r| r[0] == "0.25"));
        assert!(rows.iter().filter(|r| r[1] == "2").all(|r| r[5].is_empty()));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn snapshots_round_trip_through_the_particles_csv() {
        let dir = std::env::temp_dir().join(format!("polydem-record-snap-{}", std::process::id()));
        let mut s = SnapshotCsv::create(&dir).unwrap();
        let ids = [7, 9];
        let ph = [1, 2];
        let d = [1e-3, 2e-3];
        let p = [Vec3::new(0.1, 0.2, 0.3), Vec3::new(-1.0, 0.5, 1.0 / 3.0)];
        let v = [Vec3::new(1.0, 0.0, -2.0), Vec3::zeros()];
        s.on_frame(&frame_of(&ids, &ph, &d, &p, &v)).unwrap();
        s.on_frame(&frame_of(&ids, &ph, &d, &p, &v)).unwrap();
        assert_eq!(s.frames(), 2);
        let t = ParticleTable::read_csv(File::open(dir.join("frame_00001.csv")).unwrap(), "snap")
            .unwrap();
        assert_eq!(t.id, vec![7, 9]);
        assert_eq!(t.z[1], 1.0 / 3.0, "floats round-trip bit for bit");
        assert_eq!(t.vz[0], -2.0);
        let idx = std::fs::read_to_string(dir.join("frames.csv")).unwrap();
        assert_eq!(idx.lines().nth(2).unwrap(), "1,0.25,10,2,frame_00001.csv");
        std::fs::remove_dir_all(&dir).ok();
    }
}
