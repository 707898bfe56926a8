//! Hertz–Mindlin against Chung & Ooi (2011), Granular Matter 13:643, tests 1–4, with the
//! analytic values of validation.md §2a.

use polydem_core::{ParticleTable, Vec3};
use polydem_solver::{ContactConfig, PhaseMaterial, PlaneWall, Solver, SolverConfig};

fn phase(rho: f64, e: f64, nu: f64) -> PhaseMaterial {
    let mut p = PhaseMaterial::new(rho);
    p.young_modulus = Some(e);
    p.poisson_ratio = Some(nu);
    p
}

struct Impact {
    max_overlap: f64,
    max_force: f64,
    duration: f64,
    v_after: Vec3,
    w_after: Vec3,
}

/// Run until contact ends; `gap` is the surface separation (negative = overlap); the force
/// is the magnitude of the total force on particle 0.
fn impact(s: &mut Solver, gap: impl Fn(&Solver) -> f64) -> Impact {
    let (mut max_overlap, mut max_force) = (0.0f64, 0.0f64);
    let (mut t0, mut t1) = (None, None);
    let (mut g_prev, mut t_prev) = (gap(s), s.time());
    for _ in 0..1_000_000 {
        s.step().unwrap();
        let (g, t) = (gap(s), s.time());
        max_overlap = max_overlap.max(-g);
        max_force = max_force.max(s.forces()[0].norm());
        if t0.is_none() && g < 0.0 {
            t0 = Some(t_prev + (t - t_prev) * g_prev / (g_prev - g));
        }
        if t0.is_some() && g_prev < 0.0 && g >= 0.0 {
            t1 = Some(t_prev + (t - t_prev) * (-g_prev) / (g - g_prev));
            break;
        }
        g_prev = g;
        t_prev = t;
    }
    Impact {
        max_overlap,
        max_force,
        duration: t1.unwrap() - t0.unwrap(),
        v_after: s.velocities()[0],
        w_after: s.angular_velocities()[0],
    }
}

fn check(name: &str, got: f64, want: f64, tol: f64) {
    eprintln!(
        "hertz: {name} {got:.4e} vs {want:.4e}: got/want - 1 = {:+.2e}",
        got / want - 1.0
    );
    assert!(
        (got - want).abs() / want < tol,
        "{name}: {got:e} vs {want:e}"
    );
}

#[test]
fn chung_ooi_test1_elastic_sphere_sphere() {
    // Two identical spheres, R = 10 mm, ±10 m/s. Expected (validation.md §2a, from the Hertz
    // closed forms): glass δmax 274 µm, Fmax 10.7 kN, tc 40.4 µs; limestone 368 µm, 7.11 kN,
    // 54.2 µs. Tolerance 2 % (issue text); the table values carry 3 digits (±0.2 %), the
    // sampled maxima at dt = t_c/50 are within 0.1 %.
    for (e, nu, rho, d_ref, f_ref, t_ref) in [
        (48e9, 0.20, 2800.0, 274e-6, 10.7e3, 40.4e-6),
        (20e9, 0.25, 2500.0, 368e-6, 7.11e3, 54.2e-6),
    ] {
        let cfg = SolverConfig::new(
            vec![phase(rho, e, nu)],
            ContactConfig::hertz_mindlin(1.0, 0.35),
        );
        let mut p = ParticleTable::default();
        p.push_moving(1, 1, 0.02, [-0.0101, 0.0, 0.0], [10.0, 0.0, 0.0]);
        p.push_moving(2, 1, 0.02, [0.0101, 0.0, 0.0], [-10.0, 0.0, 0.0]);
        let mut s = Solver::new(&cfg, &p).unwrap();
        let r = impact(&mut s, |s| {
            (s.positions()[1] - s.positions()[0]).norm() - 0.02
        });
        check("δmax", r.max_overlap, d_ref, 0.02);
        check("Fmax", r.max_force, f_ref, 0.02);
        check("tc", r.duration, t_ref, 0.02);
        // Elastic: e = 1 (no damping, no tension clamp reached), to the integrator's error.
        assert!((r.v_after.x + 10.0).abs() < 0.01 * 10.0, "{:?}", r.v_after);
    }
}

fn wall_cfg(
    rho: f64,
    e: f64,
    nu: f64,
    e_rest: f64,
    mu: f64,
    wall_factor: Option<f64>,
) -> SolverConfig {
    let mut cfg = SolverConfig::new(
        vec![phase(rho, e, nu)],
        ContactConfig::hertz_mindlin(e_rest, mu),
    );
    cfg.contact.wall_young_modulus = wall_factor.map(|f| f * e);
    cfg.contact.wall_poisson_ratio = Some(nu);
    cfg.planes.push(PlaneWall {
        point: Vec3::zeros(),
        normal: Vec3::new(0.0, 0.0, 1.0),
    });
    cfg
}

#[test]
fn chung_ooi_test2_elastic_sphere_on_stiff_plane() {
    // R = 0.1 m, 0.2 m/s on a wall 1000× stiffer. Expected: Al alloy δmax 49.7 µm, Fmax
    // 11.4 kN, tc 732 µs; Mg alloy 52.1 µm, 7.23 kN, 768 µs. Tolerance 2 % as in test 1.
    for (e, nu, rho, d_ref, f_ref, t_ref) in [
        (70e9, 0.30, 2699.0, 49.7e-6, 11.4e3, 732e-6),
        (40e9, 0.35, 1800.0, 52.1e-6, 7.23e3, 768e-6),
    ] {
        let cfg = wall_cfg(rho, e, nu, 1.0, 0.0, Some(1000.0));
        let mut p = ParticleTable::default();
        p.push_moving(1, 1, 0.2, [0.0, 0.0, 0.1001], [0.0, 0.0, -0.2]);
        let mut s = Solver::new(&cfg, &p).unwrap();
        let r = impact(&mut s, |s| s.positions()[0].z - 0.1);
        check("δmax", r.max_overlap, d_ref, 0.02);
        check("Fmax", r.max_force, f_ref, 0.02);
        check("tc", r.duration, t_ref, 0.02);
    }
}

#[test]
fn chung_ooi_test3_restitution_is_recovered_from_0_to_1() {
    // R = 2.5 mm, 3.9 m/s on a rigid plane, e_in = 0, 0.2 … 1; Al oxide and cast iron.
    // e_out = e_in within 0.01 absolute (the Tsuji coefficient is mapped numerically to 1e-6;
    // the rest is the time step's error; e_in = 0 maps to e = 1e-3, an exactly plastic
    // no-tension contact needing infinite damping). Elastic Al₂O₃: δmax 8.1 µm, Fmax 615 N,
    // tc 6.1 µs (validation.md; against a rigid wall), within 2 %.
    for (e, nu, rho) in [(380e9, 0.23, 4000.0), (100e9, 0.25, 7000.0)] {
        for k in 0..=5 {
            let e_in = 0.2 * f64::from(k);
            let cfg = wall_cfg(rho, e, nu, e_in, 0.0, None);
            let mut p = ParticleTable::default();
            p.push_moving(1, 1, 5e-3, [0.0, 0.0, 2.501e-3], [0.0, 0.0, -3.9]);
            let mut s = Solver::new(&cfg, &p).unwrap();
            let r = impact(&mut s, |s| s.positions()[0].z - 2.5e-3);
            let e_out = r.v_after.z / 3.9;
            eprintln!(
                "hertz test 3: E {e:e}: e_in {e_in:.1} e_out {e_out:.5} (Δ {:+.1e})",
                e_out - e_in
            );
            assert!((e_out - e_in).abs() < 0.01, "E {e}: e_in {e_in} → {e_out}");
            if k == 5 && e == 380e9 {
                check("δmax", r.max_overlap, 8.1e-6, 0.02);
                check("Fmax", r.max_force, 615.0, 0.02);
                check("tc", r.duration, 6.1e-6, 0.02);
            }
        }
    }
}

#[test]
fn chung_ooi_test4_oblique_impacts_follow_the_stick_slip_solution() {
    // |v| = 3.9 m/s at θ = 5°…85° from the normal, μ = 0.092, e = 0.98, R = 2.5 mm, Al oxide
    // on a rigid plane. Rigid-body impulse theory (e.g. Maw, Barber & Fawcett 1976; Thornton
    // et al. 2013): when tan θ > 7/2·μ(1+e) the contact slides throughout, so the tangential
    // impulse is μ times the normal one: v_t' = v_t − μ(1+e)v_n and R ω' = 5/2·μ(1+e)v_n.
    // Below that the contact sticks and the sphere leaves close to rolling (the rigid limit
    // is v_t' = R ω' = 5/7 v_t; the tangential compliance lets it depart by a fraction of v_t).
    // Sliding regime: within 1 % (the normal restitution's own error, ~0.2 %, enters through
    // (1+e)). Always: |J_t| ≤ μ|J_n| (Coulomb) and no energy gain.
    let (mu, e_n, v, r): (f64, f64, f64, f64) = (0.092, 0.98, 3.9, 2.5e-3);
    let threshold = (3.5 * mu * (1.0 + e_n)).atan().to_degrees();
    for deg in [5.0f64, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 85.0] {
        let cfg = wall_cfg(4000.0, 380e9, 0.23, e_n, mu, None);
        let (sn, cs) = deg.to_radians().sin_cos();
        let (vt, vn) = (v * sn, v * cs);
        let mut p = ParticleTable::default();
        p.push_moving(1, 1, 2.0 * r, [0.0, 0.0, r + 1e-6], [vt, 0.0, -vn]);
        let mut s = Solver::new(&cfg, &p).unwrap();
        let m = 4000.0 * std::f64::consts::PI / 6.0 * (2.0 * r).powi(3);
        let e0 = 0.5 * m * v * v;
        let res = impact(&mut s, |s| s.positions()[0].z - r);
        // A few steps clear of the contact.
        let (va, wa) = (res.v_after, res.w_after);
        let jn = va.z + vn;
        let jt = vt - va.x;
        assert!(
            jt.abs() <= mu * jn.abs() * (1.0 + 1e-9),
            "θ {deg}: J_t/J_n = {}",
            jt / jn
        );
        let e1 = 0.5 * m * va.norm_squared() + 0.2 * m * r * r * wa.norm_squared();
        assert!(e1 <= e0, "θ {deg}: energy {e1} > {e0}");
        if deg > threshold + 5.0 {
            let vt_exp = vt - mu * (1.0 + e_n) * vn;
            let w_exp = 2.5 * mu * (1.0 + e_n) * vn / r;
            eprintln!(
                "hertz test 4: θ {deg}: (v_t' - closed)/v_t = {:+.2e}, ω'/closed - 1 = {:+.2e}",
                (va.x - vt_exp) / vt,
                wa.y / w_exp - 1.0
            );
            assert!(
                (va.x - vt_exp).abs() < 0.01 * vt,
                "θ {deg}: v_t' {} vs {vt_exp}",
                va.x
            );
            assert!(
                (wa.y - w_exp).abs() < 0.01 * w_exp,
                "θ {deg}: ω' {} vs {w_exp}",
                wa.y
            );
        } else if deg < threshold - 5.0 {
            // Sticking: the tangential spring (effective mass 2m/7 with rotation) swings the
            // contact-point velocity u0 to u0·cos φ during the contact, so
            // e_t = 1 − 2/7·(1 − cos φ) ∈ [3/7, 1] (rigid no-slip: 5/7; measured 0.93 at 5°,
            // Maw, Barber & Fawcett's regime of tangential recovery); spin and centre
            // velocity share the tangential impulse as a rolling sphere's do:
            // R ω' = 5/2·(v_t − v_t'), to the torque arm's R − δ (δ/R ≤ 3e-3 here; 5e-3).
            let et = va.x / vt;
            eprintln!(
                "hertz test 4: θ {deg}: sticking, e_t = {et:.3}, J_t/J_n = {:.4}",
                jt / jn
            );
            assert!(
                (3.0 / 7.0 - 1e-9..=1.0 + 1e-9).contains(&et),
                "θ {deg}: e_t {et}"
            );
            assert!(
                (r * wa.y - 2.5 * (vt - va.x)).abs() < 5e-3 * r * wa.y.abs(),
                "θ {deg}: spin {}",
                r * wa.y
            );
        }
    }
}

#[test]
fn hertz_binary_restitution_holds_for_every_size_ratio() {
    // The Tsuji coefficient is size-independent (module doc of contact::hertz), so every pair
    // of a polydisperse mix recovers e: size ratios 1, 3, 10, e = 0.1, 0.5, 0.9, E = 10 MPa,
    // 0.5 m/s each. Tolerance 2 % (the time step's error at the default dt, strongest at high
    // damping: measured −1.1 % at e = 0.1, −0.3 % at e = 0.5, −0.04 % at e = 0.9, ratio 1).
    for ratio in [1.0, 3.0, 10.0] {
        for e in [0.9, 0.5, 0.1] {
            let cfg = SolverConfig::new(
                vec![phase(2500.0, 1e7, 0.3)],
                ContactConfig::hertz_mindlin(e, 0.0),
            );
            let (d1, d2) = (2e-3, 2e-3 * ratio);
            let mut p = ParticleTable::default();
            p.push_moving(1, 1, d1, [-(0.5 * d1 + 1e-5), 0.0, 0.0], [0.5, 0.0, 0.0]);
            p.push_moving(2, 1, d2, [0.5 * d2 + 1e-5, 0.0, 0.0], [-0.5, 0.0, 0.0]);
            let mut s = Solver::new(&cfg, &p).unwrap();
            let r = impact(&mut s, |s| {
                (s.positions()[1] - s.positions()[0]).norm() - 0.5 * (d1 + d2)
            });
            let _ = r.max_overlap;
            let v = s.velocities();
            let e_out = (v[1].x - v[0].x) / 1.0;
            eprintln!(
                "hertz binary: ratio {ratio} e {e}: e_out/e - 1 = {:+.2e}",
                e_out / e - 1.0
            );
            assert!((e_out - e).abs() / e < 0.02, "ratio {ratio} e {e}: {e_out}");
        }
    }
}
