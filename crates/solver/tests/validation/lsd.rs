//! Linear spring–dashpot: binary head-on collisions against the closed form
//! (validation.md §2b): e_out = e_in and t_c = π/√(k/m* − (η/2m*)²).

use super::common::*;
use polydem_solver::TimeStepRule;
use polydem_solver::contact::registry::NormalKind;

#[test]
fn binary_head_on_recovers_restitution_and_duration_for_all_size_ratios() {
    let rho = 2500.0;
    let kn = 1000.0;
    for ratio in [1.0, 3.0, 10.0] {
        for e in [0.1, 0.3, 0.5, 0.7, 0.9] {
            let (d1, d2) = (2e-3, 2e-3 * ratio);
            // Restitution: the pair-mass damping must give every pair its e. The error is
            // second order in dt (examples/restitution_table.rs): at dt = t_c/100 it is
            // ≤ 0.15 % (measured), tested at the 0.5 %; at the default t_c/50 it is
            // ≤ 0.63 % (e = 0.1, ratio 1; ≤ 0.29 % for e ≥ 0.3), tested at 0.7 % and 0.35 %.
            let cfg = lsd_config(&[rho], kn, e, 0.0);
            let mut s = head_on(&cfg, d1, d2, 0.5, -0.5, (1, 1));
            let c = collide(&mut s, 100_000).unwrap();
            let tol50 = if e < 0.2 { 0.007 } else { 0.0035 };
            eprintln!(
                "lsd: ratio {ratio} e {e}: e_out/e - 1 = {:+.2e} at dt = t_c/50",
                c.e / e - 1.0
            );
            assert!(
                (c.e - e).abs() / e < tol50,
                "t_c/50 ratio {ratio} e {e}: e_out {}",
                c.e
            );
            let mut cfg100 = cfg.clone();
            cfg100.time_step = TimeStepRule::Auto { factor: 100.0 };
            let mut s = head_on(&cfg100, d1, d2, 0.5, -0.5, (1, 1));
            let c = collide(&mut s, 100_000).unwrap();
            eprintln!(
                "lsd: ratio {ratio} e {e}: e_out/e - 1 = {:+.2e} at dt = t_c/100",
                c.e / e - 1.0
            );
            assert!(
                (c.e - e).abs() / e < 0.005,
                "t_c/100 ratio {ratio} e {e}: e_out {}",
                c.e
            );
            // Duration at dt = t_c/1000 (interpolated ends), so the step's own O(dt) error
            // (< 0.2 %) stays well under the 1 % tolerance.
            let (m1, m2) = (mass(rho, d1), mass(rho, d2));
            let m = m1 * m2 / (m1 + m2);
            let l = e.ln();
            let zeta = -l / (std::f64::consts::PI.powi(2) + l * l).sqrt();
            let eta = 2.0 * zeta * (kn * m).sqrt();
            let t_c = std::f64::consts::PI / (kn / m - (eta / (2.0 * m)).powi(2)).sqrt();
            let mut cfg2 = cfg.clone();
            cfg2.time_step = TimeStepRule::Auto { factor: 1000.0 };
            let mut s = head_on(&cfg2, d1, d2, 0.5, -0.5, (1, 1));
            // The dt rule uses the smallest pair that can occur: two of the small spheres.
            if ratio == 1.0 {
                assert!((s.collision_time() - t_c).abs() / t_c < 1e-12);
            } else {
                assert!(s.collision_time() < t_c);
            }
            let c = collide(&mut s, 1_000_000).unwrap();
            eprintln!(
                "lsd: ratio {ratio} e {e}: duration/t_c - 1 = {:+.2e} at dt = t_c/1000",
                c.duration / t_c - 1.0
            );
            assert!(
                (c.duration - t_c).abs() / t_c < 0.01,
                "ratio {ratio} e {e}: {} vs {t_c}",
                c.duration
            );
        }
    }
}

#[test]
fn mfix_damping_reproduces_the_nominal_mass_restitution_spread() {
    // MFiX computes η from the phase's D_P0 mass; a pair of other sizes then gets
    // e = exp(−π ζ'/√(1−ζ'²)) with ζ' = η/(2√(k m*)). Hopper tutorial numbers
    // (mfix-semantics.md §4.2): nominal e = 0.5 at D_P0 = 2 mm gives e ≈ 0.26 for two
    // 1.34 mm particles and ≈ 0.69 for two 3 mm ones. We check against the closed form
    // (0.5 % as above) and that the pair-mass default recovers 0.5 for both.
    let rho = 2500.0;
    let kn = 1000.0;
    let mut cfg = lsd_config(&[rho], kn, 0.5, 0.0);
    cfg.contact.spec.normal = NormalKind::HookeMfix;
    cfg.phases[0].reference_diameter = Some(2e-3);
    let m_ref = 0.5 * mass(rho, 2e-3);
    let l = 0.5f64.ln();
    let eta = 2.0 * (-l / (std::f64::consts::PI.powi(2) + l * l).sqrt()) * (kn * m_ref).sqrt();
    for (d, approx) in [(1.342e-3, 0.26), (3e-3, 0.69), (2e-3, 0.5)] {
        let m = 0.5 * mass(rho, d);
        let z = eta / (2.0 * (kn * m).sqrt());
        let expect = (-std::f64::consts::PI * z / (1.0 - z * z).sqrt()).exp();
        assert!(
            (expect - approx).abs() < 0.01,
            "closed form {expect} vs MFiX note {approx}"
        );
        let mut s = head_on(&cfg, d, d, 0.3, -0.3, (1, 1));
        let c = collide(&mut s, 200_000).unwrap();
        eprintln!(
            "lsd mfix damping: d {d}: e_out {:.4}, closed form {expect:.4}, e_out/closed - 1 = {:+.2e}",
            c.e,
            c.e / expect - 1.0
        );
        assert!(
            (c.e - expect).abs() / expect < 0.005,
            "d {d}: {} vs {expect}",
            c.e
        );
        let cfg_pm = lsd_config(&[rho], kn, 0.5, 0.0);
        let mut s = head_on(&cfg_pm, d, d, 0.3, -0.3, (1, 1));
        let c = collide(&mut s, 200_000).unwrap();
        assert!((c.e - 0.5).abs() / 0.5 < 0.005, "pair-mass d {d}: {}", c.e);
    }
}
