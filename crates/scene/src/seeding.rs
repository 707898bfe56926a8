//! The run's initial particles: the scene's `[[init]]` lattices seeded (their PSDs and
//! jitter on named streams, their velocities and granular temperature), and any initial
//! table checked (known phase, diameter, centre in the domain, no overlaps).

use std::collections::HashMap;

use polydem_core::ParticleTable;
use polydem_core::rng::{self, StreamRng};
use polydem_geometry::WallMesh;
use polydem_seed::{
    DEFAULT_GRAVITY, Diameters, Fill, LatticeKind, LatticeParams, PhaseSpec, Quantity, Region,
    SeedReport, Seeder,
};

use crate::SceneError;
use crate::scene::Scene;
use crate::schema::{FillKw, LatticeKw};

impl Scene {
    /// Seed the scene's `[[init]]` regions (the run's initial particles without `--init`),
    /// with the seeding reports.
    ///
    /// # Errors
    /// [`SceneError::Seed`], [`SceneError::Invalid`] for a region inside a missing mesh.
    pub fn seed_initial(
        &self,
        wall: Option<&WallMesh>,
    ) -> Result<(ParticleTable, Vec<SeedReport>), SceneError> {
        let f = &self.file;
        let mut seeder = Seeder::new();
        let mut reports = Vec::new();
        for (k, i) in f.inits.iter().enumerate() {
            let key = format!("init[{}]", k + 1);
            let seed_err = |source| SceneError::Seed {
                key: key.clone(),
                err: Box::new(source),
            };
            let density = f.phases[i.phase as usize - 1].density;
            let lattice = LatticeParams::new(
                lattice_kind(i.lattice),
                i.spacing,
                i.space_factor,
                i.randomness,
                i.rand_factor,
            )
            .map_err(seed_err)?;
            let quantity =
                Quantity::from_options(i.solids_fraction, i.count, i.mass, Some(density))
                    .map_err(seed_err)?;
            let mut spec = PhaseSpec::new(i.phase, lattice, quantity);
            if f.gravity.iter().any(|g| *g != 0.0) {
                spec.gravity = f.gravity;
            } else {
                spec.gravity = DEFAULT_GRAVITY;
            }
            spec.fill = match i.fill {
                FillKw::BottomUp => Fill::BottomUp,
                FillKw::Spread => Fill::Spread,
            };
            spec.wall_clearance = i.wall_clearance;
            spec.density = Some(density);
            let (lo, hi) = match i.region_box {
                Some(b) => ([b[0], b[1], b[2]], [b[3], b[4], b[5]]),
                None => (f.domain.lo, f.domain.hi),
            };
            let region = match (i.inside_geometry, wall) {
                (true, Some(w)) => Region::in_wall(lo, hi, w).map_err(seed_err)?,
                _ => Region::new_box(lo, hi).map_err(seed_err)?,
            };
            let region = match i.region_volume {
                Some(v) => region.with_volume(v).map_err(seed_err)?,
                None => region,
            };
            let (psd_name, jit_name) = if k == 0 {
                ("psd-sample".to_owned(), "seed-lattice/jitter".to_owned())
            } else {
                (format!("init/{k}/psd"), format!("init/{k}/jitter"))
            };
            let sampler = self.psd(i.phase).sampler();
            let mut prng = rng::stream(f.run.seed, &psd_name);
            let mut jit = rng::stream(f.run.seed, &jit_name);
            let first = seeder.particles().len();
            let report = seeder
                .seed(
                    &spec,
                    &region,
                    Diameters::Sampled {
                        dist: &sampler,
                        rng: &mut prng,
                    },
                    &mut jit,
                )
                .map_err(seed_err)?;
            reports.push(report);
            let theta = i.granular_temperature.unwrap_or(0.0);
            if i.velocity != [0.0; 3] || theta > 0.0 {
                // The seeder writes zero velocities; set the region's own.
                let mut t = seeder.particles().clone();
                let fluct = thermal_velocities(
                    t.len() - first,
                    theta,
                    &mut rng::stream(f.run.seed, &format!("init/{k}/theta")),
                );
                for (r, dv) in (first..t.len()).zip(fluct) {
                    t.vx[r] = i.velocity[0] + dv[0];
                    t.vy[r] = i.velocity[1] + dv[1];
                    t.vz[r] = i.velocity[2] + dv[2];
                }
                seeder = Seeder::from_particles(t);
            }
        }
        Ok((seeder.into_particles(), reports))
    }

    /// Check initial particles: known phase, finite, centre in the domain, no overlaps.
    ///
    /// # Errors
    /// [`SceneError::Particle`], [`SceneError::Overlap`].
    pub fn check_initial(&self, t: &ParticleTable) -> Result<(), SceneError> {
        let (lo, hi) = (self.file.domain.lo, self.file.domain.hi);
        let n_ph = self.phases() as u32;
        for k in 0..t.len() {
            let p = t.pos(k);
            let id = t.id[k];
            if t.phase[k] == 0 || t.phase[k] > n_ph {
                return Err(SceneError::Particle {
                    id,
                    problem: format!("phase {} is not defined (phases 1..={n_ph})", t.phase[k]),
                });
            }
            if !(t.d[k].is_finite() && t.d[k] > 0.0) {
                return Err(SceneError::Particle {
                    id,
                    problem: format!("diameter {} must be > 0 m", t.d[k]),
                });
            }
            if !(0..3).all(|a| p[a] >= lo[a] && p[a] <= hi[a]) {
                return Err(SceneError::Particle {
                    id,
                    problem: format!("centre {p:?} m is outside the domain [{lo:?}, {hi:?}] m"),
                });
            }
        }
        let tol = match self.file.run.initial_overlap {
            None => 0.0,
            Some(f) if (0.0..0.5).contains(&f) => f,
            Some(f) => {
                return Err(crate::invalid(
                    "run.initial_overlap",
                    format!("must be in [0, 0.5) (a fraction of the smaller diameter; got {f})"),
                ));
            }
        };
        // A rigid group's particles may overlap each other (a screw built from spheres):
        // they never meet, only the free ones do.
        let rigid: Vec<u32> = self.rigid.iter().map(|(ph, _)| *ph).collect();
        if let Some((a, b, dist, radii, count)) = overlaps(t, tol, &rigid) {
            return Err(SceneError::Overlap {
                a,
                b,
                distance: dist,
                radii,
                count,
            });
        }
        Ok(())
    }
}

/// `n` velocity fluctuations of granular temperature `theta` (m²/s²): Gaussian per
/// component, shifted to zero mean and scaled so that (1/3n)·Σ|v|² = `theta` exactly
/// (all zero when `theta` is 0 or `n` < 2, where a zero-mean fluctuation cannot exist).
fn thermal_velocities(n: usize, theta: f64, rng: &mut StreamRng) -> Vec<[f64; 3]> {
    use rand_distr::{Distribution as _, StandardNormal};
    let mut v: Vec<[f64; 3]> = vec![[0.0; 3]; n];
    if !(theta > 0.0) || n < 2 {
        return v;
    }
    for x in &mut v {
        for c in x.iter_mut() {
            *c = StandardNormal.sample(rng);
        }
    }
    let mut mean = [0.0; 3];
    for x in &v {
        for a in 0..3 {
            mean[a] += x[a] / n as f64;
        }
    }
    let mut sq = 0.0;
    for x in &mut v {
        for a in 0..3 {
            x[a] -= mean[a];
            sq += x[a] * x[a];
        }
    }
    let scale = (theta / (sq / (3.0 * n as f64))).sqrt();
    for x in &mut v {
        for c in x.iter_mut() {
            *c *= scale;
        }
    }
    v
}

pub(crate) fn lattice_kind(k: LatticeKw) -> LatticeKind {
    match k {
        LatticeKw::Hex => LatticeKind::Hex,
        LatticeKw::Cubic => LatticeKind::Cubic,
    }
}

/// Overlapping pairs of a table: the first pair found (ids, distance, radii sum) and the
/// count, or `None`. A pair overlaps when its centre distance is below the sum of radii by
/// more than 1e-9 of it (round-off in written coordinates is far smaller: CSV floats are
/// exact) plus `tol` × the smaller diameter (`[run] initial_overlap`).
fn overlaps(t: &ParticleTable, tol: f64, rigid: &[u32]) -> Option<(u64, u64, f64, f64, usize)> {
    let n = t.len();
    let dmax = t.d.iter().copied().fold(0.0, f64::max);
    if n < 2 || !(dmax > 0.0) {
        return None;
    }
    let cell = |k: usize| -> [i64; 3] { t.pos(k).map(|x| (x / dmax).floor() as i64) };
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    for k in 0..n {
        grid.entry(cell(k)).or_default().push(k);
    }
    let mut first = None;
    let mut count = 0;
    for i in 0..n {
        let c = cell(i);
        let pi = t.pos(i);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(list) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) else {
                        continue;
                    };
                    for &j in list {
                        if j <= i || (rigid.contains(&t.phase[i]) && rigid.contains(&t.phase[j])) {
                            continue;
                        }
                        let pj = t.pos(j);
                        let d2: f64 = (0..3).map(|a| (pi[a] - pj[a]).powi(2)).sum();
                        let rs = 0.5 * (t.d[i] + t.d[j]);
                        let allowed = tol * t.d[i].min(t.d[j]);
                        if d2 < (rs * (1.0 - 1e-9) - allowed).powi(2) {
                            count += 1;
                            if first.is_none() {
                                first = Some((t.id[i], t.id[j], d2.sqrt(), rs));
                            }
                        }
                    }
                }
            }
        }
    }
    first.map(|(a, b, d, r)| (a, b, d, r, count))
}
