//! The silo beside LIGGGHTS 3.8: the discharged mass against time of polydem and LIGGGHTS on
//! the same silo from the same initial particles (`scripts/validate_silo_vs_liggghts.sh`
//! writes `docs/validation/silo_peer.csv`), the steady rate of each run and their spread over
//! the seeds.
//!
//! The CSV is tidy: `code,seed,time_s,discharged_kg`, one row per sample, codes `polydem`
//! (`data/scenes/silo_discharge_peer.toml`), `liggghts` (`scripts/liggghts_silo.in`, the same
//! equations) and `polydem_restitution` (`data/scenes/silo_discharge.toml`, the scene with its
//! own per-pair-mass damping and symplectic Euler, from the same particles: what the change of
//! damping and integrator costs). The discharged mass is the initial mass less the mass above
//! the outlet plane (y > −30 mm) at that time.

use std::path::Path;

use super::ValidationError;
use super::table::Table;

/// One sample of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Which code (and scene).
    pub code: String,
    /// Seed of the initial particles.
    pub seed: u64,
    /// Time, s.
    pub time: f64,
    /// Mass discharged so far, kg.
    pub discharged: f64,
}

/// The window over which the steady rate is fitted, s: after the start-up (the bed settles
/// from its lattice and the first particles need ≈ 0.1 s to fall from the orifice to the
/// outlet plane 30 mm below it) to the end of the runs.
pub const WINDOW: (f64, f64) = (0.15, 0.45);

/// Read `silo_peer.csv`.
///
/// # Errors
/// [`ValidationError::Open`] / [`ValidationError::Read`] naming the file, line and field.
pub fn read_csv(path: &Path) -> Result<Vec<Sample>, ValidationError> {
    let t = Table::open_exact(path, "code,seed,time_s,discharged_kg")?;
    t.rows()
        .map(|r| {
            Ok(Sample {
                code: r.text(0)?.to_owned(),
                seed: r.get(1)?,
                time: r.get(2)?,
                discharged: r.get(3)?,
            })
        })
        .collect()
}

/// The runs in the file: (code, seed) in the order they first appear.
pub fn runs(samples: &[Sample]) -> Vec<(String, u64)> {
    let mut v: Vec<(String, u64)> = Vec::new();
    for s in samples {
        if !v.iter().any(|(c, k)| *c == s.code && *k == s.seed) {
            v.push((s.code.clone(), s.seed));
        }
    }
    v
}

/// One run's samples as (time, discharged).
pub fn curve(samples: &[Sample], code: &str, seed: u64) -> Vec<(f64, f64)> {
    samples
        .iter()
        .filter(|s| s.code == code && s.seed == seed)
        .map(|s| (s.time, s.discharged))
        .collect()
}

/// Least-squares slope and intercept of `pts` with x in `[a, b]`; `None` with fewer than
/// three points.
pub fn line_fit(pts: &[(f64, f64)], (a, b): (f64, f64)) -> Option<(f64, f64)> {
    let w: Vec<(f64, f64)> = pts
        .iter()
        .copied()
        .filter(|p| p.0 >= a && p.0 <= b)
        .collect();
    if w.len() < 3 {
        return None;
    }
    let n = w.len() as f64;
    let mx = w.iter().map(|p| p.0).sum::<f64>() / n;
    let my = w.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = w.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = w.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let slope = sxy / sxx;
    Some((slope, my - slope * mx))
}

/// Steady rate of one run, kg/s: the slope of its discharged mass over [`WINDOW`].
pub fn steady_rate(samples: &[Sample], code: &str, seed: u64) -> Option<f64> {
    line_fit(&curve(samples, code, seed), WINDOW).map(|f| f.0)
}

/// Mean and sample standard deviation; sd is NaN for one value.
pub fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let sd = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    (m, sd)
}

/// Per code: its seeds' steady rates in seed order.
pub fn rates_by_code(samples: &[Sample]) -> Vec<(String, Vec<(u64, f64)>)> {
    let mut out: Vec<(String, Vec<(u64, f64)>)> = Vec::new();
    for (code, seed) in runs(samples) {
        let Some(r) = steady_rate(samples, &code, seed) else {
            continue;
        };
        match out.iter_mut().find(|(c, _)| *c == code) {
            Some((_, v)) => v.push((seed, r)),
            None => out.push((code, vec![(seed, r)])),
        }
    }
    for (_, v) in &mut out {
        v.sort_by_key(|x| x.0);
    }
    out
}

/// The discharged mass of a run at time `t`, linearly interpolated between samples.
pub fn at(curve: &[(f64, f64)], t: f64) -> Option<f64> {
    let k = curve.iter().position(|p| p.0 >= t)?;
    if k == 0 {
        return (curve[0].0 == t).then_some(curve[0].1);
    }
    let (a, b) = (curve[k - 1], curve[k]);
    Some(a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0))
}

/// The codes of the comparison, as they appear in the table: (code, name in the table).
pub const CODES: [(&str, &str); 3] = [
    ("polydem", "polydem"),
    ("liggghts", "LIGGGHTS 3.8"),
    ("polydem_restitution", "polydem, per-pair damping"),
];

/// The markdown table docs/validation.md shows: per seed the steady rates (g/s) and the mass
/// discharged by 0.3 and 0.45 s (g) of each code, then their mean ± sample sd, and the
/// relative difference of LIGGGHTS' mean rate from polydem's.
pub fn summary_table(samples: &[Sample]) -> String {
    let rates = rates_by_code(samples);
    let present: Vec<(&str, &str)> = CODES
        .iter()
        .copied()
        .filter(|(c, _)| rates.iter().any(|(r, _)| r == c))
        .collect();
    let mut seeds: Vec<u64> = runs(samples).iter().map(|r| r.1).collect();
    seeds.sort_unstable();
    seeds.dedup();
    let mut out = String::from("| seed |");
    for (_, name) in &present {
        out += &format!(" {name}: W (g/s) | m(0.3 s), m(0.45 s) (g) |");
    }
    out += "\n|---|";
    for _ in &present {
        out += "---|---|";
    }
    out += "\n";
    let cell = |code: &str, seed: u64| -> (String, String) {
        let w = rates
            .iter()
            .find(|(c, _)| c == code)
            .and_then(|(_, v)| v.iter().find(|x| x.0 == seed))
            .map_or("—".to_owned(), |x| format!("{:.2}", x.1 * 1e3));
        let c = curve(samples, code, seed);
        let m = |t: f64| at(&c, t).map_or("—".to_owned(), |v| format!("{:.2}", v * 1e3));
        (w, format!("{}, {}", m(0.3), m(0.449)))
    };
    for &seed in &seeds {
        out += &format!("| {seed} |");
        for (code, _) in &present {
            let (w, m) = cell(code, seed);
            out += &format!(" {w} | {m} |");
        }
        out += "\n";
    }
    out += "| mean ± sd |";
    let mut means = Vec::new();
    for (code, _) in &present {
        let v: Vec<f64> = rates
            .iter()
            .find(|(c, _)| c == code)
            .map(|(_, v)| v.iter().map(|x| x.1).collect())
            .unwrap_or_default();
        let (m, sd) = mean_sd(&v);
        means.push((*code, m, sd));
        out += &format!(" {:.2} ± {:.2} |  |", m * 1e3, sd * 1e3);
    }
    out += "\n";
    if let (Some(p), Some(l)) = (
        means.iter().find(|x| x.0 == "polydem"),
        means.iter().find(|x| x.0 == "liggghts"),
    ) {
        out += &format!(
            "\nLIGGGHTS' mean steady rate differs from polydem's by {:+.1} % (the seeds' spread: {:.1} % and {:.1} % relative sd).\n",
            100.0 * (l.1 / p.1 - 1.0),
            100.0 * p.2 / p.1,
            100.0 * l.2 / l.1
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fit_recovers_a_line_and_the_rates_their_seeds() {
        let pts: Vec<(f64, f64)> = (0..50)
            .map(|i| {
                let t = 0.01 * f64::from(i);
                (t, 0.07 * t - 0.003)
            })
            .collect();
        let (a, b) = line_fit(&pts, WINDOW).unwrap();
        assert!((a - 0.07).abs() < 1e-12 && (b + 0.003).abs() < 1e-12);
        let samples: Vec<Sample> = [(1u64, 0.07), (2, 0.08)]
            .iter()
            .flat_map(|&(seed, w)| {
                pts.iter().map(move |&(t, _)| Sample {
                    code: "x".into(),
                    seed,
                    time: t,
                    discharged: w * t,
                })
            })
            .collect();
        let r = rates_by_code(&samples);
        assert_eq!(r.len(), 1);
        assert!((r[0].1[1].1 - 0.08).abs() < 1e-12);
        let (m, sd) = mean_sd(&[0.07, 0.08]);
        assert!((m - 0.075).abs() < 1e-15 && (sd - 0.005 * 2f64.sqrt()).abs() < 1e-15);
        assert_eq!(at(&[(0.0, 0.0), (1.0, 2.0)], 0.25), Some(0.5));
    }
}
