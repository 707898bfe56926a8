//! polydem-mfix: MFiX decks (`.mfx`) as polydem scenes.
//!
//! - [`parse`]: the namelist-like syntax ([`parse::parse_deck`]) and the `#!MFIX-GUI` section.
//! - [`keywords`]: MFiX's whole keyword set (21.3's namelists and the 24.x/25.x additions) in
//!   three lists: used by the translation, irrelevant to a pure-DEM run (one table, with the
//!   reason), refused by name (away from its inactive value). Any other keyword is not an
//!   MFiX keyword: an error naming it, its line and the nearest MFiX keyword; one declared in
//!   an `usrnlst.inc` beside the deck is refused as needing MFiX's user routines.
//! - [`particles`]: `particle_input.dat`, versions 1.0 and 2.0, and MFiX 25's
//!   `particle_input.csv` (read first, as MFiX).
//! - [`translate`]: the deck as a [`polydem_scene::schema::SceneFile`] ([`Translation`]), with
//!   the notes a run logs (gas skipped, derived values). Decks that need the fluid are refused
//!   first ("CFD–DEM coupling is not supported (momentum_x_eq(0) = .True., ro_g0 = 1.2)"),
//!   then refusals, then unknown keywords.
//! - GUI geometry (`geometry_dict`): STLs placed and combined, implicit shapes sampled into a
//!   surface (marching tetrahedra), as MFiX's GUI builds `geometry.stl`; facets of zero area
//!   dropped with one warning.
//! - Moving walls (MFiX 24.2+, `translate/motion.rs`): keyframes (`.KF/keyframe_NNNN.csv`)
//!   as table signals, `omega_unit`, `bc_wall_vel`/`bc_wall_omega`/`bc_wall_rot_center` as a
//!   wall's surface velocity (each CG wall's own `geometry_NNNN.stl` when the deck has them),
//!   `is_type = 'STL'` internal surfaces as moving `[[geometry.mesh]]` walls; rigid particle
//!   groups (`des_rigid_motion` with `_vel`, `_omega`, `_rot_center`) as rigid phases.
//!
//! MFiX semantics follow shared/docs/mfix-semantics.md (MFiX 21.3) and, for the moving walls,
//! MFiX 25.2.1's source (`keyframe_mod.f`, `get_stl_data.f`'s `move_is_stl`).
//!
//! ```
//! let deck = polydem_mfix::parse::parse_deck("tstop = 0.5\nkn = 1.0d3\n", "t.mfx").unwrap();
//! assert_eq!(deck.keys["kn"][&vec![]].value, polydem_mfix::parse::Value::Number(1000.0));
//! ```

pub mod keywords;
pub mod parse;
pub mod particles;
pub mod translate;

mod gui;
mod mesh;

/// The file name ending of the wall mesh a translation writes beside the deck when the mesh
/// polydem runs differs from every file on disk (built from the GUI, placed, or cleaned):
/// `hopper_dem_3d.mfx` → `hopper_dem_3d.polydem.stl`.
pub const GEOMETRY_SUFFIX: &str = ".polydem.stl";

/// The geometry error's message with its file named once.
fn geometry_message(stl: &str, e: &polydem_geometry::GeometryError) -> String {
    let s = e.to_string();
    if s.contains(stl) {
        s
    } else {
        format!("{stl}: {s}")
    }
}

pub use translate::{Translation, load, translate};

/// `key` with its indices as a deck writes it: `ic_ep_s(2,1)`.
pub fn display_key(key: &str, idx: &[u32]) -> String {
    if idx.is_empty() {
        key.to_owned()
    } else {
        let i: Vec<String> = idx.iter().map(u32::to_string).collect();
        format!("{key}({})", i.join(","))
    }
}

/// Why a deck could not be read or translated. Every variant names the file and, where
/// there is one, the line and keyword. A variant that wraps another error prints it in its
/// own message and does not return it as its [`source`](std::error::Error::source), so a
/// chain of causes names each once.
#[derive(Debug, thiserror::Error)]
pub enum DeckError {
    /// The deck could not be read.
    #[error("cannot read deck {path}: {err}")]
    Read {
        /// The file.
        path: String,
        /// Why.
        err: std::io::Error,
    },
    /// A line does not parse.
    #[error("{file}:{line}: {msg}")]
    Syntax {
        /// The file.
        file: String,
        /// The line (1-based).
        line: usize,
        /// What is wrong.
        msg: String,
    },
    /// A keyword is set twice.
    #[error("{file}: `{key}` is set twice (lines {first} and {second})")]
    Duplicate {
        /// The file.
        file: String,
        /// The keyword with its indices.
        key: String,
        /// First line.
        first: usize,
        /// Second line.
        second: usize,
    },
    /// A keyword no list knows.
    #[error("{file}:{line}: unknown keyword `{key}` (nearest known keyword: `{nearest}`)")]
    Unknown {
        /// The file.
        file: String,
        /// The line.
        line: usize,
        /// The keyword.
        key: String,
        /// The nearest known keyword.
        nearest: String,
    },
    /// A keyword or value polydem cannot honour.
    #[error("{file}:{line}: `{key}` is not supported: {reason}")]
    Refused {
        /// The file.
        file: String,
        /// The line (0 when the keyword is absent and its MFiX default is refused).
        line: usize,
        /// The keyword (with indices) and value.
        key: String,
        /// Why, and what to do instead.
        reason: String,
    },
    /// The deck needs the fluid.
    #[error("{file}: CFD–DEM coupling is not supported ({why})")]
    Coupling {
        /// The file.
        file: String,
        /// The keywords that make it coupled, as `key = value, …`.
        why: String,
    },
    /// A value is missing, of the wrong kind or out of range.
    #[error("{file}:{line}: `{key}`: {msg}")]
    Invalid {
        /// The file.
        file: String,
        /// The line (0 for a missing keyword).
        line: usize,
        /// The keyword with its indices.
        key: String,
        /// What is wrong.
        msg: String,
    },
    /// The GUI section is malformed or names geometry that cannot be read.
    #[error("{file}:{line}: MFIX-GUI `{name}`: {msg}")]
    Gui {
        /// The file.
        file: String,
        /// The line of the GUI entry.
        line: usize,
        /// The GUI entry.
        name: String,
        /// What is wrong.
        msg: String,
    },
    /// The STL could not be read (its path printed once).
    #[error("{file}: geometry {}", geometry_message(.stl, .err))]
    Geometry {
        /// The deck.
        file: String,
        /// The STL.
        stl: String,
        /// Why.
        err: Box<polydem_geometry::GeometryError>,
    },
    /// A PSD could not be built.
    #[error("{file}: `{key}`: {err}")]
    Psd {
        /// The deck.
        file: String,
        /// The keyword group (`ic_psd_type(2,1)`).
        key: String,
        /// Why.
        err: Box<polydem_psd::PsdError>,
    },
    /// The translated scene is invalid (a bug of the translation, or a deck value the scene
    /// refuses).
    #[error("{file}: the translated scene is invalid: {err}")]
    Scene {
        /// The deck.
        file: String,
        /// Why.
        err: Box<polydem_scene::SceneError>,
    },
}
