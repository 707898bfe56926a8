//! Regenerate `data/geometry/drum.stl`: the closed drum of `data/scenes/rotating_drum.toml`
//! ([`POLYDEM_DRUM`]) as ASCII STL.
//!
//! ```sh
//! ./target/release/examples/gen_drum            # writes data/geometry/drum.stl
//! ./target/release/examples/gen_drum out.stl    # or another path
//! ```
//! The test `committed_drum_stl_is_regenerated_byte_identically` fails when the committed
//! file differs from what this writes.

use std::path::PathBuf;
use std::process::ExitCode;

use polydem_geometry::{POLYDEM_DRUM, POLYDEM_DRUM_STL_NAME, drum, write_stl_ascii};

fn main() -> ExitCode {
    let path = std::env::args_os().nth(1).map_or_else(
        || {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../data/geometry/drum.stl"
            ))
        },
        PathBuf::from,
    );
    let (c, r, l, n) = POLYDEM_DRUM;
    let mesh = drum(c, r, l, n);
    match write_stl_ascii(&path, &mesh, POLYDEM_DRUM_STL_NAME) {
        Ok(()) => {
            eprintln!(
                "gen_drum: wrote {} ({} triangles)",
                path.display(),
                mesh.triangles.len()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("gen_drum: error: {e}");
            ExitCode::FAILURE
        }
    }
}
