//! Pareto fronts, the charts of a study and its Rerun recording.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use polydem_record::entity;
use polydem_solver::IntegratorKind;

use crate::chart::{
    GREEN, Legend, MapPanel, Marker, ORANGE, ParetoPoint, RED, Titles, pareto_chart, stability_map,
};

fn marker_of(i: IntegratorKind) -> Marker {
    match i {
        IntegratorKind::SymplecticEuler => Marker::Circle,
        IntegratorKind::VelocityVerlet => Marker::Square,
    }
}
use crate::StudyError;
use crate::benchmark::{BINARY_THRESHOLD, Benchmark};
use crate::output::{Point, Status};

/// A method on one benchmark, aggregated over its cases (size ratios).
#[derive(Debug, Clone, PartialEq)]
pub struct Aggregate {
    /// Method family label (without dt).
    pub family: String,
    /// The method (its dt is `dt_factor`), for the chart legends.
    pub method: crate::Method,
    /// dt factor.
    pub dt_factor: f64,
    /// Wall time summed over the cases, s.
    pub wall_s: f64,
    /// Particle-steps per second (total steps / total wall time).
    pub particle_steps_per_s: f64,
    /// Largest headline error over the cases; `None` if any case tripped the guard.
    pub error: Option<f64>,
    /// Worst status over the cases.
    pub status: Status,
    /// Not dominated: no other stable-or-inaccurate aggregate is both faster (or as fast)
    /// and more accurate (or as accurate), one of the two strictly.
    pub front: bool,
}

fn worst(a: Status, b: Status) -> Status {
    use Status::*;
    match (a, b) {
        (Unstable, _) | (_, Unstable) => Unstable,
        (Inaccurate, _) | (_, Inaccurate) => Inaccurate,
        _ => Stable,
    }
}

/// Aggregate the points of `benchmark` per method and mark the Pareto front of (wall time,
/// error) among the methods whose guard never tripped.
pub fn aggregate(points: &[Point], benchmark: &str) -> Vec<Aggregate> {
    let mut map: BTreeMap<(String, u64), Aggregate> = BTreeMap::new();
    let mut steps: BTreeMap<(String, u64), f64> = BTreeMap::new();
    for p in points.iter().filter(|p| p.benchmark == benchmark) {
        let key = (p.method.family_label(), p.method.dt_factor.to_bits());
        *steps.entry(key.clone()).or_default() += p.particle_steps_per_s * p.wall_s;
        let a = map.entry(key).or_insert_with(|| Aggregate {
            family: p.method.family_label(),
            method: p.method,
            dt_factor: p.method.dt_factor,
            wall_s: 0.0,
            particle_steps_per_s: 0.0,
            error: Some(0.0),
            status: Status::Stable,
            front: false,
        });
        a.wall_s += p.wall_s;
        a.status = worst(a.status, p.status);
        a.error = match (a.error, p.error) {
            (Some(x), Some(y)) => Some(x.max(y)),
            _ => None,
        };
    }
    let mut v: Vec<Aggregate> = map
        .into_iter()
        .map(|(k, mut a)| {
            if a.wall_s > 0.0 {
                a.particle_steps_per_s = steps[&k] / a.wall_s;
            }
            a
        })
        .collect();
    let cand: Vec<(f64, f64)> = v
        .iter()
        .map(|a| (a.wall_s, a.error.unwrap_or(f64::INFINITY)))
        .collect();
    for (i, a) in v.iter_mut().enumerate() {
        let Some(e) = a.error else { continue };
        let (w, _) = cand[i];
        a.front = !cand
            .iter()
            .enumerate()
            .any(|(j, &(wj, ej))| j != i && wj <= w && ej <= e && (wj < w || ej < e));
    }
    v
}

/// The cheapest front method whose error is within `threshold`: the suggested default.
pub fn suggestion(aggs: &[Aggregate], threshold: f64) -> Option<&Aggregate> {
    aggs.iter()
        .filter(|a| a.front && a.error.is_some_and(|e| e <= threshold))
        .min_by(|a, b| a.wall_s.total_cmp(&b.wall_s))
}

/// Chart files written.
#[derive(Debug, Clone, PartialEq)]
pub struct Charts {
    /// `pareto_<benchmark>.png` per benchmark present.
    pub pareto: Vec<(String, PathBuf)>,
    /// `stability_map.png`.
    pub stability: PathBuf,
}

fn describe(b: Benchmark) -> Titles {
    let (title, subtitle) = match b {
        Benchmark::Binary => (
            "Binary collisions: error against wall time",
            "head-on pairs, size ratios 1–10, e = 0.5; error = max(e error, t_c error) against the closed form",
        ),
        Benchmark::Settle => (
            "Settling column: error against wall time",
            "polydisperse column poured into a box; error = max(packing-fraction, bed-height error) against the t_c/200 velocity-Verlet run",
        ),
        Benchmark::Hopper => (
            "Hopper bed: error against wall time",
            "the tutorial bed falling into the hopper for 0.1 s; error = max(cone count, histogram TV distance) against the finest run",
        ),
    };
    Titles {
        title: title.into(),
        subtitle: vec![subtitle.into()],
    }
}

/// Write `pareto_<benchmark>.png` for every benchmark present and `stability_map.png`
/// (binary collisions) into `dir`.
///
/// # Errors
/// [`StudyError::Write`], [`StudyError::Chart`].
pub fn write_charts(points: &[Point], dir: &Path) -> Result<Charts, StudyError> {
    std::fs::create_dir_all(dir).map_err(|e| StudyError::Write {
        path: dir.display().to_string(),
        msg: e.to_string(),
    })?;
    let mut pareto = Vec::new();
    for bench in Benchmark::ALL {
        let b = bench.name();
        let aggs = aggregate(points, b);
        if aggs.is_empty() {
            continue;
        }
        // Colour = contact model (law, damping, neighbour list); marker = integrator.
        let mut models: Vec<(String, Option<String>)> = Vec::new();
        let mut integrators: Vec<IntegratorKind> = Vec::new();
        for a in &aggs {
            let m = a.method.model_title();
            if !models.contains(&m) {
                models.push(m);
            }
            if !integrators.contains(&a.method.integrator) {
                integrators.push(a.method.integrator);
            }
        }
        integrators.sort_by_key(|i| marker_of(*i) as u8);
        let pts: Vec<ParetoPoint> = aggs
            .iter()
            .map(|a| {
                let m = a.method.model_title();
                ParetoPoint {
                    family: models.iter().position(|f| *f == m).unwrap_or(0),
                    marker: marker_of(a.method.integrator),
                    wall_s: a.wall_s,
                    error: a.error,
                    note: format!("t_c/{}", a.dt_factor),
                    front: a.front,
                }
            })
            .collect();
        let legend = Legend {
            colours: models,
            markers: integrators
                .iter()
                .map(|i| {
                    (
                        marker_of(*i),
                        crate::method::integrator_title(*i).to_string(),
                    )
                })
                .collect(),
        };
        let (img, _) = pareto_chart(&describe(bench), &legend, &pts, bench.threshold())?;
        let path = dir.join(format!("pareto_{b}.png"));
        img.write_png(&path)?;
        pareto.push((b.to_string(), path));
    }
    // Stability map of the binary collisions.
    let bin: Vec<&Point> = points
        .iter()
        .filter(|p| p.benchmark == Benchmark::Binary.name())
        .collect();
    let mut fams: Vec<String> = Vec::new();
    let mut fam_titles: Vec<(String, String)> = Vec::new();
    let mut dts: Vec<f64> = Vec::new();
    let mut ratios: Vec<f64> = Vec::new();
    for p in &bin {
        let f = p.method.family_label();
        if !fams.contains(&f) {
            fams.push(f);
            fam_titles.push(p.method.family_title());
        }
        if !dts.contains(&p.method.dt_factor) {
            dts.push(p.method.dt_factor);
        }
        if !ratios.contains(&p.size_ratio) {
            ratios.push(p.size_ratio);
        }
    }
    dts.sort_by(f64::total_cmp);
    ratios.sort_by(f64::total_cmp);
    let panels: Vec<MapPanel> = fams
        .iter()
        .zip(&fam_titles)
        .map(|(f, t)| {
            let mut cells = vec![vec![None; dts.len()]; ratios.len()];
            for p in bin.iter().filter(|p| p.method.family_label() == *f) {
                let ri = ratios.iter().position(|r| *r == p.size_ratio).unwrap_or(0);
                let ci = dts
                    .iter()
                    .position(|d| *d == p.method.dt_factor)
                    .unwrap_or(0);
                cells[ri][ci] = Some(match p.status {
                    Status::Stable => GREEN,
                    Status::Inaccurate => ORANGE,
                    Status::Unstable => RED,
                });
            }
            MapPanel {
                title: t.clone(),
                dt_factors: dts.clone(),
                ratios: ratios.clone(),
                cells,
            }
        })
        .collect();
    let pct = BINARY_THRESHOLD * 100.0;
    let titles = Titles {
        title: "Stability map: binary collisions, e = 0.5, d = 2 mm and (size ratio × 2 mm)".into(),
        subtitle: vec![
            format!(
                "unstable: the stability guard tripped; inaccurate: e or the contact time off the requested closed form by more than {pct} %"
            ),
            "MFiX nominal-mass damping sizes η and Δt from the D_{P0} = √(d_1 d_2) pair, so pairs of other sizes miss the requested e".into(),
        ],
    };
    let legend = vec![
        (GREEN, "stable".to_string()),
        (ORANGE, format!("inaccurate (error > {pct} %)")),
        (RED, "unstable (guard tripped)".to_string()),
    ];
    let img = stability_map(&titles, &legend, &panels)?;
    let stability = dir.join("stability_map.png");
    img.write_png(&stability)?;
    Ok(Charts { pareto, stability })
}

/// Put the charts (as encoded PNG images under `charts/…`), the Pareto points of every
/// benchmark (`pareto/<benchmark>`: x = log10 wall s, y = log10 error) and a markdown summary
/// into a Rerun recording at `path`.
///
/// # Errors
/// [`StudyError::Record`].
pub fn write_rrd(
    path: &Path,
    charts: &Charts,
    points: &[Point],
    summary: &str,
) -> Result<(), StudyError> {
    let rec = polydem_record::Recording::create(path, "polydem-study")?;
    let rerr = |e: &dyn std::fmt::Display| StudyError::Write {
        path: path.display().to_string(),
        msg: e.to_string(),
    };
    let mut images: Vec<(String, &PathBuf)> = charts
        .pareto
        .iter()
        .map(|(b, p)| (entity::study::pareto_chart(b), p))
        .collect();
    images.push((entity::study::STABILITY_MAP.into(), &charts.stability));
    for (entity, file) in images {
        let img = rerun::EncodedImage::from_file(file).map_err(|e| rerr(&e))?;
        rec.stream()
            .log_static(entity.as_str(), &img)
            .map_err(|e| rerr(&e))?;
    }
    for b in Benchmark::ALL.map(Benchmark::name) {
        let aggs = aggregate(points, b);
        let xy: Vec<[f32; 2]> = aggs
            .iter()
            .filter_map(|a| {
                a.error.map(|e| {
                    [
                        a.wall_s.max(1e-9).log10() as f32,
                        e.max(crate::chart::ERROR_FLOOR).log10() as f32,
                    ]
                })
            })
            .collect();
        if xy.is_empty() {
            continue;
        }
        let labels: Vec<String> = aggs
            .iter()
            .filter(|a| a.error.is_some())
            .map(|a| format!("{}/tc{}", a.family, a.dt_factor))
            .collect();
        rec.stream()
            .log_static(
                entity::study::pareto_points(b),
                &rerun::Points2D::new(xy).with_labels(labels),
            )
            .map_err(|e| rerr(&e))?;
    }
    rec.log_text(entity::study::SUMMARY, summary)?;
    rec.flush()?;
    Ok(())
}

/// A markdown summary: per benchmark the front and the suggested default.
pub fn summary(points: &[Point]) -> String {
    let mut s = String::from("# polydem study\n");
    for bench in Benchmark::ALL {
        let b = bench.name();
        let aggs = aggregate(points, b);
        if aggs.is_empty() {
            continue;
        }
        let th = bench.threshold();
        s += &format!(
            "\n## {b} (inaccurate above {}%)\n\n| method | dt | wall s | particle-steps/s | error | status | front |\n|---|---|---|---|---|---|---|\n",
            th * 100.0
        );
        for a in &aggs {
            s += &format!(
                "| {} | tc/{} | {:.4} | {:.3e} | {} | {} | {} |\n",
                a.family,
                a.dt_factor,
                a.wall_s,
                a.particle_steps_per_s,
                a.error.map_or("-".into(), |e| format!("{e:.3e}")),
                a.status.name(),
                if a.front { "yes" } else { "" }
            );
        }
        match suggestion(&aggs, th) {
            Some(a) => {
                s += &format!(
                    "\nSuggested: {} at tc/{} (cheapest front method within {}%).\n",
                    a.family,
                    a.dt_factor,
                    th * 100.0
                )
            }
            None => s += "\nNo front method is within the threshold.\n",
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::method::{Family, Method};
    use crate::output::Point;

    fn pt(dt: f64, wall: f64, err: Option<f64>) -> Point {
        let f = Family::all()[0];
        Point::new(
            "binary",
            Method::new(f, dt),
            1.0,
            vec![],
            err,
            wall,
            1.0,
            err.is_none(),
            0.05,
        )
    }

    #[test]
    fn front_keeps_only_undominated_stable_points() {
        let pts = vec![
            pt(5.0, 1.0, None),          // unstable: never on the front
            pt(10.0, 2.0, Some(0.1)),    // cheapest stable → front
            pt(20.0, 3.0, Some(0.2)),    // dominated by tc/10
            pt(50.0, 4.0, Some(0.01)),   // front, and within 5 %
            pt(100.0, 8.0, Some(0.001)), // front
        ];
        let a = aggregate(&pts, "binary");
        let front: Vec<f64> = a.iter().filter(|a| a.front).map(|a| a.dt_factor).collect();
        assert_eq!(front, vec![10.0, 50.0, 100.0]);
        assert_eq!(suggestion(&a, 0.05).map(|a| a.dt_factor), Some(50.0));
        assert_eq!(
            a.iter().find(|a| a.dt_factor == 5.0).unwrap().status,
            Status::Unstable
        );
    }
}
