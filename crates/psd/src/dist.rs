//! The distributions and their exact truncated properties.

use std::f64::consts::PI;

use crate::error::PsdError;
use crate::special::{big_phi, big_q, inv_phi, inv_q, normal_interval, phi};

/// Which family a [`Psd`] belongs to, with its parameters.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// Every particle has diameter `d`.
    Mono {
        /// Diameter, m.
        d: f64,
    },
    /// Normal with the given mean and standard deviation *before* truncation.
    Normal {
        /// Mean of the untruncated normal, m.
        mean: f64,
        /// Standard deviation of the untruncated normal, m.
        stdev: f64,
    },
    /// Log-normal: ln d is normal(μ, σ) before truncation. `mean`/`stdev` are the physical
    /// moments the user gave (MFiX's LOG_NORMAL keywords).
    LogNormal {
        /// μ of ln d.
        mu: f64,
        /// σ of ln d.
        sigma: f64,
        /// Physical mean of the untruncated distribution, m.
        mean: f64,
        /// Physical standard deviation of the untruncated distribution, m.
        stdev: f64,
    },
    /// Uniform in diameter on [min, max] (MFiX's undocumented UNIFORM).
    Uniform,
    /// Tabulated: a piecewise distribution over rows `x` with number CDF `cdf`.
    Tabulated(Table),
}

/// A tabulated distribution on rows x₀ ≤ x₁ ≤ … ≤ xₙ with number CDF F₀ = 0 ≤ … ≤ Fₙ = 1.
///
/// Inside bin (x_j, x_{j+1}] the number density is ∝ d^w. MFiX's custom PSD files mean
/// w = 0 (probability spread uniformly in diameter); a table converted from the mass basis
/// has w = −3 exactly (see [`crate::basis`]). A bin with x_j = x_{j+1} and positive
/// probability is a point mass at x_j.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Diameters, m, non-decreasing.
    pub x: Vec<f64>,
    /// Number CDF at each row, from exactly 0 to exactly 1.
    pub cdf: Vec<f64>,
    /// Exponent of the density within each bin (0 = uniform in diameter).
    pub w: i32,
}

impl Table {
    /// Build and check a table.
    pub fn new(x: Vec<f64>, cdf: Vec<f64>, w: i32) -> Result<Self, PsdError> {
        let bad = |s: String| Err(PsdError::BadTable(s));
        if x.len() != cdf.len() {
            return bad(format!(
                "{} diameters but {} CDF values",
                x.len(),
                cdf.len()
            ));
        }
        if x.len() < 2 {
            return bad("need at least 2 rows".into());
        }
        for (j, (&xj, &fj)) in x.iter().zip(&cdf).enumerate() {
            if !xj.is_finite() || !fj.is_finite() {
                return bad(format!("row {j} is not finite"));
            }
            if xj < 0.0 || (xj == 0.0 && w < 0) {
                return bad(format!("row {j}: diameter {xj} is not positive"));
            }
            if j > 0 && (xj < x[j - 1] || fj < cdf[j - 1]) {
                return bad(format!("row {j}: diameters and CDF must be non-decreasing"));
            }
        }
        if cdf[0] != 0.0 || cdf[cdf.len() - 1] != 1.0 {
            return bad("CDF must start at exactly 0 and end at exactly 1".into());
        }
        let t = Table { x, cdf, w };
        if t.x[t.x.len() - 1] <= 0.0 {
            return bad("the largest diameter must be > 0".into());
        }
        Ok(t)
    }

    /// Number of bins (rows − 1).
    pub fn bins(&self) -> usize {
        self.x.len() - 1
    }

    /// Probability of bin j.
    pub fn p(&self, j: usize) -> f64 {
        self.cdf[j + 1] - self.cdf[j]
    }

    /// ∫_a^b t^e dt.
    fn int_pow(a: f64, b: f64, e: i32) -> f64 {
        if e == -1 {
            (b / a).ln()
        } else {
            let e1 = e + 1;
            (b.powi(e1) - a.powi(e1)) / f64::from(e1)
        }
    }

    /// Normalisation of the within-bin shape of bin j (∫ d^w over the bin).
    fn norm(&self, j: usize) -> f64 {
        Self::int_pow(self.x[j], self.x[j + 1], self.w)
    }

    fn raw_moment(&self, k: u32) -> f64 {
        let mut m = 0.0;
        for j in 0..self.bins() {
            let p = self.p(j);
            if p == 0.0 {
                continue;
            }
            let (a, b) = (self.x[j], self.x[j + 1]);
            if a == b {
                m += p * a.powi(k as i32);
            } else {
                m += p * Self::int_pow(a, b, k as i32 + self.w) / self.norm(j);
            }
        }
        m
    }

    fn cdf_at(&self, d: f64) -> f64 {
        let n = self.x.len();
        if d < self.x[0] {
            return 0.0;
        }
        if d >= self.x[n - 1] {
            return 1.0;
        }
        // Last row with x_j ≤ d.
        let j = self.x.partition_point(|&v| v <= d) - 1;
        let (a, b) = (self.x[j], self.x[j + 1]);
        if a == b {
            return self.cdf[j + 1];
        }
        self.cdf[j] + self.p(j) * Self::int_pow(a, d, self.w) / self.norm(j)
    }

    fn pdf_at(&self, d: f64) -> f64 {
        let n = self.x.len();
        if d < self.x[0] || d > self.x[n - 1] {
            return 0.0;
        }
        let j = (self.x.partition_point(|&v| v < d)).clamp(1, n - 1) - 1;
        let (a, b) = (self.x[j], self.x[j + 1]);
        if a == b {
            return 0.0;
        }
        self.p(j) * d.powi(self.w) / self.norm(j)
    }

    /// Inverse CDF for u in (0, 1]: the bin j with F_j < u ≤ F_{j+1} (so zero-probability
    /// bins are never chosen), then the within-bin inverse.
    pub(crate) fn quantile(&self, u: f64) -> f64 {
        let n = self.x.len();
        let u = u.clamp(0.0, 1.0);
        if u <= 0.0 {
            // MFiX leaves u = 0 undefined; the limit from above is the first row with
            // probability after it.
            let j = (0..n - 1).find(|&j| self.p(j) > 0.0).unwrap_or(0);
            return self.x[j];
        }
        // First index with cdf ≥ u, minus one.
        let j = (self.cdf.partition_point(|&f| f < u).max(1) - 1).min(n - 2);
        let (a, b) = (self.x[j], self.x[j + 1]);
        let p = self.p(j);
        if a == b || p == 0.0 {
            return a;
        }
        let g = ((u - self.cdf[j]) / p).clamp(0.0, 1.0);
        let d = match self.w {
            0 => a + g * (b - a),
            -1 => a * (b / a).powf(g),
            w => {
                let e1 = f64::from(w + 1);
                (a.powf(e1) + g * (b.powf(e1) - a.powf(e1))).powf(1.0 / e1)
            }
        };
        d.clamp(a, b)
    }
}

/// A validated, truncated, number-basis particle size distribution of diameters (m).
///
/// Truncation has MFiX's meaning: the distribution restricted to [min, max] and
/// renormalised (MFiX redraws until the value falls inside), never values clipped onto the
/// bounds. All properties are exact for the truncated distribution.
#[derive(Debug, Clone, PartialEq)]
pub struct Psd {
    shape: Shape,
    min: f64,
    max: f64,
    /// Standardised bounds (normal and log-normal).
    alpha: f64,
    beta: f64,
    /// Probability of the window under the untruncated distribution.
    mass: f64,
}

fn finite(name: &'static str, v: f64) -> Result<f64, PsdError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(PsdError::NotFinite { name, value: v })
    }
}

fn positive(name: &'static str, v: f64) -> Result<f64, PsdError> {
    finite(name, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(PsdError::NotPositive { name, value: v })
    }
}

/// Log-normal μ and σ of ln d from the physical mean m and standard deviation s:
/// μ = ln(m²/√(m²+s²)), σ = √ln(1+s²/m²).
pub fn lognormal_params(mean: f64, stdev: f64) -> (f64, f64) {
    let m2 = mean * mean;
    let mu = (m2 / (m2 + stdev * stdev).sqrt()).ln();
    let sigma = (1.0 + stdev * stdev / m2).ln().sqrt();
    (mu, sigma)
}

impl Psd {
    /// Normal with the given mean and standard deviation, truncated to [min, max]
    /// (defaults mean ∓ 3·stdev, as MFiX).
    pub fn normal(
        mean: f64,
        stdev: f64,
        min: Option<f64>,
        max: Option<f64>,
    ) -> Result<Psd, PsdError> {
        finite("mean", mean)?;
        positive("stdev", stdev)?;
        let (lo, why) = match min {
            Some(v) => (finite("min", v)?, ""),
            None => (mean - 3.0 * stdev, " (defaulted to mean − 3·stdev)"),
        };
        let hi = match max {
            Some(v) => finite("max", v)?,
            None => mean + 3.0 * stdev,
        };
        check_bounds(lo, hi, why)?;
        let alpha = (lo - mean) / stdev;
        let beta = (hi - mean) / stdev;
        Self::finish(Shape::Normal { mean, stdev }, lo, hi, alpha, beta)
    }

    /// Log-normal given by the *physical* mean and standard deviation of the diameter,
    /// truncated to [min, max] (defaults exp(μ ∓ 3σ), as MFiX).
    pub fn lognormal(
        mean: f64,
        stdev: f64,
        min: Option<f64>,
        max: Option<f64>,
    ) -> Result<Psd, PsdError> {
        positive("mean", mean)?;
        positive("stdev", stdev)?;
        let (mu, sigma) = lognormal_params(mean, stdev);
        Self::lognormal_mu_sigma_inner(mu, sigma, mean, stdev, min, max)
    }

    /// Log-normal given by μ and σ of ln d directly.
    pub fn lognormal_mu_sigma(
        mu: f64,
        sigma: f64,
        min: Option<f64>,
        max: Option<f64>,
    ) -> Result<Psd, PsdError> {
        finite("mu", mu)?;
        positive("sigma", sigma)?;
        let mean = (mu + 0.5 * sigma * sigma).exp();
        let stdev = mean * ((sigma * sigma).exp() - 1.0).sqrt();
        Self::lognormal_mu_sigma_inner(mu, sigma, mean, stdev, min, max)
    }

    fn lognormal_mu_sigma_inner(
        mu: f64,
        sigma: f64,
        mean: f64,
        stdev: f64,
        min: Option<f64>,
        max: Option<f64>,
    ) -> Result<Psd, PsdError> {
        let lo = match min {
            Some(v) => finite("min", v)?,
            None => (mu - 3.0 * sigma).exp(),
        };
        let hi = match max {
            Some(v) => finite("max", v)?,
            None => (mu + 3.0 * sigma).exp(),
        };
        check_bounds(lo, hi, "")?;
        let alpha = (lo.ln() - mu) / sigma;
        let beta = (hi.ln() - mu) / sigma;
        Self::finish(
            Shape::LogNormal {
                mu,
                sigma,
                mean,
                stdev,
            },
            lo,
            hi,
            alpha,
            beta,
        )
    }

    /// Every particle of diameter `d`.
    pub fn mono(d: f64) -> Result<Psd, PsdError> {
        positive("d", d)?;
        Ok(Psd {
            shape: Shape::Mono { d },
            min: d,
            max: d,
            alpha: 0.0,
            beta: 0.0,
            mass: 1.0,
        })
    }

    /// Uniform in diameter on [min, max].
    pub fn uniform(min: f64, max: f64) -> Result<Psd, PsdError> {
        finite("min", min)?;
        finite("max", max)?;
        check_bounds(min, max, "")?;
        Ok(Psd {
            shape: Shape::Uniform,
            min,
            max,
            alpha: 0.0,
            beta: 0.0,
            mass: 1.0,
        })
    }

    /// A tabulated (custom) distribution. Its bounds are the first and last rows.
    pub fn tabulated(table: Table) -> Result<Psd, PsdError> {
        // Support: from the first row that starts a bin with probability, to the last
        // row that ends one.
        let n = table.x.len();
        let first = (0..n - 1).find(|&j| table.p(j) > 0.0).unwrap_or(0);
        let last = (0..n - 1)
            .rev()
            .find(|&j| table.p(j) > 0.0)
            .map_or(n - 1, |j| j + 1);
        let (min, max) = (table.x[first], table.x[last]);
        Ok(Psd {
            shape: Shape::Tabulated(table),
            min,
            max,
            alpha: 0.0,
            beta: 0.0,
            mass: 1.0,
        })
    }

    fn finish(shape: Shape, min: f64, max: f64, alpha: f64, beta: f64) -> Result<Psd, PsdError> {
        let mass = normal_interval(alpha, beta);
        if !(mass > 1e-250) {
            return Err(PsdError::NoProbability { min, max, mass });
        }
        Ok(Psd {
            shape,
            min,
            max,
            alpha,
            beta,
            mass,
        })
    }

    /// The family and its parameters.
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// Smallest diameter that can occur, m.
    pub fn min(&self) -> f64 {
        self.min
    }

    /// Largest diameter that can occur, m.
    pub fn max(&self) -> f64 {
        self.max
    }

    /// Probability of [min, max] under the untruncated distribution (1 for others).
    pub fn window_probability(&self) -> f64 {
        self.mass
    }

    /// Standardised bounds (α, β) of a normal or log-normal (of ln d).
    pub fn standard_bounds(&self) -> (f64, f64) {
        (self.alpha, self.beta)
    }

    /// Cumulative distribution function.
    pub fn cdf(&self, d: f64) -> f64 {
        if d < self.min {
            return 0.0;
        }
        if d >= self.max {
            return 1.0;
        }
        match &self.shape {
            Shape::Mono { .. } => 1.0,
            Shape::Normal { mean, stdev } => {
                normal_interval(self.alpha, (d - mean) / stdev) / self.mass
            }
            Shape::LogNormal { mu, sigma, .. } => {
                normal_interval(self.alpha, (d.ln() - mu) / sigma) / self.mass
            }
            Shape::Uniform => (d - self.min) / (self.max - self.min),
            Shape::Tabulated(t) => t.cdf_at(d),
        }
    }

    /// Probability density (1/m). Zero outside [min, max]; zero for `Mono` (a point mass).
    pub fn pdf(&self, d: f64) -> f64 {
        if d < self.min || d > self.max {
            return 0.0;
        }
        match &self.shape {
            Shape::Mono { .. } => 0.0,
            Shape::Normal { mean, stdev } => phi((d - mean) / stdev) / (stdev * self.mass),
            Shape::LogNormal { mu, sigma, .. } => {
                phi((d.ln() - mu) / sigma) / (d * sigma * self.mass)
            }
            Shape::Uniform => 1.0 / (self.max - self.min),
            Shape::Tabulated(t) => t.pdf_at(d),
        }
    }

    /// Probability of the interval (lo, hi].
    pub fn prob(&self, lo: f64, hi: f64) -> f64 {
        match &self.shape {
            Shape::Normal { mean, stdev } => {
                let a = ((lo - mean) / stdev).max(self.alpha);
                let b = ((hi - mean) / stdev).min(self.beta);
                if b <= a {
                    0.0
                } else {
                    normal_interval(a, b) / self.mass
                }
            }
            Shape::LogNormal { mu, sigma, .. } => {
                if hi <= 0.0 {
                    return 0.0;
                }
                let a = if lo > 0.0 {
                    ((lo.ln() - mu) / sigma).max(self.alpha)
                } else {
                    self.alpha
                };
                let b = ((hi.ln() - mu) / sigma).min(self.beta);
                if b <= a {
                    0.0
                } else {
                    normal_interval(a, b) / self.mass
                }
            }
            _ => (self.cdf(hi) - self.cdf(lo)).max(0.0),
        }
    }

    /// Quantile (inverse CDF) for p in [0, 1]; always inside [min, max].
    pub fn quantile(&self, p: f64) -> f64 {
        let p = if p.is_nan() { 0.5 } else { p.clamp(0.0, 1.0) };
        let d = match &self.shape {
            Shape::Mono { d } => *d,
            Shape::Normal { mean, stdev } => mean + stdev * self.std_quantile(p),
            Shape::LogNormal { mu, sigma, .. } => (mu + sigma * self.std_quantile(p)).exp(),
            Shape::Uniform => self.min + p * (self.max - self.min),
            Shape::Tabulated(t) => t.quantile(p),
        };
        d.clamp(self.min, self.max)
    }

    /// Quantile of the standard normal truncated to [α, β], computed on whichever tail
    /// keeps precision (so a window deep in a tail is still exact).
    pub(crate) fn std_quantile(&self, p: f64) -> f64 {
        let (a, b) = (self.alpha, self.beta);
        let z = if a >= 0.0 {
            // Whole window in the upper tail: work with Q.
            inv_q(big_q(b) + (1.0 - p) * self.mass)
        } else if b <= 0.0 {
            inv_phi(big_phi(a) + p * self.mass)
        } else {
            let t = big_phi(a) + p * self.mass;
            if t < 0.5 {
                inv_phi(t)
            } else {
                inv_q(big_q(b) + (1.0 - p) * self.mass)
            }
        };
        z.clamp(a, b)
    }

    /// Exact raw moment E[d^k] of the truncated distribution.
    pub fn raw_moment(&self, k: u32) -> f64 {
        match &self.shape {
            Shape::Mono { d } => d.powi(k as i32),
            Shape::Normal { mean, stdev } => {
                let m = std_trunc_moments(self.alpha, self.beta, self.mass, k as usize);
                // E[(mean + stdev Z)^k] by the binomial theorem.
                let mut sum = 0.0;
                let mut binom = 1.0;
                for j in 0..=k {
                    sum += binom * mean.powi((k - j) as i32) * stdev.powi(j as i32) * m[j as usize];
                    binom = binom * f64::from(k - j) / f64::from(j + 1);
                }
                sum
            }
            Shape::LogNormal { mu, sigma, .. } => {
                let kf = f64::from(k);
                let ks = kf * sigma;
                (kf * mu + 0.5 * ks * ks).exp() * normal_interval(self.alpha - ks, self.beta - ks)
                    / self.mass
            }
            Shape::Uniform => {
                let (a, b) = (self.min, self.max);
                let k1 = k as i32 + 1;
                (b.powi(k1) - a.powi(k1)) / (f64::from(k1) * (b - a))
            }
            Shape::Tabulated(t) => t.raw_moment(k),
        }
    }

    /// Mean diameter, m.
    pub fn mean(&self) -> f64 {
        self.raw_moment(1)
    }

    /// Standard deviation of the diameter, m.
    pub fn stdev(&self) -> f64 {
        match &self.shape {
            Shape::Normal { stdev, .. } => {
                // In standard units, to keep precision for narrow windows.
                let m = std_trunc_moments(self.alpha, self.beta, self.mass, 2);
                stdev * (m[2] - m[1] * m[1]).max(0.0).sqrt()
            }
            _ => {
                let m1 = self.raw_moment(1);
                (self.raw_moment(2) - m1 * m1).max(0.0).sqrt()
            }
        }
    }

    /// Mean particle volume π/6·E[d³], m³ (exact; MFiX estimates it from 10⁵ samples).
    pub fn mean_volume(&self) -> f64 {
        PI / 6.0 * self.raw_moment(3)
    }

    /// Sauter mean diameter d32 = E[d³]/E[d²], m.
    pub fn d32(&self) -> f64 {
        self.raw_moment(3) / self.raw_moment(2)
    }

    /// De Brouckere mean diameter d43 = E[d⁴]/E[d³], m.
    pub fn d43(&self) -> f64 {
        self.raw_moment(4) / self.raw_moment(3)
    }

    /// Number-basis percentiles d10, d50, d90, m.
    pub fn d10_d50_d90(&self) -> [f64; 3] {
        [self.quantile(0.1), self.quantile(0.5), self.quantile(0.9)]
    }
}

fn check_bounds(lo: f64, hi: f64, why: &'static str) -> Result<(), PsdError> {
    if lo <= 0.0 {
        return Err(PsdError::MinNotPositive { min: lo, why });
    }
    if lo >= hi {
        return Err(PsdError::EmptyRange { min: lo, max: hi });
    }
    Ok(())
}

/// Moments E[Z^j], j = 0..=k, of the standard normal truncated to [a, b] with probability
/// `mass`: M₀ = 1, M₁ = (φ(a) − φ(b))/P, M_j = (j−1)M_{j−2} + (a^{j−1}φ(a) − b^{j−1}φ(b))/P.
fn std_trunc_moments(a: f64, b: f64, mass: f64, k: usize) -> Vec<f64> {
    let (pa, pb) = (phi(a), phi(b));
    let mut m = vec![0.0; k.max(1) + 1];
    m[0] = 1.0;
    m[1] = (pa - pb) / mass;
    for j in 2..=k {
        let jm1 = (j - 1) as i32;
        let ta = if pa == 0.0 { 0.0 } else { a.powi(jm1) * pa };
        let tb = if pb == 0.0 { 0.0 } else { b.powi(jm1) * pb };
        m[j] = (j - 1) as f64 * m[j - 2] + (ta - tb) / mass;
    }
    m
}
