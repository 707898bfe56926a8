//! Run control: units, restarts and the start time (refused unless a new SI run from
//! t = 0), user routines and cohesion (refused), the end time, the integrator, DTSOLID's
//! factor and gravity.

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

/// What a polydem run cannot be: other units, a restart, a start time other than 0.
pub(super) fn refusals(cx: &Ctx) -> Result<(), DeckError> {
    if let Some(u) = cx.text("units", &[])?
        && u != "SI"
    {
        return Err(cx.refused("units", &[], "polydem works in SI units: convert the deck"));
    }
    if let Some(t) = cx.text("run_type", &[])?
        && t != "NEW"
    {
        return Err(cx.refused(
            "run_type",
            &[],
            "restarts from MFiX restart files are not supported; run_type = 'new' only",
        ));
    }
    if let Some(t) = cx.real("time", &[])?
        && t != 0.0
    {
        return Err(cx.refused("time", &[], "runs start at t = 0"));
    }
    Ok(())
}

/// The end time, integrator, DTSOLID factor and gravity (user routines and cohesion
/// refused first); the note says where gravity came from when no component is given.
pub(super) fn section(cx: &Ctx) -> Result<Noted<RunControl>, DeckError> {
    let mut notes = Vec::new();
    if cx.logical("call_usr", &[])? == Some(true) {
        return Err(cx.refused(
            "call_usr",
            &[],
            "MFiX user routines (usr*.f) cannot run in polydem",
        ));
    }
    if cx.logical("use_cohesion", &[])? == Some(true) {
        return Err(cx.refused("use_cohesion", &[], "cohesion is not supported"));
    }
    let tstop = cx.need("tstop", &[], "the end time, s")?;
    let integrator = match cx.text("des_intg_method", &[])?.as_deref() {
        None | Some("EULER") => IntegratorKw::SymplecticEuler,
        Some(_) => {
            return Err(cx.refused(
                "des_intg_method",
                &[],
                "only 'EULER' (MFiX's symplectic Euler); a scene can use integrator = \"velocity_verlet\"",
            ));
        }
    };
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
