//! Particle-size distributions: the IC/BC PSD keywords (`ic_psd_type(r,m)` …,
//! `bc_psd_type(r,m)` …) as polydem PSD specs, one PSD per phase, and building them.

use std::path::Path;

use polydem_psd::{PsdSpec, fmt_real};

use super::context::Ctx;
use crate::{DeckError, display_key, gui};

/// Each phase's PSD (spec, and the keyword group it came from), as the ICs and BCs that
/// carry the phase give it.
pub(super) struct PsdTable {
    pub(super) of: Vec<Option<(String, String)>>,
}

impl PsdTable {
    /// No PSD yet for any of `mmax` phases.
    pub(super) fn new(mmax: u32) -> PsdTable {
        PsdTable {
            of: vec![None; mmax as usize],
        }
    }

    /// The PSD of (IC or BC `r`, phase `m`), kept as the phase's PSD; a second, different
    /// one for the same phase is refused. Returns the note of a GUI PSD file, if one is used.
    pub(super) fn take(
        &mut self,
        cx: &Ctx,
        prefix: &str,
        r: u32,
        m: u32,
        d_p0: f64,
    ) -> Result<Option<String>, DeckError> {
        let (spec, note) = spec_text(cx, prefix, r, m, d_p0)?;
        let key = display_key(&format!("{prefix}_psd_type"), &[r, m]);
        let slot = &mut self.of[m as usize - 1];
        match slot {
            Some((s, k)) if *s != spec => Err(DeckError::Refused {
                file: cx.file(),
                line: 0,
                key: key.clone(),
                reason: format!(
                    "phase {m} has a different PSD in {k} ({s}) than in {key} ({spec}); a polydem phase has one PSD: make them separate phases"
                ),
            }),
            Some(_) => Ok(note),
            None => {
                *slot = Some((spec, key));
                Ok(note)
            }
        }
    }
}

/// The PSD spec of (`prefix` = "ic" or "bc", region `r`, phase `m`), and the note of a GUI
/// PSD file used in place of the canonical one.
fn spec_text(
    cx: &Ctx,
    prefix: &str,
    r: u32,
    m: u32,
    d_p0: f64,
) -> Result<(String, Option<String>), DeckError> {
    let k = |s: &str| format!("{prefix}_psd_{s}");
    let ty = cx
        .text(&k("type"), &[r, m])?
        .unwrap_or_else(|| "MONO".into());
    let key = display_key(&k("type"), &[r, m]);
    let get = |s: &str| cx.real(&k(s), &[r, m]);
    let need = |s: &str| -> Result<f64, DeckError> {
        get(s)?.ok_or_else(|| {
            cx.invalid(
                &k(s),
                &[r, m],
                format!("is required with {key} = '{ty}' (MFiX Error 1000)"),
            )
        })
    };
    let opt = |name: &str, v: Option<f64>| v.map(|x| format!(",{name}={}", fmt_real(x)));
    let spec = match ty.as_str() {
        "MONO" => (format!("mono:d={}", fmt_real(d_p0)), None),
        "NORMAL" | "LOG_NORMAL" => {
            let fam = if ty == "NORMAL" {
                "normal"
            } else {
                "lognormal"
            };
            (
                format!(
                    "{fam}:mean={},stdev={}{}{}",
                    fmt_real(need("mean_dp")?),
                    fmt_real(need("stdev")?),
                    opt("min", get("min_dp")?).unwrap_or_default(),
                    opt("max", get("max_dp")?).unwrap_or_default()
                ),
                None,
            )
        }
        "UNIFORM" => (
            format!(
                "uniform:min={},max={}",
                fmt_real(need("min_dp")?),
                fmt_real(need("max_dp")?)
            ),
            None,
        ),
        "CUSTOM" => {
            let region = if prefix == "ic" {
                polydem_psd::mfix::Region::Ic
            } else {
                polydem_psd::mfix::Region::Bc
            };
            let canonical = polydem_psd::mfix::PsdFileName::new(region, r, m)
                .map_err(|e| cx.invalid(&k("type"), &[r, m], e.to_string()))?
                .to_string();
            let beside = cx.dir.join(&canonical);
            let (file, note) = if beside.is_file() {
                (canonical.clone(), None)
            } else {
                let which = format!("{prefix}_distributions");
                let g = gui::distribution(cx.deck, &which, r, m, cx.dir)?;
                match g.and_then(|g| g.file.map(|f| (g.name, f))) {
                    Some((name, f)) if f.is_file() => {
                        let rel = f
                            .strip_prefix(cx.dir)
                            .map_or_else(|_| f.clone(), Path::to_owned);
                        let rel = rel.display().to_string();
                        (
                            rel.clone(),
                            Some(format!(
                                "{key}: no {canonical} beside the deck; the GUI's PSD \"{name}\" file {rel} is used"
                            )),
                        )
                    }
                    _ => {
                        return Err(cx.invalid(
                            &k("type"),
                            &[r, m],
                            format!(
                                "'CUSTOM' needs the file {canonical} beside the deck (or a GUI {which} entry naming an existing file)"
                            ),
                        ));
                    }
                }
            };
            (format!("custom:file={file}"), note)
        }
        other => {
            return Err(cx.invalid(
                &k("type"),
                &[r, m],
                format!("unknown PSD type '{other}' (MONO, NORMAL, LOG_NORMAL, UNIFORM, CUSTOM)"),
            ));
        }
    };
    Ok(spec)
}

/// Build the PSD of `spec` (a custom file relative to the deck's folder); errors name `key`.
pub(super) fn build(cx: &Ctx, spec: &str, key: &str) -> Result<polydem_psd::Psd, DeckError> {
    let psd_err = |source| DeckError::Psd {
        file: cx.file(),
        key: key.to_owned(),
        err: Box::new(source),
    };
    let mut s = PsdSpec::parse(spec).map_err(psd_err)?;
    if let polydem_psd::SpecKind::Custom { file } = &s.kind
        && file.is_relative()
    {
        s.kind = polydem_psd::SpecKind::Custom {
            file: cx.dir.join(file),
        };
    }
    s.build().map_err(psd_err)
}
