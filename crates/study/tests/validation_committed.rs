//! The committed validation results of docs/validation/ (the runs of
//! scripts/validate_silo_vs_liggghts.sh and scripts/validate_drum_vs_liggghts.sh) read back and
//! carry the claims their pages make; the peer scenes are the scenes but for what they say
//! they change.

use std::path::PathBuf;

use polydem_scene::Scene;
use polydem_scene::schema::{DampingKw, IntegratorKw};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn the_peer_scene_is_the_silo_scene_but_for_damping_integrator_and_its_inventory_monitor() {
    let base = Scene::load(&repo().join("data/scenes/silo_discharge.toml")).unwrap();
    let peer = Scene::load(&repo().join("data/scenes/silo_discharge_peer.toml")).unwrap();
    let (b, mut p) = (base.file().clone(), peer.file().clone());
    assert_eq!(p.contact.damping, DampingKw::Mfix);
    assert_eq!(p.phases[0].reference_diameter, Some(0.003));
    assert_eq!(p.run.integrator, IntegratorKw::VelocityVerlet);
    assert_eq!(p.monitors.len(), 1);
    assert_eq!(p.monitors[0].name, "inventory");
    // Undo the three stated changes: what is left must be the silo scene.
    p.title = b.title.clone();
    p.contact.damping = b.contact.damping;
    p.phases[0].reference_diameter = b.phases[0].reference_diameter;
    p.run.integrator = b.run.integrator;
    p.monitors = b.monitors.clone();
    assert_eq!(p, b);
}

#[test]
fn the_drum_peer_scene_is_the_drum_scene_but_for_damping_and_integrator() {
    let base = Scene::load(&repo().join("data/scenes/rotating_drum.toml")).unwrap();
    let peer = Scene::load(&repo().join("data/scenes/rotating_drum_peer.toml")).unwrap();
    let (b, mut p) = (base.file().clone(), peer.file().clone());
    assert_eq!(b.contact.damping, DampingKw::Restitution);
    assert_eq!(p.contact.damping, DampingKw::Mfix);
    assert_eq!(p.phases[0].reference_diameter, Some(0.003));
    assert_eq!(p.phases[1].reference_diameter, Some(0.0045));
    assert_eq!(b.run.integrator, IntegratorKw::SymplecticEuler);
    assert_eq!(p.run.integrator, IntegratorKw::VelocityVerlet);
    // Undo the two stated changes: what is left must be the drum scene, motion included.
    p.title = b.title.clone();
    p.contact.damping = b.contact.damping;
    for (pp, bp) in p.phases.iter_mut().zip(&b.phases) {
        pp.reference_diameter = bp.reference_diameter;
    }
    p.run.integrator = b.run.integrator;
    assert_eq!(p, b);
}

/// The claims of docs/validation/drum.md about the committed `docs/validation/drum.csv`
/// (scripts/validate_drum_vs_liggghts.sh, seed 1, 3 s): the numbers the page prints are the
/// file's, rounded as printed.
#[test]
fn the_committed_drum_runs_say_what_the_page_says() {
    use polydem_study::validation::drum;
    let frames = drum::read_csv(&repo().join("docs/validation/drum.csv")).unwrap();
    assert_eq!(
        drum::runs(&frames),
        vec![
            ("polydem".to_owned(), 1),
            ("liggghts".to_owned(), 1),
            ("polydem_restitution".to_owned(), 1)
        ]
    );
    let round1 = |x: f64| (x * 10.0).round() / 10.0;
    // "polydem 34.3° ± 1.2°, LIGGGHTS 34.5° ± 1.3° over the 41 frames from 1 s to 3 s".
    let (pm, psd, pn) = drum::steady_angle(&frames, "polydem", 1).unwrap();
    let (lm, lsd, ln) = drum::steady_angle(&frames, "liggghts", 1).unwrap();
    assert_eq!((round1(pm), round1(psd), pn), (34.3, 1.2, 41));
    assert_eq!((round1(lm), round1(lsd), ln), (34.5, 1.3, 41));
    // "they differ by 0.2°, within the 2° and well within one frame-to-frame sd".
    assert_eq!(round1((lm - pm).abs()), 0.2);
    assert!((lm - pm).abs() < 2.0 && (lm - pm).abs() < psd.min(lsd));
    // "in both, every steady frame's surface rises towards −x (the drum turns +y)".
    for code in ["polydem", "liggghts"] {
        let r = drum::run(&frames, code, 1);
        assert!(
            r.iter()
                .filter(|f| f.time >= drum::STEADY_FROM - 1e-3)
                .all(|f| f.angle_deg < 0.0)
        );
    }
    // "S(t) of the two codes agree within 0.02 rms (0.045 at most) while it swings from
    // −0.59 to +0.17: the initial layering turned over, no steady core in one revolution".
    let (p, l) = (
        drum::run(&frames, "polydem", 1),
        drum::run(&frames, "liggghts", 1),
    );
    assert_eq!(p.len(), l.len());
    let d: Vec<f64> = p
        .iter()
        .zip(&l)
        .map(|(a, b)| a.segregation - b.segregation)
        .collect();
    let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
    let max = d.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(rms < 0.02 && max < 0.05, "rms {rms}, max {max}");
    let s: Vec<f64> = p.iter().map(|f| f.segregation).collect();
    let (lo, hi) = s
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let round2 = |x: f64| (x * 100.0).round() / 100.0;
    assert_eq!((round2(lo), round2(hi)), (-0.59, 0.17));
}

/// `docs/validation/silo.md` against `silo_peer.csv` (scripts/validate_silo_vs_liggghts.sh,
/// five seeds): the page's table is the file's, and its claims hold.
#[test]
fn committed_silo_runs_beside_liggghts_give_the_table_of_the_page() {
    use polydem_study::validation::peer;
    let docs = repo().join("docs/validation");
    let samples = peer::read_csv(&docs.join("silo_peer.csv")).unwrap();
    let rates = peer::rates_by_code(&samples);
    let get = |code: &str| -> Vec<f64> {
        let v = &rates.iter().find(|(c, _)| c == code).unwrap().1;
        // Five seeds for each code.
        assert_eq!(v.iter().map(|x| x.0).collect::<Vec<_>>(), [1, 2, 3, 4, 5]);
        v.iter().map(|x| x.1).collect()
    };
    for (code, seed) in peer::runs(&samples) {
        let c = peer::curve(&samples, &code, seed);
        // Sampled every 2 ms to 0.45 s; nothing comes back above the outlet plane.
        assert!(
            c.len() >= 220 && c.last().unwrap().0 > 0.449,
            "{code} {seed}"
        );
        assert!(
            c.windows(2).all(|w| w[1].1 >= w[0].1 - 1e-12),
            "{code} {seed}"
        );
    }
    let page = std::fs::read_to_string(docs.join("silo.md")).unwrap();
    let table = peer::summary_table(&samples);
    let rows = table.split("\n\n").next().unwrap();
    assert!(page.contains(rows), "silo.md lacks the table:\n{rows}");
    let (pm, psd) = peer::mean_sd(&get("polydem"));
    let (lm, lsd) = peer::mean_sd(&get("liggghts"));
    // "LIGGGHTS' mean rate is 0.5 % above polydem's (67.69 against 67.36 g/s)".
    let round2 = |x: f64| (x * 1e5).round() / 100.0;
    assert_eq!((round2(pm), round2(lm)), (67.36, 67.69));
    let rel = (lm - pm) / pm;
    assert_eq!((rel * 1000.0).round() / 10.0, 0.5);
    // The acceptance: the means differ by less than either code's seed spread, and by < 3 %.
    assert!((lm - pm).abs() < psd.min(lsd) && rel.abs() < 0.03);
    // "polydem's own scene drains 2.7 % faster, less than its spread (sd 5.7 %)".
    let (bm, bsd) = peer::mean_sd(&get("polydem_restitution"));
    assert_eq!(((bm / pm - 1.0) * 1000.0).round() / 10.0, 2.7);
    assert_eq!((bsd / bm * 1000.0).round() / 10.0, 5.7);
    assert!(bm - pm < bsd);
}

/// `drum.md`, "The core forms": polydem's drum scene run to 10 s (`polydem_restitution`,
/// 201 frames): S's window means and smallest values as the page's table prints them, and
/// positive in every frame from 7 s on (the small ones form the core).
#[test]
fn the_committed_10_s_drum_run_forms_a_core_of_small_spheres() {
    use polydem_study::validation::drum;
    let frames = drum::read_csv(&repo().join("docs/validation/drum.csv")).unwrap();
    let run = drum::run(&frames, "polydem_restitution", 1);
    assert_eq!(run.len(), 201);
    assert!((run.last().unwrap().time - 10.0).abs() < 1e-3);
    let window = |a: f64, b: f64| -> (f64, f64) {
        let v: Vec<f64> = run
            .iter()
            .filter(|f| f.time >= a - 1e-3 && f.time < b + 1e-3)
            .map(|f| f.segregation)
            .collect();
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        (mean, v.iter().copied().fold(f64::INFINITY, f64::min))
    };
    let round2 = |x: f64| (x * 100.0).round() / 100.0;
    let table = [
        ((1.0, 3.0), (-0.12, -0.56)),
        ((3.0, 5.0), (-0.02, -0.36)),
        ((5.0, 7.0), (0.10, -0.17)),
        ((7.0, 9.0), (0.18, 0.015)),
        ((8.0, 10.0), (0.22, 0.11)),
        ((9.0, 10.0), (0.27, 0.14)),
    ];
    for ((a, b), (mean, min)) in table {
        let (m, lo) = window(a, b);
        assert_eq!(round2(m), mean, "mean over {a}-{b} s");
        let lo_r = if min == 0.015 {
            (lo * 1000.0).round() / 1000.0
        } else {
            round2(lo)
        };
        assert_eq!(lo_r, min, "smallest over {a}-{b} s");
    }
    assert!(
        run.iter()
            .filter(|f| f.time >= 7.0)
            .all(|f| f.segregation > 0.0)
    );
    let (m, sd, n) = drum::steady_angle(&frames, "polydem_restitution", 1).unwrap();
    let round1 = |x: f64| (x * 10.0).round() / 10.0;
    assert_eq!((round1(m), round1(sd), n), (33.7, 1.2, 181));
}

/// `docs/validation.md`, "Beverloo", against `beverloo_runs.csv` (scripts/validate_beverloo.sh,
/// five orifices): the page's table is the file's, and its claims hold.
#[test]
fn committed_beverloo_series_fits_the_published_ranges() {
    use polydem_study::validation::beverloo;
    let samples = beverloo::read_csv(&repo().join("docs/validation/beverloo_runs.csv")).unwrap();
    let rates = beverloo::rates(&samples).unwrap();
    // Five orifices from 6 to 20 d, each in a silo wider than 2.5 D + 6 d, each run steady.
    let q: Vec<f64> = rates.iter().map(|r| r.orifice / r.particle).collect();
    assert_eq!(q.len(), 5);
    assert!(q[0] < 6.5 && q[4] > 19.5, "{q:?}");
    assert!(q.iter().all(|&x| (5.5..=20.5).contains(&x)), "{q:?}");
    for r in &rates {
        assert!(r.silo >= 2.5 * r.orifice + 6.0 * r.particle, "{r:?}");
        assert!(r.halves < 0.10, "{r:?}");
    }
    let fit = beverloo::fit(&rates).unwrap();
    let page = std::fs::read_to_string(repo().join("docs/validation.md")).unwrap();
    let table = beverloo::summary_table(&rates, &fit);
    assert!(
        page.contains(&table),
        "docs/validation.md lacks the table:\n{table}"
    );
    // "C = 0.562, k = 1.79: both inside the published ranges, every run within 3.0 % of the
    // fit (rms 1.8 %)"; the acceptance: C 0.55-0.65, k 1-3, every run within 5 %, rms < 3 %.
    assert_eq!(
        ((fit.c * 1000.0).round(), (fit.k * 100.0).round()),
        (562.0, 179.0)
    );
    assert!((0.55..=0.65).contains(&fit.c) && (1.0..=3.0).contains(&fit.k));
    assert!(fit.max_rel < 0.05 && fit.rms_rel < 0.03, "{fit:?}");
    assert_eq!((fit.max_rel * 1000.0).round(), 30.0);
}
