//! `hooke`: the linear spring–dashpot (LSD) of MFiX (mfix-semantics.md §4.1–4.2).

use pulp::Simd;

use super::{
    ContactGeometry, LaneGeometry, LaneNormal, LaneParams, NormalForce, NormalModel, PairParams,
    lsd_contact_time,
};
use crate::lanes::F;

/// F_n = k_n δ + η_n v_n, not clamped (the small attractive force at the end of a fast
/// contact is kept, as in MFiX, which is what makes e exact).
///
/// With `mfix = false`, η_n = 2ζ√(k_n m*) from the actual pair's m*, so every pair recovers
/// its e whatever its size. With `mfix = true`, η_n is MFiX's fixed value from the phases'
/// nominal (`D_P0`) masses, so under a PSD the real e depends on the sizes.
#[derive(Debug, Clone, Copy, Default)]
pub struct Hooke {
    /// Use MFiX's nominal-mass damping.
    pub mfix: bool,
}

impl Hooke {
    /// The normal damping coefficient η_n of a contact of effective mass `m_eff`, kg/s.
    #[inline(always)]
    fn eta(&self, p: &PairParams, m_eff: f64) -> f64 {
        if self.mfix {
            p.eta_n_nominal
        } else {
            2.0 * p.damping_ratio * (p.kn * m_eff).sqrt()
        }
    }
}

impl NormalModel for Hooke {
    const DASHPOT_JUMPS: bool = true;
    #[inline(always)]
    fn force(&self, p: &PairParams, g: &ContactGeometry) -> NormalForce {
        let eta = self.eta(p, g.m_eff);
        let elastic = p.kn * g.overlap.max(0.0);
        // The dashpot force jumps between 0 and ηv where the contact starts and ends, so a
        // kick whose window [t − dt/2, t + dt/2] straddles that instant would apply it for
        // the whole window: a first-order error in e (up to 2ζω·dt, ±4 % at e = 0.1 and
        // dt = t_c/50, measured). The dashpot is applied for the fraction of the window in
        // contact, ½ + δ/(|v_n| dt) clamped to [0, 1] (the solver also evaluates pairs up to
        // |v_n| dt/2 apart for this).
        let w = g.v_n.abs() * g.dt;
        let frac = if g.overlap >= 0.5 * w {
            1.0
        } else if w > 0.0 {
            (0.5 + g.overlap / w).max(0.0)
        } else {
            0.0
        };
        NormalForce {
            total: elastic + eta * g.v_n * frac,
            elastic,
            stiffness: p.kn,
            damping: eta * frac,
        }
    }
    #[inline]
    fn energy(&self, p: &PairParams, delta: f64, _r_eff: f64) -> f64 {
        let d = delta.max(0.0);
        0.5 * p.kn * d * d
    }
    /// The damped oscillator's half-period ([`lsd_contact_time`]); no dependence on the
    /// size or the impact speed.
    fn contact_time(&self, p: &PairParams, m_eff: f64, _r_eff: f64, _v_impact: f64) -> f64 {
        lsd_contact_time(p.kn, m_eff, self.eta(p, m_eff))
    }
    #[inline(always)]
    fn force_lanes<S: Simd>(&self, p: &LaneParams<S>, g: &LaneGeometry<S>) -> LaneNormal<S> {
        let c = |x: f64| F::splat(g.dt.simd(), x);
        let eta = if self.mfix {
            p.eta_n_nominal
        } else {
            c(2.0) * p.damping_ratio * (p.kn * g.m_eff).sqrt()
        };
        let elastic = p.kn * g.overlap.max0();
        let w = g.v_n.abs() * g.dt;
        let partial = w.gt(c(0.0)).select((c(0.5) + g.overlap / w).max0(), c(0.0));
        let frac = g.overlap.ge(c(0.5) * w).select(c(1.0), partial);
        LaneNormal {
            total: elastic + eta * g.v_n * frac,
            elastic,
            stiffness: p.kn,
            damping: eta * frac,
        }
    }
}
