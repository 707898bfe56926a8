//! Seeding phases into regions, bottom-up against gravity, without overlap.

use std::collections::HashMap;

use polydem_core::ParticleTable;
use polydem_core::rng::StreamRng;
use rand::RngExt as _;

use crate::diameters::{Diameters, sampled_count, sphere_volume, take_stream};
use crate::error::SeedError;
use crate::frame::Frame;
use crate::lattice::{Lattice, LatticeKind};
use crate::phase::{Fill, PhaseSpec};
use crate::quantity::Quantity;
use crate::region::Region;
use crate::report::SeedReport;

/// MFiX's wall exclusion factor: sites closer than `1.05·r_max` to a facet are dropped.
pub const MFIX_WALL_FACTOR: f64 = 1.05;

/// Seeds phases one after another; keeps every particle placed so far so that later phases
/// never overlap earlier ones.
///
/// Guarantees (each particle of diameter `d ≤ d_max` of its phase):
/// - within a phase, sites are at least `d_max` apart after their random offsets (the
///   offsets are bounded by [`Lattice::min_distance_bound`]);
/// - a later phase starts its layers above the earlier particles it can reach and every
///   site is also checked against them (`|p − q| ≥ r_q + d_max/2`);
/// - every centre is inside the region and at least the wall clearance (≥ `d_max/2`) from
///   the box faces and the mesh facets.
///
/// A failed [`seed`](Seeder::seed) changes nothing.
#[derive(Debug, Clone, Default)]
pub struct Seeder {
    particles: ParticleTable,
    next_id: u64,
}

/// Layout of a lattice over a region in the lattice frame.
struct Layout {
    origin: [f64; 3],
    top: [f64; 3],
}

impl SeedReport {
    /// The report of a phase that seeds no particle.
    fn empty(spec: &PhaseSpec, region_volume: f64, lat: Option<&Lattice>) -> Self {
        SeedReport {
            phase: spec.phase,
            lattice: spec.lattice.kind(),
            fill: spec.fill,
            requested: spec.quantity,
            count: 0,
            particle_volume: 0.0,
            mass: spec.quantity.density().or(spec.density).map(|_| 0.0),
            solids_fraction: 0.0,
            region_volume,
            d_max: lat.map_or(0.0, |l| l.d_max),
            padded_radius: lat.map_or([0.0; 3], |l| l.r),
            periods: lat.map_or([0.0; 3], |l| l.periods()),
            lattice_axes: [[0.0; 3]; 3],
            wall_clearance: 0.0,
            jitter: lat.map_or([0.0; 3], |l| l.jitter),
            jitter_scale: lat.map_or(1.0, |l| l.jitter_scale),
            layers_used: 0,
            layout_dims: [0; 3],
            sites_visited: 0,
            capacity: None,
            centre_lo: [0.0; 3],
            centre_hi: [0.0; 3],
            first_index: 0,
        }
    }
}

impl Seeder {
    /// An empty seeder; ids start at 0.
    pub fn new() -> Self {
        Seeder::default()
    }

    /// An empty seeder whose ids start at `first_id`.
    pub fn with_first_id(first_id: u64) -> Self {
        Seeder {
            particles: ParticleTable::default(),
            next_id: first_id,
        }
    }

    /// A seeder that starts from earlier particles (e.g. read from a particles CSV): later
    /// phases stack above and never overlap them; new ids continue after the largest id.
    pub fn from_particles(particles: ParticleTable) -> Self {
        let next_id = particles
            .id
            .iter()
            .max()
            .map_or(0, |&m| m.saturating_add(1));
        Seeder { particles, next_id }
    }

    /// The particles seeded so far, in seeding order (ids ascending).
    pub fn particles(&self) -> &ParticleTable {
        &self.particles
    }

    /// Consume the seeder, returning its particles.
    pub fn into_particles(self) -> ParticleTable {
        self.particles
    }

    /// Seed one phase into `region`, with diameters from `diameters` and the random site
    /// offsets (if any) drawn from `jitter_rng` (a named stream, e.g. `"seed/jitter/1"`).
    ///
    /// # Errors
    /// Invalid settings ([`SeedError::BadGravity`],
    /// [`SeedError::AnisotropicFactorsWithTiltedGravity`], quantity range errors,
    /// [`SeedError::WallClearanceTooSmall`], [`SeedError::BadDistribution`]); diameter stream
    /// errors ([`SeedError::Input`], [`SeedError::BadDiameter`],
    /// [`SeedError::DiameterAboveMax`], [`SeedError::StreamExhausted`]); and
    /// [`SeedError::RegionTooSmall`] with the most the region holds at these settings.
    pub fn seed(
        &mut self,
        spec: &PhaseSpec,
        region: &Region<'_>,
        diameters: Diameters<'_>,
        jitter_rng: &mut StreamRng,
    ) -> Result<SeedReport, SeedError> {
        spec.quantity.validate()?;
        if let Some(rho) = spec.density
            && !(rho.is_finite() && rho > 0.0)
        {
            return Err(SeedError::BadDensity { value: rho });
        }
        let density = spec.quantity.density().or(spec.density);
        let frame = Frame::from_gravity(spec.gravity)?;
        let lp = &spec.lattice;
        let (space, rand) = frame.map_factors(spec.gravity, lp.space_factor(), lp.rand_factor())?;
        let volume = region.volume();
        let make_lattice =
            |d: f64| Lattice::new(lp.kind(), d, lp.spacing(), space, lp.randomness(), rand);

        // 1. Diameters (or their count) and the largest diameter.
        enum Plan<'r> {
            Sampled {
                dist: &'r dyn crate::SizeDistribution,
                rng: &'r mut StreamRng,
                n: u64,
                mean_volume: f64,
            },
            Given {
                ds: Vec<f64>,
            },
        }
        let (plan, d_max) = match diameters {
            Diameters::Sampled { dist, rng } => {
                let (d_max, mean_volume) = (dist.max_diameter(), dist.mean_volume());
                if !(d_max.is_finite()
                    && d_max > 0.0
                    && mean_volume.is_finite()
                    && mean_volume > 0.0)
                {
                    return Err(SeedError::BadDistribution { d_max, mean_volume });
                }
                let n = sampled_count(&spec.quantity, volume, mean_volume);
                (
                    Plan::Sampled {
                        dist,
                        rng,
                        n,
                        mean_volume,
                    },
                    d_max,
                )
            }
            Diameters::Stream { iter, d_max: given } => {
                if let Some(m) = given
                    && !(m.is_finite() && m > 0.0)
                {
                    return Err(SeedError::BadDiameter { index: 0, value: m });
                }
                let limit = |d: f64| {
                    let lat = make_lattice(d);
                    self.layout(&lat, &frame, region, clearance_for(spec, d))
                        .map_or(0, |l| site_bound(&lat, &l))
                };
                match take_stream(iter, given, &spec.quantity, volume, &limit)? {
                    Ok(t) => (Plan::Given { ds: t.ds }, t.d_max),
                    Err((ds, d)) => {
                        // More diameters than the region has sites at the current maximum.
                        let lat = make_lattice(d);
                        let c = checked_clearance(spec, d)?;
                        let cap = self
                            .enumerate(&lat, &frame, region, c, None, jitter_rng)
                            .0
                            .len();
                        let requested = match spec.quantity {
                            Quantity::Count(n) => (n, false),
                            _ => (ds.len() as u64, true),
                        };
                        return Err(too_small(requested, cap as u64, &ds, None, volume, density));
                    }
                }
            }
        };
        let n = match &plan {
            Plan::Sampled { n, .. } => *n,
            Plan::Given { ds } => ds.len() as u64,
        };
        if n == 0 {
            let lat = (d_max > 0.0).then(|| make_lattice(d_max));
            return Ok(SeedReport::empty(spec, volume, lat.as_ref()));
        }

        // 2. Sites.
        let lat = make_lattice(d_max);
        let clearance = checked_clearance(spec, d_max)?;
        let too_small_err = |cap: usize, plan: &Plan<'_>| match plan {
            Plan::Sampled { mean_volume, .. } => too_small(
                (n, false),
                cap as u64,
                &[],
                Some(*mean_volume),
                volume,
                density,
            ),
            Plan::Given { ds } => too_small((n, false), cap as u64, ds, None, volume, density),
        };
        let bound = self
            .layout(&lat, &frame, region, clearance)
            .map_or(0, |l| site_bound(&lat, &l));
        if n > bound {
            let cap = self
                .enumerate(&lat, &frame, region, clearance, None, jitter_rng)
                .0
                .len();
            return Err(too_small_err(cap, &plan));
        }
        let limit = match spec.fill {
            Fill::BottomUp => Some(n as usize),
            Fill::Spread => None,
        };
        let (sites, stats) = self.enumerate(&lat, &frame, region, clearance, limit, jitter_rng);
        if (sites.len() as u64) < n {
            return Err(too_small_err(sites.len(), &plan));
        }
        let capacity = limit.is_none().then_some(sites.len() as u64);
        let chosen: Vec<[f64; 3]> = match spec.fill {
            Fill::BottomUp => sites,
            Fill::Spread => {
                let m = sites.len() as u128;
                (0..n as u128)
                    .map(|i| sites[((2 * i + 1) * m / (2 * n as u128)) as usize])
                    .collect()
            }
        };

        // 3. Diameters for the chosen sites.
        let ds: Vec<f64> = match plan {
            Plan::Sampled { dist, rng, .. } => {
                let mut ds = Vec::with_capacity(n as usize);
                for index in 0..n {
                    let d = dist.sample_diameter(rng);
                    if !(d.is_finite() && d > 0.0) {
                        return Err(SeedError::BadDiameter { index, value: d });
                    }
                    if d > d_max {
                        return Err(SeedError::DiameterAboveMax { index, d, d_max });
                    }
                    ds.push(d);
                }
                ds
            }
            Plan::Given { ds } => ds,
        };

        // 4. Commit.
        let first = self.particles.len();
        for (p, &d) in chosen.iter().zip(&ds) {
            self.particles.push(self.next_id, spec.phase, d, *p);
            self.next_id += 1;
        }
        let placed_volume: f64 = ds.iter().map(|&d| sphere_volume(d)).sum();
        let mut hi = [f64::NEG_INFINITY; 3];
        let mut lo = [f64::INFINITY; 3];
        for p in &chosen {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        Ok(SeedReport {
            phase: spec.phase,
            lattice: lp.kind(),
            fill: spec.fill,
            requested: spec.quantity,
            count: n,
            particle_volume: placed_volume,
            mass: density.map(|rho| rho * placed_volume),
            solids_fraction: placed_volume / volume,
            region_volume: volume,
            d_max,
            padded_radius: lat.r,
            periods: lat.periods(),
            lattice_axes: frame.axes,
            wall_clearance: clearance,
            jitter: lat.jitter,
            jitter_scale: lat.jitter_scale,
            layers_used: stats.layers_used,
            layout_dims: stats.dims,
            sites_visited: stats.visited,
            capacity,
            centre_lo: lo,
            centre_hi: hi,
            first_index: first,
        })
    }

    /// Lattice origin and top in the lattice frame over `region`, above earlier particles.
    fn layout(
        &self,
        lat: &Lattice,
        frame: &Frame,
        region: &Region<'_>,
        clearance: f64,
    ) -> Option<Layout> {
        let (lo, hi) = region.search_bounds()?;
        let (llo, lhi) = frame.local_bounds(lo, hi);
        // Margins: the padded radius or the clearance, plus the offset; 1e-12 relative above
        // the acceptance test's margin so that round-off never rejects a boundary row.
        let m: [f64; 3] =
            [0, 1, 2].map(|k| lat.r[k].max(clearance) * (1.0 + 1e-12) + lat.jitter[k]);
        let mut origin = [0, 1, 2].map(|k| llo[k] + m[k]);
        let top = [0, 1, 2].map(|k| lhi[k] - m[k]);
        // Stack above earlier particles inside this region (those beside it, e.g. in an
        // adjacent box, are kept clear of by the occupancy check alone).
        let mut floor = f64::NEG_INFINITY;
        for i in 0..self.particles.len() {
            let p = self.particles.pos(i);
            if (0..3).all(|k| p[k] >= lo[k] && p[k] <= hi[k]) {
                let h = frame.to_local(p)[1] + 0.5 * self.particles.d[i];
                floor = floor.max(h);
            }
        }
        if floor.is_finite() {
            origin[1] = origin[1].max(floor + lat.r[1] * (1.0 + 1e-12) + lat.jitter[1]);
        }
        Some(Layout { origin, top })
    }

    /// Visit the lattice sites in fill order (layers, rows, sites), apply the random offset,
    /// and keep those the region accepts and no earlier particle conflicts with; stop after
    /// `limit` accepted sites.
    fn enumerate(
        &self,
        lat: &Lattice,
        frame: &Frame,
        region: &Region<'_>,
        clearance: f64,
        limit: Option<usize>,
        rng: &mut StreamRng,
    ) -> (Vec<[f64; 3]>, Stats) {
        let mut out = Vec::new();
        let mut stats = Stats::default();
        let Some(l) = self.layout(lat, frame, region, clearance) else {
            return (out, stats);
        };
        let grid = (!self.particles.is_empty()).then(|| Occupancy::new(&self.particles, lat.d_max));
        let jitter = lat.jitter.iter().any(|&w| w > 0.0);
        let limit = limit.unwrap_or(usize::MAX);
        if limit == 0 {
            return (out, stats);
        }
        let mut j = 0i64;
        'layers: loop {
            let h = l.origin[1] + lat.site(0, j, 0)[1];
            if h > l.top[1] {
                break;
            }
            let mut k = 0i64;
            let mut used = false;
            loop {
                let b = l.origin[2] + lat.site(0, j, k)[2];
                if b > l.top[2] {
                    break;
                }
                let mut i = 0i64;
                loop {
                    let s = lat.site(i, j, k);
                    let a = l.origin[0] + s[0];
                    if a > l.top[0] {
                        break;
                    }
                    stats.visited += 1;
                    let mut local = [a, h, b];
                    if jitter {
                        for (x, w) in local.iter_mut().zip(lat.jitter) {
                            *x += (2.0 * rng.random::<f64>() - 1.0) * w;
                        }
                    }
                    let p = frame.to_world(local);
                    let free = grid.as_ref().is_none_or(|g| g.free(p, 0.5 * lat.d_max));
                    if free && region.accepts(p, clearance) {
                        out.push(p);
                        used = true;
                        if out.len() >= limit {
                            stats.layers_used += 1;
                            stats.dims = [
                                stats.dims[0].max(i as u64 + 1),
                                (j + 1) as u64,
                                stats.dims[2].max(k as u64 + 1),
                            ];
                            break 'layers;
                        }
                    }
                    stats.dims[0] = stats.dims[0].max(i as u64 + 1);
                    i += 1;
                }
                stats.dims[2] = stats.dims[2].max(k as u64 + 1);
                k += 1;
            }
            if used {
                stats.layers_used += 1;
            }
            stats.dims[1] = (j + 1) as u64;
            j += 1;
        }
        (out, stats)
    }
}

/// Counters of one enumeration.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Stats {
    pub(crate) visited: u64,
    pub(crate) layers_used: u64,
    /// Sites per row (max), layers, rows per layer (max) spanned.
    pub(crate) dims: [u64; 3],
}

/// An upper bound on the number of sites of a layout (before acceptance).
fn site_bound(lat: &Lattice, l: &Layout) -> u64 {
    let mut b = 1u64;
    for ((p, top), origin) in lat.periods().iter().zip(l.top).zip(l.origin) {
        let span = top - origin;
        let n = if span < 0.0 {
            0.0
        } else {
            (span / p).floor() + 1.0
        };
        b = b.saturating_mul(n.min(u64::MAX as f64) as u64);
    }
    b
}

fn clearance_for(spec: &PhaseSpec, d_max: f64) -> f64 {
    spec.wall_clearance
        .unwrap_or(MFIX_WALL_FACTOR * 0.5 * d_max)
}

fn checked_clearance(spec: &PhaseSpec, d_max: f64) -> Result<f64, SeedError> {
    let c = clearance_for(spec, d_max);
    if !(c.is_finite() && c >= 0.5 * d_max) {
        return Err(SeedError::WallClearanceTooSmall {
            clearance: c,
            min: 0.5 * d_max,
        });
    }
    Ok(c)
}

fn too_small(
    (requested, at_least): (u64, bool),
    capacity: u64,
    ds: &[f64],
    mean_volume: Option<f64>,
    volume: f64,
    density: Option<f64>,
) -> SeedError {
    let v = match mean_volume {
        Some(vbar) => capacity as f64 * vbar,
        None => ds
            .iter()
            .take(capacity as usize)
            .map(|&d| sphere_volume(d))
            .sum(),
    };
    SeedError::RegionTooSmall {
        requested,
        at_least,
        capacity,
        max_solids_fraction: v / volume,
        max_mass: density.map(|rho| rho * v),
    }
}

/// A hash grid of the particles placed so far.
struct Occupancy<'t> {
    t: &'t ParticleTable,
    cell: f64,
    cells: HashMap<[i64; 3], Vec<u32>>,
}

impl<'t> Occupancy<'t> {
    fn new(t: &'t ParticleTable, d_new: f64) -> Self {
        // Cell ≥ the largest reach r_q + d_new/2, so the 27 neighbouring cells suffice.
        let d_old = t.d.iter().fold(0.0f64, |a, &d| a.max(d));
        let cell = d_old.max(d_new);
        let mut cells: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
        for i in 0..t.len() {
            cells.entry(key(t.pos(i), cell)).or_default().push(i as u32);
        }
        Occupancy { t, cell, cells }
    }

    /// No placed particle q has `|p − q| < r_q + r`.
    fn free(&self, p: [f64; 3], r: f64) -> bool {
        let c = key(p, self.cell);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(v) = self.cells.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) else {
                        continue;
                    };
                    for &q in v {
                        let q = q as usize;
                        let s = 0.5 * self.t.d[q] + r;
                        let e = [self.t.x[q] - p[0], self.t.y[q] - p[1], self.t.z[q] - p[2]];
                        if e[0] * e[0] + e[1] * e[1] + e[2] * e[2] < s * s {
                            return false;
                        }
                    }
                }
            }
        }
        true
    }
}

fn key(p: [f64; 3], cell: f64) -> [i64; 3] {
    p.map(|x| (x / cell).floor() as i64)
}

/// The HCP packing fraction π/(3√2).
pub const HCP_FRACTION: f64 = 0.740_480_489_693_061;
/// The simple cubic packing fraction π/6.
pub const CUBIC_FRACTION: f64 = std::f64::consts::FRAC_PI_6;

/// Packing fraction of the lattice kind with zero clearance.
pub fn lattice_fraction(kind: LatticeKind) -> f64 {
    match kind {
        LatticeKind::Cubic => CUBIC_FRACTION,
        LatticeKind::Hex => HCP_FRACTION,
    }
}
