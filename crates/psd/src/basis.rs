//! Number basis and mass basis.
//!
//! Every distribution in polydem is number-based, as MFiX's are: the probability of a
//! diameter is the fraction of *particles*. A measured sieve curve, or a custom table given
//! by mass fraction, is mass-based. [`mass_to_number`] is the one function that converts:
//! f_n(d) ∝ f_m(d)/d³. (MFiX tells users to do this by hand.)

use crate::dist::{Psd, Shape, Table};
use crate::error::PsdError;

/// Bins used when a normal mass distribution has to be tabulated (no closed family).
pub const MASS_NORMAL_BINS: usize = 4096;

/// Basis of a distribution given by the user.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Basis {
    /// Fractions by particle number (MFiX's meaning).
    #[default]
    Number,
    /// Fractions by mass (equivalently volume, at one density).
    Mass,
}

impl std::str::FromStr for Basis {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "number" => Ok(Basis::Number),
            "mass" | "volume" => Ok(Basis::Mass),
            _ => Err(format!("unknown basis {s:?} (number or mass)")),
        }
    }
}

/// Convert a mass-basis distribution to the number basis, f_n(d) ∝ f_m(d)/d³, keeping
/// the truncation window.
///
/// - Mono: unchanged.
/// - Log-normal(μ, σ) by mass is log-normal(μ − 3σ², σ) by number (Hatch–Choate), exact.
/// - Tabulated with within-bin density ∝ d^w becomes ∝ d^(w−3), with bin probabilities
///   re-weighted exactly; uniform is a one-bin table, so exact too.
/// - Normal by mass has no closed number form: it is tabulated on
///   [`MASS_NORMAL_BINS`] equal bins with the exact mass probability per bin and density
///   ∝ d⁻³ within each bin; the relative error of its moments is O(h²) ≈ 1e-8.
pub fn mass_to_number(mass: &Psd) -> Result<Psd, PsdError> {
    match mass.shape() {
        Shape::Mono { .. } => Ok(mass.clone()),
        Shape::LogNormal { mu, sigma, .. } => Psd::lognormal_mu_sigma(
            mu - 3.0 * sigma * sigma,
            *sigma,
            Some(mass.min()),
            Some(mass.max()),
        ),
        Shape::Tabulated(t) => Psd::tabulated(reweight(t)?),
        Shape::Uniform => {
            let t = Table::new(vec![mass.min(), mass.max()], vec![0.0, 1.0], 0)?;
            Psd::tabulated(reweight(&t)?)
        }
        Shape::Normal { .. } => {
            let n = MASS_NORMAL_BINS;
            let (a, b) = (mass.min(), mass.max());
            let x: Vec<f64> = (0..=n).map(|i| a + (b - a) * i as f64 / n as f64).collect();
            let mut cdf: Vec<f64> = x.iter().map(|&d| mass.cdf(d)).collect();
            cdf[0] = 0.0;
            cdf[n] = 1.0;
            for j in 1..=n {
                cdf[j] = cdf[j].max(cdf[j - 1]);
            }
            Psd::tabulated(reweight(&Table::new(x, cdf, 0)?)?)
        }
    }
}

/// Exact mass → number re-weighting of a table: bin j's number probability is
/// ∝ p_j·∫d^(w−3)/∫d^w over the bin (point masses: ∝ p_j/x_j³).
fn reweight(t: &Table) -> Result<Table, PsdError> {
    let n = t.bins();
    let mut q = vec![0.0; n];
    for (j, qj) in q.iter_mut().enumerate() {
        let p = t.p(j);
        if p == 0.0 {
            continue;
        }
        let (a, b) = (t.x[j], t.x[j + 1]);
        if a <= 0.0 {
            return Err(PsdError::BadTable(format!(
                "bin {j} starts at diameter {a}: a mass-basis table needs positive diameters"
            )));
        }
        *qj = if a == b {
            p / (a * a * a)
        } else {
            p * int_pow(a, b, t.w - 3) / int_pow(a, b, t.w)
        };
    }
    let total: f64 = q.iter().sum();
    let mut cdf = Vec::with_capacity(n + 1);
    cdf.push(0.0);
    let mut acc = 0.0;
    for qj in &q {
        acc += qj / total;
        cdf.push(acc.min(1.0));
    }
    cdf[n] = 1.0;
    Table::new(t.x.clone(), cdf, t.w - 3)
}

fn int_pow(a: f64, b: f64, e: i32) -> f64 {
    if e == -1 {
        (b / a).ln()
    } else {
        (b.powi(e + 1) - a.powi(e + 1)) / f64::from(e + 1)
    }
}

/// Mass fraction of the particles of a number-basis PSD in (lo, hi] (for reports).
pub fn mass_fraction(psd: &Psd, lo: f64, hi: f64) -> f64 {
    // ∫ d³ dF over (lo, hi] / E[d³]: 256 sub-intervals, each with its exact probability
    // and d³ taken at its midpoint (relative error O(h²)).
    let lo = lo.max(psd.min());
    let hi = hi.min(psd.max());
    if hi <= lo {
        return 0.0;
    }
    let steps = 256;
    let h = (hi - lo) / steps as f64;
    let mut acc = 0.0;
    for i in 0..steps {
        let a = lo + h * i as f64;
        let b = a + h;
        let m = 0.5 * (a + b);
        acc += m * m * m * psd.prob(a, b);
    }
    acc / psd.raw_moment(3)
}
