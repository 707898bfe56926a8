//! What a run needs from the `#!MFIX-GUI` section (JSON values): the geometry of
//! `geometry_dict` ([`geometry`]: one STL, or the mesh MFiX's GUI would build from its items),
//! and the PSD names and files of `psd` / `ic_distributions` / `bc_distributions`.

mod expr;
mod geometry;

pub use geometry::{GuiGeometry, geometry};

use std::path::{Path, PathBuf};

use serde_json::Value as Json;

use crate::DeckError;
use crate::parse::Deck;

pub(crate) fn gui_err(deck: &Deck, name: &str, msg: String) -> DeckError {
    DeckError::Gui {
        file: deck.file.clone(),
        line: deck.gui.get(name).map_or(0, |e| e.1),
        name: name.to_owned(),
        msg,
    }
}

pub(crate) fn json(deck: &Deck, name: &str) -> Result<Option<Json>, DeckError> {
    let Some((text, _)) = deck.gui.get(name) else {
        return Ok(None);
    };
    serde_json::from_str(text)
        .map(Some)
        .map_err(|e| gui_err(deck, name, format!("not valid JSON: {e}")))
}

pub(crate) fn expand(file: &str, dir: &Path) -> PathBuf {
    let f = file
        .replace("${proj_dir}/", "")
        .replace("${proj_dir}\\", "")
        .replace("${proj_dir}", "");
    let p = PathBuf::from(&f);
    if p.is_absolute() { p } else { dir.join(p) }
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
