//! Beverloo's correlation over a series of silos: W = C ρ_b √g (D − k d)^{5/2}
//! (validation.md §2d) with C and k fitted to the discharge rates of flat-bottomed
//! cylindrical silos with circular orifices of several sizes (`scripts/validate_beverloo.sh`
//! writes `docs/validation/beverloo_runs.csv`).
//!
//! The CSV is tidy: `orifice_d_m,silo_d_m,particle_d_m,seed,time_s,silo_mass_kg,bed_box_kg,
//! bed_box_m3`, one row per monitor sample: the mass of the particles above the floor (in the
//! silo) and the mass in a box inside the bed with its volume (the bulk density ρ_b).
//!
//! The rate of a run is the slope of the silo's mass over its steady window ([`window`]); ρ_b
//! is the mean of the box's mass over its volume in the same window. The fit linearises the
//! correlation: y = (W/(ρ_b √g))^{2/5} = C^{2/5} (D − k d), a straight line in D whose slope
//! gives C and whose intercept on the D axis gives k d (least squares, every run a point).

use std::path::Path;

use super::ValidationError;
use super::peer::{line_fit, mean_sd};
use super::table::Table;

/// Gravity of the runs, m/s².
pub const G: f64 = 9.81;

/// One monitor sample of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Orifice diameter (equal-area, of the polygon), m.
    pub orifice: f64,
    /// Silo diameter (equal-area), m.
    pub silo: f64,
    /// Mean particle diameter, m.
    pub particle: f64,
    /// Seed.
    pub seed: u64,
    /// Time, s.
    pub time: f64,
    /// Mass above the floor, kg.
    pub silo_mass: f64,
    /// Mass in the bulk-density box, kg.
    pub box_mass: f64,
    /// Volume of the box, m³.
    pub box_volume: f64,
}

/// Read `beverloo_runs.csv`.
///
/// # Errors
/// [`ValidationError::Open`] / [`ValidationError::Read`] naming the file, line and field.
pub fn read_csv(path: &Path) -> Result<Vec<Sample>, ValidationError> {
    let t = Table::open_exact(
        path,
        "orifice_d_m,silo_d_m,particle_d_m,seed,time_s,silo_mass_kg,bed_box_kg,bed_box_m3",
    )?;
    t.rows()
        .map(|r| {
            Ok(Sample {
                orifice: r.get(0)?,
                silo: r.get(1)?,
                particle: r.get(2)?,
                seed: r.get(3)?,
                time: r.get(4)?,
                silo_mass: r.get(5)?,
                box_mass: r.get(6)?,
                box_volume: r.get(7)?,
            })
        })
        .collect()
}

/// The steady window of a run, s: from 0.1 s (the bed has settled from its lattice and the
/// flow through the orifice has formed: the first 0.1 s are excluded in every run) to the
/// last sample at which the silo still holds at least half its initial mass.
pub fn window(run: &[&Sample]) -> (f64, f64) {
    let m0 = run.first().map_or(0.0, |s| s.silo_mass);
    let end = run
        .iter()
        .filter(|s| s.silo_mass >= 0.5 * m0)
        .map(|s| s.time)
        .fold(0.0, f64::max);
    (0.1, end)
}

/// One run's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rate {
    /// Orifice diameter, m.
    pub orifice: f64,
    /// Silo diameter, m.
    pub silo: f64,
    /// Mean particle diameter, m.
    pub particle: f64,
    /// Seed.
    pub seed: u64,
    /// Discharge rate, kg/s.
    pub rate: f64,
    /// Bulk density in the box, kg/m³.
    pub bulk_density: f64,
    /// The window, s.
    pub window: (f64, f64),
    /// Relative difference of the rates over the two halves of the window (steadiness).
    pub halves: f64,
}

/// The rate of every run in the file, in the order they appear.
///
/// # Errors
/// [`ValidationError::Data`] when a run has too few samples in its window.
pub fn rates(samples: &[Sample]) -> Result<Vec<Rate>, ValidationError> {
    let mut keys: Vec<(f64, u64)> = Vec::new();
    for s in samples {
        if !keys.iter().any(|k| k.0 == s.orifice && k.1 == s.seed) {
            keys.push((s.orifice, s.seed));
        }
    }
    keys.iter()
        .map(|&(d, seed)| {
            let run: Vec<&Sample> = samples
                .iter()
                .filter(|s| s.orifice == d && s.seed == seed)
                .collect();
            let (a, b) = window(&run);
            let pts: Vec<(f64, f64)> = run.iter().map(|s| (s.time, s.silo_mass)).collect();
            let short = || {
                ValidationError::Data(format!(
                    "orifice {d} m seed {seed}: fewer than 3 samples in [{a}, {b}] s"
                ))
            };
            let (slope, _) = line_fit(&pts, (a, b)).ok_or_else(short)?;
            let mid = 0.5 * (a + b);
            let h1 = line_fit(&pts, (a, mid)).ok_or_else(short)?.0;
            let h2 = line_fit(&pts, (mid, b)).ok_or_else(short)?.0;
            let rho: Vec<f64> = run
                .iter()
                .filter(|s| s.time >= a && s.time <= b)
                .map(|s| s.box_mass / s.box_volume)
                .collect();
            Ok(Rate {
                orifice: d,
                silo: run[0].silo,
                particle: run[0].particle,
                seed,
                rate: -slope,
                bulk_density: mean_sd(&rho).0,
                window: (a, b),
                halves: (h1 - h2).abs() / slope.abs(),
            })
        })
        .collect()
}

/// Beverloo's rate, kg/s.
pub fn beverloo(c: f64, k: f64, rho_b: f64, orifice: f64, particle: f64) -> f64 {
    c * rho_b * G.sqrt() * (orifice - k * particle).max(0.0).powf(2.5)
}

/// The fitted correlation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fit {
    /// Discharge coefficient C.
    pub c: f64,
    /// Empty-annulus coefficient k.
    pub k: f64,
    /// Root-mean-square relative deviation of the runs' rates from the fitted correlation.
    pub rms_rel: f64,
    /// Largest relative deviation.
    pub max_rel: f64,
}

/// Fit C and k to the runs (see the module doc); the particle diameter is the runs' mean.
///
/// # Errors
/// [`ValidationError::Data`] with fewer than two orifice sizes.
pub fn fit(rates: &[Rate]) -> Result<Fit, ValidationError> {
    let mut sizes: Vec<f64> = rates.iter().map(|r| r.orifice).collect();
    sizes.sort_by(f64::total_cmp);
    sizes.dedup();
    if sizes.len() < 2 {
        return Err(ValidationError::Data(
            "a Beverloo fit needs at least two orifice sizes".into(),
        ));
    }
    let pts: Vec<(f64, f64)> = rates
        .iter()
        .map(|r| (r.orifice, (r.rate / (r.bulk_density * G.sqrt())).powf(0.4)))
        .collect();
    let (slope, intercept) = line_fit(&pts, (f64::NEG_INFINITY, f64::INFINITY))
        .ok_or_else(|| ValidationError::Data("a Beverloo fit needs three runs".into()))?;
    let d = rates.iter().map(|r| r.particle).sum::<f64>() / rates.len() as f64;
    let c = slope.powf(2.5);
    let k = -intercept / (slope * d);
    let dev: Vec<f64> = rates
        .iter()
        .map(|r| r.rate / beverloo(c, k, r.bulk_density, r.orifice, d) - 1.0)
        .collect();
    Ok(Fit {
        c,
        k,
        rms_rel: (dev.iter().map(|x| x * x).sum::<f64>() / dev.len() as f64).sqrt(),
        max_rel: dev.iter().fold(0.0, |m: f64, x| m.max(x.abs())),
    })
}

/// The markdown table docs/validation.md shows: per run the orifice, silo, window, rate,
/// bulk density and the ratio to the fitted and to the textbook (C 0.58, k 1.4) correlation,
/// then the fit.
pub fn summary_table(rates: &[Rate], fit: &Fit) -> String {
    let mut out = String::from(
        "| D/d | silo / D | window (s) | W (kg/s) | halves | ρ_b (kg/m³) | W / fit | W / Beverloo (C 0.58, k 1.4) |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in rates {
        let f = beverloo(fit.c, fit.k, r.bulk_density, r.orifice, r.particle);
        let b = beverloo(0.58, 1.4, r.bulk_density, r.orifice, r.particle);
        out += &format!(
            "| {:.1} | {:.2} | {:.2}–{:.2} | {:.4} | {:.1} % | {:.0} | {:.3} | {:.3} |\n",
            r.orifice / r.particle,
            r.silo / r.orifice,
            r.window.0,
            r.window.1,
            r.rate,
            100.0 * r.halves,
            r.bulk_density,
            r.rate / f,
            r.rate / b
        );
    }
    out += &format!(
        "\nFit (least squares of (W/ρ_b√g)^{{2/5}} on D): **C = {:.3}, k = {:.2}**; rms deviation of the runs from it {:.1} %, largest {:.1} %.\n",
        fit.c,
        fit.k,
        100.0 * fit.rms_rel,
        100.0 * fit.max_rel
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fit_recovers_c_and_k_of_exact_beverloo_rates() {
        let d = 3e-3;
        let rates: Vec<Rate> = [6.0, 9.0, 12.0, 16.0, 20.0]
            .iter()
            .map(|&q| {
                let rho = 1450.0 + q;
                Rate {
                    orifice: q * d,
                    silo: 0.2,
                    particle: d,
                    seed: 1,
                    rate: beverloo(0.58, 1.4, rho, q * d, d),
                    bulk_density: rho,
                    window: (0.1, 0.3),
                    halves: 0.0,
                }
            })
            .collect();
        let f = fit(&rates).unwrap();
        assert!(
            (f.c - 0.58).abs() < 1e-12 && (f.k - 1.4).abs() < 1e-10,
            "{f:?}"
        );
        assert!(f.max_rel < 1e-12);
    }
}
