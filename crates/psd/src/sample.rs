//! Sampling diameters from a [`Psd`].
//!
//! - Normal and log-normal: when the truncation window holds at least
//!   [`REJECTION_MIN_ACCEPTANCE`] of the probability, draw standard normals (ziggurat) and
//!   redraw until inside, exactly as MFiX's rejection loop does (bounds inclusive); below
//!   that, invert the CDF of the truncated distribution so that a narrow window of a wide
//!   distribution costs the same as any other (MFiX would loop ~1/P times per sample).
//! - Uniform: min + (max − min)·u. Custom tables: the inverse of the piecewise CDF with u
//!   in (0, 1], so a value is never outside [x₁, xₙ] and flat parts are never chosen.
//!
//! No allocation per sample. The stream of values is a pure function of the RNG state.

use rand::{Rng, RngExt as _};
use rand_distr::{Distribution as _, StandardNormal};

use crate::dist::{Psd, Shape};

/// Window probability below which inverse-CDF sampling replaces rejection.
pub const REJECTION_MIN_ACCEPTANCE: f64 = 0.25;

/// Draws diameters from a [`Psd`]. Cheap to clone; holds no RNG itself.
#[derive(Debug, Clone)]
pub struct Sampler {
    psd: Psd,
    kind: Kind,
}

#[derive(Debug, Clone, Copy)]
enum Kind {
    Const(f64),
    RejectNormal {
        mean: f64,
        stdev: f64,
        lo: f64,
        hi: f64,
    },
    RejectLog {
        mu: f64,
        sigma: f64,
        lo: f64,
        hi: f64,
    },
    Inverse,
    Uniform {
        lo: f64,
        span: f64,
    },
}

impl Sampler {
    /// A sampler for `psd`.
    pub fn new(psd: &Psd) -> Self {
        let accept = psd.window_probability() >= REJECTION_MIN_ACCEPTANCE;
        let kind = match psd.shape() {
            Shape::Mono { d } => Kind::Const(*d),
            Shape::Normal { mean, stdev } if accept => Kind::RejectNormal {
                mean: *mean,
                stdev: *stdev,
                lo: psd.min(),
                hi: psd.max(),
            },
            Shape::LogNormal { mu, sigma, .. } if accept => {
                let (a, b) = psd.standard_bounds();
                Kind::RejectLog {
                    mu: *mu,
                    sigma: *sigma,
                    lo: a,
                    hi: b,
                }
            }
            Shape::Uniform => Kind::Uniform {
                lo: psd.min(),
                span: psd.max() - psd.min(),
            },
            _ => Kind::Inverse,
        };
        Sampler {
            psd: psd.clone(),
            kind,
        }
    }

    /// True when this sampler inverts the CDF rather than rejecting.
    pub fn uses_inverse_cdf(&self) -> bool {
        matches!(self.kind, Kind::Inverse)
    }

    /// The distribution sampled.
    pub fn psd(&self) -> &Psd {
        &self.psd
    }

    /// One diameter, m.
    #[inline]
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        match self.kind {
            Kind::Const(d) => d,
            Kind::RejectNormal {
                mean,
                stdev,
                lo,
                hi,
            } => loop {
                let z: f64 = StandardNormal.sample(rng);
                let d = mean + stdev * z;
                if (lo..=hi).contains(&d) {
                    return d;
                }
            },
            Kind::RejectLog { mu, sigma, lo, hi } => loop {
                let z: f64 = StandardNormal.sample(rng);
                if (lo..=hi).contains(&z) {
                    return (mu + sigma * z).exp().clamp(self.psd.min(), self.psd.max());
                }
            },
            Kind::Uniform { lo, span } => lo + span * rng.random::<f64>(),
            Kind::Inverse => {
                // u in (0, 1].
                let u = 1.0 - rng.random::<f64>();
                self.psd.quantile(u)
            }
        }
    }

    /// Fill `out` with diameters.
    pub fn fill<R: Rng + ?Sized>(&self, rng: &mut R, out: &mut [f64]) {
        for d in out {
            *d = self.sample(rng);
        }
    }
}

impl Psd {
    /// A sampler for this distribution.
    pub fn sampler(&self) -> Sampler {
        Sampler::new(self)
    }
}
