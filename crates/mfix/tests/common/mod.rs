//! Helpers shared by the deck tests.
#![allow(dead_code)] // each test binary uses some of them

use std::path::Path;

use polydem_mfix::{DeckError, Translation, parse::parse_deck, translate};

/// Translate a deck given as text (named `t.mfx` in errors, files beside it looked up in `.`).
pub fn deck(text: &str) -> Result<Translation, DeckError> {
    translate(&parse_deck(text, "t.mfx")?, Path::new("."))
}

/// Assert that the translation was refused with an error containing every needle.
#[track_caller]
pub fn refused(r: Result<Translation, DeckError>, needles: &[&str]) {
    let e = match r {
        Ok(_) => panic!("accepted; expected an error with {needles:?}"),
        Err(e) => e.to_string(),
    };
    for n in needles {
        assert!(e.contains(n), "`{n}` not in: {e}");
    }
}
