//! MFiX custom PSD files: reading with every rule checked, writing, and file naming.
//!
//! # Format
//! ```text
//! 51, 1                 line 1: row count n — also `51`, `51 1` or `nrows=51, nvar=1`
//! CDF                   line 2: PDF or CDF (any case)
//! !Diameter CDF         line 3: header, ignored
//! 2.9156e-4 0.0         lines 4 … n+3: `diameter value`, blank- or comma-separated
//! …
//! ```
//! # Rules (each breach is a [`PsdError::File`] naming file, line and rule)
//! - line 1 is a positive integer row count, optionally `nvar` = 1;
//! - exactly n data rows follow the header (blank lines are skipped; fewer or more rows
//!   are errors), each with exactly two finite numbers;
//! - diameters are ≥ 0 and non-decreasing (equal neighbours allowed, as MFiX: a point mass
//!   when the CDF jumps there); the last diameter is > 0;
//! - the first value is exactly 0 (it marks the lower bound), no value is negative;
//! - CDF: non-decreasing, and the last value is 1 within [`CDF_END_TOLERANCE`] (MFiX demands
//!   1e-15, which rejects files that are right to round-off); the table is then divided by
//!   its last value so it ends at exactly 1;
//! - PDF: MFiX's meaning — row j holds the probability of the bin (x_{j−1}, x_j], in any
//!   units (raw counts are fine): values are divided by their sum and accumulated. (MFiX's
//!   GUI instead integrates y·dx; the solver does not, and we follow the solver.) An
//!   all-zero PDF is an error (MFiX divides 0 by 0 and goes on).
//!
//! Within a bin the probability is spread uniformly in diameter, as MFiX samples it.

use std::fmt::Write as _;
use std::path::Path;

use crate::dist::{Psd, Shape, Table};
use crate::error::PsdError;

/// Allowed |1 − last CDF value|. Round-off of a 100-row table written with 6 significant
/// digits is ≤ 1e-6; we accept 1e-9 — a file that misses by more is a real mistake.
pub const CDF_END_TOLERANCE: f64 = 1e-9;

/// The most data rows MFiX can read (`max_rows`); larger files overflow its arrays.
pub const MFIX_MAX_ROWS: usize = 100;

/// Whether the second line says PDF or CDF.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TableKind {
    /// Probability per bin (ending at the row's diameter).
    Pdf,
    /// Cumulative probability at the row's diameter.
    Cdf,
}

/// A custom PSD file as read.
#[derive(Debug, Clone, PartialEq)]
pub struct CustomFile {
    /// The kind the file declared.
    pub kind: TableKind,
    /// The header line, as written.
    pub header: String,
    /// The number-basis table (CDF form, ending at exactly 1).
    pub table: Table,
}

fn ferr(file: &str, line: usize, rule: impl Into<String>) -> PsdError {
    PsdError::File {
        file: file.to_owned(),
        line,
        rule: rule.into(),
    }
}

/// Parse the text of a custom PSD file. `file` names it in errors.
pub fn parse_custom(text: &str, file: &str) -> Result<CustomFile, PsdError> {
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let Some((_, first)) = lines.next() else {
        return Err(ferr(
            file,
            0,
            "empty file; expected the row count on line 1 (e.g. `51, 1`)",
        ));
    };
    let nrows = parse_first_line(first).map_err(|why| ferr(file, 1, why))?;
    let Some((_, kind_line)) = lines.next() else {
        return Err(ferr(
            file,
            2,
            "missing line 2: the distribution type, PDF or CDF",
        ));
    };
    let kind = match kind_line.trim().to_ascii_uppercase().as_str() {
        "PDF" => TableKind::Pdf,
        "CDF" => TableKind::Cdf,
        other => {
            return Err(ferr(
                file,
                2,
                format!("distribution type must be PDF or CDF (got {other:?})"),
            ));
        }
    };
    let Some((_, header)) = lines.next() else {
        return Err(ferr(file, 3, "missing line 3: the header line"));
    };
    let mut x = Vec::with_capacity(nrows);
    let mut y = Vec::with_capacity(nrows);
    let mut rows_lines = Vec::with_capacity(nrows);
    for (ln, raw) in lines {
        if raw.trim().is_empty() {
            continue;
        }
        if x.len() == nrows {
            return Err(ferr(
                file,
                ln,
                format!("more data rows than the {nrows} that line 1 declares"),
            ));
        }
        let toks: Vec<&str> = raw
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|t| !t.is_empty())
            .collect();
        if toks.len() != 2 {
            return Err(ferr(
                file,
                ln,
                format!(
                    "a data row holds exactly 2 numbers, `diameter value` (found {})",
                    toks.len()
                ),
            ));
        }
        let num = |t: &str, what: &str| -> Result<f64, PsdError> {
            // Fortran exponent letters (1.0D-3) are accepted too.
            let v: f64 = t
                .replace(['d', 'D'], "e")
                .parse()
                .map_err(|_| ferr(file, ln, format!("{what} {t:?} is not a number")))?;
            if !v.is_finite() {
                return Err(ferr(file, ln, format!("{what} {t:?} is not finite")));
            }
            Ok(v)
        };
        x.push(num(toks[0], "diameter")?);
        y.push(num(toks[1], "value")?);
        rows_lines.push(ln);
    }
    if x.len() < nrows {
        let last = text.lines().count();
        return Err(ferr(
            file,
            last,
            format!(
                "line 1 declares {nrows} data rows but the file holds {}",
                x.len()
            ),
        ));
    }
    // Rules, in MFiX's order where it has one.
    if y[0] != 0.0 {
        return Err(ferr(
            file,
            rows_lines[0],
            format!(
                "the first PDF/CDF value must be 0 (it marks the lower diameter bound; got {})",
                y[0]
            ),
        ));
    }
    for j in 0..nrows {
        if x[j] < 0.0 {
            return Err(ferr(
                file,
                rows_lines[j],
                format!("diameter {} is negative", x[j]),
            ));
        }
        if j > 0 && x[j] < x[j - 1] {
            return Err(ferr(
                file,
                rows_lines[j],
                format!(
                    "diameters must be in increasing order ({} on line {} is followed by {})",
                    x[j - 1],
                    rows_lines[j - 1],
                    x[j]
                ),
            ));
        }
        if y[j] < 0.0 {
            return Err(ferr(
                file,
                rows_lines[j],
                format!("PDF/CDF values cannot be negative (got {})", y[j]),
            ));
        }
    }
    if x[nrows - 1] <= 0.0 {
        return Err(ferr(
            file,
            rows_lines[nrows - 1],
            "the largest diameter must be > 0",
        ));
    }
    let cdf = match kind {
        TableKind::Cdf => {
            for j in 1..nrows {
                if y[j] < y[j - 1] {
                    return Err(ferr(
                        file,
                        rows_lines[j],
                        format!(
                            "a CDF cannot decrease ({} on line {} is followed by {})",
                            y[j - 1],
                            rows_lines[j - 1],
                            y[j]
                        ),
                    ));
                }
            }
            let last = y[nrows - 1];
            if (1.0 - last).abs() > CDF_END_TOLERANCE {
                return Err(ferr(
                    file,
                    rows_lines[nrows - 1],
                    format!(
                        "the last CDF value must be 1 (within {CDF_END_TOLERANCE:e}); got {last}"
                    ),
                ));
            }
            let mut c: Vec<f64> = y.iter().map(|v| v / last).collect();
            c[nrows - 1] = 1.0;
            c
        }
        TableKind::Pdf => {
            let sum: f64 = y.iter().sum();
            if sum <= 0.0 {
                return Err(ferr(
                    file,
                    rows_lines[nrows - 1],
                    "the PDF values sum to 0: no probability anywhere",
                ));
            }
            let mut acc = 0.0;
            let mut c: Vec<f64> = y
                .iter()
                .map(|v| {
                    acc += v;
                    (acc / sum).min(1.0)
                })
                .collect();
            c[nrows - 1] = 1.0;
            c
        }
    };
    let table = Table::new(x, cdf, 0).map_err(|e| ferr(file, 0, e.to_string()))?;
    Ok(CustomFile {
        kind,
        header: header.to_owned(),
        table,
    })
}

fn parse_first_line(line: &str) -> Result<usize, String> {
    let msg = || {
        format!(
            "line 1 must give the row count as `51`, `51, 1` or `nrows=51, nvar=1` (got {:?})",
            line.trim()
        )
    };
    let toks: Vec<&str> = line
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|t| !t.is_empty())
        .collect();
    if toks.is_empty() || toks.len() > 2 {
        return Err(msg());
    }
    let value = |t: &str, key: &str| -> Option<String> {
        match t.split_once('=') {
            Some((k, v)) if k.trim().eq_ignore_ascii_case(key) => Some(v.trim().to_owned()),
            Some(_) => None,
            None => Some(t.to_owned()),
        }
    };
    let n: usize = value(toks[0], "nrows")
        .and_then(|v| v.parse().ok())
        .ok_or_else(msg)?;
    if n < 2 {
        return Err(format!("line 1: a table needs at least 2 rows (got {n})"));
    }
    if let Some(t) = toks.get(1) {
        let nvar: usize = value(t, "nvar")
            .and_then(|v| v.parse().ok())
            .ok_or_else(msg)?;
        if nvar != 1 {
            return Err(format!(
                "line 1: nvar must be 1 (one value per diameter), got {nvar}"
            ));
        }
    }
    Ok(n)
}

/// Read and check a custom PSD file.
pub fn read_custom(path: &Path) -> Result<CustomFile, PsdError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| ferr(&name, 0, format!("cannot read the file: {e}")))?;
    parse_custom(&text, &name)
}

/// Write a table in MFiX's format as a CDF (`n, 1` / `CDF` / header / rows). Values are
/// written in the shortest form that reads back bit-identically, so
/// `parse_custom(write_custom(t))` returns `t` exactly. MFiX's solver reads the `51, 1`
/// form of line 1 (not `nrows=…`), so that is what is written.
pub fn write_custom(table: &Table, header: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{}, 1", table.x.len());
    s.push_str("CDF\n");
    let h = header.lines().next().unwrap_or("").trim();
    let _ = writeln!(s, "{}", if h.is_empty() { "!Diameter(m) CDF" } else { h });
    let mut bx = ryu::Buffer::new();
    let mut by = ryu::Buffer::new();
    for (x, f) in table.x.iter().zip(&table.cdf) {
        let _ = writeln!(s, "{} {}", bx.format(*x), by.format(*f));
    }
    s
}

/// A table of at most `rows` rows (≤ [`MFIX_MAX_ROWS`] for MFiX) that MFiX samples as
/// closely as possible to `psd`: rows at equal steps of probability (so each bin carries
/// the same number fraction) merged with equal steps in diameter, the CDF exact at every
/// row. Exact for custom tables with uniform bins that already fit.
pub fn to_mfix_table(psd: &Psd, rows: usize) -> Result<Table, PsdError> {
    let rows = rows.clamp(2, MFIX_MAX_ROWS.max(2));
    if let Shape::Tabulated(t) = psd.shape()
        && t.w == 0
        && t.x.len() <= rows
    {
        return Ok(t.clone());
    }
    if let Shape::Mono { d } = psd.shape() {
        // A point mass: a zero-width bin at d.
        return Table::new(vec![*d, *d], vec![0.0, 1.0], 0);
    }
    let half = rows / 2;
    let mut x: Vec<f64> = (0..=half)
        .map(|i| psd.quantile(i as f64 / half as f64))
        .collect();
    let rest = rows - x.len();
    let (a, b) = (psd.min(), psd.max());
    for i in 1..=rest {
        x.push(a + (b - a) * i as f64 / (rest + 1) as f64);
    }
    x.push(a);
    x.push(b);
    x.sort_by(f64::total_cmp);
    x.dedup_by(|p, q| (*p - *q).abs() <= 1e-12 * b);
    x.truncate(rows);
    if let Some(last) = x.last_mut() {
        *last = b;
    }
    let mut cdf: Vec<f64> = x.iter().map(|&d| psd.cdf(d)).collect();
    let n = cdf.len();
    cdf[0] = 0.0;
    cdf[n - 1] = 1.0;
    for j in 1..n {
        cdf[j] = cdf[j].max(cdf[j - 1]);
    }
    Table::new(x, cdf, 0)
}

/// Initial condition or boundary condition, as in MFiX's PSD file names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Region {
    /// `IC_PSD_…`: lattice seeding of an initial-condition region.
    Ic,
    /// `BC_PSD_…`: a mass inlet.
    Bc,
}

/// An MFiX custom PSD file name: `IC_PSD_<id>_<phase>.txt`, both 4-digit zero-padded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PsdFileName {
    /// IC or BC.
    pub region: Region,
    /// IC/BC index (1..=9999).
    pub id: u32,
    /// Solids phase index (1..=9999).
    pub phase: u32,
}

impl PsdFileName {
    /// Parse a file name (not a path).
    pub fn parse(name: &str) -> Result<Self, PsdError> {
        let bad = |why| PsdError::BadFileName {
            name: name.to_owned(),
            why,
        };
        let region = if let Some(r) = name.strip_prefix("IC_PSD_") {
            (Region::Ic, r)
        } else if let Some(r) = name.strip_prefix("BC_PSD_") {
            (Region::Bc, r)
        } else {
            return Err(bad("must start with IC_PSD_ or BC_PSD_"));
        };
        let rest = region
            .1
            .strip_suffix(".txt")
            .ok_or_else(|| bad("must end with .txt"))?;
        let (id, phase) = rest
            .split_once('_')
            .ok_or_else(|| bad("needs <id>_<phase>"))?;
        let four = |s: &str| -> Result<u32, PsdError> {
            if s.len() != 4 || !s.bytes().all(|b| b.is_ascii_digit()) {
                return Err(bad("id and phase are exactly 4 digits each"));
            }
            let v: u32 = s
                .parse()
                .map_err(|_| bad("id and phase are exactly 4 digits each"))?;
            if v == 0 {
                return Err(bad("id and phase start at 1"));
            }
            Ok(v)
        };
        Ok(PsdFileName {
            region: region.0,
            id: four(id)?,
            phase: four(phase)?,
        })
    }

    /// A name for IC/BC `id` and `phase` (both 1..=9999).
    pub fn new(region: Region, id: u32, phase: u32) -> Result<Self, PsdError> {
        let n = PsdFileName { region, id, phase };
        if !(1..=9999).contains(&id) || !(1..=9999).contains(&phase) {
            return Err(PsdError::BadFileName {
                name: n.to_string(),
                why: "id and phase must be in 1..=9999",
            });
        }
        Ok(n)
    }
}

impl std::fmt::Display for PsdFileName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = match self.region {
            Region::Ic => "IC",
            Region::Bc => "BC",
        };
        write!(f, "{r}_PSD_{:04}_{:04}.txt", self.id, self.phase)
    }
}
