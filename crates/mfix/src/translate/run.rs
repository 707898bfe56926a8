//! Run control: the end time, the integrator, DTSOLID's factor and gravity (units,
//! restarts, the start time, user routines and cohesion are the verdict's guards).

use polydem_scene::schema::IntegratorKw;

use super::Noted;
use super::context::Ctx;
use crate::DeckError;

/// The run's controls as the scene takes them.
pub(super) struct RunControl {
    /// `tstop`, s.
    pub(super) tstop: f64,
    /// `des_intg_method`.
    pub(super) integrator: IntegratorKw,
    /// `dtsolid_factor` (MFiX's default 50).
    pub(super) dt_factor: f64,
    /// `gravity_x/y/z`, or MFiX's −`gravity` along y.
    pub(super) gravity: [f64; 3],
}

/// The end time, integrator, DTSOLID factor and gravity; the note says where gravity came
/// from when no component is given.
pub(super) fn section(cx: &Ctx) -> Result<Noted<RunControl>, DeckError> {
    let mut notes = Vec::new();
    let tstop = cx.need("tstop", &[], "the end time, s")?;
    // des_intg_method: 'EULER' (the default) only; the verdict's guard refuses the others.
    let integrator = IntegratorKw::SymplecticEuler;
    let dt_factor = match cx.real("dtsolid_factor", &[])? {
        Some(f) if f < 10.0 => {
            return Err(cx.invalid(
                "dtsolid_factor",
                &[],
                format!("must be ≥ 10 as in MFiX (got {f})"),
            ));
        }
        Some(f) => f,
        None => 50.0,
    };
    let gravity = {
        let g = [
            cx.real("gravity_x", &[])?,
            cx.real("gravity_y", &[])?,
            cx.real("gravity_z", &[])?,
        ];
        if g.iter().any(Option::is_some) {
            g.map(|x| x.unwrap_or(0.0))
        } else {
            let mag = cx.real("gravity", &[])?.unwrap_or(9.80665);
            notes.push(format!(
                "gravity: no gravity_x/y/z, so MFiX's −{mag} m/s² along y"
            ));
            [0.0, -mag, 0.0]
        }
    };
    Ok((
        RunControl {
            tstop,
            integrator,
            dt_factor,
            gravity,
        },
        notes,
    ))
}
