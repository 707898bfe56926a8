//! The progress bar on stderr (on a terminal, unless `-q`) and Ctrl-C, which stops the run
//! at the next chunk of steps with every output valid.

use std::io::IsTerminal as _;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context as _, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// The bar, and whether Ctrl-C asked the run to stop.
pub struct Bar {
    bar: ProgressBar,
    stop: Arc<AtomicBool>,
}

impl Bar {
    /// Catch Ctrl-C (serial runs only: on MPI ranks Ctrl-C ends them all, mpirun's default,
    /// since a rank that stopped alone at its own chunk would leave the others waiting) and
    /// draw a bar up to `end` s unless `quiet` or stderr is no terminal.
    pub fn start(quiet: bool, end: f64, ranks: usize) -> Result<Self> {
        let stop = Arc::new(AtomicBool::new(false));
        if ranks == 1 {
            let stop = Arc::clone(&stop);
            ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst))
                .context("installing the Ctrl-C handler")?;
        }
        let bar = if quiet || !std::io::stderr().is_terminal() {
            ProgressBar::hidden()
        } else {
            let b = ProgressBar::with_draw_target(
                Some((end * 1e6).round() as u64),
                ProgressDrawTarget::stderr(),
            );
            b.set_style(
                ProgressStyle::with_template("{bar:30} {msg} ETA {eta}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            b
        };
        Ok(Bar { bar, stop })
    }

    /// Show where the run stands; false once Ctrl-C asked it to stop.
    pub fn tick(&self, p: &polydem_scene::Progress) -> bool {
        self.bar.set_position((p.time * 1e6).round() as u64);
        let sps = if p.wall_seconds > 0.0 {
            p.steps as f64 / p.wall_seconds
        } else {
            0.0
        };
        self.bar.set_message(format!(
            "t = {:.4} / {} s, {} particles, {:.0} steps/s",
            p.time, p.end, p.particles, sps
        ));
        !self.stop.load(Ordering::SeqCst)
    }

    /// Clear the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
