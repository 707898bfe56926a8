//! Polars check of the study CSV written by `dem-study` (crates/study, module `output`):
//! `benchmark,integrator,dt_factor,contact,damping,skin,rebuild,size_ratio,metric,value,
//! reference,wall_s,particle_steps_per_s,guard_tripped,status`, read with polars' default
//! CSV options.
//!
//! Checks, each reported pass or fail:
//! 1. `status_values`: every status is `stable`, `inaccurate` or `unstable`.
//! 2. `guard_flags_unstable`: a row is `unstable` exactly when `guard_tripped` is true.
//! 3. `unstable_has_no_value`: an unstable row's `value` is empty (never reported as a result).
//! 4. `values_finite`: every other row has a finite value, and finite `wall_s` and
//!    `particle_steps_per_s` ≥ 0 (NaN-free).
//! 5. `no_energy_gain_reported`: no binary point that is not `unstable` reports a rebound
//!    e > √1.1 (energy gained beyond the guard's tolerance must trip the guard).
//! 6. `error_falls_with_dt` per method and case of the binary benchmark, for the integration
//!    errors `e_num_err` and `tc_num_err` (against the method's own closed form): over the
//!    stable region at dt ≤ t_c/[`ASYMPTOTIC_FACTOR`] (dt factors whose point is not
//!    unstable, from the coarsest whose error is
//!    within [`STABLE_REGION`] to the finest), taken from coarse to fine, the error never
//!    rises by more than [`DT_SLACK`] (absolute; the error of a second-order method may
//!    cross zero and come back at the round-off level), and the finest error is below the
//!    coarsest unless both are within [`DT_SLACK`].
//! 7. `settle_converges`: per settle method family (integrator, contact, damping), the
//!    packing-fraction error at the finest dt below the t_c/200 reference is at most the
//!    error at the coarsest stable dt plus [`SETTLE_SLACK`] (a random pack is chaotic: runs
//!    at different dt end in different but equally valid packs, so only the trend is tested).

use std::collections::BTreeMap;
use std::path::Path;

use polars::prelude::*;

use crate::{Check, CheckError, Report};

/// Absolute slack of the monotone-error check (binary integration errors).
pub const DT_SLACK: f64 = 2e-4;
/// Integration error below which a binary point is in the stable region (5 %, the
/// study's binary threshold).
pub const STABLE_REGION: f64 = 0.05;
/// Largest restitution a non-unstable binary point may report: √(1 + 0.1), the rebound at
/// which the guard's default energy tolerance (10 %) is used up.
pub const MAX_REPORTED_E: f64 = 1.0488088481701516;
/// dt factors from which the binary error must fall monotonically (t_c/10 and finer).
pub const ASYMPTOTIC_FACTOR: f64 = 10.0;
/// Absolute slack of the settling trend check (packing fraction, relative).
pub const SETTLE_SLACK: f64 = 1e-2;

/// One row of the study CSV.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyRow {
    /// Benchmark.
    pub benchmark: String,
    /// Integrator.
    pub integrator: String,
    /// dt factor.
    pub dt_factor: f64,
    /// Contact law.
    pub contact: String,
    /// Damping.
    pub damping: String,
    /// Skin fraction.
    pub skin: f64,
    /// Rebuild policy.
    pub rebuild: String,
    /// Size ratio.
    pub size_ratio: f64,
    /// Metric.
    pub metric: String,
    /// Value (empty for unstable points).
    pub value: Option<f64>,
    /// Wall time, s.
    pub wall_s: Option<f64>,
    /// Particle-steps per second.
    pub particle_steps_per_s: Option<f64>,
    /// Guard tripped.
    pub guard_tripped: bool,
    /// Status.
    pub status: String,
}

fn col_err(file: &str, column: &str, msg: impl ToString) -> CheckError {
    CheckError::Column {
        file: file.into(),
        column: column.into(),
        msg: msg.to_string(),
    }
}

fn f64s(df: &DataFrame, file: &str, name: &str) -> Result<Vec<Option<f64>>, CheckError> {
    let c = df.column(name).map_err(|e| col_err(file, name, e))?;
    let c = c
        .cast(&DataType::Float64)
        .map_err(|e| col_err(file, name, e))?;
    Ok(c.f64().map_err(|e| col_err(file, name, e))?.to_vec())
}

fn strs(df: &DataFrame, file: &str, name: &str) -> Result<Vec<String>, CheckError> {
    let c = df.column(name).map_err(|e| col_err(file, name, e))?;
    let c = c
        .cast(&DataType::String)
        .map_err(|e| col_err(file, name, e))?;
    let ca = c.str().map_err(|e| col_err(file, name, e))?;
    Ok((0..ca.len())
        .map(|i| ca.get(i).unwrap_or_default().to_string())
        .collect())
}

/// Read the study CSV with polars.
///
/// # Errors
/// [`CheckError`] when the file cannot be read or a column is missing or mistyped.
pub fn read_study(path: &Path) -> Result<Vec<StudyRow>, CheckError> {
    let file = path.display().to_string();
    let df = CsvReadOptions::default()
        .try_into_reader_with_file_path(Some(path.to_path_buf()))
        .and_then(|r| r.finish())
        .map_err(|e| CheckError::Read {
            file: file.clone(),
            msg: e.to_string(),
        })?;
    let bench = strs(&df, &file, "benchmark")?;
    let integ = strs(&df, &file, "integrator")?;
    let dt = f64s(&df, &file, "dt_factor")?;
    let contact = strs(&df, &file, "contact")?;
    let damping = strs(&df, &file, "damping")?;
    let skin = f64s(&df, &file, "skin")?;
    let rebuild = strs(&df, &file, "rebuild")?;
    let ratio = f64s(&df, &file, "size_ratio")?;
    let metric = strs(&df, &file, "metric")?;
    let value = f64s(&df, &file, "value")?;
    let wall = f64s(&df, &file, "wall_s")?;
    let pps = f64s(&df, &file, "particle_steps_per_s")?;
    let guard = strs(&df, &file, "guard_tripped")?;
    let status = strs(&df, &file, "status")?;
    let need = |v: Option<f64>, c: &str, i: usize| {
        v.ok_or_else(|| col_err(&file, c, format!("empty on data row {}", i + 1)))
    };
    let mut rows = Vec::with_capacity(df.height());
    for i in 0..df.height() {
        let g = match guard[i].as_str() {
            "true" => true,
            "false" => false,
            other => {
                return Err(col_err(
                    &file,
                    "guard_tripped",
                    format!("row {}: `{other}` is not true/false", i + 1),
                ));
            }
        };
        rows.push(StudyRow {
            benchmark: bench[i].clone(),
            integrator: integ[i].clone(),
            dt_factor: need(dt[i], "dt_factor", i)?,
            contact: contact[i].clone(),
            damping: damping[i].clone(),
            skin: need(skin[i], "skin", i)?,
            rebuild: rebuild[i].clone(),
            size_ratio: need(ratio[i], "size_ratio", i)?,
            metric: metric[i].clone(),
            value: value[i],
            wall_s: wall[i],
            particle_steps_per_s: pps[i],
            guard_tripped: g,
            status: status[i].clone(),
        });
    }
    Ok(rows)
}

fn check(r: &mut Report, group: &str, name: &'static str, ok: bool, detail: String) {
    r.checks.push(Check {
        group: group.into(),
        name,
        ok,
        detail,
    });
}

/// Run every check on the study CSV at `path`.
///
/// # Errors
/// As [`read_study`].
pub fn check_study(path: &Path) -> Result<Report, CheckError> {
    let rows = read_study(path)?;
    let mut rep = Report {
        file: path.display().to_string(),
        checks: Vec::new(),
    };
    let bad_status: Vec<usize> = (0..rows.len())
        .filter(|&i| {
            !matches!(
                rows[i].status.as_str(),
                "stable" | "inaccurate" | "unstable"
            )
        })
        .collect();
    check(
        &mut rep,
        "all",
        "status_values",
        bad_status.is_empty() && !rows.is_empty(),
        format!(
            "{} rows, {} with another status",
            rows.len(),
            bad_status.len()
        ),
    );
    let mismatch = rows
        .iter()
        .filter(|r| (r.status == "unstable") != r.guard_tripped)
        .count();
    check(
        &mut rep,
        "all",
        "guard_flags_unstable",
        mismatch == 0,
        format!("{mismatch} rows where status and guard_tripped disagree"),
    );
    let unstable: Vec<&StudyRow> = rows.iter().filter(|r| r.status == "unstable").collect();
    let with_value = unstable.iter().filter(|r| r.value.is_some()).count();
    check(
        &mut rep,
        "all",
        "unstable_has_no_value",
        with_value == 0,
        format!(
            "{} unstable rows, {with_value} with a value",
            unstable.len()
        ),
    );
    let not_finite = rows
        .iter()
        .filter(|r| r.status != "unstable")
        .filter(|r| {
            !r.value.is_some_and(f64::is_finite)
                || !r.wall_s.is_some_and(|w| w.is_finite() && w >= 0.0)
                || !r
                    .particle_steps_per_s
                    .is_some_and(|p| p.is_finite() && p >= 0.0)
        })
        .count();
    check(
        &mut rep,
        "all",
        "values_finite",
        not_finite == 0,
        format!("{not_finite} non-unstable rows with an empty or non-finite number"),
    );
    // 5. No reported binary collision created energy beyond what the guard allows: with the
    // guard's default energy tolerance (10 % of the energy scale, the pair's kinetic energy
    // here) a rebound can reach at most e = √1.1 ≈ 1.049 before the guard must trip.
    let gained: Vec<String> = rows
        .iter()
        .filter(|r| r.benchmark == "binary" && r.status != "unstable" && r.metric == "e")
        .filter(|r| !r.value.is_some_and(|e| e <= MAX_REPORTED_E))
        .map(|r| {
            format!(
                "{}/{}/{}/{} dt=t_c/{} ratio {}: e = {:?}",
                r.integrator, r.contact, r.damping, r.rebuild, r.dt_factor, r.size_ratio, r.value
            )
        })
        .collect();
    check(
        &mut rep,
        "binary",
        "no_energy_gain_reported",
        gained.is_empty(),
        if gained.is_empty() {
            format!("every stable or inaccurate rebound has e ≤ {MAX_REPORTED_E}")
        } else {
            format!(
                "{} rebounds with e > {MAX_REPORTED_E}: {}",
                gained.len(),
                gained.join("; ")
            )
        },
    );
    // 6. Binary integration errors fall with dt.
    type Key = (String, String, String, String, String, u64, String);
    let mut groups: BTreeMap<Key, Vec<(f64, f64)>> = BTreeMap::new();
    for r in rows.iter().filter(|r| {
        r.benchmark == "binary"
            && r.status != "unstable"
            && (r.metric == "e_num_err" || r.metric == "tc_num_err")
    }) {
        let key = (
            r.integrator.clone(),
            r.contact.clone(),
            r.damping.clone(),
            format!("{}", r.skin),
            r.rebuild.clone(),
            r.size_ratio.to_bits(),
            r.metric.clone(),
        );
        if let Some(v) = r.value {
            groups.entry(key).or_default().push((r.dt_factor, v));
        }
    }
    for (k, mut v) in groups {
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        // The region where the error must fall: dt ≤ t_c/ASYMPTOTIC_FACTOR (coarser, a contact
        // lasts a few steps and the error of where it starts and ends within a step wiggles:
        // Hertz's contact-time error measured 5.2e-3 at t_c/3 and 5.8e-3 at t_c/5), from the
        // coarsest dt whose integration error is within STABLE_REGION down to the finest.
        // mfix_nominal's dt is a fraction of the *nominal* pair's t_c (MFiX's DTSOLID): the
        // colliding pair's own t_c is shorter by √(m*/m*_nominal), 0.25 at size ratio 10 and
        // 0.42 at 5, so its asymptotic region starts 5 times finer.
        let from = if k.2 == "mfix_nominal" {
            5.0 * ASYMPTOTIC_FACTOR
        } else {
            ASYMPTOTIC_FACTOR
        };
        v.retain(|x| x.0 >= from);
        match v.iter().position(|x| x.1 <= STABLE_REGION) {
            Some(i) => {
                v.drain(..i);
            }
            None => continue,
        }
        let group = format!(
            "binary {}/{}/{} ratio {} {}",
            k.1,
            k.2,
            k.0,
            f64::from_bits(k.5),
            k.6
        );
        let rises: Vec<String> = v
            .windows(2)
            .filter(|w| w[1].1 > w[0].1 + DT_SLACK)
            .map(|w| {
                format!(
                    "tc/{} {:.2e} → tc/{} {:.2e}",
                    w[0].0, w[0].1, w[1].0, w[1].1
                )
            })
            .collect();
        let (first, last) = (v[0].1, v[v.len() - 1].1);
        let trend = v.len() < 2 || last < first || (first <= DT_SLACK && last <= DT_SLACK);
        check(
            &mut rep,
            &group,
            "error_falls_with_dt",
            rises.is_empty() && trend,
            format!(
                "{} stable dts, tc/{} {:.2e} → tc/{} {:.2e}{}",
                v.len(),
                v[0].0,
                first,
                v[v.len() - 1].0,
                last,
                if rises.is_empty() {
                    String::new()
                } else {
                    format!("; rises: {}", rises.join(", "))
                }
            ),
        );
    }
    // 7. Settling trend.
    let mut settle: BTreeMap<(String, String, String), Vec<(f64, f64)>> = BTreeMap::new();
    for r in rows.iter().filter(|r| {
        r.benchmark == "settle"
            && r.metric == "packing_err"
            && r.status != "unstable"
            && r.rebuild == "displacement"
            && r.skin == 0.2
            && !(r.integrator == "verlet" && r.dt_factor == 200.0)
    }) {
        if let Some(v) = r.value {
            settle
                .entry((r.integrator.clone(), r.contact.clone(), r.damping.clone()))
                .or_default()
                .push((r.dt_factor, v));
        }
    }
    for (k, mut v) in settle {
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        if v.len() < 2 {
            continue;
        }
        let (c, f) = (v[0], v[v.len() - 1]);
        check(
            &mut rep,
            &format!("settle {}/{}/{}", k.1, k.2, k.0),
            "settle_converges",
            f.1 <= c.1 + SETTLE_SLACK,
            format!(
                "packing error tc/{} {:.2e} → tc/{} {:.2e}",
                c.0, c.1, f.0, f.1
            ),
        );
    }
    Ok(rep)
}
