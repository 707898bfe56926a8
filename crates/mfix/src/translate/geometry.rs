//! Geometry: the STL (`geometry.stl` beside the deck, or the one the GUI's `geometry_dict`
//! names), read as the wall mesh; STL placement keywords refused unless at their defaults.

use std::path::Path;

use polydem_geometry::WallMesh;

use super::Noted;
use super::context::Ctx;
use crate::{DeckError, gui};

/// The deck's wall mesh: the STL's path relative to the deck's folder, and the mesh.
pub(super) struct Walls {
    /// `[geometry] stl`.
    pub(super) stl: Option<String>,
    /// The STL read as a wall.
    pub(super) wall: Option<WallMesh>,
}

/// The STL of the deck, read.
pub(super) fn section(cx: &Ctx) -> Result<Noted<Walls>, DeckError> {
    let (deck, dir) = (cx.deck, cx.dir);
    let mut notes = Vec::new();
    let use_stl = cx.logical("use_stl", &[])?.unwrap_or(false);
    if cx.logical("cartesian_grid", &[])? == Some(true) && !use_stl {
        return Err(cx.refused(
            "cartesian_grid",
            &[],
            "cut-cell geometry without an STL (quadrics or GUI shapes) cannot be read: export it as STL and set use_stl = .True.",
        ));
    }
    for (k, d) in [
        ("scale_stl", 1.0),
        ("tx_stl", 0.0),
        ("ty_stl", 0.0),
        ("tz_stl", 0.0),
    ] {
        if let Some(v) = cx.real(k, &[])?
            && v != d
        {
            return Err(cx.refused(
                k,
                &[],
                "polydem reads the STL as it is: transform the file instead",
            ));
        }
    }
    let stl: Option<String> = if use_stl {
        let beside = dir.join("geometry.stl");
        if beside.is_file() {
            Some("geometry.stl".into())
        } else {
            match gui::stl(deck, dir)? {
                Some(p) if p.is_file() => {
                    let rel = p
                        .strip_prefix(dir)
                        .map_or_else(|_| p.clone(), Path::to_owned);
                    let rel = rel.display().to_string();
                    notes.push(format!(
                        "geometry: no geometry.stl beside the deck; the GUI's geometry_dict names {rel}"
                    ));
                    Some(rel)
                }
                Some(p) => {
                    return Err(cx.invalid(
                        "use_stl",
                        &[],
                        format!(
                            "no geometry.stl beside the deck, and the GUI's STL {} does not exist",
                            p.display()
                        ),
                    ));
                }
                None => {
                    return Err(cx.invalid(
                        "use_stl",
                        &[],
                        "no geometry.stl beside the deck and no STL in the GUI's geometry_dict",
                    ));
                }
            }
        }
    } else {
        None
    };
    let wall = match &stl {
        Some(s) => {
            let p = dir.join(s);
            Some(
                WallMesh::from_stl(&p).map_err(|source| DeckError::Geometry {
                    file: cx.file(),
                    stl: p.display().to_string(),
                    source: Box::new(source),
                })?,
            )
        }
        None => None,
    };
    Ok((Walls { stl, wall }, notes))
}

/// The note for an STL that no CG_ wall BC names (it is a wall all the same).
pub(super) fn unnamed_wall_note(cg_walls: &[u32], walls: &Walls) -> Option<String> {
    (cg_walls.is_empty() && walls.wall.is_some()).then(|| {
        "the STL is a wall although no CG_ wall BC names it (MFiX makes every STL facet a DEM wall)".into()
    })
}
