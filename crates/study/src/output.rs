//! Study points and the tidy long CSV.
//!
//! Columns: `benchmark,integrator,dt_factor,contact,damping,skin,rebuild,size_ratio,metric,
//! value,reference,wall_s,particle_steps_per_s,guard_tripped,status`. One row per metric of a
//! point. Floats are always written in float form (`50.0`, `1.5e-5`). `value` is empty for an
//! unstable point (its guard tripped: nothing it computed is a result); `reference` is the
//! value the metric is compared with (empty for the error metrics themselves).

use std::io::Write;

use crate::StudyError;
use crate::benchmark::{Benchmark, HOPPER_THRESHOLD};
use crate::method::{Damping, Law, Method, Rebuild, integrator_name};

/// How a point came out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Guard did not trip and the headline error is within the benchmark's threshold.
    Stable,
    /// Guard did not trip but the headline error exceeds the threshold.
    Inaccurate,
    /// The stability guard tripped.
    Unstable,
}

impl Status {
    /// CSV name.
    pub fn name(self) -> &'static str {
        match self {
            Status::Stable => "stable",
            Status::Inaccurate => "inaccurate",
            Status::Unstable => "unstable",
        }
    }
}

/// One metric of a point.
#[derive(Debug, Clone, PartialEq)]
pub struct Metric {
    /// Name (e.g. `e_err`).
    pub name: &'static str,
    /// Value; `None` for an unstable point.
    pub value: Option<f64>,
    /// What it is compared with, if anything.
    pub reference: Option<f64>,
}

/// One run of one method on one benchmark case.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// `binary`, `settle` or `hopper`.
    pub benchmark: &'static str,
    /// The method.
    pub method: Method,
    /// Diameter ratio of the case (largest / smallest).
    pub size_ratio: f64,
    /// Metrics.
    pub metrics: Vec<Metric>,
    /// Headline error (the largest relative error against the reference): `None` when
    /// unstable.
    pub error: Option<f64>,
    /// Wall time of the run, s (to the trip when unstable).
    pub wall_s: f64,
    /// Particle-steps per second.
    pub particle_steps_per_s: f64,
    /// Whether the stability guard tripped.
    pub guard_tripped: bool,
    /// Status.
    pub status: Status,
}

impl Point {
    /// A point whose status is derived from the guard and `threshold` on `error`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        benchmark: &'static str,
        method: Method,
        size_ratio: f64,
        mut metrics: Vec<Metric>,
        error: Option<f64>,
        wall_s: f64,
        particle_steps: f64,
        guard_tripped: bool,
        threshold: f64,
    ) -> Self {
        let status = match error {
            _ if guard_tripped => Status::Unstable,
            Some(e) if e.is_finite() && e <= threshold => Status::Stable,
            _ => Status::Inaccurate,
        };
        if guard_tripped {
            for m in &mut metrics {
                m.value = None;
            }
        }
        Self {
            benchmark,
            method,
            size_ratio,
            metrics,
            error: if guard_tripped { None } else { error },
            wall_s,
            particle_steps_per_s: if wall_s > 0.0 {
                particle_steps / wall_s
            } else {
                0.0
            },
            guard_tripped,
            status,
        }
    }

    /// The value of metric `name`, if present and set.
    pub fn metric(&self, name: &str) -> Option<f64> {
        self.metrics
            .iter()
            .find(|m| m.name == name)
            .and_then(|m| m.value)
    }
}

/// The CSV header.
pub const HEADER: &str = "benchmark,integrator,dt_factor,contact,damping,skin,rebuild,size_ratio,metric,value,reference,wall_s,particle_steps_per_s,guard_tripped,status";

/// A float in float form: `ryu`-style shortest round trip, always with a `.` or exponent;
/// non-finite values are written empty (they never are results).
pub fn float(x: f64) -> String {
    if !x.is_finite() {
        return String::new();
    }
    let s = format!("{x:?}");
    if s.contains('.') || s.contains('e') {
        s
    } else {
        s + ".0"
    }
}

fn opt(x: Option<f64>) -> String {
    x.map(float).unwrap_or_default()
}

/// Write `points` as the tidy CSV.
///
/// # Errors
/// The writer's error.
pub fn write_csv(w: &mut dyn Write, points: &[Point]) -> std::io::Result<()> {
    writeln!(w, "{HEADER}")?;
    for p in points {
        let m = &p.method;
        for x in &p.metrics {
            writeln!(
                w,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                p.benchmark,
                integrator_name(m.integrator),
                float(m.dt_factor),
                m.law.name(),
                m.damping.name(),
                float(m.skin),
                m.rebuild.name(),
                float(p.size_ratio),
                x.name,
                opt(x.value.filter(|v| v.is_finite())),
                opt(x.reference),
                float(p.wall_s),
                float(p.particle_steps_per_s),
                p.guard_tripped,
                p.status.name()
            )?;
        }
    }
    Ok(())
}

/// Metric names the benchmarks write, and which of them form the headline error
/// (the headline is their maximum).
const METRICS: [(&str, &[&str], &[&str]); 3] = [
    (
        "binary",
        &[
            "e",
            "duration_s",
            "e_err",
            "tc_err",
            "e_num_err",
            "tc_num_err",
        ],
        &["e_err", "tc_err"],
    ),
    (
        "settle",
        &[
            "packing_fraction",
            "bed_height_m",
            "kinetic_energy_j",
            "packing_err",
            "height_err",
        ],
        &["packing_err", "height_err"],
    ),
    (
        "hopper",
        &["particles", "cone_count", "leaks", "count_err", "hist_tv"],
        &["count_err", "hist_tv"],
    ),
];

/// Read a study CSV written by [`write_csv`] back into its points (rows of one point are
/// consecutive), so charts and summaries can be redrawn without running the grid. Columns
/// are found by name; the status of every point is recomputed from its guard flag and
/// headline error and must agree with the file's.
///
/// # Errors
/// [`StudyError::Open`], or [`StudyError::Read`] naming the file, the line and the field.
pub fn read_csv(path: &std::path::Path) -> Result<Vec<Point>, StudyError> {
    let name = path.display().to_string();
    let err = |line: usize, msg: String| StudyError::Read {
        path: name.clone(),
        line,
        msg,
    };
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_path(path)
        .map_err(|e| StudyError::Open {
            path: name.clone(),
            msg: e.to_string(),
        })?;
    let header = rdr.headers().map_err(|e| err(1, e.to_string()))?.clone();
    let cols: Vec<&str> = HEADER.split(',').collect();
    let mut at = Vec::new();
    for c in &cols {
        let i = header
            .iter()
            .position(|h| h == *c)
            .ok_or_else(|| err(1, format!("no `{c}` column in the header")))?;
        at.push(i);
    }
    type Key = (String, Method, u64);
    let mut points: Vec<Point> = Vec::new();
    let mut cur: Option<(Key, Vec<Metric>, [String; 4], usize)> = None;
    let finish = |(key, metrics, rest, line): (Key, Vec<Metric>, [String; 4], usize),
                  points: &mut Vec<Point>|
     -> Result<(), StudyError> {
        let (bench, method, ratio) = key;
        let (bench, _, head) = METRICS
            .iter()
            .find(|(b, _, _)| *b == bench)
            .copied()
            .ok_or_else(|| err(line, format!("benchmark: unknown `{bench}`")))?;
        let num = |s: &str, field: &str| {
            s.parse::<f64>()
                .map_err(|_| err(line, format!("{field}: `{s}` is not a number")))
        };
        let wall = num(&rest[0], "wall_s")?;
        let psps = num(&rest[1], "particle_steps_per_s")?;
        let guard = match rest[2].as_str() {
            "true" => true,
            "false" => false,
            o => return Err(err(line, format!("guard_tripped: `{o}` is not true/false"))),
        };
        let mut headline = Some(0.0f64);
        for h in head {
            let v = metrics.iter().find(|m| m.name == *h).map(|m| m.value);
            headline = match (headline, v) {
                // An error written empty on a run whose guard held was not finite.
                (Some(a), Some(Some(b))) => Some(a.max(b)),
                (Some(_), Some(None)) => Some(f64::INFINITY),
                (_, None) => return Err(err(line, format!("metric: no `{h}` row for this point"))),
                (None, _) => None,
            };
        }
        let threshold = Benchmark::from_name(bench).map_or(HOPPER_THRESHOLD, Benchmark::threshold);
        let mut p = Point::new(
            bench,
            method,
            f64::from_bits(ratio),
            metrics,
            headline,
            wall,
            psps * wall,
            guard,
            threshold,
        );
        p.particle_steps_per_s = psps;
        if p.status.name() != rest[3] {
            return Err(err(
                line,
                format!(
                    "status: `{}` but the guard flag and headline error give `{}`",
                    rest[3],
                    p.status.name()
                ),
            ));
        }
        points.push(p);
        Ok(())
    };
    for (k, rec) in rdr.records().enumerate() {
        let line = k + 2;
        let rec = rec.map_err(|e| err(line, e.to_string()))?;
        let f = |i: usize| rec.get(at[i]).unwrap_or("").trim();
        let num = |i: usize| {
            f(i).parse::<f64>()
                .map_err(|_| err(line, format!("{}: `{}` is not a number", cols[i], f(i))))
        };
        let opt = |i: usize| {
            if f(i).is_empty() {
                Ok(None)
            } else {
                num(i).map(Some)
            }
        };
        let bench = f(0);
        let (bench_static, known, _) = METRICS
            .iter()
            .find(|(b, _, _)| *b == bench)
            .copied()
            .ok_or_else(|| {
                err(
                    line,
                    format!("benchmark: unknown `{bench}` (expected binary, settle or hopper)"),
                )
            })?;
        let integrator = match f(1) {
            "euler" => polydem_solver::IntegratorKind::SymplecticEuler,
            "verlet" => polydem_solver::IntegratorKind::VelocityVerlet,
            o => return Err(err(line, format!("integrator: unknown `{o}`"))),
        };
        let law = match f(3) {
            "lsd" => Law::Lsd,
            "hertz" => Law::Hertz,
            o => return Err(err(line, format!("contact: unknown `{o}`"))),
        };
        let damping = match f(4) {
            "pair_mass" => Damping::PairMass,
            "mfix_nominal" => Damping::MfixNominal,
            o => return Err(err(line, format!("damping: unknown `{o}`"))),
        };
        let rebuild = match f(6) {
            "displacement" => Rebuild::Displacement,
            o => match o.strip_prefix("every").and_then(|n| n.parse().ok()) {
                Some(n) => Rebuild::Every(n),
                None => return Err(err(line, format!("rebuild: unknown `{o}`"))),
            },
        };
        let method = Method {
            integrator,
            dt_factor: num(2)?,
            law,
            damping,
            skin: num(5)?,
            rebuild,
        };
        let metric = f(8);
        let mname = known
            .iter()
            .find(|m| **m == metric)
            .copied()
            .ok_or_else(|| {
                err(
                    line,
                    format!("metric: unknown `{metric}` for benchmark {bench}"),
                )
            })?;
        let m = Metric {
            name: mname,
            value: opt(9)?,
            reference: opt(10)?,
        };
        let key: Key = (bench_static.to_string(), method, num(7)?.to_bits());
        let rest = [f(11), f(12), f(13), f(14)].map(str::to_string);
        let same = cur
            .as_ref()
            .is_some_and(|(k, ms, _, _)| *k == key && !ms.iter().any(|x| x.name == m.name));
        if same {
            if let Some((_, ms, _, _)) = cur.as_mut() {
                ms.push(m);
            }
        } else {
            if let Some(c) = cur.take() {
                finish(c, &mut points)?;
            }
            cur = Some((key, vec![m], rest, line));
        }
    }
    if let Some(c) = cur.take() {
        finish(c, &mut points)?;
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_keep_float_form() {
        assert_eq!(float(0.0), "0.0");
        assert_eq!(float(50.0), "50.0");
        assert_eq!(float(1.5e-5), "1.5e-5");
        assert_eq!(float(f64::NAN), "");
    }

    fn tmp(name: &str, text: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("polydem-study-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn bad_csv_rows_name_line_and_field() {
        let a = "binary,verlet,50.0,lsd,pair_mass,0.2,displacement,1.0,e_err,0.01,,0.1,1.0,false,stable\n";
        let ok = format!("{a}{}", a.replace("e_err,0.01", "tc_err,0.02"));
        let good = tmp("good.csv", &format!("{HEADER}\n{ok}"));
        let pts = read_csv(&good).unwrap();
        assert_eq!(pts.len(), 1);
        assert_eq!(pts[0].error, Some(0.02));
        assert_eq!(pts[0].status, Status::Stable);
        let cases = [
            (ok.replace("verlet", "leapfrog"), "integrator"),
            (ok.replace("e_err", "e_error"), "metric"),
            (ok.replace(",0.1,1.0,", ",fast,1.0,"), "wall_s"),
            (ok.replace("stable", "unstable"), "status"),
            (a.to_string(), "no `tc_err` row"),
        ];
        for (row, field) in cases {
            let p = tmp("bad.csv", &format!("{HEADER}\n{row}"));
            let e = read_csv(&p).unwrap_err().to_string();
            assert!(e.contains(":2: ") && e.contains(field), "{e}");
        }
        let p = tmp("nohead.csv", "benchmark,metric\n");
        let e = read_csv(&p).unwrap_err().to_string();
        assert!(e.contains(":1: ") && e.contains("integrator"), "{e}");
        let e = read_csv(&p.with_file_name("absent.csv"))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("cannot read ") && e.contains("absent.csv"),
            "{e}"
        );
    }
}
