//! Rolling resistance: `none`, `constant` (constant directional torque) and `epsd`.
//!
//! Both act on the relative rolling velocity ω_rel = ω_i − ω_j (ω_i against a wall):
//! - `constant` (model A of Ai et al. 2011, Powder Technol. 206:269): M_r = −μ_r R* |F_n| ω̂_rel
//!   on `i` (and the opposite on `j`). Only applied while |ω_rel| > 0.
//! - `epsd` (elastic–plastic spring–dashpot, model C of Ai et al. 2011, without its viscous
//!   part): a rolling spring M += −k_r Δθ with k_r = 2.25 k_n μ_r² R*², Δθ = ω_rel dt,
//!   capped at μ_r R* |F_n|; the spring is kept per contact like the tangential one.

use polydem_core::Vec3;
use pulp::Simd;

use super::rotate_onto_plane;
use crate::lanes::{self, F, V};

/// Which rolling-resistance law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RollingModel {
    /// No rolling resistance.
    #[default]
    None,
    /// Constant directional torque.
    ConstantTorque,
    /// Elastic–plastic spring (history per contact).
    Epsd,
}

impl RollingModel {
    /// Whether this law keeps a per-contact spring.
    pub fn has_history(self) -> bool {
        self == RollingModel::Epsd
    }

    /// Rolling torque on `i`, N·m. `w_rel` = ω_i − ω_j; `fn_abs` = |F_n|; `kn` the current
    /// normal stiffness; `spring` the per-contact rolling spring (EPSD only).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn torque(
        self,
        mu_r: f64,
        r_eff: f64,
        fn_abs: f64,
        kn: f64,
        normal: &Vec3,
        w_rel: &Vec3,
        dt: f64,
        spring: &mut Vec3,
    ) -> Vec3 {
        match self {
            RollingModel::None => Vec3::zeros(),
            RollingModel::ConstantTorque => {
                // Only the rolling part (perpendicular to the normal); twisting is not resisted.
                let w = w_rel - normal * w_rel.dot(normal);
                let wn = w.norm();
                if wn <= 1e-12 || mu_r <= 0.0 {
                    Vec3::zeros()
                } else {
                    w * (-mu_r * r_eff * fn_abs / wn)
                }
            }
            RollingModel::Epsd => {
                rotate_onto_plane(spring, normal);
                let w = w_rel - normal * w_rel.dot(normal);
                let kr = 2.25 * kn * mu_r * mu_r * r_eff * r_eff;
                let mut m = *spring - w * (kr * dt);
                let cap = mu_r * r_eff * fn_abs;
                let m2 = m.norm_squared();
                if m2 > cap * cap {
                    m *= cap / m2.sqrt();
                }
                *spring = m;
                m
            }
        }
    }

    /// [`RollingModel::torque`] on every lane, bit for bit.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn torque_lanes<S: Simd>(
        self,
        mu_r: F<S>,
        r_eff: F<S>,
        fn_abs: F<S>,
        kn: F<S>,
        normal: V<S>,
        w_rel: V<S>,
        dt: F<S>,
        spring: &mut V<S>,
    ) -> V<S> {
        let zero = dt.c(0.0);
        match self {
            RollingModel::None => V::zeros(dt.simd()),
            RollingModel::ConstantTorque => {
                let w = w_rel - normal.scale(w_rel.dot(normal));
                let wn = w.norm2().sqrt();
                let m = w.scale(-mu_r * r_eff * fn_abs / wn);
                let off = wn.le(dt.c(1e-12)).or(mu_r.le(zero));
                off.select3(V::zeros(dt.simd()), m)
            }
            RollingModel::Epsd => {
                let sp = lanes::rotate_onto_plane(*spring, normal);
                let w = w_rel - normal.scale(w_rel.dot(normal));
                let kr = dt.c(2.25) * kn * mu_r * mu_r * r_eff * r_eff;
                let m = sp - w.scale(kr * dt);
                let cap = mu_r * r_eff * fn_abs;
                let m2 = m.norm2();
                let m = m2.gt(cap * cap).select3(m.scale(cap / m2.sqrt()), m);
                *spring = m;
                m
            }
        }
    }
}
