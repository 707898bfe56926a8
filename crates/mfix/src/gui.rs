//! What a run needs from the `#!MFIX-GUI` section (JSON values): the STL of
//! `geometry_dict`, and the PSD names and files of `psd` / `ic_distributions` /
//! `bc_distributions`.

use std::path::{Path, PathBuf};

use serde_json::Value as Json;

use crate::DeckError;
use crate::parse::Deck;

fn gui_err(deck: &Deck, name: &str, msg: String) -> DeckError {
    DeckError::Gui {
        file: deck.file.clone(),
        line: deck.gui.get(name).map_or(0, |e| e.1),
        name: name.to_owned(),
        msg,
    }
}

fn json(deck: &Deck, name: &str) -> Result<Option<Json>, DeckError> {
    let Some((text, _)) = deck.gui.get(name) else {
        return Ok(None);
    };
    serde_json::from_str(text)
        .map(Some)
        .map_err(|e| gui_err(deck, name, format!("not valid JSON: {e}")))
}

fn expand(file: &str, dir: &Path) -> PathBuf {
    let f = file
        .replace("${proj_dir}/", "")
        .replace("${proj_dir}\\", "")
        .replace("${proj_dir}", "");
    let p = PathBuf::from(&f);
    if p.is_absolute() { p } else { dir.join(p) }
}

/// The STL the GUI's `geometry_dict` names, resolved against `dir` (the deck's folder).
/// `Ok(None)` when the section has no geometry. Geometry the GUI builds procedurally
/// (implicit or primitive shapes, boolean trees, filters, transforms) is refused by name.
pub fn stl(deck: &Deck, dir: &Path) -> Result<Option<PathBuf>, DeckError> {
    let Some(g) = json(deck, "geometry")? else {
        return Ok(None);
    };
    let Some(dict) = g.get("geometry_dict").and_then(Json::as_object) else {
        return Ok(None);
    };
    if dict.is_empty() {
        return Ok(None);
    }
    let export = "export it as STL from the MFiX GUI (Geometry pane: select the shape, then export, saving geometry.stl beside the deck)";
    let mut found = None;
    for (name, entry) in dict {
        let kind = entry.get("geo_type").and_then(Json::as_str).unwrap_or("?");
        if kind != "stl" {
            return Err(gui_err(
                deck,
                "geometry",
                format!(
                    "`{name}` is a GUI-built shape (geo_type \"{kind}\") that polydem cannot read: {export}"
                ),
            ));
        }
        for (k, default) in [
            ("translationx", 0.0),
            ("translationy", 0.0),
            ("translationz", 0.0),
            ("rotationx", 0.0),
            ("rotationy", 0.0),
            ("rotationz", 0.0),
            ("scale", 1.0),
        ] {
            if let Some(v) = entry.get(k).and_then(Json::as_f64)
                && v != default
            {
                return Err(gui_err(
                    deck,
                    "geometry",
                    format!(
                        "`{name}` is transformed in the GUI ({k} = {v}); polydem reads the file as it is: {export}"
                    ),
                ));
            }
        }
        let file = entry
            .get("filename")
            .and_then(Json::as_str)
            .ok_or_else(|| gui_err(deck, "geometry", format!("`{name}` has no filename")))?;
        if found.is_some() {
            return Err(gui_err(
                deck,
                "geometry",
                format!(
                    "several STL files are combined in the GUI (`{name}` is the second): {export}"
                ),
            ));
        }
        found = Some(expand(file, dir));
    }
    Ok(found)
}

/// A GUI PSD: the deck keywords already hold the parameters of parametric ones; custom
/// ones have a file.
#[derive(Debug, Clone, PartialEq)]
pub struct GuiPsd {
    /// Its GUI name.
    pub name: String,
    /// Its custom file, resolved against the deck's folder.
    pub file: Option<PathBuf>,
}

/// The GUI PSD assigned to (`region` index, phase) in `ic_distributions` or
/// `bc_distributions` (`which`), e.g. `[[2, [[1, "Normal"]]]]`.
pub fn distribution(
    deck: &Deck,
    which: &str,
    region: u32,
    phase: u32,
    dir: &Path,
) -> Result<Option<GuiPsd>, DeckError> {
    let Some(list) = json(deck, which)? else {
        return Ok(None);
    };
    let bad = |m: &str| gui_err(deck, which, m.to_owned());
    let list = list
        .as_array()
        .ok_or_else(|| bad("expected [[region, [[phase, name], …]], …]"))?;
    let mut name = None;
    for item in list {
        let pair = item
            .as_array()
            .filter(|a| a.len() == 2)
            .ok_or_else(|| bad("expected [region, [[phase, name], …]] entries"))?;
        if pair[0].as_u64() != Some(u64::from(region)) {
            continue;
        }
        for ph in pair[1]
            .as_array()
            .ok_or_else(|| bad("expected [[phase, name], …]"))?
        {
            let p = ph
                .as_array()
                .filter(|a| a.len() == 2)
                .ok_or_else(|| bad("expected [phase, name] pairs"))?;
            if p[0].as_u64() == Some(u64::from(phase)) {
                name = p[1].as_str().map(str::to_owned);
            }
        }
    }
    let Some(name) = name else {
        return Ok(None);
    };
    let psds = json(deck, "psd")?.unwrap_or(Json::Null);
    let entry = psds.get(&name).ok_or_else(|| {
        gui_err(
            deck,
            which,
            format!("names PSD \"{name}\", which the GUI `psd` entry does not define"),
        )
    })?;
    let file = ["filename", "file"]
        .iter()
        .find_map(|k| entry.get(*k).and_then(Json::as_str))
        .map(|f| expand(f, dir));
    Ok(Some(GuiPsd { name, file }))
}
