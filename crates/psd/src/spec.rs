//! A distribution written as one line of text, shared by the binaries, scene files and the
//! analysis checker: `normal:mean=2e-3,stdev=2e-4,min=1e-3,max=3e-3`.
//!
//! Kinds and keys (SI units, metres):
//! - `mono:d=…`
//! - `normal:mean=…,stdev=…[,min=…][,max=…]` (defaults mean ∓ 3·stdev)
//! - `lognormal:mean=…,stdev=…[,min=…][,max=…]` (physical mean and stdev; defaults exp(μ ∓ 3σ))
//! - `uniform:min=…,max=…`
//! - `custom:file=PATH` (an MFiX custom PSD file)
//!
//! Any kind takes `basis=mass` when its fractions are by mass; the built [`Psd`] is then
//! converted to the number basis ([`crate::basis::mass_to_number`]).

use std::fmt;
use std::path::PathBuf;

use crate::basis::{Basis, mass_to_number};
use crate::dist::Psd;
use crate::error::PsdError;
use crate::mfix::{PsdFileName, read_custom};

/// The family and its user parameters.
#[derive(Debug, Clone, PartialEq)]
pub enum SpecKind {
    /// Monodisperse.
    Mono {
        /// Diameter, m.
        d: f64,
    },
    /// Normal.
    Normal {
        /// Mean, m.
        mean: f64,
        /// Standard deviation, m.
        stdev: f64,
        /// Lower bound, m.
        min: Option<f64>,
        /// Upper bound, m.
        max: Option<f64>,
    },
    /// Log-normal by physical mean and standard deviation.
    LogNormal {
        /// Mean, m.
        mean: f64,
        /// Standard deviation, m.
        stdev: f64,
        /// Lower bound, m.
        min: Option<f64>,
        /// Upper bound, m.
        max: Option<f64>,
    },
    /// Uniform in diameter.
    Uniform {
        /// Lower bound, m.
        min: f64,
        /// Upper bound, m.
        max: f64,
    },
    /// An MFiX custom PSD file.
    Custom {
        /// Path to the file.
        file: PathBuf,
    },
}

/// A distribution as the user specified it.
#[derive(Debug, Clone, PartialEq)]
pub struct PsdSpec {
    /// Family and parameters.
    pub kind: SpecKind,
    /// Basis of the given fractions.
    pub basis: Basis,
}

impl PsdSpec {
    /// Build the (number-basis) distribution.
    pub fn build(&self) -> Result<Psd, PsdError> {
        let psd = match &self.kind {
            SpecKind::Mono { d } => Psd::mono(*d)?,
            SpecKind::Normal {
                mean,
                stdev,
                min,
                max,
            } => Psd::normal(*mean, *stdev, *min, *max)?,
            SpecKind::LogNormal {
                mean,
                stdev,
                min,
                max,
            } => Psd::lognormal(*mean, *stdev, *min, *max)?,
            SpecKind::Uniform { min, max } => Psd::uniform(*min, *max)?,
            SpecKind::Custom { file } => Psd::tabulated(read_custom(file)?.table)?,
        };
        match self.basis {
            Basis::Number => Ok(psd),
            Basis::Mass => mass_to_number(&psd),
        }
    }

    /// Parse the one-line form.
    pub fn parse(spec: &str) -> Result<Self, PsdError> {
        let bad = |why: String| PsdError::BadSpec {
            spec: spec.to_owned(),
            why,
        };
        let (kind, rest) = spec.split_once(':').unwrap_or((spec, ""));
        let mut pairs: Vec<(String, String)> = Vec::new();
        for item in rest.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (k, v) = item
                .split_once('=')
                .ok_or_else(|| bad(format!("{item:?} is not key=value")))?;
            let k = k.trim().to_ascii_lowercase();
            if pairs.iter().any(|(q, _)| *q == k) {
                return Err(bad(format!("key {k:?} given twice")));
            }
            pairs.push((k, v.trim().to_owned()));
        }
        let mut take = |key: &str| -> Option<String> {
            let i = pairs.iter().position(|(k, _)| k == key)?;
            Some(pairs.remove(i).1)
        };
        let basis = match take("basis") {
            Some(b) => b.parse::<Basis>().map_err(bad)?,
            None => Basis::Number,
        };
        let num = |key: &str, v: Option<String>| -> Result<Option<f64>, PsdError> {
            v.map(|s| {
                s.parse::<f64>().map_err(|_| PsdError::BadSpec {
                    spec: spec.to_owned(),
                    why: format!("{key}={s:?} is not a number"),
                })
            })
            .transpose()
        };
        let need = |key: &str, v: Option<f64>| -> Result<f64, PsdError> {
            v.ok_or_else(|| PsdError::BadSpec {
                spec: spec.to_owned(),
                why: format!("missing {key}="),
            })
        };
        let kind = match kind.trim().to_ascii_lowercase().as_str() {
            "mono" => SpecKind::Mono {
                d: need("d", num("d", take("d"))?)?,
            },
            "normal" | "lognormal" | "log_normal" => {
                let mean = need("mean", num("mean", take("mean"))?)?;
                let stdev = need("stdev", num("stdev", take("stdev"))?)?;
                let min = num("min", take("min"))?;
                let max = num("max", take("max"))?;
                if kind.trim().eq_ignore_ascii_case("normal") {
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
            "uniform" => SpecKind::Uniform {
                min: need("min", num("min", take("min"))?)?,
                max: need("max", num("max", take("max"))?)?,
            },
            "custom" => SpecKind::Custom {
                file: PathBuf::from(take("file").ok_or_else(|| bad("missing file=".into()))?),
            },
            other => {
                return Err(bad(format!(
                    "unknown kind {other:?} (mono, normal, lognormal, uniform, custom)"
                )));
            }
        };
        if let Some((k, _)) = pairs.first() {
            return Err(bad(format!("unknown key {k:?} for this kind")));
        }
        Ok(PsdSpec { kind, basis })
    }

    /// The MFiX keywords that express this PSD for IC/BC `id` and phase `m`, with `prefix`
    /// "IC" or "BC". Mass-basis specs have no MFiX keyword: they are listed as CUSTOM with
    /// the file name to export the converted table to.
    pub fn mfix_keywords(&self, prefix: &str, id: u32, m: u32) -> Vec<String> {
        let p = prefix;
        let f = |v: f64| crate::fmt_real(v);
        let mut kw = Vec::new();
        let custom_name = || {
            let region = if p.eq_ignore_ascii_case("BC") {
                crate::mfix::Region::Bc
            } else {
                crate::mfix::Region::Ic
            };
            PsdFileName::new(region, id, m)
                .map(|n| n.to_string())
                .unwrap_or_default()
        };
        if self.basis == Basis::Mass {
            kw.push(format!("{p}_PSD_TYPE({id},{m}) = 'CUSTOM'"));
            kw.push(format!(
                "! by mass: export the number-basis table with `psd-sample convert` to {}",
                custom_name()
            ));
            return kw;
        }
        match &self.kind {
            SpecKind::Mono { d } => {
                kw.push(format!("{p}_PSD_TYPE({id},{m}) = 'MONO'"));
                kw.push(format!("D_P0({m}) = {}", f(*d)));
            }
            SpecKind::Normal {
                mean,
                stdev,
                min,
                max,
            }
            | SpecKind::LogNormal {
                mean,
                stdev,
                min,
                max,
            } => {
                let t = if matches!(self.kind, SpecKind::Normal { .. }) {
                    "NORMAL"
                } else {
                    "LOG_NORMAL"
                };
                kw.push(format!("{p}_PSD_TYPE({id},{m}) = '{t}'"));
                kw.push(format!("{p}_PSD_MEAN_DP({id},{m}) = {}", f(*mean)));
                kw.push(format!("{p}_PSD_STDEV({id},{m}) = {}", f(*stdev)));
                if let Some(v) = min {
                    kw.push(format!("{p}_PSD_MIN_DP({id},{m}) = {}", f(*v)));
                }
                if let Some(v) = max {
                    kw.push(format!("{p}_PSD_MAX_DP({id},{m}) = {}", f(*v)));
                }
            }
            SpecKind::Uniform { min, max } => {
                kw.push(format!("{p}_PSD_TYPE({id},{m}) = 'UNIFORM'   ! undocumented in MFiX, accepted by its sampler"));
                kw.push(format!("{p}_PSD_MIN_DP({id},{m}) = {}", f(*min)));
                kw.push(format!("{p}_PSD_MAX_DP({id},{m}) = {}", f(*max)));
            }
            SpecKind::Custom { .. } => {
                kw.push(format!(
                    "{p}_PSD_TYPE({id},{m}) = 'CUSTOM'   ! file {}",
                    custom_name()
                ));
            }
        }
        kw
    }
}

impl fmt::Display for PsdSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = crate::fmt_real;
        let opt =
            |k: &str, v: &Option<f64>| v.map(|v| format!(",{k}={}", r(v))).unwrap_or_default();
        match &self.kind {
            SpecKind::Mono { d } => write!(f, "mono:d={}", r(*d))?,
            SpecKind::Normal {
                mean,
                stdev,
                min,
                max,
            } => write!(
                f,
                "normal:mean={},stdev={}{}{}",
                r(*mean),
                r(*stdev),
                opt("min", min),
                opt("max", max)
            )?,
            SpecKind::LogNormal {
                mean,
                stdev,
                min,
                max,
            } => write!(
                f,
                "lognormal:mean={},stdev={}{}{}",
                r(*mean),
                r(*stdev),
                opt("min", min),
                opt("max", max)
            )?,
            SpecKind::Uniform { min, max } => write!(f, "uniform:min={},max={}", r(*min), r(*max))?,
            SpecKind::Custom { file } => write!(f, "custom:file={}", file.display())?,
        }
        if self.basis == Basis::Mass {
            write!(f, ",basis=mass")?;
        }
        Ok(())
    }
}
