//! Study points and the tidy long CSV.
//!
//! Columns: `benchmark,integrator,dt_factor,contact,damping,skin,rebuild,size_ratio,metric,
//! value,reference,wall_s,particle_steps_per_s,guard_tripped,status`. One row per metric of a
//! point. Floats are always written in float form (`50.0`, `1.5e-5`). `value` is empty for an
//! unstable point (its guard tripped: nothing it computed is a result); `reference` is the
//! value the metric is compared with (empty for the error metrics themselves).

use std::io::Write;

use crate::method::{Method, integrator_name};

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
}
