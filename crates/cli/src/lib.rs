//! Command-line plumbing shared by `psd-sample`, `seed-lattice` and `dem-run`.
//!
//! - [`PsdArgs`]: the distribution flags (`--mean --stdev --min --max --d --file --basis`),
//!   the same in every binary, turned into a [`PsdSpec`].
//! - [`main_with`]: runs a binary's `run()` and maps its outcome to the documented exit
//!   codes: 0 ok (also when a downstream reader closed the pipe), 1 runtime or input-data
//!   error, 2 usage error. Errors print as `<bin>: error: <context chain>` on stderr.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, ValueEnum};
use polydem_psd::{Basis, PsdSpec, SpecKind};

/// A usage error (exit code 2), raised after clap's own parsing, e.g. a missing flag that
/// depends on another flag's value.
#[derive(Debug)]
pub struct UsageError(pub String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// Shorthand to return a usage error.
pub fn usage(msg: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(UsageError(msg.into()))
}

/// Distribution families selectable on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DistKind {
    /// Normal (mean, stdev, optional min/max; defaults mean ∓ 3·stdev).
    Normal,
    /// Log-normal by physical mean and stdev (defaults exp(μ ∓ 3σ)).
    Lognormal,
    /// Every particle the same diameter (--d).
    Mono,
    /// Uniform in diameter on [min, max].
    Uniform,
    /// An MFiX custom PSD file (--file).
    Custom,
}

/// Distribution flags, shared by every binary.
#[derive(Debug, Clone, Default, Args)]
pub struct PsdArgs {
    /// Mean diameter, m (normal, lognormal: the physical mean).
    #[arg(long)]
    pub mean: Option<f64>,
    /// Standard deviation of the diameter, m (normal, lognormal: physical).
    #[arg(long)]
    pub stdev: Option<f64>,
    /// Smallest diameter, m (truncation: values outside are redrawn, never clipped).
    #[arg(long)]
    pub min: Option<f64>,
    /// Largest diameter, m.
    #[arg(long)]
    pub max: Option<f64>,
    /// Diameter of a monodisperse PSD, m.
    #[arg(long = "d")]
    pub d: Option<f64>,
    /// MFiX custom PSD file (`51, 1` / `CDF` / header / rows).
    #[arg(long)]
    pub file: Option<PathBuf>,
    /// Basis of the given fractions: number (MFiX's) or mass (converted to number).
    #[arg(long, default_value = "number", value_parser = parse_basis)]
    pub basis: Basis,
}

fn parse_basis(s: &str) -> Result<Basis, String> {
    s.parse()
}

impl PsdArgs {
    /// The spec for family `kind`, or a usage error naming the missing or stray flag.
    pub fn spec(&self, kind: DistKind) -> anyhow::Result<PsdSpec> {
        let need = |v: Option<f64>, flag: &str| {
            v.ok_or_else(|| {
                usage(format!("--{flag} is required for a {kind:?} distribution").to_lowercase())
            })
        };
        let stray = |present: bool, flag: &str| -> anyhow::Result<()> {
            if present {
                Err(usage(format!(
                    "--{flag} does not apply to a {} distribution",
                    format!("{kind:?}").to_lowercase()
                )))
            } else {
                Ok(())
            }
        };
        let k = match kind {
            DistKind::Normal | DistKind::Lognormal => {
                stray(self.d.is_some(), "d")?;
                stray(self.file.is_some(), "file")?;
                let (mean, stdev) = (need(self.mean, "mean")?, need(self.stdev, "stdev")?);
                let (min, max) = (self.min, self.max);
                if kind == DistKind::Normal {
                    SpecKind::Normal {
                        mean,
                        stdev,
                        min,
                        max,
                    }
                } else {
                    SpecKind::LogNormal {
                        mean,
                        stdev,
                        min,
                        max,
                    }
                }
            }
            DistKind::Mono => {
                for (p, f) in [
                    (self.mean.is_some(), "mean"),
                    (self.stdev.is_some(), "stdev"),
                    (self.min.is_some(), "min"),
                    (self.max.is_some(), "max"),
                    (self.file.is_some(), "file"),
                ] {
                    stray(p, f)?;
                }
                SpecKind::Mono {
                    d: need(self.d, "d")?,
                }
            }
            DistKind::Uniform => {
                for (p, f) in [
                    (self.mean.is_some(), "mean"),
                    (self.stdev.is_some(), "stdev"),
                    (self.d.is_some(), "d"),
                    (self.file.is_some(), "file"),
                ] {
                    stray(p, f)?;
                }
                SpecKind::Uniform {
                    min: need(self.min, "min")?,
                    max: need(self.max, "max")?,
                }
            }
            DistKind::Custom => {
                for (p, f) in [
                    (self.mean.is_some(), "mean"),
                    (self.stdev.is_some(), "stdev"),
                    (self.d.is_some(), "d"),
                    (self.min.is_some(), "min"),
                    (self.max.is_some(), "max"),
                ] {
                    stray(p, f)?;
                }
                let file = self
                    .file
                    .clone()
                    .ok_or_else(|| usage("--file is required for a custom distribution"))?;
                SpecKind::Custom { file }
            }
        };
        Ok(PsdSpec {
            kind: k,
            basis: self.basis,
        })
    }
}

/// True when `err` (or any cause) is a broken pipe: the reader downstream has gone.
pub fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// An error and its causes as one line, `outer: cause: …`, outermost first. Each cause
/// appears once by construction: the libraries' errors print the error they wrap in their
/// own message (`cannot read scene X: No such file or directory`) and do not return it as
/// their `source`, so the chain holds only the binary's context and the library error.
pub fn error_line(err: &anyhow::Error) -> String {
    let causes: Vec<String> = err.chain().map(ToString::to_string).collect();
    causes.join(": ")
}

/// Run a binary's body and map the result to the exit code (0 ok or broken pipe, 1 error,
/// 2 usage error), printing errors to stderr as [`error_line`].
pub fn main_with(bin: &str, run: impl FnOnce() -> anyhow::Result<()>) -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{bin}: error: {}", error_line(&e));
            if e.chain().any(|c| c.downcast_ref::<UsageError>().is_some()) {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_from_flags() {
        let a = PsdArgs {
            mean: Some(2e-3),
            stdev: Some(2e-4),
            min: Some(1e-3),
            max: Some(3e-3),
            ..Default::default()
        };
        assert_eq!(
            a.spec(DistKind::Normal).unwrap().to_string(),
            "normal:mean=0.002,stdev=0.0002,min=0.001,max=0.003"
        );
        let e = PsdArgs {
            mean: Some(2e-3),
            ..Default::default()
        }
        .spec(DistKind::Normal)
        .unwrap_err();
        assert!(e.to_string().contains("--stdev is required"), "{e}");
        assert!(e.downcast_ref::<UsageError>().is_some());
        let e = PsdArgs {
            d: Some(1e-3),
            mean: Some(1.0),
            ..Default::default()
        }
        .spec(DistKind::Mono)
        .unwrap_err();
        assert!(e.to_string().contains("--mean does not apply"), "{e}");
    }

    #[test]
    fn each_cause_is_printed_once() {
        // As the libraries' errors: the wrapped error in the message, not chained.
        #[derive(Debug, thiserror::Error)]
        #[error("cannot read scene {path}: {err}")]
        struct Read {
            path: String,
            err: std::io::Error,
        }
        let io = std::io::Error::from_raw_os_error(2);
        let os = io.to_string();
        let e = anyhow::Error::new(Read {
            path: "/nonexistent.toml".into(),
            err: io,
        });
        let line = error_line(&e);
        assert_eq!(line, format!("cannot read scene /nonexistent.toml: {os}"));
        assert_eq!(line.matches(&os).count(), 1, "{line}");
        // Causes not already in the message are kept, outermost first.
        let e = anyhow::Error::new(std::io::Error::from_raw_os_error(2)).context("opening x.csv");
        assert_eq!(error_line(&e), format!("opening x.csv: {os}"));
    }

    #[test]
    fn broken_pipe_is_detected_through_context() {
        let e = anyhow::Error::new(std::io::Error::from(std::io::ErrorKind::BrokenPipe))
            .context("writing stdout");
        assert!(is_broken_pipe(&e));
        assert!(!is_broken_pipe(&anyhow::anyhow!("other")));
    }
}
