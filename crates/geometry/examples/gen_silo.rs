//! Regenerate `data/geometry/silo.stl`: a flat-bottomed cylindrical silo with a central
//! orifice (the hopper generator with a 0.1 mm high "cone", i.e. a flat floor, no outlet
//! tube, open top and bottom), for the Beverloo discharge scene `data/scenes/silo_discharge.toml`.
//!
//! Axis along y at x = z = 0.025 m; regular 32-gon, circumradius 25 mm (silo) and 10 mm
//! (orifice: equal-area diameter 19.936 mm); floor at y = 0 (to 0.1 mm at the wall); top at
//! y = 0.09 m; normals inward.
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
    let spec = HopperSpec {
        axis_x: 0.025,
        axis_z: 0.025,
        cylinder_radius: 0.025,
        orifice_radius: 0.01,
        y_outlet_bottom: 0.0,
        y_cone_bottom: 0.0,
        y_cone_top: 1e-4,
        y_top: 0.09,
        segments: 32,
        angle_offset: 0.0,
        cylinder_bands: 4,
        cone_bands: 1,
        outlet_bands: 1,
        open_top: true,
        open_bottom: true,
        inward_normals: true,
    };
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
