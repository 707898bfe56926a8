//! Outputs of the polydem stages.
//!
//! - [`Recording`]: a Rerun `.rrd` file (Rerun 0.36). Everything is logged to a file sink,
//!   flushed at every [`Recording::flush`] and when dropped, so a run cut short still
//!   leaves a valid recording up to its last flush. Layout (design.md §4): timelines `step`
//!   (sequence) and `sim_time` (duration, s); `world/geometry/<name>` static meshes;
//!   `world/particles` points; `stats/<name>` scalars; `histograms/…` bar charts; stage
//!   namespaces `psd/…`, `seed/…`. Every path is spelled once, in [`entity`].
//! - CSV histograms live in `polydem_core::histogram`; this crate logs them to Rerun too.
//!
//! - Each stage's recording carries a default layout (a Rerun blueprint, [`layout`]) and a
//!   recording name (`dem-run`: the scene's title), through [`Recording::create_with`].
//!
//! Recordings carry Rerun's own chunk ids and wall-clock log times, so two runs with the
//! same seed give recordings with the same logged data but not byte-identical files.

pub mod entity;
pub mod layout;
pub mod monitor;
pub mod observer;
pub mod vtk;

use std::fs::File;
use std::path::{Path, PathBuf};

use polydem_core::{Histogram, MeshData};

/// Errors writing a recording.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The recording could not be created.
    #[error("cannot create recording {path}: {msg}")]
    Create {
        /// Target path.
        path: PathBuf,
        /// Rerun's message.
        msg: String,
    },
    /// Logging failed.
    #[error("recording {path}: {msg}")]
    Log {
        /// Target path.
        path: PathBuf,
        /// Rerun's message.
        msg: String,
    },
}

/// A Rerun recording written to an `.rrd` file.
///
/// A new recording goes through Rerun's file sink: one stream, its footer (the chunk index)
/// written when the recording is dropped. A recording continued after a restart
/// ([`Recording::resume`]) appends a second stream of the same recording id to the file,
/// encoded here message by message at each flush, without a footer (Rerun's footer check
/// accepts one index per recording, which the first stream may already hold or, killed,
/// lack); Rerun reads the concatenated streams as one recording.
pub struct Recording {
    rec: rerun::RecordingStream,
    continued: Option<Continued>,
    path: PathBuf,
}

/// The second stream of a continued recording.
struct Continued {
    storage: rerun::sink::MemorySinkStorage,
    out: std::sync::Mutex<Encoder>,
}

type Encoder = rerun::external::re_log_encoding::Encoder<std::io::BufWriter<File>>;

/// Colour ramp (viridis-like, 5 stops) for a value in [0, 1], as RGBA.
pub fn ramp(t: f64) -> [u8; 4] {
    const STOPS: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * 4.0;
    let i = (x.floor() as usize).min(3);
    let f = x - i as f64;
    let c = |k: usize| (STOPS[i][k] + f * (STOPS[i + 1][k] - STOPS[i][k])).round() as u8;
    [c(0), c(1), c(2), 255]
}

impl Recording {
    /// Create `path` for application `app_id` (e.g. `polydem-psd-sample`), without a name
    /// or a layout (the viewer then shows its automatic layout).
    pub fn create(path: &Path, app_id: &'static str) -> Result<Self, RecordError> {
        Self::open(
            path,
            rerun::RecordingStreamBuilder::new(app_id).send_properties(false),
            None,
        )
    }

    /// Create `path` for application `app_id`, named `name` (the viewer's recording list and
    /// title show it), with `layout` as the blueprint the viewer opens on.
    pub fn create_with(
        path: &Path,
        app_id: &'static str,
        name: &str,
        layout: &layout::Layout,
    ) -> Result<Self, RecordError> {
        Self::open(
            path,
            rerun::RecordingStreamBuilder::new(app_id)
                .recording_name(name)
                .with_blueprint(layout.blueprint()),
            None,
        )
    }

    /// Continue recording `id` of application `app_id` in `path` after its first `len` bytes
    /// (a restart from a checkpoint taken when the file held `len` bytes: what a killed run
    /// wrote after it is cut off). Name and layout are already in the file.
    pub fn resume(
        path: &Path,
        app_id: &'static str,
        id: &str,
        len: u64,
    ) -> Result<Self, RecordError> {
        Self::open(
            path,
            rerun::RecordingStreamBuilder::new(app_id).recording_id(id.to_owned()),
            Some(len),
        )
    }

    /// The recording id (to continue it with [`Recording::resume`]).
    pub fn recording_id(&self) -> String {
        self.rec
            .store_info()
            .map(|i| i.store_id.recording_id().as_str().to_owned())
            .unwrap_or_default()
    }

    /// Bytes in the file after the last flush (where a restart cuts it back to): each
    /// flush waits until the file holds everything logged before it.
    pub fn bytes_flushed(&self) -> u64 {
        std::fs::metadata(&self.path).map_or(0, |m| m.len())
    }

    fn open(
        path: &Path,
        builder: rerun::RecordingStreamBuilder,
        resume: Option<u64>,
    ) -> Result<Self, RecordError> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty())
            && !dir.exists()
        {
            return Err(RecordError::Create {
                path: path.to_owned(),
                msg: format!("directory {} does not exist", dir.display()),
            });
        }
        let err = |e: &dyn std::fmt::Display| RecordError::Create {
            path: path.to_owned(),
            msg: e.to_string(),
        };
        let Some(len) = resume else {
            return Ok(Recording {
                rec: builder.save(path).map_err(|e| err(&e))?,
                continued: None,
                path: path.to_owned(),
            });
        };
        let file = observer::continue_file(path, len).map_err(|e| err(&e))?;
        let (rec, storage) = builder.memory().map_err(|e| err(&e))?;
        let mut enc = Encoder::new_eager(
            rerun::external::re_build_info::CrateVersion::LOCAL,
            rerun::external::re_log_encoding::EncodingOptions::PROTOBUF_COMPRESSED,
            std::io::BufWriter::new(file),
        )
        .map_err(|e| err(&e))?;
        enc.do_not_emit_footer();
        let r = Recording {
            rec,
            continued: Some(Continued {
                storage,
                out: std::sync::Mutex::new(enc),
            }),
            path: path.to_owned(),
        };
        r.flush()?;
        Ok(r)
    }

    fn log_err(&self, e: impl std::fmt::Display) -> RecordError {
        RecordError::Log {
            path: self.path.clone(),
            msg: e.to_string(),
        }
    }

    /// The path written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The underlying stream, for callers that log their own archetypes.
    pub fn stream(&self) -> &rerun::RecordingStream {
        &self.rec
    }

    /// Set the current time: `step` on the sequence timeline, `sim_time` in seconds.
    pub fn set_time(&self, step: i64, sim_time: Option<f64>) {
        self.rec.set_time_sequence("step", step);
        if let Some(t) = sim_time {
            self.rec.set_duration_secs("sim_time", t);
        }
    }

    /// A static text document (markdown), e.g. the effective scene or the PSD summary.
    pub fn log_text(&self, entity: &str, markdown: &str) -> Result<(), RecordError> {
        self.rec
            .log_static(
                entity,
                &rerun::TextDocument::new(markdown).with_media_type(rerun::MediaType::markdown()),
            )
            .map_err(|e| self.log_err(e))
    }

    /// A static triangle mesh.
    pub fn log_mesh(
        &self,
        entity: &str,
        mesh: &MeshData,
        rgba: [u8; 4],
    ) -> Result<(), RecordError> {
        let pos: Vec<[f32; 3]> = mesh
            .vertices
            .iter()
            .map(|v| [v[0] as f32, v[1] as f32, v[2] as f32])
            .collect();
        let tri: Vec<[u32; 3]> = mesh.triangles.clone();
        self.rec
            .log_static(
                entity,
                &rerun::Mesh3D::new(pos)
                    .with_triangle_indices(tri)
                    .with_albedo_factor(rerun::Rgba32::from_unmultiplied_rgba(
                        rgba[0], rgba[1], rgba[2], rgba[3],
                    )),
            )
            .map_err(|e| self.log_err(e))
    }

    /// Where a logged entity (a wall mesh) stands now: a point X of it is drawn at
    /// `rotation · X + translation` (`rotation` row-major).
    pub fn log_transform(
        &self,
        entity: &str,
        rotation: &[[f64; 3]; 3],
        translation: [f64; 3],
    ) -> Result<(), RecordError> {
        let col = |j: usize| {
            rerun::datatypes::Vec3D([
                rotation[0][j] as f32,
                rotation[1][j] as f32,
                rotation[2][j] as f32,
            ])
        };
        let m = rerun::datatypes::Mat3x3::from([col(0), col(1), col(2)]);
        self.rec
            .log(
                entity,
                &rerun::Transform3D::from_translation_mat3x3(translation.map(|x| x as f32), m),
            )
            .map_err(|e| self.log_err(e))
    }

    /// Spheres as points: positions (m), radii (m), colour by diameter over [d_lo, d_hi],
    /// class id = phase.
    pub fn log_particles(
        &self,
        entity: &str,
        pos: &[[f64; 3]],
        d: &[f64],
        phase: &[u32],
        d_range: (f64, f64),
    ) -> Result<(), RecordError> {
        let span = (d_range.1 - d_range.0).max(f64::MIN_POSITIVE);
        let p: Vec<[f32; 3]> = pos
            .iter()
            .map(|v| [v[0] as f32, v[1] as f32, v[2] as f32])
            .collect();
        let radii: Vec<f32> = d.iter().map(|&x| (0.5 * x) as f32).collect();
        let colors: Vec<rerun::Color> = d
            .iter()
            .map(|&x| {
                let c = ramp((x - d_range.0) / span);
                rerun::Color::from_unmultiplied_rgba(c[0], c[1], c[2], c[3])
            })
            .collect();
        let class: Vec<u16> = phase
            .iter()
            .map(|&m| m.min(u32::from(u16::MAX)) as u16)
            .collect();
        self.rec
            .log(
                entity,
                &rerun::Points3D::new(p)
                    .with_radii(radii)
                    .with_colors(colors)
                    .with_class_ids(class),
            )
            .map_err(|e| self.log_err(e))
    }

    /// One scalar at the current time.
    pub fn log_scalar(&self, entity: &str, value: f64) -> Result<(), RecordError> {
        self.rec
            .log(entity, &rerun::Scalars::single(value))
            .map_err(|e| self.log_err(e))
    }

    /// A histogram as a bar chart: bar heights are counts, the abscissa the bin centres in
    /// millimetres, widths the bin widths in millimetres.
    pub fn log_histogram(&self, entity: &str, h: &Histogram) -> Result<(), RecordError> {
        let counts: Vec<f64> = h.counts.iter().map(|&c| c as f64).collect();
        self.log_bars(entity, h, &counts, [70, 130, 180, 255])
    }

    /// Bars over the bins of `h` with the given heights (e.g. the exact expected counts).
    pub fn log_bars(
        &self,
        entity: &str,
        h: &Histogram,
        heights: &[f64],
        rgba: [u8; 4],
    ) -> Result<(), RecordError> {
        let centres: Vec<f64> = (0..h.bins())
            .map(|j| {
                let (a, b) = h.edges(j);
                0.5 * (a + b) * 1e3
            })
            .collect();
        let widths: Vec<f32> = (0..h.bins())
            .map(|j| {
                let (a, b) = h.edges(j);
                ((b - a) * 1e3) as f32
            })
            .collect();
        self.rec
            .log(
                entity,
                &rerun::BarChart::new(heights.to_vec())
                    .with_abscissa(centres)
                    .with_widths(widths)
                    .with_color(rerun::Color::from_unmultiplied_rgba(
                        rgba[0], rgba[1], rgba[2], rgba[3],
                    )),
            )
            .map_err(|e| self.log_err(e))
    }

    /// A 2-D polyline (e.g. an exact pdf), x and y in the caller's units.
    pub fn log_curve(
        &self,
        entity: &str,
        xy: &[[f64; 2]],
        rgba: [u8; 4],
    ) -> Result<(), RecordError> {
        let strip: Vec<[f32; 2]> = xy.iter().map(|p| [p[0] as f32, p[1] as f32]).collect();
        self.rec
            .log(
                entity,
                &rerun::LineStrips2D::new([strip]).with_colors([
                    rerun::Color::from_unmultiplied_rgba(rgba[0], rgba[1], rgba[2], rgba[3]),
                ]),
            )
            .map_err(|e| self.log_err(e))
    }

    /// Flush everything logged so far to the file.
    pub fn flush(&self) -> Result<(), RecordError> {
        self.rec.flush_blocking().map_err(|e| self.log_err(e))?;
        let Some(c) = &self.continued else {
            return Ok(());
        };
        let mut out = c
            .out
            .lock()
            .map_err(|_| self.log_err("a writer panicked"))?;
        for msg in c.storage.take() {
            out.append(&msg).map_err(|e| self.log_err(e))?;
        }
        out.flush_blocking().map_err(|e| self.log_err(e))?;
        Ok(())
    }
}

impl Drop for Recording {
    fn drop(&mut self) {
        self.flush().ok();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_ends() {
        assert_eq!(ramp(0.0), [68, 1, 84, 255]);
        assert_eq!(ramp(1.0), [253, 231, 37, 255]);
        assert_eq!(ramp(f64::NAN), ramp(0.0));
    }
}
