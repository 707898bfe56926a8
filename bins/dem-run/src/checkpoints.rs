//! Running to the end time with checkpoints: one whenever the cadence makes one due, and one
//! when Ctrl-C stops the run (between chunks of steps, so the state is one a run passes
//! through); what they cost is counted in a [`Tally`].

use std::path::Path;
use std::time::Instant;

use anyhow::Result;
use polydem_checkpoint::Checkpoint;
use polydem_output::OutputSet;
use polydem_scene::{Outcome, Progress, Run};

/// Where checkpoints go: the file, and the hash of the scene they belong to.
#[derive(Debug, Clone, Copy)]
pub struct Target<'a> {
    /// The checkpoint file (each one replaces the last, atomically).
    pub path: &'a Path,
    /// The scene hash.
    pub hash: &'a [u8; 32],
}

/// The checkpoints written in a run (on rank 0): how many, the bytes of the last one, and
/// the seconds spent on them in all (gathering the state, flushing, writing).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Tally {
    /// Checkpoints written.
    pub written: u64,
    /// Bytes of the last one.
    pub last_bytes: u64,
    /// Seconds spent on them.
    pub seconds: f64,
}

impl Tally {
    fn add(&mut self, bytes: u64, seconds: f64) {
        self.written += 1;
        self.last_bytes = bytes;
        self.seconds += seconds;
    }

    /// Seconds per checkpoint on average.
    pub fn mean_seconds(&self) -> f64 {
        self.seconds / self.written as f64
    }
}

/// Run `run` to `end` into `outputs`, writing a checkpoint to `target` (if any) when one is
/// due or Ctrl-C stopped the run (`tick` returned false). Every rank takes part in each
/// checkpoint; rank 0 writes the whole run's state. Returns the last outcome (or the first
/// error; the outputs are valid up to their last frame) and the checkpoints' tally.
pub fn run_to_end(
    run: &mut Run,
    end: f64,
    outputs: &mut OutputSet,
    target: Option<Target<'_>>,
    tick: &mut dyn FnMut(&Progress) -> bool,
) -> (Result<Outcome>, Tally) {
    let mut tally = Tally::default();
    let result = loop {
        match (run.run_to(end, outputs, tick), target) {
            (Ok(o), Some(t)) if o.checkpoint_due || o.interrupted => {
                let started = Instant::now();
                let Some(state) = run.capture_gathered() else {
                    if o.interrupted {
                        break Ok(o);
                    }
                    continue;
                };
                // Monitor scalars logged since the last frame are in the recording too.
                let at = match outputs.positions() {
                    Ok(at) => at,
                    Err(e) => break Err(e.into()),
                };
                let ck = Checkpoint {
                    run: state,
                    outputs: at,
                };
                match polydem_checkpoint::write(t.path, t.hash, &ck) {
                    Ok(n) => tally.add(n, started.elapsed().as_secs_f64()),
                    Err(e) => break Err(e.into()),
                }
                if o.interrupted {
                    break Ok(o);
                }
            }
            (r, _) => break r.map_err(anyhow::Error::new),
        }
    };
    (result, tally)
}
