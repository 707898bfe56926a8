//! [`MonitorCsv`]: each monitor's samples as a CSV time series, one file per monitor named
//! after it (`<name>.csv`, as MFiX's `monitor_name`): a comment line saying what it
//! measures, a header `time,step,<variables>`, then one row per sample, flushed after each
//! (a run cut short leaves whole rows). An average over no particle is written `NaN`.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use polydem_core::csv_schema::push_f64;
use polydem_core::observer::{FrameView, MonitorSample, Observer, ObserverError};

use crate::observer::continue_file;

/// Monitor CSVs in one folder.
#[derive(Debug)]
pub struct MonitorCsv {
    dir: PathBuf,
    /// Per monitor index: its file and the bytes written.
    files: Vec<Option<(BufWriter<File>, u64, String)>>,
    buf: Vec<u8>,
}

impl MonitorCsv {
    /// Write into `dir` (created if missing); files are created at their first sample.
    ///
    /// # Errors
    /// When the folder cannot be created.
    pub fn create(dir: &Path) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        Ok(MonitorCsv {
            dir: dir.to_owned(),
            files: Vec::new(),
            buf: Vec::new(),
        })
    }

    /// Continue after a restart: monitor `k`'s file `names[k].0` is cut to its first
    /// `names[k].1` bytes (the rows after the checkpoint are written again).
    ///
    /// # Errors
    /// A file missing or shorter than the checkpoint says.
    pub fn resume(dir: &Path, files: &[(String, u64)]) -> std::io::Result<Self> {
        let mut out = Vec::new();
        for (name, len) in files {
            if *len == 0 {
                out.push(None);
                continue;
            }
            let f = continue_file(&dir.join(name), *len)?;
            out.push(Some((BufWriter::new(f), *len, name.clone())));
        }
        Ok(MonitorCsv {
            dir: dir.to_owned(),
            files: out,
            buf: Vec::new(),
        })
    }

    /// Per monitor: its file name and the bytes written so far (0: none yet).
    pub fn written(&self) -> Vec<(String, u64)> {
        self.files
            .iter()
            .map(|f| {
                f.as_ref()
                    .map_or((String::new(), 0), |f| (f.2.clone(), f.1))
            })
            .collect()
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }
}

impl Observer for MonitorCsv {
    fn on_frame(&mut self, _frame: &FrameView<'_>) -> Result<(), ObserverError> {
        Ok(())
    }

    fn on_monitor(&mut self, m: &MonitorSample<'_>) -> Result<(), ObserverError> {
        if self.files.len() <= m.index {
            self.files.resize_with(m.index + 1, || None);
        }
        self.buf.clear();
        if self.files[m.index].is_none() {
            let name = format!("{}.csv", m.name);
            let f = File::create(self.dir.join(&name))?;
            self.files[m.index] = Some((BufWriter::new(f), 0, name));
            self.buf
                .extend_from_slice(format!("# {}\ntime,step", m.description).as_bytes());
            for c in m.columns {
                self.buf.push(b',');
                self.buf.extend_from_slice(c.as_bytes());
            }
            self.buf.push(b'\n');
        }
        push_f64(&mut self.buf, m.time);
        self.buf
            .extend_from_slice(format!(",{}", m.step).as_bytes());
        for v in m.values {
            self.buf.push(b',');
            push_f64(&mut self.buf, *v);
        }
        self.buf.push(b'\n');
        let Some((w, n, _)) = self.files[m.index].as_mut() else {
            return Ok(());
        };
        w.write_all(&self.buf)?;
        w.flush()?;
        *n += self.buf.len() as u64;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_follow_the_header_and_a_restart_cuts_what_came_after() {
        let dir = std::env::temp_dir().join(format!("polydem-monitor-{}", std::process::id()));
        let cols = vec!["pmass".to_owned(), "vel_z".to_owned()];
        let put = |m: &mut MonitorCsv, k: u64, v: f64| {
            let values = [v, f64::NAN];
            m.on_monitor(&MonitorSample {
                index: 1,
                name: "orifice",
                description: "mass flow",
                time: k as f64 * 0.5,
                step: k,
                columns: &cols,
                values: &values,
            })
            .unwrap();
        };
        let mut m = MonitorCsv::create(&dir).unwrap();
        put(&mut m, 0, 1.5);
        let at = m.written();
        assert_eq!(at[0].1, 0);
        put(&mut m, 1, 2.0);
        drop(m);
        let text = std::fs::read_to_string(dir.join("orifice.csv")).unwrap();
        assert_eq!(
            text,
            "# mass flow\ntime,step,pmass,vel_z\n0.0,0,1.5,NaN\n0.5,1,2.0,NaN\n"
        );
        let mut r = MonitorCsv::resume(&dir, &at).unwrap();
        put(&mut r, 1, 3.0);
        drop(r);
        let text = std::fs::read_to_string(dir.join("orifice.csv")).unwrap();
        assert_eq!(
            text,
            "# mass flow\ntime,step,pmass,vel_z\n0.0,0,1.5,NaN\n0.5,1,3.0,NaN\n"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
