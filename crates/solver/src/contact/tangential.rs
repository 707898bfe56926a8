//! Tangential parts: `none`, `linear_history`, `mindlin`.
//!
//! Both springs follow the same steps each contact step: the stored spring ξ is rotated onto
//! the current tangent plane (keeping its length), ξ += v_t dt, the trial force is
//! F_t = −k_t ξ − η_t v_t with η_t = etat_fac·η_n, and if |F_t| > μ|F_n| the force is capped at
//! μ|F_n| along the trial direction and the spring reset to the cap, ξ = −F_t/k_t.

use polydem_core::Vec3;

use pulp::Simd;

use super::{
    ContactGeometry, LaneGeometry, LaneNormal, LaneParams, NormalForce, PairParams,
    TangentialModel, rotate_onto_plane,
};
use crate::lanes::{self, F, V};

/// No tangential force.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoFriction;

impl TangentialModel for NoFriction {
    const HISTORY: bool = false;
    const ACTIVE: bool = false;
    #[inline]
    fn force(
        &self,
        _p: &PairParams,
        _g: &ContactGeometry,
        _nf: &NormalForce,
        _xi: &mut Vec3,
    ) -> Vec3 {
        Vec3::zeros()
    }
    fn energy(&self, _p: &PairParams, _g: &ContactGeometry, _xi: &Vec3) -> f64 {
        0.0
    }
    #[inline(always)]
    fn force_lanes<S: Simd>(
        &self,
        _p: &LaneParams<S>,
        g: &LaneGeometry<S>,
        _nf: &LaneNormal<S>,
        _xi: &mut V<S>,
    ) -> V<S> {
        V::zeros(g.dt.simd())
    }
}

#[inline(always)]
fn spring_force(
    kt: f64,
    p: &PairParams,
    g: &ContactGeometry,
    nf: &NormalForce,
    xi: &mut Vec3,
) -> Vec3 {
    rotate_onto_plane(xi, &g.normal);
    *xi += g.v_t * g.dt;
    let eta_t = p.etat_fac * nf.damping;
    let trial = -(*xi * kt) - g.v_t * eta_t;
    let cap = p.mu * nf.total.abs();
    let t2 = trial.norm_squared();
    if t2 > cap * cap {
        let f = trial * (cap / t2.sqrt());
        *xi = if kt > 0.0 { -f / kt } else { Vec3::zeros() };
        f
    } else {
        trial
    }
}

/// [`spring_force`] on every lane, bit for bit.
#[inline(always)]
fn spring_force_lanes<S: Simd>(
    kt: F<S>,
    p: &LaneParams<S>,
    g: &LaneGeometry<S>,
    nf: &LaneNormal<S>,
    xi: &mut V<S>,
) -> V<S> {
    let zero = kt.c(0.0);
    let x = lanes::rotate_onto_plane(*xi, g.normal) + g.v_t.scale(g.dt);
    let eta_t = p.etat_fac * nf.damping;
    let trial = -x.scale(kt) - g.v_t.scale(eta_t);
    let cap = p.mu * nf.total.abs();
    let t2 = trial.norm2();
    let slide = t2.gt(cap * cap);
    let capped = trial.scale(cap / t2.sqrt());
    let x_capped = kt.gt(zero).select3(-capped / kt, V::zeros(kt.simd()));
    *xi = slide.select3(x_capped, x);
    slide.select3(capped, trial)
}

/// Linear spring with history: k_t = kt_fac·k_n, constant (MFiX LSD, LAMMPS `linear_history`).
#[derive(Debug, Clone, Copy, Default)]
pub struct LinearHistory;

impl TangentialModel for LinearHistory {
    const HISTORY: bool = true;
    const ACTIVE: bool = true;
    #[inline(always)]
    fn force(&self, p: &PairParams, g: &ContactGeometry, nf: &NormalForce, xi: &mut Vec3) -> Vec3 {
        spring_force(p.kt, p, g, nf, xi)
    }
    fn energy(&self, p: &PairParams, _g: &ContactGeometry, xi: &Vec3) -> f64 {
        0.5 * p.kt * xi.norm_squared()
    }
    #[inline(always)]
    fn force_lanes<S: Simd>(
        &self,
        p: &LaneParams<S>,
        g: &LaneGeometry<S>,
        nf: &LaneNormal<S>,
        xi: &mut V<S>,
    ) -> V<S> {
        spring_force_lanes(p.kt, p, g, nf, xi)
    }
}

/// Mindlin no-slip spring with history: k_t = 8 G* √(R* δ) (LAMMPS `mindlin`).
#[derive(Debug, Clone, Copy, Default)]
pub struct Mindlin;

impl TangentialModel for Mindlin {
    const HISTORY: bool = true;
    const ACTIVE: bool = true;
    #[inline(always)]
    fn force(&self, p: &PairParams, g: &ContactGeometry, nf: &NormalForce, xi: &mut Vec3) -> Vec3 {
        let kt = 8.0 * p.g_star * (g.r_eff * g.overlap.max(0.0)).sqrt();
        spring_force(kt, p, g, nf, xi)
    }
    fn energy(&self, p: &PairParams, g: &ContactGeometry, xi: &Vec3) -> f64 {
        let kt = 8.0 * p.g_star * (g.r_eff * g.overlap.max(0.0)).sqrt();
        0.5 * kt * xi.norm_squared()
    }
    #[inline(always)]
    fn force_lanes<S: Simd>(
        &self,
        p: &LaneParams<S>,
        g: &LaneGeometry<S>,
        nf: &LaneNormal<S>,
        xi: &mut V<S>,
    ) -> V<S> {
        let kt = g.dt.c(8.0) * p.g_star * (g.r_eff * g.overlap.max0()).sqrt();
        spring_force_lanes(kt, p, g, nf, xi)
    }
}
