//! What a seeding achieved.

use crate::lattice::LatticeKind;
use crate::phase::Fill;
use crate::quantity::Quantity;

/// Requested against achieved quantity and the lattice used (MFiX prints a similar table,
/// then "Successful seeding"; here a shortfall is an error instead).
#[derive(Debug, Clone, PartialEq)]
pub struct SeedReport {
    /// Phase index.
    pub phase: u32,
    /// Lattice kind.
    pub lattice: LatticeKind,
    /// Site selection.
    pub fill: Fill,
    /// What was asked for.
    pub requested: Quantity,
    /// Particles seeded.
    pub count: u64,
    /// Their total volume, m³.
    pub particle_volume: f64,
    /// Their total mass, kg, when a density is known.
    pub mass: Option<f64>,
    /// `particle_volume / region_volume`.
    pub solids_fraction: f64,
    /// Region volume, m³.
    pub region_volume: f64,
    /// Largest diameter the pitch was sized for, m (0 when nothing was seeded without one).
    pub d_max: f64,
    /// Padded radius per lattice axis (a, h, b), m.
    pub padded_radius: [f64; 3],
    /// Lattice periods per lattice axis (a, h, b), m.
    pub periods: [f64; 3],
    /// Unit vectors of the lattice axes a, h (against gravity), b in world coordinates.
    pub lattice_axes: [[f64; 3]; 3],
    /// Wall clearance used, m.
    pub wall_clearance: f64,
    /// Half-width of the random offsets per lattice axis, m.
    pub jitter: [f64; 3],
    /// Factor applied to MFiX's random amplitude to keep it overlap-free (1 = unchanged).
    pub jitter_scale: f64,
    /// Layers that hold particles.
    pub layers_used: u64,
    /// Sites per row (max), layers, rows per layer (max) spanned by the sites visited.
    pub layout_dims: [u64; 3],
    /// Lattice sites visited.
    pub sites_visited: u64,
    /// Every site the region offers (known when all were enumerated: [`Fill::Spread`]).
    pub capacity: Option<u64>,
    /// Low corner of the seeded centres, m.
    pub centre_lo: [f64; 3],
    /// High corner of the seeded centres, m.
    pub centre_hi: [f64; 3],
    /// Index of the first particle of this phase in the seeder's table.
    pub first_index: usize,
}

impl SeedReport {
    /// The achieved value of the requested quantity, in its units (fraction, count, kg).
    pub fn achieved(&self) -> f64 {
        match self.requested {
            Quantity::SolidsFraction(_) => self.solids_fraction,
            Quantity::Count(_) => self.count as f64,
            Quantity::Mass { density, .. } => density * self.particle_volume,
        }
    }

    /// The requested value, in the same units as [`achieved`](Self::achieved).
    pub fn requested_value(&self) -> f64 {
        match self.requested {
            Quantity::SolidsFraction(f) => f,
            Quantity::Count(n) => n as f64,
            Quantity::Mass { total, .. } => total,
        }
    }
}

impl std::fmt::Display for SeedReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "phase {}: {} lattice, {:?} fill",
            self.phase, self.lattice, self.fill
        )?;
        writeln!(f, "  requested        {}", self.requested)?;
        writeln!(
            f,
            "  achieved         {} (requested {})",
            self.achieved(),
            self.requested_value()
        )?;
        writeln!(f, "  particles        {}", self.count)?;
        writeln!(f, "  particle volume  {:.6e} m^3", self.particle_volume)?;
        if let Some(m) = self.mass {
            writeln!(f, "  mass             {m:.6e} kg")?;
        }
        writeln!(
            f,
            "  solids fraction  {:.6} of region volume {:.6e} m^3",
            self.solids_fraction, self.region_volume
        )?;
        writeln!(
            f,
            "  d_max            {:e} m, wall clearance {:e} m",
            self.d_max, self.wall_clearance
        )?;
        writeln!(
            f,
            "  lattice          {} x {} x {} (sites per row x layers x rows), {} layers used, {} sites visited",
            self.layout_dims[0],
            self.layout_dims[1],
            self.layout_dims[2],
            self.layers_used,
            self.sites_visited
        )?;
        writeln!(
            f,
            "  periods (a,h,b)  {:e}, {:e}, {:e} m; jitter +-{:e}, {:e}, {:e} m (x{})",
            self.periods[0],
            self.periods[1],
            self.periods[2],
            self.jitter[0],
            self.jitter[1],
            self.jitter[2],
            self.jitter_scale
        )?;
        if let Some(c) = self.capacity {
            writeln!(f, "  capacity         {c} sites")?;
        }
        write!(
            f,
            "  centres          {:?} .. {:?} m",
            self.centre_lo, self.centre_hi
        )
    }
}
