//! Every MFiX keyword, classified: used by the translation ([`USED`]), irrelevant to a
//! pure-DEM run with the reason ([`IRRELEVANT`]), or refused by name with the reason
//! ([`REFUSED`]; some only away from their inactive value, e.g. `keyframe(1) = .False.`).
//! Used keywords whose value polydem cannot honour are guarded ([`GUARDS`]:
//! `call_usr = .True.`, `units = 'CGS'`, …).
//!
//! The set is MFiX 21.3's namelist declarations (`model/include/*.inc`: run control,
//! physical and numerical parameters, geometry, gas and solids phases, TFM solids,
//! initial and boundary conditions, internal surfaces, point sources, output control,
//! user hooks, chemistry, DMP/batch control, DES, cut-cell grid, QMOMK, legacy, monitors)
//! and the additions of MFiX 24.x/25.x (keyframes, moving walls `bc_wall_*`/`is_wall_*`,
//! `des_rigid_motion*`, BC ramps, SuperDEM and glued spheres, `vtk_t_start`, …). A keyword
//! in none of the lists is not an MFiX keyword: an error naming it, its line and the
//! nearest MFiX keyword.

mod irrelevant;
mod refused;
mod used;

pub use irrelevant::IRRELEVANT;
pub use refused::{GUARDS, REFUSED};
pub use used::USED;

use crate::parse::Value;

/// Why a group of keywords cannot change a pure-DEM result.
pub struct Irrelevant {
    /// The reason, one line.
    pub reason: &'static str,
    /// The keywords.
    pub keys: &'static [&'static str],
}

/// When a refused keyword's value is inactive (MFiX's default or "off"), so that setting it
/// changes nothing and the deck is not refused for it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Harmless {
    /// Every value is refused.
    Never,
    /// `.False.` is inactive.
    False,
    /// `.True.` is inactive.
    True,
    /// This number is inactive (0 for a rate or a speed, 1 for a statistical weight).
    Number(f64),
    /// This text is inactive (compared case-insensitively, blanks trimmed).
    Text(&'static str),
}

impl Harmless {
    /// Whether `v` is the inactive value.
    pub fn accepts(self, v: &Value) -> bool {
        match (self, v) {
            (Harmless::Never, _) => false,
            (Harmless::False, Value::Logical(b)) => !*b,
            (Harmless::True, Value::Logical(b)) => *b,
            (Harmless::Number(x), Value::Number(y)) => x == *y,
            (Harmless::Text(t), Value::Text(s)) => s.trim().eq_ignore_ascii_case(t),
            _ => false,
        }
    }
}

/// A group of keywords polydem refuses, with the reason and their inactive value.
pub struct Refusal {
    /// Why, and what to do instead.
    pub reason: &'static str,
    /// The value that changes nothing.
    pub harmless: Harmless,
    /// The keywords.
    pub keys: &'static [&'static str],
}

/// What a deck's keyword is to polydem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Class {
    /// Read by the translation.
    Used,
    /// Cannot change a pure-DEM run (the reason).
    Irrelevant(&'static str),
    /// Refused unless at its inactive value.
    Refused {
        /// Why.
        reason: &'static str,
        /// Its inactive value.
        harmless: Harmless,
    },
}

/// The class of `key`, `None` for a keyword MFiX does not have.
pub fn class(key: &str) -> Option<Class> {
    if USED.contains(&key) {
        return Some(Class::Used);
    }
    if let Some(r) = irrelevant_reason(key) {
        return Some(Class::Irrelevant(r));
    }
    REFUSED
        .iter()
        .find(|g| g.keys.contains(&key))
        .map(|g| Class::Refused {
            reason: g.reason,
            harmless: g.harmless,
        })
}

/// The guard of a used keyword whose value polydem cannot honour (`call_usr`, `units`, …).
pub fn guard(key: &str) -> Option<&'static Refusal> {
    GUARDS.iter().find(|g| g.keys.contains(&key))
}

/// Is `key` an MFiX keyword (used, irrelevant or refused)?
pub fn is_known(key: &str) -> bool {
    class(key).is_some()
}

/// The reason `key` cannot change a pure-DEM result, if it is in that table.
pub fn irrelevant_reason(key: &str) -> Option<&'static str> {
    IRRELEVANT
        .iter()
        .find(|g| g.keys.contains(&key))
        .map(|g| g.reason)
}

/// The reason `key` is refused (away from its inactive value), if it is.
pub fn refusal(key: &str) -> Option<&'static str> {
    REFUSED
        .iter()
        .find(|g| g.keys.contains(&key))
        .map(|g| g.reason)
}

/// Every MFiX keyword polydem knows, in table order.
pub fn all() -> impl Iterator<Item = &'static str> {
    USED.iter()
        .copied()
        .chain(IRRELEVANT.iter().flat_map(|g| g.keys.iter().copied()))
        .chain(REFUSED.iter().flat_map(|g| g.keys.iter().copied()))
}

/// The MFiX keyword nearest to `key` (Levenshtein distance on the names; ties by name).
pub fn nearest(key: &str) -> &'static str {
    all()
        .min_by_key(|k| (strsim::levenshtein(key, k), *k))
        .unwrap_or("tstop")
}

/// The table of irrelevant keywords as Markdown (README's table is checked against it).
pub fn irrelevant_table_markdown() -> String {
    let mut s = String::from("| keywords | why they cannot change a pure-DEM run |\n|---|---|\n");
    for g in IRRELEVANT {
        let keys: Vec<String> = g.keys.iter().map(|k| format!("`{k}`")).collect();
        s.push_str(&format!("| {} | {} |\n", keys.join(", "), g.reason));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_keyword_is_in_two_lists_and_guards_are_used_keywords() {
        let mut all: Vec<&str> = super::all().collect();
        let n = all.len();
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), n, "a keyword is listed twice");
        assert!(all.iter().all(|k| *k == k.to_ascii_lowercase()));
        for g in GUARDS {
            for k in g.keys {
                assert_eq!(class(k), Some(Class::Used), "guard of {k}");
            }
        }
    }

    #[test]
    fn the_keywords_of_the_issue_are_mfix_keywords() {
        // The keywords the MFiX 21.3 DEM tutorials set that an earlier table lacked.
        for k in [
            "resid_string",
            "ppo",
            "phip",
            "ppg_den",
            "vtk_u_g",
            "vtk_v_g",
            "vtk_w_g",
            "vtk_geo",
            "nfactor",
            "ps_massflow_g",
            "ps_x_w",
            "is_type",
            "is_x_w",
            "leq_pc",
            "keyframe",
            "kf_keyword",
            "is_wall_omega",
            "bc_wall_vel",
            "des_rigid_motion",
            "cgp_stat_wt",
            "cgp_d_p0",
        ] {
            assert!(is_known(k), "{k}");
        }
        // polydem's former names for coarse graining are not MFiX's.
        assert!(!is_known("cg_stat_wt") && !is_known("cgdem"));
        assert_eq!(nearest("cg_stat_wt"), "cgp_stat_wt");
    }

    #[test]
    fn nearest_finds_a_typo() {
        assert_eq!(nearest("tsotp"), "tstop");
        assert_eq!(nearest("des_en_inptu"), "des_en_input");
        assert_eq!(nearest("kn_ww"), "kn_w");
    }

    #[test]
    fn inactive_values_are_harmless() {
        assert!(Harmless::False.accepts(&Value::Logical(false)));
        assert!(!Harmless::False.accepts(&Value::Logical(true)));
        assert!(Harmless::Number(1.0).accepts(&Value::Number(1.0)));
        assert!(!Harmless::Number(1.0).accepts(&Value::Number(8.0)));
        assert!(Harmless::Text("SI").accepts(&Value::Text(" si ".into())));
        assert!(!Harmless::Never.accepts(&Value::Logical(false)));
    }
}
