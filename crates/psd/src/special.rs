//! Special functions: the standard normal distribution, its inverse, the regularised
//! incomplete gamma function (chi-square tail) and the Kolmogorov distribution.
//!
//! erf/erfc come from `libm` (a port of musl/FreeBSD msun, full double precision); the rest
//! is ours. Each routine documents its accuracy and the tests check it against closed forms
//! and tabulated values.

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
/// Acklam's rational approximation (relative error < 1.2e-9) refined by one Halley step on
/// Φ computed through erfc, which brings it to a few ulps over the whole range, tails
/// included. Returns ∓∞ at p = 0 or 1 and NaN outside [0, 1].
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
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    const P_LOW: f64 = 0.02425;
    let x = if p < P_LOW {
        let q = (-2.0 * p.ln()).sqrt();
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    } else if p <= 1.0 - P_LOW {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        let q = (-2.0 * (1.0 - p).ln()).sqrt();
        -(((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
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

/// ln Γ(x) for x > 0 (Lanczos, g = 7, n = 9; relative error < 1e-14 on the range we use).
pub fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const COEF: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection.
        return (PI / (PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = COEF[0];
    let t = x + G + 0.5;
    for (i, c) in COEF.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Regularised upper incomplete gamma Q(s, x) = Γ(s, x)/Γ(s) (series for x < s + 1,
/// Lentz continued fraction otherwise; relative accuracy ~1e-13).
pub fn gamma_q(s: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let ln_pre = s * x.ln() - x - ln_gamma(s);
    if x < s + 1.0 {
        // P by series, Q = 1 − P.
        let mut sum = 1.0 / s;
        let mut term = sum;
        let mut n = s;
        for _ in 0..10_000 {
            n += 1.0;
            term *= x / n;
            sum += term;
            if term.abs() < sum.abs() * 1e-16 {
                break;
            }
        }
        1.0 - sum * ln_pre.exp()
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - s;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10_000 {
            let an = -(i as f64) * (i as f64 - s);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-16 {
                break;
            }
        }
        ln_pre.exp() * h
    }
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
