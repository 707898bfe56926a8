//! Results that do not depend on the particles' index order: the input's order and the spatial
//! sort (`SolverConfig::sort_every`) renumber the particles, and on an MPI rank the local
//! indices differ from a serial run's, so pair orientation, partner order, the reverse index and
//! the carried springs must all follow the global ids.

use polydem_core::ParticleTable;
use polydem_core::rng::stream;
use rand::RngExt as _;

use crate::config::KernelChoice;

use super::Solver;
use super::kernel_tests::{config, laws};

/// `t` with its rows in a random order (a Fisher–Yates shuffle from a named stream).
fn shuffled(t: &ParticleTable, seed: u64) -> ParticleTable {
    let mut rng = stream(seed, "order-shuffle");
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

/// Position, velocity and spin of every particle as bits, by id.
pub(super) fn by_id(s: &Solver) -> Vec<(u64, [u64; 9])> {
    let mut v: Vec<(u64, [u64; 9])> = (0..s.len())
        .map(|k| {
            let (x, u, w) = (s.pos[k], s.vel[k], s.omega[k]);
            (
                s.id[k],
                [x.x, x.y, x.z, u.x, u.y, u.z, w.x, w.y, w.z].map(f64::to_bits),
            )
        })
        .collect();
    v.sort_unstable_by_key(|r| r.0);
    v
}

/// A dense polydisperse aggregate on the floor: a 10 × 10 × 6 cubic lattice of pitch 3 mm,
/// jittered by up to ±0.05 mm, diameters drawn from seven values 2.8–3.1 mm (many equal radii:
/// ties in size, where ownership used to fall to the index) and every 10th site a 1.5 mm
/// sphere; two phases; velocities converging on the centre (−20 /s × offset, up to 0.15 m/s,
/// so the aggregate is squeezed and keeps its contacts) plus ±0.01 m/s at random, and random
/// spins of up to ±10 rad/s.
pub(super) fn squeezed_lattice(seed: u64) -> ParticleTable {
    let mut rng = stream(seed, "order-lattice");
    let mut t = ParticleTable::default();
    let mut spin: [Vec<f64>; 3] = Default::default();
    let a = 3e-3;
    let centre = [4.5 * a, 4.5 * a, 3.0 * a];
    let mut k = 0u64;
    for ix in 0..10 {
        for iy in 0..10 {
            for iz in 0..6 {
                let d = if k % 10 == 9 {
                    1.5e-3
                } else {
                    2.8e-3 + 0.05e-3 * f64::from(rng.random_range(0..7u32))
                };
                let mut p = [ix, iy, iz].map(|c| a * f64::from(c));
                p[2] += 1.6e-3;
                for x in &mut p {
                    *x += (rng.random::<f64>() - 0.5) * 1e-4;
                }
                let v: [f64; 3] = std::array::from_fn(|c| {
                    -20.0 * (p[c] - centre[c]) + (rng.random::<f64>() - 0.5) * 0.02
                });
                k += 1;
                t.push_moving(k, 1 + (k % 2) as u32, d, p, v);
                for s in &mut spin {
                    s.push((rng.random::<f64>() - 0.5) * 20.0);
                }
            }
        }
    }
    t.spin = Some(spin);
    t
}

#[test]
fn results_do_not_depend_on_the_particles_index_order() {
    // A dense polydisperse aggregate (1–3 mm, every 25th 6 mm: equal radii, where ownership
    // used to fall to the index) with friction and rolling springs on a floor, 1000 steps:
    // the input shuffled, and spatial sorts every 0, 1 and 25 steps, must give the same bits
    // per id as the input order without sorts.
    let particles = squeezed_lattice(8);
    let laws = laws();
    for name in [
        "hooke/restitution+linear_history+epsd",
        "hertz/tsuji+mindlin+epsd",
    ] {
        let law = &laws.iter().find(|l| l.0 == name).expect("law").1;
        let run = |p: &ParticleTable, sort_every: u64| {
            let mut cfg = config(law.clone(), KernelChoice::Scalar, 1);
            cfg.sort_every = sort_every;
            let mut s = Solver::new(&cfg, p).unwrap_or_else(|e| panic!("{name}: {e}"));
            eprintln!(
                "{name}: dt {:e} s, {} contacts at the start",
                s.dt(),
                s.measure().contacts
            );
            s.run_steps(1000).unwrap_or_else(|e| panic!("{name}: {e}"));
            let contacts = s.measure().contacts;
            eprintln!("{name}, sort every {sort_every}: {contacts} contacts after 1000 steps");
            assert!(
                contacts > 100,
                "{name}: the aggregate fell apart ({contacts} contacts)"
            );
            s
        };
        let reference = by_id(&run(&particles, 0));
        let mixed = shuffled(&particles, 1);
        let mut failures = Vec::new();
        for (what, p, sort_every) in [
            ("input order, sorted every step", &particles, 1),
            ("input order, sorted every 25 steps", &particles, 25),
            ("shuffled, never sorted", &mixed, 0),
            ("shuffled, sorted every 25 steps", &mixed, 25),
        ] {
            let got = by_id(&run(p, sort_every));
            assert_eq!(got.len(), reference.len());
            let mut bad = 0;
            let mut worst: f64 = 0.0;
            for (a, b) in got.iter().zip(&reference) {
                assert_eq!(a.0, b.0);
                if a.1 != b.1 {
                    bad += 1;
                    for c in 0..3 {
                        let d = f64::from_bits(a.1[c]) - f64::from_bits(b.1[c]);
                        worst = worst.max(d.abs());
                    }
                }
            }
            if bad > 0 {
                failures.push(format!(
                    "{name}, {what}: {bad} of {} particles differ from the input order's \
                     (largest position difference {worst:e} m)",
                    got.len()
                ));
            }
        }
        assert!(failures.is_empty(), "{}", failures.join("\n"));
    }
}
