//! The deck's verdict from its keywords alone: every keyword known, none refused by name;
//! the irrelevant ones collected by reason for the log.

use std::collections::BTreeMap;

use super::context::Ctx;
use crate::{DeckError, display_key, keywords};

/// The irrelevant keywords the deck sets, grouped by reason, in the table's order.
pub(super) type IrrelevantGroups = Vec<(&'static str, Vec<String>)>;

/// Check every keyword is known and none is refused; collect the irrelevant ones.
pub(super) fn check_keywords(cx: &Ctx) -> Result<IrrelevantGroups, DeckError> {
    let mut groups: BTreeMap<&'static str, Vec<String>> = BTreeMap::new();
    for (key, slots) in &cx.deck.keys {
        let (idx, first) = slots
            .iter()
            .next()
            .map(|(i, e)| (i.clone(), e.line))
            .unzip();
        let idx = idx.unwrap_or_default();
        let line = first.unwrap_or(0);
        if let Some(reason) = keywords::refusal(key) {
            return Err(DeckError::Refused {
                file: cx.file(),
                line,
                key: display_key(key, &idx),
                reason: reason.to_owned(),
            });
        }
        if let Some(reason) = keywords::irrelevant_reason(key) {
            groups.entry(reason).or_default().push(key.clone());
            continue;
        }
        if !keywords::is_known(key) {
            return Err(DeckError::Unknown {
                file: cx.file(),
                line,
                key: display_key(key, &idx),
                nearest: keywords::nearest(key).to_owned(),
            });
        }
    }
    // In the table's order.
    Ok(keywords::IRRELEVANT
        .iter()
        .filter_map(|g| groups.remove(g.reason).map(|k| (g.reason, k)))
        .collect())
}
