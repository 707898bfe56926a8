//! STL walls and procedural shapes for polydem: reading and writing STL, an MFiX-style hopper
//! and a box; [`TriangleMesh`], the one triangle-mesh model (welded vertices, unit normals,
//! adjacency built once); and [`WallMesh`], a triangle mesh as a wall with BVH-backed queries
//! (closest point with feature, triangles within a radius, distance, inside/outside, volume).
//!
//! Data flow: an STL file ([`read_stl`]) or a procedural shape ([`hopper`], [`box_mesh`]) gives
//! a plain [`MeshData`]. [`TriangleMesh`] welds it (merging vertices within a tolerance, or,
//! for the solver's walls, only bit-identical ones) and builds the adjacency once;
//! [`WallMesh::new`] adds a parry3d-f64 `TriMesh` and caps over open boundary loops, and
//! reports topology problems in [`MeshDiagnostics`] rather than failing.
//!
//! Where each job lives: `stl.rs` (files), `shapes.rs` (box, hopper), `closest.rs` (closest
//! point of a triangle), `mesh/` (the model: `weld.rs`, `adjacency.rs`), `wall/` (the wall:
//! `diagnostics.rs`, `closure.rs` with the inside test, `queries.rs`, `volume.rs`).
//!
//! Units: metres throughout.
//!
//! ```
//! use polydem_geometry::{hopper, HopperParams, Point3, WallMesh};
//!
//! let wall = WallMesh::new(&hopper(&HopperParams::mfix_tutorial())).unwrap();
//! // Open at the inlet (y = 0.16 m) and outlet (y = −0.013 m): two capped loops.
//! assert_eq!(wall.diagnostics().boundary_loops.len(), 2);
//! assert!(wall.is_inside(&Point3::new(0.0625, 0.1, 0.0625)));
//! assert!(!wall.is_inside(&Point3::new(0.0625, 0.17, 0.0625)));
//! // The axis is 62.5 mm from the cylinder's vertex lines, a bit less from its flat facets.
//! assert!((wall.distance(&Point3::new(0.0625, 0.1, 0.0625)) - 0.0625).abs() < 2e-4);
//! assert!((wall.enclosed_volume() - 1.713e-3).abs() < 1e-5);
//! ```

#![warn(missing_docs)]

mod closest;
mod error;
mod mesh;
mod shapes;
mod stl;
mod wall;

pub use closest::{TriFeature, closest_point_triangle};
pub use error::GeometryError;
pub use mesh::{EdgeRef, MERGE_TOLERANCE_REL, TriangleMesh};
pub use polydem_core::{MeshData, Point3, Vec3};
pub use shapes::{
    HopperParams, HopperSpec, MFIX_HOPPER_STL_NAME, POLYDEM_DRUM, POLYDEM_DRUM_STL_NAME, box_mesh,
    drum, hopper,
};
pub use stl::{
    StlData, StlFormat, parse_stl_bytes, read_stl, read_stl_data, write_stl_ascii,
    write_stl_ascii_to, write_stl_binary, write_stl_binary_to,
};
pub use wall::{BoundaryLoop, MeshDiagnostics, Orientation, WallMesh};
