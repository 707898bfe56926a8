//! The tiny grid (CI): runs end to end, its CSV passes the polars checks, and its numbers
//! agree with the closed forms.

use polydem_study::{Grid, Status, output, report};

#[test]
fn tiny_grid_csv_passes_the_polars_checks_and_matches_closed_forms() {
    let grid = Grid::tiny();
    let points = polydem_study::run_grid(&grid, &mut |_| {}).unwrap();
    let dir = std::env::temp_dir().join(format!("polydem-study-tiny-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("study.csv");
    let mut buf = Vec::new();
    output::write_csv(&mut buf, &points).unwrap();
    std::fs::write(&csv, &buf).unwrap();

    let rep = polydem_analysis::study::check_study(&csv).unwrap();
    assert!(rep.passed(), "{rep}");
    // The CSV reads back into the same points (floats round-trip bit for bit), which is
    // what lets `dem-study --from-csv` redraw the charts of a committed study.
    assert_eq!(output::read_csv(&csv).unwrap(), points);

    // The checks are not vacuous: the grid has unstable, inaccurate and stable points.
    for s in [Status::Unstable, Status::Inaccurate, Status::Stable] {
        assert!(points.iter().any(|p| p.status == s), "no {s:?} point");
    }
    // Unstable points are exactly the guard trips and carry no values.
    for p in &points {
        assert_eq!(p.guard_tripped, p.status == Status::Unstable);
        if p.guard_tripped {
            assert!(p.error.is_none() && p.metrics.iter().all(|m| m.value.is_none()));
        }
    }

    let find = |law: &str, damping: &str, integ: &str, dt: f64, ratio: f64| {
        points
            .iter()
            .find(|p| {
                p.benchmark == "binary"
                    && p.method.law.name() == law
                    && p.method.damping.name() == damping
                    && polydem_study::method::integrator_name(p.method.integrator) == integ
                    && p.method.dt_factor == dt
                    && p.size_ratio == ratio
            })
            .unwrap()
    };
    // LSD with pair-mass damping at t_c/200 recovers e and t_c of the closed form
    // (validation.md §2b) within 0.5 % for both size ratios and both integrators.
    for integ in ["euler", "verlet"] {
        for ratio in [1.0, 10.0] {
            let p = find("lsd", "pair_mass", integ, 200.0, ratio);
            assert!(p.metric("e_err").unwrap() < 0.005, "{integ} {ratio}: {p:?}");
            assert!(
                p.metric("tc_err").unwrap() < 0.005,
                "{integ} {ratio}: {p:?}"
            );
            // Hertz–Tsuji against the RK4 reference: within 1 %.
            let h = find("hertz", "pair_mass", integ, 200.0, ratio);
            assert!(
                h.metric("e_err").unwrap() < 0.01,
                "hertz {integ} {ratio}: {h:?}"
            );
            assert!(
                h.metric("tc_err").unwrap() < 0.01,
                "hertz {integ} {ratio}: {h:?}"
            );
        }
    }
    // MFiX nominal-mass damping: at ratio 1 (d = D_P0) it is the pair-mass model; at ratio
    // 10 the small sphere's pair is damped as if it weighed the D_P0 = 6.3 mm pair, so e is
    // the closed form exp(−πζ'/√(1−ζ'²)), far below the requested 0.5 (model error > 50 %),
    // while the integration error against that closed form stays below 1 % at t_c/200.
    let m1 = find("lsd", "mfix_nominal", "verlet", 200.0, 1.0);
    assert!(m1.metric("e_err").unwrap() < 0.005, "{m1:?}");
    let m10 = find("lsd", "mfix_nominal", "verlet", 200.0, 10.0);
    assert!(m10.metric("e_err").unwrap() > 0.5, "{m10:?}");
    assert!(m10.metric("e_num_err").unwrap() < 0.01, "{m10:?}");
    assert_eq!(m10.status, Status::Inaccurate);

    // Settling column: the t_c/200 Verlet reference has error 0 by definition; the bed is
    // a real pack: 0.35 < φ < 0.68 — below random close packing (0.64, validation.md §2f,
    // plus polydispersity), above half of random loose packing (0.55): the box is only about
    // three spheres wide, so the wall layers dilute the bulk value strongly (measured 0.449).
    let r = points
        .iter()
        .find(|p| {
            p.benchmark == "settle"
                && p.method.dt_factor == 200.0
                && polydem_study::method::integrator_name(p.method.integrator) == "verlet"
                && p.method.damping.name() == "pair_mass"
        })
        .unwrap();
    assert_eq!(r.error, Some(0.0));
    let phi = r.metric("packing_fraction").unwrap();
    assert!(phi > 0.35 && phi < 0.68, "φ = {phi}");

    // Charts and recording are written.
    let charts = report::write_charts(&points, &dir).unwrap();
    assert_eq!(charts.pareto.len(), 2);
    for (_, p) in &charts.pareto {
        assert!(std::fs::metadata(p).unwrap().len() > 1000);
    }
    let rrd = dir.join("study.rrd");
    report::write_rrd(&rrd, &charts, &points, &report::summary(&points)).unwrap();
    assert!(std::fs::metadata(&rrd).unwrap().len() > 1000);
    std::fs::remove_dir_all(&dir).unwrap();
}
