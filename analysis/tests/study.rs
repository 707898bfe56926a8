//! The study CSV checker passes a well-formed file and catches each kind of bad row.

use std::path::PathBuf;

use polydem_analysis::study::check_study;

const HEADER: &str = "benchmark,integrator,dt_factor,contact,damping,skin,rebuild,size_ratio,metric,value,reference,wall_s,particle_steps_per_s,guard_tripped,status";

fn row(dt: f64, metric: &str, value: &str, guard: bool, status: &str) -> String {
    format!(
        "binary,verlet,{dt:?},lsd,pair_mass,0.2,displacement,1.0,{metric},{value},,0.001,2.0e6,{guard},{status}"
    )
}

fn write(name: &str, rows: &[String]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("polydem-study-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    let mut s = String::from(HEADER);
    s.push('\n');
    for r in rows {
        s += r;
        s.push('\n');
    }
    std::fs::write(&p, s).unwrap();
    p
}

fn good() -> Vec<String> {
    vec![
        row(5.0, "e_num_err", "", true, "unstable"),
        row(10.0, "e_num_err", "0.02", false, "stable"),
        row(50.0, "e_num_err", "0.004", false, "stable"),
        row(200.0, "e_num_err", "0.0003", false, "stable"),
        row(10.0, "e", "0.51", false, "stable"),
        row(5.0, "e", "0.9", false, "inaccurate"),
        "settle,euler,10.0,lsd,pair_mass,0.2,displacement,1.6,packing_err,0.01,,0.5,1.0e6,false,stable"
            .into(),
        "settle,euler,100.0,lsd,pair_mass,0.2,displacement,1.6,packing_err,0.002,,0.5,1.0e6,false,stable"
            .into(),
    ]
}

#[test]
fn a_well_formed_study_passes() {
    let r = check_study(&write("good.csv", &good())).unwrap();
    assert!(r.passed(), "{r}");
    assert!(r.checks.iter().any(|c| c.name == "error_falls_with_dt"));
    assert!(r.checks.iter().any(|c| c.name == "settle_converges"));
    assert!(r.checks.iter().any(|c| c.name == "no_energy_gain_reported"));
}

fn fails(name: &str, rows: Vec<String>, check: &str) {
    let r = check_study(&write(name, &rows)).unwrap();
    assert!(!r.passed(), "{name} should fail:\n{r}");
    assert!(
        r.failures().any(|c| c.name == check),
        "{name}: expected {check} to fail:\n{r}"
    );
}

#[test]
fn each_bad_row_is_caught() {
    let mut v = good();
    v[0] = row(5.0, "e_num_err", "0.5", true, "unstable");
    fails("unstable_value.csv", v, "unstable_has_no_value");
    let mut v = good();
    v[0] = row(5.0, "e_num_err", "", false, "unstable");
    fails("flag.csv", v, "guard_flags_unstable");
    let mut v = good();
    v[1] = row(10.0, "e_num_err", "NaN", false, "stable");
    fails("nan.csv", v, "values_finite");
    let mut v = good();
    v[1] = row(10.0, "e_num_err", "", false, "inaccurate");
    fails("empty.csv", v, "values_finite");
    let mut v = good();
    v[3] = row(200.0, "e_num_err", "0.01", false, "stable");
    fails("rise.csv", v, "error_falls_with_dt");
    let mut v = good();
    v[2] = row(50.0, "e_num_err", "0.02", false, "wobbly");
    fails("status.csv", v, "status_values");
    let mut v = good();
    v[7] = "settle,euler,100.0,lsd,pair_mass,0.2,displacement,1.6,packing_err,0.05,,0.5,1.0e6,false,inaccurate".into();
    fails("settle.csv", v, "settle_converges");
    // A blow-up (e = 1.6) that the guard missed, reported as merely inaccurate.
    let mut v = good();
    v[5] = row(5.0, "e", "1.6", false, "inaccurate");
    fails("gain.csv", v, "no_energy_gain_reported");
}

#[test]
fn the_committed_default_study_passes_every_check() {
    // docs/study/study_default.csv is what README's charts and defaults come from.
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs/study/study_default.csv");
    let r = check_study(&p).unwrap();
    assert!(r.passed(), "{r}");
    assert!(r.checks.iter().any(|c| c.name == "no_energy_gain_reported"));
}
