//! Write a flat-bottomed cylindrical silo with a central circular orifice as an ASCII STL:
//! the shape of `data/geometry/silo.stl` ([`HopperSpec::polydem_silo`]) at any size, for the
//! Beverloo series of `scripts/validate_beverloo.sh`.
//!
//! ```sh
//! silo_stl OUT.stl SILO_RADIUS ORIFICE_RADIUS HEIGHT [SEGMENTS=48]
//! ```
//!
//! Radii are circumradii of the regular polygon (metres); the axis is vertical (y) at
//! x = z = SILO_RADIUS, so the silo fills [0, 2 SILO_RADIUS] in x and z; the floor is at y = 0
//! (a "cone" 0.1 mm high), the top at y = HEIGHT, open top and bottom, inward normals. The
//! orifice's equal-area diameter is printed on stdout (the polygon's area as a circle's).

use std::f64::consts::PI;
use std::path::PathBuf;
use std::process::ExitCode;

use polydem_geometry::{HopperParams, HopperSpec, hopper, write_stl_ascii};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if !(4..=5).contains(&args.len()) {
        eprintln!("usage: silo_stl OUT.stl SILO_RADIUS ORIFICE_RADIUS HEIGHT [SEGMENTS=48]");
        return ExitCode::from(2);
    }
    let num = |i: usize, name: &str| -> Result<f64, String> {
        args[i]
            .parse::<f64>()
            .map_err(|e| format!("{name} `{}`: {e}", args[i]))
    };
    let parsed = (|| -> Result<(f64, f64, f64, u32), String> {
        let segments = match args.get(4) {
            Some(s) => s
                .parse::<u32>()
                .map_err(|e| format!("SEGMENTS `{s}`: {e}"))?,
            None => 48,
        };
        Ok((
            num(1, "SILO_RADIUS")?,
            num(2, "ORIFICE_RADIUS")?,
            num(3, "HEIGHT")?,
            segments,
        ))
    })();
    let (radius, orifice, height, segments) = match parsed {
        Ok(v) => v,
        Err(e) => {
            eprintln!("silo_stl: error: {e}");
            return ExitCode::from(2);
        }
    };
    let spec = HopperSpec {
        axis_x: radius,
        axis_z: radius,
        cylinder_radius: radius,
        orifice_radius: orifice,
        y_top: height,
        segments,
        cylinder_bands: 4,
        ..HopperSpec::polydem_silo()
    };
    let params = match HopperParams::new(spec) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("silo_stl: error: {e}");
            return ExitCode::FAILURE;
        }
    };
    let mesh = hopper(&params);
    let path = PathBuf::from(&args[0]);
    if let Err(e) = write_stl_ascii(&path, &mesh, "polydem_silo") {
        eprintln!("silo_stl: error: {e}");
        return ExitCode::FAILURE;
    }
    let n = f64::from(segments);
    let area = 0.5 * n * orifice * orifice * (2.0 * PI / n).sin();
    println!("{:.9e}", 2.0 * (area / PI).sqrt());
    ExitCode::SUCCESS
}
