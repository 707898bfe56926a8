//! The gas: decks that need the fluid are refused; a gas that cannot move the particles is
//! skipped, with one note.

use super::context::Ctx;
use crate::parse::Value;
use crate::{DeckError, display_key};

/// Refuse decks that need the fluid; return the note for a skipped gas phase.
pub(super) fn check(cx: &Ctx) -> Result<Option<String>, DeckError> {
    for key in ["energy_eq"] {
        if cx.logical(key, &[])? == Some(true) {
            return Err(DeckError::Coupling {
                file: cx.file(),
                why: format!("{key} = .True. on line {}", cx.line(key, &[])),
            });
        }
    }
    if let Some(m) = cx.deck.keys.get("species_eq") {
        for (idx, e) in m {
            if e.value == Value::Logical(true) {
                return Err(DeckError::Coupling {
                    file: cx.file(),
                    why: format!(
                        "{} = .True. on line {}",
                        display_key("species_eq", idx),
                        e.line
                    ),
                });
            }
        }
    }
    if cx.logical("des_oneway_coupled", &[])? == Some(true) {
        return Err(DeckError::Coupling {
            file: cx.file(),
            why: format!(
                "des_oneway_coupled = .True. on line {}: the gas drives the particles",
                cx.line("des_oneway_coupled", &[])
            ),
        });
    }
    let ro_g0 = cx.real("ro_g0", &[])?;
    let mut on = Vec::new();
    for key in ["momentum_x_eq", "momentum_y_eq", "momentum_z_eq"] {
        match cx.logical(key, &[0])? {
            Some(true) => on.push(format!("{key}(0) = .True.")),
            None => on.push(format!("{key}(0) = .True. by default")),
            Some(false) => {}
        }
    }
    let gas_moves = match ro_g0 {
        Some(r) => r != 0.0,
        None => true,
    };
    if gas_moves && !on.is_empty() {
        let ro = match ro_g0 {
            Some(r) => format!("ro_g0 = {r}"),
            None => "ro_g0 undefined: ideal-gas density".to_owned(),
        };
        return Err(DeckError::Coupling {
            file: cx.file(),
            why: format!("{}, {ro}", on[0]),
        });
    }
    if ro_g0 == Some(0.0) {
        Ok(Some(
            "gas phase skipped: ro_g0 = 0, so the gas cannot move the particles (a pure granular run, as MFiX runs it)".to_owned(),
        ))
    } else {
        Ok(Some(
            "gas phase skipped: the gas momentum equations are off".to_owned(),
        ))
    }
}
