//! The error type of the geometry crate.

/// Everything that can go wrong reading, writing or building a wall mesh.
///
/// Every variant names its source in `source_name`: a file path (as given), or `<mesh>` for a
/// [`MeshData`](crate::MeshData) built in memory, or `<writer>` for an in-memory writer.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GeometryError {
    /// Reading or writing the file failed (missing file, permissions, disk full).
    #[error("{source_name}: {err}")]
    Io {
        /// File name.
        source_name: String,
        /// The underlying error (printed in the message, not chained as the source: a chain
        /// of causes names each once).
        err: std::io::Error,
    },
    /// An ASCII STL file does not follow the grammar
    /// `solid … { facet normal x y z / outer loop / vertex x y z ×3 / endloop / endfacet } endsolid`.
    ///
    /// Fix: check the named line; a file cut short ends with `expected … found end of file`.
    #[error("{source_name}:{line}: expected {expected}, found {found:?}")]
    AsciiSyntax {
        /// File name.
        source_name: String,
        /// 1-based line number.
        line: u64,
        /// What the grammar allows here.
        expected: &'static str,
        /// What was found (truncated to 60 characters), or `end of file`.
        found: String,
    },
    /// A binary STL file is shorter than its triangle count says (`84 + 50·n` bytes).
    #[error(
        "{source_name}: truncated binary STL: {triangles} triangles need {expected_bytes} bytes, file has {actual_bytes}"
    )]
    BinaryTruncated {
        /// File name.
        source_name: String,
        /// Triangle count from the header (0 when the file is shorter than the 84-byte header).
        triangles: u64,
        /// Size the header implies.
        expected_bytes: u64,
        /// Size found.
        actual_bytes: u64,
    },
    /// A file is neither ASCII STL (does not start with `solid`) nor binary STL (its size is not
    /// `84 + 50·n` for the triangle count `n` in its header).
    #[error(
        "{source_name}: not an STL file: no `solid` header and {actual_bytes} bytes do not match the binary size {expected_bytes} for {triangles} triangles"
    )]
    NotStl {
        /// File name.
        source_name: String,
        /// Triangle count read from bytes 80..84.
        triangles: u64,
        /// Size a binary file with that count would have.
        expected_bytes: u64,
        /// Size found.
        actual_bytes: u64,
    },
    /// The mesh has no triangles.
    #[error("{source_name}: the mesh has no triangles")]
    NoTriangles {
        /// File name or `<mesh>`.
        source_name: String,
    },
    /// A vertex coordinate is NaN or infinite (or does not fit an `f32` when writing binary).
    #[error("{source_name}: triangle {triangle} has a non-finite vertex coordinate{}", line.map(|l| format!(" (line {l})")).unwrap_or_default())]
    NonFiniteCoordinate {
        /// File name or `<mesh>`.
        source_name: String,
        /// 0-based triangle (facet) index.
        triangle: usize,
        /// 1-based line of an ASCII file, if known.
        line: Option<u64>,
    },
    /// A triangle has (numerically) zero area: two corners coincide, or all three are collinear
    /// (`|(b−a)×(c−a)| ≤ 1e-12·(longest edge)²`), possibly after merging vertices closer than
    /// the merge tolerance. Its normal is undefined, so it cannot be a wall facet.
    ///
    /// Fix: remove the facet (most mesh tools have a "remove degenerate faces" filter) or lower
    /// the merge tolerance ([`WallMesh::with_merge_tolerance`](crate::WallMesh::with_merge_tolerance)).
    #[error("{source_name}: triangle {triangle} is degenerate (zero area)")]
    DegenerateTriangle {
        /// File name or `<mesh>`.
        source_name: String,
        /// 0-based triangle (facet) index in the input.
        triangle: usize,
    },
    /// A vertex coordinate is NaN or infinite (found by the solver's weld, which checks every
    /// vertex, used or not: [`TriangleMesh::with_exact_weld`](crate::TriangleMesh::with_exact_weld)).
    #[error("{source_name}: vertex {vertex} has a non-finite coordinate")]
    NonFiniteVertex {
        /// File name or `<mesh>`.
        source_name: String,
        /// 0-based vertex index in the input.
        vertex: usize,
    },
    /// Every triangle has exactly zero area, so the mesh has no surface
    /// ([`TriangleMesh::with_exact_weld`](crate::TriangleMesh::with_exact_weld) drops such
    /// triangles).
    #[error("{source_name}: every triangle is degenerate (zero area; {triangles} triangles)")]
    AllTrianglesDegenerate {
        /// File name or `<mesh>`.
        source_name: String,
        /// Number of triangles in the input.
        triangles: usize,
    },
    /// A triangle refers to a vertex that does not exist.
    #[error(
        "{source_name}: triangle {triangle} refers to vertex {index}, but there are {vertices} vertices"
    )]
    VertexIndexOutOfRange {
        /// File name or `<mesh>`.
        source_name: String,
        /// 0-based triangle index.
        triangle: usize,
        /// The bad vertex index.
        index: u32,
        /// Number of vertices.
        vertices: usize,
    },
    /// More triangles or vertices than 32-bit indices can address.
    #[error("{source_name}: {count} items exceed the 32-bit index range")]
    TooLarge {
        /// File name or `<mesh>`.
        source_name: String,
        /// The count.
        count: u64,
    },
    /// A merge tolerance that is negative or not finite.
    #[error("invalid merge tolerance {value} (must be finite and >= 0)")]
    InvalidTolerance {
        /// The value given.
        value: f64,
    },
    /// A shape parameter is out of range.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name (the field name of the parameter struct).
        name: &'static str,
        /// The value given.
        value: f64,
        /// The rule it breaks.
        reason: &'static str,
    },
}

impl GeometryError {
    pub(crate) fn io(source_name: &str, err: std::io::Error) -> Self {
        Self::Io {
            source_name: source_name.to_owned(),
            err,
        }
    }

    /// Replace the source name (used when a mesh read from a file is turned into a wall, so that
    /// errors found while building the wall still name the file).
    pub(crate) fn with_source_name(mut self, name: &str) -> Self {
        match &mut self {
            Self::Io { source_name, .. }
            | Self::AsciiSyntax { source_name, .. }
            | Self::BinaryTruncated { source_name, .. }
            | Self::NotStl { source_name, .. }
            | Self::NoTriangles { source_name }
            | Self::NonFiniteCoordinate { source_name, .. }
            | Self::DegenerateTriangle { source_name, .. }
            | Self::NonFiniteVertex { source_name, .. }
            | Self::AllTrianglesDegenerate { source_name, .. }
            | Self::VertexIndexOutOfRange { source_name, .. }
            | Self::TooLarge { source_name, .. } => *source_name = name.to_owned(),
            Self::InvalidTolerance { .. } | Self::InvalidParameter { .. } => {}
        }
        self
    }
}
