//! Checks of polydem outputs, reading them with polars (default CSV options, as a user's
//! notebook would).
//!
//! [`check_histograms`] reads a histogram CSV (design.md §5:
//! `time_s,phase,bin_lo_m,bin_hi_m,count[,expected,sum_d_m,sum_d2_m2]`) and, for each
//! (time, phase) group whose phase has a known distribution, checks:
//! 1. bins ascending and contiguous (each bin's upper edge is the next one's lower edge);
//! 2. counts sum to the expected particle count, when one is given;
//! 3. no count outside the distribution's bounds [min, max];
//! 4. sample mean and standard deviation (exact, from Σd and Σd²) within 4 standard errors
//!    of the exact truncated moments (SE of the mean σ/√N; of the variance √((μ₄ − σ⁴)/N));
//! 5. chi-square goodness of fit at α = 0.001: adjacent bins are merged from the left until
//!    each merged bin expects at least 5 particles (Cochran's rule; a short remainder joins
//!    the last merged bin), dof = merged bins − 1 (no parameter is estimated from the data).
//!
//! Every check is reported, pass or fail, in a readable report.

use std::fmt;
use std::path::Path;

use polars::prelude::*;
use polydem_psd::Psd;
use polydem_psd::special::chi2_sf;

pub mod study;

/// Significance level of the goodness-of-fit test.
pub const ALPHA: f64 = 0.001;
/// Standard errors allowed between sample and exact moments.
pub const MOMENT_SIGMAS: f64 = 4.0;
/// Minimum expected count of a merged chi-square bin.
pub const MIN_EXPECTED: f64 = 5.0;

/// Why the checker could not run (not a failed check: those are in the [`Report`]).
#[derive(Debug, thiserror::Error)]
pub enum CheckError {
    /// polars could not read the file.
    #[error("{file}: {msg}")]
    Read {
        /// File.
        file: String,
        /// polars' message.
        msg: String,
    },
    /// A required column is missing or has the wrong type.
    #[error("{file}: column `{column}`: {msg}")]
    Column {
        /// File.
        file: String,
        /// Column.
        column: String,
        /// What is wrong.
        msg: String,
    },
}

/// One check's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// Group it applies to, e.g. `t=0.05 phase=2`.
    pub group: String,
    /// Check name.
    pub name: &'static str,
    /// Passed?
    pub ok: bool,
    /// Numbers behind it.
    pub detail: String,
}

/// All checks of one file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Report {
    /// File checked.
    pub file: String,
    /// Checks in order.
    pub checks: Vec<Check>,
}

impl Report {
    /// True when every check passed (and there was at least one).
    pub fn passed(&self) -> bool {
        !self.checks.is_empty() && self.checks.iter().all(|c| c.ok)
    }

    /// The failed checks.
    pub fn failures(&self) -> impl Iterator<Item = &Check> {
        self.checks.iter().filter(|c| !c.ok)
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "histogram check of {}", self.file)?;
        for c in &self.checks {
            writeln!(
                f,
                "  [{}] {:<14} {:<26} {}",
                if c.ok { "ok" } else { "FAIL" },
                c.group,
                c.name,
                c.detail
            )?;
        }
        let failed = self.failures().count();
        writeln!(
            f,
            "{} checks, {} failed: {}",
            self.checks.len(),
            failed,
            if self.passed() { "PASS" } else { "FAIL" }
        )
    }
}

/// What to check against.
#[derive(Debug, Clone, Default)]
pub struct Expectations {
    /// Distribution per phase (phases without one get only the structural checks).
    pub psd: Vec<(u32, Psd)>,
    /// Expected total count per (phase), if known.
    pub count: Vec<(u32, u64)>,
}

struct Row {
    time: Option<f64>,
    phase: u32,
    lo: f64,
    hi: f64,
    count: u64,
    sum_d: Option<f64>,
    sum_d2: Option<f64>,
}

fn f64_col(
    df: &DataFrame,
    file: &str,
    name: &str,
    required: bool,
) -> Result<Option<Vec<Option<f64>>>, CheckError> {
    let col = match df.column(name) {
        Ok(c) => c,
        Err(_) if !required => return Ok(None),
        Err(_) => {
            return Err(CheckError::Column {
                file: file.into(),
                column: name.into(),
                msg: "missing".into(),
            });
        }
    };
    let cast = col
        .cast(&DataType::Float64)
        .map_err(|e| CheckError::Column {
            file: file.into(),
            column: name.into(),
            msg: e.to_string(),
        })?;
    let ca = cast.f64().map_err(|e| CheckError::Column {
        file: file.into(),
        column: name.into(),
        msg: e.to_string(),
    })?;
    Ok(Some(ca.to_vec()))
}

/// Read a histogram CSV with polars' default options.
fn read_rows(path: &Path) -> Result<Vec<Row>, CheckError> {
    let file = path.display().to_string();
    let df = CsvReadOptions::default()
        .try_into_reader_with_file_path(Some(path.to_path_buf()))
        .and_then(|r| r.finish())
        .map_err(|e| CheckError::Read {
            file: file.clone(),
            msg: e.to_string(),
        })?;
    let time = f64_col(&df, &file, "time_s", true)?.unwrap_or_default();
    let phase = f64_col(&df, &file, "phase", true)?.unwrap_or_default();
    let lo = f64_col(&df, &file, "bin_lo_m", true)?.unwrap_or_default();
    let hi = f64_col(&df, &file, "bin_hi_m", true)?.unwrap_or_default();
    let count = f64_col(&df, &file, "count", true)?.unwrap_or_default();
    let sd = f64_col(&df, &file, "sum_d_m", false)?;
    let sd2 = f64_col(&df, &file, "sum_d2_m2", false)?;
    let mut rows = Vec::with_capacity(df.height());
    for i in 0..df.height() {
        let need = |v: Option<f64>, c: &str| {
            v.ok_or_else(|| CheckError::Column {
                file: file.clone(),
                column: c.into(),
                msg: format!("empty on data row {}", i + 1),
            })
        };
        let c = need(count[i], "count")?;
        if c < 0.0 || c.fract() != 0.0 {
            return Err(CheckError::Column {
                file: file.clone(),
                column: "count".into(),
                msg: format!("row {}: {c} is not a count", i + 1),
            });
        }
        rows.push(Row {
            time: time[i],
            phase: need(phase[i], "phase")? as u32,
            lo: need(lo[i], "bin_lo_m")?,
            hi: need(hi[i], "bin_hi_m")?,
            count: c as u64,
            sum_d: sd.as_ref().and_then(|v| v[i]),
            sum_d2: sd2.as_ref().and_then(|v| v[i]),
        });
    }
    Ok(rows)
}

/// Check a histogram CSV against the expectations.
pub fn check_histograms(path: &Path, exp: &Expectations) -> Result<Report, CheckError> {
    let rows = read_rows(path)?;
    let mut report = Report {
        file: path.display().to_string(),
        checks: Vec::new(),
    };
    // Groups in file order.
    let mut keys: Vec<(Option<u64>, u32)> = Vec::new();
    for r in &rows {
        let k = (r.time.map(f64::to_bits), r.phase);
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    if keys.is_empty() {
        report.checks.push(Check {
            group: "-".into(),
            name: "non-empty",
            ok: false,
            detail: "no rows".into(),
        });
    }
    for key in keys {
        let g: Vec<&Row> = rows
            .iter()
            .filter(|r| (r.time.map(f64::to_bits), r.phase) == key)
            .collect();
        let group = match key.0 {
            Some(t) => format!("t={} phase={}", f64::from_bits(t), key.1),
            None => format!("phase={}", key.1),
        };
        check_group(&mut report, &group, key.1, &g, exp);
    }
    Ok(report)
}

fn check_group(report: &mut Report, group: &str, phase: u32, g: &[&Row], exp: &Expectations) {
    let mut push = |name, ok, detail: String| {
        report.checks.push(Check {
            group: group.to_owned(),
            name,
            ok,
            detail,
        })
    };
    // 1. Ascending, contiguous.
    let mut bad = None;
    for (i, r) in g.iter().enumerate() {
        if !(r.hi > r.lo) {
            bad = Some(format!(
                "bin {i}: [{}, {}] is empty or reversed",
                r.lo, r.hi
            ));
            break;
        }
        if i > 0 && r.lo != g[i - 1].hi {
            bad = Some(format!(
                "bin {i} starts at {} but bin {} ends at {}",
                r.lo,
                i - 1,
                g[i - 1].hi
            ));
            break;
        }
    }
    push(
        "bins contiguous",
        bad.is_none(),
        bad.unwrap_or_else(|| {
            format!(
                "{} bins from {} to {} m",
                g.len(),
                g[0].lo,
                g[g.len() - 1].hi
            )
        }),
    );
    let n: u64 = g.iter().map(|r| r.count).sum();
    // 2. Total count.
    if let Some((_, want)) = exp.count.iter().find(|(p, _)| *p == phase) {
        push(
            "count",
            n == *want,
            format!("sum of counts {n}, expected {want}"),
        );
    }
    let Some((_, psd)) = exp.psd.iter().find(|(p, _)| *p == phase) else {
        push(
            "distribution",
            true,
            format!("{n} particles; no distribution given, structural checks only"),
        );
        return;
    };
    // 3. Nothing outside [min, max] (an edge may differ from the bound by rounding only).
    let tol = 1e-12 * psd.max();
    let outside: u64 = g
        .iter()
        .filter(|r| r.count > 0 && (r.lo < psd.min() - tol || r.hi > psd.max() + tol))
        .map(|r| r.count)
        .sum();
    push(
        "within bounds",
        outside == 0,
        format!(
            "{outside} particles in bins outside [{}, {}] m",
            psd.min(),
            psd.max()
        ),
    );
    if n < 2 {
        push(
            "moments",
            true,
            format!("{n} particles: too few for statistics"),
        );
        return;
    }
    let nf = n as f64;
    // 4. Moments.
    let sums: Option<(f64, f64)> = g.iter().try_fold((0.0, 0.0), |acc, r| {
        Some((acc.0 + r.sum_d?, acc.1 + r.sum_d2?))
    });
    if let Some((s1, s2)) = sums {
        let mean = s1 / nf;
        let var = ((s2 - nf * mean * mean) / (nf - 1.0)).max(0.0);
        let (em, esd) = (psd.mean(), psd.stdev());
        let se_m = esd / nf.sqrt();
        let m1 = em;
        let mu4 = psd.raw_moment(4) - 4.0 * m1 * psd.raw_moment(3)
            + 6.0 * m1 * m1 * psd.raw_moment(2)
            - 3.0 * m1.powi(4);
        let se_v = ((mu4 - esd.powi(4)).max(0.0) / nf).sqrt();
        let zm = if se_m > 0.0 { (mean - em) / se_m } else { 0.0 };
        let zv = if se_v > 0.0 {
            (var - esd * esd) / se_v
        } else {
            0.0
        };
        push(
            "mean",
            zm.abs() <= MOMENT_SIGMAS,
            format!("sample {mean:.6e} m vs exact {em:.6e} m ({zm:+.2} SE)"),
        );
        push(
            "stdev",
            zv.abs() <= MOMENT_SIGMAS,
            format!(
                "sample {:.6e} m vs exact {esd:.6e} m ({zv:+.2} SE of the variance)",
                var.sqrt()
            ),
        );
    } else {
        push(
            "moments",
            true,
            "no sum_d_m/sum_d2_m2 columns: moments not checkable".into(),
        );
    }
    // 5. Chi-square with merging.
    if psd.max() == psd.min() {
        return;
    }
    let mut merged: Vec<(f64, f64)> = Vec::new(); // (observed, expected)
    let (mut o, mut e) = (0.0, 0.0);
    for r in g {
        o += r.count as f64;
        e += nf * psd.prob(r.lo, r.hi);
        if e >= MIN_EXPECTED {
            merged.push((o, e));
            o = 0.0;
            e = 0.0;
        }
    }
    if o > 0.0 || e > 0.0 {
        match merged.last_mut() {
            Some(last) => {
                last.0 += o;
                last.1 += e;
            }
            None => merged.push((o, e)),
        }
    }
    if merged.len() < 2 {
        push(
            "chi-square",
            true,
            format!("{} merged bins: too few for the test", merged.len()),
        );
        return;
    }
    let chi2: f64 = merged.iter().map(|(o, e)| (o - e) * (o - e) / e).sum();
    let dof = (merged.len() - 1) as f64;
    let p = chi2_sf(chi2, dof);
    push(
        "chi-square",
        p >= ALPHA,
        format!(
            "χ² = {chi2:.2}, dof {dof}, p = {p:.3e} (α = {ALPHA}, {} bins after merging to ≥{MIN_EXPECTED} expected)",
            merged.len()
        ),
    );
}
