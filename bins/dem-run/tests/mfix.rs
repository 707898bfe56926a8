//! `dem-run DECK.mfx`: MFiX's own tutorial deck (../shared/mfix) against the tutorial scene,
//! `--print-scene`, and a refused deck's exit code.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use polars::prelude::*;
use polydem_analysis::{Expectations, check_histograms};
use polydem_psd::PsdSpec;
use polydem_psd::special::chi2_sf;

const SCENE: &str = "data/scenes/hopper_mass_inflow.toml";
const DECK: &str = "../shared/mfix/hopper_mass_inflow.mfx";
const NORMAL: &str = "normal:mean=0.002,stdev=0.0002,min=0.001,max=0.003";
const LOGNORMAL: &str = "lognormal:mean=0.0041,stdev=0.001,min=0.002,max=0.008";

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir()
        .join(format!("polydem-dem-run-mfix-{}", std::process::id()))
        .join(name);
    if d.exists() {
        std::fs::remove_dir_all(&d).unwrap();
    }
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn dem_run() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_dem-run"));
    c.current_dir(repo());
    c
}

fn ok(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "exit {:?}\n{err}", o.status.code());
    err
}

/// (time, phase) → counts per bin, read with polars.
fn hist(path: &Path) -> Vec<(f64, u32, Vec<u64>)> {
    let df = CsvReadOptions::default()
        .with_has_header(true)
        .try_into_reader_with_file_path(Some(path.to_owned()))
        .unwrap()
        .finish()
        .unwrap();
    let t = df.column("time_s").unwrap().f64().unwrap().clone();
    let p = df.column("phase").unwrap().i64().unwrap().clone();
    let c = df.column("count").unwrap().i64().unwrap().clone();
    let mut out: Vec<(f64, u32, Vec<u64>)> = Vec::new();
    for i in 0..df.height() {
        let (ti, pi, ci) = (
            t.get(i).unwrap(),
            p.get(i).unwrap() as u32,
            c.get(i).unwrap(),
        );
        match out.last_mut() {
            Some((tt, pp, v)) if *tt == ti && *pp == pi => v.push(ci as u64),
            _ => out.push((ti, pi, vec![ci as u64])),
        }
    }
    out
}

/// Two-sample chi-square homogeneity of two binned samples (bins merged from the left until
/// each merged bin holds at least 10 of the pooled particles, so every expected count of
/// the 2×k table is ≥ 5 when the samples are of similar size): the p-value.
fn homogeneity(a: &[u64], b: &[u64]) -> f64 {
    let mut merged: Vec<(f64, f64)> = Vec::new();
    let mut acc = (0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        acc.0 += *x as f64;
        acc.1 += *y as f64;
        if acc.0 + acc.1 >= 10.0 {
            merged.push(acc);
            acc = (0.0, 0.0);
        }
    }
    if acc.0 + acc.1 > 0.0 {
        match merged.last_mut() {
            Some(l) => {
                l.0 += acc.0;
                l.1 += acc.1;
            }
            None => merged.push(acc),
        }
    }
    let (na, nb): (f64, f64) = merged
        .iter()
        .fold((0.0, 0.0), |s, m| (s.0 + m.0, s.1 + m.1));
    let n = na + nb;
    let chi2: f64 = merged
        .iter()
        .map(|&(x, y)| {
            let col = x + y;
            let (ea, eb) = (col * na / n, col * nb / n);
            (x - ea).powi(2) / ea + (y - eb).powi(2) / eb
        })
        .sum();
    chi2_sf(chi2, (merged.len() - 1) as f64)
}

#[test]
fn mfixs_own_tutorial_deck_runs_as_the_tutorial_scene() {
    if !repo().join(DECK).exists() {
        panic!("{DECK} is missing: the shared MFiX files are needed beside the repository");
    }
    let dir = scratch("tutorial");
    let run = |input: &str, tag: &str| {
        let h = dir.join(format!("{tag}.csv"));
        let o = dem_run()
            .arg(input)
            .args([
                "--end-time",
                "0.05",
                "--seed",
                "5",
                "--threads",
                "2",
                "--hist",
            ])
            .arg(&h)
            .output()
            .unwrap();
        (ok(&o), h)
    };
    let (err_deck, h_deck) = run(DECK, "deck");
    let (_, h_scene) = run(SCENE, "scene");
    // The deck's log: the gas skipped, the STL from the GUI, the irrelevant keywords.
    for needle in [
        "deck: gas phase skipped: ro_g0 = 0",
        "geometry_dict names hopper.stl",
        "deck: not used (fluid grid and cut-cell construction",
        "tol_small_cell",
    ] {
        assert!(err_deck.contains(needle), "`{needle}` not in:\n{err_deck}");
    }
    let (a, b) = (hist(&h_deck), hist(&h_scene));
    assert_eq!(a.len(), b.len(), "same frames and phases");
    let normal = PsdSpec::parse(NORMAL).unwrap().build().unwrap();
    for ((ta, pa, ca), (tb, pb, cb)) in a.iter().zip(&b) {
        assert!((ta - tb).abs() < 1e-4 && pa == pb, "frame {ta}/{tb}");
        let (na, nb) = (ca.iter().sum::<u64>() as f64, cb.iter().sum::<u64>() as f64);
        if *pa == 2 {
            // The same inflow (same area to 5 digits, same stream): within one particle.
            assert!((na - nb).abs() <= 1.0, "t = {ta}: phase 2 {na} vs {nb}");
        } else {
            // The bed: ε·V/V̄ with the exact box ∩ STL volume (deck) against the scene's
            // MFiX cut-cell volume 1.7178e-3 m³; MFiX's own STL encloses 1.7132e-3 m³
            // (mfix-semantics §6.2), 0.27 % less.
            let exact = (0.01 * 1.7132e-3 / normal.mean_volume()).floor();
            assert!(
                (na - exact).abs() <= 2.0,
                "deck bed {na}, expected ≈ {exact}"
            );
            assert_eq!(nb, 3981.0);
        }
        if na >= 20.0 && nb >= 20.0 {
            let p = homogeneity(ca, cb);
            assert!(p > 1e-3, "t = {ta} phase {pa}: homogeneity p = {p}");
        }
    }
    // The deck's histograms against the exact PSDs (polars checks of the analysis crate).
    let lognormal = PsdSpec::parse(LOGNORMAL).unwrap().build().unwrap();
    let report = check_histograms(
        &h_deck,
        &Expectations {
            psd: vec![(1, normal), (2, lognormal)],
            count: vec![],
        },
    )
    .unwrap();
    assert!(report.passed(), "{report}");
}

#[test]
fn print_scene_gives_a_scene_that_runs_byte_identically() {
    let dir = scratch("print");
    let o = dem_run().arg(DECK).arg("--print-scene").output().unwrap();
    ok(&o);
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.starts_with("# polydem scene translated from the MFiX deck"));
    assert!(text.contains("stl = \"hopper.stl\""), "{text}");
    // Saved beside a copy of the deck's STL (in a scratch folder, never the repository).
    std::fs::write(dir.join("hopper.toml"), &text).unwrap();
    std::fs::copy(
        repo().join("../shared/mfix/hopper.stl"),
        dir.join("hopper.stl"),
    )
    .unwrap();
    let run = |input: &Path, tag: &str| {
        let h = dir.join(format!("{tag}.csv"));
        let o = dem_run()
            .arg(input)
            .args(["--end-time", "0.01", "-q", "--hist"])
            .arg(&h)
            .output()
            .unwrap();
        ok(&o);
        std::fs::read(h).unwrap()
    };
    assert_eq!(
        run(&repo().join(DECK), "deck"),
        run(&dir.join("hopper.toml"), "toml")
    );
}

#[test]
fn a_refused_deck_exits_1_naming_file_line_and_keyword() {
    let dir = scratch("refused");
    let deck = dir.join("bad.mfx");
    std::fs::write(
        &deck,
        "tstop = 0.1\nro_g0 = 1.2\nmomentum_x_eq(0) = .True.\n",
    )
    .unwrap();
    let o = dem_run().arg(&deck).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("CFD–DEM coupling is not supported (momentum_x_eq(0) = .True., ro_g0 = 1.2)"),
        "{err}"
    );
    std::fs::write(&deck, "tstop = 0.1\nro_g0 = 0\nkn_ww = 3\n").unwrap();
    let o = dem_run().arg(&deck).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("bad.mfx:3: unknown keyword `kn_ww` (nearest known keyword: `kn_w`)"),
        "{err}"
    );
    assert!(o.stdout.is_empty());
}

#[test]
fn ppo_true_translates_reports_and_exits_0_without_running() {
    let dir = scratch("ppo");
    let deck = dir.join("ppo.mfx");
    std::fs::write(
        &deck,
        "tstop = 0.01\nro_g0 = 0.0\nppo = .True.\nx_max = 0.01 y_max = 0.01 z_max = 0.01\n\
         mmax = 1\nsolids_model(1) = 'DEM'\nd_p0(1) = 1e-3\nro_s0(1) = 2500\n\
         kn = 100 kn_w = 100\nmew = 0.3 mew_w = 0.3\ndes_en_input(1) = 0.5\n\
         des_en_wall_input(1) = 0.5\ngener_part_config = .T.\n\
         ic_x_w(1) = 0 ic_x_e(1) = 0.01 ic_y_s(1) = 0 ic_y_n(1) = 0.01 ic_z_b(1) = 0 ic_z_t(1) = 0.01\n\
         ic_ep_g(1) = 0.9\nic_des_np(1,1) = 5\nresid_string(1) = 'P0'\n",
    )
    .unwrap();
    let hist = dir.join("hist.csv");
    let o = dem_run()
        .arg(&deck)
        .arg("--hist")
        .arg(&hist)
        .output()
        .unwrap();
    let err = ok(&o);
    assert!(err.contains("deck: ppo = .True."), "{err}");
    assert!(err.contains("not run (ppo = .True.)"), "{err}");
    assert!(
        err.contains("resid_string"),
        "the report lists the irrelevant keywords: {err}"
    );
    assert!(!hist.exists(), "nothing ran, nothing was written");
}

// MFiX 25.2.1's moving-equipment decks (../shared/mfix/mfix-25.2.1), run as they are for a
// short time (issue 23, item 3).

const MFIX25: &str = "../shared/mfix/mfix-25.2.1";

/// The final particles CSV as rows of named columns.
fn particles(path: &Path) -> Vec<std::collections::HashMap<String, f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let head: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    lines
        .map(|l| {
            head.iter()
                .cloned()
                .zip(l.split(',').map(|c| c.parse::<f64>().unwrap()))
                .collect()
        })
        .collect()
}

/// Run `deck` to `end` s; the final particles and the summary.
fn run_deck(
    deck: &str,
    end: &str,
    name: &str,
) -> (Vec<std::collections::HashMap<String, f64>>, String) {
    let dir = scratch(name);
    let out = dir.join("final.csv");
    let o = dem_run()
        .args([&format!("{MFIX25}/{deck}"), "--end-time", end, "-o"])
        .arg(&out)
        .output()
        .unwrap();
    let err = ok(&o);
    // Particles stay inside: no frame had one outside the walls' closure.
    assert!(
        err.contains("leaks: 0 frames with particles outside the geometry"),
        "{err}"
    );
    (particles(&out), err)
}

#[test]
fn mfix25_rotating_drum_bed_follows_the_keyframed_wall_omega() {
    // ω(t) of .KF/keyframe_0001.csv: 0 → 2 rev/s at 0.5 s, linearly: 0.48 rev/s at 0.12 s.
    let (p, err) = run_deck("rotating_drum_3d/rotating_drum.mfx", "0.12", "drum25");
    assert!(err.contains("1 moving walls"), "{err}");
    assert!(p.len() > 2000, "{}", p.len());
    let omega = 2.0 * std::f64::consts::PI * 0.48;
    // The drum (geometry_0001.stl): radius 50 mm about the z axis through (0, 2 mm), 0 ≤ z ≤
    // 0.1 m. Every centre stays inside it (a radius 2.5 mm inside, up to 1 % overlap).
    for r in &p {
        let rad = (r["x"].powi(2) + (r["y"] - 0.002).powi(2)).sqrt();
        assert!(rad < 0.05 - 0.0025 * 0.99, "r = {rad}");
        assert!(r["z"] > 0.0 && r["z"] < 0.1);
    }
    // The bed's mean angular velocity about the rotation axis (MFiX's bc_wall_rot_center,
    // the origin): dragged by the wall's friction in the wall's sense, never faster than the
    // wall (nothing else drives it), and, the wall having turned for 0.12 s with μ_w = 0.3,
    // more than 30 % of it (a static wall leaves the settled bed near 0).
    let mean: f64 = p
        .iter()
        .map(|r| (r["x"] * r["vy"] - r["y"] * r["vx"]) / (r["x"].powi(2) + r["y"].powi(2)))
        .sum::<f64>()
        / p.len() as f64;
    assert!(
        mean > 0.3 * omega && mean < omega,
        "bed ω {mean} rad/s, wall {omega}"
    );
}

#[test]
fn mfix25_conveyor_carries_particles_at_the_belt_speed() {
    // The top belt (BC 3, geometry_0003.stl, x 0.39–1.36 m, a shallow trough y −0.20…−0.11 m)
    // moves at w(t) of .KF/keyframe_0001.csv: 0 until 2 s, −3 m/s from 4 s on.
    let (p, err) = run_deck("conveyor_3d/conveyor.mfx", "6", "conveyor25");
    assert!(err.contains("2 moving walls"), "{err}");
    let on_belt: Vec<_> = p
        .iter()
        .filter(|r| r["y"] < -0.1 && r["y"] > -0.21 && r["z"] > -1.0 && r["z"] < 1.0)
        .collect();
    assert!(on_belt.len() > 30, "{}", on_belt.len());
    // The particles roll on the belt without slipping: the velocity of their lowest point,
    // v_z − R ω_x, is the belt's. The trough's normals are within 22° of +y, so the lever arm
    // is R·cos ≥ 0.93 R (up to 2 % of the belt speed for a particle on the slope); a particle
    // that has just struck a neighbour slips for a moment, so 90 % (not all) are held to 2 %
    // and the mean to 1 %.
    let contact: Vec<f64> = on_belt.iter().map(|r| r["vz"] - 0.05 * r["wx"]).collect();
    let mean = contact.iter().sum::<f64>() / contact.len() as f64;
    assert!(
        (mean + 3.0).abs() < 0.03,
        "mean contact point at {mean} m/s"
    );
    let held = contact.iter().filter(|c| (**c + 3.0).abs() < 0.06).count();
    assert!(
        held * 10 >= contact.len() * 9,
        "{held} of {}: {contact:?}",
        contact.len()
    );
    for r in &on_belt {
        // Carried along the belt, between a free sphere's 2V/7 and the belt's V.
        assert!(r["vz"] < -2.0 * 3.0 / 7.0 && r["vz"] > -3.0, "{}", r["vz"]);
    }
}

#[test]
fn mfix25_mixer_paddles_move_the_bed() {
    // Two paddle sets (is_0001.stl at z < 0, is_0002.stl at z > 0) turning at +1 and −1 rev/s
    // about z; 2000 particles from particle_input.csv, at rest.
    let (p, err) = run_deck("mixer_3d/mixer_dem_3d.mfx", "0.1", "mixer25");
    assert!(err.contains("2 moving walls"), "{err}");
    assert_eq!(p.len(), 2000);
    let omega = 2.0 * std::f64::consts::PI;
    let mean = |sel: &dyn Fn(f64) -> bool| {
        let s: Vec<f64> = p
            .iter()
            .filter(|r| sel(r["z"]))
            .map(|r| (r["x"] * r["vy"] - r["y"] * r["vx"]) / (r["x"].powi(2) + r["y"].powi(2)))
            .collect();
        s.iter().sum::<f64>() / s.len() as f64
    };
    // Each paddle set drags its half of the bed its way, more than 20 % of its speed after
    // 0.1 s (a tenth of a turn), never faster than the paddles.
    let neg = mean(&|z| z < -0.03);
    let pos = mean(&|z| z > 0.03);
    assert!(neg > 0.2 * omega && neg < omega, "z < 0: {neg}");
    assert!(pos < -0.2 * omega && pos > -omega, "z > 0: {pos}");
    for r in &p {
        // Inside the cylinder (radius 0.1 m about z, |z| ≤ 0.1 m).
        assert!((r["x"].powi(2) + r["y"].powi(2)).sqrt() < 0.1 && r["z"].abs() < 0.1);
    }
}

/// Our own cohesive deck (crates/mfix/tests/fixtures/vdw_box.mfx: settle_box with MFiX's van
/// der Waals keywords) runs; the log names the cohesion; 1 and 2 threads give the same bytes.
#[test]
fn an_mfix_deck_with_van_der_waals_cohesion_runs_byte_identically_on_1_and_2_threads() {
    let deck = repo().join("crates/mfix/tests/fixtures/vdw_box.mfx");
    let dir = scratch("vdw_box");
    let run = |threads: &str| {
        let out = dir.join(format!("final_{threads}.csv"));
        let o = dem_run()
            .arg(&deck)
            .args([
                "--end-time",
                "0.01",
                "--seed",
                "3",
                "--threads",
                threads,
                "-o",
            ])
            .arg(&out)
            .output()
            .unwrap();
        (ok(&o), std::fs::read(&out).unwrap())
    };
    let (err, one) = run("1");
    assert!(err.contains("deck: use_cohesion + van_der_waals"), "{err}");
    assert!(err.contains("cohesion vdw (reach 1e-6 m"), "{err}");
    let (_, two) = run("2");
    assert!(one == two, "1 and 2 threads differ");
    assert!(one.len() > 100);
}
