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
use polydem_scene::{Run, RunState, Scene, SceneError};
use polydem_solver::{OutletStats, SolverError, SolverState};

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

/// Where a refused state names its field: the scene's own fields, or the solver's.
fn refused_field(e: &SceneError) -> Option<&str> {
    match e {
        SceneError::State { field, .. } | SceneError::Solver(SolverError::State { field, .. }) => {
            Some(field)
        }
        _ => None,
    }
}

/// A run state edited and resealed: the file's checks pass, the restore refuses it.
fn refused(s: &Scene, hash: &[u8; 32], state: RunState, field: &str) -> SceneError {
    let bytes = encode(
        hash,
        &Checkpoint {
            run: state,
            outputs: Outputs::default(),
        },
    );
    let ck = decode(Path::new("ck.bin"), &bytes, hash).expect("resealed: the file's checks pass");
    let mut r = s.build(None).unwrap();
    match r.restore_state(ck.run) {
        Err(e) => e,
        Ok(()) => panic!("{field}: an edited state is restored"),
    }
}

type Edit = (&'static str, Box<dyn Fn(&mut RunState)>);

#[test]
fn an_edited_and_resealed_state_is_refused_by_field_never_a_panic() {
    let s = scene(1, None);
    let hash = scene_hash(&s).unwrap();
    let mut r = s.build(None).unwrap();
    r.run_to(END, &mut (), &mut |_| true).unwrap();
    let good = r.capture_state();
    let sv = &good.solver;
    assert!(!sv.gathered && !sv.pair_j.is_empty() && !sv.wall_obj.is_empty());
    assert!(!good.inlets.is_empty());
    assert!(
        !sv.wall_springs.is_empty(),
        "particles on the walls by {END} s"
    );
    // Each edit: one kind of damage to one field, and the field the refusal must name.
    let sol = |f: fn(&mut SolverState)| -> Box<dyn Fn(&mut RunState)> {
        Box::new(move |st: &mut RunState| f(&mut st.solver))
    };
    let edits: Vec<Edit> = vec![
        ("pos[7]", sol(|s| s.pos[7][0] = f64::NAN)),
        ("pos[7]", sol(|s| s.pos[7][1] = 1e308)),
        ("x_build[3]", sol(|s| s.x_build[3][2] = f64::INFINITY)),
        ("vel[4]", sol(|s| s.vel[4][1] = f64::NAN)),
        ("omega[4]", sol(|s| s.omega[4][0] = f64::NEG_INFINITY)),
        ("force[1]", sol(|s| s.force[1][2] = f64::INFINITY)),
        ("torque[1]", sol(|s| s.torque[1][2] = f64::NAN)),
        ("diameter[5]", sol(|s| s.diameter[5] = -1e-3)),
        ("diameter[5]", sol(|s| s.diameter[5] = 0.0)),
        ("radius[5]", sol(|s| s.diameter[5] *= 2.0)),
        ("mass[2]", sol(|s| s.mass[2] *= 1.5)),
        ("inv_mass[2]", sol(|s| s.inv_mass[2] = 0.0)),
        ("inv_inertia[2]", sol(|s| s.inv_inertia[2] *= 0.5)),
        ("phase[0]", sol(|s| s.phase[0] = 9)),
        ("phase[0]", sol(|s| s.phase[0] = 0)),
        ("id[1]", sol(|s| s.id[1] = s.id[0])),
        ("half_skin[2]", sol(|s| s.half_skin[2] = f64::NAN)),
        ("kin[0]", sol(|s| s.kin_v[0][0] = f64::NAN)),
        ("kp[3]", sol(|s| s.kp[3][3] = f64::INFINITY)),
        ("kp", sol(|s| s.kp.push([0.0; 4]))),
        ("mass", sol(|s| _ = s.mass.pop())),
        ("pair_j[0]", sol(|s| s.pair_j[0] = u32::MAX - 22)),
        ("pair_i[0]", sol(|s| s.pair_i[0] ^= 1)),
        ("pair_i", sol(|s| _ = s.pair_i.pop())),
        ("pair_start", sol(|s| _ = s.pair_start.pop())),
        ("pair_start", sol(|s| s.pair_start[1] = u32::MAX)),
        ("pair_rev_start", sol(|s| s.pair_rev_start[0] = 1)),
        (
            "pair_rev_pos[1]",
            sol(|s| s.pair_rev_pos[1] = s.pair_rev_pos[0]),
        ),
        ("pair_rev_pos[0]", sol(|s| s.pair_rev_pos[0] = u32::MAX)),
        ("pair_xi[0]", sol(|s| s.pair_xi[0][1] = f64::NAN)),
        ("pair_roll", sol(|s| s.pair_roll.push([0.0; 3]))),
        ("pair_touch", sol(|s| s.pair_touch.push(1))),
        ("wall_obj[0]", sol(|s| s.wall_obj[0] = 99)),
        ("wall_tri[0]", sol(|s| s.wall_tri[0] = u32::MAX)),
        (
            "wall_start",
            sol(|s| *s.wall_start.last_mut().unwrap() += 1),
        ),
        ("wall_springs[0]", sol(|s| s.wall_springs[0].obj = 99)),
        (
            "wall_springs[0]",
            sol(|s| s.wall_springs[0].xi[0] = f64::NAN),
        ),
        ("wall_spring_start", sol(|s| s.wall_spring_start[0] = 1)),
        ("time", sol(|s| s.time = f64::NAN)),
        ("time", sol(|s| s.time = -1.0)),
        ("dt", sol(|s| s.dt *= 2.0)),
        ("dt", sol(|s| s.dt = 1e-300)),
        ("t_c", sol(|s| s.t_c = 0.0)),
        ("v_pred", sol(|s| s.v_pred = 1.0)),
        ("dt_sized_for", sol(|s| _ = s.dt_sized_for.pop())),
        ("dt_sized_for[0]", sol(|s| s.dt_sized_for[0] = -1.0)),
        ("hertz_v_ref", sol(|s| s.hertz_v_ref = f64::NAN)),
        ("guard_every", sol(|s| s.guard_every = 0)),
        ("skin", sol(|s| s.skin = f64::INFINITY)),
        ("v_max", sol(|s| s.v_max = f64::NAN)),
        ("energy_budget", sol(|s| s.energy_budget = f64::INFINITY)),
        ("wall_built_at", sol(|s| s.wall_built_at = s.time + 1.0)),
        ("last_sort", sol(|s| s.last_sort = Some(s.step + 1))),
        ("next_frame", sol(|s| s.next_frame = Some(f64::NAN))),
        (
            "outlets",
            sol(|s| {
                s.outlets.push(OutletStats {
                    count: vec![0],
                    mass: vec![0.0],
                    last: None,
                })
            }),
        ),
        ("next_id", Box::new(|s| s.next_id = 0)),
        ("next_frame", Box::new(|s| s.next_frame = Some(-1e300))),
        (
            "next_checkpoint",
            Box::new(|s| s.next_checkpoint = Some(f64::NAN)),
        ),
        ("wall_seconds", Box::new(|s| s.wall_seconds = f64::INFINITY)),
        ("inlets", Box::new(|s| _ = s.inlets.pop())),
        (
            "inlets[0].pending",
            Box::new(|s| s.inlets[0].0.pending = f64::NAN),
        ),
        (
            "inlets[0].owed",
            Box::new(|s| s.inlets[0].0.owed = f64::INFINITY),
        ),
        (
            "inlets[0].t_last",
            Box::new(|s| s.inlets[0].0.t_last = f64::NAN),
        ),
        ("monitors", Box::new(|s| s.monitors.0.push(0.0))),
    ];
    for (field, edit) in &edits {
        let mut st = good.clone();
        edit(&mut st);
        let e = refused(&s, &hash, st, field);
        assert_eq!(refused_field(&e), Some(*field), "{field}: {e}");
        assert!(e.to_string().contains(field), "{e}");
    }
    // The intact state still restores.
    let mut r2 = s.build(None).unwrap();
    r2.restore_state(good.clone()).unwrap();

    // The gathered form (each particle a record of words, as a run on several ranks writes
    // it): damaged records.
    let gathered = RunState {
        solver: r.solver().capture_gathered().unwrap(),
        ..good.clone()
    };
    let recs = record_offsets(&gathered.solver.particles);
    let with_pairs = recs
        .iter()
        .position(|&(at, len)| {
            let p = &gathered.solver.particles[at..at + len];
            p[HEAD_WORDS + p[22] as usize * WALL_WORDS + 10] > 0
        })
        .unwrap();
    let (w0, _) = recs[with_pairs];
    let word = |k: usize, w: usize| recs[k].0 + w;
    let pair0 = {
        let p = &gathered.solver.particles[w0..];
        HEAD_WORDS + p[22] as usize * WALL_WORDS + 11
    };
    type WordEdit<'a> = (String, Box<dyn Fn(&mut Vec<u64>) + 'a>);
    let cases: Vec<WordEdit<'_>> = vec![
        (
            "particles[0].diameter".into(),
            Box::new(move |p| p[word(0, 2)] = f64::NAN.to_bits()),
        ),
        (
            "particles[1].pos".into(),
            Box::new(move |p| p[word(1, 8)] = 1e308_f64.to_bits()),
        ),
        (
            "particles[2].phase".into(),
            Box::new(move |p| p[word(2, 1)] = 7),
        ),
        (
            "particles[3].pair_springs".into(),
            Box::new(move |p| p[word(3, 23)] = 1),
        ),
        (
            "particles[0].length".into(),
            Box::new(|p| p[0] = u64::MAX - 3),
        ),
        (
            format!("particles[{with_pairs}].pairs[0]"),
            Box::new(move |p| p[w0 + pair0 + 1] = 987_654_321),
        ),
    ];
    for (field, edit) in &cases {
        let mut st = gathered.clone();
        edit(&mut st.solver.particles);
        let e = refused(&s, &hash, st, field);
        assert_eq!(refused_field(&e), Some(field.as_str()), "{field}: {e}");
    }
    let mut r3 = s.build(None).unwrap();
    r3.restore_state(gathered).unwrap();
}

/// Words of a migration record before its wall springs (`migrate.rs`'s `HEAD`).
const HEAD_WORDS: usize = 24;
/// Words per wall spring of a record (`migrate.rs`'s `WALL_WORDS`: object, contact point,
/// tangential, rolling, JKR's formed flag).
const WALL_WORDS: usize = 11;

/// Each record of a gathered state's words: (first word, length).
fn record_offsets(w: &[u64]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut k = 0;
    while k < w.len() {
        let len = w[k] as usize;
        out.push((k + 1, len));
        k += 1 + len;
    }
    out
}

#[test]
fn random_bytes_of_a_resealed_payload_never_panic_the_restore_or_the_run() {
    let s = scene(1, None);
    let hash = scene_hash(&s).unwrap();
    let mut r = s.build(None).unwrap();
    r.run_to(0.004, &mut (), &mut |_| true).unwrap();
    let good = encode(
        &hash,
        &Checkpoint {
            run: r.capture_state(),
            outputs: Outputs::default(),
        },
    );
    let head = 52;
    let body = good.len() - 4;
    let mut rng = 0x9E37_79B9_7F4A_7C15_u64; // xorshift, fixed
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        rng
    };
    let (mut undecodable, mut refused, mut ran) = (0, 0, 0);
    for _ in 0..150 {
        let mut b = good.clone();
        // One to three bytes of the payload replaced, then resealed.
        for _ in 0..1 + next() % 3 {
            let at = head + (next() as usize) % (body - head);
            b[at] = next() as u8;
        }
        let crc = crc32fast::hash(&b[..body]);
        b[body..].copy_from_slice(&crc.to_le_bytes());
        let Ok(ck) = decode(Path::new("ck.bin"), &b, &hash) else {
            undecodable += 1;
            continue;
        };
        let t = ck.run.solver.time;
        let mut run = s.build(None).unwrap();
        match run.restore_state(ck.run) {
            Err(e) => {
                assert!(refused_field(&e).is_some(), "a typed refusal: {e}");
                refused += 1;
            }
            // What passes every check runs (or stops with an error): never a panic.
            Ok(()) => {
                let _ = run.run_to(t + 0.0005, &mut (), &mut |_| true);
                ran += 1;
            }
        }
    }
    assert!(refused > 0 && ran > 0, "{undecodable} {refused} {ran}");
}
