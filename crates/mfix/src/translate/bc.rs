//! Boundary conditions: wall BCs on domain faces, cut-cell walls (the STL), CG_PO/CG_MI
//! flush with the domain box (converted to PO/MI as MFiX converts them), mass inlets
//! (their phases; the inlets themselves in `inlets.rs`), outlets (`outlets.rs`), and MFiX's
//! default walls on every domain face that no outlet opens and no cyclic axis takes.

use polydem_scene::schema::{OutletSpec, Plane};

use super::Noted;
use super::context::{AXES, Corners, Ctx, face_name, face_plane, flat_axis};
use super::domain::DomainBox;
use super::geometry::Walls;
use super::inlets::InletPhase;
use super::outlets;
use super::phases::Solids;
use super::psd::PsdTable;
use crate::DeckError;

/// What the BCs make of the domain.
pub(super) struct Boundaries {
    /// The domain faces that are walls.
    pub(super) planes: Vec<Plane>,
    /// The (mass inlet, phase) pairs that carry solids.
    pub(super) inlet_phases: Vec<InletPhase>,
    /// The CG_ wall BCs.
    pub(super) cg_walls: Vec<u32>,
    /// The outlets.
    pub(super) outlets: Vec<OutletSpec>,
}

/// The domain face `b` lies on: (axis, side 0 low / 1 high).
pub(super) fn face_of(domain: &DomainBox, b: Corners) -> Option<(usize, usize)> {
    let a = flat_axis(b.0, b.1)?;
    if (b.0[a] - domain.lo[a]).abs() <= domain.tol {
        Some((a, 0))
    } else if (b.0[a] - domain.hi[a]).abs() <= domain.tol {
        Some((a, 1))
    } else {
        None
    }
}

/// The domain face a cut-cell BC box is flush with: the box spans the face's plane on that
/// axis (and not the opposite face's), the thinnest such axis.
fn flush_face(domain: &DomainBox, b: Corners) -> Option<(usize, usize)> {
    let tol = domain.tol;
    (0..3)
        .filter_map(|a| {
            let spans = |c: f64| b.0[a] <= c + tol && b.1[a] >= c - tol;
            match (spans(domain.lo[a]), spans(domain.hi[a])) {
                (true, false) => Some((a, 0)),
                (false, true) => Some((a, 1)),
                _ => None,
            }
        })
        .min_by(|x, y| {
            let w = |a: usize| b.1[a] - b.0[a];
            w(x.0).total_cmp(&w(y.0)).then(x.0.cmp(&y.0))
        })
}

/// Every BC, and the domain faces' walls.
pub(super) fn section(
    cx: &Ctx,
    domain: &DomainBox,
    walls: &Walls,
    solids: &Solids,
    psds: &mut PsdTable,
) -> Result<Noted<Boundaries>, DeckError> {
    let mut notes = Vec::new();
    let mut face_names: [[Vec<String>; 2]; 3] = Default::default();
    let mut inlet_phases = Vec::new();
    let mut cg_walls = Vec::new();
    let mut outlets: Vec<OutletSpec> = Vec::new();
    let mut open_faces: [[Option<(u32, String)>; 2]; 3] = Default::default();
    for bc in cx.first_indices("bc_type") {
        let mut ty = cx.text("bc_type", &[bc])?.unwrap_or_default();
        let mut box_ = cx.region_box("bc", bc)?;
        if ty == "CG_PO" || ty == "CG_MI" {
            // MFiX converts a cut-cell PO/MI flush with the domain box to a regular one.
            let plain = &ty[3..];
            let face = box_.and_then(|b| flush_face(domain, b).map(|f| (b, f)));
            let Some((b, (axis, side))) = face else {
                return Err(cx.refused(
                    "bc_type",
                    &[bc],
                    format!(
                        "a cut-cell {plain} inside the domain: MFiX itself refuses it with DEM solids (check_bc_dem); one flush with a domain face is converted to a regular {plain}"
                    ),
                ));
            };
            let at = if side == 0 {
                domain.lo[axis]
            } else {
                domain.hi[axis]
            };
            let mut lo = b.0;
            let mut hi = b.1;
            for a in 0..3 {
                lo[a] = lo[a].max(domain.lo[a]);
                hi[a] = hi[a].min(domain.hi[a]);
            }
            lo[axis] = at;
            hi[axis] = at;
            if plain == "PO" {
                // The STL closes the face around its opening: the outlet is the whole face.
                for a in (0..3).filter(|&a| a != axis) {
                    lo[a] = domain.lo[a];
                    hi[a] = domain.hi[a];
                }
            }
            notes.push(format!(
                "BC {bc} CG_{plain} is flush with the domain face {}: converted to a regular {plain} there, as MFiX converts it{}",
                face_name(axis, side),
                if plain == "PO" {
                    " (the whole face: the STL closes it around its opening)"
                } else {
                    " (particles enter through the STL's opening in that plane)"
                }
            ));
            ty = plain.to_owned();
            box_ = Some((lo, hi));
        }
        let needs_region = || {
            box_.ok_or_else(|| {
                cx.invalid(
                    "bc_x_w",
                    &[bc],
                    format!("BC {bc} ('{ty}') needs its region"),
                )
            })
        };
        match ty.as_str() {
            "NSW" | "FSW" | "PSW" | "NO_SLIP_WALL" | "FREE_SLIP_WALL" | "PAR_SLIP_WALL" => {
                let b = needs_region()?;
                match face_of(domain, b) {
                    Some((a, s)) => face_names[a][s].push(format!("BC {bc} {ty}")),
                    None => {
                        return Err(cx.refused(
                            "bc_type",
                            &[bc],
                            "a wall BC inside the domain (not on a domain face): make it part of the STL (a CG_ wall)",
                        ));
                    }
                }
            }
            "CG_NSW" | "CG_FSW" | "CG_PSW" => {
                if walls.wall.is_none() {
                    return Err(cx.refused(
                        "bc_type",
                        &[bc],
                        "a cut-cell wall needs the STL (use_stl = .True.)",
                    ));
                }
                cg_walls.push(bc);
            }
            "MI" | "MASS_INFLOW" => {
                let b = needs_region()?;
                let Some((axis, side)) = face_of(domain, b) else {
                    return Err(cx.refused(
                        "bc_type",
                        &[bc],
                        "a mass inlet must lie on a domain face (its plane sets the direction into the domain)",
                    ));
                };
                face_names[axis][side].push(format!("BC {bc} MI: a lid above the inlet"));
                let sign = if side == 0 { 1.0 } else { -1.0 };
                for m in 1..=solids.mmax {
                    let ep = cx.real("bc_ep_s", &[bc, m])?.unwrap_or(0.0);
                    let mf = cx.real("bc_massflow_s", &[bc, m])?;
                    let vf = cx.real("bc_volflow_s", &[bc, m])?;
                    let carries = match (mf, vf) {
                        (Some(q), _) => q > 0.0,
                        (None, Some(q)) => q > 0.0,
                        (None, None) => ep > 0.0,
                    };
                    if !carries {
                        continue;
                    }
                    notes.extend(psds.take(cx, "bc", bc, m, solids.d_p0[m as usize - 1])?);
                    inlet_phases.push(InletPhase {
                        bc,
                        m,
                        axis,
                        sign,
                        at: b.0[axis],
                        box_: b,
                    });
                }
            }
            "PO" | "MO" | "P_OUTFLOW" | "MASS_OUTFLOW" => {
                if let Some(o) = outlets::outlet(cx, bc, &ty, box_, domain)? {
                    open_faces[o.axis][o.side] = Some((bc, o.name));
                    notes.extend(o.note);
                    outlets.push(o.spec);
                }
            }
            "OUTFLOW" | "P_INFLOW" | "PI" | "OF" => {
                return Err(cx.refused(
                    "bc_type",
                    &[bc],
                    "MFiX itself refuses this BC type with DEM solids (check_bc_dem)",
                ));
            }
            "DUMMY" => {}
            other => {
                return Err(cx.invalid(
                    "bc_type",
                    &[bc],
                    format!(
                        "unknown BC type '{other}' (NSW, FSW, PSW, CG_NSW, CG_FSW, CG_PSW, MI, PO, MO, DUMMY)"
                    ),
                ));
            }
        }
    }
    let planes = face_walls(cx, domain, &face_names, &open_faces)?;
    if !domain.periodic.is_empty() {
        let names: Vec<&str> = domain.periodic.iter().map(|&(a, _)| AXES[a]).collect();
        notes.push(format!(
            "cyclic {}: periodic for the particles (contacts and springs act across the faces, through ghost images); those faces are not walls",
            names.join(", ")
        ));
    }
    // Walls of the whole domain are MFiX's default walls; note once.
    notes.push(
        "walls: every domain face is a wall (MFiX's default walls) unless a PO/MO opens it; wall BCs on a face are that wall, not a second one".to_owned(),
    );
    if !outlets.is_empty() {
        notes.push("outlets (PO/MO): a particle is removed once its centre is on or beyond the outlet plane, as MFiX; MFiX's EXITING state in the last radius (PO: tangential velocity zeroed, no wall contacts) is not modelled".to_owned());
    }
    Ok((
        Boundaries {
            planes,
            inlet_phases,
            cg_walls,
            outlets,
        },
        notes,
    ))
}

/// Every domain face is a wall, as MFiX's default walls, except those an outlet opens and
/// those of cyclic axes (MFiX allows no BC on them).
fn face_walls(
    cx: &Ctx,
    domain: &DomainBox,
    face_names: &[[Vec<String>; 2]; 3],
    open_faces: &[[Option<(u32, String)>; 2]; 3],
) -> Result<Vec<Plane>, DeckError> {
    let mut planes = Vec::new();
    for (a, faces) in face_names.iter().enumerate() {
        if domain.is_periodic(a) {
            for (s, bcs) in faces.iter().enumerate() {
                let claimed = bcs.first().or(open_faces[a][s].as_ref().map(|(_, n)| n));
                if let Some(name) = claimed {
                    return Err(cx.refused(
                        &format!("cyclic_{}", AXES[a]),
                        &[],
                        format!(
                            "{name} is on the domain face {} of the cyclic {} axis (a cyclic face takes no BC)",
                            face_name(a, s),
                            AXES[a]
                        ),
                    ));
                }
            }
            continue;
        }
        for (s, bcs) in faces.iter().enumerate() {
            if let Some((bc, name)) = &open_faces[a][s] {
                if !bcs.is_empty() {
                    return Err(cx.refused(
                        "bc_type",
                        &[*bc],
                        format!(
                            "{name} opens the domain face {} that {} also claims",
                            face_name(a, s),
                            bcs.join(", ")
                        ),
                    ));
                }
                continue;
            }
            let (point, normal) = face_plane(domain.lo, domain.hi, a, s);
            let mut name = format!("domain {}", face_name(a, s));
            if !bcs.is_empty() {
                name = format!("{name} ({})", bcs.join(", "));
            }
            planes.push(Plane::at_rest(Some(name), point, normal));
        }
    }
    Ok(planes)
}
