//! The CSV interchange between the binaries, in one place (design.md §2).
//!
//! - One header row, SI units, one row per item, columns found by name.
//! - Floats are written with the shortest representation that reads back bit-identically
//!   (`ryu`), which is always in float form (`0.0`, `0.002`, `1e-7`, never `0`), so polars
//!   infers a float column with default options.
//! - Every read error names the source, the line and the field.

use std::io::{BufRead, Write};

/// Diameter column written by `psd-sample` (metres).
pub const COL_D: &str = "d";
/// Particle columns written by `seed-lattice`, in order.
pub const PARTICLE_COLUMNS: [&str; 9] = ["id", "phase", "d", "x", "y", "z", "vx", "vy", "vz"];
/// Angular-velocity columns, written when present.
pub const SPIN_COLUMNS: [&str; 3] = ["wx", "wy", "wz"];

/// An error reading one of our CSV files.
#[derive(Debug, thiserror::Error)]
pub enum CsvError {
    /// The input could not be read.
    #[error("{source_name}: {err}")]
    Io {
        /// File name or `<stdin>`.
        source_name: String,
        /// The I/O error.
        err: std::io::Error,
    },
    /// A required column is missing from the header.
    #[error("{source_name}:{line}: no `{column}` column in the header (found: {found})")]
    MissingColumn {
        /// File name or `<stdin>`.
        source_name: String,
        /// 1-based line of the header.
        line: u64,
        /// The missing column.
        column: String,
        /// The header as found.
        found: String,
    },
    /// A field does not hold a valid number.
    #[error("{source_name}:{line}: field `{column}`: {problem} (got {value:?})")]
    BadField {
        /// File name or `<stdin>`.
        source_name: String,
        /// 1-based line.
        line: u64,
        /// Column name.
        column: String,
        /// The raw text.
        value: String,
        /// What is wrong with it.
        problem: String,
    },
    /// A row has fewer fields than the header.
    #[error("{source_name}:{line}: {found} fields, the header has {expected}")]
    ShortRow {
        /// File name or `<stdin>`.
        source_name: String,
        /// 1-based line.
        line: u64,
        /// Fields found.
        found: usize,
        /// Fields in the header.
        expected: usize,
    },
    /// The input is empty (no header).
    #[error("{source_name}: empty input, expected a header row")]
    Empty {
        /// File name or `<stdin>`.
        source_name: String,
    },
}

/// Append `x` to `out` in the shortest form that parses back to the same `f64`.
#[inline]
pub fn push_f64(out: &mut Vec<u8>, x: f64) {
    let mut buf = ryu::Buffer::new();
    out.extend_from_slice(buf.format(x).as_bytes());
}

/// Format `x` as [`push_f64`] does.
pub fn fmt_f64(x: f64) -> String {
    let mut buf = ryu::Buffer::new();
    buf.format(x).to_owned()
}

/// Write a stream of diameters as a one-column CSV (`d`), header included.
pub fn write_diameters<W: Write>(mut w: W, ds: &[f64]) -> std::io::Result<()> {
    let mut out = Vec::with_capacity(16 + ds.len() * 24);
    out.extend_from_slice(COL_D.as_bytes());
    out.push(b'\n');
    for &d in ds {
        push_f64(&mut out, d);
        out.push(b'\n');
    }
    w.write_all(&out)
}

/// Parse a real-valued field, naming line and column on failure. Rejects NaN and infinities.
pub fn parse_real(
    source_name: &str,
    line: u64,
    column: &str,
    value: &str,
) -> Result<f64, CsvError> {
    let bad = |problem: &str| CsvError::BadField {
        source_name: source_name.to_owned(),
        line,
        column: column.to_owned(),
        value: value.to_owned(),
        problem: problem.to_owned(),
    };
    let v: f64 = value.trim().parse().map_err(|_| bad("not a number"))?;
    if !v.is_finite() {
        return Err(bad("not a finite number"));
    }
    Ok(v)
}

/// Reads the `d` column of a CSV lazily, one row at a time, so an endless upstream stream
/// (`psd-sample --count 0`) can be consumed for as long as the reader needs.
///
/// Unknown columns are ignored. Each item is a diameter in metres, checked finite and > 0.
pub struct DiameterReader<R: BufRead> {
    source_name: String,
    inner: R,
    col: usize,
    ncols: usize,
    line: u64,
    buf: String,
}

impl<R: BufRead> DiameterReader<R> {
    /// Read the header of `inner` and locate column `d`.
    pub fn new(mut inner: R, source_name: &str) -> Result<Self, CsvError> {
        let mut buf = String::new();
        let n = inner.read_line(&mut buf).map_err(|err| CsvError::Io {
            source_name: source_name.to_owned(),
            err,
        })?;
        if n == 0 {
            return Err(CsvError::Empty {
                source_name: source_name.to_owned(),
            });
        }
        let header: Vec<&str> = buf.trim_end_matches(['\n', '\r']).split(',').collect();
        let col = header
            .iter()
            .position(|h| h.trim() == COL_D)
            .ok_or_else(|| CsvError::MissingColumn {
                source_name: source_name.to_owned(),
                line: 1,
                column: COL_D.to_owned(),
                found: header.join(","),
            })?;
        let ncols = header.len();
        Ok(Self {
            source_name: source_name.to_owned(),
            inner,
            col,
            ncols,
            line: 1,
            buf,
        })
    }

    /// Line number of the last row read (1 = header).
    pub fn line(&self) -> u64 {
        self.line
    }
}

impl<R: BufRead> Iterator for DiameterReader<R> {
    type Item = Result<f64, CsvError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            self.buf.clear();
            match self.inner.read_line(&mut self.buf) {
                Ok(0) => return None,
                Ok(_) => {}
                Err(err) => {
                    return Some(Err(CsvError::Io {
                        source_name: self.source_name.clone(),
                        err,
                    }));
                }
            }
            self.line += 1;
            let row = self.buf.trim_end_matches(['\n', '\r']);
            if row.trim().is_empty() {
                continue;
            }
            let mut fields = row.split(',');
            let Some(field) = fields.nth(self.col) else {
                return Some(Err(CsvError::ShortRow {
                    source_name: self.source_name.clone(),
                    line: self.line,
                    found: row.split(',').count(),
                    expected: self.ncols,
                }));
            };
            let d = match parse_real(&self.source_name, self.line, COL_D, field) {
                Ok(d) => d,
                Err(e) => return Some(Err(e)),
            };
            if d <= 0.0 {
                return Some(Err(CsvError::BadField {
                    source_name: self.source_name.clone(),
                    line: self.line,
                    column: COL_D.to_owned(),
                    value: field.to_owned(),
                    problem: "a diameter must be > 0".to_owned(),
                }));
            }
            return Some(Ok(d));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_round_trip_and_stay_float_form() {
        for x in [
            0.0,
            1.0,
            2e-3,
            1e-7,
            0.1 + 0.2,
            f64::MIN_POSITIVE,
            123456789.125,
        ] {
            let s = fmt_f64(x);
            assert!(
                s.contains('.') || s.contains('e'),
                "{s} is not in float form"
            );
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits());
        }
    }

    #[test]
    fn diameter_reader_names_line_and_field() {
        let data = "id,d,extra\n1,0.002,a\n2,abc,b\n";
        let mut r = DiameterReader::new(data.as_bytes(), "in.csv").unwrap();
        assert_eq!(r.next().unwrap().unwrap(), 0.002);
        let e = r.next().unwrap().unwrap_err().to_string();
        assert_eq!(e, "in.csv:3: field `d`: not a number (got \"abc\")");
        assert!(r.next().is_none());
    }

    #[test]
    fn diameter_reader_rejects_missing_column_and_nonpositive() {
        let e = DiameterReader::new("x,y\n1,2\n".as_bytes(), "<stdin>")
            .err()
            .unwrap();
        assert!(e.to_string().contains("no `d` column"), "{e}");
        let mut r = DiameterReader::new("d\n-1.0\n".as_bytes(), "f").unwrap();
        assert!(
            r.next()
                .unwrap()
                .unwrap_err()
                .to_string()
                .contains("must be > 0")
        );
        let mut r = DiameterReader::new("d\nNaN\n".as_bytes(), "f").unwrap();
        assert!(
            r.next()
                .unwrap()
                .unwrap_err()
                .to_string()
                .contains("finite")
        );
    }
}
