//! Regenerate `data/geometry/silo.stl`: a flat-bottomed cylindrical silo with a central
//! orifice (the hopper generator with a 0.1 mm high "cone", i.e. a flat floor, no outlet
//! tube, open top and bottom), for the Beverloo discharge scene `data/scenes/silo_discharge.toml`.
//!
//! The shape is [`HopperSpec::polydem_silo`]. The test
//! `committed_silo_stl_is_regenerated_byte_identically` fails when the committed file
//! differs from what this writes.
//!
//! ```sh
//! cargo run --release -p polydem-geometry --example gen_silo            # writes data/geometry/silo.stl
//! cargo run --release -p polydem-geometry --example gen_silo -- out.stl # or another path
//! ```

use std::path::PathBuf;
use std::process::ExitCode;

use polydem_geometry::{HopperParams, HopperSpec, hopper, write_stl_ascii};

fn main() -> ExitCode {
    let path = std::env::args_os().nth(1).map_or_else(
        || {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../data/geometry/silo.stl"
            ))
        },
        PathBuf::from,
    );
    let spec = HopperSpec::polydem_silo();
    let params = match HopperParams::new(spec) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("gen_silo: error: {e}");
            return ExitCode::FAILURE;
        }
    };
    let mesh = hopper(&params);
    match write_stl_ascii(&path, &mesh, "polydem_silo") {
        Ok(()) => {
            eprintln!(
                "gen_silo: wrote {} ({} triangles)",
                path.display(),
                mesh.triangles.len()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("gen_silo: error: {e}");
            ExitCode::FAILURE
        }
    }
}
