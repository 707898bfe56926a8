//! The domain: its box (`x_min` … `z_max` or the lengths) and the cyclic axes (periodic for
//! the particles).

use polydem_scene::schema::Axis;

use super::context::{AXES, Ctx};
use crate::DeckError;

/// The domain box and its periodic axes.
pub(super) struct DomainBox {
    /// Low corner, m.
    pub(super) lo: [f64; 3],
    /// High corner, m.
    pub(super) hi: [f64; 3],
    /// The longest side, m.
    pub(super) span: f64,
    /// Coordinates closer than this are equal (1e-9 of the span).
    pub(super) tol: f64,
    /// The cyclic axes: (index, axis).
    pub(super) periodic: Vec<(usize, Axis)>,
}

impl DomainBox {
    /// Whether axis `a` is cyclic.
    pub(super) fn is_periodic(&self, a: usize) -> bool {
        self.periodic.iter().any(|&(p, _)| p == a)
    }
}

/// The cyclic axes.
pub(super) fn axes(cx: &Ctx) -> Result<Vec<(usize, Axis)>, DeckError> {
    // Cyclic axes are periodic for the particles (contacts and springs across the faces,
    // through ghost images); the pressure-driven forms, which drive the gas, and 2-D or
    // non-Cartesian domains are refused by the verdict's guards.
    let mut periodic = Vec::new();
    for (a, axis) in [Axis::X, Axis::Y, Axis::Z].into_iter().enumerate() {
        if cx.logical(&format!("cyclic_{}", AXES[a]), &[])? == Some(true) {
            periodic.push((a, axis));
        }
    }
    Ok(periodic)
}

/// The box: `x_min` (default 0) to `x_max` or `x_min + xlength`, on each axis.
pub(super) fn section(cx: &Ctx, periodic: Vec<(usize, Axis)>) -> Result<DomainBox, DeckError> {
    let mut lo = [0.0; 3];
    let mut hi = [0.0; 3];
    for a in 0..3 {
        let ax = AXES[a];
        lo[a] = cx.real(&format!("{ax}_min"), &[])?.unwrap_or(0.0);
        hi[a] = match (
            cx.real(&format!("{ax}_max"), &[])?,
            cx.real(&format!("{ax}length"), &[])?,
        ) {
            (Some(h), _) => h,
            (None, Some(l)) => lo[a] + l,
            (None, None) => {
                return Err(cx.invalid(
                    &format!("{ax}_max"),
                    &[],
                    format!("is required (or {ax}length): the domain box"),
                ));
            }
        };
        if !(hi[a] > lo[a]) {
            return Err(cx.invalid(
                &format!("{ax}_max"),
                &[],
                format!("must exceed {ax}_min ({} ≤ {})", hi[a], lo[a]),
            ));
        }
    }
    let span = (0..3).map(|a| hi[a] - lo[a]).fold(0.0, f64::max);
    Ok(DomainBox {
        lo,
        hi,
        span,
        tol: 1e-9 * span,
        periodic,
    })
}
