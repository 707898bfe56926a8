//! `[[init]] granular_temperature` (MFiX `ic_theta_m`): the seeded velocities have zero mean
//! fluctuation per region and exactly the given temperature, from a named seeded stream.

use std::path::Path;

use polydem_scene::Scene;

fn scene(theta: &str, seed: u64) -> Scene {
    Scene::parse(&scene_text(theta, seed), Path::new(".")).unwrap()
}

fn scene_text(theta: &str, seed: u64) -> String {
    format!(
        r#"
gravity = [0.0, 0.0, -9.81]
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.02, 0.02, 0.04]
[[phase]]
id = 1
density = 2500.0
psd = "uniform:min=0.001,max=0.0012"
[contact]
normal = "hooke"
[contact.particles]
kn = 1000.0
restitution = 0.5
[[init]]
phase = 1
count = 300
box = [0.0, 0.0, 0.0, 0.02, 0.02, 0.02]
velocity = [0.1, 0.0, -0.2]
{theta}
[[init]]
phase = 1
count = 200
box = [0.0, 0.0, 0.02, 0.02, 0.02, 0.04]
[output]
frame_interval = 0.01
[run]
end_time = 0.01
seed = {seed}
"#
    )
}

/// Mean velocity and granular temperature (1/3N)·Σ|v − mean|² of rows `r`.
fn moments(t: &polydem_core::ParticleTable, r: std::ops::Range<usize>) -> ([f64; 3], f64) {
    let n = r.len() as f64;
    let mut mean = [0.0; 3];
    for k in r.clone() {
        mean[0] += t.vx[k] / n;
        mean[1] += t.vy[k] / n;
        mean[2] += t.vz[k] / n;
    }
    let theta = r
        .map(|k| {
            (t.vx[k] - mean[0]).powi(2) + (t.vy[k] - mean[1]).powi(2) + (t.vz[k] - mean[2]).powi(2)
        })
        .sum::<f64>()
        / (3.0 * n);
    (mean, theta)
}

#[test]
fn seeded_velocities_have_the_temperature_and_zero_mean_fluctuation() {
    let s = scene("granular_temperature = 4.0e-4", 7);
    let (t, _) = s.seed_initial(None).unwrap();
    assert_eq!(t.len(), 500);
    let (mean, theta) = moments(&t, 0..300);
    // Exact by construction up to round-off: 300 terms of size ~Θ.
    for (m, v) in mean.iter().zip([0.1, 0.0, -0.2]) {
        assert!((m - v).abs() < 1e-15, "{mean:?}");
    }
    assert!((theta - 4e-4).abs() < 1e-15, "{theta}");
    // Each component carries a third of it: the sample variance of one component of 300
    // Gaussians has a relative standard error √(2/299) = 8 %; allow 4 of them.
    let var_x = (0..300).map(|k| (t.vx[k] - 0.1).powi(2)).sum::<f64>() / 300.0;
    assert!((var_x / 4e-4 - 1.0).abs() < 0.33, "{var_x}");
    // The second region has no temperature: at rest.
    assert!((300..500).all(|k| t.vx[k] == 0.0 && t.vy[k] == 0.0 && t.vz[k] == 0.0));
    // Same seed, same velocities; another seed, others.
    let (t2, _) = scene("granular_temperature = 4.0e-4", 7)
        .seed_initial(None)
        .unwrap();
    assert_eq!(t.vx, t2.vx);
    let (t3, _) = scene("granular_temperature = 4.0e-4", 8)
        .seed_initial(None)
        .unwrap();
    assert_ne!(t.vx, t3.vx);
    // Zero temperature is the plain velocity; a negative one is refused by key.
    let (t0, _) = scene("granular_temperature = 0.0", 7)
        .seed_initial(None)
        .unwrap();
    assert!((0..300).all(|k| t0.vx[k] == 0.1 && t0.vz[k] == -0.2));
    let e = Scene::parse(
        &scene_text("granular_temperature = -1.0", 7),
        Path::new("."),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("init[1].granular_temperature"), "{e}");
}
