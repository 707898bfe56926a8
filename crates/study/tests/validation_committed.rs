//! The peer scene is the silo scene but for what it says it changes. (The committed results
//! of scripts/validate_silo_vs_liggghts.sh and scripts/validate_beverloo.sh get their tests
//! here when those runs are committed: issue 26.)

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
