//! Time `is_inside`, `distance` and `triangles_within` on 10⁵ random points in the hopper's
//! bounding box (seeded, so every run queries the same points).
//!
//! ```sh
//! cargo run --release -p polydem-geometry --example bench_queries            # our hopper
//! cargo run --release -p polydem-geometry --example bench_queries -- my.stl  # any STL
//! ```

use std::hint::black_box;
use std::process::ExitCode;
use std::time::Instant;

use polydem_geometry::{HopperParams, Point3, WallMesh, hopper};
use rand::RngExt as _;

fn main() -> ExitCode {
    let wall = match std::env::args_os().nth(1) {
        Some(path) => match WallMesh::from_stl(std::path::Path::new(&path)) {
            Ok(w) => w,
            Err(e) => {
                eprintln!("bench_queries: error: {e}");
                return ExitCode::FAILURE;
            }
        },
        None => match WallMesh::new(&hopper(&HopperParams::mfix_tutorial())) {
            Ok(w) => w,
            Err(e) => {
                eprintln!("bench_queries: error: {e}");
                return ExitCode::FAILURE;
            }
        },
    };
    let (lo, hi) = wall.bounds();
    let mut rng = polydem_core::rng::stream(1, "bench_queries");
    let n = 100_000;
    let points: Vec<Point3> = (0..n)
        .map(|_| {
            let mut c = [0.0; 3];
            for k in 0..3 {
                c[k] = lo[k] + (hi[k] - lo[k]) * rng.random::<f64>();
            }
            Point3::from(c)
        })
        .collect();
    println!(
        "mesh: {} triangles, {n} random points in its bounding box",
        wall.num_triangles()
    );

    let t = Instant::now();
    let inside = points
        .iter()
        .filter(|p| wall.is_inside(black_box(p)))
        .count();
    let s = t.elapsed().as_secs_f64();
    println!(
        "is_inside:        {:>10.0} queries/s ({inside} inside)",
        n as f64 / s
    );

    let t = Instant::now();
    let sum: f64 = points.iter().map(|p| wall.distance(black_box(p))).sum();
    let s = t.elapsed().as_secs_f64();
    println!(
        "distance:         {:>10.0} queries/s (mean {:.6} m)",
        n as f64 / s,
        sum / n as f64
    );

    let t = Instant::now();
    let near = points
        .iter()
        .filter(|p| wall.is_within(black_box(p), 0.0042))
        .count();
    let s = t.elapsed().as_secs_f64();
    println!(
        "is_within 4.2 mm: {:>10.0} queries/s ({near} near a wall)",
        n as f64 / s
    );

    let mut out = Vec::new();
    let t = Instant::now();
    let mut hits = 0usize;
    for p in &points {
        wall.triangles_within(black_box(p), 0.004, &mut out);
        hits += out.len();
    }
    let s = t.elapsed().as_secs_f64();
    println!(
        "triangles_within: {:>10.0} queries/s (r = 4 mm, {hits} hits)",
        n as f64 / s
    );
    ExitCode::SUCCESS
}
