//! `[[outlet]]` and `[[monitor]]` in scenes: validation by key, and an inlet feeding a box
//! drained by an outlet conserves particles (entered = inside + left, ids unique).

use std::path::Path;

use polydem_core::observer::{FrameView, MonitorSample, Observer, ObserverError};
use polydem_scene::{Scene, SceneError};

/// A box open at the bottom (no floor), fed from the top by an inlet; `extra` appended.
fn scene(extra: &str) -> String {
    format!(
        r#"
gravity = [0.0, -9.81, 0.0]
[domain]
lo = [0.0, -0.02, 0.0]
hi = [0.02, 0.05, 0.02]
[[phase]]
id = 1
density = 2500.0
psd = "uniform:min=0.001,max=0.002"
[contact]
normal = "hooke"
[contact.particles]
kn = 100.0
restitution = 0.5
friction = 0.3
[[inlet]]
phase = 1
shape = "rectangle"
center = [0.01, 0.05, 0.01]
normal = [0.0, -1.0, 0.0]
size = [0.02, 0.02]
u_axis = [1.0, 0.0, 0.0]
velocity = [0.0, -1.0, 0.0]
solids_fraction = 0.05
[output]
frame_interval = 0.01
[run]
end_time = 0.06
{extra}
"#
    )
}

fn parse(text: &str) -> Result<Scene, SceneError> {
    Scene::parse(text, Path::new("."))
}

#[track_caller]
fn invalid(extra: &str, key: &str, needle: &str) {
    let e = parse(&scene(extra)).unwrap_err().to_string();
    assert!(e.contains(key) && e.contains(needle), "{e}");
}

const PLANE_OUT: &str = r#"
[[outlet]]
name = "floor"
shape = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
"#;

#[test]
fn outlets_and_monitors_are_validated_by_key() {
    parse(&scene(PLANE_OUT)).unwrap();
    invalid(
        "[[outlet]]\nshape = \"plane\"\npoint = [0.0, 0.0, 0.0]\n",
        "outlet[1].normal",
        "non-zero normal",
    );
    invalid(
        "[[outlet]]\nshape = \"box\"\nbox = [0.0, 0.0, 0.0, 0.01, 0.0, 0.01]\n",
        "outlet[1].box",
        "lo < hi",
    );
    invalid(
        "[[outlet]]\nshape = \"box\"\nbox = [0.0, 0.0, 0.0, 1.0, 1.0, 1.0]\nnormal = [0.0, 1.0, 0.0]\n",
        "outlet[1].point",
        "plane\" only",
    );
    invalid(
        &format!("{PLANE_OUT}{PLANE_OUT}"),
        "outlet[2].name",
        "used twice",
    );
    let e = parse(&scene("[[outlet]]\nshape = \"disc\"\n"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("disc") && e.contains("plane"), "{e}");
    let mon = |kind: &str, b: &str, vars: &str| {
        format!(
            "[[monitor]]\nname = \"m\"\nkind = \"{kind}\"\nbox = {b}\ninterval = 0.01\nvariables = {vars}\n"
        )
    };
    parse(&scene(&mon(
        "sum",
        "[0.0, 0.0, 0.0, 0.02, 0.02, 0.02]",
        "[\"pmass\"]",
    )))
    .unwrap();
    invalid(
        &mon("flow", "[0.0, 0.0, 0.0, 0.02, 0.02, 0.02]", "[\"pmass\"]"),
        "monitor[1].box",
        "exactly one axis with lo = hi",
    );
    invalid(
        &mon("sum", "[0.0, 0.0, 0.0, 0.02, 0.02, 0.02]", "[\"speed\"]"),
        "monitor[1].variables",
        "unknown variable 'speed'",
    );
    invalid(
        &format!(
            "{}phases = [2]\n",
            mon("sum", "[0.0, 0.0, 0.0, 0.02, 0.02, 0.02]", "[\"pmass\"]")
        ),
        "monitor[1].phases",
        "phase 2 is not in the scene",
    );
}

#[test]
fn an_inlet_and_an_outlet_conserve_particles_and_ids() {
    let s = parse(&scene(PLANE_OUT)).unwrap();
    let mut run = s.build(None).unwrap();
    let out = run.run_to(0.06, &mut (), &mut |_| true).unwrap();
    let injected = out.inlets[0].injected;
    let (name, st) = &out.outlets[0];
    assert_eq!(name, "floor");
    let left = st.total_count();
    // Falling 50 mm at ≥ 1 m/s takes < 50 ms: some left, and the inlet kept feeding.
    assert!(
        left > 0 && injected > left,
        "injected {injected}, left {left}"
    );
    assert_eq!(run.solver().len() as u64 + left, injected);
    // Nobody is at or below the outlet plane, ids are unique and were all handed out.
    assert!(run.solver().positions().iter().all(|p| p.y > 0.0));
    let mut ids = run.solver().ids().to_vec();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), run.solver().len());
    assert!(ids.iter().all(|&i| i < injected));
}

/// Collects (time, first value) of each monitor sample.
#[derive(Default)]
struct Samples(Vec<(f64, f64)>);

impl Observer for Samples {
    fn on_frame(&mut self, _f: &FrameView<'_>) -> Result<(), ObserverError> {
        Ok(())
    }
    fn on_monitor(&mut self, m: &MonitorSample<'_>) -> Result<(), ObserverError> {
        self.0.push((m.time, m.values[0]));
        Ok(())
    }
}

#[test]
fn monitors_sample_on_time_while_the_run_is_still_empty() {
    // No initial particle, the inlet starts at 0.02 s: the monitor still samples every
    // 5 ms from t = 0 (zeros), then counts what came in.
    let text = scene(
        "[[monitor]]\nname = \"n\"\nkind = \"sum\"\nbox = [0.0, -0.02, 0.0, 0.02, 0.05, 0.02]\ninterval = 0.005\nvariables = [\"pcount\"]\n",
    )
    .replace("solids_fraction = 0.05", "solids_fraction = 0.05\nstart = 0.02");
    let mut run = parse(&text).unwrap().build(None).unwrap();
    assert_eq!(run.solver().len(), 0);
    let mut obs = Samples::default();
    run.run_to(0.04, &mut obs, &mut |_| true).unwrap();
    let early: Vec<(f64, f64)> = obs.0.iter().copied().filter(|s| s.0 < 0.0199).collect();
    assert_eq!(early.len(), 4, "{:?}", obs.0);
    // At the first step within half a step of each sample time.
    let dt = run.solver().dt();
    for (k, (t, n)) in early.iter().enumerate() {
        assert!((t - 0.005 * k as f64).abs() <= 0.5 * dt, "{t}");
        assert_eq!(*n, 0.0);
    }
    assert!(obs.0.last().unwrap().1 > 0.0);
    assert!(obs.0.len() >= 8);
}
