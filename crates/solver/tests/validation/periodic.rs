//! Periodic boundaries through ghosts (images with a shift): a particle crossing a face, a
//! collision across a face against the same collision in open space, and a bed agitated on a
//! floor in a box periodic in x and y.

use super::common::*;
use polydem_core::rng::stream;
use polydem_core::{ParticleTable, Vec3};
use polydem_solver::contact::RollingModel;
use polydem_solver::contact::registry::TangentialKind;
use polydem_solver::{PeriodicBox, PlaneWall, Solver, SolverConfig};
use rand::RngExt as _;

fn periodic(lo: [f64; 3], hi: [f64; 3], axes: [bool; 3]) -> PeriodicBox {
    PeriodicBox {
        lo: Vec3::from(lo),
        hi: Vec3::from(hi),
        periodic: axes,
        max_diameter: None,
    }
}

/// `x` brought into [lo, lo + l) (exact for the few periods used here).
fn into_box(mut x: f64, lo: f64, l: f64) -> f64 {
    while x >= lo + l {
        x -= l;
    }
    while x < lo {
        x += l;
    }
    x
}

#[test]
fn a_particle_crossing_a_periodic_face_keeps_its_velocity_and_reappears_opposite() {
    // One 2 mm sphere at 0.37 m/s along x in a 10 mm box periodic in x, no gravity, for
    // 0.05 s: it crosses the faces twice and must be where free flight puts it, brought back
    // into the box: x = lo + ((x0 + v t − lo) mod L), within 1e-12 m (the round-off of
    // 10⁵ steps of x += v dt), with its velocity unchanged to the bit.
    let mut cfg = lsd_config(&[2500.0], 1000.0, 0.5, 0.0);
    cfg.periodic = Some(periodic([0.0; 3], [0.01; 3], [true, false, false]));
    let mut p = ParticleTable::default();
    let (x0, v) = (0.009, 0.37);
    p.push_moving(1, 1, 2e-3, [x0, 0.005, 0.005], [v, 0.0, 0.0]);
    let mut s = Solver::new(&cfg, &p).unwrap();
    assert!(s.ghosts() >= 1, "no image of a particle beside the face");
    s.run_until(0.05, None, &mut ()).unwrap();
    let t = s.time();
    let want = into_box(x0 + v * t, 0.0, 0.01);
    let got = s.positions()[0];
    let err = into_box(got.x - want + 0.005, 0.0, 0.01) - 0.005;
    eprintln!(
        "periodic: crossing, x - free flight = {err:+.2e} m after {} wraps",
        s.wraps()
    );
    assert!(
        err.abs() < 1e-12,
        "x {} vs free flight {want} ({err:e} m)",
        got.x
    );
    assert_eq!((got.y, got.z), (0.005, 0.005));
    assert_eq!(s.velocities()[0], Vec3::new(v, 0.0, 0.0));
    assert_eq!(s.wraps(), 2, "two crossings, each shifted back once");
    assert!(
        (0.0..0.01 + 1e-3).contains(&got.x),
        "x {} not brought back",
        got.x
    );
}

#[test]
fn a_head_on_collision_across_a_periodic_face_rebounds_as_in_open_space() {
    // Two 2 mm spheres meeting at ±0.5 m/s across the x face of a 20 mm periodic box, and
    // the same two meeting in open space (B at A + 3 mm): the rebound must be the same to
    // 1e-9 relative (the pair is computed once from each side, with positions that differ
    // by the period, so only round-off may differ), and both must give the LSD closed form
    // e_out = e = 0.5 within 0.35 % (the tolerance of the open-space tests at dt = t_c/50).
    let e = 0.5;
    let cfg_open = lsd_config(&[2500.0], 1000.0, e, 0.0);
    let mut cfg = cfg_open.clone();
    cfg.periodic = Some(periodic([0.0; 3], [0.02; 3], [true, false, false]));
    let pair = |xb: f64| {
        let mut p = ParticleTable::default();
        p.push_moving(1, 1, 2e-3, [0.0185, 0.01, 0.01], [0.5, 0.0, 0.0]);
        p.push_moving(2, 1, 2e-3, [xb, 0.01, 0.01], [-0.5, 0.0, 0.0]);
        p
    };
    let mut open = Solver::new(&cfg_open, &pair(0.0215)).unwrap();
    let mut per = Solver::new(&cfg, &pair(0.0015)).unwrap();
    assert_eq!(open.dt(), per.dt());
    for _ in 0..4000 {
        open.step().unwrap();
        per.step().unwrap();
    }
    let vel = |s: &Solver, id: u64| {
        let k = s.ids().iter().position(|&i| i == id).unwrap();
        s.velocities()[k]
    };
    for id in [1, 2] {
        let (a, b) = (vel(&open, id), vel(&per, id));
        assert!(
            (a - b).norm() <= 1e-9 * a.norm(),
            "particle {id}: open {a:?}, periodic {b:?}"
        );
        let e_out = a.x.abs() / 0.5;
        eprintln!(
            "periodic: head-on across the face, particle {id}: e_out/e - 1 = {:+.2e}, |v_open - v_periodic|/|v| = {:.2e}",
            e_out / e - 1.0,
            (a - b).norm() / a.norm()
        );
        assert!((e_out - e).abs() / e < 0.0035, "e_out {e_out}");
        assert!(
            a.x * if id == 1 { 1.0 } else { -1.0 } < 0.0,
            "no rebound: {a:?}"
        );
    }
    // They really met across the face: in the periodic run they stay on both sides of it.
    let x = |s: &Solver, id: u64| s.positions()[s.ids().iter().position(|&i| i == id).unwrap()].x;
    assert!(x(&per, 1) > 0.01 && x(&per, 2) < 0.01);
    assert!((into_box(x(&open, 2), 0.0, 0.02) - x(&per, 2)).abs() < 1e-12);
}

/// A bed on a floor: `n` spheres (1–2 mm, two phases) on a jittered cubic lattice of pitch
/// 2.1 mm filling a 21 mm × 21 mm column from the floor, random velocities up to ±0.5 m/s
/// per component with the horizontal mean removed (zero horizontal momentum to round-off),
/// random spins.
fn bed(n: usize, seed: u64) -> (ParticleTable, f64) {
    let mut rng = stream(seed, "periodic-bed");
    let (a, side) = (2.1e-3, 10usize);
    let mut t = ParticleTable::default();
    let mut spin: [Vec<f64>; 3] = Default::default();
    for k in 0..n {
        let (ix, iy, iz) = (k % side, (k / side) % side, k / (side * side));
        let d = 1e-3 + 1e-3 * rng.random::<f64>();
        let c = [ix, iy, iz].map(|c| a * (c as f64 + 0.5));
        let j: [f64; 3] = std::array::from_fn(|_| (rng.random::<f64>() - 0.5) * (a - d));
        let v: [f64; 3] = std::array::from_fn(|_| rng.random::<f64>() - 0.5);
        t.push_moving(
            k as u64 + 1,
            1 + (k % 2) as u32,
            d,
            [c[0] + j[0], c[1] + j[1], c[2] + j[2]],
            v,
        );
        for s in &mut spin {
            s.push((rng.random::<f64>() - 0.5) * 200.0);
        }
    }
    // Remove the mean horizontal momentum (masses ∝ ρ d³).
    let m: Vec<f64> = (0..n)
        .map(|k| if t.phase[k] == 1 { 2500.0 } else { 1500.0 } * t.d[k].powi(3))
        .collect();
    let mt: f64 = m.iter().sum();
    let px: f64 = (0..n).map(|k| m[k] * t.vx[k]).sum::<f64>() / mt;
    let py: f64 = (0..n).map(|k| m[k] * t.vy[k]).sum::<f64>() / mt;
    for k in 0..n {
        t.vx[k] -= px;
        t.vy[k] -= py;
    }
    t.spin = Some(spin);
    (t, side as f64 * a)
}

/// LSD with friction for the bed's two phases, gravity, a floor, periodic in x and y over
/// the bed's `l` × `l` column.
fn floor_bed_config(l: f64) -> SolverConfig {
    let mut cfg = lsd_config(&[2500.0, 1500.0], 1000.0, 0.5, 0.3);
    cfg.gravity = Vec3::new(0.0, 0.0, -9.81);
    cfg.planes.push(PlaneWall {
        point: Vec3::zeros(),
        normal: Vec3::new(0.0, 0.0, 1.0),
    });
    cfg.periodic = Some(periodic([0.0; 3], [l, l, 0.1], [true, true, false]));
    cfg
}

fn shuffled(t: &ParticleTable, seed: u64) -> ParticleTable {
    let mut rng = stream(seed, "periodic-shuffle");
    let mut order: Vec<usize> = (0..t.len()).collect();
    for k in (1..order.len()).rev() {
        order.swap(k, rng.random_range(0..=k));
    }
    let pick = |v: &[f64]| order.iter().map(|&k| v[k]).collect::<Vec<f64>>();
    ParticleTable {
        id: order.iter().map(|&k| t.id[k]).collect(),
        phase: order.iter().map(|&k| t.phase[k]).collect(),
        d: pick(&t.d),
        x: pick(&t.x),
        y: pick(&t.y),
        z: pick(&t.z),
        vx: pick(&t.vx),
        vy: pick(&t.vy),
        vz: pick(&t.vz),
        spin: t
            .spin
            .as_ref()
            .map(|s| [pick(&s[0]), pick(&s[1]), pick(&s[2])]),
        extra: Default::default(),
    }
}

/// Position, velocity and spin bits by id.
fn by_id(s: &Solver) -> Vec<(u64, [u64; 9])> {
    let mut v: Vec<(u64, [u64; 9])> = (0..s.len())
        .map(|k| {
            let (x, u, w) = (
                s.positions()[k],
                s.velocities()[k],
                s.angular_velocities()[k],
            );
            (
                s.ids()[k],
                [x.x, x.y, x.z, u.x, u.y, u.z, w.x, w.y, w.z].map(f64::to_bits),
            )
        })
        .collect();
    v.sort_unstable_by_key(|r| r.0);
    v
}

#[test]
fn a_periodic_bed_conserves_count_and_horizontal_momentum_and_does_not_depend_on_order_or_threads()
{
    // 2000 spheres (1–2 mm) agitated (±0.5 m/s) on a frictionless floor in a 21 mm × 21 mm
    // box periodic in x and y, friction 0.3 and constant rolling resistance between spheres,
    // 3000 steps under gravity. Checked: the count; particles crossed the faces; the largest
    // overlap is no worse than 1.5 × that of the same bed between four plane side walls;
    // the horizontal momentum, which only pair forces change (equal and opposite, a pair
    // across a face computed once from each side), stays below 1e-11 × Σ m|v| (the sum's own
    // round-off bound is n ε = 2.2e-13 of it; measured in the log); and the
    // bits by id do not change with 2 threads, nor with the input shuffled and sorted
    // every 25 steps.
    let (particles, l) = bed(2000, 4);
    let mut base = lsd_config(&[2500.0, 1500.0], 1000.0, 0.5, 0.3);
    base.contact.spec.rolling = RollingModel::ConstantTorque;
    base.contact.pair_default.rolling_friction = 0.05;
    base.contact.wall_default.friction = 0.0;
    base.contact.wall_default.rolling_friction = 0.0;
    base.gravity = Vec3::new(0.0, 0.0, -9.81);
    base.planes.push(PlaneWall {
        point: Vec3::zeros(),
        normal: Vec3::new(0.0, 0.0, 1.0),
    });
    let mut cfg = base.clone();
    cfg.periodic = Some(periodic([0.0; 3], [l, l, 0.1], [true, true, false]));
    let steps = 3000;
    let run = |cfg: &SolverConfig, p: &ParticleTable| {
        let mut s = Solver::new(cfg, p).unwrap();
        let mut worst: f64 = 0.0;
        for _ in 0..steps / 100 {
            s.run_steps(100).unwrap();
            worst = worst.max(s.stats().max_overlap_ratio);
        }
        (s, worst)
    };
    let (s1, worst) = run(&cfg, &particles);
    assert_eq!(s1.len(), 2000);
    assert!(s1.ghosts() > 100, "{} ghosts", s1.ghosts());
    assert!(s1.wraps() > 50, "only {} crossings", s1.wraps());
    for p in s1.positions() {
        assert!((-1e-3..l + 1e-3).contains(&p.x) && (-1e-3..l + 1e-3).contains(&p.y));
    }
    // The same bed between side walls.
    let mut walled = base.clone();
    for k in 0..2 {
        let mut n = Vec3::zeros();
        n[k] = 1.0;
        walled.planes.push(PlaneWall {
            point: Vec3::zeros(),
            normal: n,
        });
        let mut q = Vec3::zeros();
        q[k] = l;
        walled.planes.push(PlaneWall {
            point: q,
            normal: -n,
        });
    }
    let (_, worst_walled) = run(&walled, &particles);
    eprintln!("largest overlap / d: periodic {worst:.3e}, walled {worst_walled:.3e}");
    assert!(worst > 0.0 && worst <= 1.5 * worst_walled);
    // Horizontal momentum.
    let (mut p, mut scale) = (Vec3::zeros(), 0.0);
    let masses: Vec<f64> = (0..s1.len())
        .map(|k| {
            let rho = if s1.ids()[k] % 2 == 1 { 2500.0 } else { 1500.0 };
            rho * std::f64::consts::PI / 6.0 * s1.diameters()[k].powi(3)
        })
        .collect();
    for (m, v) in masses.iter().zip(s1.velocities()) {
        p += v * *m;
        scale += m * v.norm();
    }
    eprintln!(
        "horizontal momentum {:.3e} {:.3e} of Σ m|v| {scale:.3e} kg m/s",
        p.x, p.y
    );
    assert!(p.x.abs() < 1e-11 * scale && p.y.abs() < 1e-11 * scale);
    // Threads and order.
    let reference = by_id(&s1);
    let mut two = cfg.clone();
    two.threads = 2;
    assert!(
        by_id(&run(&two, &particles).0) == reference,
        "2 threads differ"
    );
    let mut sorted = cfg.clone();
    sorted.sort_every = 25;
    assert!(
        by_id(&run(&sorted, &shuffled(&particles, 9)).0) == reference,
        "shuffled and sorted input differs"
    );
}

#[test]
fn a_periodic_run_restored_from_its_state_continues_bit_for_bit() {
    // The state carries no ghosts: they are re-derived from the positions of the last
    // build. Capture mid-run (between rebuilds, with particles past the faces and contacts
    // across them), restore into a fresh solver on 2 threads, and both must agree to the bit
    // 500 steps later.
    let (particles, l) = bed(1000, 5);
    let mut cfg = floor_bed_config(l);
    cfg.sort_every = 50;
    let mut a = Solver::new(&cfg, &particles).unwrap();
    a.run_steps(2077).unwrap();
    assert!(a.wraps() > 0 && a.ghosts() > 0);
    let state = a.capture_state();
    let mut two = cfg.clone();
    two.threads = 2;
    let mut b = Solver::new(&two, &particles).unwrap();
    b.restore_state(state).unwrap();
    a.run_steps(500).unwrap();
    b.run_steps(500).unwrap();
    assert!(by_id(&a) == by_id(&b), "the restored run differs");
    assert_eq!(a.ghosts(), b.ghosts());
}

#[test]
fn bad_periodic_boxes_are_refused_by_name() {
    let mut p = ParticleTable::default();
    p.push(1, 1, 2e-3, [0.003, 0.003, 0.003]);
    let cfg = |b: PeriodicBox, plane: Option<Vec3>| {
        let mut c = lsd_config(&[2500.0], 1000.0, 0.5, 0.0);
        c.periodic = Some(b);
        if let Some(n) = plane {
            c.planes.push(PlaneWall {
                point: Vec3::zeros(),
                normal: n,
            });
        }
        c
    };
    let err = |c: SolverConfig| Solver::new(&c, &p).unwrap_err().to_string();
    // 5 mm along y: two ghost widths are 2 × (2 mm + 0.4 mm skin) = 4.8 mm < 5 mm passes,
    // 4.5 mm does not.
    assert!(
        Solver::new(
            &cfg(
                periodic([0.0; 3], [0.01, 0.005, 0.01], [true, true, false]),
                None
            ),
            &p
        )
        .is_ok()
    );
    let e = err(cfg(
        periodic([0.0; 3], [0.01, 0.0045, 0.01], [true, true, false]),
        None,
    ));
    assert!(
        e.contains("periodic y axis is 0.0045 m long") && e.contains("two ghost widths"),
        "{e}"
    );
    // A declared larger diameter widens the ghost layer.
    let mut b = periodic([0.0; 3], [0.01, 0.01, 0.01], [true, false, false]);
    b.max_diameter = Some(5e-3);
    let e = err(cfg(b, None));
    assert!(
        e.contains("periodic x axis") && e.contains("largest diameter 0.005"),
        "{e}"
    );
    // A plane cutting a periodic face.
    let e = err(cfg(
        periodic([0.0; 3], [0.01; 3], [true, false, false]),
        Some(Vec3::new(1.0, 0.0, 1.0)),
    ));
    assert!(
        e.contains("planes[0]") && e.contains("cuts the periodic x faces"),
        "{e}"
    );
    // A particle outside the periodic box.
    let e = err(cfg(
        periodic([0.0; 3], [0.002, 0.01, 0.01], [true, false, false]),
        None,
    ));
    assert!(
        e.contains("outside the periodic box") || e.contains("periodic x axis"),
        "{e}"
    );
    let mut q = ParticleTable::default();
    q.push(7, 1, 2e-3, [0.012, 0.003, 0.003]);
    let e = Solver::new(
        &cfg(periodic([0.0; 3], [0.01; 3], [true, false, false]), None),
        &q,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("centre x = 0.012 m is outside the periodic box"),
        "{e}"
    );
    // No periodic axis.
    let e = err(cfg(periodic([0.0; 3], [0.01; 3], [false; 3]), None));
    assert!(e.contains("no periodic axis"), "{e}");
}

#[test]
fn a_sticking_contact_keeps_its_spring_while_a_sphere_is_wrapped_across_the_face() {
    // Two 2 mm spheres drifting along x at 2 m/s, meeting at ±0.1 m/s along their line of
    // centres with 2 mm/s of sliding (a sticking friction contact: its spring stays far
    // below the Coulomb cap, μ = 0.5, so it carries memory), just before the
    // periodic x face: during the contact one sphere crosses the face and is shifted back at
    // a rebuild (rebuilds come every 0.1 ms at these speeds), so the pair goes from owned–owned
    // to two pairs with ghosts and its tangential spring must follow it. Velocities and spins
    // after the contact must be those of the same contact in open space to 1e-9 relative
    // (a spring reset at the wrap changes the friction impulse by its whole elastic part).
    let mut cfg_open = lsd_config(&[2500.0], 1000.0, 0.5, 0.5);
    cfg_open.contact.spec.tangential = TangentialKind::LinearHistory;
    let mut cfg = cfg_open.clone();
    cfg.periodic = Some(periodic([0.0; 3], [0.02; 3], [true, false, false]));
    // B ahead of A by 1.2 mm along x and 1.66 mm along y (2.05 mm apart), approaching along
    // their line of centres at 0.2 m/s with 2 mm/s of sliding along x; B crosses the face at
    // about 0.3 ms, during the contact, and A only after it.
    let (a, b) = (Vec3::new(0.0182, 0.01, 0.01), Vec3::new(0.0194, 0.01, 0.01));
    let b = b + Vec3::new(0.0, (2.05e-3f64.powi(2) - 1.2e-3f64.powi(2)).sqrt(), 0.0);
    let n = (b - a).normalize();
    let drift = Vec3::new(2.0, 0.0, 0.0);
    let (va, vb) = (
        drift + n * 0.1,
        drift - n * 0.1 + Vec3::new(0.002, 0.0, 0.0),
    );
    let mut p = ParticleTable::default();
    p.push_moving(1, 1, 2e-3, a.into(), va.into());
    p.push_moving(2, 1, 2e-3, b.into(), vb.into());
    let mut open = Solver::new(&cfg_open, &p).unwrap();
    let mut per = Solver::new(&cfg, &p).unwrap();
    let mut wrapped_in_contact = false;
    let mut touched = false;
    for _ in 0..3000 {
        open.step().unwrap();
        let (w0, c0) = (per.wraps(), per.stats().contacts);
        per.step().unwrap();
        let c1 = per.stats().contacts;
        touched |= c1 > 0;
        wrapped_in_contact |= per.wraps() > w0 && c0 > 0 && c1 > 0;
    }
    assert!(touched && wrapped_in_contact, "no wrap during the contact");
    let at = |s: &Solver, id: u64| s.ids().iter().position(|&i| i == id).unwrap();
    for id in [1, 2] {
        let (a, b) = (at(&open, id), at(&per, id));
        let (va, vb) = (open.velocities()[a], per.velocities()[b]);
        let (wa, wb) = (open.angular_velocities()[a], per.angular_velocities()[b]);
        eprintln!(
            "periodic: spring across the face, particle {id}: |Δv|/|v| = {:.2e}, |Δω|/|ω| = {:.2e}",
            (va - vb).norm() / va.norm(),
            (wa - wb).norm() / wa.norm()
        );
        assert!(
            (va - vb).norm() <= 1e-9 * va.norm(),
            "{id}: v {va:?} vs {vb:?}"
        );
        assert!(
            (wa - wb).norm() <= 1e-9 * wa.norm(),
            "{id}: ω {wa:?} vs {wb:?}"
        );
        // Friction acted: the spheres spin and the drift changed.
        assert!(wa.norm() > 0.1, "{id}: ω {wa:?}");
    }
}

#[test]
fn room_for_a_new_sphere_counts_the_images_across_periodic_faces() {
    // A 2 mm sphere 1.5 mm from the high x face of a 10 mm periodic box: a 2 mm sphere 0.4 mm
    // beyond the low face's inside overlaps its image (centres 1.9 mm apart across the face),
    // one 0.6 mm in does not (2.1 mm); along the open y axis there is no image.
    let mut cfg = lsd_config(&[2500.0], 1000.0, 0.5, 0.0);
    cfg.periodic = Some(periodic([0.0; 3], [0.01; 3], [true, false, false]));
    let mut p = ParticleTable::default();
    p.push(1, 1, 2e-3, [0.0085, 0.0085, 0.005]);
    let s = Solver::new(&cfg, &p).unwrap();
    assert!(!s.has_room(&Vec3::new(0.0004, 0.0085, 0.005), 1e-3));
    assert!(s.has_room(&Vec3::new(0.0006, 0.0085, 0.005), 1e-3));
    assert!(s.has_room(&Vec3::new(0.0085, 0.0004, 0.005), 1e-3));
}

#[test]
fn an_outlet_beside_a_periodic_face_removes_what_reaches_it_whatever_the_threads_or_order() {
    // The agitated periodic bed above with an outlet box along the face x = 0, up to 4 mm
    // high: particles (and the images of particles) beside the face, touching others, leave
    // while the rest keep colliding across both faces. Checked: every particle is either
    // left or counted by the outlet, ids stay unique, and the bits by id do not change with
    // 2 threads nor with the input shuffled and sorted every 25 steps (the springs of the
    // removed particles' pairs are dropped, the survivors' carried by id).
    use polydem_solver::{OutletConfig, OutletShape};
    let (particles, l) = bed(2000, 5);
    let mut cfg = floor_bed_config(l);
    cfg.outlets.push(OutletConfig {
        name: "side".into(),
        shape: OutletShape::Box {
            min: Vec3::new(0.0, 0.0, 0.0),
            max: Vec3::new(3e-3, l, 4e-3),
        },
    });
    let run = |cfg: &SolverConfig, p: &ParticleTable| {
        let mut s = Solver::new(cfg, p).unwrap();
        s.run_steps(3000).unwrap();
        s
    };
    let s1 = run(&cfg, &particles);
    let removed: u64 = s1.outlet_stats()[0].1.count.iter().sum();
    eprintln!("{removed} removed, {} crossings", s1.wraps());
    assert!(removed > 20, "only {removed} removed");
    assert!(s1.wraps() > 20, "only {} crossings", s1.wraps());
    assert_eq!(s1.len() as u64 + removed, 2000);
    let mut ids = s1.ids().to_vec();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), s1.len());
    let reference = by_id(&s1);
    let mut two = cfg.clone();
    two.threads = 2;
    assert!(
        by_id(&run(&two, &particles)) == reference,
        "2 threads differ"
    );
    let mut sorted = cfg.clone();
    sorted.sort_every = 25;
    assert!(
        by_id(&run(&sorted, &shuffled(&particles, 3))) == reference,
        "shuffled and sorted input differs"
    );
}

#[test]
fn outlets_that_cross_a_periodic_face_are_refused_by_name() {
    use polydem_solver::{OutletConfig, OutletShape};
    let (particles, l) = bed(100, 6);
    let mut cfg = lsd_config(&[2500.0, 1500.0], 1000.0, 0.5, 0.3);
    cfg.periodic = Some(periodic([0.0; 3], [l, l, 0.1], [true, true, false]));
    let with = |shape: OutletShape| {
        let mut c = cfg.clone();
        c.outlets.push(OutletConfig {
            name: "o".into(),
            shape,
        });
        Solver::new(&c, &particles)
            .map(|_| ())
            .map_err(|e| e.to_string())
    };
    // A plane whose normal has a periodic component.
    let e = with(OutletShape::Plane {
        point: Vec3::new(0.01, 0.0, 0.0),
        normal: Vec3::new(1.0, 0.0, 0.0),
    })
    .unwrap_err();
    assert!(
        e.contains("outlets[0]") && e.contains("periodic x faces"),
        "{e}"
    );
    // A box beyond the periodic box along y.
    let e = with(OutletShape::Box {
        min: Vec3::new(0.0, -1e-3, 0.0),
        max: Vec3::new(3e-3, l, 4e-3),
    })
    .unwrap_err();
    assert!(
        e.contains("outlets[0]") && e.contains("periodic y faces"),
        "{e}"
    );
    // A floor outlet (normal along the open z axis) and a box inside are fine.
    with(OutletShape::Plane {
        point: Vec3::zeros(),
        normal: Vec3::new(0.0, 0.0, 1.0),
    })
    .unwrap();
    with(OutletShape::Box {
        min: Vec3::zeros(),
        max: Vec3::new(3e-3, l, 4e-3),
    })
    .unwrap();
}

#[test]
fn spheres_added_between_rebuilds_beside_a_periodic_face_keep_stats_and_restores_exact() {
    // Spheres added mid-run into a periodic bed, clear of the others, are taken into the
    // current lists without a rebuild (the ghosts follow the owned particles in the packed
    // arrays: the new ones go between). The statistics right after read them in place;
    // a state captured right then (before any step) continues bit for bit; and the run
    // agrees with one that rebuilt its lists at the insertion, 400 steps later, by id.
    let (particles, l) = bed(600, 9);
    let cfg = floor_bed_config(l);
    let mut a = Solver::new(&cfg, &particles).unwrap();
    a.run_steps(1500).unwrap();
    // High above the bed, next to the low x face (its images are ghosts at once).
    let mut add = ParticleTable::default();
    for (k, x) in [0.001, 0.5 * l, l - 0.001].into_iter().enumerate() {
        let p = Vec3::new(x, 0.5 * l, 0.08);
        assert!(a.has_room(&p, 0.0008), "no room at {p:?}");
        add.push_moving(
            10_000 + k as u64,
            1,
            1.6e-3,
            [p.x, p.y, p.z],
            [0.0, 0.0, -0.5],
        );
    }
    let rebuilds = a.rebuilds();
    let before = a.stats();
    a.add_particles(&add).unwrap();
    assert_eq!(a.rebuilds(), rebuilds, "taken in without a rebuild");
    let st = a.stats();
    assert_eq!(st.particles, before.particles + 3);
    assert_eq!(
        st.contacts, before.contacts,
        "the new spheres touch nothing"
    );
    let state = a.capture_state();
    let mut b = Solver::new(&cfg, &particles).unwrap();
    b.restore_state(state).unwrap();
    let mut c = Solver::new(&cfg, &particles).unwrap();
    c.restore_state(a.capture_state()).unwrap();
    c.rebuild_neighbors();
    a.run_steps(400).unwrap();
    b.run_steps(400).unwrap();
    c.run_steps(400).unwrap();
    assert!(by_id(&a) == by_id(&b), "the restored run differs");
    let (ra, rc) = (by_id(&a), by_id(&c));
    assert_eq!(ra.len(), 603);
    // With an extra rebuild the wraps come at other steps: positions agree to round-off.
    for (x, y) in ra.iter().zip(&rc) {
        assert_eq!(x.0, y.0);
        for k in 0..3 {
            let (p, q) = (f64::from_bits(x.1[k]), f64::from_bits(y.1[k]));
            let d = (p - q).abs();
            assert!(d < 1e-12 || (d - l).abs() < 1e-12, "id {}: {p} vs {q}", x.0);
        }
    }
}
