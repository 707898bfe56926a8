//! The vectorised kernel against the scalar oracle, bit for bit.

use polydem_core::rng::stream;
use polydem_core::{ParticleTable, Vec3};
use rand::RngExt as _;

use crate::config::{ContactConfig, KernelChoice, PhaseMaterial, PlaneWall, SolverConfig};
use crate::contact::registry::{ContactSpec, TangentialKind};

use super::Solver;

/// A random polydisperse aggregate that exercises every kind of lane: `n` spheres of
/// diameters 1–3 mm (every 25th 6 mm), each placed against a random earlier one with an
/// overlap of 0–3 % of the smaller diameter and no deeper overlap with any other, random
/// velocities up to 0.3 m/s and spins up to 300 rad/s (so contacts both slide and stick),
/// above a floor; two phases; plus one pair apart from the rest placed exactly touching
/// (radii and positions powers of two, so the overlap is exactly 0).
pub(super) fn bed(n: usize, seed: u64) -> ParticleTable {
    bed_with(n, seed, 0.03, 0.6, 600.0)
}

/// [`bed`] with overlaps of up to `overlap` × the smaller diameter, velocity components up to
/// ±`speed`/2 and spin components up to ±`spin`/2.
pub(super) fn bed_with(
    n: usize,
    seed: u64,
    overlap: f64,
    speed: f64,
    spin_range: f64,
) -> ParticleTable {
    let mut rng = stream(seed, "kernel-bitwise-bed");
    let mut t = ParticleTable::default();
    let mut spin: [Vec<f64>; 3] = Default::default();
    let (mut pos, mut rad): (Vec<Vec3>, Vec<f64>) = (Vec::new(), Vec::new());
    let mut tries = 0;
    while pos.len() < n && tries < 200 * n {
        tries += 1;
        let k = pos.len();
        let d = if k % 25 == 0 {
            6e-3
        } else {
            1e-3 + 2e-3 * rng.random::<f64>()
        };
        let r = 0.5 * d;
        let p = if k == 0 {
            Vec3::new(0.0, 0.0, 0.02)
        } else {
            let a = rng.random_range(0..k);
            let dir = loop {
                let u = Vec3::new(
                    rng.random::<f64>() - 0.5,
                    rng.random::<f64>() - 0.5,
                    rng.random::<f64>() - 0.5,
                );
                if u.norm() > 0.1 && u.norm() < 0.5 {
                    break u.normalize();
                }
            };
            let ov = overlap * rng.random::<f64>() * d.min(2.0 * rad[a]);
            pos[a] + dir * (r + rad[a] - ov)
        };
        let ok = p.z > r
            && pos.iter().zip(&rad).all(|(q, &rq)| {
                let ov = r + rq - (p - q).norm();
                ov <= overlap * d.min(2.0 * rq)
            });
        if !ok {
            continue;
        }
        pos.push(p);
        rad.push(r);
        let v = [0, 1, 2].map(|_| (rng.random::<f64>() - 0.5) * speed);
        t.push_moving(k as u64 + 1, 1 + (k % 2) as u32, d, [p.x, p.y, p.z], v);
        for s in &mut spin {
            s.push((rng.random::<f64>() - 0.5) * spin_range);
        }
    }
    assert_eq!(pos.len(), n, "the aggregate could not grow");
    let r = 2f64.powi(-10);
    for (k, x) in [1.0, 1.0 + 2.0 * r].into_iter().enumerate() {
        t.push(n as u64 + 1 + k as u64, 1, 2.0 * r, [x, 0.0, 0.5]);
        for s in &mut spin {
            s.push(0.0);
        }
    }
    t.spin = Some(spin);
    t
}

/// The laws of the registry, each with friction where it has a tangential part.
pub(super) fn laws() -> Vec<(&'static str, ContactConfig)> {
    let mut out = Vec::new();
    for (normal, damping, tangential, rolling) in [
        ("hooke", "restitution", "none", "none"),
        ("hooke", "restitution", "linear_history", "none"),
        ("hooke", "mfix", "linear_history", "none"),
        ("hooke", "mfix", "linear_history", "constant"),
        ("hooke", "restitution", "linear_history", "epsd"),
        ("hertz", "tsuji", "mindlin", "none"),
        ("hertz", "tsuji", "linear_history", "constant"),
        ("hertz", "tsuji", "mindlin", "epsd"),
    ] {
        let mut c = ContactConfig::lsd(2000.0, 0.6, 0.3);
        c.spec = ContactSpec::from_keywords(normal, damping, tangential, rolling).unwrap();
        c.pair_default.rolling_friction = 0.05;
        c.wall_default.rolling_friction = 0.05;
        c.wall_young_modulus = Some(1e7);
        c.wall_poisson_ratio = Some(0.3);
        // A second pair law for phases 1–2, so lanes gather different parameters.
        let mut i12 = c.pair_default;
        i12.friction = 0.1;
        i12.kn = 1500.0;
        i12.restitution = 0.3;
        c.pairs.push((1, 2, i12));
        let name: &'static str =
            Box::leak(format!("{normal}/{damping}+{tangential}+{rolling}").into_boxed_str());
        out.push((name, c));
    }
    out
}

pub(super) fn config(contact: ContactConfig, kernel: KernelChoice, threads: usize) -> SolverConfig {
    let phase = |rho: f64| {
        let mut p = PhaseMaterial::new(rho);
        p.young_modulus = Some(5e6);
        p.poisson_ratio = Some(0.3);
        p.reference_diameter = Some(2e-3);
        p
    };
    let mut cfg = SolverConfig::new(vec![phase(2500.0), phase(1200.0)], contact);
    cfg.gravity = Vec3::new(0.0, 0.0, -9.81);
    cfg.kernel = kernel;
    cfg.threads = threads;
    cfg.sort_every = 100;
    cfg.planes.push(PlaneWall {
        point: Vec3::zeros(),
        normal: Vec3::new(0.0, 0.0, 1.0),
    });
    cfg
}

fn bits(v: &[Vec3]) -> Vec<[u64; 3]> {
    v.iter()
        .map(|x| [x.x.to_bits(), x.y.to_bits(), x.z.to_bits()])
        .collect()
}

/// Everything a later step depends on, as bits.
fn state(s: &Solver) -> Vec<(&'static str, Vec<[u64; 3]>)> {
    vec![
        ("position", bits(&s.pos)),
        ("velocity", bits(&s.vel)),
        ("spin", bits(&s.omega)),
        ("force", bits(&s.force)),
        ("torque", bits(&s.torque)),
        ("tangential springs", bits(&s.springs.xi)),
        ("rolling springs", bits(&s.springs.roll)),
    ]
}

/// Sliding and sticking contacts in the scalar solver's current state: a contact slides when
/// its spring was reset to the Coulomb cap, |k_t ξ| = μ|F_n| (to rounding), sticks otherwise.
fn slide_stick(s: &Solver) -> (usize, usize) {
    let (mut slide, mut stick) = (0, 0);
    if s.springs.xi.is_empty() {
        return (0, 0);
    }
    for p in 0..s.lists.pairs.pj.len() {
        let (i, j) = (s.lists.pairs.pi[p] as usize, s.lists.pairs.pj[p] as usize);
        let xi = s.springs.xi[p];
        if xi == Vec3::zeros() || s.springs.touch[p] == 0 {
            continue;
        }
        let d = (s.pos[j] - s.pos[i]).norm();
        let ov = s.radius[i] + s.radius[j] - d;
        if ov <= 0.0 {
            continue;
        }
        let pp = &s.table.pp[(s.phase1[i] as usize - 1) * s.table.n + s.phase1[j] as usize - 1];
        // The normal force's elastic part bounds what the cap can be: compare with it loosely.
        let kt_xi = pp.kt * xi.norm();
        let cap_el = pp.mu * pp.kn * ov;
        if kt_xi > 0.5 * cap_el {
            slide += 1;
        } else {
            stick += 1;
        }
    }
    (slide, stick)
}

/// The cohesive laws (each cohesion with a normal, tangential and rolling part it goes with),
/// strong enough at the bed's scale (1–3 mm, forces of order its weights, 1e-4 N, to 1e-3 N)
/// that pairs attract apart (vdW's 0.1 mm outer cutoff) and hold in tension (JKR).
pub(super) fn cohesive_laws() -> Vec<(&'static str, ContactConfig)> {
    let mut out = Vec::new();
    for (normal, damping, tangential, rolling, cohesion) in [
        ("hooke", "restitution", "linear_history", "none", "vdw"),
        ("hertz", "tsuji", "linear_history", "constant", "vdw"),
        ("hooke", "mfix", "linear_history", "epsd", "sjkr"),
        (
            "hooke",
            "restitution",
            "linear_history",
            "constant",
            "sjkr2",
        ),
        ("hertz", "tsuji", "mindlin", "none", "dmt"),
        ("hertz", "tsuji", "mindlin", "epsd", "jkr"),
        ("hertz", "tsuji", "none", "none", "jkr"),
    ] {
        let mut c = ContactConfig::lsd(2000.0, 0.6, 0.3);
        c.spec = ContactSpec::from_keywords(normal, damping, tangential, rolling)
            .unwrap()
            .with_cohesion(cohesion)
            .unwrap();
        if tangential == "none" {
            c.pair_default.friction = 0.0;
            c.wall_default.friction = 0.0;
        }
        for i in [&mut c.pair_default, &mut c.wall_default] {
            i.rolling_friction = 0.05;
            i.hamaker_constant = 1e-18;
            i.vdw_inner_cutoff = 4e-10;
            i.vdw_outer_cutoff = 1e-4;
            i.asperities = 1e-8;
            i.cohesion_energy_density = 5e4;
            i.work_of_adhesion = 0.5;
        }
        c.wall_default.hamaker_constant = 3e-18;
        c.wall_young_modulus = Some(1e7);
        c.wall_poisson_ratio = Some(0.3);
        let mut i12 = c.pair_default;
        i12.friction = c.pair_default.friction * 0.5;
        i12.kn = 1500.0;
        i12.restitution = 0.3;
        i12.hamaker_constant = 5e-19;
        i12.vdw_outer_cutoff = 5e-5;
        i12.cohesion_energy_density = 2e4;
        i12.work_of_adhesion = 0.2;
        c.pairs.push((1, 2, i12));
        let name: &'static str = Box::leak(
            format!("{normal}/{damping}+{tangential}+{rolling}+{cohesion}").into_boxed_str(),
        );
        out.push((name, c));
    }
    out
}

/// Listed pairs apart (gap > 0) within `gap`, and pairs apart whose touch flag is set (JKR
/// bonds in tension).
fn apart_within(s: &Solver, gap: f64) -> (usize, usize) {
    let (mut near, mut held) = (0, 0);
    for p in 0..s.lists.pairs.pj.len() {
        let (i, j) = (s.lists.pairs.pi[p] as usize, s.lists.pairs.pj[p] as usize);
        let (qi, qj) = (s.kp[i], s.kp[j]);
        let d =
            ((qj[0] - qi[0]).powi(2) + (qj[1] - qi[1]).powi(2) + (qj[2] - qi[2]).powi(2)).sqrt();
        let h = d - qi[3] - qj[3];
        if h > 0.0 && h < gap {
            near += 1;
            if s.springs.touch[p] != 0 {
                held += 1;
            }
        }
    }
    (near, held)
}

#[test]
fn simd_kernel_matches_the_scalar_oracle_bit_for_bit_with_cohesion() {
    let levels = KernelChoice::available();
    let particles = bed(700, 3);
    let mut checked = 0;
    for (name, law) in cohesive_laws() {
        let reference = |steps: u64| {
            let mut s = Solver::new(&config(law.clone(), KernelChoice::Scalar, 1), &particles)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            s.run_steps(steps).unwrap_or_else(|e| panic!("{name}: {e}"));
            s
        };
        let (r1, r1000) = (reference(1), reference(1000));
        assert_eq!(
            r1.model_summary().cohesion,
            law.spec.cohesion_name(),
            "{name}"
        );
        // The lanes this test is about: pairs attracting apart (vdW), bonds in tension (JKR).
        let (near, _) = apart_within(&r1, 1e-4);
        let (_, held) = apart_within(&r1000, 1e-4);
        eprintln!(
            "{name}: {near} pairs apart within 0.1 mm at step 1, {held} of them interacting apart at step 1000"
        );
        if law.spec.cohesion == crate::contact::CohesionModel::Vdw {
            assert!(
                near > 50,
                "{name}: only {near} pairs within the outer cutoff apart"
            );
        }
        if law.spec.cohesion == crate::contact::CohesionModel::Jkr {
            assert!(held > 0, "{name}: no JKR bond held in tension");
        }
        for &level in &levels {
            for threads in [1, 2] {
                for (steps, want) in [(1, &r1), (1000, &r1000)] {
                    let mut s =
                        Solver::new(&config(law.clone(), level, threads), &particles).unwrap();
                    s.run_steps(steps).unwrap();
                    assert_eq!(s.id, want.id, "{name} {level:?} {threads} threads");
                    let mut st = state(&s);
                    st.push((
                        "touch",
                        s.springs.touch.iter().map(|&t| [u64::from(t); 3]).collect(),
                    ));
                    let mut ex = state(want);
                    ex.push((
                        "touch",
                        want.springs
                            .touch
                            .iter()
                            .map(|&t| [u64::from(t); 3])
                            .collect(),
                    ));
                    for ((what, got), (_, exp)) in st.into_iter().zip(ex) {
                        let bad = got.iter().zip(&exp).position(|(a, b)| a != b);
                        assert!(
                            got.len() == exp.len() && bad.is_none(),
                            "{name}, {level:?}, {threads} threads, after {steps} steps: {what} differ \
                             (first at {bad:?} of {})",
                            exp.len()
                        );
                    }
                    checked += 1;
                }
            }
        }
    }
    assert!(checked >= cohesive_laws().len() * 4);
}

#[test]
fn simd_kernel_matches_the_scalar_oracle_bit_for_bit() {
    let levels = KernelChoice::available();
    let particles = bed(700, 3);
    let mut checked = 0;
    for (name, law) in laws() {
        let reference = |steps: u64| {
            let mut s = Solver::new(&config(law.clone(), KernelChoice::Scalar, 1), &particles)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            s.run_steps(steps).unwrap_or_else(|e| panic!("{name}: {e}"));
            s
        };
        let (r1, r1000) = (reference(1), reference(1000));
        // The bed must exercise the lanes this test is about.
        let contacts = r1.measure().contacts;
        assert!(contacts > 500, "{name}: only {contacts} contacts");
        if law.spec.tangential != TangentialKind::None {
            let (slide, stick) = slide_stick(&r1);
            assert!(
                slide > 20 && stick > 20,
                "{name}: {slide} sliding, {stick} sticking"
            );
        }
        for &level in &levels {
            for threads in [1, 2] {
                for (steps, want) in [(1, &r1), (1000, &r1000)] {
                    let mut s =
                        Solver::new(&config(law.clone(), level, threads), &particles).unwrap();
                    s.run_steps(steps).unwrap();
                    assert_eq!(s.id, want.id, "{name} {level:?} {threads} threads");
                    for ((what, got), (_, exp)) in state(&s).into_iter().zip(state(want)) {
                        let bad = got.iter().zip(&exp).position(|(a, b)| a != b);
                        assert!(
                            got.len() == exp.len() && bad.is_none(),
                            "{name}, {level:?}, {threads} threads, after {steps} steps: {what} differ \
                             (first at {bad:?} of {})",
                            exp.len()
                        );
                    }
                    checked += 1;
                }
            }
        }
    }
    assert!(checked >= laws().len() * 4);
}

#[test]
fn the_exactly_touching_pair_is_listed_and_gets_no_force() {
    // Two spheres of radius 2^-10 m centred 2^-9 m apart: overlap exactly 0. The pair must be
    // listed and exert no force (its lane is apart), on every kernel.
    let particles = bed(50, 5);
    let law = laws().remove(1).1;
    for &level in &KernelChoice::available() {
        let mut s = Solver::new(&config(law.clone(), level, 1), &particles).unwrap();
        s.refresh_forces();
        let n = s.len();
        let (a, b) = (
            s.id.iter().position(|&i| i == n as u64 - 1).unwrap(),
            s.id.iter().position(|&i| i == n as u64).unwrap(),
        );
        let listed = (0..s.lists.pairs.pj.len()).any(|p| {
            let (i, j) = (s.lists.pairs.pi[p] as usize, s.lists.pairs.pj[p] as usize);
            (i, j) == (a, b) || (i, j) == (b, a)
        });
        assert!(listed, "{level:?}");
        let m = s.mass[a];
        let fz = s.force[a].z + 9.81 * m;
        assert!(
            s.force[a].x.abs() < 1e-9 && fz.abs() < 1e-12,
            "{level:?} {:?}",
            s.force[a]
        );
    }
}

#[test]
fn a_kernel_the_cpu_lacks_is_refused_by_name() {
    let all = [KernelChoice::Avx2, KernelChoice::Avx512];
    let have = KernelChoice::available();
    for k in all {
        let cfg = config(laws().remove(0).1, k, 1);
        let r = Solver::new(&cfg, &ParticleTable::default());
        if have.contains(&k) {
            assert!(r.is_ok());
        } else {
            let e = r.unwrap_err().to_string();
            assert!(e.contains(k.name()) && e.contains("not supported"), "{e}");
        }
    }
}

/// Every cohesive law restored from its captured state continues bit for bit on another
/// thread count (JKR's pair bonds travel as the pairs' touch flags, its wall bonds in the
/// wall springs).
#[test]
fn cohesive_runs_restored_from_their_state_continue_bit_for_bit() {
    let particles = bed(400, 11);
    for (name, law) in cohesive_laws() {
        let cfg = config(law.clone(), KernelChoice::Auto, 1);
        let mut a = Solver::new(&cfg, &particles).unwrap();
        a.run_steps(733).unwrap();
        if law.spec.cohesion.has_bond() {
            // Capture while some bond holds in tension (what the restore must carry).
            while apart_within(&a, 1e-4).1 == 0 && a.step < 20_000 {
                a.run_steps(37).unwrap();
            }
            let (_, held) = apart_within(&a, 1e-4);
            assert!(held > 0, "{name}: no bond in tension at the capture");
            let walls = a.walls.hist.iter().flatten().filter(|h| h.h.formed).count();
            eprintln!("{name}: {held} pair bonds apart, {walls} wall bonds at the capture");
        }
        let st = a.capture_state();
        let mut two = cfg.clone();
        two.threads = 2;
        let mut b = Solver::new(&two, &particles).unwrap();
        b.restore_state(st).unwrap();
        a.run_steps(400).unwrap();
        b.run_steps(400).unwrap();
        assert_eq!(a.id, b.id, "{name}");
        for ((what, x), (_, y)) in state(&a).into_iter().zip(state(&b)) {
            assert!(x == y, "{name}: {what} differ after the restore");
        }
        assert_eq!(a.springs.touch, b.springs.touch, "{name}: touch flags");
    }
}

/// A sphere held under tension by a JKR wall bond (pulled off the floor at 0.9 of the
/// pull-off force 1.5πwR, so it hangs apart, δ < 0, without breaking) restored from its state
/// keeps the bond and continues bit for bit.
#[test]
fn a_jkr_wall_bond_in_tension_survives_a_restore() {
    let (r, w) = (1e-3, 0.05);
    let mut c = ContactConfig::hertz_mindlin(0.5, 0.0);
    c.spec = ContactSpec::from_keywords("hertz", "tsuji", "none", "none")
        .unwrap()
        .with_cohesion("jkr")
        .unwrap();
    c.pair_default.work_of_adhesion = w;
    c.wall_default.work_of_adhesion = w;
    c.wall_young_modulus = Some(1e7);
    c.wall_poisson_ratio = Some(0.3);
    let mut cfg = config(c, KernelChoice::Auto, 1);
    let m = 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let f_c = 1.5 * std::f64::consts::PI * w * r;
    cfg.gravity = Vec3::new(0.0, 0.0, 0.9 * f_c / m);
    let mut p = ParticleTable::default();
    p.push(1, 1, 2.0 * r, [0.0, 0.0, r - 1e-7]);
    let mut a = Solver::new(&cfg, &p).unwrap();
    let bonded_apart = |s: &Solver| s.pos[0].z > r && s.walls.hist[0].iter().any(|h| h.h.formed);
    while !bonded_apart(&a) && a.step < 200_000 {
        a.run_steps(1).unwrap();
    }
    assert!(bonded_apart(&a), "no wall bond in tension");
    let st = a.capture_state();
    let mut two = cfg.clone();
    two.threads = 2;
    let mut b = Solver::new(&two, &p).unwrap();
    b.restore_state(st).unwrap();
    a.run_steps(500).unwrap();
    b.run_steps(500).unwrap();
    for ((what, x), (_, y)) in state(&a).into_iter().zip(state(&b)) {
        assert!(x == y, "{what} differ after the restore");
    }
    // Still held: the bond did not break under 0.9 of its pull-off force.
    assert!(a.walls.hist[0].iter().any(|h| h.h.formed), "the bond broke");
}
