//! Contact laws as small parts: normal (with its damping), tangential, rolling, cohesion.
//!
//! A law is `normal + damping`, `tangential`, `rolling` and `cohesion`, each a small type; the hot loop is
//! generic over the normal and tangential types (static dispatch, as MercuryDPM's species
//! templates) and [`registry`] is the only place that maps keywords to types.
//!
//! Conventions for one contact between particle `i` and partner `j` (another particle or a
//! wall): `normal` is the unit vector from `i` towards `j`, `overlap` δ > 0 while touching,
//! `v_n` the approach speed (positive while closing), `v_t` the tangential velocity of `i`
//! relative to `j` at the contact point. The force on `i` is `−F_n·normal + F_t`.

pub mod cohesion;
pub mod hertz;
pub mod hooke;
pub mod registry;
pub mod rolling;
pub mod tangential;

use polydem_core::Vec3;
use pulp::Simd;

use crate::lanes::{F, V};

pub use cohesion::{CohesionModel, CohesionParams, Cohesive, LaneCohesion, Partner};
pub use hertz::Hertz;
pub use hooke::Hooke;
pub use rolling::RollingModel;
pub use tangential::{LinearHistory, Mindlin, NoFriction};

/// The geometry and kinematics of one contact.
#[derive(Debug, Clone, Copy)]
pub struct ContactGeometry {
    /// Unit normal from `i` towards its partner.
    pub normal: Vec3,
    /// Overlap δ, m (> 0 when touching).
    pub overlap: f64,
    /// Effective radius R* = R_i R_j/(R_i+R_j) (R_i for a wall), m.
    pub r_eff: f64,
    /// Effective mass m* = m_i m_j/(m_i+m_j) (m_i for a wall), kg.
    pub m_eff: f64,
    /// Approach speed along `normal`, m/s (> 0 closing).
    pub v_n: f64,
    /// Tangential relative velocity of `i` at the contact, m/s.
    pub v_t: Vec3,
    /// Time step, s (the tangential spring integrates `v_t·dt`).
    pub dt: f64,
}

/// The normal force of one contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalForce {
    /// Total normal force magnitude pushing the bodies apart, N (negative = attractive).
    pub total: f64,
    /// Its elastic part, N.
    pub elastic: f64,
    /// Current normal stiffness dF/dδ, N/m.
    pub stiffness: f64,
    /// Current normal damping coefficient η_n, kg/s.
    pub damping: f64,
}

/// Resolved parameters of one kind of pair, computed once at setup (no mixing in the loop).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PairParams {
    /// Linear normal stiffness, N/m.
    pub kn: f64,
    /// Linear tangential stiffness, N/m.
    pub kt: f64,
    /// Damping ratio ζ from e: η_n = 2ζ√(k_n m*) (LSD), ζ = −ln e/√(π² + ln² e), 1 at e = 0.
    pub damping_ratio: f64,
    /// MFiX's fixed η_n from the phases' nominal masses, kg/s (used by `mfix` damping).
    pub eta_n_nominal: f64,
    /// η_t / η_n.
    pub etat_fac: f64,
    /// Coulomb friction coefficient.
    pub mu: f64,
    /// Rolling resistance coefficient.
    pub mu_roll: f64,
    /// Effective Young's modulus E*, Pa.
    pub e_star: f64,
    /// Effective shear modulus G*, Pa.
    pub g_star: f64,
    /// Tsuji damping coefficient α(e): F_d = α √(m* K) δ^{1/4} v_n, K = 4/3 E*√R*.
    pub alpha: f64,
    /// Target restitution.
    pub restitution: f64,
}

/// [`ContactGeometry`] of one contact per lane.
#[derive(Debug, Clone, Copy)]
pub struct LaneGeometry<S: Simd> {
    /// Unit normal.
    pub normal: V<S>,
    /// Overlap, m.
    pub overlap: F<S>,
    /// Effective radius, m.
    pub r_eff: F<S>,
    /// Effective mass, kg.
    pub m_eff: F<S>,
    /// Approach speed, m/s.
    pub v_n: F<S>,
    /// Tangential relative velocity, m/s.
    pub v_t: V<S>,
    /// Time step, s.
    pub dt: F<S>,
}

/// [`NormalForce`] per lane.
#[derive(Debug, Clone, Copy)]
pub struct LaneNormal<S: Simd> {
    /// Total normal force, N.
    pub total: F<S>,
    /// Elastic part, N.
    pub elastic: F<S>,
    /// Stiffness, N/m.
    pub stiffness: F<S>,
    /// Damping coefficient, kg/s.
    pub damping: F<S>,
}

/// [`PairParams`] per lane (each lane's pair of phases).
#[derive(Debug, Clone, Copy)]
#[allow(missing_docs)]
pub struct LaneParams<S: Simd> {
    pub kn: F<S>,
    pub kt: F<S>,
    pub damping_ratio: F<S>,
    pub eta_n_nominal: F<S>,
    pub etat_fac: F<S>,
    pub mu: F<S>,
    pub mu_roll: F<S>,
    pub e_star: F<S>,
    pub g_star: F<S>,
    pub alpha: F<S>,
}

impl<S: Simd> LaneParams<S> {
    /// The same parameters in every lane.
    #[inline(always)]
    pub fn splat(s: S, q: &PairParams) -> Self {
        let f = |x: f64| F::splat(s, x);
        Self {
            kn: f(q.kn),
            kt: f(q.kt),
            damping_ratio: f(q.damping_ratio),
            eta_n_nominal: f(q.eta_n_nominal),
            etat_fac: f(q.etat_fac),
            mu: f(q.mu),
            mu_roll: f(q.mu_roll),
            e_star: f(q.e_star),
            g_star: f(q.g_star),
            alpha: f(q.alpha),
        }
    }

    /// Gather the parameters of each lane's pair (`p[l]` for lane `l`; at least as many as
    /// the lanes).
    #[inline(always)]
    pub fn gather(s: S, p: &[&PairParams]) -> Self {
        let g = |f: fn(&PairParams) -> f64| {
            let mut a = [0.0; 8];
            for (x, q) in a.iter_mut().zip(p) {
                *x = f(q);
            }
            F::load(s, &a)
        };
        Self {
            kn: g(|q| q.kn),
            kt: g(|q| q.kt),
            damping_ratio: g(|q| q.damping_ratio),
            eta_n_nominal: g(|q| q.eta_n_nominal),
            etat_fac: g(|q| q.etat_fac),
            mu: g(|q| q.mu),
            mu_roll: g(|q| q.mu_roll),
            e_star: g(|q| q.e_star),
            g_star: g(|q| q.g_star),
            alpha: g(|q| q.alpha),
        }
    }
}

/// A normal contact law with its damping.
pub trait NormalModel: Sync + Send {
    /// Whether the damping force jumps at the start and end of contact (linear dashpot), so
    /// the solver must also evaluate pairs up to |v_n| dt/2 apart (see [`Hooke`]).
    const DASHPOT_JUMPS: bool;
    /// The normal force at this geometry.
    fn force(&self, p: &PairParams, g: &ContactGeometry) -> NormalForce;
    /// Elastic energy stored at overlap `delta`, J.
    fn energy(&self, p: &PairParams, delta: f64, r_eff: f64) -> f64;
    /// Duration of one collision under this law, s, for effective mass `m_eff` and radius
    /// `r_eff` (a wall: the particle's own) meeting at speed `v_impact` (used by laws whose
    /// duration depends on it): what the time step is sized from.
    fn contact_time(&self, p: &PairParams, m_eff: f64, r_eff: f64, v_impact: f64) -> f64;
    /// [`NormalModel::force`] on every lane: the same operations in the same order, branches
    /// as selects, so each lane is bit for bit the scalar result.
    fn force_lanes<S: Simd>(&self, p: &LaneParams<S>, g: &LaneGeometry<S>) -> LaneNormal<S>;
}

/// A tangential contact law with a per-contact spring `xi` (ignored by `NoFriction`).
pub trait TangentialModel: Sync + Send {
    /// Whether this law keeps a spring (and so needs history storage).
    const HISTORY: bool;
    /// Whether this law produces a tangential force (and so torque).
    const ACTIVE: bool;
    /// The tangential force on `i`; updates the spring `xi`.
    fn force(&self, p: &PairParams, g: &ContactGeometry, nf: &NormalForce, xi: &mut Vec3) -> Vec3;
    /// Energy in the spring, J.
    fn energy(&self, p: &PairParams, g: &ContactGeometry, xi: &Vec3) -> f64;
    /// [`TangentialModel::force`] on every lane, bit for bit (see [`NormalModel::force_lanes`]).
    fn force_lanes<S: Simd>(
        &self,
        p: &LaneParams<S>,
        g: &LaneGeometry<S>,
        nf: &LaneNormal<S>,
        xi: &mut V<S>,
    ) -> V<S>;
}

/// ζ from e for a linear oscillator: e = exp(−πζ/√(1−ζ²)) (validation.md §2b); 1 (critical)
/// at e = 0.
pub fn damping_ratio_from_restitution(e: f64) -> f64 {
    if e <= 0.0 {
        return 1.0;
    }
    let l = e.ln();
    -l / (std::f64::consts::PI * std::f64::consts::PI + l * l).sqrt()
}

/// Duration of a linear spring–dashpot contact, π/√(k/m* − (η/2m*)²), s; the undamped
/// half-period π√(m*/k) when the contact is critically or over-damped.
pub fn lsd_contact_time(k: f64, m_eff: f64, eta: f64) -> f64 {
    let w2 = k / m_eff - (eta / (2.0 * m_eff)).powi(2);
    if w2 > 0.0 {
        std::f64::consts::PI / w2.sqrt()
    } else {
        std::f64::consts::PI * (m_eff / k).sqrt()
    }
}

/// Hertz contact time of an elastic impact at speed `v`: 2.87 (m*²/(R* E*² v))^{1/5}
/// (validation.md §2a), s.
pub fn hertz_contact_time(m_eff: f64, r_eff: f64, e_star: f64, v: f64) -> f64 {
    2.868 * (m_eff * m_eff / (r_eff * e_star * e_star * v)).powf(0.2)
}

/// Project the spring onto the plane normal to `n`, keeping its length (so a rotating contact
/// keeps its stored force instead of tilting it out of the tangent plane, which MFiX does not
/// correct).
#[inline(always)]
pub fn rotate_onto_plane(xi: &mut Vec3, n: &Vec3) {
    let len2 = xi.norm_squared();
    if len2 == 0.0 {
        return;
    }
    *xi -= *n * xi.dot(n);
    let new2 = xi.norm_squared();
    if new2 > 0.0 {
        *xi *= (len2 / new2).sqrt();
    }
}
