//! Geometry: the wall mesh MFiX's solver would read. `geometry.stl` beside the deck, else
//! the GUI's `geometry_dict` (one STL as it is, or the mesh MFiX's GUI would export: GUI
//! transforms, several STLs combined, implicit shapes sampled into a surface); the STL
//! placement keywords (`scale_stl`, `tx_stl`…, `flip_stl_normals`) applied as MFiX's solver
//! applies them; facets of zero area dropped with one warning. A mesh that differs from
//! the file on disk is written beside the deck (`<deck>.polydem.stl`, or in the temporary
//! folder when the deck's folder cannot be written), so the printed scene runs as the deck.

use std::path::{Path, PathBuf};

use polydem_core::MeshData;
use polydem_geometry::{GeometryError, MERGE_TOLERANCE_REL, WallMesh};

use super::Noted;
use super::context::Ctx;
use crate::gui::{self, GuiGeometry};
use crate::mesh::{self, Placement, clean, stl_read};
use crate::{DeckError, GEOMETRY_SUFFIX};

/// The deck's wall mesh: the STL's path relative to the deck's folder, and the mesh.
pub(super) struct Walls {
    /// `[geometry] stl`.
    pub(super) stl: Option<String>,
    /// The STL read as a wall.
    pub(super) wall: Option<WallMesh>,
}

/// Where the wall mesh comes from.
enum Source {
    /// A file, absolute and as the scene names it.
    File(PathBuf, String),
    /// Built from the GUI's items.
    Built(MeshData),
}

fn geometry_err(cx: &Ctx, stl: &str, source: GeometryError) -> DeckError {
    DeckError::Geometry {
        file: cx.file(),
        stl: stl.to_owned(),
        err: Box::new(source),
    }
}

/// The file's mesh; a file the geometry reader refuses for a zero-area facet is read
/// leniently (the facet is dropped later, with the others).
fn read(cx: &Ctx, path: &Path) -> Result<MeshData, DeckError> {
    let name = path.display().to_string();
    match polydem_geometry::read_stl(path) {
        Ok(m) => Ok(m),
        Err(GeometryError::DegenerateTriangle { .. }) => {
            let bytes = std::fs::read(path).map_err(|source| DeckError::Read {
                path: name.clone(),
                err: source,
            })?;
            stl_read::read_lenient(&bytes).map_err(|msg| DeckError::Gui {
                file: cx.file(),
                line: 0,
                name: name.clone(),
                msg,
            })
        }
        Err(e) => Err(geometry_err(cx, &name, e)),
    }
}

fn diagonal(m: &MeshData) -> f64 {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for v in &m.vertices {
        for a in 0..3 {
            lo[a] = lo[a].min(v[a]);
            hi[a] = hi[a].max(v[a]);
        }
    }
    (0..3).map(|a| (hi[a] - lo[a]).powi(2)).sum::<f64>().sqrt()
}

/// FNV-1a of `bytes`: a name for the generated file in the temporary folder.
fn fnv(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Write `bytes` as the deck's generated STL (`tag` names which: "" for the wall mesh,
/// `.is_0001` for another); the path as the scene names it.
fn write_generated(cx: &Ctx, bytes: &[u8], tag: &str) -> Result<(String, PathBuf), DeckError> {
    let stem = Path::new(&cx.deck.file)
        .file_stem()
        .map_or_else(|| "deck".to_owned(), |s| s.to_string_lossy().into_owned());
    let stem = format!("{stem}{tag}");
    let name = format!("{stem}{GEOMETRY_SUFFIX}");
    let beside = cx.dir.join(&name);
    let same = |p: &Path| std::fs::read(p).is_ok_and(|b| b == bytes);
    // A folder whose mode forbids writing is left alone even where the process could write
    // it anyway (root): shared, read-only decks stay as they are.
    let writable = std::fs::metadata(cx.dir).is_ok_and(|m| !m.permissions().readonly());
    if same(&beside) || (writable && std::fs::write(&beside, bytes).is_ok()) {
        return Ok((name, beside));
    }
    let dir = std::env::temp_dir().join("polydem-mfix");
    let path = dir.join(format!("{stem}-{:016x}.stl", fnv(bytes)));
    if !same(&path) {
        std::fs::create_dir_all(&dir)
            .and_then(|()| std::fs::write(&path, bytes))
            .map_err(|source| DeckError::Read {
                path: path.display().to_string(),
                err: source,
            })?;
    }
    Ok((path.display().to_string(), path))
}

/// The STL of the deck, built, placed and cleaned as MFiX would run it.
pub(super) fn section(cx: &Ctx) -> Result<Noted<Walls>, DeckError> {
    let (deck, dir) = (cx.deck, cx.dir);
    let mut notes = Vec::new();
    let use_stl = cx.logical("use_stl", &[])?.unwrap_or(false);
    if cx.logical("cartesian_grid", &[])? == Some(true) && !use_stl {
        return Err(cx.refused(
            "cartesian_grid",
            &[],
            "cut-cell geometry without an STL (quadrics) cannot be read: export it as STL and set use_stl = .True.",
        ));
    }
    if !use_stl {
        return Ok((
            Walls {
                stl: None,
                wall: None,
            },
            notes,
        ));
    }
    let beside = dir.join("geometry.stl");
    let source = if beside.is_file() {
        Source::File(beside, "geometry.stl".into())
    } else {
        match gui::geometry(deck, dir)? {
            Some(GuiGeometry::File(p)) if p.is_file() => {
                let rel = p
                    .strip_prefix(dir)
                    .map_or_else(|_| p.clone(), Path::to_owned)
                    .display()
                    .to_string();
                notes.push(format!(
                    "geometry: no geometry.stl beside the deck; the GUI's geometry_dict names {rel}"
                ));
                Source::File(p, rel)
            }
            Some(GuiGeometry::File(p)) => {
                return Err(cx.invalid(
                    "use_stl",
                    &[],
                    format!(
                        "no geometry.stl beside the deck, and the GUI's STL {} does not exist",
                        p.display()
                    ),
                ));
            }
            Some(GuiGeometry::Built { mesh, what }) => {
                notes.push(format!(
                    "geometry: no geometry.stl beside the deck; built from the GUI's geometry_dict as MFiX's GUI builds geometry.stl: {what}"
                ));
                Source::Built(mesh)
            }
            None => {
                return Err(cx.invalid(
                    "use_stl",
                    &[],
                    "no geometry.stl beside the deck and no geometry in the GUI's geometry_dict",
                ));
            }
        }
    };
    let (m, shown, file) = match source {
        Source::File(p, rel) => (read(cx, &p)?, p.display().to_string(), Some((p, rel))),
        Source::Built(m) => (m, "the GUI geometry".to_owned(), None),
    };
    let (stl, wall) = prepare(cx, m, &shown, file, "", &mut notes)?;
    Ok((
        Walls {
            stl: Some(stl),
            wall: Some(wall),
        },
        notes,
    ))
}

/// Another STL beside the deck (a BC's `geometry_NNNN.stl`, an internal surface's
/// `is_NNNN.stl`), read and prepared as the wall mesh is: the path as the scene names it,
/// and its wall.
pub(super) fn other_stl(
    cx: &Ctx,
    rel: &str,
    notes: &mut Vec<String>,
) -> Result<(String, WallMesh), DeckError> {
    let p = cx.dir.join(rel);
    let m = read(cx, &p)?;
    let tag = format!(".{}", rel.trim_end_matches(".stl"));
    prepare(
        cx,
        m,
        &p.display().to_string(),
        Some((p, rel.to_owned())),
        &tag,
        notes,
    )
}

/// A mesh as MFiX's solver runs it: the STL placement keywords applied, normals flipped on
/// request, facets of zero area dropped; written beside the deck (`<deck><tag>.polydem.stl`)
/// when it differs from its file (`file`: the file and its path as the scene names it).
fn prepare(
    cx: &Ctx,
    mut m: MeshData,
    shown: &str,
    file: Option<(PathBuf, String)>,
    tag: &str,
    notes: &mut Vec<String>,
) -> Result<(String, WallMesh), DeckError> {
    let shown = shown.to_owned();
    let mut changed = file.is_none();
    // MFiX's solver places every STL it reads: v·scale_stl + (tx_stl, ty_stl, tz_stl).
    let scale = cx.real("scale_stl", &[])?.unwrap_or(1.0);
    let shift = [
        cx.real("tx_stl", &[])?.unwrap_or(0.0),
        cx.real("ty_stl", &[])?.unwrap_or(0.0),
        cx.real("tz_stl", &[])?.unwrap_or(0.0),
    ];
    let place = Placement {
        centre: [0.0; 3],
        scale: [scale; 3],
        rotation: [0.0; 3],
        translation: shift,
    };
    if !place.is_identity() {
        if !(scale > 0.0) {
            return Err(cx.invalid("scale_stl", &[], format!("must be > 0 (got {scale})")));
        }
        place.apply_to(&mut m);
        notes.push(format!(
            "geometry: scale_stl = {scale}, tx/ty/tz_stl = {shift:?} applied to the STL's vertices, as MFiX's solver applies them"
        ));
        changed = true;
    }
    if cx.logical("flip_stl_normals", &[])? == Some(true) {
        mesh::flip(&mut m);
        notes.push("geometry: flip_stl_normals = .True.: the facets' normals are turned round, as MFiX turns them".into());
        changed = true;
    }
    // Facets of zero area, as the wall mesh judges them (corners closer than its merge
    // tolerance are one point): dropped and counted; the rare one only the wall's own
    // merge exposes is dropped too.
    let total = m.triangles.len();
    let (mut m, mut dropped) = clean::drop_zero_area(&m, MERGE_TOLERANCE_REL * diagonal(&m));
    if changed || dropped > 0 {
        // The wall's own vertex merge can expose one more (rare): drop it too.
        while let Err(e) = WallMesh::new(&m) {
            match e {
                GeometryError::DegenerateTriangle { triangle, .. }
                    if triangle < m.triangles.len() =>
                {
                    m.triangles.remove(triangle);
                    dropped += 1;
                }
                e => return Err(geometry_err(cx, &shown, e)),
            }
        }
    }
    if dropped > 0 {
        notes.push(format!(
            "warning: geometry {shown}: {dropped} of {total} facets have zero area and are dropped (MFiX reads them; they cannot touch a particle)"
        ));
        changed = true;
    }
    let (stl, wall) = match (changed, file) {
        (false, Some((p, rel))) => (
            rel,
            WallMesh::from_stl(&p).map_err(|e| geometry_err(cx, &shown, e))?,
        ),
        _ => {
            let mut bytes = Vec::new();
            polydem_geometry::write_stl_ascii_to(&mut bytes, &m, "polydem")
                .map_err(|e| geometry_err(cx, &shown, e))?;
            let (name, path) = write_generated(cx, &bytes, tag)?;
            notes.push(format!(
                "geometry: the wall mesh as polydem runs it ({} facets) is written to {}",
                m.triangles.len(),
                path.display()
            ));
            // The wall of the file the scene reads, so the deck and its scene agree exactly.
            let read_back = polydem_geometry::parse_stl_bytes(&bytes, &name)
                .map_err(|e| geometry_err(cx, &name, e))?;
            let wall = WallMesh::new(&read_back.mesh).map_err(|e| geometry_err(cx, &name, e))?;
            (name, wall)
        }
    };
    Ok((stl, wall))
}

/// The note for an STL that no CG_ wall BC names (it is a wall all the same).
pub(super) fn unnamed_wall_note(cg_walls: &[u32], walls: &Walls) -> Option<String> {
    (cg_walls.is_empty() && walls.wall.is_some()).then(|| {
        "the STL is a wall although no CG_ wall BC names it (MFiX makes every STL facet a DEM wall)".into()
    })
}
