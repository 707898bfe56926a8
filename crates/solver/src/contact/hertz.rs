//! `hertz` with `tsuji` damping: F_n = max(0, K δ^{3/2} + α √(m* K) δ^{1/4} v_n), K = 4/3 E* √R*.
//!
//! The damping form is Tsuji, Tanaka & Ishida (1992, Powder Technol. 71:239). In this form the
//! restitution depends on α only, not on the impact speed or the sizes: scaling
//! δ = X s, t = T τ with T² = m*/(K X^{1/2}) turns the contact into
//! s'' = −(s^{3/2} + α s^{1/4} s'), the same for every pair. [`alpha_from_restitution`] inverts
//! e(α) numerically on that equation (with the no-tension clamp), which is the exact form of
//! the mapping Thornton et al. (2013, Powder Technol. 233:30) fit with a polynomial; every pair
//! then recovers its e.

use pulp::Simd;

use super::{
    ContactGeometry, LaneGeometry, LaneNormal, LaneParams, NormalForce, NormalModel, PairParams,
    hertz_contact_time,
};
use crate::lanes::F;

/// Hertz normal force with Tsuji damping and no tension.
#[derive(Debug, Clone, Copy, Default)]
pub struct Hertz;

impl NormalModel for Hertz {
    const DASHPOT_JUMPS: bool = false;
    #[inline(always)]
    fn force(&self, p: &PairParams, g: &ContactGeometry) -> NormalForce {
        let d = g.overlap.max(0.0);
        let sqrt_rd = (g.r_eff * d).sqrt();
        let k_h = 4.0 / 3.0 * p.e_star * g.r_eff.sqrt();
        let elastic = 4.0 / 3.0 * p.e_star * sqrt_rd * d;
        let eta = p.alpha * (g.m_eff * k_h).sqrt() * d.sqrt().sqrt();
        NormalForce {
            total: (elastic + eta * g.v_n).max(0.0),
            elastic,
            stiffness: 2.0 * p.e_star * sqrt_rd,
            damping: eta,
        }
    }
    #[inline(always)]
    fn energy(&self, p: &PairParams, delta: f64, r_eff: f64) -> f64 {
        let d = delta.max(0.0);
        // ∫ K δ^{3/2} dδ = 2/5 K δ^{5/2}
        0.4 * 4.0 / 3.0 * p.e_star * (r_eff * d).sqrt() * d * d
    }
    /// The elastic impact's duration at `v_impact` ([`hertz_contact_time`]).
    fn contact_time(&self, p: &PairParams, m_eff: f64, r_eff: f64, v_impact: f64) -> f64 {
        hertz_contact_time(m_eff, r_eff, p.e_star, v_impact)
    }
    #[inline(always)]
    fn force_lanes<S: Simd>(&self, p: &LaneParams<S>, g: &LaneGeometry<S>) -> LaneNormal<S> {
        let c = |x: f64| F::splat(g.dt.simd(), x);
        let d = g.overlap.max0();
        let sqrt_rd = (g.r_eff * d).sqrt();
        let k_h = c(4.0 / 3.0) * p.e_star * g.r_eff.sqrt();
        let elastic = c(4.0 / 3.0) * p.e_star * sqrt_rd * d;
        let eta = p.alpha * (g.m_eff * k_h).sqrt() * d.sqrt().sqrt();
        LaneNormal {
            total: (elastic + eta * g.v_n).max0(),
            elastic,
            stiffness: c(2.0) * p.e_star * sqrt_rd,
            damping: eta,
        }
    }
}

/// Restitution of the dimensionless Hertz–Tsuji contact s'' = −max(0, s^{3/2} + α s^{1/4} s'),
/// s(0) = 0, s'(0) = 1, by RK4 with a step of 1e-4 (the contact lasts about 3.2 units; the
/// result converges to 1e-5, checked in the tests by halving the step).
pub fn restitution_of_alpha(alpha: f64) -> f64 {
    restitution_of_alpha_step(alpha, 1e-4)
}

fn restitution_of_alpha_step(alpha: f64, h: f64) -> f64 {
    let acc = |s: f64, v: f64| -> f64 {
        if s <= 0.0 {
            return 0.0;
        }
        -(s.powf(1.5) + alpha * s.sqrt().sqrt() * v).max(0.0)
    };
    let (mut s, mut v) = (0.0_f64, 1.0_f64);
    for _ in 0..10_000_000 {
        let (k1x, k1v) = (v, acc(s, v));
        let (k2x, k2v) = (v + 0.5 * h * k1v, acc(s + 0.5 * h * k1x, v + 0.5 * h * k1v));
        let (k3x, k3v) = (v + 0.5 * h * k2v, acc(s + 0.5 * h * k2x, v + 0.5 * h * k2v));
        let (k4x, k4v) = (v + h * k3v, acc(s + h * k3x, v + h * k3v));
        let s_new = s + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        let v_new = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if v_new < 0.0 && (s_new <= 0.0 || acc(s_new, v_new) == 0.0) {
            return -v_new;
        }
        if v_new.abs() < 1e-12 && s_new > 0.0 && acc(s_new, v_new).abs() < 1e-14 {
            return 0.0;
        }
        s = s_new;
        v = v_new;
    }
    0.0
}

/// The Tsuji coefficient α giving restitution `e` (bisection on [`restitution_of_alpha`] to
/// 1e-6 in e). e ≥ 1 gives 0; e ≤ 0 gives the value for e = 1e-3 (an exactly zero
/// restitution needs infinite damping in a no-tension law).
pub fn alpha_from_restitution(e: f64) -> f64 {
    if e >= 1.0 {
        return 0.0;
    }
    let e = e.max(1e-3);
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    while restitution_of_alpha(hi) > e && hi < 1e4 {
        lo = hi;
        hi *= 2.0;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if restitution_of_alpha(mid) > e {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-9 * hi.max(1e-9) {
            break;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undamped_contact_is_elastic_and_mapping_converges() {
        // α = 0: energy conserving, e = 1 up to the RK4 error (1e-6 is far above it).
        assert!((restitution_of_alpha(0.0) - 1.0).abs() < 1e-6);
        // Halving the step changes e by < 1e-5: the mapping is converged.
        for a in [0.1, 0.5, 1.5] {
            let d = (restitution_of_alpha_step(a, 1e-4) - restitution_of_alpha_step(a, 5e-5)).abs();
            assert!(d < 1e-5, "alpha {a}: {d}");
        }
        // Monotone: more damping, less restitution.
        let mut prev = 1.0;
        for k in 1..20 {
            let e = restitution_of_alpha(0.1 * f64::from(k));
            assert!(e < prev);
            prev = e;
        }
        for e in [0.1, 0.3, 0.5, 0.7, 0.9, 0.98] {
            let a = alpha_from_restitution(e);
            assert!((restitution_of_alpha(a) - e).abs() < 1e-6);
        }
    }
}
