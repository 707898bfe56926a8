//! Cohesion against closed forms: MFiX's van der Waals force (pairs and walls, both branches
//! and the switch), the DMT and JKR pull-off forces from a quasi-static pull, the JKR sticking
//! velocity from the JKR energy balance, and a sphere held under a ceiling by SJKR.

use polydem_core::{ParticleTable, Vec3};
use polydem_solver::contact::registry::ContactSpec;
use polydem_solver::{ContactConfig, PhaseMaterial, PlaneWall, Solver, SolverConfig, TimeStepRule};

use std::f64::consts::PI;

fn hertz_phase(rho: f64, e: f64, nu: f64) -> PhaseMaterial {
    let mut p = PhaseMaterial::new(rho);
    p.young_modulus = Some(e);
    p.poisson_ratio = Some(nu);
    p
}

/// MFiX's pair force (calc_force_dem.f), written from its expressions: for inner < h <
/// outer, A R_eq/(12h²)·[a/(a+R_eq) + 1/(1+a/h)²]; for h ≤ inner, 2πγR_eq·[a/(a+R_eq) +
/// 1/(1+a/D₀)²] with γ = A/(24πD₀²) (check_solids_dem.f); 0 from the outer cutoff on.
fn mfix_pair(a_h: f64, d0: f64, d1: f64, asp: f64, r1: f64, r2: f64, h: f64) -> f64 {
    let req = 2.0 * r1 * r2 / (r1 + r2);
    if h >= d1 {
        0.0
    } else if h > d0 {
        a_h * req / (12.0 * h * h) * (asp / (asp + req) + 1.0 / (1.0 + asp / h).powi(2))
    } else {
        let gamma = a_h / (24.0 * PI * d0 * d0);
        2.0 * PI * gamma * req * (asp / (asp + req) + 1.0 / (1.0 + asp / d0).powi(2))
    }
}

/// MFiX's sphere–wall force (calc_collision_wall_mod.f): A_w R/(6h²)·[a/(a+R) + 1/(1+a/h)²],
/// the plateau 4πγ_w R·[a/(a+R) + 1/(1+a/D₀)²].
fn mfix_wall(a_h: f64, d0: f64, d1: f64, asp: f64, r: f64, h: f64) -> f64 {
    if h >= d1 {
        0.0
    } else if h > d0 {
        a_h * r / (6.0 * h * h) * (asp / (asp + r) + 1.0 / (1.0 + asp / h).powi(2))
    } else {
        let gamma = a_h / (24.0 * PI * d0 * d0);
        4.0 * PI * gamma * r * (asp / (asp + r) + 1.0 / (1.0 + asp / d0).powi(2))
    }
}

const A_PP: f64 = 1e-19;
const A_PW: f64 = 2.5e-19;
const D0: f64 = 4e-10;
const D1: f64 = 1e-7;
const D0_W: f64 = 5e-10;
const D1_W: f64 = 2e-7;
const ASP: f64 = 1e-8;

fn vdw_config() -> SolverConfig {
    let mut c = ContactConfig::lsd(1e3, 0.9, 0.0);
    c.spec = c.spec.with_cohesion("vdw").unwrap();
    for (i, (a, d0, d1)) in [
        (&mut c.pair_default, (A_PP, D0, D1)),
        (&mut c.wall_default, (A_PW, D0_W, D1_W)),
    ] {
        i.hamaker_constant = a;
        i.vdw_inner_cutoff = d0;
        i.vdw_outer_cutoff = d1;
        i.asperities = ASP;
    }
    let mut cfg = SolverConfig::new(vec![PhaseMaterial::new(2500.0)], c);
    cfg.gravity = Vec3::zeros();
    cfg
}

/// Gaps spanning both branches: the plateau (in overlap too), just either side of the
/// switch at D₀, the outer branch, just inside and beyond the outer cutoff.
fn gaps(d0: f64, d1: f64) -> Vec<f64> {
    vec![
        -2e-9,
        0.25 * d0,
        d0 * (1.0 - 1e-9),
        d0 * (1.0 + 1e-9),
        2.0 * d0,
        10.0 * d0,
        0.1 * d1,
        0.5 * d1,
        0.999 * d1,
        1.001 * d1,
    ]
}

#[test]
fn vdw_between_two_spheres_at_rest_is_mfix_formula_on_both_branches() {
    let (r1, r2) = (0.5e-3, 1e-3);
    let mut checked = 0;
    let mut at_switch = Vec::new();
    for h in gaps(D0, D1) {
        let mut p = ParticleTable::default();
        p.push(1, 1, 2.0 * r1, [-r1 - 0.5 * h, 0.0, 0.0]);
        p.push(2, 1, 2.0 * r2, [r2 + 0.5 * h, 0.0, 0.0]);
        let mut s = Solver::new(&vdw_config(), &p).unwrap();
        s.refresh_forces();
        let k = s.ids().iter().position(|&i| i == 1).unwrap();
        let x = s.positions();
        // The gap as the solver sees it (from the rounded positions), so the comparison is of
        // the formula alone.
        let h_seen = (x[1 - k].x - x[k].x).abs() - (r1 + r2);
        let mut want = mfix_pair(A_PP, D0, D1, ASP, r1, r2, h_seen);
        if h_seen < 0.0 {
            want -= 1e3 * -h_seen; // the Hooke spring in overlap
        }
        let got = s.forces()[k].x;
        // 1e-12: the two forms differ only in rounding (γ's 24π against 12, a few operations);
        // the force is exactly 0 beyond the outer cutoff.
        if want == 0.0 {
            assert_eq!(got, 0.0, "h = {h:e}");
        } else {
            assert!(
                (got / want - 1.0).abs() < 1e-12,
                "h = {h:e}: {got:e} N vs MFiX {want:e} N"
            );
        }
        assert_eq!(s.forces()[1 - k].x, -got, "equal and opposite");
        if (h / D0 - 1.0).abs() < 1e-6 {
            at_switch.push(got);
        }
        checked += 1;
    }
    assert_eq!(checked, 10);
    // The switch: the two branches meet (1e-8: the gaps are D₀(1 ± 1e-9), F ∝ 1/h²).
    assert!(
        (at_switch[0] / at_switch[1] - 1.0).abs() < 1e-8,
        "{at_switch:?}"
    );
}

#[test]
fn vdw_between_a_sphere_and_a_wall_is_mfix_formula_on_both_branches() {
    let r = 0.75e-3;
    let mut at_switch = Vec::new();
    for h in gaps(D0_W, D1_W) {
        let mut cfg = vdw_config();
        cfg.planes.push(PlaneWall {
            point: Vec3::zeros(),
            normal: Vec3::new(0.0, 0.0, 1.0),
        });
        let mut p = ParticleTable::default();
        p.push(1, 1, 2.0 * r, [0.0, 0.0, r + h]);
        let mut s = Solver::new(&cfg, &p).unwrap();
        s.refresh_forces();
        let h_seen = s.positions()[0].z - r;
        let mut want = mfix_wall(A_PW, D0_W, D1_W, ASP, r, h_seen);
        if h_seen < 0.0 {
            want -= 1e3 * -h_seen;
        }
        // The attraction pulls the sphere down, towards the wall.
        let got = -s.forces()[0].z;
        if want == 0.0 {
            assert_eq!(got, 0.0, "h = {h:e}");
        } else {
            // As between spheres: rounding only.
            assert!(
                (got / want - 1.0).abs() < 1e-12,
                "h = {h:e}: {got:e} N vs MFiX {want:e} N"
            );
        }
        if (h / D0_W - 1.0).abs() < 1e-6 {
            at_switch.push(got);
        }
    }
    assert!(
        (at_switch[0] / at_switch[1] - 1.0).abs() < 1e-8,
        "{at_switch:?}"
    );
}

/// Two spheres of radius `r` (E, ν, very dense so the kicks of the contact forces cannot
/// change the prescribed motion), overlapping by `d_start`, pulled apart at a relative speed
/// 2v: the largest tension on the way, N.
fn pull(cohesion: &str, w: f64, d_start: f64, v: f64, dt: f64) -> (f64, f64) {
    let (r, e, nu) = (1e-3, 1e7, 0.3);
    let mut c = ContactConfig::hertz_mindlin(1.0, 0.0);
    c.spec = ContactSpec::from_keywords("hertz", "tsuji", "none", "none")
        .unwrap()
        .with_cohesion(cohesion)
        .unwrap();
    c.pair_default.work_of_adhesion = w;
    let mut cfg = SolverConfig::new(vec![hertz_phase(1e9, e, nu)], c);
    cfg.gravity = Vec3::zeros();
    cfg.time_step = TimeStepRule::Fixed { dt, force: true };
    let mut p = ParticleTable::default();
    p.push(1, 1, 2.0 * r, [-r + 0.5 * d_start, 0.0, 0.0]);
    p.push(2, 1, 2.0 * r, [r - 0.5 * d_start, 0.0, 0.0]);
    let mut s = Solver::new(&cfg, &p).unwrap();
    let (mut most, mut last_gap) = (0.0f64, 0.0);
    for _ in 0..200_000 {
        let k = s.ids().iter().position(|&i| i == 1).unwrap();
        s.set_velocity(k, Vec3::new(-v, 0.0, 0.0));
        s.set_velocity(1 - k, Vec3::new(v, 0.0, 0.0));
        s.step().unwrap();
        let k = s.ids().iter().position(|&i| i == 1).unwrap();
        let f = s.forces()[k].x; // > 0: particle 1 pulled towards particle 2
        most = most.max(f);
        let x = s.positions();
        last_gap = (x[1 - k].x - x[k].x).abs() - 2.0 * r;
        if f == 0.0 && last_gap > 0.0 {
            break;
        }
    }
    (most, last_gap)
}

#[test]
fn dmt_and_jkr_pull_off_forces_from_a_quasi_static_pull() {
    let (w, r_star) = (0.05, 0.5e-3);
    let e_star = 1e7 / (2.0 * (1.0 - 0.09));
    let a0 = (9.0 * PI * w * r_star * r_star / (2.0 * e_star)).cbrt();
    let d0 = a0 * a0 / (3.0 * r_star);
    // Pulled by 2v·dt = 1e-4 δ₀ per step.
    let (dt, v) = (1e-6, 0.5e-4 * d0 / 1e-6);
    let (dmt, _) = pull("dmt", w, 2.0 * d0, v, dt);
    let want = 2.0 * PI * w * r_star;
    // DMT: the tension is 2πwR* − F_hertz(δ) at the last δ > 0 sampled, δ < 1e-4 δ₀, where
    // F_hertz/2πwR* < 1e-5; 1e-4 leaves room for that and nothing else.
    assert!(
        (dmt / want - 1.0).abs() < 1e-4,
        "DMT pull-off {dmt:e} N vs 2πwR* = {want:e} N"
    );
    let (jkr, gap) = pull("jkr", w, 2.0 * d0, v, dt);
    let want = 1.5 * PI * w * r_star;
    // JKR: the tension peaks at the break (a = a_c, where dF/da = 0: the largest |F| of the
    // branch), sampled within 1e-4 δ₀ of it: second order in the step, ~1e-8 of F_c; 1e-4
    // leaves room for the last-ulp Newton radius.
    assert!(
        (jkr / want - 1.0).abs() < 1e-4,
        "JKR pull-off {jkr:e} N vs 1.5πwR* = {want:e} N"
    );
    // It held in tension down to δ_c ≈ −0.397 δ₀ (LAMMPS' separation), not to 0.
    assert!(gap > 0.0);
}

/// JKR energy balance (Johnson 1985 §5.5; Thornton & Ning 1998, Powder Technol. 99:154, who
/// size the sticking velocity from the same balance): an elastic impact loses only the work
/// of the adhesive loop, W = ∫ |F| dδ over the tensile branch from δ = 0 to the break
/// δ_c (at a_c, LAMMPS' separation), since loading and unloading follow one curve for δ > 0
/// and the snap-in at δ = 0 costs nothing. So ½m*v_s² = W, and an impact at v > v_s leaves
/// at √(v² − v_s²). Integrated here on the contact radius a: δ(a) = a²/R − √(2πwa/E*),
/// F(a) = 4E*a³/(3R) − √(8πwE*a³), by Simpson's rule.
fn jkr_loss(w: f64, e: f64, r: f64) -> f64 {
    let ac = (9.0 * PI * w * r * r / (8.0 * e)).cbrt();
    let force = |a: f64| 4.0 * e * a * a * a / (3.0 * r) - (8.0 * PI * w * e * a * a * a).sqrt();
    // a at δ = 0: a³ = 2πwR²/E*.
    let a_top = (2.0 * PI * w * r * r / e).cbrt();
    let n = 20_000;
    let h = (a_top - ac) / n as f64;
    let g = |a: f64| {
        // dδ/da
        let dd = 2.0 * a / r - 0.5 * (2.0 * PI * w / (e * a)).sqrt();
        -force(a) * dd
    };
    let mut sum = g(ac) + g(a_top);
    for k in 1..n {
        sum += g(ac + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * h / 3.0
}

fn impact(v: f64) -> (bool, f64) {
    let (r, e, nu, rho, w) = (1e-3, 1e7, 0.3, 2500.0, 0.05);
    let mut c = ContactConfig::hertz_mindlin(1.0, 0.0);
    c.spec = ContactSpec::from_keywords("hertz", "tsuji", "none", "none")
        .unwrap()
        .with_cohesion("jkr")
        .unwrap();
    c.pair_default.work_of_adhesion = w;
    let mut cfg = SolverConfig::new(vec![hertz_phase(rho, e, nu)], c);
    cfg.gravity = Vec3::zeros();
    cfg.time_step = TimeStepRule::Auto { factor: 2000.0 };
    cfg.hertz_reference_speed = Some(v);
    let gap = 1e-8;
    let mut p = ParticleTable::default();
    p.push_moving(
        1,
        1,
        2.0 * r,
        [-r - 0.5 * gap, 0.0, 0.0],
        [0.5 * v, 0.0, 0.0],
    );
    p.push_moving(
        2,
        1,
        2.0 * r,
        [r + 0.5 * gap, 0.0, 0.0],
        [-0.5 * v, 0.0, 0.0],
    );
    let mut s = Solver::new(&cfg, &p).unwrap();
    // Long enough for several contact durations at v.
    let t_end = 50.0 * s.collision_time() + 40.0 * gap / v;
    while s.time() < t_end {
        s.step().unwrap();
    }
    let x = s.positions();
    let sep = (x[1].x - x[0].x).abs() - 2.0 * r;
    let vrel = (s.velocities()[1].x - s.velocities()[0].x).abs();
    (sep > 0.0 && s.forces()[0].x == 0.0, vrel)
}

#[test]
fn jkr_spheres_stick_below_the_sticking_velocity_and_rebound_above_it() {
    let (r_star, e_star, rho) = (0.5e-3, 1e7 / (2.0 * (1.0 - 0.09)), 2500.0);
    let m_star = 0.5 * rho * 4.0 / 3.0 * PI * 1e-9;
    let loss = jkr_loss(0.05, e_star, r_star);
    let v_s = (2.0 * loss / m_star).sqrt();
    eprintln!("JKR loss {loss:e} J, sticking velocity {v_s:e} m/s");
    let (apart, _) = impact(0.8 * v_s);
    assert!(!apart, "at 0.8 v_s the spheres must stick");
    for f in [1.25, 2.0] {
        let (apart, v_out) = impact(f * v_s);
        assert!(apart, "at {f} v_s the spheres must rebound");
        let want = v_s * (f * f - 1.0f64).sqrt();
        eprintln!("at {f} v_s: out at {v_out:e} m/s, energy balance {want:e} m/s");
        // 2 %: the time step (t_c/2000) resolves the tensile branch with ~100 steps, the
        // break is sampled within one step (a first-order error in the work, ~1 %).
        assert!((v_out / want - 1.0).abs() < 0.02, "{v_out:e} vs {want:e}");
    }
}

/// A sphere under a ceiling, held by SJKR against gravity. With Hertz against the rigid
/// wall (K = 4/3 E*√R) and the sphere–plane area A = π(2Rδ − δ²), the net attraction
/// f(δ) = kπ(2Rδ − δ²) − Kδ^{3/2} has a maximum f_max over δ: the most weight SJKR holds.
/// At 0.97 f_max the sphere stays; at 1.03 f_max it falls off.
fn hang(weight_fraction: f64) -> bool {
    let (r, e, nu, rho, k): (f64, f64, f64, f64, f64) = (1e-3, 1e7, 0.3, 2500.0, 3e5);
    let e_star = e / (1.0 - nu * nu);
    let kk = 4.0 / 3.0 * e_star * r.sqrt();
    let f = |d: f64| k * PI * (2.0 * r * d - d * d) - kk * d.powf(1.5);
    let (mut f_max, mut d_max) = (0.0, 0.0);
    for n in 1..200_000 {
        let d = n as f64 * 1e-10;
        if f(d) > f_max {
            (f_max, d_max) = (f(d), d);
        }
    }
    let m = rho * 4.0 / 3.0 * PI * r * r * r;
    let g = weight_fraction * f_max / m;
    let mut c = ContactConfig::hertz_mindlin(0.5, 0.0);
    c.spec = ContactSpec::from_keywords("hertz", "tsuji", "none", "none")
        .unwrap()
        .with_cohesion("sjkr")
        .unwrap();
    c.wall_default.cohesion_energy_density = k;
    let mut cfg = SolverConfig::new(vec![hertz_phase(rho, e, nu)], c);
    cfg.gravity = Vec3::new(0.0, 0.0, -g);
    cfg.planes.push(PlaneWall {
        point: Vec3::new(0.0, 0.0, 0.0),
        normal: Vec3::new(0.0, 0.0, -1.0),
    });
    let mut p = ParticleTable::default();
    p.push(1, 1, 2.0 * r, [0.0, 0.0, -r + d_max]);
    let mut s = Solver::new(&cfg, &p).unwrap();
    let t_end = 2000.0 * s.collision_time();
    while s.time() < t_end {
        s.step().unwrap();
    }
    s.positions()[0].z > -r
}

#[test]
fn sjkr_holds_a_sphere_under_a_ceiling_up_to_the_weight_k_a_allows() {
    assert!(hang(0.97), "held at 0.97 of the most F = k·A allows");
    assert!(!hang(1.03), "must fall at 1.03 of it");
}

/// The time step's rule with cohesion (`CohesionModel::contact_time`): JKR bounds the
/// collision time by π√(m*/(2E*a₀)) where that is shorter than Hertz's, the other laws leave
/// it as the normal law sets it.
#[test]
fn the_collision_time_accounts_for_jkr_bonds_and_only_for_them() {
    let (r, e, nu, rho) = (1e-3, 1e7, 0.3, 2500.0);
    let mut p = ParticleTable::default();
    p.push(1, 1, 2.0 * r, [0.0, 0.0, 0.0]);
    let t_c = |cohesion: &str, w: f64, k: f64| {
        let mut c = ContactConfig::hertz_mindlin(0.5, 0.0);
        c.spec = ContactSpec::from_keywords("hertz", "tsuji", "none", "none")
            .unwrap()
            .with_cohesion(cohesion)
            .unwrap();
        c.pair_default.work_of_adhesion = w;
        c.pair_default.cohesion_energy_density = k;
        let mut cfg = SolverConfig::new(vec![hertz_phase(rho, e, nu)], c);
        cfg.hertz_reference_speed = Some(1.0);
        Solver::new(&cfg, &p).unwrap().collision_time()
    };
    let hertz = t_c("none", 0.0, 0.0);
    // Contact-only laws with a non-stiffening force: the same time, bit for bit.
    assert_eq!(t_c("dmt", 5.0, 0.0), hertz);
    assert_eq!(t_c("sjkr", 0.0, 1e6), hertz);
    // JKR with a large w: a₀ large, its bond time shorter than Hertz's at 1 m/s.
    let w = 50.0;
    let e_star = e / (2.0 * (1.0 - nu * nu));
    let (m_star, r_star) = (0.5 * rho * 4.0 / 3.0 * PI * r * r * r, 0.5 * r);
    let a0 = (9.0 * PI * w * r_star * r_star / (2.0 * e_star)).cbrt();
    let bond = PI * (m_star / (2.0 * e_star * a0)).sqrt();
    assert!(bond < hertz, "{bond:e} vs {hertz:e}");
    let got = t_c("jkr", w, 0.0);
    assert!((got / bond - 1.0).abs() < 1e-12, "{got:e} vs {bond:e}");
    // A weak bond leaves Hertz's.
    assert_eq!(t_c("jkr", 1e-6, 0.0), hertz);
}
