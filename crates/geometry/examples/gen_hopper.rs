//! Regenerate `data/geometry/hopper.stl`: the MFiX `hopper_massinflow_psd` hopper
//! ([`HopperParams::mfix_tutorial`]) as ASCII STL.
//!
//! ```sh
//! cargo run --release -p polydem-geometry --example gen_hopper            # writes data/geometry/hopper.stl
//! cargo run --release -p polydem-geometry --example gen_hopper -- out.stl # or another path
//! ```
//! The test `committed_hopper_stl_is_regenerated_byte_identically` fails when the committed
//! file differs from what this writes.

use std::path::PathBuf;
use std::process::ExitCode;

use polydem_geometry::{HopperParams, MFIX_HOPPER_STL_NAME, hopper, write_stl_ascii};

fn main() -> ExitCode {
    let path = std::env::args_os().nth(1).map_or_else(
        || {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../data/geometry/hopper.stl"
            ))
        },
        PathBuf::from,
    );
    let mesh = hopper(&HopperParams::mfix_tutorial());
    match write_stl_ascii(&path, &mesh, MFIX_HOPPER_STL_NAME) {
        Ok(()) => {
            eprintln!(
                "gen_hopper: wrote {} ({} triangles)",
                path.display(),
                mesh.triangles.len()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("gen_hopper: error: {e}");
            ExitCode::FAILURE
        }
    }
}
