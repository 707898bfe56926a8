//! STL reading and writing: round trips, format detection, typed errors naming the file.

use polydem_geometry::{
    GeometryError, HopperParams, MeshData, StlFormat, box_mesh, hopper, parse_stl_bytes, read_stl,
    read_stl_data, write_stl_ascii, write_stl_binary, write_stl_binary_to,
};

use crate::common::temp_dir;

/// Corner coordinates of every triangle, in order: what must survive a round trip whatever the
/// vertex numbering.
fn corners(m: &MeshData) -> Vec<[[f64; 3]; 3]> {
    m.triangles
        .iter()
        .map(|t| t.map(|k| m.vertices[k as usize]))
        .collect()
}

#[test]
fn ascii_round_trip_is_bit_identical() {
    let dir = temp_dir("ascii_rt");
    let mesh = hopper(&HopperParams::mfix_tutorial());
    let path = dir.join("h.stl");
    write_stl_ascii(&path, &mesh, "hopper").unwrap();
    let back = read_stl_data(&path).unwrap();
    assert_eq!(back.format, StlFormat::Ascii);
    assert_eq!(back.name.as_deref(), Some("hopper"));
    // Shortest round-trip decimals: every coordinate reads back to the same f64 bits.
    assert_eq!(corners(&back.mesh), corners(&mesh));
    // All hopper vertices are distinct, so the reader shares exactly the same number.
    assert_eq!(back.mesh.vertices.len(), mesh.vertices.len());
    assert!(back.normal_winding_mismatches().is_empty());
    // Writing the read mesh again gives the same bytes (deterministic writer).
    let path2 = dir.join("h2.stl");
    write_stl_ascii(&path2, &back.mesh, "hopper").unwrap();
    assert_eq!(
        std::fs::read(&path).unwrap(),
        std::fs::read(&path2).unwrap()
    );
}

#[test]
fn binary_round_trip_rounds_to_f32_exactly() {
    let dir = temp_dir("binary_rt");
    let mesh = hopper(&HopperParams::mfix_tutorial());
    let path = dir.join("h.stl");
    write_stl_binary(&path, &mesh).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(bytes.len(), 84 + 50 * mesh.triangles.len());
    let back = read_stl_data(&path).unwrap();
    assert_eq!(back.format, StlFormat::Binary);
    let expected: Vec<[[f64; 3]; 3]> = corners(&mesh)
        .into_iter()
        .map(|t| t.map(|p| p.map(|x| f64::from(x as f32))))
        .collect();
    assert!(corners(&back.mesh) == expected);
    assert!(back.normal_winding_mismatches().is_empty());
    // Second round trip keeps the (already f32) coordinates exactly. (The stored normals may
    // change in the last f32 bit: they are recomputed from the rounded vertices.)
    let mut again = Vec::new();
    write_stl_binary_to(&mut again, &back.mesh).unwrap();
    let back2 = parse_stl_bytes(&again, "again.stl").unwrap();
    assert!(corners(&back2.mesh) == corners(&back.mesh));
}

#[test]
fn binary_file_whose_header_starts_with_solid_is_read_as_binary() {
    let mesh = box_mesh([0.0; 3], [1.0, 2.0, 3.0], false);
    let mut bytes = Vec::new();
    write_stl_binary_to(&mut bytes, &mesh).unwrap();
    bytes[..11].copy_from_slice(b"solid trap ");
    let back = parse_stl_bytes(&bytes, "trap.stl").unwrap();
    assert_eq!(back.format, StlFormat::Binary);
    assert_eq!(corners(&back.mesh), corners(&mesh));
}

#[test]
fn ascii_reader_accepts_multiple_solids_blank_lines_and_upper_case() {
    let text = "  SOLID a\n\n facet normal 0 0 1\n outer loop\n vertex 0 0 0\n vertex 1 0 0\n vertex 0 1 0\n endloop\n endfacet\nendsolid a\n\
                solid b\nfacet normal 0 0 0\nouter loop\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n";
    let d = parse_stl_bytes(text.as_bytes(), "two.stl").unwrap();
    assert_eq!(d.mesh.triangles.len(), 2);
    // The two facets share two vertices.
    assert_eq!(d.mesh.vertices.len(), 4);
    assert_eq!(d.name.as_deref(), Some("a"));
}

fn err_of(bytes: &[u8], name: &str) -> GeometryError {
    parse_stl_bytes(bytes, name).unwrap_err()
}

const TRI: &str = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";

#[test]
fn missing_file_is_an_io_error_naming_the_file() {
    let e = read_stl(std::path::Path::new("/nonexistent/dir/walls.stl")).unwrap_err();
    assert!(matches!(e, GeometryError::Io { .. }), "{e:?}");
    assert!(e.to_string().contains("/nonexistent/dir/walls.stl"), "{e}");
}

#[test]
fn truncated_binary_is_reported_with_sizes() {
    let mesh = box_mesh([0.0; 3], [1.0; 3], false);
    let mut bytes = Vec::new();
    write_stl_binary_to(&mut bytes, &mesh).unwrap();
    let cut = &bytes[..bytes.len() - 7];
    match err_of(cut, "cut.stl") {
        GeometryError::BinaryTruncated {
            source_name,
            triangles,
            expected_bytes,
            actual_bytes,
        } => {
            assert_eq!(source_name, "cut.stl");
            assert_eq!(triangles, 12);
            assert_eq!(expected_bytes, 684);
            assert_eq!(actual_bytes, 677);
        }
        e => panic!("{e:?}"),
    }
    // Shorter than the header.
    assert!(matches!(
        err_of(&bytes[..50], "h.stl"),
        GeometryError::BinaryTruncated {
            actual_bytes: 50,
            ..
        }
    ));
    // Trailing junk: neither ASCII nor a consistent binary file.
    let mut long = bytes.clone();
    long.extend_from_slice(b"junk");
    assert!(matches!(
        err_of(&long, "long.stl"),
        GeometryError::NotStl { .. }
    ));
}

#[test]
fn garbage_ascii_names_file_and_line() {
    let bad = TRI.replace("vertex 1 0 0", "vertex 1 zero 0");
    match err_of(bad.as_bytes(), "bad.stl") {
        GeometryError::AsciiSyntax {
            source_name,
            line,
            expected,
            found,
        } => {
            assert_eq!(
                (source_name.as_str(), line, expected, found.as_str()),
                ("bad.stl", 5, "a number", "zero")
            );
        }
        e => panic!("{e:?}"),
    }
    let bad = TRI.replace("outer loop", "outer space");
    let e = err_of(bad.as_bytes(), "bad.stl");
    assert!(
        matches!(e, GeometryError::AsciiSyntax { line: 3, .. }),
        "{e:?}"
    );
    assert!(
        e.to_string()
            .starts_with("bad.stl:3: expected `outer loop`"),
        "{e}"
    );
    // Cut short inside a facet.
    let cut = &TRI[..TRI.find("endloop").unwrap()];
    let e = err_of(cut.as_bytes(), "cut.stl");
    assert!(
        matches!(
            e,
            GeometryError::AsciiSyntax {
                expected: "`endloop`",
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("end of file"), "{e}");
    // Random text.
    let e = err_of(
        b"hello, world, this is not an STL file at all, not even close; it is text\n",
        "t.stl",
    );
    assert!(
        matches!(
            e,
            GeometryError::NotStl { .. } | GeometryError::BinaryTruncated { .. }
        ),
        "{e:?}"
    );
}

#[test]
fn zero_triangles_is_an_error() {
    let e = err_of(b"solid empty\nendsolid empty\n", "empty.stl");
    assert!(matches!(e, GeometryError::NoTriangles { .. }), "{e:?}");
    assert!(e.to_string().contains("empty.stl"));
    let mut bin = vec![0u8; 84];
    bin[80..84].copy_from_slice(&0u32.to_le_bytes());
    assert!(matches!(
        err_of(&bin, "e.stl"),
        GeometryError::NoTriangles { .. }
    ));
    assert!(matches!(
        err_of(b"", "zero.stl"),
        GeometryError::BinaryTruncated {
            actual_bytes: 0,
            ..
        }
    ));
}

#[test]
fn degenerate_and_nan_triangles_are_errors() {
    let collinear = TRI.replace("vertex 0 1 0", "vertex 2 0 0");
    let e = err_of(collinear.as_bytes(), "deg.stl");
    assert!(
        matches!(e, GeometryError::DegenerateTriangle { triangle: 0, .. }),
        "{e:?}"
    );
    assert!(e.to_string().contains("deg.stl"));
    let repeated = TRI.replace("vertex 0 1 0", "vertex 1 0 0");
    assert!(matches!(
        err_of(repeated.as_bytes(), "r.stl"),
        GeometryError::DegenerateTriangle { .. }
    ));
    let nan = TRI.replace("vertex 0 1 0", "vertex 0 NaN 0");
    let e = err_of(nan.as_bytes(), "nan.stl");
    assert!(
        matches!(
            e,
            GeometryError::NonFiniteCoordinate {
                triangle: 0,
                line: Some(6),
                ..
            }
        ),
        "{e:?}"
    );
    assert!(
        e.to_string().contains("nan.stl") && e.to_string().contains("line 6"),
        "{e}"
    );
    let inf = TRI.replace("vertex 0 1 0", "vertex 0 inf 0");
    assert!(matches!(
        err_of(inf.as_bytes(), "i.stl"),
        GeometryError::NonFiniteCoordinate { .. }
    ));
    // Binary NaN.
    let mesh = box_mesh([0.0; 3], [1.0; 3], false);
    let mut bytes = Vec::new();
    write_stl_binary_to(&mut bytes, &mesh).unwrap();
    let off = 84 + 50 * 3 + 12 + 4;
    bytes[off..off + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    assert!(matches!(
        err_of(&bytes, "nan.stl"),
        GeometryError::NonFiniteCoordinate {
            triangle: 3,
            line: None,
            ..
        }
    ));
}

#[test]
fn writers_reject_invalid_meshes_without_panicking() {
    let dir = temp_dir("write_invalid");
    let mut m = box_mesh([0.0; 3], [1.0; 3], false);
    m.triangles[5][1] = 99;
    let e = write_stl_ascii(&dir.join("a.stl"), &m, "x").unwrap_err();
    assert!(
        matches!(
            e,
            GeometryError::VertexIndexOutOfRange {
                triangle: 5,
                index: 99,
                vertices: 8,
                ..
            }
        ),
        "{e:?}"
    );
    let mut m = box_mesh([0.0; 3], [1.0; 3], false);
    m.vertices[2][0] = f64::NAN;
    assert!(matches!(
        write_stl_binary(&dir.join("b.stl"), &m),
        Err(GeometryError::NonFiniteCoordinate { .. })
    ));
    let m = box_mesh([0.0; 3], [1e39; 3], false);
    assert!(matches!(
        write_stl_binary(&dir.join("c.stl"), &m),
        Err(GeometryError::NonFiniteCoordinate { .. })
    ));
    assert!(matches!(
        write_stl_ascii(&dir.join("d.stl"), &MeshData::default(), "x"),
        Err(GeometryError::NoTriangles { .. })
    ));
    let e = write_stl_ascii(
        std::path::Path::new("/nonexistent/dir/out.stl"),
        &box_mesh([0.0; 3], [1.0; 3], false),
        "x",
    )
    .unwrap_err();
    assert!(
        matches!(e, GeometryError::Io { .. }) && e.to_string().contains("/nonexistent/dir/out.stl")
    );
}

#[test]
fn stored_normals_against_the_winding_are_reported() {
    let flipped = TRI.replace("facet normal 0 0 1", "facet normal 0 0 -1");
    let d = parse_stl_bytes(flipped.as_bytes(), "f.stl").unwrap();
    assert_eq!(d.normal_winding_mismatches(), vec![0]);
    let d = parse_stl_bytes(TRI.as_bytes(), "t.stl").unwrap();
    assert!(d.normal_winding_mismatches().is_empty());
}

#[test]
fn ascii_name_with_control_characters_is_sanitised() {
    let dir = temp_dir("name");
    let path = dir.join("n.stl");
    write_stl_ascii(&path, &box_mesh([0.0; 3], [1.0; 3], true), "two\nlines").unwrap();
    let d = read_stl_data(&path).unwrap();
    assert_eq!(d.name.as_deref(), Some("two_lines"));
}
