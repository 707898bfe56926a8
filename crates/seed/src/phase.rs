//! What the caller says about one phase: its lattice, quantity, gravity, site selection, wall
//! clearance and density.

use crate::lattice::LatticeParams;
use crate::quantity::Quantity;

/// MFiX's gravity in the hopper tutorial: −y (only the direction matters).
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, -9.80665, 0.0];

/// How the sites are chosen among those the region offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Fill {
    /// Layer by layer against gravity, rows then sites within a layer; the top layer is
    /// partly filled (MFiX).
    #[default]
    BottomUp,
    /// Evenly over every site of the region: of `M` sites, site `⌊(2i+1)M/(2N)⌋` for
    /// `i < N`.
    Spread,
}

/// Everything about one phase except where its diameters come from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseSpec {
    /// Phase index written to the `phase` column (1-based as in MFiX).
    pub phase: u32,
    /// Lattice settings.
    pub lattice: LatticeParams,
    /// How much to seed.
    pub quantity: Quantity,
    /// Gravity direction (any length); layers stack against it.
    pub gravity: [f64; 3],
    /// Site selection.
    pub fill: Fill,
    /// Smallest distance (m) from a particle centre to any wall (box faces and mesh facets).
    /// `None`: MFiX's `1.05 · d_max / 2`. Must be ≥ `d_max / 2`. MFiX's hopper tutorial
    /// uses `1.05 · 4 mm` because its `MAX_RADIUS` includes the inlet PSD.
    pub wall_clearance: Option<f64>,
    /// Particle density, kg/m³, used for the reported mass (a [`Quantity::Mass`] carries
    /// its own).
    pub density: Option<f64>,
}

impl PhaseSpec {
    /// Phase `phase` seeded by `quantity` on `lattice`, with gravity −y, bottom-up fill and
    /// MFiX's wall clearance.
    pub fn new(phase: u32, lattice: LatticeParams, quantity: Quantity) -> Self {
        PhaseSpec {
            phase,
            lattice,
            quantity,
            gravity: DEFAULT_GRAVITY,
            fill: Fill::BottomUp,
            wall_clearance: None,
            density: quantity.density(),
        }
    }
}
