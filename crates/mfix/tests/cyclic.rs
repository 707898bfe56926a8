//! MFiX cyclic axes: `cyclic_x/y/z` become the scene's periodic axes (no walls on those
//! faces), a run of such a deck carries particles across the faces, and the forms polydem
//! cannot run are refused by name. The deck is our own (not an MFiX tutorial).

mod common;
use common::*;

use polydem_scene::schema::Axis;

/// A 12 mm × 12 mm × 20 mm box, cyclic in x and y, two phases seeded in its lower half with
/// a granular temperature, so they move across the cyclic faces while they settle.
const DECK: &str = "
description = 'A box cyclic in x and y'
units = 'SI'
tstop = 0.02
ro_g0 = 0.0
momentum_x_eq(0) = .F.  momentum_y_eq(0) = .F.  momentum_z_eq(0) = .F.
gravity_x = 0.0 gravity_y = 0.0 gravity_z = -9.81
x_min = 0.0  x_max = 0.012
y_min = 0.0  y_max = 0.012
z_min = 0.0  z_max = 0.02
cyclic_x = .T.
cyclic_y = .T.
mmax = 2
solids_model(1) = 'DEM' 'DEM'
d_p0(1) = 1.0e-3 1.2e-3
ro_s0(1) = 2500.0 1500.0
kn = 500 kn_w = 500
mew = 0.2 mew_w = 0.2
des_en_input(1) = 0.7 0.7 0.7
des_en_wall_input(1) = 0.7 0.7
gener_part_config = .T.
ic_x_w(1) = 0.0 ic_x_e(1) = 0.012
ic_y_s(1) = 0.0 ic_y_n(1) = 0.012
ic_z_b(1) = 0.0 ic_z_t(1) = 0.01
ic_ep_g(1) = 0.9
ic_des_np(1,1) = 60
ic_des_np(1,2) = 40
ic_theta_m(1,1) = 4.0e-3
ic_theta_m(1,2) = 4.0e-3
";

#[test]
fn cyclic_axes_become_periodic_and_their_faces_are_not_walls() {
    let t = deck(DECK).unwrap();
    let s = &t.scene;
    assert_eq!(s.domain.periodic, [Axis::X, Axis::Y]);
    // Only the z faces stay walls.
    assert_eq!(s.geometry.planes.len(), 2);
    assert!(s.geometry.planes.iter().all(|p| p.normal[2] != 0.0));
    assert!(t.notes.iter().any(|n| n.contains("cyclic x, y")));
    // The printed scene reads back with the same axes.
    let text = t.scene_toml().unwrap();
    assert!(text.contains("periodic = [\"x\", \"y\"]"), "{text}");
}

#[test]
fn a_cyclic_deck_runs_with_particles_crossing_the_faces() {
    // 100 spheres (1 and 1.2 mm) with a granular temperature of 4e-3 m²/s² (rms speed
    // 6.3 cm/s per component): in 20 ms many cross a 12 mm period; none is lost.
    let scene = deck(DECK).unwrap().to_scene().unwrap();
    let mut run = scene.build(None).unwrap();
    assert_eq!(run.solver().len(), 100);
    run.run_to(0.02, &mut (), &mut |_| true).unwrap();
    let s = run.solver();
    assert_eq!(s.len(), 100);
    assert!(s.wraps() > 5, "only {} crossings", s.wraps());
    for p in s.positions() {
        assert!((-2e-3..0.014).contains(&p.x) && (-2e-3..0.014).contains(&p.y));
        assert!(p.z > 0.0);
    }
}

#[test]
fn cyclic_forms_polydem_cannot_run_are_refused_by_name() {
    // A pressure-driven cyclic axis drives the gas.
    refused(
        deck(&DECK.replace("cyclic_x = .T.", "cyclic_x_pd = .T.")),
        &["cyclic_x_pd", "drives the gas"],
    );
    // A BC on a cyclic face.
    let po = format!(
        "{DECK}\nbc_type(1) = 'PO'\nbc_x_w(1) = 0.0 bc_x_e(1) = 0.0\nbc_y_s(1) = 0.0 bc_y_n(1) = 0.012\nbc_z_b(1) = 0.0 bc_z_t(1) = 0.02\nbc_p_g(1) = 101325.0\n"
    );
    refused(deck(&po), &["cyclic_x", "x_min", "takes no BC"]);
    // Also when the PO does not act on the particles.
    refused(
        deck(&format!("{po}bc_po_apply_to_des(1) = .F.\n")),
        &["cyclic_x", "BC 1 PO", "x_min", "takes no BC"],
    );
}
