//! The deck's verdict from its keywords, before anything is translated: refusals first (a
//! keyword refused by name away from its inactive value, a guarded keyword with a value
//! polydem cannot honour, a user keyword declared in `usrnlst.inc` beside the deck), then
//! keywords MFiX does not have (typos, with the nearest MFiX keyword). The first refusal
//! in the deck's line order is the error; the others are listed with it. The irrelevant
//! keywords are collected by reason for the log. (CFD–DEM coupling is decided before this,
//! in `gas.rs`: it is the one sentence that matters for a coupled deck.)

use std::collections::{BTreeMap, BTreeSet};

use super::context::Ctx;
use crate::keywords::{self, Class};
use crate::{DeckError, display_key};

/// The irrelevant keywords the deck sets, grouped by reason, in the table's order.
pub(super) type IrrelevantGroups = Vec<(&'static str, Vec<String>)>;

/// The reason reported for refused features set to their inactive value.
pub(super) const INACTIVE: &str =
    "features polydem refuses, set here to their inactive value, so they change nothing";

const USER_KEYWORD: &str = "a user keyword (declared in usrnlst.inc beside the deck): only MFiX's user routines (usr*.f) read it, and polydem cannot run them";

/// The keywords an `usrnlst.inc` declares in its NAMELIST statements (lower case).
pub fn usrnlst_keywords(text: &str) -> BTreeSet<String> {
    // Comments off, continuation lines (free form `&`, fixed form column 6) joined.
    let mut joined = String::new();
    for raw in text.lines() {
        let line = raw.split('!').next().unwrap_or("");
        let b = line.as_bytes();
        let fixed_continuation =
            b.len() > 6 && b[..5].iter().all(|c| *c == b' ') && !matches!(b[5], b' ' | b'0');
        let line = if fixed_continuation { &line[6..] } else { line };
        let line = line.trim();
        let line = line.strip_prefix('&').unwrap_or(line);
        if let Some(l) = line.strip_suffix('&') {
            joined.push_str(l);
            joined.push(' ');
        } else if fixed_continuation {
            // The continued statement's newline was already written: take it back.
            if joined.ends_with('\n') {
                joined.pop();
            }
            joined.push_str(line);
            joined.push('\n');
        } else {
            joined.push_str(line);
            joined.push('\n');
        }
    }
    let mut out = BTreeSet::new();
    for stmt in joined.lines() {
        let lower = stmt.to_ascii_lowercase();
        let Some(rest) = lower.trim_start().strip_prefix("namelist") else {
            continue;
        };
        // `/ group /` then the names.
        let mut parts = rest.splitn(3, '/');
        let (Some(before), Some(_group), Some(names)) = (parts.next(), parts.next(), parts.next())
        else {
            continue;
        };
        if !before.trim().is_empty() {
            continue;
        }
        for n in names.split(',') {
            let n = n.trim();
            if !n.is_empty() && n.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                out.insert(n.to_owned());
            }
        }
    }
    out
}

/// One refused keyword of the deck.
struct Refused {
    line: usize,
    key: String,
    reason: String,
}

/// Check every keyword: refusals first, then unknown keywords; collect the irrelevant ones.
pub(super) fn check(cx: &Ctx) -> Result<IrrelevantGroups, DeckError> {
    let user = match std::fs::read_to_string(cx.dir.join("usrnlst.inc")) {
        Ok(t) => usrnlst_keywords(&t),
        Err(_) => BTreeSet::new(),
    };
    let mut refused: Vec<Refused> = Vec::new();
    let mut unknown: Option<(usize, String, String)> = None;
    let mut groups: BTreeMap<&'static str, Vec<String>> = BTreeMap::new();
    let mut inactive: Vec<String> = Vec::new();
    for (key, slots) in &cx.deck.keys {
        let class = keywords::class(key);
        let mut counted = false;
        for (idx, e) in slots {
            let shown = format!("{} = {}", display_key(key, idx), e.value);
            let mut refuse = |reason: &str| {
                refused.push(Refused {
                    line: e.line,
                    key: shown.clone(),
                    reason: reason.to_owned(),
                });
            };
            match class {
                Some(Class::Used) => {
                    if let Some(g) = keywords::guard(key)
                        && !g.harmless.accepts(&e.value)
                    {
                        refuse(g.reason);
                    }
                }
                Some(Class::Irrelevant(reason)) => {
                    if !counted {
                        groups.entry(reason).or_default().push(key.clone());
                        counted = true;
                    }
                }
                Some(Class::Refused { reason, harmless }) => {
                    if harmless.accepts(&e.value) {
                        if !counted {
                            inactive.push(key.clone());
                            counted = true;
                        }
                    } else {
                        refuse(reason);
                    }
                }
                None if user.contains(key) => refuse(USER_KEYWORD),
                None => {
                    if unknown.as_ref().is_none_or(|u| e.line < u.0) {
                        unknown = Some((e.line, display_key(key, idx), key.clone()));
                    }
                }
            }
        }
    }
    refused.sort_by(|a, b| (a.line, &a.key).cmp(&(b.line, &b.key)));
    if let Some(first) = refused.first() {
        let mut reason = first.reason.clone();
        let others: Vec<String> = refused[1..]
            .iter()
            .take(6)
            .map(|r| format!("{} (line {})", r.key, r.line))
            .collect();
        if !others.is_empty() {
            let more = refused.len() - 1 - others.len();
            reason.push_str(&format!(
                "; also refused in this deck: {}{}",
                others.join(", "),
                if more > 0 {
                    format!(" and {more} more")
                } else {
                    String::new()
                }
            ));
        }
        return Err(DeckError::Refused {
            file: cx.file(),
            line: first.line,
            key: first.key.clone(),
            reason,
        });
    }
    if let Some((line, key, bare)) = unknown {
        return Err(DeckError::Unknown {
            file: cx.file(),
            line,
            key,
            nearest: keywords::nearest(&bare).to_owned(),
        });
    }
    // In the table's order; the inactive refused features last.
    let mut out: IrrelevantGroups = keywords::IRRELEVANT
        .iter()
        .filter_map(|g| groups.remove(g.reason).map(|k| (g.reason, k)))
        .collect();
    if !inactive.is_empty() {
        out.push((INACTIVE, inactive));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn usrnlst_names_are_read_from_namelist_statements() {
        let free = "!  comment NAMELIST / X / NOT_ME\n      DOUBLE PRECISION DUMMY_DPA\n\
                    !      COMMON / USR_DATA_L / READ_KF\n      NAMELIST / USR_INPUT_DATA / DUMMY_DPA, READ_KF, &\n        SPEED\n";
        let k = usrnlst_keywords(free);
        assert_eq!(
            k.into_iter().collect::<Vec<_>>(),
            vec!["dummy_dpa", "read_kf", "speed"]
        );
        // Fixed form: a character in column 6 continues the statement.
        let fixed = "      NAMELIST / USR_INPUT_DATA / A1,\n     &  B2\n";
        assert_eq!(usrnlst_keywords(fixed).len(), 2);
    }
}
