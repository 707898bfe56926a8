//! The one error type of the crate.

use polydem_core::csv_schema::CsvError;

/// Which quantity a phase is seeded by (used in messages).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QuantityKind {
    /// Solids volume fraction of the region.
    SolidsFraction,
    /// Number of particles.
    Count,
    /// Total solids mass, kg.
    Mass,
}

impl std::fmt::Display for QuantityKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            QuantityKind::SolidsFraction => "solids fraction",
            QuantityKind::Count => "particle count",
            QuantityKind::Mass => "mass",
        })
    }
}

/// Everything that can go wrong while seeding. Every variant carries the offending values.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SeedError {
    /// The lattice name is neither cubic nor hexagonal. Use `cubic` or `hex` (`hexa`, `hcp`).
    #[error("unknown lattice {name:?}: expected `cubic` or `hex` (also `hexa`, `hcp`)")]
    UnknownLattice {
        /// The name given.
        name: String,
    },
    /// The clearance `spacing` is negative, not finite or absurdly large (> 100 diameters).
    #[error(
        "lattice spacing {value} is out of range: it must be finite and in [0, 100] (a fraction of the largest diameter)"
    )]
    SpacingOutOfRange {
        /// The value given.
        value: f64,
    },
    /// A space factor is negative, not finite or > 100.
    #[error("space factor along {axis} is {value}: it must be finite and in [0, 100]")]
    SpaceFactorOutOfRange {
        /// `x`, `y` or `z`.
        axis: char,
        /// The value given.
        value: f64,
    },
    /// The randomness is outside [0, 1].
    #[error("lattice randomness {value} is outside [0, 1]")]
    RandomnessOutOfRange {
        /// The value given.
        value: f64,
    },
    /// A per-axis randomness factor is outside [0, 1].
    #[error("randomness factor along {axis} is {value}: it must be in [0, 1]")]
    RandFactorOutOfRange {
        /// `x`, `y` or `z`.
        axis: char,
        /// The value given.
        value: f64,
    },
    /// No quantity (solids fraction, count or mass) was given.
    #[error("no quantity given: give exactly one of solids fraction, particle count or mass")]
    NoQuantity,
    /// More than one quantity was given.
    #[error(
        "more than one quantity given ({given}): give exactly one of solids fraction, particle count or mass"
    )]
    SeveralQuantities {
        /// The quantities given, comma separated.
        given: String,
    },
    /// The solids fraction is outside [0, 1) or not finite.
    #[error("solids fraction {value} is outside [0, 1)")]
    SolidsFractionOutOfRange {
        /// The value given.
        value: f64,
    },
    /// The mass is negative or not finite.
    #[error("mass {value} kg is not a finite value >= 0")]
    BadMass {
        /// The value given.
        value: f64,
    },
    /// The density is not a finite value > 0.
    #[error("density {value} kg/m^3 is not a finite value > 0")]
    BadDensity {
        /// The value given.
        value: f64,
    },
    /// Gravity is zero or not finite.
    #[error("gravity direction {value:?} is zero or not finite")]
    BadGravity {
        /// The vector given.
        value: [f64; 3],
    },
    /// With gravity not along a coordinate axis the per-axis factors have no axis to refer to.
    #[error(
        "gravity {gravity:?} is not along a coordinate axis, so space and randomness factors must be equal on all axes (got space {space:?}, randomness {rand:?})"
    )]
    AnisotropicFactorsWithTiltedGravity {
        /// Gravity direction.
        gravity: [f64; 3],
        /// Space factors given.
        space: [f64; 3],
        /// Randomness factors given.
        rand: [f64; 3],
    },
    /// The region box is empty, inverted or not finite.
    #[error("region box lo {lo:?} hi {hi:?} is empty or not finite")]
    BadBox {
        /// Low corner, m.
        lo: [f64; 3],
        /// High corner, m.
        hi: [f64; 3],
    },
    /// The region volume (given or computed) is not > 0.
    #[error("region volume {value} m^3 is not > 0")]
    BadRegionVolume {
        /// The volume, m³.
        value: f64,
    },
    /// The wall clearance is smaller than the largest radius, so particles could touch walls.
    #[error("wall clearance {clearance} m is below the largest particle radius {min} m")]
    WallClearanceTooSmall {
        /// Clearance given, m.
        clearance: f64,
        /// The largest radius, m.
        min: f64,
    },
    /// A diameter is not finite or not > 0.
    #[error("diameter #{index} is {value}: diameters must be finite and > 0")]
    BadDiameter {
        /// 0-based index in the stream.
        index: u64,
        /// The value.
        value: f64,
    },
    /// A diameter exceeds the largest diameter the lattice was sized for.
    #[error(
        "diameter #{index} is {d} m, above the largest diameter {d_max} m the lattice pitch was sized for"
    )]
    DiameterAboveMax {
        /// 0-based index in the stream.
        index: u64,
        /// The diameter, m.
        d: f64,
        /// The lattice's largest diameter, m.
        d_max: f64,
    },
    /// A size distribution reported an invalid support or mean volume.
    #[error(
        "size distribution has max diameter {d_max} m and mean volume {mean_volume} m^3: both must be finite and > 0"
    )]
    BadDistribution {
        /// Largest diameter, m.
        d_max: f64,
        /// Mean particle volume, m³.
        mean_volume: f64,
    },
    /// The diameter stream ended before the quantity was reached.
    #[error("{}", exhausted_message(*.kind, *.taken, *.more_diameters, *.more_amount))]
    StreamExhausted {
        /// The quantity being filled.
        kind: QuantityKind,
        /// Diameters taken before the stream ended.
        taken: u64,
        /// More diameters needed: exact for a count, estimated from the mean of the taken
        /// diameters for volume or mass (at least 1).
        more_diameters: u64,
        /// For volume fraction: the missing particle volume (m³); for mass: the missing
        /// mass (kg); for count: 0.
        more_amount: f64,
    },
    /// The region cannot hold the requested quantity at these lattice settings.
    #[error("region holds at most {capacity} particles at these settings (solids fraction {max_solids_fraction:.6}{}), but {}{requested} are needed", max_mass.map(|m| format!(", mass {m:.6e} kg")).unwrap_or_default(), if *at_least { "at least " } else { "" })]
    RegionTooSmall {
        /// Particles needed (a lower bound when `at_least`).
        requested: u64,
        /// True when `requested` is a lower bound: a stream filling a solids fraction or
        /// mass was not read further once it held more diameters than the region has sites.
        at_least: bool,
        /// The most particles the region holds.
        capacity: u64,
        /// The solids fraction `capacity` particles give (of these diameters).
        max_solids_fraction: f64,
        /// Their mass, kg, when a density is known.
        max_mass: Option<f64>,
    },
    /// The mesh has an edge shared by more than two triangles.
    #[error(
        "mesh edge between vertices {a} and {b} is shared by more than two triangles (non-manifold)"
    )]
    NonManifoldEdge {
        /// Vertex index.
        a: u32,
        /// Vertex index.
        b: u32,
    },
    /// Two triangles traverse an edge in the same direction: the winding is inconsistent.
    #[error(
        "mesh edge between vertices {a} and {b} is traversed twice in the same direction: inconsistent triangle winding"
    )]
    InconsistentWinding {
        /// Vertex index.
        a: u32,
        /// Vertex index.
        b: u32,
    },
    /// An open boundary of the mesh cannot be closed by a plane.
    #[error(
        "mesh has a hole that no plane closes: a boundary loop of {vertices} vertices deviates {deviation:.3e} m from its plane (inside/outside and volume are undefined)"
    )]
    UnclosableHole {
        /// Vertices of the loop.
        vertices: usize,
        /// Largest distance of a loop vertex from the loop's mean plane, m.
        deviation: f64,
    },
    /// The open boundary edges do not form simple loops.
    #[error("mesh boundary at vertex {vertex} is not a simple loop (it branches or ends)")]
    BrokenBoundary {
        /// Vertex index.
        vertex: u32,
    },
    /// The mesh has no triangles, or encloses no volume.
    #[error("mesh encloses no volume ({triangles} triangles)")]
    EmptyMesh {
        /// Triangles in the mesh.
        triangles: usize,
    },
    /// A triangle refers to a vertex that does not exist, or a vertex is not finite.
    #[error(
        "mesh triangle {triangle} is invalid (vertex index out of range or non-finite coordinate)"
    )]
    BadTriangle {
        /// Triangle index.
        triangle: usize,
    },
    /// Reading the diameter stream failed.
    #[error(transparent)]
    Input(#[from] CsvError),
}

fn exhausted_message(kind: QuantityKind, taken: u64, more: u64, amount: f64) -> String {
    match kind {
        QuantityKind::Count => format!(
            "the diameter stream ended after {taken} diameters: {more} more are needed for the particle count"
        ),
        QuantityKind::SolidsFraction => format!(
            "the diameter stream ended after {taken} diameters: {amount:.6e} m^3 more particle volume (about {more} more diameters) is needed for the solids fraction"
        ),
        QuantityKind::Mass => format!(
            "the diameter stream ended after {taken} diameters: {amount:.6e} kg more mass (about {more} more diameters) is needed"
        ),
    }
}
