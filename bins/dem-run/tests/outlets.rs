//! Outlets and monitors through `dem-run`: the silo's discharge rate against Beverloo's
//! correlation from the monitors' CSV (3 seeds), byte-identical outputs at 1 and 2 threads
//! with particles leaving, and the monitor CSVs continued across a restart.

use std::path::{Path, PathBuf};

mod common;
use common::{dem_run, ok, repo, rrd_rows, scratch};

/// A monitor CSV: its column names and rows (the comment line skipped).
fn monitor_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let head: Vec<String> = lines
        .next()
        .expect("a header")
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    (head, rows)
}

fn column(csv: &(Vec<String>, Vec<Vec<f64>>), name: &str) -> Vec<(f64, f64)> {
    let k = csv.0.iter().position(|c| c == name).unwrap();
    csv.1.iter().map(|r| (r[0], r[k])).collect()
}

fn mean_in(v: &[(f64, f64)], a: f64, b: f64) -> f64 {
    let w: Vec<f64> = v
        .iter()
        .filter(|(t, _)| *t >= a && *t <= b)
        .map(|x| x.1)
        .collect();
    w.iter().sum::<f64>() / w.len() as f64
}

/// Beverloo's discharge rate W = C ρ_b √g (D − k d)^{5/2} (validation.md §2d).
fn beverloo(c: f64, k: f64, rho_b: f64, d_orifice: f64, d: f64) -> f64 {
    c * rho_b * 9.81_f64.sqrt() * (d_orifice - k * d).powf(2.5)
}

/// The silo of `data/scenes/silo_discharge.toml` (0.45 s, 4 500 spheres d = 3 mm ± 5 %,
/// ρ_p = 2500, μ = 0.5, e = 0.5) drains through a 32-gon orifice of circumradius 10 mm,
/// equal-area diameter D = 19.94 mm = 6.6 d, in a silo 2.5 D wide. The rate is the monitor
/// `orifice_flow` (MFiX type 108, particle mass through the outlet plane, kg/s) averaged over
/// 0.15–0.45 s, after the start-up (the bed falls from its lattice and the first particles
/// need ≈ 0.1 s to reach the plane 30 mm below the floor); the bulk density ρ_b is the
/// monitor `bed` (type 101, mass in a 20 mm cube inside the bed) over its volume.
///
/// Beverloo with C = 0.58 and k = 1.4 (validation.md §2d: C 0.55–0.65, k 1–3, 1.5 typical
/// for spheres; the MDDEM benchmark uses the same C and k), d the mean diameter. Measured on
/// 2026-12-21 (3 seeds; docs/validation.md, "The silo against Beverloo"): W = 0.07253,
/// 0.06457, 0.07034 kg/s against 0.08209, 0.08329, 0.08223 kg/s predicted (ρ_b =
/// 1455–1476 kg/m³), ratios 0.884, 0.775, 0.855: C = 0.45–0.51 fitted at k = 1.4. Tolerance: each seed within ±25 % of the prediction — the correlation
/// itself spans that: over k = 1…2 at D/d = 6.6, (D − k d)^{5/2} changes by +19 %/−23 %
/// about k = 1.4, and C by ±8 %; MDDEM's band is ±30 %. The seeds must agree within 10 %
/// (relative standard deviation; measured 5.9 %), each run's two halves of the window within
/// 15 % (a steady discharge), and the flow integrated over the run must equal the mass the
/// outlet removed within 10 % (2 ms samples against a 3.7 ms crossing of the slab).
#[test]
fn silo_discharge_follows_beverloo_over_three_seeds() {
    let root = scratch("beverloo");
    let scene = repo().join("data/scenes/silo_discharge.toml");
    let seeds = [1u64, 2, 3];
    let children: Vec<(u64, PathBuf, std::process::Child)> = seeds
        .iter()
        .map(|&s| {
            let dir = root.join(format!("seed{s}"));
            let child = dem_run()
                .arg(&scene)
                .args(["--seed", &s.to_string(), "--threads", "1", "--monitors"])
                .arg(&dir)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap();
            (s, dir, child)
        })
        .collect();
    let r_o = 0.01;
    let n = 32.0_f64;
    let d_orifice = 2.0
        * r_o
        * (n / (2.0 * std::f64::consts::PI) * (2.0 * std::f64::consts::PI / n).sin()).sqrt();
    assert!((d_orifice - 0.019936).abs() < 1e-6);
    let d = 0.003;
    let mut rates = Vec::new();
    for (s, dir, child) in children {
        let o = child.wait_with_output().unwrap();
        let err = ok(&o);
        let flow = monitor_csv(&dir.join("orifice_flow.csv"));
        let bed = monitor_csv(&dir.join("bed.csv"));
        assert_eq!(flow.0, ["time", "step", "pmass", "pcount"]);
        let w_t: Vec<(f64, f64)> = column(&flow, "pmass")
            .iter()
            .map(|(t, w)| (*t, -w))
            .collect();
        let w = mean_in(&w_t, 0.15, 0.45);
        let (h1, h2) = (mean_in(&w_t, 0.15, 0.3), mean_in(&w_t, 0.3, 0.45));
        let rho_b = mean_in(&column(&bed, "pmass"), 0.15, 0.45) / 8e-6;
        let pred = beverloo(0.58, 1.4, rho_b, d_orifice, d);
        eprintln!(
            "seed {s}: W = {w:.5} kg/s (halves {h1:.5}, {h2:.5}), rho_b = {rho_b:.1} kg/m3, Beverloo {pred:.5} kg/s, ratio {:.3}",
            w / pred
        );
        assert!((rho_b - 1470.0).abs() < 150.0, "bulk density {rho_b}");
        assert!((w / pred - 1.0).abs() <= 0.25, "seed {s}: {w} vs {pred}");
        assert!((h1 - h2).abs() <= 0.15 * w, "seed {s}: halves {h1}, {h2}");
        // ∫W dt over the run against the outlet's own count of mass removed.
        let integral: f64 = w_t
            .windows(2)
            .map(|p| 0.5 * (p[0].1 + p[1].1) * (p[1].0 - p[0].0))
            .sum();
        let line = err
            .lines()
            .find(|l| l.contains("outlet 'below':") && l.contains("particles left"))
            .unwrap_or_else(|| panic!("no outlet line in\n{err}"));
        let removed: f64 = line
            .split('(')
            .nth(1)
            .and_then(|x| x.split(" kg").next())
            .unwrap()
            .parse()
            .unwrap();
        eprintln!("seed {s}: ∫W dt = {integral:.5} kg, the outlet removed {removed:.5} kg");
        assert!(
            (integral - removed).abs() <= 0.1 * removed,
            "seed {s}: ∫W dt = {integral} kg, removed {removed} kg"
        );
        rates.push(w);
    }
    let mean = rates.iter().sum::<f64>() / rates.len() as f64;
    let sd =
        (rates.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (rates.len() - 1) as f64).sqrt();
    eprintln!("mean W = {mean:.5} kg/s, relative sd {:.3}", sd / mean);
    assert!(sd / mean < 0.10, "seeds disagree: {rates:?}");
}

const DRAIN: &str = "crates/mfix/tests/fixtures/drain_box.mfx";

fn outputs(dir: &Path) -> Vec<String> {
    let p = |s: &str| dir.join(s).display().to_string();
    vec![
        "-o".into(),
        p("final.csv"),
        "--hist".into(),
        p("hist.csv"),
        "--snapshots".into(),
        p("snaps"),
        "--monitors".into(),
        p("mon"),
        "--vtk".into(),
        p("vtk"),
    ]
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for rel in [
        "final.csv",
        "hist.csv",
        "snaps/frames.csv",
        "snaps/frame_00003.csv",
        "mon/InBox.csv",
        "mon/floor_flow.csv",
        "mon/monitor_003.csv",
        "vtk/particles.pvd",
        "vtk/particles_00003.vtp",
    ] {
        let p = dir.join(rel);
        out.push((
            rel.to_owned(),
            std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display())),
        ));
    }
    out
}

#[test]
fn a_draining_deck_gives_the_same_bytes_on_one_and_two_threads() {
    let root = scratch("drain-threads");
    let mut got = Vec::new();
    for threads in ["1", "2"] {
        let dir = root.join(threads);
        std::fs::create_dir_all(&dir).unwrap();
        let err = ok(&dem_run()
            .arg(DRAIN)
            .args(["--end-time", "0.032", "--threads", threads])
            .args(outputs(&dir))
            .output()
            .unwrap());
        assert!(err.contains("outlet 'BC 1 PO':"), "{err}");
        got.push(files(&dir));
    }
    assert_eq!(got[0], got[1]);
    // Particles did leave by then, and the final CSV holds the rest.
    let left = got[0][0].1.iter().filter(|&&b| b == b'\n').count() - 1;
    assert!(left > 0 && left < 70, "{left} particles left in the box");
}

#[test]
fn monitor_csvs_continue_across_a_restart() {
    let root = scratch("drain-restart");
    let (full, cut) = (root.join("full"), root.join("cut"));
    std::fs::create_dir_all(&full).unwrap();
    std::fs::create_dir_all(&cut).unwrap();
    ok(&dem_run()
        .arg(DRAIN)
        .args(["--end-time", "0.06", "-q"])
        .args(outputs(&full))
        .output()
        .unwrap());
    // Stop at 0.045 s with a checkpoint at 0.04 s (the rows after it are written again).
    let ck = cut.join("run.ck");
    ok(&dem_run()
        .arg(DRAIN)
        .args(["--end-time", "0.045", "-q", "--checkpoint-interval", "0.04"])
        .arg("--checkpoint")
        .arg(&ck)
        .args(outputs(&cut))
        .output()
        .unwrap());
    ok(&dem_run()
        .arg(DRAIN)
        .args(["--end-time", "0.06", "-q"])
        .arg("--restart")
        .arg(&ck)
        .args(outputs(&cut))
        .output()
        .unwrap());
    assert_eq!(files(&full), files(&cut));
}

#[test]
fn monitors_are_scalars_in_the_recording_with_the_csv_values() {
    let dir = scratch("drain-rrd");
    let rrd = dir.join("run.rrd");
    ok(&dem_run()
        .arg(DRAIN)
        .args(["--end-time", "0.005", "-q", "--monitors"])
        .arg(dir.join("mon"))
        .arg("--rrd")
        .arg(&rrd)
        .output()
        .unwrap());
    let csv = monitor_csv(&dir.join("mon/InBox.csv"));
    let want: Vec<f64> = column(&csv, "pcount").iter().map(|x| x.1).collect();
    assert_eq!(want.len(), 6);
    let got: Vec<f64> = rrd_rows(&rrd)
        .iter()
        .filter(|(e, _)| e == "/monitors/InBox/pcount")
        .map(|(_, r)| {
            let cell = r
                .iter()
                .find(|(k, _)| k.contains("Scalars"))
                .map(|(_, v)| v.clone())
                .unwrap();
            cell.trim_matches(|c| c == '[' || c == ']')
                .trim()
                .parse()
                .unwrap()
        })
        .collect();
    assert_eq!(got, want);
}
