//! The particle table: a struct of arrays, read from and written to the particles CSV
//! (`id,phase,d,x,y,z,vx,vy,vz` plus `wx,wy,wz` when present; design.md §2).

use std::io::{Read, Write};

use crate::csv_schema::{self, CsvError, PARTICLE_COLUMNS, SPIN_COLUMNS};
use crate::stats::SampleStats;

/// Particles as a struct of arrays. All columns have the same length.
///
/// Ids are stable global ids (they survive reordering and, later, domain decomposition).
/// Columns the table does not know are kept as text in [`ParticleTable::extra`] and written
/// back unchanged.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ParticleTable {
    /// Stable global id.
    pub id: Vec<u64>,
    /// Phase index (1-based, as MFiX numbers solids phases).
    pub phase: Vec<u32>,
    /// Diameter, m.
    pub d: Vec<f64>,
    /// Position, m.
    pub x: Vec<f64>,
    /// Position, m.
    pub y: Vec<f64>,
    /// Position, m.
    pub z: Vec<f64>,
    /// Velocity, m/s.
    pub vx: Vec<f64>,
    /// Velocity, m/s.
    pub vy: Vec<f64>,
    /// Velocity, m/s.
    pub vz: Vec<f64>,
    /// Angular velocity, rad/s, when the table carries it.
    pub spin: Option<[Vec<f64>; 3]>,
    /// Unknown columns carried through: names, and per row the values in that order.
    pub extra: ExtraColumns,
}

/// Columns carried through untouched.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ExtraColumns {
    /// Column names.
    pub names: Vec<String>,
    /// One entry per row, each with one value per name.
    pub rows: Vec<Vec<String>>,
}

impl ParticleTable {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// True when the table holds no particle.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// The diameters of phase `phase`, in table order, as [`SampleStats`]; None when the
    /// phase has no particle.
    pub fn diameter_stats(&self, phase: u32) -> Option<SampleStats> {
        let ds: Vec<f64> = self
            .d
            .iter()
            .zip(&self.phase)
            .filter(|(_, p)| **p == phase)
            .map(|(d, _)| *d)
            .collect();
        SampleStats::of(&ds)
    }

    /// Append one particle at rest.
    pub fn push(&mut self, id: u64, phase: u32, d: f64, pos: [f64; 3]) {
        self.push_moving(id, phase, d, pos, [0.0; 3]);
    }

    /// Append one particle with a velocity.
    pub fn push_moving(&mut self, id: u64, phase: u32, d: f64, pos: [f64; 3], vel: [f64; 3]) {
        self.id.push(id);
        self.phase.push(phase);
        self.d.push(d);
        self.x.push(pos[0]);
        self.y.push(pos[1]);
        self.z.push(pos[2]);
        self.vx.push(vel[0]);
        self.vy.push(vel[1]);
        self.vz.push(vel[2]);
        if let Some(s) = &mut self.spin {
            for c in s.iter_mut() {
                c.push(0.0);
            }
        }
        if !self.extra.names.is_empty() {
            self.extra
                .rows
                .push(vec![String::new(); self.extra.names.len()]);
        }
    }

    /// Position of particle `i`.
    pub fn pos(&self, i: usize) -> [f64; 3] {
        [self.x[i], self.y[i], self.z[i]]
    }

    /// The rows `keep` marks, in order (extra columns and spins kept).
    pub fn select(&self, keep: &[bool]) -> ParticleTable {
        let pick = |v: &Vec<f64>| -> Vec<f64> {
            v.iter()
                .zip(keep)
                .filter(|(_, k)| **k)
                .map(|(x, _)| *x)
                .collect()
        };
        ParticleTable {
            id: self
                .id
                .iter()
                .zip(keep)
                .filter(|(_, k)| **k)
                .map(|(x, _)| *x)
                .collect(),
            phase: self
                .phase
                .iter()
                .zip(keep)
                .filter(|(_, k)| **k)
                .map(|(x, _)| *x)
                .collect(),
            d: pick(&self.d),
            x: pick(&self.x),
            y: pick(&self.y),
            z: pick(&self.z),
            vx: pick(&self.vx),
            vy: pick(&self.vy),
            vz: pick(&self.vz),
            spin: self
                .spin
                .as_ref()
                .map(|s| [pick(&s[0]), pick(&s[1]), pick(&s[2])]),
            extra: ExtraColumns {
                names: self.extra.names.clone(),
                rows: if self.extra.rows.len() == keep.len() {
                    self.extra
                        .rows
                        .iter()
                        .zip(keep)
                        .filter(|(_, k)| **k)
                        .map(|(r, _)| r.clone())
                        .collect()
                } else {
                    Vec::new()
                },
            },
        }
    }

    /// Append all particles of `other` (which must have the same extra columns, or none).
    pub fn extend(&mut self, other: &ParticleTable) {
        self.id.extend_from_slice(&other.id);
        self.phase.extend_from_slice(&other.phase);
        self.d.extend_from_slice(&other.d);
        self.x.extend_from_slice(&other.x);
        self.y.extend_from_slice(&other.y);
        self.z.extend_from_slice(&other.z);
        self.vx.extend_from_slice(&other.vx);
        self.vy.extend_from_slice(&other.vy);
        self.vz.extend_from_slice(&other.vz);
        match (&mut self.spin, &other.spin) {
            (Some(a), Some(b)) => {
                for k in 0..3 {
                    a[k].extend_from_slice(&b[k]);
                }
            }
            (Some(a), None) => {
                for c in a.iter_mut() {
                    c.extend(std::iter::repeat_n(0.0, other.len()));
                }
            }
            (None, Some(_)) | (None, None) => {}
        }
        if self.extra.names == other.extra.names {
            self.extra.rows.extend(other.extra.rows.iter().cloned());
        }
    }

    /// Write the table as CSV (header included).
    pub fn write_csv<W: Write>(&self, mut w: W) -> std::io::Result<()> {
        let mut out = Vec::with_capacity(64 + self.len() * 160);
        let mut header: Vec<&str> = PARTICLE_COLUMNS.to_vec();
        if self.spin.is_some() {
            header.extend(SPIN_COLUMNS);
        }
        header.extend(self.extra.names.iter().map(String::as_str));
        out.extend_from_slice(header.join(",").as_bytes());
        out.push(b'\n');
        for i in 0..self.len() {
            out.extend_from_slice(self.id[i].to_string().as_bytes());
            out.push(b',');
            out.extend_from_slice(self.phase[i].to_string().as_bytes());
            for col in [
                &self.d, &self.x, &self.y, &self.z, &self.vx, &self.vy, &self.vz,
            ] {
                out.push(b',');
                csv_schema::push_f64(&mut out, col[i]);
            }
            if let Some(s) = &self.spin {
                for c in s {
                    out.push(b',');
                    csv_schema::push_f64(&mut out, c[i]);
                }
            }
            if let Some(row) = self.extra.rows.get(i) {
                for v in row {
                    out.push(b',');
                    out.extend_from_slice(v.as_bytes());
                }
            }
            out.push(b'\n');
            if out.len() > 1 << 20 {
                w.write_all(&out)?;
                out.clear();
            }
        }
        w.write_all(&out)?;
        w.flush()
    }

    /// Read a particles CSV. Columns are found by name; `id`, `phase`, `d`, `x`, `y`, `z`
    /// are required, velocities default to 0, spins are read when all three are present,
    /// and any other column is carried through.
    pub fn read_csv<R: Read>(r: R, source_name: &str) -> Result<Self, CsvError> {
        let mut rdr = csv::ReaderBuilder::new()
            .has_headers(true)
            .flexible(true)
            .from_reader(r);
        let io_err = |e: csv::Error| CsvError::Io {
            source_name: source_name.to_owned(),
            err: std::io::Error::other(e.to_string()),
        };
        let header: Vec<String> = rdr
            .headers()
            .map_err(io_err)?
            .iter()
            .map(|s| s.trim().to_owned())
            .collect();
        if header.is_empty() || (header.len() == 1 && header[0].is_empty()) {
            return Err(CsvError::Empty {
                source_name: source_name.to_owned(),
            });
        }
        let find = |name: &str| header.iter().position(|h| h == name);
        let need = |name: &str| {
            find(name).ok_or_else(|| CsvError::MissingColumn {
                source_name: source_name.to_owned(),
                line: 1,
                column: name.to_owned(),
                found: header.join(","),
            })
        };
        let (ci, cp, cd, cx, cy, cz) = (
            need("id")?,
            need("phase")?,
            need("d")?,
            need("x")?,
            need("y")?,
            need("z")?,
        );
        let (cvx, cvy, cvz) = (find("vx"), find("vy"), find("vz"));
        let spin_cols = match (find("wx"), find("wy"), find("wz")) {
            (Some(a), Some(b), Some(c)) => Some([a, b, c]),
            _ => None,
        };
        let known: Vec<usize> = [
            Some(ci),
            Some(cp),
            Some(cd),
            Some(cx),
            Some(cy),
            Some(cz),
            cvx,
            cvy,
            cvz,
        ]
        .into_iter()
        .flatten()
        .chain(spin_cols.into_iter().flatten())
        .collect();
        let extra_idx: Vec<usize> = (0..header.len()).filter(|i| !known.contains(i)).collect();
        let mut t = ParticleTable {
            spin: spin_cols.map(|_| [Vec::new(), Vec::new(), Vec::new()]),
            extra: ExtraColumns {
                names: extra_idx.iter().map(|&i| header[i].clone()).collect(),
                rows: Vec::new(),
            },
            ..Default::default()
        };
        for (k, rec) in rdr.records().enumerate() {
            let line = k as u64 + 2;
            let rec = rec.map_err(io_err)?;
            if rec.len() < header.len() {
                return Err(CsvError::ShortRow {
                    source_name: source_name.to_owned(),
                    line,
                    found: rec.len(),
                    expected: header.len(),
                });
            }
            let real = |c: usize| csv_schema::parse_real(source_name, line, &header[c], &rec[c]);
            let int = |c: usize| -> Result<u64, CsvError> {
                rec[c]
                    .trim()
                    .parse::<u64>()
                    .map_err(|_| CsvError::BadField {
                        source_name: source_name.to_owned(),
                        line,
                        column: header[c].clone(),
                        value: rec[c].to_owned(),
                        problem: "not a non-negative integer".to_owned(),
                    })
            };
            let phase = int(cp)?;
            let phase = u32::try_from(phase).map_err(|_| CsvError::BadField {
                source_name: source_name.to_owned(),
                line,
                column: "phase".to_owned(),
                value: rec[cp].to_owned(),
                problem: "phase index too large".to_owned(),
            })?;
            let d = real(cd)?;
            if d <= 0.0 {
                return Err(CsvError::BadField {
                    source_name: source_name.to_owned(),
                    line,
                    column: "d".to_owned(),
                    value: rec[cd].to_owned(),
                    problem: "a diameter must be > 0".to_owned(),
                });
            }
            let opt = |c: Option<usize>| c.map(real).transpose().map(|v| v.unwrap_or(0.0));
            t.id.push(int(ci)?);
            t.phase.push(phase);
            t.d.push(d);
            t.x.push(real(cx)?);
            t.y.push(real(cy)?);
            t.z.push(real(cz)?);
            t.vx.push(opt(cvx)?);
            t.vy.push(opt(cvy)?);
            t.vz.push(opt(cvz)?);
            if let (Some(s), Some(cols)) = (&mut t.spin, spin_cols) {
                for k in 0..3 {
                    s[k].push(real(cols[k])?);
                }
            }
            if !extra_idx.is_empty() {
                t.extra
                    .rows
                    .push(extra_idx.iter().map(|&i| rec[i].to_owned()).collect());
            }
        }
        Ok(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trip_is_exact_and_keeps_unknown_columns() {
        let src = "id,phase,d,x,y,z,tag\n0,1,0.002,0.1,0.2,0.30000000000000004,a\n5,2,1e-7,0.0,-1.5,2.0,b\n";
        let t = ParticleTable::read_csv(src.as_bytes(), "p.csv").unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t.extra.names, vec!["tag".to_owned()]);
        let mut out = Vec::new();
        t.write_csv(&mut out).unwrap();
        let back = ParticleTable::read_csv(out.as_slice(), "p.csv").unwrap();
        assert_eq!(back, t);
        let text = String::from_utf8(out).unwrap();
        assert!(text.starts_with("id,phase,d,x,y,z,vx,vy,vz,tag\n"));
        assert!(text.contains("0,1,0.002,0.1,0.2,0.30000000000000004,0.0,0.0,0.0,a"));
    }

    #[test]
    fn diameter_stats_take_one_phase() {
        let mut t = ParticleTable::default();
        t.push(0, 1, 1e-3, [0.0; 3]);
        t.push(1, 2, 5e-3, [0.0; 3]);
        t.push(2, 1, 3e-3, [0.0; 3]);
        let s = t.diameter_stats(1).unwrap();
        assert_eq!((s.count, s.min, s.max), (2, 1e-3, 3e-3));
        assert_eq!(s.mean, (1e-3 + 3e-3) / 2.0);
        let s2 = t.diameter_stats(2).unwrap();
        assert_eq!((s2.count, s2.mean, s2.sd), (1, 5e-3, 0.0));
        assert_eq!(t.diameter_stats(3), None);
    }

    #[test]
    fn read_errors_name_line_and_column() {
        let e = ParticleTable::read_csv("id,phase,d,x,y\n".as_bytes(), "p.csv").unwrap_err();
        assert!(e.to_string().contains("no `z` column"), "{e}");
        let e = ParticleTable::read_csv(
            "id,phase,d,x,y,z\n0,1,0.002,0.1,zz,0.3\n".as_bytes(),
            "p.csv",
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "p.csv:2: field `y`: not a number (got \"zz\")"
        );
    }
}
