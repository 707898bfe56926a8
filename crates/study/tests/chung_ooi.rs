//! Chung & Ooi (2011) tests 5–8 through polydem's Hertz–Mindlin law (tests 1–4:
//! crates/solver/tests/validation/hertz.rs): the rigid-body closed forms in the sliding regimes,
//! the paper's curves (as Kratos and PySPH digitised them, `validation::chung_ooi_data`)
//! elsewhere, and the bounds Coulomb friction puts on every impact.
//!
//! Where polydem differs from the paper: away from gross sliding its tangential spring (Mindlin's
//! no-slip stiffness 8 G*√(R*δ) times the accumulated displacement, capped at μ|F_n|, with a
//! tangential dashpot ½ η_n; no micro-slip) keeps more of the contact point's slip than the
//! paper's curves (which reverse it at small Ψ). The tests bound that difference at what is
//! measured, so a change of the tangential law shows; docs/validation.md has the numbers and
//! charts.

use polydem_study::validation::chung_ooi::{self as co, Material};
use polydem_study::validation::chung_ooi_data::{self as data, Digitised};

/// Mean and largest |model − reference| over the reference points with x in `range`.
fn deviation(d: &Digitised, range: (f64, f64), model: impl Fn(f64) -> f64) -> (f64, f64, usize) {
    let pts: Vec<(f64, f64)> = d
        .points
        .iter()
        .copied()
        .filter(|p| p.0 >= range.0 && p.0 <= range.1)
        .collect();
    let dev: Vec<f64> = pts.iter().map(|&(x, y)| (model(x) - y).abs()).collect();
    let mean = dev.iter().sum::<f64>() / dev.len() as f64;
    (mean, dev.iter().fold(0.0, |a: f64, b| a.max(*b)), dev.len())
}

/// Hertz's largest overlap of a sphere of `m` (radius r) on a rigid plane at normal speed v.
fn hertz_max_overlap(m: &Material, r: f64, v: f64) -> f64 {
    let mass = m.density * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let e_star = m.young / (1.0 - m.poisson * m.poisson);
    (15.0 * mass * v * v / (16.0 * e_star * r.sqrt())).powf(0.4)
}

#[test]
fn test5_slides_as_a_rigid_body_and_stays_within_the_measured_band_of_the_paper_elsewhere() {
    // Sliding throughout (Ψ ≥ 7 = 7/2 (1+e), e = 1): J_t = μ J_n exactly, so v'_t =
    // V_st − 2 μ V_cn whatever the law's details. The spin takes that impulse at polydem's torque
    // arm, the distance from the centre to the contact plane, R − δ: over a Hertz impact the
    // force-weighted mean overlap is 0.823 δ_max (δ(t) close to a half sine: ∫sin^{5/2}/∫sin^{3/2}
    // over [0, π] = 0.823), so R ω'/(μ V_cn) = −5 (1 − 0.823 δ_max/R) and the recoil is
    // Ψ − 7 + 5 · 0.823 δ_max/R. δ_max/R = 0.0065 (steel) and 0.027 (polyethylene) at 5 m/s
    // (the arm shortens the spin by 0.5 % and 2.2 %). Tolerance 0.3 % of the spin and 0.01 on
    // the recoil: the half-sine approximation of the force history, and the normal rebound of
    // the undamped contact (e_out − 1 ≈ 1e-3 at dt = t_c/50, measured).
    for m in [co::STEEL, co::POLYETHYLENE] {
        let c = 0.823 * hertz_max_overlap(&m, co::T5_RADIUS, co::T5_SPEED) / co::T5_RADIUS;
        for psi in [7.5, 8.0, 10.0, 12.0, 14.0] {
            let t = co::test5(&m, psi).unwrap();
            let (rec, spin) = co::test5_sliding(psi, co::T5_E);
            let spin_arm = spin * (1.0 - c);
            eprintln!(
                "test 5 {} Ψ {psi}: spin {:.4} vs {spin_arm:.4} ({:+.1e} of |spin|), recoil {:.4} vs {:.4}",
                m.name,
                t.spin,
                (t.spin - spin_arm) / spin.abs(),
                t.recoil,
                rec + 5.0 * c
            );
            assert!(
                (t.spin - spin_arm).abs() < 3e-3 * spin.abs(),
                "{} Ψ {psi}: spin {} vs {spin_arm} (rigid arm R: {spin})",
                m.name,
                t.spin
            );
            assert!(
                (t.recoil - (rec + 5.0 * c)).abs() < 0.01,
                "{} Ψ {psi}: recoil {} vs {}",
                m.name,
                t.recoil,
                rec + 5.0 * c
            );
        }
    }
    // Everywhere: Coulomb bounds |J_t| ≤ μ J_n, so |R ω'/(μ V_cn)| ≤ 5/2 (1+e) = 5 and the
    // recoil ≥ Ψ − 7 (the slip can fall by at most 7/2 μ (1+e) V_cn), to rounding.
    for m in [co::STEEL, co::POLYETHYLENE] {
        for psi in [0.25, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0] {
            let t = co::test5(&m, psi).unwrap();
            assert!(
                t.spin <= 1e-12 && t.spin >= -5.0 - 1e-9,
                "{} Ψ {psi}: {t:?}",
                m.name
            );
            assert!(t.recoil >= psi - 7.0 - 1e-9, "{} Ψ {psi}: {t:?}", m.name);
        }
    }
    // Below gross sliding the paper's curves (digitised points, ±0.05) lie on the other side
    // of rigid sticking: the contact point's slip is reversed at small Ψ (Mindlin–Deresiewicz
    // micro-slip, FEM); polydem's no-slip spring keeps part of it (charts in docs/validation/).
    // Measured at commit time, mean (largest) |Δ| over the reference points with Ψ < 7, in the
    // normalised units: recoil steel 1.05 (1.53), polyethylene 1.00 (1.58) of a −3…+1 range;
    // spin against the paper's FEM 0.29 (0.50), against its steel and polyethylene curves
    // 0.75 (1.14) and 0.70 (1.12) of a 0…−5 range. The bounds are those plus 15 %: a bound on
    // the known difference, not agreement; a law that loses the tangential spring (rigid
    // sticking: spin −5/7 Ψ) or its friction cap moves past them.
    let checks: [(&Material, &Digitised, bool, f64, f64); 5] = [
        (&co::STEEL, &data::T5_RECOIL_STEEL, true, 1.20, 1.76),
        (&co::POLYETHYLENE, &data::T5_RECOIL_PE, true, 1.15, 1.82),
        (&co::STEEL, &data::T5_SPIN_FEM, false, 0.34, 0.57),
        (&co::STEEL, &data::T5_SPIN_STEEL, false, 0.86, 1.31),
        (&co::POLYETHYLENE, &data::T5_SPIN_PE, false, 0.80, 1.29),
    ];
    for (m, d, recoil, mean_max, max_max) in checks {
        let (mean, max, n) = deviation(d, (0.0, 7.0), |psi| {
            let t = co::test5(m, psi).unwrap();
            if recoil { t.recoil } else { t.spin }
        });
        eprintln!(
            "test 5 {} vs {}: mean |Δ| {mean:.3}, max {max:.3} over {n} points",
            m.name, d.source
        );
        assert!(n >= 10, "{}", d.source);
        assert!(
            mean <= mean_max && max <= max_max,
            "test 5 {} vs {}: mean {mean}, max {max}",
            m.name,
            d.source
        );
    }
}

/// β of test 6 or 8 at the reference's χ.
fn beta_at(
    f: fn(&Material, f64) -> Result<co::Oblique, polydem_study::validation::ValidationError>,
    m: &Material,
) -> impl Fn(f64) -> f64 {
    move |chi: f64| f(m, 3.5 * co::T6_MU * (1.0 + co::T6_E) / chi).unwrap().beta
}

#[test]
fn test6_slides_as_a_rigid_body_and_stays_within_the_measured_band_of_the_paper_elsewhere() {
    // Gross sliding (χ ≤ 1, tan θ ≥ 2.1): β = χ − 1, tan recoil = (tan θ − 2.1)/e and
    // ω'/ω₀ = 1 − 2.5 μ (1+e)/tan θ, each to 0.5 % of its scale (1 for β, tan θ/e for the
    // recoil, 1 for the spin ratio): the restitution's own error at dt = t_c/50 (Tsuji damping
    // mapped numerically; ≤ 0.3 % in e at e = 0.5, crates/solver/tests/validation/hertz.rs)
    // enters through (1+e) and 1/e; the torque arm's R − δ is 4e-4 R here.
    for m in [co::AL_ALLOY, co::NYLON] {
        for tan in [2.2, 2.5, 3.0, 4.0, 6.0, 10.0] {
            let t = co::test6(&m, tan).unwrap();
            let (b, r, w) = co::oblique_sliding(tan, 1.0);
            eprintln!(
                "test 6 {} tan θ {tan}: Δβ {:+.1e}, Δ tan recoil {:+.1e} of tan θ/e, Δ(ω'/ω₀) {:+.1e}",
                m.name,
                t.beta - b,
                (t.tan_recoil - r) / (tan / co::T6_E),
                t.spin_ratio - w
            );
            assert!(
                (t.beta - b).abs() < 5e-3,
                "{} tan θ {tan}: β {} vs {b}",
                m.name,
                t.beta
            );
            assert!(
                (t.tan_recoil - r).abs() < 5e-3 * tan / co::T6_E,
                "{} tan θ {tan}: {} vs {r}",
                m.name,
                t.tan_recoil
            );
            assert!(
                (t.spin_ratio - w).abs() < 5e-3,
                "{} tan θ {tan}: ω'/ω₀ {} vs {w}",
                m.name,
                t.spin_ratio
            );
        }
    }
    // Everywhere: the slip changes by at most 7/2 μ (1+e) V_cn, so −1 − χ ≤ β ≤ χ − 1.
    for m in [co::AL_ALLOY, co::NYLON] {
        for chi in [1.2, 1.5, 2.0, 3.0, 5.0, 10.0, 25.0] {
            let t = co::test6(&m, 2.1 / chi).unwrap();
            assert!(
                t.beta <= chi - 1.0 + 1e-9 && t.beta >= -1.0 - chi - 1e-9,
                "{} χ {chi}: {t:?}",
                m.name
            );
        }
    }
    // Off sliding, against the paper's β (Kratos' digitising): as in test 5 polydem's spring
    // keeps more of the slip at small incidence (β −0.12 against −0.34 for Al alloy at χ = 24)
    // and reverses it more near χ = 2 (0.20 against 0.07). Measured mean (largest) |Δβ| over
    // the 12 points with χ > 1: Al alloy 0.128 (0.217), nylon 0.109 (0.159); bounds 15 % above.
    // Rigid sticking (β = 0) would miss Al alloy's by 0.34, no tangential dashpot by 0.5, the
    // dashpot at η_t = η_n by 0.33 (measured).
    for (m, d, mean_max, max_max) in [
        (&co::AL_ALLOY, &data::T6_BETA_AL, 0.15, 0.25),
        (&co::NYLON, &data::T6_BETA_NYLON, 0.125, 0.183),
    ] {
        let (mean, max, n) = deviation(d, (1.0, 30.0), beta_at(co::test6, m));
        eprintln!(
            "test 6 {} vs {}: mean |Δβ| {mean:.3}, max {max:.3} over {n} points",
            m.name, d.source
        );
        assert!(n >= 10);
        assert!(
            mean <= mean_max && max <= max_max,
            "test 6 {}: mean {mean}, max {max}",
            m.name
        );
    }
}

#[test]
fn test7_counter_rotating_spheres_do_not_slip() {
    // ω₂ = −ω₁ on identical spheres: the contact points move together, so no tangential force
    // acts: V'_ct = 0 and ω' = ω₀ (the paper's result; Kratos' reference is exactly 0). Only
    // rounding can move them: |V'_ct| < 1e-12 ω₀ R and |ω' − ω₀| < 1e-12 ω₀.
    for m in [co::AL_ALLOY, co::COPPER] {
        for i in 1..=17 {
            let w0 = 2.0 * (5.0 * f64::from(i)).to_radians().tan();
            let t = co::test7(&m, w0).unwrap();
            eprintln!(
                "test 7 {} ω₀ {w0:.3}: V'_ct {:.1e} m/s, ω'/ω₀ - 1 = {:.1e}",
                m.name,
                t.v_t,
                t.omega / w0 - 1.0
            );
            assert!(
                t.v_t.abs() < 1e-12 * w0 * co::T6_RADIUS,
                "{} ω₀ {w0}: {t:?}",
                m.name
            );
            assert!(
                (t.omega - w0).abs() < 1e-12 * w0,
                "{} ω₀ {w0}: {t:?}",
                m.name
            );
        }
    }
}

#[test]
fn test8_unequal_spheres_follow_the_sphere_on_plane_impact() {
    // For one material the normalised impact of any two spheres is test 6's: E* and G* change
    // together, the tangential effective mass is 2/7 m* for every pair (I = 2/5 m R²), and the
    // Tsuji damping scales with √(m* k). So in gross sliding the closed forms hold with the
    // relative velocities (the spin ratio with m*/m₁ = 125/126), to 0.5 % as in test 6.
    for m in [co::AL_ALLOY, co::NYLON] {
        for tan in [2.2, 3.0, 6.0, 10.0] {
            let t = co::test8(&m, tan).unwrap();
            let (b, r, w) = co::oblique_sliding(tan, co::test8_mass_share());
            eprintln!(
                "test 8 {} tan θ {tan}: Δβ {:+.1e}, Δ tan recoil {:+.1e} of tan θ/e, Δ(ω'/ω₀) {:+.1e}",
                m.name,
                t.beta - b,
                (t.tan_recoil - r) / (tan / co::T6_E),
                t.spin_ratio - w
            );
            assert!(
                (t.beta - b).abs() < 5e-3,
                "{} tan θ {tan}: β {} vs {b}",
                m.name,
                t.beta
            );
            assert!(
                (t.tan_recoil - r).abs() < 5e-3 * tan / co::T6_E,
                "{} tan θ {tan}: {} vs {r}",
                m.name,
                t.tan_recoil
            );
            assert!(
                (t.spin_ratio - w).abs() < 5e-3,
                "{} tan θ {tan}: ω'/ω₀ {} vs {w}",
                m.name,
                t.spin_ratio
            );
        }
        // Off sliding too, test 8 is test 6, up to what the pair changes beyond the scaling:
        // the torque arms (to the radical plane, R₁ − δ R₂/(R₁+R₂)) and the finite m₂ (the
        // second sphere recoils and spins). Measured largest |Δβ| 0.0075 (Al alloy), 0.0111
        // (nylon) over χ = 1.2…25; bound 0.015.
        let mut worst: f64 = 0.0;
        for chi in [1.2, 1.5, 2.0, 3.0, 5.0, 10.0, 25.0] {
            let (a, b) = (
                co::test8(&m, 2.1 / chi).unwrap(),
                co::test6(&m, 2.1 / chi).unwrap(),
            );
            worst = worst.max((a.beta - b.beta).abs());
        }
        eprintln!("test 8 {} vs test 6: largest |Δβ| {worst:.4}", m.name);
        assert!(worst < 0.015, "{}: {worst}", m.name);
    }
    // Against the paper's case A (PySPH's digitising; Al alloy), which is test 6's curve:
    // measured mean (largest) |Δβ| 0.120 (0.191) over the 13 points with χ > 1; bounds 15 %
    // above (the same difference of the tangential law as in test 6).
    let (mean, max, n) = deviation(
        &data::T8_BETA_A,
        (1.0, 30.0),
        beta_at(co::test8, &co::AL_ALLOY),
    );
    eprintln!("test 8 Al alloy vs case A: mean |Δβ| {mean:.3}, max {max:.3} over {n} points");
    assert!(
        n >= 10 && mean <= 0.14 && max <= 0.22,
        "mean {mean}, max {max}"
    );
}
