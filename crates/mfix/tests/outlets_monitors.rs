//! MFiX outlets (PO, MO) and particle monitors (types 101–110): translation of our own
//! fixture field by field, a run of it (everything leaves through the open floor; the
//! monitors' sums and flow integrate to what left), and each refusal by name.

use std::path::Path;

mod common;
use common::*;

use polydem_core::observer::{FrameView, MonitorSample, Observer, ObserverError};
use polydem_mfix::load;
use polydem_scene::schema::{MonitorKind, OutletShapeKw};

fn fixture(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

fn fixture_text() -> String {
    std::fs::read_to_string(fixture("drain_box.mfx")).unwrap()
}

#[test]
fn a_po_floor_becomes_an_outlet_plane_and_no_wall() {
    let t = load(&fixture("drain_box.mfx")).unwrap();
    let s = &t.scene;
    assert_eq!(s.outlets.len(), 1);
    let o = &s.outlets[0];
    assert_eq!(o.name.as_deref(), Some("BC 1 PO"));
    assert_eq!(o.shape, OutletShapeKw::Plane);
    assert_eq!(o.point, Some([0.0, 0.0, 0.0]));
    assert_eq!(o.normal, Some([0.0, 0.0, 1.0]));
    // Five domain faces stay walls; z_min is open.
    assert_eq!(s.geometry.planes.len(), 5);
    assert!(
        s.geometry
            .planes
            .iter()
            .all(|p| !(p.normal == [0.0, 0.0, 1.0] && p.point[2] == 0.0))
    );
    assert!(t.notes.iter().any(|n| n.contains("outlets (PO/MO)")));
    // MO: the same outlet, with a note on MFiX's velocity rule.
    let mo = deck(&fixture_text().replace("bc_type(1) = 'PO'", "bc_type(1) = 'MO'")).unwrap();
    assert_eq!(mo.scene.outlets[0].name.as_deref(), Some("BC 1 MO"));
    assert_eq!(mo.scene.geometry.planes.len(), 5);
    assert!(
        mo.notes
            .iter()
            .any(|n| n.contains("BC 1 MO: removes particles as a PO does"))
    );
    // bc_po_apply_to_des = .F.: the PO does not act on particles, the floor stays a wall.
    let off = deck(&format!(
        "{}\nbc_po_apply_to_des(1) = .F.\n",
        fixture_text()
    ))
    .unwrap();
    assert!(off.scene.outlets.is_empty());
    assert_eq!(off.scene.geometry.planes.len(), 6);
}

#[test]
fn monitor_keywords_map_onto_scene_monitors() {
    let t = load(&fixture("drain_box.mfx")).unwrap();
    let m = &t.scene.monitors;
    assert_eq!(m.len(), 3);
    assert_eq!(m[0].name, "InBox");
    assert_eq!(m[0].kind, MonitorKind::Sum);
    assert_eq!(m[0].region_box, [0.0, 0.0, 0.0, 0.01, 0.01, 0.02]);
    assert_eq!(m[0].interval, 0.001);
    assert_eq!(m[0].variables, ["pmass", "pcount"]);
    assert!(m[0].phases.is_empty());
    assert_eq!(m[1].name, "floor_flow");
    assert_eq!(m[1].kind, MonitorKind::Flow);
    assert_eq!(m[1].kind.mfix_type(), 108);
    assert_eq!(m[1].region_box, [0.0, 0.0, 0.0, 0.01, 0.01, 0.0]);
    assert_eq!(m[1].phases, [2]);
    assert_eq!(m[1].variables, ["pmass"]);
    // No monitor_name: MFiX's monitor_NNN.
    assert_eq!(m[2].name, "monitor_003");
    assert_eq!(m[2].kind, MonitorKind::Average);
    assert_eq!(m[2].variables, ["vel_z"]);
    assert!(t.notes.iter().any(|n| n.contains("monitor 1 ('InBox')")));
    // Every value survives the printed scene (--print-scene) read back.
    let text = t.scene_toml().unwrap();
    let back = polydem_scene::Scene::parse(&text, &fixture("")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(back.file().monitors, t.scene.monitors);
    assert_eq!(back.file().outlets, t.scene.outlets);
}

/// Collects monitor samples: (index, time, values).
#[derive(Default)]
struct Samples(Vec<(usize, f64, Vec<f64>)>);

impl Observer for Samples {
    fn on_frame(&mut self, _f: &FrameView<'_>) -> Result<(), ObserverError> {
        Ok(())
    }
    fn on_monitor(&mut self, m: &MonitorSample<'_>) -> Result<(), ObserverError> {
        self.0.push((m.index, m.time, m.values.to_vec()));
        Ok(())
    }
}

#[test]
fn the_drain_deck_empties_and_its_monitors_account_for_what_left() {
    let t = load(&fixture("drain_box.mfx")).unwrap();
    let scene = t.to_scene().unwrap();
    let mut run = scene.build(None).unwrap();
    let n0 = run.solver().len();
    assert_eq!(n0, 70);
    let mut obs = Samples::default();
    let out = run.run_to(0.1, &mut obs, &mut |_| true).unwrap();
    // Free fall from at most 20 mm takes 64 ms: everything has left by 0.1 s.
    assert_eq!(run.solver().len(), 0);
    let (name, st) = &out.outlets[0];
    assert_eq!(name, "BC 1 PO");
    assert_eq!(st.count, [40, 30]);
    let pi6 = std::f64::consts::PI / 6.0;
    let mass2: f64 = 30.0 * 1500.0 * pi6 * 1.2e-3_f64.powi(3);
    assert!((st.mass[1] - mass2).abs() < 1e-12 * mass2);
    // Monitor 1 at t = 0 counts all 70 and their mass; at the end nothing.
    let m1: Vec<&(usize, f64, Vec<f64>)> = obs.0.iter().filter(|s| s.0 == 0).collect();
    assert_eq!(m1[0].1, 0.0);
    assert_eq!(m1[0].2[1], 70.0);
    assert!((m1[0].2[0] - (st.mass[0] + st.mass[1])).abs() < 1e-12 * m1[0].2[0]);
    assert_eq!(m1.last().unwrap().2, [0.0, 0.0]);
    // ~100 samples at 1 ms.
    assert!((100..=102).contains(&m1.len()), "{}", m1.len());
    // Monitor 2 (108, phase 2) on the outlet plane z = 0 (below it nothing is left, so only
    // the side above counts, as MFiX's rule intends at an outflow): the time integral of the
    // mass flow is the mass of phase 2 that left, all of it. Each particle crossing at speed
    // v adds m·v/(2r) during the 2r/v it spends in the slab r…3r above the plane, m in all;
    // the trapezoid over 0.2 ms samples (a crossing lasts ≥ 0.6 ms at the ≤ 2 m/s reached
    // here) and the speed changing in the slab leave a few per cent: 8 % tolerance.
    let m2: Vec<&(usize, f64, Vec<f64>)> = obs.0.iter().filter(|s| s.0 == 1).collect();
    let integral: f64 = m2
        .windows(2)
        .map(|w| 0.5 * (w[0].2[0] + w[1].2[0]) * (w[1].1 - w[0].1))
        .sum();
    assert!(integral < 0.0, "downwards is negative");
    assert!(
        (-integral - mass2).abs() < 0.08 * mass2,
        "∫W dt = {integral:e} kg, phase 2 mass {mass2:e} kg"
    );
    // Monitor 3 (104): the mean v_z is negative while particles fall, NaN once none is left.
    let m3: Vec<&(usize, f64, Vec<f64>)> = obs.0.iter().filter(|s| s.0 == 2).collect();
    assert!(m3[4].2[0] < 0.0);
    assert!(m3.last().unwrap().2[0].is_nan());
}

#[test]
fn outlet_and_monitor_forms_polydem_cannot_run_are_refused_by_name() {
    let base = fixture_text();
    // A PO on part of a face.
    refused(
        deck(&base.replace("bc_x_e(1) = 0.01", "bc_x_e(1) = 0.005")),
        &["bc_type(1) = 'PO'", "part of the domain face z_min"],
    );
    // A PO inside the domain.
    refused(
        deck(&base.replace(
            "bc_z_b(1) = 0.0 bc_z_t(1) = 0.0",
            "bc_z_b(1) = 0.01 bc_z_t(1) = 0.01",
        )),
        &["bc_type(1) = 'PO'", "domain face"],
    );
    // A PO on a face a wall BC also claims.
    refused(
        deck(&format!(
            "{base}\nbc_type(2) = 'NSW'\nbc_x_w(2) = 0 bc_x_e(2) = 0.01 bc_y_s(2) = 0 bc_y_n(2) = 0.01 bc_z_b(2) = 0 bc_z_t(2) = 0\n"
        )),
        &["BC 1 PO opens the domain face z_min that BC 2 NSW also claims"],
    );
    // A cell-field monitor.
    refused(
        deck(&base.replace("monitor_type(1) = 101", "monitor_type(1) = 1")),
        &["monitor_type(1) = 1", "types 101–110"],
    );
    // Fluid and unsupported particle variables, by name.
    refused(
        deck(&format!("{base}\nmonitor_ep_g(1) = .T.\n")),
        &["monitor_ep_g(1)", "Eulerian fields"],
    );
    refused(
        deck(&format!("{base}\nmonitor_t_p(1) = .T.\n")),
        &["monitor_t_p(1)", "energy equation"],
    );
    // A monitor with no variable, or no interval.
    refused(
        deck(&base.replace("monitor_vel_z(3) = .T.", "")),
        &["monitor_type(3)", "selects no variable"],
    );
    refused(
        deck(&base.replace("monitor_dt(2) = 0.0002", "")),
        &["monitor_dt(2)", "required"],
    );
    // A flow monitor whose region is not a plane: the scene's check names the monitor.
    let t = deck(&base.replace("monitor_z_t(2) = 0.0", "monitor_z_t(2) = 0.004")).unwrap();
    let e = t.to_scene().unwrap_err().to_string();
    assert!(e.contains("monitor[2].box") && e.contains("108"), "{e}");
}
