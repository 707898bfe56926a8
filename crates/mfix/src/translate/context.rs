//! The shared context of the section translators: the deck and its folder, typed reads of
//! keywords (each error names the line and the keyword), and the geometry helpers several
//! sections use (region boxes, domain faces).

use std::path::Path;

use crate::parse::{Deck, Entry, Value};
use crate::{DeckError, display_key};

/// What a refusal of an absent keyword says in place of its value.
pub(super) const UNDEFINED_NOTE: &str = "MFiX default";

/// The axis names, in order.
pub(super) const AXES: [&str; 3] = ["x", "y", "z"];

/// An axis-aligned box as (low corner, high corner), m.
pub(super) type Corners = ([f64; 3], [f64; 3]);

/// The deck being translated and its folder (STL and PSD files are found there).
pub(super) struct Ctx<'a> {
    pub(super) deck: &'a Deck,
    pub(super) dir: &'a Path,
}

impl Ctx<'_> {
    pub(super) fn file(&self) -> String {
        self.deck.file.clone()
    }
    pub(super) fn entry(&self, key: &str, idx: &[u32]) -> Option<&Entry> {
        self.deck.keys.get(key).and_then(|m| m.get(idx))
    }
    pub(super) fn line(&self, key: &str, idx: &[u32]) -> usize {
        self.entry(key, idx).map_or(0, |e| e.line)
    }
    pub(super) fn invalid(&self, key: &str, idx: &[u32], msg: impl Into<String>) -> DeckError {
        DeckError::Invalid {
            file: self.file(),
            line: self.line(key, idx),
            key: display_key(key, idx),
            msg: msg.into(),
        }
    }
    pub(super) fn refused(&self, key: &str, idx: &[u32], reason: impl Into<String>) -> DeckError {
        let k = match self.entry(key, idx) {
            Some(e) => format!("{} = {}", display_key(key, idx), e.value),
            None => format!("{} ({UNDEFINED_NOTE})", display_key(key, idx)),
        };
        DeckError::Refused {
            file: self.file(),
            line: self.line(key, idx),
            key: k,
            reason: reason.into(),
        }
    }
    /// `key(idx)` read by `get`, or an error naming what it must be (`want`).
    fn typed<T>(
        &self,
        key: &str,
        idx: &[u32],
        want: &str,
        get: impl Fn(&Value) -> Option<T>,
    ) -> Result<Option<T>, DeckError> {
        match self.entry(key, idx) {
            None => Ok(None),
            Some(e) => get(&e.value).map(Some).ok_or_else(|| {
                self.invalid(
                    key,
                    idx,
                    format!("must be {want} (got {}: {})", e.value.kind(), e.value),
                )
            }),
        }
    }
    pub(super) fn real(&self, key: &str, idx: &[u32]) -> Result<Option<f64>, DeckError> {
        self.typed(key, idx, "a number", |v| match v {
            Value::Number(x) => Some(*x),
            _ => None,
        })
    }
    pub(super) fn need(&self, key: &str, idx: &[u32], what: &str) -> Result<f64, DeckError> {
        self.real(key, idx)?
            .ok_or_else(|| self.invalid(key, idx, format!("is required ({what})")))
    }
    pub(super) fn text(&self, key: &str, idx: &[u32]) -> Result<Option<String>, DeckError> {
        self.typed(key, idx, "a quoted string", |v| match v {
            Value::Text(s) => Some(s.trim().to_ascii_uppercase()),
            _ => None,
        })
    }
    pub(super) fn logical(&self, key: &str, idx: &[u32]) -> Result<Option<bool>, DeckError> {
        self.typed(key, idx, "a logical, .True. or .False.", |v| match v {
            Value::Logical(b) => Some(*b),
            _ => None,
        })
    }
    /// The first indices used with `key` (IC/BC numbers), sorted.
    pub(super) fn first_indices(&self, key: &str) -> Vec<u32> {
        let mut v: Vec<u32> = self
            .deck
            .keys
            .get(key)
            .map(|m| m.keys().filter_map(|i| i.first().copied()).collect())
            .unwrap_or_default();
        v.sort_unstable();
        v.dedup();
        v
    }
    /// A per-(region, phase) value that decks write as `key(r,m)` or, for one phase or
    /// one value per region, `key(r)`.
    pub(super) fn real_rm(&self, key: &str, r: u32, m: u32) -> Result<Option<f64>, DeckError> {
        match self.real(key, &[r, m])? {
            Some(x) => Ok(Some(x)),
            None => self.real(key, &[r]),
        }
    }
    pub(super) fn text_rm(&self, key: &str, r: u32, m: u32) -> Result<Option<String>, DeckError> {
        match self.text(key, &[r, m])? {
            Some(x) => Ok(Some(x)),
            None => self.text(key, &[r]),
        }
    }
    /// The region `r` of an IC, BC or monitor (`p` = "ic", "bc", "monitor"): `None` when
    /// none of its six coordinates is given; an error naming the first missing one, or a
    /// high side below its low side.
    pub(super) fn region_box(&self, p: &str, r: u32) -> Result<Option<Corners>, DeckError> {
        let keys = [
            ["x_w", "y_s", "z_b"].map(|s| format!("{p}_{s}")),
            ["x_e", "y_n", "z_t"].map(|s| format!("{p}_{s}")),
        ];
        let mut got = [[f64::NAN; 3]; 2];
        let mut any = false;
        for (side, ks) in keys.iter().enumerate() {
            for (a, k) in ks.iter().enumerate() {
                if let Some(x) = self.real(k, &[r])? {
                    got[side][a] = x;
                    any = true;
                }
            }
        }
        if !any {
            return Ok(None);
        }
        for (side, ks) in keys.iter().enumerate() {
            for (a, k) in ks.iter().enumerate() {
                if got[side][a].is_nan() {
                    return Err(self.invalid(
                        k,
                        &[r],
                        format!(
                            "is required: {} {r} is given by {p}_x_w … {p}_z_t (coordinates)",
                            p.to_ascii_uppercase()
                        ),
                    ));
                }
                if side == 1 && got[1][a] < got[0][a] {
                    return Err(self.invalid(
                        k,
                        &[r],
                        format!("is below {} ({})", keys[0][a], got[0][a]),
                    ));
                }
            }
        }
        Ok(Some((got[0], got[1])))
    }
}

/// A planar BC/IC box: the axis with zero extent.
pub(super) fn flat_axis(lo: [f64; 3], hi: [f64; 3]) -> Option<usize> {
    (0..3).find(|&a| lo[a] == hi[a])
}

/// A domain face's name: `x_min` (side 0) or `x_max` (side 1).
pub(super) fn face_name(axis: usize, side: usize) -> String {
    format!("{}_{}", AXES[axis], if side == 0 { "min" } else { "max" })
}

/// A point on a domain face and its normal into the domain.
pub(super) fn face_plane(
    lo: [f64; 3],
    hi: [f64; 3],
    axis: usize,
    side: usize,
) -> ([f64; 3], [f64; 3]) {
    let (mut point, mut normal) = (lo, [0.0; 3]);
    if side == 0 {
        normal[axis] = 1.0;
    } else {
        point[axis] = hi[axis];
        normal[axis] = -1.0;
    }
    (point, normal)
}

/// The two in-plane axes of a plane normal to `axis`, in the right-handed order.
pub(super) fn in_plane_axes(axis: usize) -> (usize, usize) {
    match axis {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    }
}
