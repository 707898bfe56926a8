//! Cohesion: an attraction added to the normal force of a contact, a sub-model of the law as
//! the rolling resistance is: `none`, `vdw` (MFiX's van der Waals), `sjkr` and `sjkr2`
//! (LIGGGHTS' simplified JKR), `dmt` and `jkr` (LAMMPS GRANULAR's adhesive normal models).
//!
//! Each law gives, for one contact, the attraction `F_a` ≥ 0 (N, pulling `i` towards its
//! partner: the normal force becomes F_n − F_a) and the normal force the friction and rolling
//! limits use (`cap`). Gaps are h = −δ (δ the overlap).
//!
//! - `vdw`, as MFiX 21.3 (`calc_force_dem.f`, `calc_collision_wall_mod.f`; facts in
//!   shared/docs/moving-walls.md "Cohesion"): with A the Hamaker constant, D₀ the inner and
//!   D₁ the outer cutoff, a the asperity radius, for h < D₁ and h_c = max(h, D₀) (the plateau
//!   inside D₀ and in overlap): F_a = A R_x/(12 h_c²)·[a/(a + R_y) + 1/(1 + a/h_c)²]. Between
//!   particles R_x = R_y = R_eq = 2R₁R₂/(R₁+R₂); against a wall MFiX writes A R/(6h²) and
//!   4πγ_w R with a/(a + R), i.e. R_x = 2R, R_y = R. MFiX's plateau 2πγR_eq[…] with
//!   γ = A/(24πD₀²) is this formula at h = D₀ (the same value up to rounding). The friction
//!   limit is not changed (MFiX adds the cohesive force beside the contact force).
//! - `sjkr` (LIGGGHTS `cohesion sjkr`): in contact, F_a = k·A with k the cohesion energy
//!   density (J/m³) and A = πa² the area of the disc where the two spheres intersect,
//!   a² = ((R₁+R₂)² − d²)(d² − (R₁−R₂)²)/(4d²) (d the centre distance); against a wall
//!   a² = R² − (R − δ)² = 2Rδ − δ².
//! - `sjkr2` (LIGGGHTS `cohesion sjkr2`): in contact, F_a = k·2πδ(2R*) (R* = R at a wall).
//!   Both SJKR forms reduce the normal force the friction limit sees, LIGGGHTS' default
//!   (`tangential_reduce off`): cap = |F_n − F_a|.
//! - `dmt` (LAMMPS `dmt`): Hertz plus the constant pull-off force F_a = 2πwR* in contact (w the
//!   work of adhesion, J/m²; R* = R at a wall). The friction limit is LAMMPS':
//!   μ|F_ne + 2F_pulloff| with F_ne = F_hertz − F_pulloff the elastic normal force.
//! - `jkr` (LAMMPS `jkr`): the elastic normal force is Johnson–Kendall–Roberts',
//!   F_jkr = 4E*a³/(3R*) − √(8πwE*a³) with the contact radius a from
//!   δ = a²/R* − √(2πwa/E*) (Johnson, Contact Mechanics, 1985, §5.5), solved by 8 Newton steps
//!   from a₀ = √(R* max(δ, 0)) + (9πwR*²/(2E*))^{1/3}, which lies right of the root of this
//!   convex function, so the steps descend monotonically onto it (6 reach the last ulp from
//!   δ = δ_c to 10⁶ δ₀, checked in the tests). The Hertz damping is kept (zero in tension).
//!   Hysteresis: a contact forms when the spheres touch (δ > 0) and then holds in tension
//!   down to δ_c = a_c²/R* − √(2πwa_c/E*), a_c = (9πwR*²/(8E*))^{1/3} (LAMMPS' separation:
//!   the contact radius where the tension is largest, −1.5πwR*, the pull-off force), where
//!   it breaks; a contact that has not formed acts only in overlap. Friction limit as `dmt`,
//!   with F_pulloff = 1.5πwR*.

use pulp::Simd;

use super::{ContactGeometry, LaneGeometry, LaneNormal, NormalForce, PairParams};
use crate::lanes::{F, M};

/// Which cohesion law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CohesionModel {
    /// No cohesion.
    #[default]
    None,
    /// MFiX's van der Waals attraction (with inner and outer cutoffs, asperities).
    Vdw,
    /// LIGGGHTS' `sjkr`: k times the intersection area.
    Sjkr,
    /// LIGGGHTS' `sjkr2`: k times 2πδ(2R*).
    Sjkr2,
    /// LAMMPS' `dmt`: Hertz with a constant pull-off force 2πwR*.
    Dmt,
    /// LAMMPS' `jkr`: the JKR elastic force, contacts holding in tension until they break.
    Jkr,
}

/// The cohesion parameters of one kind of pair (phase–phase or phase–wall), resolved once.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CohesionParams {
    /// Hamaker constant A, J (`vdw`).
    pub hamaker: f64,
    /// Inner cutoff D₀, m (`vdw`): the plateau below it.
    pub inner: f64,
    /// Outer cutoff D₁, m (`vdw`): no force beyond it.
    pub outer: f64,
    /// Asperity radius a, m (`vdw`).
    pub asperities: f64,
    /// Cohesion energy density k, J/m³ (`sjkr`, `sjkr2`).
    pub energy_density: f64,
    /// Work of adhesion w, J/m² (`dmt`, `jkr`; twice LAMMPS' surface energy γ).
    pub work: f64,
}

/// The partner's shape: what the contact areas and the vdW radii need.
#[derive(Debug, Clone, Copy)]
pub enum Partner {
    /// Another particle: the radii of `i` and its partner, m.
    Particle(f64, f64),
    /// A wall (`i`'s radius is the contact's `r_eff`).
    Wall,
}

/// The cohesive part of one contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cohesive {
    /// Attraction F_a ≥ 0, N: the normal force becomes F_n − F_a.
    pub attraction: f64,
    /// The normal force whose magnitude the friction and rolling limits use, N.
    pub cap: f64,
}

/// Newton steps of the JKR contact radius (6 reach the last ulp; two more for margin).
const JKR_NEWTON: usize = 8;

/// JKR's separation distance |δ_c| for work of adhesion `w`, E* `e` and radius `r`, m (0 for
/// w = 0).
pub fn jkr_separation(w: f64, e: f64, r: f64) -> f64 {
    if w <= 0.0 {
        return 0.0;
    }
    let pi = std::f64::consts::PI;
    let ac = (9.0 * pi * w * r * r / (8.0 * e)).cbrt();
    (2.0 * pi * w * ac / e).sqrt() - ac * ac / r
}

/// The JKR elastic normal force at overlap `d` (repulsive > 0), N.
pub fn jkr_force(w: f64, e: f64, r: f64, d: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let b = (9.0 * pi * w * r * r / (2.0 * e)).cbrt();
    let k = 2.0 * pi * w / e;
    let mut a = (r * if d > 0.0 { d } else { 0.0 }).sqrt() + b;
    for _ in 0..JKR_NEWTON {
        let g = a * a / r - (k * a).sqrt() - d;
        let gp = 2.0 * a / r - 0.5 * (k / a).sqrt();
        a -= g / gp;
    }
    let a3 = a * a * a;
    4.0 * e * a3 / (3.0 * r) - (8.0 * pi * w * e * a3).sqrt()
}

impl CohesionModel {
    /// The shortest oscillation this cohesion adds to a contact of effective mass `m_eff` and
    /// radius `r_eff` (`e_star` its E*), s: what the time step must also resolve.
    ///
    /// The rule: only a restoring (positive) stiffness can drive an oscillation the explicit
    /// step must resolve. `vdw`'s force is bounded by its plateau and falls with the gap
    /// (dF_a/dh < 0: it pulls harder the closer, an anti-spring), `sjkr`/`sjkr2`'s grows with
    /// the overlap (it softens the contact: k_n − dF_a/dδ), `dmt`'s is constant: none of
    /// them stiffens a contact, so the normal law's collision time stays the bound (∞ here).
    /// A `jkr` contact is stiffer than Hertz at small load: dF/dδ = 2E*a·(2a^{3/2}/R −
    /// 1.5c)/(2a^{3/2}/R − 0.5c) < 2E*a (c = √(2πw/E*)), so a bond at rest near zero load
    /// (a ≈ a₀ = (9πwR²/(2E*))^{1/3}) oscillates no faster than π√(m*/(2E*a₀)), its
    /// half-period with k = 2E*a₀; larger loads are the impacts the Hertz collision time
    /// is sized for.
    pub fn contact_time(self, c: &CohesionParams, e_star: f64, m_eff: f64, r_eff: f64) -> f64 {
        match self {
            CohesionModel::Jkr if c.work > 0.0 => {
                let pi = std::f64::consts::PI;
                let a0 = (9.0 * pi * c.work * r_eff * r_eff / (2.0 * e_star)).cbrt();
                pi * (m_eff / (2.0 * e_star * a0)).sqrt()
            }
            _ => f64::INFINITY,
        }
    }

    /// Whether this law keeps a per-contact state (JKR's formed flag).
    pub fn has_bond(self) -> bool {
        self == CohesionModel::Jkr
    }

    /// Whether this law needs the `hertz` normal model (its E*).
    pub fn needs_hertz(self) -> bool {
        matches!(self, CohesionModel::Dmt | CohesionModel::Jkr)
    }

    /// How far apart (a gap ≥ 0, m) this contact still attracts: the outer cutoff for `vdw`,
    /// |δ_c| for a formed `jkr` contact, else 0 (contact only).
    #[inline(always)]
    pub fn reach(self, c: &CohesionParams, p: &PairParams, r_eff: f64, formed: bool) -> f64 {
        match self {
            CohesionModel::Vdw => c.outer,
            CohesionModel::Jkr if formed => jkr_separation(c.work, p.e_star, r_eff),
            _ => 0.0,
        }
    }

    /// The cohesive part of one contact at geometry `g` (normal force `nf` from the normal
    /// law), `formed` the JKR flag; beyond its reach (the caller's test) the attraction is 0.
    #[inline(always)]
    pub fn force(
        self,
        c: &CohesionParams,
        p: &PairParams,
        g: &ContactGeometry,
        nf: &NormalForce,
        partner: Partner,
        formed: bool,
    ) -> Cohesive {
        let pi = std::f64::consts::PI;
        let d = g.overlap;
        let none = Cohesive {
            attraction: 0.0,
            cap: nf.total,
        };
        match self {
            CohesionModel::None => none,
            CohesionModel::Vdw => {
                let h = -d;
                if !(h < c.outer) {
                    return none;
                }
                let (rx, ry) = match partner {
                    Partner::Particle(..) => (2.0 * g.r_eff, 2.0 * g.r_eff),
                    Partner::Wall => (2.0 * g.r_eff, g.r_eff),
                };
                let hc = if h > c.inner { h } else { c.inner };
                let a = c.asperities;
                let q = 1.0 + a / hc;
                let f = c.hamaker * rx / (12.0 * hc * hc) * (a / (a + ry) + 1.0 / (q * q));
                Cohesive {
                    attraction: f,
                    cap: nf.total,
                }
            }
            CohesionModel::Sjkr | CohesionModel::Sjkr2 => {
                if !(d > 0.0) {
                    return none;
                }
                let area = if self == CohesionModel::Sjkr2 {
                    2.0 * pi * d * (2.0 * g.r_eff)
                } else {
                    match partner {
                        Partner::Particle(ri, rj) => {
                            let rs = ri + rj;
                            let dist = rs - d;
                            let dr = ri - rj;
                            pi * (rs * rs - dist * dist) * (dist * dist - dr * dr)
                                / (4.0 * dist * dist)
                        }
                        Partner::Wall => pi * (2.0 * g.r_eff * d - d * d),
                    }
                };
                let f = c.energy_density * area;
                Cohesive {
                    attraction: f,
                    cap: nf.total - f,
                }
            }
            CohesionModel::Dmt => {
                if !(d > 0.0) {
                    return none;
                }
                let f = 2.0 * pi * c.work * g.r_eff;
                Cohesive {
                    attraction: f,
                    cap: nf.elastic + f,
                }
            }
            CohesionModel::Jkr => {
                let sep = self.reach(c, p, g.r_eff, formed);
                if !(d > 0.0 || d > -sep) || c.work <= 0.0 {
                    return none;
                }
                let fj = jkr_force(c.work, p.e_star, g.r_eff, d);
                let damp = nf.damping * g.v_n;
                let po = 1.5 * pi * c.work * g.r_eff;
                Cohesive {
                    attraction: nf.total - (fj + damp),
                    cap: fj + 2.0 * po,
                }
            }
        }
    }

    /// [`CohesionModel::force`] between particles on every lane, bit for bit (branches as
    /// selects); `ri`, `rj` the radii, `formed` JKR's flags. Returns (attraction, cap).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn force_lanes<S: Simd>(
        self,
        c: &LaneCohesion<S>,
        e_star: F<S>,
        g: &LaneGeometry<S>,
        nf: &LaneNormal<S>,
        (ri, rj): (F<S>, F<S>),
        formed: M<S>,
    ) -> (F<S>, F<S>) {
        let k = |x: f64| g.dt.c(x);
        let pi = std::f64::consts::PI;
        let zero = k(0.0);
        let d = g.overlap;
        let touching = d.gt(zero);
        match self {
            CohesionModel::None => (zero, nf.total),
            CohesionModel::Vdw => {
                let h = -d;
                let on = h.lt(c.outer);
                let rx = k(2.0) * g.r_eff;
                let hc = h.gt(c.inner).select(h, c.inner);
                let a = c.asperities;
                let q = k(1.0) + a / hc;
                let f = c.hamaker * rx / (k(12.0) * hc * hc) * (a / (a + rx) + k(1.0) / (q * q));
                (on.select(f, zero), nf.total)
            }
            CohesionModel::Sjkr | CohesionModel::Sjkr2 => {
                let area = if self == CohesionModel::Sjkr2 {
                    k(2.0 * pi) * d * (k(2.0) * g.r_eff)
                } else {
                    let rs = ri + rj;
                    let dist = rs - d;
                    let dr = ri - rj;
                    k(pi) * (rs * rs - dist * dist) * (dist * dist - dr * dr)
                        / (k(4.0) * dist * dist)
                };
                let f = c.energy_density * area;
                (
                    touching.select(f, zero),
                    touching.select(nf.total - f, nf.total),
                )
            }
            CohesionModel::Dmt => {
                let f = k(2.0 * pi) * c.work * g.r_eff;
                (
                    touching.select(f, zero),
                    touching.select(nf.elastic + f, nf.total),
                )
            }
            CohesionModel::Jkr => {
                let l = S::F64_LANES;
                let (mut wv, mut ev, mut rv) = ([0.0; 8], [0.0; 8], [0.0; 8]);
                c.work.store(&mut wv);
                e_star.store(&mut ev);
                g.r_eff.store(&mut rv);
                // The cube roots per lane (libm's, as the scalar law's).
                let (mut sep, mut b) = ([0.0; 8], [0.0; 8]);
                for lane in 0..l {
                    let (w, e, r) = (wv[lane], ev[lane], rv[lane]);
                    sep[lane] = jkr_separation(w, e, r);
                    b[lane] = (9.0 * pi * w * r * r / (2.0 * e)).cbrt();
                }
                let (sep, b) = (F::load(g.dt.simd(), &sep), F::load(g.dt.simd(), &b));
                let sep = formed.select(sep, zero);
                let r = g.r_eff;
                let kk = k(2.0 * pi) * c.work / e_star;
                let mut a = (r * d.max0()).sqrt() + b;
                for _ in 0..JKR_NEWTON {
                    let gg = a * a / r - (kk * a).sqrt() - d;
                    let gp = k(2.0) * a / r - k(0.5) * (kk / a).sqrt();
                    a = a - gg / gp;
                }
                let a3 = a * a * a;
                let fj = k(4.0) * e_star * a3 / (k(3.0) * r)
                    - (k(8.0 * pi) * c.work * e_star * a3).sqrt();
                let damp = nf.damping * g.v_n;
                let po = k(1.5 * pi) * c.work * r;
                let on = touching.or(d.gt(-sep)).and(c.work.gt(zero));
                (
                    on.select(nf.total - (fj + damp), zero),
                    on.select(fj + k(2.0) * po, nf.total),
                )
            }
        }
    }

    /// [`CohesionModel::reach`] on every lane (the outer cutoff; JKR's |δ_c| where formed).
    #[inline(always)]
    pub fn reach_lanes<S: Simd>(
        self,
        c: &LaneCohesion<S>,
        e_star: F<S>,
        r_eff: F<S>,
        formed: M<S>,
    ) -> F<S> {
        let zero = r_eff.c(0.0);
        match self {
            CohesionModel::Vdw => c.outer,
            CohesionModel::Jkr => {
                let (mut wv, mut ev, mut rv, mut out) = ([0.0; 8], [0.0; 8], [0.0; 8], [0.0; 8]);
                c.work.store(&mut wv);
                e_star.store(&mut ev);
                r_eff.store(&mut rv);
                for lane in 0..S::F64_LANES {
                    out[lane] = jkr_separation(wv[lane], ev[lane], rv[lane]);
                }
                formed.select(F::load(r_eff.simd(), &out), zero)
            }
            _ => zero,
        }
    }
}

/// [`CohesionParams`] per lane.
#[derive(Debug, Clone, Copy)]
#[allow(missing_docs)]
pub struct LaneCohesion<S: Simd> {
    pub hamaker: F<S>,
    pub inner: F<S>,
    pub outer: F<S>,
    pub asperities: F<S>,
    pub energy_density: F<S>,
    pub work: F<S>,
}

impl<S: Simd> LaneCohesion<S> {
    /// Gather each lane's parameters (`p[l]` for lane `l`; at least as many as the lanes).
    #[inline(always)]
    pub fn gather(s: S, p: &[&CohesionParams]) -> Self {
        let g = |f: fn(&CohesionParams) -> f64| {
            let mut a = [0.0; 8];
            for (x, q) in a.iter_mut().zip(p) {
                *x = f(q);
            }
            F::load(s, &a)
        };
        Self {
            hamaker: g(|q| q.hamaker),
            inner: g(|q| q.inner),
            outer: g(|q| q.outer),
            asperities: g(|q| q.asperities),
            energy_density: g(|q| q.energy_density),
            work: g(|q| q.work),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// JKR's Newton steps: 6 reach the converged radius to the last ulp over δ_c … 10⁶ δ₀, so
    /// the 8 used are converged; the force there matches Johnson's closed forms: zero at
    /// δ₀ = a₀²/(3R), −(8/9)·1.5πwR at δ = 0, −1.5πwR (the pull-off force) at δ_c.
    #[test]
    fn jkr_force_matches_the_closed_forms() {
        let (w, e, r) = (0.1, 1e8, 1e-3);
        let pi = std::f64::consts::PI;
        let a0 = (9.0 * pi * w * r * r / (2.0 * e)).cbrt();
        let d0 = a0 * a0 / (3.0 * r);
        let po = 1.5 * pi * w * r;
        let dc = -jkr_separation(w, e, r);
        // Closed-form tolerances: the Newton result is converged (see below), so only the
        // closed forms' own rounding remains, a few ulps of quantities of order F.
        assert!(
            jkr_force(w, e, r, d0).abs() < 1e-12 * po,
            "{}",
            jkr_force(w, e, r, d0)
        );
        assert!((jkr_force(w, e, r, 0.0) / po + 8.0 / 9.0).abs() < 1e-12);
        assert!((jkr_force(w, e, r, dc) / po + 1.0).abs() < 1e-12);
        // δ_c = −(3/4)·(9/8)^{…}: LAMMPS' separation, (1.0817 − 1.4422)(π²w²R/E*²)^{1/3}.
        let s = (pi * pi * w * w * r / (e * e)).cbrt();
        let closed = (9.0f64 / 8.0).powf(2.0 / 3.0) - 2f64.sqrt() * (9.0f64 / 8.0).powf(1.0 / 6.0);
        assert!((dc / s - closed).abs() < 1e-12, "{} {}", dc / s, closed);
        // Convergence of the Newton steps: 6 and 8 agree to 4 ulps everywhere.
        for d in [dc, 0.5 * dc, 0.0, d0, 10.0 * d0, 1e3 * d0, 1e6 * d0] {
            let b = a0;
            let k = 2.0 * pi * w / e;
            let mut a = (r * d.max(0.0)).sqrt() + b;
            let mut six = 0.0;
            for step in 0..JKR_NEWTON {
                let g = a * a / r - (k * a).sqrt() - d;
                let gp = 2.0 * a / r - 0.5 * (k / a).sqrt();
                a -= g / gp;
                if step == 5 {
                    six = a;
                }
            }
            assert!(
                (six - a).abs() <= 4.0 * f64::EPSILON * a,
                "δ = {d}: {six} vs {a}"
            );
        }
    }

    fn geometry(overlap: f64, r_eff: f64) -> ContactGeometry {
        ContactGeometry {
            normal: polydem_core::Vec3::new(0.0, 0.0, 1.0),
            overlap,
            r_eff,
            m_eff: 1e-6,
            v_n: 0.0,
            v_t: polydem_core::Vec3::zeros(),
            dt: 1e-6,
        }
    }

    /// The vdW plateau equals MFiX's 2πγR_eq[…] with γ = A/(24πD₀²) (within rounding), and
    /// the wall's is MFiX's 4πγR[a/(a+R) + …].
    #[test]
    fn vdw_plateau_is_mfix_surface_energy_form() {
        let c = CohesionParams {
            hamaker: 4e-20,
            inner: 4e-10,
            outer: 1e-7,
            asperities: 1e-8,
            ..CohesionParams::default()
        };
        let nf = NormalForce {
            total: 0.0,
            elastic: 0.0,
            stiffness: 0.0,
            damping: 0.0,
        };
        let p = PairParams::default();
        let r = 1e-4;
        let gamma = c.hamaker / (24.0 * std::f64::consts::PI * c.inner * c.inner);
        let q = 1.0 + c.asperities / c.inner;
        let pair = 2.0
            * std::f64::consts::PI
            * gamma
            * (2.0 * r)
            * (c.asperities / (c.asperities + 2.0 * r) + 1.0 / (q * q));
        let wall = 4.0
            * std::f64::consts::PI
            * gamma
            * r
            * (c.asperities / (c.asperities + r) + 1.0 / (q * q));
        let fp = CohesionModel::Vdw.force(
            &c,
            &p,
            &geometry(1e-6, r),
            &nf,
            Partner::Particle(2.0 * r, 2.0 * r),
            false,
        );
        let fw = CohesionModel::Vdw.force(&c, &p, &geometry(1e-6, r), &nf, Partner::Wall, false);
        // 1e-14: a few roundings of products of order 1 apart.
        assert!(
            (fp.attraction / pair - 1.0).abs() < 1e-14,
            "{} {pair}",
            fp.attraction
        );
        assert!(
            (fw.attraction / wall - 1.0).abs() < 1e-14,
            "{} {wall}",
            fw.attraction
        );
        // Beyond the outer cutoff: nothing.
        let far = CohesionModel::Vdw.force(&c, &p, &geometry(-1e-7, r), &nf, Partner::Wall, false);
        assert_eq!(far.attraction, 0.0);
    }
}
