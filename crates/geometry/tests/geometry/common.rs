//! Shared helpers: seeded random numbers, temporary files, the analytic polygonal hopper.

use polydem_geometry::{HopperSpec, Point3};
use rand::RngExt as _;

pub fn rng(name: &str) -> polydem_core::rng::StreamRng {
    polydem_core::rng::stream(20_261_214, name)
}

pub fn uniform(r: &mut polydem_core::rng::StreamRng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * r.random::<f64>()
}

/// A fresh temporary directory for one test (removed and recreated).
pub fn temp_dir(test: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!(
        "polydem-geometry-tests-{}-{test}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

pub fn shared_mfix(file: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/mfix"))
        .join(file)
}

/// Circumradius of the hopper's polygon at height `y` (outside [bottom, top] → None).
pub fn hopper_radius(s: &HopperSpec, y: f64) -> Option<f64> {
    if y < s.y_outlet_bottom || y > s.y_top {
        None
    } else if y <= s.y_cone_bottom {
        Some(s.orifice_radius)
    } else if y >= s.y_cone_top {
        Some(s.cylinder_radius)
    } else {
        let f = (y - s.y_cone_bottom) / (s.y_cone_top - s.y_cone_bottom);
        Some(s.orifice_radius + f * (s.cylinder_radius - s.orifice_radius))
    }
}

/// Signed distance-like margin of `p` inside the regular n-gon cross-section at its height:
/// `apothem(y) − max_j (p − axis)·m_j`, with `m_j` the unit edge normals. Positive inside.
/// The lateral faces are planar (frustum/prism faces), so this is the exact cross-section.
pub fn polygon_margin(s: &HopperSpec, p: &Point3) -> Option<f64> {
    let r = hopper_radius(s, p.y)?;
    let n = f64::from(s.segments);
    let half = std::f64::consts::PI / n;
    let apothem = r * half.cos();
    let (dx, dz) = (p.x - s.axis_x, p.z - s.axis_z);
    let mut worst = f64::NEG_INFINITY;
    for j in 0..s.segments {
        let a = s.angle_offset + std::f64::consts::TAU * f64::from(j) / n + half;
        worst = worst.max(dx * a.cos() + dz * a.sin());
    }
    Some(apothem - worst)
}
