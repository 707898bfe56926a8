//! The output set: created, fed by a run, its positions for a checkpoint, continued from
//! them (what a killed run wrote after them cut off), and refusals of outputs a checkpoint
//! does not hold.

use std::path::{Path, PathBuf};

use polydem_checkpoint::Outputs;
use polydem_output::{OutputError, OutputPaths, OutputSet};
use polydem_scene::Scene;

const SCENE: &str = r#"
gravity = [0.0, 0.0, -9.81]
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.02, 0.02, 0.02]
[[geometry.plane]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
[[phase]]
id = 1
density = 2500.0
psd = "uniform:min=0.001,max=0.002"
[contact]
normal = "hooke"
[contact.particles]
kn = 1000.0
restitution = 0.5
[[init]]
phase = 1
count = 10
[[monitor]]
name = "bed"
kind = "average"
variables = ["vel_z"]
interval = 0.01
box = [0.0, 0.0, 0.0, 0.02, 0.02, 0.02]
[output]
frame_interval = 0.01
[run]
end_time = 0.03
"#;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("polydem-output-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn paths(d: &Path) -> OutputPaths {
    OutputPaths {
        rrd: None,
        hist: Some(d.join("hist.csv")),
        snapshots: Some(d.join("snaps")),
        vtk: Some(d.join("vtk")),
        monitors: Some(d.join("mon")),
    }
}

fn len(p: &Path) -> u64 {
    std::fs::metadata(p).unwrap().len()
}

#[test]
fn positions_say_where_each_output_stands_and_resume_continues_there() {
    let d = dir("resume");
    let scene = Scene::parse(SCENE, Path::new(".")).unwrap();
    let mut run = scene.build(None).unwrap();
    let mut set = OutputSet::create(&scene, &paths(&d)).unwrap();
    let out = run.run_to(0.02, &mut set, &mut |_| true).unwrap();
    let at = set.positions().unwrap();
    drop(set);
    assert_eq!(at.rrd, None);
    assert_eq!(at.hist_bytes, Some(len(&d.join("hist.csv"))));
    let (frames, index) = at.snapshots.unwrap();
    assert_eq!(frames, out.frames);
    assert_eq!(index, len(&d.join("snaps/frames.csv")));
    assert_eq!(at.vtk.as_ref().unwrap().len() as u64, out.frames);
    let mons = at.monitors.clone().unwrap();
    assert_eq!(mons.len(), 1);
    assert_eq!(mons[0].0, "bed.csv");
    assert_eq!(mons[0].1, len(&d.join("mon/bed.csv")));

    // A killed run wrote on after the checkpoint: continuing cuts that off.
    let hist = d.join("hist.csv");
    let mut text = std::fs::read(&hist).unwrap();
    text.extend_from_slice(b"written after the checkpoint\n");
    std::fs::write(&hist, &text).unwrap();
    let set = OutputSet::resume(&scene, &paths(&d), &at).unwrap();
    drop(set);
    assert_eq!(Some(len(&hist)), at.hist_bytes);
}

#[test]
fn an_output_the_checkpoint_lacks_is_refused_by_its_flag_in_order() {
    let d = dir("refuse");
    let scene = Scene::parse(SCENE, Path::new(".")).unwrap();
    let mut p = paths(&d);
    let e = OutputSet::resume(&scene, &p, &Outputs::default()).unwrap_err();
    assert!(
        matches!(e, OutputError::NotInCheckpoint { flag: "--hist" }),
        "{e:?}"
    );
    assert_eq!(
        e.to_string(),
        "--hist: the checkpoint was written by a run without --hist, so its earlier frames do not exist to continue"
    );
    p.hist = None;
    p.snapshots = None;
    let e = OutputSet::resume(&scene, &p, &Outputs::default()).unwrap_err();
    assert!(
        matches!(e, OutputError::NotInCheckpoint { flag: "--vtk" }),
        "{e:?}"
    );
    p.rrd = Some(d.join("run.rrd"));
    let e = OutputSet::resume(&scene, &p, &Outputs::default()).unwrap_err();
    assert!(
        matches!(e, OutputError::NotInCheckpoint { flag: "--rrd" }),
        "{e:?}"
    );
}

#[test]
fn a_file_that_cannot_be_created_is_named_with_its_cause() {
    let d = dir("create");
    std::fs::write(d.join("file"), b"").unwrap();
    let scene = Scene::parse(SCENE, Path::new(".")).unwrap();
    // A folder under a plain file cannot be made.
    let p = OutputPaths {
        snapshots: Some(d.join("file/snaps")),
        ..OutputPaths::default()
    };
    let e = OutputSet::create(&scene, &p).unwrap_err();
    assert!(matches!(e, OutputError::Create { .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        format!("creating {}", d.join("file/snaps").display())
    );
    assert!(std::error::Error::source(&e).is_some());
}
