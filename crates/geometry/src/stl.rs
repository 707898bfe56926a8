//! STL reading and writing, ASCII and binary.
//!
//! Binary STL is read and written through `stl_io` (its format is `f32` by definition). ASCII STL
//! is parsed and written here, in `f64`, for two reasons: `stl_io` parses ASCII coordinates as
//! `f32`, which would round our own generated files (written with the shortest round-trip
//! decimal of each `f64`, so they read back bit-identically); and our parser reports the line of
//! every syntax error.
//!
//! Format detection: a file whose size is exactly `84 + 50·n` (with `n` the little-endian `u32`
//! at byte 80) is binary, unless it starts with `solid` *and* parses as ASCII; any other file
//! starting with `solid` is ASCII; anything else is an error ([`GeometryError::BinaryTruncated`]
//! or [`GeometryError::NotStl`]).

use std::collections::HashMap;
use std::io::Write;
use std::path::Path;

use crate::{GeometryError, MeshData};

/// Relative zero-area threshold: a triangle is degenerate when
/// `|(b−a)×(c−a)| ≤ DEGENERATE_REL·(longest edge)²`, i.e. its smallest altitude is below
/// `1e-12` of its longest edge. Rounding of an exactly collinear triple gives ~1e-16 here, and
/// a triangle just above the threshold still has its normal direction known to ~1e-4 rad.
pub(crate) const DEGENERATE_REL: f64 = 1e-12;

/// Which STL encoding a file used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StlFormat {
    /// Text (`solid … endsolid`).
    Ascii,
    /// 80-byte header, `u32` count, 50 bytes per triangle, `f32` little-endian.
    Binary,
}

/// Everything an STL file holds: the mesh plus the facet normals stored in the file.
#[derive(Debug, Clone, PartialEq)]
pub struct StlData {
    /// The mesh; exactly coincident vertices (bitwise equal) are shared.
    pub mesh: MeshData,
    /// The normal stored with each facet (not normalised; `[0,0,0]` when the file stores none
    /// or a non-finite one). Geometry never uses it: the winding defines the normal.
    pub stored_normals: Vec<[f64; 3]>,
    /// Encoding of the file.
    pub format: StlFormat,
    /// The solid's name (ASCII only; the first `solid` line's text after the keyword).
    pub name: Option<String>,
}

impl StlData {
    /// Facets whose stored normal points against the normal of their vertex winding
    /// (dot product < 0). Facets with a zero stored normal are not counted.
    pub fn normal_winding_mismatches(&self) -> Vec<usize> {
        let mut out = Vec::new();
        for (i, (t, n)) in self
            .mesh
            .triangles
            .iter()
            .zip(&self.stored_normals)
            .enumerate()
        {
            let w = winding_cross(&self.mesh, *t);
            let dot = w[0] * n[0] + w[1] * n[1] + w[2] * n[2];
            if dot < 0.0 {
                out.push(i);
            }
        }
        out
    }
}

fn winding_cross(mesh: &MeshData, t: [u32; 3]) -> [f64; 3] {
    let a = mesh.vertices[t[0] as usize];
    let b = mesh.vertices[t[1] as usize];
    let c = mesh.vertices[t[2] as usize];
    cross(sub(b, a), sub(c, a))
}

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm2(a: [f64; 3]) -> f64 {
    a[0] * a[0] + a[1] * a[1] + a[2] * a[2]
}

/// Whether triangle `a, b, c` has numerically zero area (see [`DEGENERATE_REL`]).
pub(crate) fn is_degenerate(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> bool {
    let ab = sub(b, a);
    let ac = sub(c, a);
    let bc = sub(c, b);
    let longest2 = norm2(ab).max(norm2(ac)).max(norm2(bc));
    let area2 = norm2(cross(ab, ac)).sqrt();
    // NaN compares false, so a NaN triangle is degenerate too.
    area2.partial_cmp(&(DEGENERATE_REL * longest2)) != Some(std::cmp::Ordering::Greater)
}

/// Check a mesh built in memory: at least one triangle, indices in range, coordinates finite,
/// no degenerate triangle, sizes within `u32`.
pub(crate) fn validate_mesh(mesh: &MeshData, source_name: &str) -> Result<(), GeometryError> {
    if mesh.triangles.is_empty() {
        return Err(GeometryError::NoTriangles {
            source_name: source_name.to_owned(),
        });
    }
    for (count, what) in [(mesh.triangles.len(), 0), (mesh.vertices.len(), 1)] {
        let _ = what;
        if u32::try_from(count).is_err() {
            return Err(GeometryError::TooLarge {
                source_name: source_name.to_owned(),
                count: count as u64,
            });
        }
    }
    let nv = mesh.vertices.len();
    for (i, t) in mesh.triangles.iter().enumerate() {
        for &k in t {
            if k as usize >= nv {
                return Err(GeometryError::VertexIndexOutOfRange {
                    source_name: source_name.to_owned(),
                    triangle: i,
                    index: k,
                    vertices: nv,
                });
            }
        }
        let [a, b, c] = t.map(|k| mesh.vertices[k as usize]);
        if !a.iter().chain(&b).chain(&c).all(|x| x.is_finite()) {
            return Err(GeometryError::NonFiniteCoordinate {
                source_name: source_name.to_owned(),
                triangle: i,
                line: None,
            });
        }
        if is_degenerate(a, b, c) {
            return Err(GeometryError::DegenerateTriangle {
                source_name: source_name.to_owned(),
                triangle: i,
            });
        }
    }
    Ok(())
}

/// Read an STL file (ASCII or binary, detected from the content) into a [`MeshData`].
///
/// Vertices with bitwise-identical coordinates are shared; no tolerance merge happens here
/// (that is [`WallMesh::new`](crate::WallMesh::new)'s job).
///
/// # Errors
/// [`GeometryError::Io`] (e.g. missing file), [`GeometryError::AsciiSyntax`],
/// [`GeometryError::BinaryTruncated`], [`GeometryError::NotStl`], [`GeometryError::NoTriangles`],
/// [`GeometryError::NonFiniteCoordinate`], [`GeometryError::DegenerateTriangle`]; each names the
/// file.
pub fn read_stl(path: &Path) -> Result<MeshData, GeometryError> {
    Ok(read_stl_data(path)?.mesh)
}

/// Read an STL file like [`read_stl`], also returning the stored facet normals, the format and
/// the solid name.
///
/// # Errors
/// As [`read_stl`].
pub fn read_stl_data(path: &Path) -> Result<StlData, GeometryError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| GeometryError::io(&name, e))?;
    parse_stl_bytes(&bytes, &name)
}

/// Parse STL content held in memory; `source_name` is used in errors.
///
/// # Errors
/// As [`read_stl`].
pub fn parse_stl_bytes(bytes: &[u8], source_name: &str) -> Result<StlData, GeometryError> {
    let len = bytes.len() as u64;
    let binary_count = (bytes.len() >= 84).then(|| {
        u64::from(u32::from_le_bytes([
            bytes[80], bytes[81], bytes[82], bytes[83],
        ]))
    });
    let binary_expected = binary_count.map(|n| 84 + 50 * n);
    let size_matches = binary_expected == Some(len);
    let starts_solid = {
        let start = bytes
            .iter()
            .position(|b| !b.is_ascii_whitespace())
            .unwrap_or(bytes.len());
        bytes.len() >= start + 5 && bytes[start..start + 5].eq_ignore_ascii_case(b"solid")
    };
    if starts_solid {
        match parse_ascii(bytes, source_name) {
            Ok(d) => return Ok(d),
            Err(e) if !size_matches => return Err(e),
            Err(_) => {}
        }
    }
    match (binary_count, binary_expected) {
        (Some(n), Some(expected)) if expected == len => parse_binary(bytes, n, source_name),
        (Some(n), Some(expected)) if expected > len => Err(GeometryError::BinaryTruncated {
            source_name: source_name.to_owned(),
            triangles: n,
            expected_bytes: expected,
            actual_bytes: len,
        }),
        (Some(n), Some(expected)) => Err(GeometryError::NotStl {
            source_name: source_name.to_owned(),
            triangles: n,
            expected_bytes: expected,
            actual_bytes: len,
        }),
        _ => Err(GeometryError::BinaryTruncated {
            source_name: source_name.to_owned(),
            triangles: 0,
            expected_bytes: 84,
            actual_bytes: len,
        }),
    }
}

/// Builds an indexed mesh from facets, sharing bitwise-identical vertices.
struct MeshBuilder {
    mesh: MeshData,
    normals: Vec<[f64; 3]>,
    index: HashMap<[u64; 3], u32>,
}

impl MeshBuilder {
    fn new() -> Self {
        Self {
            mesh: MeshData::default(),
            normals: Vec::new(),
            index: HashMap::new(),
        }
    }

    fn push(
        &mut self,
        normal: [f64; 3],
        v: [[f64; 3]; 3],
        source_name: &str,
        line: Option<u64>,
    ) -> Result<(), GeometryError> {
        let triangle = self.mesh.triangles.len();
        if !v.iter().flatten().all(|x| x.is_finite()) {
            return Err(GeometryError::NonFiniteCoordinate {
                source_name: source_name.to_owned(),
                triangle,
                line,
            });
        }
        if is_degenerate(v[0], v[1], v[2]) {
            return Err(GeometryError::DegenerateTriangle {
                source_name: source_name.to_owned(),
                triangle,
            });
        }
        let mut t = [0u32; 3];
        for (k, p) in v.iter().enumerate() {
            // +0.0 and −0.0 are the same point.
            let key = p.map(|x| (x + 0.0).to_bits());
            let next = self.mesh.vertices.len();
            let id = *self.index.entry(key).or_insert_with(|| next as u32);
            if id as usize == next {
                if u32::try_from(next).is_err() {
                    return Err(GeometryError::TooLarge {
                        source_name: source_name.to_owned(),
                        count: next as u64,
                    });
                }
                self.mesh.vertices.push(*p);
            }
            t[k] = id;
        }
        self.mesh.triangles.push(t);
        self.normals.push(if normal.iter().all(|x| x.is_finite()) {
            normal
        } else {
            [0.0; 3]
        });
        Ok(())
    }

    fn finish(
        self,
        format: StlFormat,
        name: Option<String>,
        source_name: &str,
    ) -> Result<StlData, GeometryError> {
        if self.mesh.triangles.is_empty() {
            return Err(GeometryError::NoTriangles {
                source_name: source_name.to_owned(),
            });
        }
        if u32::try_from(self.mesh.triangles.len()).is_err() {
            return Err(GeometryError::TooLarge {
                source_name: source_name.to_owned(),
                count: self.mesh.triangles.len() as u64,
            });
        }
        Ok(StlData {
            mesh: self.mesh,
            stored_normals: self.normals,
            format,
            name,
        })
    }
}

fn parse_binary(bytes: &[u8], n: u64, source_name: &str) -> Result<StlData, GeometryError> {
    // stl_io probes for ASCII by looking for a "solid " header; blank the header so a binary
    // file whose header happens to start with "solid" is read as binary.
    let mut owned = bytes.to_vec();
    owned[..80].fill(0);
    let mut cursor = std::io::Cursor::new(owned);
    let reader =
        stl_io::create_stl_reader(&mut cursor).map_err(|e| GeometryError::io(source_name, e))?;
    let mut b = MeshBuilder::new();
    for (i, t) in reader.enumerate() {
        let t = t.map_err(|e| GeometryError::io(source_name, e))?;
        let v = t.vertices.map(|p| p.0.map(f64::from));
        b.push(t.normal.0.map(f64::from), v, source_name, None)?;
        debug_assert!((i as u64) < n);
    }
    b.finish(StlFormat::Binary, None, source_name)
}

fn truncate_for_error(s: &str) -> String {
    s.chars().take(60).collect()
}

fn parse_ascii(bytes: &[u8], source_name: &str) -> Result<StlData, GeometryError> {
    let text = String::from_utf8_lossy(bytes);
    let syntax = |line: u64, expected: &'static str, found: &str| GeometryError::AsciiSyntax {
        source_name: source_name.to_owned(),
        line,
        expected,
        found: truncate_for_error(found),
    };
    #[derive(Clone, Copy, PartialEq)]
    enum State {
        Solid,
        FacetOrEnd,
        OuterLoop,
        Vertex(usize),
        EndLoop,
        EndFacet,
    }
    let mut state = State::Solid;
    let mut b = MeshBuilder::new();
    let mut name = None;
    let mut normal = [0.0; 3];
    let mut verts = [[0.0; 3]; 3];
    let mut facet_line = 0;
    let mut last_line = 0;
    let parse3 = |toks: &[&str], line: u64| -> Result<[f64; 3], GeometryError> {
        let mut out = [0.0; 3];
        for (o, t) in out.iter_mut().zip(toks) {
            *o = t.parse::<f64>().map_err(|_| syntax(line, "a number", t))?;
        }
        Ok(out)
    };
    for (idx, raw) in text.lines().enumerate() {
        let line = idx as u64 + 1;
        last_line = line;
        let toks: Vec<&str> = raw.split_ascii_whitespace().collect();
        let Some(&kw) = toks.first() else { continue };
        let kw_l = kw.to_ascii_lowercase();
        match state {
            State::Solid => {
                if kw_l != "solid" {
                    return Err(syntax(line, "`solid`", raw.trim()));
                }
                if name.is_none() {
                    let rest = raw.trim_start()[kw.len()..].trim();
                    name = Some(rest.to_owned());
                }
                state = State::FacetOrEnd;
            }
            State::FacetOrEnd => match kw_l.as_str() {
                "endsolid" => state = State::Solid,
                "facet" => {
                    if toks.len() != 5 || !toks[1].eq_ignore_ascii_case("normal") {
                        return Err(syntax(line, "`facet normal nx ny nz`", raw.trim()));
                    }
                    // A non-numeric normal is a syntax error; a non-finite one is dropped.
                    normal = parse3(&toks[2..5], line)?;
                    facet_line = line;
                    state = State::OuterLoop;
                }
                _ => return Err(syntax(line, "`facet` or `endsolid`", raw.trim())),
            },
            State::OuterLoop => {
                if toks.len() != 2 || kw_l != "outer" || !toks[1].eq_ignore_ascii_case("loop") {
                    return Err(syntax(line, "`outer loop`", raw.trim()));
                }
                state = State::Vertex(0);
            }
            State::Vertex(k) => {
                if kw_l != "vertex" || toks.len() != 4 {
                    return Err(syntax(line, "`vertex x y z`", raw.trim()));
                }
                verts[k] = parse3(&toks[1..4], line)?;
                if !verts[k].iter().all(|x| x.is_finite()) {
                    return Err(GeometryError::NonFiniteCoordinate {
                        source_name: source_name.to_owned(),
                        triangle: b.mesh.triangles.len(),
                        line: Some(line),
                    });
                }
                state = if k == 2 {
                    State::EndLoop
                } else {
                    State::Vertex(k + 1)
                };
            }
            State::EndLoop => {
                if kw_l != "endloop" || toks.len() != 1 {
                    return Err(syntax(line, "`endloop`", raw.trim()));
                }
                state = State::EndFacet;
            }
            State::EndFacet => {
                if kw_l != "endfacet" || toks.len() != 1 {
                    return Err(syntax(line, "`endfacet`", raw.trim()));
                }
                b.push(normal, verts, source_name, Some(facet_line))?;
                state = State::FacetOrEnd;
            }
        }
    }
    if state != State::Solid {
        let expected = match state {
            State::FacetOrEnd => "`facet` or `endsolid`",
            State::OuterLoop => "`outer loop`",
            State::Vertex(_) => "`vertex x y z`",
            State::EndLoop => "`endloop`",
            State::EndFacet => "`endfacet`",
            State::Solid => "`solid`",
        };
        return Err(syntax(last_line + 1, expected, "end of file"));
    }
    if name.is_none() {
        return Err(syntax(1, "`solid`", "end of file"));
    }
    b.finish(StlFormat::Ascii, name, source_name)
}

/// Unit normal of triangle `t` from its winding (right-hand rule).
pub(crate) fn unit_normal(mesh: &MeshData, t: [u32; 3]) -> [f64; 3] {
    let c = winding_cross(mesh, t);
    let n = norm2(c).sqrt();
    if n > 0.0 { c.map(|x| x / n) } else { [0.0; 3] }
}

/// Write `mesh` as ASCII STL to `w`. Coordinates are written as the shortest decimal that
/// reads back to the same `f64` (so [`read_stl`] returns them bit-identically); each facet
/// normal is the unit normal of the winding. Output is deterministic byte for byte.
///
/// Line breaks, carriage returns and other control characters in `name` become `_`.
///
/// # Errors
/// The mesh is checked first: [`GeometryError::NoTriangles`],
/// [`GeometryError::VertexIndexOutOfRange`], [`GeometryError::NonFiniteCoordinate`],
/// [`GeometryError::DegenerateTriangle`] (named `<writer>`); then [`GeometryError::Io`].
pub fn write_stl_ascii_to<W: Write>(
    mut w: W,
    mesh: &MeshData,
    name: &str,
) -> Result<(), GeometryError> {
    let src = "<writer>";
    validate_mesh(mesh, src)?;
    let buf = ascii_bytes(mesh, name);
    w.write_all(&buf).map_err(|e| GeometryError::io(src, e))?;
    w.flush().map_err(|e| GeometryError::io(src, e))
}

fn ascii_bytes(mesh: &MeshData, name: &str) -> Vec<u8> {
    use polydem_core::csv_schema::push_f64;
    let name: String = name
        .chars()
        .map(|c| if c.is_control() { '_' } else { c })
        .collect();
    let mut out = Vec::with_capacity(64 + mesh.triangles.len() * 300);
    let push3 = |out: &mut Vec<u8>, p: [f64; 3]| {
        for (k, x) in p.iter().enumerate() {
            if k > 0 {
                out.push(b' ');
            }
            // −0.0 and +0.0 are the same coordinate; write one form.
            push_f64(out, *x + 0.0);
        }
    };
    out.extend_from_slice(b"solid ");
    out.extend_from_slice(name.as_bytes());
    out.push(b'\n');
    for t in &mesh.triangles {
        out.extend_from_slice(b"  facet normal ");
        push3(&mut out, unit_normal(mesh, *t));
        out.extend_from_slice(b"\n    outer loop\n");
        for &k in t {
            out.extend_from_slice(b"      vertex ");
            push3(&mut out, mesh.vertices[k as usize]);
            out.push(b'\n');
        }
        out.extend_from_slice(b"    endloop\n  endfacet\n");
    }
    out.extend_from_slice(b"endsolid ");
    out.extend_from_slice(name.as_bytes());
    out.push(b'\n');
    out
}

/// Write `mesh` as an ASCII STL file (see [`write_stl_ascii_to`] for the format).
///
/// # Errors
/// As [`write_stl_ascii_to`], with the path as the source name.
pub fn write_stl_ascii(path: &Path, mesh: &MeshData, name: &str) -> Result<(), GeometryError> {
    let src = path.display().to_string();
    validate_mesh(mesh, &src)?;
    std::fs::write(path, ascii_bytes(mesh, name)).map_err(|e| GeometryError::io(&src, e))
}

/// Write `mesh` as binary STL to `w` (through `stl_io`; zero header, `f32` coordinates, unit
/// winding normals).
///
/// # Errors
/// As [`write_stl_ascii_to`]; a coordinate beyond the `f32` range is a
/// [`GeometryError::NonFiniteCoordinate`].
pub fn write_stl_binary_to<W: Write>(mut w: W, mesh: &MeshData) -> Result<(), GeometryError> {
    let src = "<writer>";
    let buf = binary_bytes(mesh, src)?;
    w.write_all(&buf).map_err(|e| GeometryError::io(src, e))?;
    w.flush().map_err(|e| GeometryError::io(src, e))
}

fn binary_bytes(mesh: &MeshData, src: &str) -> Result<Vec<u8>, GeometryError> {
    validate_mesh(mesh, src)?;
    let mut tris = Vec::with_capacity(mesh.triangles.len());
    for (i, t) in mesh.triangles.iter().enumerate() {
        let v = t.map(|k| mesh.vertices[k as usize].map(|x| x as f32));
        if !v.iter().flatten().all(|x| x.is_finite()) {
            return Err(GeometryError::NonFiniteCoordinate {
                source_name: src.to_owned(),
                triangle: i,
                line: None,
            });
        }
        tris.push(stl_io::Triangle {
            normal: stl_io::Normal::new(unit_normal(mesh, *t).map(|x| x as f32 + 0.0)),
            vertices: v.map(stl_io::Vertex::new),
        });
    }
    let mut out = Vec::with_capacity(84 + 50 * tris.len());
    stl_io::write_stl(&mut out, tris.iter()).map_err(|e| GeometryError::io(src, e))?;
    Ok(out)
}

/// Write `mesh` as a binary STL file (see [`write_stl_binary_to`]).
///
/// # Errors
/// As [`write_stl_binary_to`], with the path as the source name.
pub fn write_stl_binary(path: &Path, mesh: &MeshData) -> Result<(), GeometryError> {
    let src = path.display().to_string();
    let buf = binary_bytes(mesh, &src)?;
    std::fs::write(path, buf).map_err(|e| GeometryError::io(&src, e))
}
