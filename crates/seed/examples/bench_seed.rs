//! Seeding rate: 10⁶ particles in a box and 10⁵ inside the MFiX hopper STL (particles/s).
//!
//! Run: `cargo run --release -p polydem-seed --example bench_seed [-- REPEATS]`.
//! The hopper case reads `../shared/mfix/hopper.stl` (relative to the repository root) and
//! falls back to the procedural hopper when it is absent.

use std::path::PathBuf;
use std::time::Instant;

use polydem_core::rng::stream;
use polydem_geometry::{HopperParams, WallMesh, hopper, read_stl};
use polydem_psd::Psd;
use polydem_seed::{Diameters, LatticeParams, PhaseSpec, Quantity, Region, Seeder};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let repeats: usize = std::env::args().nth(1).map_or(Ok(3), |s| s.parse())?;

    // 10⁶ in a box: normal 1 ± 0.1 mm on [0.5, 1.5] mm, HCP, 5 % clearance, randomness 0.5.
    let psd = Psd::normal(1e-3, 1e-4, Some(5e-4), Some(1.5e-3))?;
    let sampler = psd.sampler();
    let lat = LatticeParams::new(
        polydem_seed::LatticeKind::Hex,
        0.05,
        [1.0; 3],
        0.5,
        [1.0; 3],
    )?;
    let region = Region::new_box([0.0; 3], [0.2, 0.2, 0.2])?;
    let spec = PhaseSpec::new(1, lat, Quantity::Count(1_000_000));
    let mut best = f64::INFINITY;
    for _ in 0..repeats {
        let t0 = Instant::now();
        let mut s = Seeder::new();
        let mut prng = stream(1, "seed/psd/1");
        let r = s.seed(
            &spec,
            &region,
            Diameters::Sampled {
                dist: &sampler,
                rng: &mut prng,
            },
            &mut stream(1, "seed/jitter/1"),
        )?;
        let dt = t0.elapsed().as_secs_f64();
        assert_eq!(r.count, 1_000_000);
        best = best.min(dt);
    }
    println!(
        "box:    1e6 particles, best of {repeats}: {best:.3} s = {:.3e} particles/s",
        1e6 / best
    );

    // The same 10⁶ from a stream of given diameters (the `psd-sample | seed-lattice` path,
    // without CSV parsing), pitch from the largest diameter taken.
    let mut prng = stream(1, "psd-sample");
    let ds: Vec<f64> = (0..1_000_000).map(|_| sampler.sample(&mut prng)).collect();
    let mut best = f64::INFINITY;
    for _ in 0..repeats {
        let t0 = Instant::now();
        let mut s = Seeder::new();
        let mut it = ds.iter().map(|&d| Ok(d));
        let r = s.seed(
            &spec,
            &region,
            Diameters::Stream {
                iter: &mut it,
                d_max: None,
            },
            &mut stream(1, "seed/jitter/1"),
        )?;
        let dt = t0.elapsed().as_secs_f64();
        assert_eq!(r.count, 1_000_000);
        best = best.min(dt);
    }
    println!(
        "stream: 1e6 particles, best of {repeats}: {best:.3} s = {:.3e} particles/s",
        1e6 / best
    );

    // 10⁵ inside the hopper STL (same PSD, MFiX's default wall clearance 1.05 d_max/2).
    let stl = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/mfix/hopper.stl");
    let mesh = if stl.exists() {
        read_stl(&stl)?
    } else {
        hopper(&HopperParams::mfix_tutorial())
    };
    let t0 = Instant::now();
    let wall = WallMesh::new(&mesh)?;
    let region = Region::in_wall([0.0, -0.013, 0.0], [0.125, 0.16, 0.125], &wall)?;
    let setup = t0.elapsed().as_secs_f64();
    let spec = PhaseSpec::new(1, LatticeParams::default(), Quantity::Count(100_000));
    let mut best = f64::INFINITY;
    let mut visited = 0;
    for _ in 0..repeats {
        let t0 = Instant::now();
        let mut s = Seeder::new();
        let mut prng = stream(1, "seed/psd/1");
        let r = s.seed(
            &spec,
            &region,
            Diameters::Sampled {
                dist: &sampler,
                rng: &mut prng,
            },
            &mut stream(1, "seed/jitter/1"),
        )?;
        let dt = t0.elapsed().as_secs_f64();
        assert_eq!(r.count, 100_000);
        visited = r.sites_visited;
        best = best.min(dt);
    }
    println!(
        "hopper: 1e5 particles ({visited} sites tested), best of {repeats}: {best:.3} s = {:.3e} particles/s (mesh setup {setup:.3} s)",
        1e5 / best
    );
    Ok(())
}
