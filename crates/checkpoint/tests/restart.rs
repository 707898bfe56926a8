//! A run restored from a checkpoint continues bit for bit; refused files are named.
//!
//! The tutorial scene (our own `data/scenes/hopper_mass_inflow.toml`: a 3 981-particle bed,
//! the inlet injecting from t = 0) cut to 0.03 s: particles settle into contact (pair and
//! wall springs, rotation), the inlet draws from both its streams, the spatial sort and the
//! neighbour list rebuild many times.

use std::path::{Path, PathBuf};

use polydem_checkpoint::{Checkpoint, CheckpointError, Outputs, decode, encode, scene_hash};
use polydem_core::ParticleTable;
use polydem_core::observer::{FrameView, Observer, ObserverError};
use polydem_record::observer::frame_table;
use polydem_scene::{Run, Scene};

const END: f64 = 0.03;

fn scene(threads: usize, seed: Option<u64>) -> Scene {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/scenes/hopper_mass_inflow.toml");
    let mut s = Scene::load(&p).unwrap();
    s.set_run(Some(END), Some(threads), seed).unwrap();
    s
}

/// Every frame's particles as CSV bytes.
#[derive(Default)]
struct Frames(Vec<Vec<u8>>);

impl Observer for Frames {
    fn on_frame(&mut self, f: &FrameView<'_>) -> Result<(), ObserverError> {
        let mut b = Vec::new();
        frame_table(f).write_csv(&mut b).unwrap();
        self.0.push(b);
        Ok(())
    }
}

fn csv(t: &ParticleTable) -> Vec<u8> {
    let mut b = Vec::new();
    t.write_csv(&mut b).unwrap();
    b
}

/// Run to END with checkpoints every `every` s; the encoded checkpoints, the frames and the
/// final particles.
fn run(run: &mut Run, every: Option<f64>, hash: &[u8; 32]) -> (Vec<Vec<u8>>, Frames, Vec<u8>) {
    run.set_checkpoint_interval(every).unwrap();
    let (mut cks, mut frames) = (Vec::new(), Frames::default());
    loop {
        let o = run.run_to(END, &mut frames, &mut |_| true).unwrap();
        if !o.checkpoint_due {
            break;
        }
        cks.push(encode(
            hash,
            &Checkpoint {
                run: run.capture_state(),
                outputs: Outputs::default(),
            },
        ));
    }
    (cks, frames, csv(&run.solver().particles()))
}

#[test]
fn a_restored_run_continues_bit_for_bit_on_any_thread_count() {
    let s = scene(1, None);
    let hash = scene_hash(&s).unwrap();
    let (_, plain_frames, plain) = run(&mut s.build(None).unwrap(), None, &hash);
    let (cks, frames, last) = run(&mut s.build(None).unwrap(), Some(0.007), &hash);
    assert_eq!(cks.len(), 4, "checkpoints at 0.007, 0.014, 0.021, 0.028 s");
    // Checkpoints change nothing.
    assert_eq!(last, plain);
    assert_eq!(frames.0, plain_frames.0);
    let path = PathBuf::from("ck.bin");
    for (k, bytes) in cks.iter().enumerate() {
        let threads = 1 + k % 2;
        let s2 = scene(threads, None);
        assert_eq!(
            scene_hash(&s2).unwrap(),
            hash,
            "threads do not change the hash"
        );
        let ck = decode(&path, bytes, &hash).unwrap();
        let t_ck = ck.run.solver.time;
        let done = ck.run.frames as usize;
        let mut r = s2.build(None).unwrap();
        r.restore_state(ck.run).unwrap();
        assert_eq!(r.solver().time(), t_ck);
        let (_, rest, end) = run(&mut r, None, &hash);
        assert_eq!(
            end, plain,
            "restart from checkpoint {k} (t = {t_ck} s) on {threads} threads"
        );
        assert_eq!(
            rest.0[..],
            plain_frames.0[done..],
            "frames after checkpoint {k}"
        );
    }
}

#[test]
fn truncated_corrupted_and_foreign_checkpoints_are_refused_by_name() {
    let s = scene(1, None);
    let hash = scene_hash(&s).unwrap();
    let mut r = s.build(None).unwrap();
    r.run_to(0.002, &mut (), &mut |_| true).unwrap();
    let bytes = encode(
        &hash,
        &Checkpoint {
            run: r.capture_state(),
            outputs: Outputs::default(),
        },
    );
    let path = Path::new("runs/ck.bin");
    assert!(decode(path, &bytes, &hash).is_ok());
    let name = |e: CheckpointError| {
        let m = e.to_string();
        assert!(m.contains("runs/ck.bin"), "{m}");
        m
    };
    // Truncated anywhere: by one byte, inside the payload, inside the header.
    for cut in [bytes.len() - 1, bytes.len() / 2, 30] {
        let e = decode(path, &bytes[..cut], &hash).unwrap_err();
        assert!(matches!(e, CheckpointError::Length { .. }), "{e}");
        assert!(name(e).contains("truncated"));
    }
    // A flipped bit in the payload, in the stored checksum, in the scene hash.
    for at in [bytes.len() / 3, bytes.len() - 2, 20] {
        let mut b = bytes.clone();
        b[at] ^= 0x10;
        let e = decode(path, &b, &hash).unwrap_err();
        assert!(
            matches!(e, CheckpointError::Checksum { .. }),
            "byte {at}: {e}"
        );
        assert!(name(e).contains("corrupted"));
    }
    let mut b = bytes.clone();
    b[0] = b'X';
    assert!(matches!(
        decode(path, &b, &hash),
        Err(CheckpointError::NotACheckpoint { .. })
    ));
    let mut b = bytes.clone();
    b[8] = 9;
    let e = decode(path, &b, &hash).unwrap_err();
    assert!(
        matches!(e, CheckpointError::Version { found: 9, .. }),
        "{e}"
    );
    // Another scene: another seed is another run.
    let other = scene_hash(&scene(1, Some(12345))).unwrap();
    assert_ne!(other, hash);
    let e = decode(path, &bytes, &other).unwrap_err();
    assert!(matches!(e, CheckpointError::OtherScene { .. }), "{e}");
    assert!(name(e).contains("another scene"));
}
