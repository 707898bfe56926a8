//! Benchmark (a): head-on binary collisions over size ratios.
//!
//! Two spheres of 2 mm and 2·r mm, ρ = 2500 kg/m³, closing at 1 m/s (±0.5 m/s), no
//! friction, requested e = 0.5. LSD: k_n = 1000 N/m; Hertz: E = 1 MPa, ν = 0.3. The
//! collision starts and ends where the gap crosses zero (linear interpolation between
//! steps); e is the ratio of the normal relative speeds after and before.
//!
//! Metrics (relative errors):
//! - `e_err`, `tc_err`: against the *requested* physics — e = 0.5 and, for LSD, the pair's
//!   closed-form t_c = π/√(k/m* − (η/2m*)²) with η = 2ζ√(k m*) (validation.md §2b); for
//!   Hertz, the Tsuji contact duration from [`hertz_reference`].
//! - `e_num_err`, `tc_num_err`: against the method's *own* closed form (for MFiX nominal
//!   damping η = 2ζ√(k m₀*), m₀* the nominal pair mass, so e' = exp(−πζ'/√(1−ζ'²)) with
//!   ζ' = η/(2√(k m*)); the same as above for pair-mass damping): the integration error alone.
//! - `e`, `duration_s`: the measured values.
//!
//! The headline error is max(`e_err`, `tc_err`).

use std::f64::consts::PI;
use std::time::Instant;

use polydem_core::ParticleTable;
use polydem_solver::{
    ContactConfig, PhaseMaterial, Solver, SolverConfig, SolverError, TimeStepRule,
    contact::registry::NormalKind,
    contact::{damping_ratio_from_restitution, hertz::alpha_from_restitution, lsd_contact_time},
};

use crate::method::{Damping, Law, Method};
use crate::output::{Metric, Point};
use crate::{BINARY_THRESHOLD, Progress, StudyError};

/// Density, kg/m³.
pub const RHO: f64 = 2500.0;
/// LSD stiffness, N/m (the hopper tutorial's).
pub const KN: f64 = 1000.0;
/// Requested restitution.
pub const E_REST: f64 = 0.5;
/// Hertz Young's modulus, Pa.
pub const YOUNG: f64 = 1e6;
/// Hertz Poisson ratio.
pub const POISSON: f64 = 0.3;
/// Small diameter, m.
pub const D_SMALL: f64 = 2e-3;
/// Closing speed, m/s.
pub const V_REL: f64 = 1.0;

/// Sphere mass.
pub fn mass(d: f64) -> f64 {
    RHO * PI / 6.0 * d * d * d
}

/// LSD closed form for reduced mass `m` and dashpot `eta`: (e, t_c), t_c the solver's
/// [`lsd_contact_time`]; e = 0 and t_c = ∞ when overdamped.
pub fn lsd_closed_form(m: f64, eta: f64) -> (f64, f64) {
    let w2 = KN / m - (eta / (2.0 * m)).powi(2);
    if w2 <= 0.0 {
        return (0.0, f64::INFINITY);
    }
    let z = eta / (2.0 * (KN * m).sqrt());
    (
        (-PI * z / (1.0 - z * z).sqrt()).exp(),
        lsd_contact_time(KN, m, eta),
    )
}

/// Effective modulus of two equal materials, Pa.
pub fn e_star() -> f64 {
    YOUNG / (2.0 * (1.0 - POISSON * POISSON))
}

/// Hertz–Tsuji reference: (e, duration) of a head-on contact of reduced mass `m`, reduced
/// radius `r`, at closing speed `v`, for Tsuji coefficient `alpha`. Scaling δ = v T s,
/// t = T τ with T = (m/(K √v))^{2/5}, K = 4/3 E*√R, gives s'' = −max(0, s^{3/2} + α s^{1/4} s'),
/// s(0) = 0, s'(0) = 1, integrated here by RK4 (step 1e-4 in τ; halving it changes the
/// duration and e by < 1e-5, see the tests); e = −s'(end).
pub fn hertz_reference(m: f64, r: f64, v: f64, alpha: f64) -> (f64, f64) {
    let (e, tau) = hertz_dimensionless(alpha, 1e-4);
    let k = 4.0 / 3.0 * e_star() * r.sqrt();
    let t = (m / (k * v.sqrt())).powf(0.4);
    (e, tau * t)
}

fn hertz_dimensionless(alpha: f64, h: f64) -> (f64, f64) {
    let acc = |s: f64, v: f64| -> f64 {
        if s <= 0.0 {
            0.0
        } else {
            -(s.powf(1.5) + alpha * s.sqrt().sqrt() * v).max(0.0)
        }
    };
    let (mut s, mut v, mut t) = (0.0_f64, 1.0_f64, 0.0_f64);
    loop {
        let (k1x, k1v) = (v, acc(s, v));
        let (k2x, k2v) = (v + 0.5 * h * k1v, acc(s + 0.5 * h * k1x, v + 0.5 * h * k1v));
        let (k3x, k3v) = (v + 0.5 * h * k2v, acc(s + 0.5 * h * k2x, v + 0.5 * h * k2v));
        let (k4x, k4v) = (v + h * k3v, acc(s + h * k3x, v + h * k3v));
        let s1 = s + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        let v1 = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if t > 0.0 && s1 <= 0.0 {
            // Linear interpolation of the crossing.
            let f = s / (s - s1);
            return (-(v + f * (v1 - v)), t + f * h);
        }
        s = s1;
        v = v1;
        t += h;
        if t > 1e3 {
            return (0.0, f64::INFINITY);
        }
    }
}

/// The pair of one case: diameters, reduced mass and radius, the nominal D_P0.
struct Case {
    d1: f64,
    d2: f64,
    m: f64,
    r: f64,
    d_p0: f64,
}

impl Case {
    fn new(ratio: f64) -> Self {
        let (d1, d2) = (D_SMALL, D_SMALL * ratio);
        let (m1, m2) = (mass(d1), mass(d2));
        Self {
            d1,
            d2,
            m: m1 * m2 / (m1 + m2),
            r: 0.5 * d1 * d2 / (d1 + d2),
            d_p0: (d1 * d2).sqrt(),
        }
    }
    /// Nominal pair mass of two D_P0 particles (MFiX).
    fn m_nominal(&self) -> f64 {
        0.5 * mass(self.d_p0)
    }
}

/// (e, duration) requested, and the method's own closed form.
fn references(m: &Method, c: &Case) -> ((f64, f64), (f64, f64)) {
    match m.law {
        Law::Lsd => {
            let z = damping_ratio_from_restitution(E_REST);
            let target = lsd_closed_form(c.m, 2.0 * z * (KN * c.m).sqrt());
            let own = match m.damping {
                Damping::PairMass => target,
                Damping::MfixNominal => lsd_closed_form(c.m, 2.0 * z * (KN * c.m_nominal()).sqrt()),
            };
            (target, own)
        }
        Law::Hertz => {
            let (e, t) = hertz_reference(c.m, c.r, V_REL, alpha_from_restitution(E_REST));
            ((E_REST, t), (e, t))
        }
    }
}

/// The solver configuration of method `m` for diameters up to `d_max` with `d_p0` nominal
/// (also used by the settling column).
pub fn solver_config(m: &Method, mu: f64, d_p0: f64) -> SolverConfig {
    let mut phase = PhaseMaterial::new(RHO);
    let contact = match m.law {
        Law::Lsd => {
            let mut c = ContactConfig::lsd(KN, E_REST, mu);
            if m.damping == Damping::MfixNominal {
                c.spec.normal = NormalKind::HookeMfix;
                phase.reference_diameter = Some(d_p0);
            }
            c
        }
        Law::Hertz => {
            phase.young_modulus = Some(YOUNG);
            phase.poisson_ratio = Some(POISSON);
            ContactConfig::hertz_mindlin(E_REST, mu)
        }
    };
    let mut cfg = SolverConfig::new(vec![phase], contact);
    cfg.integrator = m.integrator;
    cfg.time_step = match m.damping {
        Damping::PairMass => TimeStepRule::Auto {
            factor: m.dt_factor,
        },
        Damping::MfixNominal => {
            // MFiX DTSOLID: t_c of two nominal particles, nominal damping.
            let mn = 0.5 * mass(d_p0);
            let tc = lsd_contact_time(
                KN,
                mn,
                2.0 * damping_ratio_from_restitution(E_REST) * (KN * mn).sqrt(),
            );
            TimeStepRule::Fixed {
                dt: tc / m.dt_factor,
                force: true,
            }
        }
    };
    cfg
}

/// Outcome of stepping a collision.
struct Measured {
    e: f64,
    duration: f64,
    steps: u64,
    tripped: bool,
}

fn collide(s: &mut Solver, t_max: f64) -> Result<Measured, SolverError> {
    let gap = |s: &Solver| {
        let d = s.diameters();
        (s.positions()[1] - s.positions()[0]).norm() - 0.5 * (d[0] + d[1])
    };
    let speed = |s: &Solver| {
        let n = (s.positions()[1] - s.positions()[0]).normalize();
        (s.velocities()[0] - s.velocities()[1]).dot(&n)
    };
    let v0 = speed(s);
    let (mut t_start, mut t_end) = (None, None);
    let (mut g_prev, mut t_prev) = (gap(s), s.time());
    let mut steps = 0u64;
    let run = |s: &mut Solver, steps: &mut u64| -> Result<bool, SolverError> {
        match s.step() {
            Ok(()) => {
                *steps += 1;
                Ok(false)
            }
            Err(SolverError::Unstable { .. }) => Ok(true),
            Err(e) => Err(e),
        }
    };
    while s.time() < t_max {
        if run(s, &mut steps)? {
            return Ok(Measured {
                e: f64::NAN,
                duration: f64::NAN,
                steps,
                tripped: true,
            });
        }
        let (g, t) = (gap(s), s.time());
        if t_start.is_none() && g < 0.0 {
            t_start = Some(t_prev + (t - t_prev) * g_prev / (g_prev - g));
        }
        if t_start.is_some() && g_prev < 0.0 && g >= 0.0 {
            t_end = Some(t_prev + (t - t_prev) * (-g_prev) / (g - g_prev));
            break;
        }
        g_prev = g;
        t_prev = t;
    }
    // The dashpot may act for part of the next kick window; step clear of it.
    for _ in 0..3 {
        if run(s, &mut steps)? {
            return Ok(Measured {
                e: f64::NAN,
                duration: f64::NAN,
                steps,
                tripped: true,
            });
        }
    }
    let start = t_start.unwrap_or(s.time());
    Ok(Measured {
        e: -speed(s) / v0,
        // Never separated: the time in contact so far (a lower bound).
        duration: t_end.unwrap_or(s.time()) - start,
        steps,
        tripped: false,
    })
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// One collision of method `m` at size ratio `ratio`.
///
/// # Errors
/// [`StudyError::Solver`] when the solver refuses the configuration.
pub fn point(m: &Method, ratio: f64) -> Result<Point, StudyError> {
    let c = Case::new(ratio);
    let err = |source| StudyError::Solver {
        err: Box::new(source),
        benchmark: "binary",
        method: m.label(),
    };
    let ((e_t, tc_t), (e_o, tc_o)) = references(m, &c);
    let mut cfg = solver_config(m, 0.0, c.d_p0);
    cfg.skin = Some(m.skin * c.d1);
    let gap = 0.01 * c.d1;
    let mut p = ParticleTable::default();
    let h = 0.5 * V_REL;
    p.push_moving(
        1,
        1,
        c.d1,
        [-(0.5 * c.d1 + 0.5 * gap), 0.0, 0.0],
        [h, 0.0, 0.0],
    );
    p.push_moving(
        2,
        1,
        c.d2,
        [0.5 * c.d2 + 0.5 * gap, 0.0, 0.0],
        [-h, 0.0, 0.0],
    );
    let mut s = Solver::new(&cfg, &p).map_err(err)?;
    let t_ref = if tc_o.is_finite() { tc_o } else { tc_t };
    // Stepping only: the setup (e.g. Hertz's α(e) inversion) is not part of the method's cost.
    let clock = Instant::now();
    let r = collide(&mut s, gap / V_REL + 20.0 * t_ref).map_err(err)?;
    let wall = clock.elapsed().as_secs_f64();
    let num = |v: f64, own: f64| if own > 0.0 { rel(v, own) } else { v.abs() };
    let metrics = vec![
        Metric {
            name: "e",
            value: Some(r.e),
            reference: Some(e_t),
        },
        Metric {
            name: "duration_s",
            value: Some(r.duration),
            reference: Some(tc_t),
        },
        Metric {
            name: "e_err",
            value: Some(rel(r.e, e_t)),
            reference: None,
        },
        Metric {
            name: "tc_err",
            value: Some(rel(r.duration, tc_t)),
            reference: None,
        },
        Metric {
            name: "e_num_err",
            value: Some(num(r.e, e_o)),
            reference: Some(e_o),
        },
    ];
    // Overdamped own closed form (never separates): no duration to compare with.
    let mut metrics = metrics;
    if tc_o.is_finite() {
        metrics.push(Metric {
            name: "tc_num_err",
            value: Some(rel(r.duration, tc_o)),
            reference: Some(tc_o),
        });
    }
    let headline = rel(r.e, e_t).max(rel(r.duration, tc_t));
    Ok(Point::new(
        "binary",
        *m,
        ratio,
        metrics,
        Some(headline),
        wall,
        2.0 * r.steps as f64,
        r.tripped,
        BINARY_THRESHOLD,
    ))
}

/// Every point of benchmark (a).
///
/// # Errors
/// As [`point`].
pub fn run(
    grid: &crate::Grid,
    progress: &mut dyn FnMut(&Progress<'_>),
) -> Result<Vec<Point>, StudyError> {
    let g = &grid.binary;
    let total = g.families.len() * g.dt_factors.len() * g.ratios.len();
    let mut out = Vec::with_capacity(total);
    for f in &g.families {
        for &dt in &g.dt_factors {
            for &ratio in &g.ratios {
                let p = point(&Method::new(*f, dt), ratio)?;
                progress(&Progress {
                    benchmark: "binary",
                    index: out.len() + 1,
                    total,
                    point: &p,
                });
                out.push(p);
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hertz_reference_matches_the_elastic_closed_form_and_converges() {
        // α = 0 is the elastic Hertz contact (validation.md §2a; Johnson 1985 §11.4):
        // duration 2.94·δ_max/v with δ_max = (15 m* v²/(16 E* √R*))^{2/5}, i.e.
        // 2.8683 (m*²/(R* E*² v))^{1/5} (2.8683 = 2·(2/5)B(2/5, 1/2)·(15/16)^{2/5}); e = 1.
        // Tolerance 1e-4.
        let (m, r, v) = (5e-6, 5e-4, 1.0);
        let (e, t) = hertz_reference(m, r, v, 0.0);
        let es = e_star();
        let want = 2.868_265_7 * (m * m / (r * es * es * v)).powf(0.2);
        assert!((e - 1.0).abs() < 1e-4, "e {e}");
        assert!((t - want).abs() / want < 1e-4, "{t} vs {want}");
        // Halving the RK4 step changes the damped duration and e by < 1e-5.
        let a = alpha_from_restitution(0.5);
        let (e1, t1) = hertz_dimensionless(a, 1e-4);
        let (e2, t2) = hertz_dimensionless(a, 5e-5);
        assert!(
            (t1 - t2).abs() < 1e-5 && (e1 - e2).abs() < 1e-5,
            "{t1} {t2} {e1} {e2}"
        );
        // And the solver's α mapping is inverted: e(α(0.5)) = 0.5 within 1e-5.
        assert!((e1 - 0.5).abs() < 1e-5, "{e1}");
    }

    #[test]
    fn lsd_closed_form_matches_validation_md() {
        // e = exp(−πζ/√(1−ζ²)) inverts ζ(e) exactly (1e-12), and η = 0 gives π√(m/k).
        let m = 5e-6;
        let (e, _) = lsd_closed_form(
            m,
            2.0 * damping_ratio_from_restitution(0.3) * (KN * m).sqrt(),
        );
        assert!((e - 0.3).abs() < 1e-12);
        let (_, t) = lsd_closed_form(m, 0.0);
        assert!((t - PI * (m / KN).sqrt()).abs() < 1e-15);
        assert_eq!(lsd_closed_form(m, 3.0 * (KN * m).sqrt()).0, 0.0);
    }
}
