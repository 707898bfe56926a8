//! Special functions: the standard normal distribution, its inverse, the regularised
//! incomplete gamma function (chi-square tail) and the Kolmogorov distribution.
//!
//! erf/erfc come from `libm` (a port of musl/FreeBSD msun, full double precision), the
//! inverse normal (refined by one Halley step of ours), ln Γ and the incomplete gamma
//! function from `statrs`; the Kolmogorov
//! distribution (with Stephens' small-sample correction) is ours, since statrs has it only
//! inside its KS test (see ARCHITECTURE.md). The tests check every routine against closed
//! forms and tabulated values.

use std::f64::consts::{PI, SQRT_2};

/// Standard normal density φ(x).
#[inline]
pub fn phi(x: f64) -> f64 {
    (-0.5 * x * x).exp() / (2.0 * PI).sqrt()
}

/// Standard normal CDF Φ(x), accurate in both tails (computed from erfc).
#[inline]
pub fn big_phi(x: f64) -> f64 {
    0.5 * libm::erfc(-x / SQRT_2)
}

/// Upper tail Q(x) = 1 − Φ(x), accurate for large x.
#[inline]
pub fn big_q(x: f64) -> f64 {
    0.5 * libm::erfc(x / SQRT_2)
}

/// Probability Φ(b) − Φ(a) for a ≤ b, computed on the side that avoids cancellation.
pub fn normal_interval(a: f64, b: f64) -> f64 {
    if a >= 0.0 {
        big_q(a) - big_q(b)
    } else if b <= 0.0 {
        big_phi(b) - big_phi(a)
    } else {
        1.0 - big_phi(a) - big_q(b)
    }
}

/// Inverse of the standard normal CDF for p in (0, 1).
///
/// statrs' `erfc_inv` (Boost's rational approximations) gives x = −√2 erfc⁻¹(2p) within
/// 2 ulps; one Halley step on Φ computed through libm's erfc makes the round trip Φ(x) = p
/// as tight as our former Acklam-plus-Halley code, tails included (statrs alone is 1 ulp off
/// at p = 1e-300, which the round trip magnifies x² ≈ 1 400 times). Returns ∓∞ at p = 0 or 1
/// and NaN outside [0, 1].
pub fn inv_phi(p: f64) -> f64 {
    if !(0.0..=1.0).contains(&p) || p.is_nan() {
        return f64::NAN;
    }
    if p == 0.0 {
        return f64::NEG_INFINITY;
    }
    if p == 1.0 {
        return f64::INFINITY;
    }
    let x = -SQRT_2 * statrs::function::erf::erfc_inv(2.0 * p);
    // One Halley step. In the upper half refine on the upper tail so that p close to 1
    // keeps its precision.
    if x <= 0.0 {
        let e = big_phi(x) - p;
        let u = e * (2.0 * PI).sqrt() * (0.5 * x * x).exp();
        x - u / (1.0 + 0.5 * x * u)
    } else {
        let e = big_q(x) - (1.0 - p);
        let u = -e * (2.0 * PI).sqrt() * (0.5 * x * x).exp();
        x - u / (1.0 + 0.5 * x * u)
    }
}

/// Inverse of the upper tail: the x with Q(x) = q, accurate for tiny q.
pub fn inv_q(q: f64) -> f64 {
    if q < 0.5 {
        // Φ(−x) = q  ⇒  x = −Φ⁻¹(q), and Φ⁻¹ is accurate for small arguments.
        -inv_phi(q)
    } else {
        inv_phi(1.0 - q)
    }
}

/// ln Γ(x) for x > 0 (statrs: Lanczos approximation after Pugh 2004, about 16 digits).
pub fn ln_gamma(x: f64) -> f64 {
    statrs::function::gamma::ln_gamma(x)
}

/// Regularised upper incomplete gamma Q(s, x) = Γ(s, x)/Γ(s) for s > 0 (statrs'
/// `gamma_ur`, series and continued fraction after Cephes); 1 for x ≤ 0, NaN for s ≤ 0.
pub fn gamma_q(s: f64, x: f64) -> f64 {
    if !(s > 0.0) || s.is_infinite() || x.is_nan() {
        return f64::NAN;
    }
    if x <= 0.0 {
        return 1.0;
    }
    if x.is_infinite() {
        return 0.0;
    }
    statrs::function::gamma::gamma_ur(s, x)
}

/// Upper tail probability of the chi-square distribution with `dof` degrees of freedom.
pub fn chi2_sf(x: f64, dof: f64) -> f64 {
    gamma_q(0.5 * dof, 0.5 * x)
}

/// p-value of the one-sample Kolmogorov–Smirnov statistic `d` for `n` samples: the
/// asymptotic Kolmogorov distribution with Stephens' (1970) small-sample correction,
/// λ = (√n + 0.12 + 0.11/√n)·D, P = 2 Σ (−1)^(k−1) exp(−2k²λ²). Accurate to about 1e-3 in p
/// for n ≥ 35, and much better for the n ≥ 10³ we use.
pub fn ks_pvalue(d: f64, n: usize) -> f64 {
    let sn = (n as f64).sqrt();
    let lambda = (sn + 0.12 + 0.11 / sn) * d;
    if lambda < 0.2 {
        return 1.0;
    }
    let mut sum = 0.0;
    for k in 1..=200 {
        let k = k as f64;
        let term = (-2.0 * k * k * lambda * lambda).exp();
        sum += if k as u64 % 2 == 1 { term } else { -term };
        if term < 1e-18 {
            break;
        }
    }
    (2.0 * sum).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn normal_cdf_matches_tables() {
        // Reference values: Abramowitz & Stegun table 26.1 / high-precision evaluations.
        assert!((big_phi(0.0) - 0.5).abs() < 1e-16);
        assert!(rel(big_phi(1.0), 0.841_344_746_068_542_9) < 1e-15);
        assert!(rel(big_q(3.0), 1.349_898_031_630_094_6e-3) < 1e-14);
        assert!(rel(big_q(10.0), 7.619_853_024_160_527e-24) < 1e-13);
        assert!(rel(normal_interval(-1.0, 1.0), 0.682_689_492_137_085_9) < 1e-15);
    }

    #[test]
    fn inverse_normal_is_accurate_in_the_tails() {
        for &p in &[
            1e-300,
            1e-100,
            1e-20,
            1e-8,
            0.001,
            0.02425,
            0.1,
            0.5,
            0.9,
            0.975,
            1.0 - 1e-10,
        ] {
            let x = inv_phi(p);
            let back = big_phi(x);
            // Within a few ulps in relative terms on the side where p is small.
            if p < 0.5 {
                assert!(rel(back, p) < 1e-13, "p={p} x={x} back={back}");
            } else {
                assert!(rel(big_q(x), 1.0 - p) < 1e-6, "p={p}");
            }
        }
        assert!(rel(inv_phi(0.975), 1.959_963_984_540_054) < 1e-14);
        // Reference: bisection of Q(x) = 1e-30 on erfc (Python math.erfc), x = 11.464024688443615.
        assert!(rel(inv_q(1e-30), 11.464_024_688_443_615) < 1e-12);
    }

    #[test]
    fn inverse_normal_matches_high_precision_values() {
        // Reference: mpmath 1.3 at 50 digits, root of ln(erfc(−x/√2)/2) = ln p.
        for (p, x) in [
            (1e-300, -37.0470962993612),
            (1e-100, -21.273453560965326),
            (1e-20, -9.262340089798407),
            (1e-10, -6.361340902404057),
            (0.001, -3.0902323061678136),
            (0.1, -1.2815515655446004),
            (0.9, 1.2815515655446004),
            (0.999, 3.0902323061678136),
        ] {
            // Relative error of x: 1e-13 where p carries its full precision; above ½ the
            // rounding of 1 − p alone makes ~1e-13 of x (0.999 holds 1e-3 to 1e-16 abs).
            assert!(rel(inv_phi(p), x) < 1e-13, "p={p}: {} vs {x}", inv_phi(p));
            if p < 0.5 {
                assert!(rel(inv_q(p), -x) < 1e-13, "q={p}");
            }
        }
        assert_eq!(inv_phi(0.5), 0.0);
        assert_eq!(inv_phi(0.0), f64::NEG_INFINITY);
        assert_eq!(inv_phi(1.0), f64::INFINITY);
        assert!(inv_phi(1.5).is_nan() && inv_q(1.5).is_nan());
    }

    #[test]
    fn incomplete_gamma_matches_high_precision_values() {
        // Reference: mpmath 1.3 gammainc(s, x, inf, regularized=True) at 40 digits.
        for (s, x, q) in [
            (5.0, 14.794, 0.0010001119410634818),
            (0.5, 1.92, 0.050043521248705106),
            (0.5, 5.415, 0.0009986863791802587),
            (3.0, 0.1, 0.9998453469297354),
            (10.0, 30.0, 7.121750862815577e-06),
            (2.5, 1.0, 0.8491450360846097),
            (50.0, 45.0, 0.7531979655998298),
            (1.5, 100.0, 4.2185411071920426e-43),
        ] {
            assert!(
                rel(gamma_q(s, x), q) < 1e-12,
                "Q({s}, {x}) = {} vs {q}",
                gamma_q(s, x)
            );
        }
        assert_eq!(gamma_q(2.0, 0.0), 1.0);
        assert_eq!(gamma_q(2.0, f64::INFINITY), 0.0);
        assert!(gamma_q(0.0, 1.0).is_nan());
    }

    #[test]
    fn chi_square_tail_matches_closed_forms() {
        // dof = 2: Q = exp(−x/2) exactly.
        for x in [0.1, 1.0, 5.0, 30.0] {
            assert!(rel(chi2_sf(x, 2.0), (-x / 2.0).exp()) < 1e-12);
        }
        // dof = 1: Q = erfc(√(x/2)).
        for x in [0.5, 3.84, 10.83] {
            assert!(rel(chi2_sf(x, 1.0), libm::erfc((x / 2.0).sqrt())) < 1e-11);
        }
        // Tabulated critical value: chi2(0.001; 10) = 29.588.
        assert!((chi2_sf(29.588, 10.0) - 0.001).abs() < 2e-6);
        assert!(rel(ln_gamma(10.0), (362_880.0f64).ln()) < 1e-14);
    }

    #[test]
    fn kolmogorov_critical_values() {
        // Asymptotic critical values: λ = 1.36 (α = 0.05), 1.95 (α = 0.001).
        let n = 1_000_000;
        let sn = (n as f64).sqrt();
        assert!((ks_pvalue(1.358_1 / sn, n) - 0.05).abs() < 1e-3);
        assert!((ks_pvalue(1.949_6 / sn, n) - 0.001).abs() < 1e-4);
        assert_eq!(ks_pvalue(0.0, 10), 1.0);
    }
}
