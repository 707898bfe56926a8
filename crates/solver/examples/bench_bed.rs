//! Throughput on a dense settled bed of polydisperse spheres (diameters uniform in 1–3 mm,
//! ratio 3), and microbenchmarks of the contact kernel and the neighbour rebuild.
//!
//! ```text
//! cargo run --release -p polydem-solver --example bench_bed -- bed N MODEL THREADS STEPS [DT SKIN]
//! cargo run --release -p polydem-solver --example bench_bed -- kernels THREADS
//! cargo run --release -p polydem-solver --example bench_bed -- table K RATIO THREADS STEPS
//! ```
//! MODEL is `lsd` (kn = 1000 N/m, e = 0.5, μ = 0.5, kt = 2/7 kn) or `hertz` (E = 10 MPa,
//! ν = 0.3, e = 0.5, μ = 0.5, Mindlin) or `lsd-mfix`: the contact law of the LIGGGHTS
//! peer (`scripts/bench_bed_vs_liggghts.sh`): `lsd` with MFiX's nominal-mass damping from a
//! 2 mm reference diameter, velocity Verlet, and DT (s) and SKIN (m) as given. The bed is poured once into a box of planes under
//! 10 g with e = 0.2 (12 000 steps at t_c/15, then 6000 at 1 g) and cached as `/tmp/polydem_bed_N.csv`;
//! the timed run is at 1 g with dt = t_c/50 after 200 warm-up steps. The particles are sorted
//! spatially every 1000 steps (`POLYDEM_SORT_EVERY=0` turns it off, for comparison).

use std::time::Instant;

use polydem_core::{ParticleTable, Vec3};
use polydem_solver::contact::registry::NormalKind;
use polydem_solver::{
    ContactConfig, IntegratorKind, PhaseMaterial, PlaneWall, Solver, SolverConfig, TimeStepRule,
};
use rand::RngExt as _;

const D_MIN: f64 = 1e-3;
const D_MAX: f64 = 3e-3;

fn base_side(n: usize) -> usize {
    // About 20 lattice layers.
    ((n as f64 / 20.0).sqrt().ceil() as usize).max(2)
}

fn boxed(cfg: &mut SolverConfig, side: usize) {
    boxed_by(cfg, side, D_MAX);
}

/// Four side planes at 0 and side · 1.05 d_hi, and the floor z = 0.
fn boxed_by(cfg: &mut SolverConfig, side: usize, d_hi: f64) {
    let l = side as f64 * 1.05 * d_hi;
    for k in 0..2 {
        let mut n = Vec3::zeros();
        n[k] = 1.0;
        cfg.planes.push(PlaneWall {
            point: Vec3::zeros(),
            normal: n,
        });
        let mut q = Vec3::zeros();
        q[k] = l;
        cfg.planes.push(PlaneWall {
            point: q,
            normal: -n,
        });
    }
    cfg.planes.push(PlaneWall {
        point: Vec3::zeros(),
        normal: Vec3::new(0.0, 0.0, 1.0),
    });
}

fn lsd(e: f64) -> SolverConfig {
    lsd_kn(1000.0, e)
}

fn lsd_kn(kn: f64, e: f64) -> SolverConfig {
    SolverConfig::new(
        vec![PhaseMaterial::new(2500.0)],
        ContactConfig::lsd(kn, e, 0.5),
    )
}

fn hertz() -> SolverConfig {
    let mut p = PhaseMaterial::new(2500.0);
    p.young_modulus = Some(1e7);
    p.poisson_ratio = Some(0.3);
    let mut c = SolverConfig::new(vec![p], ContactConfig::hertz_mindlin(0.5, 0.5));
    c.contact.wall_young_modulus = Some(1e7);
    c.contact.wall_poisson_ratio = Some(0.3);
    c
}

fn settled_bed(n: usize) -> Result<ParticleTable, Box<dyn std::error::Error>> {
    poured_bed(
        n,
        (D_MIN, D_MAX),
        1000.0,
        (12_000, 6_000),
        &format!("/tmp/polydem_bed_{n}.csv"),
    )
}

/// N spheres with diameters uniform in `d_lo..d_hi` on a square lattice of 1.05 d_hi (about
/// 20 layers), poured under 10 g with e = 0.2 and stiffness `kn` for `steps.0` steps at
/// t_c/15, then relaxed for `steps.1` at 1 g; cached at `path`.
fn poured_bed(
    n: usize,
    (d_lo, d_hi): (f64, f64),
    kn: f64,
    steps: (u64, u64),
    path: &str,
) -> Result<ParticleTable, Box<dyn std::error::Error>> {
    if let Ok(f) = std::fs::File::open(path) {
        return Ok(ParticleTable::read_csv(f, path)?);
    }
    let side = base_side(n);
    let mut rng = polydem_core::rng::stream(5, "bench-bed");
    let mut t = ParticleTable::default();
    let h = 1.05 * d_hi;
    for k in 0..n {
        let (i, j, l) = (k % side, (k / side) % side, k / (side * side));
        let d = if d_lo < d_hi {
            rng.random_range(d_lo..d_hi)
        } else {
            d_lo
        };
        let c = [
            (i as f64 + 0.5) * h,
            (j as f64 + 0.5) * h,
            (l as f64 + 0.5) * h,
        ];
        t.push_moving(
            k as u64,
            1,
            d,
            c,
            [
                rng.random_range(-0.01..0.01),
                rng.random_range(-0.01..0.01),
                0.0,
            ],
        );
    }
    let mut cfg = lsd_kn(kn, 0.2);
    boxed_by(&mut cfg, side, d_hi);
    cfg.gravity = Vec3::new(0.0, 0.0, -98.0665);
    cfg.time_step = TimeStepRule::Auto { factor: 15.0 };
    cfg.threads = 2;
    let mut s = Solver::new(&cfg, &t)?;
    s.run_steps(steps.0)?;
    // Relax at 1 g so the bed the benchmark starts from is at rest under its own weight.
    cfg.gravity = Vec3::new(0.0, 0.0, -9.80665);
    let mut s = Solver::new(&cfg, &s.particles())?;
    s.run_steps(steps.1)?;
    let mut out = s.particles();
    out.vx
        .iter_mut()
        .chain(out.vy.iter_mut())
        .chain(out.vz.iter_mut())
        .for_each(|v| *v = 0.0);
    out.spin = None;
    out.write_csv(std::fs::File::create(path)?)?;
    Ok(out)
}

/// `lsd` as `in.hopper` runs it in LIGGGHTS (`hooke/stiffness`, `absolute_damping on`): one
/// damping coefficient per phase pair from the 2 mm reference mass, velocity Verlet.
fn lsd_mfix(dt: f64, skin: f64) -> SolverConfig {
    let mut c = lsd(0.5);
    c.phases[0].reference_diameter = Some(2e-3);
    c.contact.spec.normal = NormalKind::HookeMfix;
    c.integrator = IntegratorKind::VelocityVerlet;
    c.time_step = TimeStepRule::Fixed { dt, force: false };
    c.skin = Some(skin);
    c
}

/// Warm-up steps of `table` before the timed ones: 200, or `POLYDEM_WARMUP` (fewer under
/// callgrind, where only the difference of two runs' counts is used).
fn warm_up() -> Result<u64, std::num::ParseIntError> {
    std::env::var("POLYDEM_WARMUP").map_or(Ok(200), |v| v.parse())
}

fn sort_every() -> Result<u64, std::num::ParseIntError> {
    std::env::var("POLYDEM_SORT_EVERY").map_or(Ok(1000), |v| v.parse())
}

fn bed(
    n: usize,
    model: &str,
    threads: usize,
    steps: usize,
    dt_skin: Option<(f64, f64)>,
) -> Result<(), Box<dyn std::error::Error>> {
    let p = settled_bed(n)?;
    let mut cfg = match (model, dt_skin) {
        ("hertz", _) => hertz(),
        ("lsd-mfix", Some((dt, skin))) => lsd_mfix(dt, skin),
        ("lsd-mfix", None) => return Err("lsd-mfix needs DT and SKIN".into()),
        _ => lsd(0.5),
    };
    boxed(&mut cfg, base_side(n));
    cfg.gravity = Vec3::new(0.0, 0.0, -9.80665);
    cfg.threads = threads;
    cfg.sort_every = sort_every()?;
    let mut s = Solver::new(&cfg, &p)?;
    s.run_steps(200)?;
    let t0 = Instant::now();
    s.run_steps(steps as u64)?;
    let wall = t0.elapsed().as_secs_f64();
    let st = s.stats();
    println!(
        "BED n {n} model {model} threads {threads} steps {steps} wall_s {wall:.3} psteps_per_s {:.4e} contacts_per_particle {:.2} listed_pairs {} dt {:.3e} rebuilds {} ke {:.6e} kernel {}",
        n as f64 * steps as f64 / wall,
        st.contacts as f64 / n as f64,
        s.listed_pairs(),
        s.dt(),
        s.rebuilds(),
        st.kinetic_energy,
        s.model_summary().kernel.replace(' ', "_")
    );
    Ok(())
}

/// The cost table's bed: `bench_bed`'s 10^4 bed poured with diameters uniform in
/// d_max/ratio..d_max (d_max = 3 mm; ratio 3 is `bed`'s), then tiled k × k in x and y
/// (k² · 10^4 spheres in a box k times as wide) and run as `bed` (lsd, 1 g, t_c/50 of the
/// smallest, 200 warm-up steps or `POLYDEM_WARMUP`) for STEPS timed steps. Tiles meet where their side walls
/// were, so the seams carry at most the walls' overlaps. Up to ratio 3 the pour is `bed`'s
/// (kn = 1000 N/m) for the same simulated time (steps scaled by t_c ∝ d_min^1.5); above, a
/// 3 mm sphere pressing a small one into the floor needs kn ∝ ratio³ to keep the overlap under
/// a fifth of the small diameter, and the pour is capped at 60 000 + 6 000 steps (briefly
/// settled: the contacts per particle in the output say how dense it got).
fn table(
    k: usize,
    ratio: f64,
    threads: usize,
    steps: usize,
) -> Result<(), Box<dyn std::error::Error>> {
    let n0 = 10_000;
    let d_lo = D_MAX / ratio;
    let kn = 1000.0 * (ratio / 3.0).powi(3).max(1.0);
    let scale = (d_lo / D_MIN).powf(1.5) * (1000.0 / kn).sqrt();
    let pour = (
        ((12_000.0 / scale).round() as u64).min(60_000),
        ((6_000.0 / scale).round() as u64).min(6_000),
    );
    let base = if ratio == 3.0 {
        settled_bed(n0)?
    } else {
        poured_bed(
            n0,
            (d_lo, D_MAX),
            kn,
            pour,
            &format!("/tmp/polydem_bed_{n0}_ratio_{ratio}.csv"),
        )?
    };
    let l = base_side(n0) as f64 * 1.05 * D_MAX;
    let mut p = ParticleTable::default();
    for a in 0..k {
        for b in 0..k {
            let tile = (a * k + b) as u64 * n0 as u64;
            for q in 0..base.id.len() {
                p.push_moving(
                    tile + base.id[q],
                    1,
                    base.d[q],
                    [
                        base.x[q] + a as f64 * l,
                        base.y[q] + b as f64 * l,
                        base.z[q],
                    ],
                    [0.0; 3],
                );
            }
        }
    }
    let n = p.id.len();
    let mut cfg = lsd_kn(kn, 0.5);
    boxed(&mut cfg, base_side(n0) * k);
    cfg.gravity = Vec3::new(0.0, 0.0, -9.80665);
    cfg.threads = threads;
    cfg.sort_every = sort_every()?;
    let mut s = Solver::new(&cfg, &p)?;
    s.run_steps(warm_up()?)?;
    let t0 = Instant::now();
    s.run_steps(steps as u64)?;
    let wall = t0.elapsed().as_secs_f64();
    let st = s.stats();
    println!(
        "TABLE n {n} ratio {ratio} kn {kn:.0} threads {threads} steps {steps} wall_s {wall:.3} ns_per_pstep {:.1} psteps_per_s {:.4e} contacts_per_particle {:.2} listed_per_particle {:.2} dt {:.3e} rebuilds {} kernel {}",
        wall * 1e9 / (n as f64 * steps as f64),
        n as f64 * steps as f64 / wall,
        st.contacts as f64 / n as f64,
        s.listed_pairs() as f64 / n as f64,
        s.dt(),
        s.rebuilds(),
        s.model_summary().kernel.replace(' ', "_")
    );
    Ok(())
}

fn kernels(threads: usize) -> Result<(), Box<dyn std::error::Error>> {
    for n in [1_000usize, 10_000, 100_000] {
        let p = settled_bed(n)?;
        let mut cfg = lsd(0.5);
        boxed(&mut cfg, base_side(n));
        cfg.gravity = Vec3::new(0.0, 0.0, -9.80665);
        cfg.threads = threads;
        cfg.sort_every = sort_every()?;
        let mut s = Solver::new(&cfg, &p)?;
        let reps = (2_000_000 / n).max(3);
        // Inside the pool: the loop itself does not pay a thread hand-over per call.
        let (reb, force) = s.in_pool(|s| {
            let t0 = Instant::now();
            for _ in 0..reps {
                s.rebuild_neighbors();
            }
            let reb = t0.elapsed().as_secs_f64() / reps as f64;
            let t0 = Instant::now();
            for _ in 0..reps {
                s.refresh_forces();
            }
            (reb, t0.elapsed().as_secs_f64() / reps as f64)
        });
        let contacts = s.stats().contacts;
        println!(
            "KERNELS n {n} threads {threads} rebuild_s {reb:.4e} ({:.1} ns/particle) forces_s {force:.4e} ({:.1} ns/listed pair, {:.1} ns/contact, {} listed, {} contacts)",
            reb * 1e9 / n as f64,
            force * 1e9 / s.listed_pairs() as f64,
            force * 1e9 / contacts as f64,
            s.listed_pairs(),
            contacts
        );
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().collect();
    match a.get(1).map(String::as_str) {
        Some("bed") => bed(
            a.get(2).map_or(Ok(10_000), |s| s.parse())?,
            a.get(3).map_or("lsd", String::as_str),
            a.get(4).map_or(Ok(1), |s| s.parse())?,
            a.get(5).map_or(Ok(1000), |s| s.parse())?,
            match (a.get(6), a.get(7)) {
                (Some(dt), Some(skin)) => Some((dt.parse()?, skin.parse()?)),
                _ => None,
            },
        ),
        Some("kernels") => kernels(a.get(2).map_or(Ok(1), |s| s.parse())?),
        Some("table") => table(
            a.get(2).map_or(Ok(1), |s| s.parse())?,
            a.get(3).map_or(Ok(3.0), |s| s.parse())?,
            a.get(4).map_or(Ok(1), |s| s.parse())?,
            a.get(5).map_or(Ok(200), |s| s.parse())?,
        ),
        _ => {
            eprintln!(
                "usage: bench_bed bed N MODEL THREADS STEPS [DT SKIN] | kernels THREADS | table K RATIO THREADS STEPS"
            );
            Ok(())
        }
    }
}
