//! Output: the frame interval from the shortest `vtk_dt` (frames every tstop/10 without
//! one).

use super::Noted;
use super::context::Ctx;
use crate::DeckError;

/// The frame interval, s.
pub(super) fn section(cx: &Ctx, tstop: f64) -> Result<Noted<f64>, DeckError> {
    let mut frame = None;
    if cx.logical("write_vtk_files", &[])? != Some(false) {
        for k in cx.first_indices("vtk_dt") {
            let dt = cx.need("vtk_dt", &[k], "")?;
            if !(dt > 0.0) {
                return Err(cx.invalid("vtk_dt", &[k], format!("must be > 0 s (got {dt})")));
            }
            frame = Some(frame.map_or(dt, |f: f64| f.min(dt)));
        }
    }
    Ok(match frame {
        Some(f) => (f, Vec::new()),
        None => (
            tstop / 10.0,
            vec![format!(
                "output: no vtk_dt, so frames every tstop/10 = {} s",
                tstop / 10.0
            )],
        ),
    })
}
