//! Maximum-likelihood fits of normal and log-normal distributions to measured diameters,
//! honouring known truncation bounds.
//!
//! The log-likelihood of the truncated family is maximised with Nelder–Mead over
//! (location, ln scale) from the moment estimates; standard errors come from the inverse of
//! the observed information (central-difference Hessian of the log-likelihood at the
//! optimum). Goodness of fit: the Kolmogorov–Smirnov statistic against the fitted
//! (truncated) CDF and its asymptotic p-value — conservative, since the parameters were
//! estimated from the same data (Lilliefors) — and AIC = 2k − 2 ln L with k = 2.

use crate::basis::Basis;
use crate::error::PsdError;
use crate::spec::{PsdSpec, SpecKind};
use crate::special::{big_phi, ks_pvalue, normal_interval};

/// Which family to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// Normal in d.
    Normal,
    /// Normal in ln d.
    LogNormal,
}

/// One fitted parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Name (`mean`, `stdev`, `mu`, `sigma`).
    pub name: &'static str,
    /// Estimate.
    pub value: f64,
    /// Standard error.
    pub se: f64,
}

/// The result of a fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// Family fitted.
    pub family: Family,
    /// Location and scale of the untruncated family: (mean, stdev) for normal, (mu, sigma)
    /// of ln d for log-normal.
    pub params: [Param; 2],
    /// For log-normal: the physical mean and stdev of the untruncated distribution (the
    /// MFiX keywords), with delta-method standard errors.
    pub physical: Option<[Param; 2]>,
    /// Maximised log-likelihood.
    pub log_likelihood: f64,
    /// Akaike information criterion.
    pub aic: f64,
    /// Kolmogorov–Smirnov statistic.
    pub ks_d: f64,
    /// Its p-value.
    pub ks_p: f64,
    /// Sample size.
    pub n: usize,
    /// The fitted distribution as a spec (with the known bounds, if any).
    pub spec: PsdSpec,
}

struct Problem<'a> {
    family: Family,
    data: &'a [f64],
    bounds: Option<(f64, f64)>,
}

impl Problem<'_> {
    fn transform(&self, d: f64) -> f64 {
        match self.family {
            Family::Normal => d,
            Family::LogNormal => d.ln(),
        }
    }

    /// Log-likelihood at location `loc` and scale `scale`.
    fn loglik(&self, loc: f64, scale: f64) -> f64 {
        if !(scale > 0.0) || !loc.is_finite() {
            return f64::NEG_INFINITY;
        }
        let n = self.data.len() as f64;
        let mut s = 0.0;
        let mut jac = 0.0;
        for &d in self.data {
            let z = (self.transform(d) - loc) / scale;
            s += -0.5 * z * z;
            if self.family == Family::LogNormal {
                jac += d.ln();
            }
        }
        let mut ll = s - n * (scale.ln() + 0.5 * (2.0 * std::f64::consts::PI).ln()) - jac;
        if let Some((a, b)) = self.bounds {
            let za = (self.transform(a) - loc) / scale;
            let zb = (self.transform(b) - loc) / scale;
            let z = normal_interval(za, zb);
            if !(z > 0.0) {
                return f64::NEG_INFINITY;
            }
            ll -= n * z.ln();
        }
        ll
    }

    fn cdf(&self, d: f64, loc: f64, scale: f64) -> f64 {
        let z = (self.transform(d) - loc) / scale;
        match self.bounds {
            None => big_phi(z),
            Some((a, b)) => {
                let za = (self.transform(a) - loc) / scale;
                let zb = (self.transform(b) - loc) / scale;
                (normal_interval(za, z.clamp(za, zb)) / normal_interval(za, zb)).clamp(0.0, 1.0)
            }
        }
    }
}

/// Fit `family` to `data` (diameters, m). `bounds` are known truncation bounds, if any: the
/// data must lie inside them.
pub fn fit(data: &[f64], family: Family, bounds: Option<(f64, f64)>) -> Result<Fit, PsdError> {
    if data.len() < 3 {
        return Err(PsdError::Fit(format!(
            "need at least 3 diameters, got {}",
            data.len()
        )));
    }
    if let Some(bad) = data.iter().find(|d| !d.is_finite() || **d <= 0.0) {
        return Err(PsdError::Fit(format!(
            "diameters must be finite and > 0 (found {bad})"
        )));
    }
    if let Some((a, b)) = bounds {
        if !(a < b) || a <= 0.0 {
            return Err(PsdError::Fit(format!(
                "bounds [{a}, {b}] must satisfy 0 < min < max"
            )));
        }
        if let Some(out) = data.iter().find(|d| **d < a || **d > b) {
            return Err(PsdError::Fit(format!(
                "diameter {out} lies outside the given bounds [{a}, {b}]"
            )));
        }
    }
    let p = Problem {
        family,
        data,
        bounds,
    };
    let n = data.len() as f64;
    let t: Vec<f64> = data.iter().map(|&d| p.transform(d)).collect();
    let m0 = t.iter().sum::<f64>() / n;
    let s0 = (t.iter().map(|v| (v - m0) * (v - m0)).sum::<f64>() / (n - 1.0)).sqrt();
    if !(s0 > 0.0) {
        return Err(PsdError::Fit(
            "all diameters are equal: no spread to fit".into(),
        ));
    }
    // Optimise in (loc/s0, ln scale) so both coordinates are O(1).
    let f = |v: [f64; 2]| -p.loglik(v[0] * s0, v[1].exp());
    let mut best = nelder_mead(f, [m0 / s0, s0.ln()], [0.1, 0.1]);
    // Restart once from the optimum: cheap insurance against a collapsed simplex.
    best = nelder_mead(f, best, [0.01, 0.01]);
    let (loc, scale) = (best[0] * s0, best[1].exp());
    let ll = p.loglik(loc, scale);
    if !ll.is_finite() {
        return Err(PsdError::Fit(
            "the likelihood has no finite maximum for these data and bounds".into(),
        ));
    }
    // Observed information by central differences in (loc, scale).
    let (hl, hs) = (1e-4 * scale, 1e-4 * scale);
    let l = |a: f64, b: f64| p.loglik(a, b);
    let d2l = (l(loc + hl, scale) - 2.0 * ll + l(loc - hl, scale)) / (hl * hl);
    let d2s = (l(loc, scale + hs) - 2.0 * ll + l(loc, scale - hs)) / (hs * hs);
    let dls = (l(loc + hl, scale + hs) - l(loc + hl, scale - hs) - l(loc - hl, scale + hs)
        + l(loc - hl, scale - hs))
        / (4.0 * hl * hs);
    let (ia, ib, ic) = (-d2l, -dls, -d2s);
    let det = ia * ic - ib * ib;
    if !(det > 0.0) {
        return Err(PsdError::Fit(
            "the information matrix is not positive definite (flat likelihood)".into(),
        ));
    }
    let var_loc = ic / det;
    let var_scale = ia / det;
    let cov = -ib / det;
    let (se_loc, se_scale) = (var_loc.sqrt(), var_scale.sqrt());
    // Kolmogorov–Smirnov.
    let mut sorted = data.to_vec();
    sorted.sort_by(f64::total_cmp);
    let mut ks = 0.0f64;
    for (i, &d) in sorted.iter().enumerate() {
        let c = p.cdf(d, loc, scale);
        ks = ks.max((i as f64 + 1.0) / n - c).max(c - i as f64 / n);
    }
    let ks_p = ks_pvalue(ks, data.len());
    let (min, max) = match bounds {
        Some((a, b)) => (Some(a), Some(b)),
        None => (None, None),
    };
    let (params, physical, kind) = match family {
        Family::Normal => (
            [
                Param {
                    name: "mean",
                    value: loc,
                    se: se_loc,
                },
                Param {
                    name: "stdev",
                    value: scale,
                    se: se_scale,
                },
            ],
            None,
            SpecKind::Normal {
                mean: loc,
                stdev: scale,
                min,
                max,
            },
        ),
        Family::LogNormal => {
            let s2 = scale * scale;
            let mean = (loc + 0.5 * s2).exp();
            let es2 = s2.exp();
            let sd = mean * (es2 - 1.0).sqrt();
            // Delta method: ∂mean/∂μ = mean, ∂mean/∂σ = σ·mean;
            // sd = mean·√(e^{σ²}−1): ∂sd/∂μ = sd, ∂sd/∂σ = σ·sd + mean·σ·e^{σ²}/√(e^{σ²}−1).
            let gm = [mean, scale * mean];
            let gs = [sd, scale * sd + mean * scale * es2 / (es2 - 1.0).sqrt()];
            let var = |g: [f64; 2]| {
                g[0] * g[0] * var_loc + 2.0 * g[0] * g[1] * cov + g[1] * g[1] * var_scale
            };
            (
                [
                    Param {
                        name: "mu",
                        value: loc,
                        se: se_loc,
                    },
                    Param {
                        name: "sigma",
                        value: scale,
                        se: se_scale,
                    },
                ],
                Some([
                    Param {
                        name: "mean",
                        value: mean,
                        se: var(gm).sqrt(),
                    },
                    Param {
                        name: "stdev",
                        value: sd,
                        se: var(gs).sqrt(),
                    },
                ]),
                SpecKind::LogNormal {
                    mean,
                    stdev: sd,
                    min,
                    max,
                },
            )
        }
    };
    Ok(Fit {
        family,
        params,
        physical,
        log_likelihood: ll,
        aic: 4.0 - 2.0 * ll,
        ks_d: ks,
        ks_p,
        n: data.len(),
        spec: PsdSpec {
            kind,
            basis: Basis::Number,
        },
    })
}

/// Nelder–Mead minimisation in two dimensions (standard coefficients 1, 2, ½, ½).
///
/// Ours rather than argmin's (the maintained optimiser crate; statrs has none): argmin's
/// Nelder–Mead stops on the spread of the simplex's values alone and, for `Vec<f64>`
/// parameters, brings rand 0.9, rand_xoshiro, paste and web-time into this innermost crate
/// (22.5 s of CPU in a cold scratch build). On Rosenbrock from (−1.2, 1) it stopped 1.4e-7
/// from the minimum at `sd_tolerance` 1e-14, where this one (which also wants the simplex
/// smaller than 1e-10) ends 3e-11 away.
fn nelder_mead(f: impl Fn([f64; 2]) -> f64, x0: [f64; 2], step: [f64; 2]) -> [f64; 2] {
    let mut s = [x0, [x0[0] + step[0], x0[1]], [x0[0], x0[1] + step[1]]];
    let mut fs = [f(s[0]), f(s[1]), f(s[2])];
    for _ in 0..5000 {
        // Order.
        let mut idx = [0usize, 1, 2];
        idx.sort_by(|&a, &b| fs[a].total_cmp(&fs[b]));
        s = [s[idx[0]], s[idx[1]], s[idx[2]]];
        fs = [fs[idx[0]], fs[idx[1]], fs[idx[2]]];
        let spread = (fs[2] - fs[0]).abs();
        let size = (s[2][0] - s[0][0])
            .abs()
            .max((s[2][1] - s[0][1]).abs())
            .max((s[1][0] - s[0][0]).abs().max((s[1][1] - s[0][1]).abs()));
        if spread <= 1e-13 * (1.0 + fs[0].abs()) && size < 1e-10 {
            break;
        }
        let c = [(s[0][0] + s[1][0]) / 2.0, (s[0][1] + s[1][1]) / 2.0];
        let at = |t: f64| [c[0] + t * (s[2][0] - c[0]), c[1] + t * (s[2][1] - c[1])];
        let xr = at(-1.0);
        let fr = f(xr);
        if fr < fs[0] {
            let xe = at(-2.0);
            let fe = f(xe);
            if fe < fr {
                s[2] = xe;
                fs[2] = fe;
            } else {
                s[2] = xr;
                fs[2] = fr;
            }
        } else if fr < fs[1] {
            s[2] = xr;
            fs[2] = fr;
        } else {
            let xc = if fr < fs[2] { at(-0.5) } else { at(0.5) };
            let fc = f(xc);
            if fc < fs[2].min(fr) {
                s[2] = xc;
                fs[2] = fc;
            } else {
                for k in 1..3 {
                    s[k] = [(s[0][0] + s[k][0]) / 2.0, (s[0][1] + s[k][1]) / 2.0];
                    fs[k] = f(s[k]);
                }
            }
        }
    }
    let best = (0..3).min_by(|&a, &b| fs[a].total_cmp(&fs[b])).unwrap_or(0);
    s[best]
}
