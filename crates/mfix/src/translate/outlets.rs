//! Outlets: a PO or MO BC on a whole domain face is an outlet plane (the face is then no
//! wall); `bc_po_apply_to_des = .False.` leaves the face a wall.

use polydem_scene::schema::{OutletShapeKw, OutletSpec};

use super::bc::face_of;
use super::context::{AXES, Corners, Ctx, face_name, face_plane};
use super::domain::DomainBox;
use crate::DeckError;

/// An outlet on a domain face.
pub(super) struct FaceOutlet {
    /// The face: axis and side.
    pub(super) axis: usize,
    pub(super) side: usize,
    /// "BC 3 PO".
    pub(super) name: String,
    pub(super) spec: OutletSpec,
    /// MO's note on MFiX's velocity rule.
    pub(super) note: Option<String>,
}

/// The outlet of BC `bc` (type `ty`, region `box_`); `None` when it does not act on the
/// particles.
pub(super) fn outlet(
    cx: &Ctx,
    bc: u32,
    ty: &str,
    box_: Option<Corners>,
    domain: &DomainBox,
) -> Result<Option<FaceOutlet>, DeckError> {
    if cx.logical("bc_po_apply_to_des", &[bc])? == Some(false) {
        // Not an outlet for the particles, but still a BC: none may sit on a cyclic face.
        if let Some((axis, side)) = box_.and_then(|b| face_of(domain, b))
            && domain.is_periodic(axis)
        {
            return Err(cx.refused(
                &format!("cyclic_{}", AXES[axis]),
                &[],
                format!(
                    "BC {bc} {ty} is on the domain face {} of the cyclic {} axis (a cyclic face takes no BC)",
                    face_name(axis, side),
                    AXES[axis]
                ),
            ));
        }
        return Ok(None);
    }
    let b = box_.ok_or_else(|| {
        cx.invalid(
            "bc_x_w",
            &[bc],
            format!("BC {bc} ('{ty}') needs its region"),
        )
    })?;
    let Some((axis, side)) = face_of(domain, b) else {
        return Err(cx.refused(
            "bc_type",
            &[bc],
            "an outlet must lie on a domain face (its plane says which side is outside)",
        ));
    };
    let (lo, hi, tol) = (domain.lo, domain.hi, domain.tol);
    let whole = (0..3).all(|a| a == axis || (b.0[a] <= lo[a] + tol && b.1[a] >= hi[a] - tol));
    if !whole {
        return Err(cx.refused(
            "bc_type",
            &[bc],
            format!(
                "an outlet on part of the domain face {}: polydem's domain walls are whole planes, so the rest of the face cannot stay a wall; make the outlet the whole face (an STL can close the rest)",
                face_name(axis, side)
            ),
        ));
    }
    let (point, normal) = face_plane(lo, hi, axis, side);
    let name = format!("BC {bc} {ty}");
    let note = (ty == "MO" || ty == "MASS_OUTFLOW").then(|| {
        format!(
            "{name}: removes particles as a PO does; MFiX's MO also sets the velocity of particles in their last radius before the plane to the BC's solids velocity"
        )
    });
    Ok(Some(FaceOutlet {
        axis,
        side,
        name: name.clone(),
        spec: OutletSpec {
            name: Some(name),
            shape: OutletShapeKw::Plane,
            point: Some(point),
            normal: Some(normal),
            region_box: None,
        },
        note,
    }))
}
