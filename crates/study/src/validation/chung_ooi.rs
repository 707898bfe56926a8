//! Chung & Ooi (2011), "Benchmark tests for verifying discrete element modelling codes at
//! particle impact level", Granular Matter 13:643–656 (doi 10.1007/s10035-011-0277-0): the
//! impacts of its tests 1–8 run through polydem's Hertz–Mindlin law (Hertz normal force, Tsuji
//! damping mapped to the requested e, Mindlin no-slip tangential spring k_t = 8 G*√(R*δ)
//! capped at μ|F_n|, tangential damping η_t = ½ η_n, no rolling resistance), one function per
//! impact, and the rigid-body closed forms the sliding regimes must follow.
//!
//! Each function builds a solver with polydem's defaults (symplectic Euler, dt = t_c/50 of the
//! Hertz contact at the reference speed), places the spheres a small gap apart, steps until the
//! contact has begun and ended (and three steps more) and reads the velocities.
//!
//! **Sliding regimes (closed forms).** When the contact slides throughout, the tangential
//! impulse is μ times the normal one, J_n = (1+e) m* V_cn, and for any two spheres (or a sphere
//! on a rigid plane) the contact-point slip changes by J_t (1/m₁ + 1/m₂ + R₁²/I₁ + R₂²/I₂) =
//! (7/2) μ (1+e) V_cn, since I = (2/5) m R². So, with Ψ = V_st/(μ V_cn) and tan θ = V_st/V_cn:
//! - test 5 (e = 1): recoil V'_st/(μ V'_cn) = (Ψ − 7/2 (1+e))/e = Ψ − 7 and
//!   R ω'/(μ V_cn) = −5/2 (1+e) = −5 (sign: the references', ω against the slip);
//! - tests 6 and 8: β = −V'_st/V_st = −1 + χ with χ = 7/2 μ (1+e)/tan θ, and
//!   tan(recoil) = V'_st/V'_cn = (tan θ − 7/2 μ (1+e))/e, for χ ≤ 1 (tan θ ≥ 2.1 at
//!   μ = 0.4, e = 0.5: the "ω₀R/v_n ≥ 2.1");
//! - test 7: counter-rotating identical spheres (ω₂ = −ω₁) have no slip at the contact
//!   (v₁ + ω₁ × R n − v₂ − ω₂ × (−R n) has no tangential part), so no tangential force acts:
//!   V'_ct = 0 and ω' = ω₀ at every ω₀.
//!
//! Outside them the references are the paper's curves ([`super::chung_ooi_data`]).

use polydem_core::{ParticleTable, Vec3};
use polydem_solver::{ContactConfig, PhaseMaterial, PlaneWall, Solver, SolverConfig};

use super::ValidationError;

/// An elastic material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Name, as in the paper.
    pub name: &'static str,
    /// Young's modulus, Pa.
    pub young: f64,
    /// Poisson ratio.
    pub poisson: f64,
    /// Density, kg/m³.
    pub density: f64,
}

/// Test 1: glass (validation.md §2a).
pub const GLASS: Material = Material {
    name: "glass",
    young: 48e9,
    poisson: 0.20,
    density: 2800.0,
};
/// Test 1: limestone.
pub const LIMESTONE: Material = Material {
    name: "limestone",
    young: 20e9,
    poisson: 0.25,
    density: 2500.0,
};
/// Test 3 and 4: aluminium oxide.
pub const AL_OXIDE: Material = Material {
    name: "Al oxide",
    young: 380e9,
    poisson: 0.23,
    density: 4000.0,
};
/// Test 3: cast iron.
pub const CAST_IRON: Material = Material {
    name: "cast iron",
    young: 100e9,
    poisson: 0.25,
    density: 7000.0,
};
/// Test 5: steel (the issue; PySPH's test 5 the same).
pub const STEEL: Material = Material {
    name: "steel",
    young: 2.08e11,
    poisson: 0.3,
    density: 7850.0,
};
/// Test 5: polyethylene.
pub const POLYETHYLENE: Material = Material {
    name: "polyethylene",
    young: 1e9,
    poisson: 0.4,
    density: 1400.0,
};
/// Test 2: aluminium alloy as validation.md §2a gives it.
pub const AL_ALLOY_T2: Material = Material {
    name: "Al alloy",
    young: 70e9,
    poisson: 0.30,
    density: 2699.0,
};
/// Test 2: magnesium alloy.
pub const MG_ALLOY: Material = Material {
    name: "Mg alloy",
    young: 40e9,
    poisson: 0.35,
    density: 1800.0,
};
/// Tests 4, 6, 7, 8: aluminium alloy (PySPH's tests 6–8).
pub const AL_ALLOY: Material = Material {
    name: "Al alloy",
    young: 7e10,
    poisson: 0.33,
    density: 2700.0,
};
/// Tests 6 and 8: nylon.
pub const NYLON: Material = Material {
    name: "nylon",
    young: 2.5e9,
    poisson: 0.4,
    density: 1000.0,
};
/// Test 7: copper (PySPH's test 7).
pub const COPPER: Material = Material {
    name: "copper",
    young: 1.2e11,
    poisson: 0.35,
    density: 8900.0,
};

/// Test 5: normal impact speed, m/s.
pub const T5_SPEED: f64 = 5.0;
/// Test 5: sphere radius, m.
pub const T5_RADIUS: f64 = 1e-5;
/// Test 5: friction.
pub const T5_MU: f64 = 0.3;
/// Test 5: restitution (elastic).
pub const T5_E: f64 = 1.0;
/// Tests 6–8: normal speed (of each sphere in test 7), m/s.
pub const T6_SPEED: f64 = 0.2;
/// Tests 6–8: radius of the (first) sphere, m.
pub const T6_RADIUS: f64 = 0.1;
/// Tests 6–8: friction.
pub const T6_MU: f64 = 0.4;
/// Tests 6–8: restitution.
pub const T6_E: f64 = 0.5;
/// Test 8: radius of the second, larger sphere, m.
pub const T8_RADIUS2: f64 = 0.5;

fn phase(m: &Material) -> PhaseMaterial {
    let mut p = PhaseMaterial::new(m.density);
    p.young_modulus = Some(m.young);
    p.poisson_ratio = Some(m.poisson);
    p
}

/// One phase of `m`, Hertz–Mindlin with restitution `e` and friction `mu`; a rigid plane
/// z = 0 (normal +z) when `plane`.
fn config(m: &Material, e: f64, mu: f64, plane: bool) -> SolverConfig {
    let mut cfg = SolverConfig::new(vec![phase(m)], ContactConfig::hertz_mindlin(e, mu));
    if plane {
        cfg.planes.push(PlaneWall {
            point: Vec3::zeros(),
            normal: Vec3::new(0.0, 0.0, 1.0),
        });
    }
    cfg
}

/// What one impact left: the largest overlap, force on sphere 0 and the contact duration
/// (start and end interpolated linearly in the gap), and the force–overlap samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Largest overlap, m.
    pub max_overlap: f64,
    /// Largest |force| on sphere 0, N.
    pub max_force: f64,
    /// Contact duration, s.
    pub duration: f64,
    /// (overlap, |force on sphere 0|) at every step in contact.
    pub force_overlap: Vec<(f64, f64)>,
}

const MAX_STEPS: usize = 2_000_000;

/// Step until the gap has gone negative and back to ≥ 0, then three steps more (the Tsuji
/// dashpot is zero at zero overlap, so nothing acts after the end).
fn rebound(
    s: &mut Solver,
    case: &str,
    gap: impl Fn(&Solver) -> f64,
) -> Result<Trace, ValidationError> {
    let err = |e: polydem_solver::SolverError| ValidationError::Solver {
        case: case.to_owned(),
        source: Box::new(e),
    };
    let mut tr = Trace {
        max_overlap: 0.0,
        max_force: 0.0,
        duration: f64::NAN,
        force_overlap: Vec::new(),
    };
    let (mut g_prev, mut t_prev) = (gap(s), s.time());
    let mut t0 = None;
    for _ in 0..MAX_STEPS {
        s.step().map_err(err)?;
        let (g, t) = (gap(s), s.time());
        if g < 0.0 {
            let f = s.forces()[0].norm();
            tr.max_overlap = tr.max_overlap.max(-g);
            tr.max_force = tr.max_force.max(f);
            tr.force_overlap.push((-g, f));
        }
        if t0.is_none() && g < 0.0 {
            t0 = Some(t_prev + (t - t_prev) * g_prev / (g_prev - g));
        }
        if let Some(start) = t0
            && g_prev < 0.0
            && g >= 0.0
        {
            let end = t_prev + (t - t_prev) * (-g_prev) / (g - g_prev);
            tr.duration = end - start;
            for _ in 0..3 {
                s.step().map_err(err)?;
            }
            return Ok(tr);
        }
        g_prev = g;
        t_prev = t;
    }
    Err(ValidationError::NoRebound {
        case: case.to_owned(),
        steps: MAX_STEPS,
    })
}

/// Gap of sphere 0 (radius `r`) above the plane z = 0.
fn plane_gap(r: f64) -> impl Fn(&Solver) -> f64 {
    move |s: &Solver| s.positions()[0].z - r
}

/// Gap between spheres 0 and 1.
fn pair_gap(r1: f64, r2: f64) -> impl Fn(&Solver) -> f64 {
    move |s: &Solver| (s.positions()[1] - s.positions()[0]).norm() - (r1 + r2)
}

fn solver(cfg: &SolverConfig, p: &ParticleTable, case: &str) -> Result<Solver, ValidationError> {
    Solver::new(cfg, p).map_err(|e| ValidationError::Solver {
        case: case.to_owned(),
        source: Box::new(e),
    })
}

/// One point of test 5.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Test5 {
    /// Ψ = V_st/(μ V_cn), the normalised incidence.
    pub psi: f64,
    /// V'_st/(μ V'_cn): the normalised recoil of the contact point.
    pub recoil: f64,
    /// R ω'/(μ V_cn), negative when the spin opposes the slip (the references' sign).
    pub spin: f64,
}

/// Test 5: a sphere (R = 10 µm) on a rigid plane at V_cn = 5 m/s and V_st = Ψ μ V_cn, no
/// initial spin, μ = 0.3, e = 1. (The plane's material does not change the normalised
/// outputs: for a sphere on a plane of its own material E* and G* both halve, so the
/// tangential-to-normal stiffness ratio, which sets them, is the rigid plane's.)
///
/// # Errors
/// [`ValidationError`] when the solver fails or the contact does not end.
pub fn test5(m: &Material, psi: f64) -> Result<Test5, ValidationError> {
    let r = T5_RADIUS;
    let vt = psi * T5_MU * T5_SPEED;
    let case = format!("Chung & Ooi test 5, {} Ψ = {psi}", m.name);
    let mut p = ParticleTable::default();
    p.push_moving(1, 1, 2.0 * r, [0.0, 0.0, r * 1.001], [vt, 0.0, -T5_SPEED]);
    let mut s = solver(&config(m, T5_E, T5_MU, true), &p, &case)?;
    rebound(&mut s, &case, plane_gap(r))?;
    let (v, w) = (s.velocities()[0], s.angular_velocities()[0]);
    // Contact point at −R ẑ: its velocity is v + ω × (−R ẑ) = (v_x − ω_y R, v_y + ω_x R, ·).
    let slip = v.x - w.y * r;
    Ok(Test5 {
        psi,
        recoil: slip / (T5_MU * v.z),
        spin: -r * w.y / (T5_MU * T5_SPEED),
    })
}

/// Test 5's rigid-body sliding limits (recoil, spin) at Ψ for restitution `e`, valid when the
/// contact slides throughout (Ψ ≥ 7/2 (1+e) certainly).
pub fn test5_sliding(psi: f64, e: f64) -> (f64, f64) {
    ((psi - 3.5 * (1.0 + e)) / e, -2.5 * (1.0 + e))
}

/// One point of tests 6 and 8 (relative velocities of the two bodies).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oblique {
    /// tan θ = V_st/V_cn: the initial slip of the contact point over the normal speed.
    pub tan_incidence: f64,
    /// χ = 7/2 μ (1+e)/tan θ, the references' abscissa of β.
    pub chi: f64,
    /// β = −V'_st/V_st (−1: the slip unchanged, 0: rolling, > 0: the slip reversed).
    pub beta: f64,
    /// tan(recoil) = V'_st/V'_cn.
    pub tan_recoil: f64,
    /// ω'/ω₀ of the spinning sphere.
    pub spin_ratio: f64,
}

/// χ of an incidence for tests 6–8 (μ = 0.4, e = 0.5: χ = 2.1/tan θ).
pub fn chi(tan_incidence: f64) -> f64 {
    3.5 * T6_MU * (1.0 + T6_E) / tan_incidence
}

/// Rigid-body sliding values for tests 6 and 8 at tan θ: (β, tan recoil, ω'/ω₀), where
/// `mass_share` = m*/m₁ (1 on a rigid plane); valid for χ ≤ 1.
pub fn oblique_sliding(tan_incidence: f64, mass_share: f64) -> (f64, f64, f64) {
    let (mu, e) = (T6_MU, T6_E);
    (
        -1.0 + chi(tan_incidence),
        (tan_incidence - 3.5 * mu * (1.0 + e)) / e,
        1.0 - 2.5 * mu * (1.0 + e) * mass_share / tan_incidence,
    )
}

/// Test 6: a sphere (R = 0.1 m) falling at 0.2 m/s on a rigid plane, no tangential velocity,
/// spinning so that its contact point slides at V_st = tan θ · 0.2 m/s (ω₀ = −V_st/R about
/// y), μ = 0.4, e = 0.5.
///
/// # Errors
/// [`ValidationError`] when the solver fails or the contact does not end.
pub fn test6(m: &Material, tan_incidence: f64) -> Result<Oblique, ValidationError> {
    let r = T6_RADIUS;
    let vst = tan_incidence * T6_SPEED;
    let w0 = -vst / r;
    let case = format!("Chung & Ooi test 6, {} tan θ = {tan_incidence}", m.name);
    let mut p = ParticleTable::default();
    p.push_moving(1, 1, 2.0 * r, [0.0, 0.0, r + 1e-5], [0.0, 0.0, -T6_SPEED]);
    let mut s = solver(&config(m, T6_E, T6_MU, true), &p, &case)?;
    s.set_angular_velocity(0, Vec3::new(0.0, w0, 0.0));
    rebound(&mut s, &case, plane_gap(r))?;
    let (v, w) = (s.velocities()[0], s.angular_velocities()[0]);
    let slip = v.x - w.y * r;
    Ok(Oblique {
        tan_incidence,
        chi: chi(tan_incidence),
        beta: -slip / vst,
        tan_recoil: slip / v.z,
        spin_ratio: w.y / w0,
    })
}

/// One point of test 7.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Test7 {
    /// Initial spin of sphere 1, rad/s (sphere 2 spins the other way).
    pub omega0: f64,
    /// Final tangential velocity of sphere 1's centre, m/s.
    pub v_t: f64,
    /// Final spin of sphere 1, rad/s.
    pub omega: f64,
}

/// Test 7: two identical spheres (R = 0.1 m) meeting at ±0.2 m/s along x, spinning at +ω₀
/// and −ω₀ about y, μ = 0.4, e = 0.5.
///
/// # Errors
/// [`ValidationError`] when the solver fails or the contact does not end.
pub fn test7(m: &Material, omega0: f64) -> Result<Test7, ValidationError> {
    let r = T6_RADIUS;
    let case = format!("Chung & Ooi test 7, {} ω₀ = {omega0}", m.name);
    let mut p = ParticleTable::default();
    p.push_moving(1, 1, 2.0 * r, [-(r + 5e-6), 0.0, 0.0], [T6_SPEED, 0.0, 0.0]);
    p.push_moving(2, 1, 2.0 * r, [r + 5e-6, 0.0, 0.0], [-T6_SPEED, 0.0, 0.0]);
    let mut s = solver(&config(m, T6_E, T6_MU, false), &p, &case)?;
    s.set_angular_velocity(0, Vec3::new(0.0, omega0, 0.0));
    s.set_angular_velocity(1, Vec3::new(0.0, -omega0, 0.0));
    rebound(&mut s, &case, pair_gap(r, r))?;
    Ok(Test7 {
        omega0,
        v_t: s.velocities()[0].z,
        omega: s.angular_velocities()[0].y,
    })
}

/// Test 8: a sphere of R₁ = 0.1 m moving at 0.2 m/s along x onto a resting free sphere of
/// R₂ = 0.5 m of the same material and density (m₂ = 125 m₁), the first spinning about y so
/// that its contact point slides at V_st = tan θ · 0.2 m/s, μ = 0.4, e = 0.5. Every output is
/// of the relative motion: the slip of the contact points and the separation speed.
///
/// # Errors
/// [`ValidationError`] when the solver fails or the contact does not end.
pub fn test8(m: &Material, tan_incidence: f64) -> Result<Oblique, ValidationError> {
    let (r1, r2) = (T6_RADIUS, T8_RADIUS2);
    let vst = tan_incidence * T6_SPEED;
    // Contact point of sphere 1 at +R₁ x̂: ω ŷ × R₁ x̂ = −ω R₁ ẑ, so ω₀ = −V_st/R₁.
    let w0 = -vst / r1;
    let case = format!("Chung & Ooi test 8, {} tan θ = {tan_incidence}", m.name);
    let mut p = ParticleTable::default();
    p.push_moving(
        1,
        1,
        2.0 * r1,
        [-(r1 + 1e-5), 0.0, 0.0],
        [T6_SPEED, 0.0, 0.0],
    );
    p.push(2, 1, 2.0 * r2, [r2, 0.0, 0.0]);
    let mut s = solver(&config(m, T6_E, T6_MU, false), &p, &case)?;
    s.set_angular_velocity(0, Vec3::new(0.0, w0, 0.0));
    rebound(&mut s, &case, pair_gap(r1, r2))?;
    let (v, w) = (s.velocities(), s.angular_velocities());
    let n = Vec3::new(1.0, 0.0, 0.0);
    let c1 = v[0] + w[0].cross(&(n * r1));
    let c2 = v[1] + w[1].cross(&(-n * r2));
    let slip = (c1 - c2).z;
    let v_sep = (v[1] - v[0]).x;
    Ok(Oblique {
        tan_incidence,
        chi: chi(tan_incidence),
        beta: -slip / vst,
        tan_recoil: slip / v_sep,
        spin_ratio: w[0].y / w0,
    })
}

/// m*/m₁ of test 8's pair (same density, R₂ = 5 R₁: m₂ = 125 m₁).
pub fn test8_mass_share() -> f64 {
    let q = (T8_RADIUS2 / T6_RADIUS).powi(3);
    q / (1.0 + q)
}

/// Test 1's force–overlap curve of two identical spheres (R = 10 mm, ±10 m/s) and its Hertz
/// closed form F = 4/3 E* √R* δ^{3/2}: (trace, E*, R*).
///
/// # Errors
/// [`ValidationError`] when the solver fails or the contact does not end.
pub fn test1(m: &Material) -> Result<(Trace, f64, f64), ValidationError> {
    let r = 0.01;
    let case = format!("Chung & Ooi test 1, {}", m.name);
    let mut p = ParticleTable::default();
    p.push_moving(1, 1, 2.0 * r, [-(r + 1e-4), 0.0, 0.0], [10.0, 0.0, 0.0]);
    p.push_moving(2, 1, 2.0 * r, [r + 1e-4, 0.0, 0.0], [-10.0, 0.0, 0.0]);
    let mut s = solver(&config(m, 1.0, 0.35, false), &p, &case)?;
    let tr = rebound(&mut s, &case, pair_gap(r, r))?;
    let e_star = m.young / (2.0 * (1.0 - m.poisson * m.poisson));
    Ok((tr, e_star, 0.5 * r))
}

/// Test 2: a sphere (R = 0.1 m) dropped at 0.2 m/s on a plane 1000× stiffer than itself,
/// elastic: (trace) — δ_max, F_max and the contact duration against validation.md §2a.
///
/// # Errors
/// [`ValidationError`] when the solver fails or the contact does not end.
pub fn test2(m: &Material) -> Result<Trace, ValidationError> {
    let r = 0.1;
    let case = format!("Chung & Ooi test 2, {}", m.name);
    let mut cfg = config(m, 1.0, 0.0, true);
    cfg.contact.wall_young_modulus = Some(1000.0 * m.young);
    cfg.contact.wall_poisson_ratio = Some(m.poisson);
    let mut p = ParticleTable::default();
    p.push_moving(1, 1, 2.0 * r, [0.0, 0.0, r + 1e-4], [0.0, 0.0, -0.2]);
    let mut s = solver(&cfg, &p, &case)?;
    rebound(&mut s, &case, plane_gap(r))
}

/// Test 3: the restitution recovered by a sphere (R = 2.5 mm) dropped at 3.9 m/s on a rigid
/// plane with `e_in` requested.
///
/// # Errors
/// [`ValidationError`] when the solver fails or the contact does not end.
pub fn test3(m: &Material, e_in: f64) -> Result<f64, ValidationError> {
    let r = 2.5e-3;
    let case = format!("Chung & Ooi test 3, {} e = {e_in}", m.name);
    let mut p = ParticleTable::default();
    p.push_moving(1, 1, 2.0 * r, [0.0, 0.0, r + 1e-6], [0.0, 0.0, -3.9]);
    let mut s = solver(&config(m, e_in, 0.0, true), &p, &case)?;
    rebound(&mut s, &case, plane_gap(r))?;
    Ok(s.velocities()[0].z / 3.9)
}

/// One point of test 4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Test4 {
    /// Incidence from the normal, degrees.
    pub angle_deg: f64,
    /// Tangential restitution of the centre, v'_t/v_t.
    pub e_t: f64,
    /// Final spin, rad/s (negative: the references' sign, ω against the sliding direction).
    pub omega: f64,
    /// Rebound angle of the contact point, degrees: atan(V'_st/V'_cn).
    pub rebound_deg: f64,
}

/// Test 4: a sphere (R = 2.5 mm) hitting a rigid plane at 3.9 m/s, `angle_deg` from the
/// normal, μ = 0.092, e = 0.98.
///
/// # Errors
/// [`ValidationError`] when the solver fails or the contact does not end.
pub fn test4(m: &Material, angle_deg: f64) -> Result<Test4, ValidationError> {
    let r = 2.5e-3;
    let (sn, cs) = angle_deg.to_radians().sin_cos();
    let (vt, vn) = (3.9 * sn, 3.9 * cs);
    let case = format!("Chung & Ooi test 4, {} θ = {angle_deg}°", m.name);
    let mut p = ParticleTable::default();
    p.push_moving(1, 1, 2.0 * r, [0.0, 0.0, r + 1e-6], [vt, 0.0, -vn]);
    let mut s = solver(&config(m, 0.98, 0.092, true), &p, &case)?;
    rebound(&mut s, &case, plane_gap(r))?;
    let (v, w) = (s.velocities()[0], s.angular_velocities()[0]);
    Ok(Test4 {
        angle_deg,
        e_t: v.x / vt,
        omega: -w.y,
        rebound_deg: ((v.x - w.y * r) / v.z).atan().to_degrees(),
    })
}

/// Test 4's rigid-body sliding values (e_t, ω, rebound angle in degrees) at `angle_deg`,
/// valid above atan(7/2 μ (1+e)) ≈ 32.5°.
pub fn test4_sliding(angle_deg: f64) -> (f64, f64, f64) {
    let (mu, e, r) = (0.092, 0.98, 2.5e-3);
    let (sn, cs) = angle_deg.to_radians().sin_cos();
    let (vt, vn) = (3.9 * sn, 3.9 * cs);
    let vt1 = vt - mu * (1.0 + e) * vn;
    let rw = 2.5 * mu * (1.0 + e) * vn;
    (
        vt1 / vt,
        -rw / r,
        ((vt1 - rw) / (e * vn)).atan().to_degrees(),
    )
}
