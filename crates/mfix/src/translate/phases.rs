//! Solids phases: DEM only, each with its D_P0 and density; the scene's `[[phase]]` with
//! the PSD its ICs and BCs give it, and MFiX's MAX_RADIUS.

use polydem_psd::fmt_real;
use polydem_scene::schema::Phase;

use super::Noted;
use super::context::Ctx;
use super::psd::{self, PsdTable};
use crate::{DeckError, display_key};

/// The phases' reference values.
pub(super) struct Solids {
    /// `mmax`.
    pub(super) mmax: u32,
    /// `d_p0(m)`, m.
    pub(super) d_p0: Vec<f64>,
    /// `ro_s0(m)`, kg/m³.
    pub(super) rho: Vec<f64>,
}

/// `mmax` DEM phases with D_P0 and a constant density.
pub(super) fn solids(cx: &Ctx) -> Result<Solids, DeckError> {
    let mmax = match cx.real("mmax", &[])? {
        Some(m) if m >= 1.0 && m.fract() == 0.0 && m <= 100.0 => m as u32,
        Some(m) => {
            return Err(cx.invalid(
                "mmax",
                &[],
                format!("must be an integer in 1..=100 (got {m})"),
            ));
        }
        None => 1,
    };
    let mut d_p0 = Vec::new();
    let mut rho = Vec::new();
    for m in 1..=mmax {
        // An explicit other model is refused by the verdict's guard; an absent one is MFiX's
        // default, 'TFM'.
        match cx.text("solids_model", &[m])? {
            Some(_) => {}
            None => {
                return Err(cx.refused(
                    "solids_model",
                    &[m],
                    "MFiX's default is 'TFM'; polydem runs 'DEM' solids only: set solids_model = 'DEM'",
                ));
            }
        }
        let d = cx.need("d_p0", &[m], "the phase's reference diameter, m")?;
        if !(d > 0.0) {
            return Err(cx.invalid("d_p0", &[m], format!("must be > 0 m (got {d})")));
        }
        let r = cx.real("ro_s0", &[m])?.ok_or_else(|| {
            cx.refused(
                "ro_s0",
                &[m],
                "a variable solids density (from species) needs the species equations; give ro_s0",
            )
        })?;
        if !(r > 0.0) {
            return Err(cx.invalid("ro_s0", &[m], format!("must be > 0 kg/m³ (got {r})")));
        }
        d_p0.push(d);
        rho.push(r);
    }
    Ok(Solids { mmax, d_p0, rho })
}

/// The scene's phases and their built PSDs, and MFiX's MAX_RADIUS at seeding.
pub(super) struct PhaseSet {
    pub(super) phases: Vec<Phase>,
    /// MFiX's MAX_RADIUS: D_P0/2 of every phase and the max of every IC and BC PSD (a
    /// CUSTOM BC max excepted, which MFiX never adds), m.
    pub(super) max_radius: f64,
    /// Each phase's smallest and largest diameter (its PSD's bounds), m.
    pub(super) d_range: Vec<(f64, f64)>,
}

/// The phases with their PSDs: the one an IC or BC gives, else the range of the phase's
/// particle_input.dat diameters, else monodisperse at D_P0.
pub(super) fn section(
    cx: &Ctx,
    solids: &Solids,
    psds_of: &PsdTable,
    initial: Option<&polydem_core::ParticleTable>,
) -> Result<Noted<PhaseSet>, DeckError> {
    let (mmax, d_p0, rho) = (solids.mmax, &solids.d_p0, &solids.rho);
    let mut notes = Vec::new();
    let mut phases = Vec::new();
    let mut psds = Vec::new();
    for m in 1..=mmax {
        // A phase given only by particle_input.dat: its diameters' range (for histograms
        // and the solver's smallest diameter), or D_P0.
        let from_file = initial.map(|t: &polydem_core::ParticleTable| {
            t.d.iter()
                .zip(&t.phase)
                .filter(|(_, p)| **p == m)
                .fold((f64::INFINITY, 0.0_f64), |(a, b), (d, _)| {
                    (a.min(*d), b.max(*d))
                })
        });
        let spec = psds_of.of[m as usize - 1].as_ref().map_or_else(
            || match from_file {
                Some((a, b)) if a < b => {
                    notes.push(format!(
                        "phase {m}: its PSD is the range of its particle_input.dat diameters, uniform on [{a:e}, {b:e}] m (for the histograms only)"
                    ));
                    format!("uniform:min={},max={}", fmt_real(a), fmt_real(b))
                }
                _ => format!("mono:d={}", fmt_real(d_p0[m as usize - 1])),
            },
            |s| s.0.clone(),
        );
        let key = psds_of.of[m as usize - 1]
            .as_ref()
            .map_or_else(|| display_key("d_p0", &[m]), |s| s.1.clone());
        psds.push(psd::build(cx, &spec, &key)?);
        phases.push(Phase {
            rigid_motion: None,
            rigid_torque_center: None,
            id: m,
            density: rho[m as usize - 1],
            psd: spec,
            reference_diameter: Some(d_p0[m as usize - 1]),
            young_modulus: None,
            poisson_ratio: None,
        });
    }
    let max_radius = (0..mmax as usize)
        .map(|k| {
            let custom_bc_only = phases[k].psd.starts_with("custom:")
                && psds_of.of[k]
                    .as_ref()
                    .is_some_and(|s| s.1.starts_with("bc_"));
            let psd_max = if custom_bc_only { 0.0 } else { psds[k].max() };
            (0.5 * d_p0[k]).max(0.5 * psd_max)
        })
        .fold(0.0, f64::max);
    let d_range = psds.iter().map(|p| (p.min(), p.max())).collect();
    Ok((
        PhaseSet {
            phases,
            max_radius,
            d_range,
        },
        notes,
    ))
}
