//! The solver's side of its sub-domain ([`crate::domain`]): the checks of a periodic box, the
//! wrap and the ghost layer at rebuilds, the forward refresh of the ghosts every step.

use polydem_core::Vec3;

use crate::config::{PeriodicBox, SolverConfig};
use crate::domain::{AXES, GhostSource, GhostTable, PeriodicDomain, shifted};
use crate::error::{SolverError, config_err};
use crate::kin::Kin;
use crate::outlet::OutletShape;

use super::Solver;

/// Check a periodic box against the rest of the configuration; its ghost width is checked
/// once the skin is known ([`Solver::check_ghost_width`]).
pub(super) fn check_periodic(
    cfg: &SolverConfig,
    b: &PeriodicBox,
) -> Result<PeriodicDomain, SolverError> {
    let (lo, hi) = (b.lo, b.hi);
    if !(lo.iter().chain(hi.iter()).all(|x| x.is_finite()) && (0..3).all(|k| lo[k] < hi[k])) {
        return Err(config_err(
            "periodic",
            format!("needs a finite box with lo < hi on every axis (got lo {lo:?}, hi {hi:?})"),
        ));
    }
    if !b.periodic.iter().any(|&p| p) {
        return Err(config_err(
            "periodic",
            "has no periodic axis (leave it out for an open box)",
        ));
    }
    if let Some(d) = b.max_diameter
        && !(d.is_finite() && d > 0.0)
    {
        return Err(config_err(
            "periodic.max_diameter",
            format!("must be > 0 m (got {d})"),
        ));
    }
    let axes = || (0..3).filter(|&k| b.periodic[k]);
    for (k, p) in cfg.planes.iter().enumerate() {
        if let Some(a) = axes().find(|&a| p.normal[a] != 0.0) {
            return Err(config_err(
                format!("planes[{k}]"),
                format!(
                    "cuts the periodic {} faces (its normal {:?} has a {} component): a plane \
                     beside a periodic axis must be parallel to it",
                    AXES[a], p.normal, AXES[a]
                ),
            ));
        }
    }
    // Outlets: a plane with a normal along a periodic axis would drain a half-space that the
    // period wraps; a box must lie inside the periodic box along those axes (positions are
    // folded into it before the test, so a particle past a face until the next rebuild is
    // tested where it is in the period).
    for (k, o) in cfg.outlets.iter().enumerate() {
        let bad = match &o.shape {
            OutletShape::Plane { normal, .. } => axes().find(|&a| normal[a] != 0.0).map(|a| {
                let why = format!(
                    "its normal {normal:?} has a {} component: an outlet plane beside a \
                         periodic axis must be parallel to it",
                    AXES[a]
                );
                (a, why)
            }),
            OutletShape::Box { min, max } => axes()
                .find(|&a| !(lo[a] <= min[a] && max[a] <= hi[a]))
                .map(|a| {
                    let why = format!(
                        "its box spans {} = [{}, {}] m, beyond the periodic box [{}, {}] m: an \
                         outlet box must lie inside it",
                        AXES[a], min[a], max[a], lo[a], hi[a]
                    );
                    (a, why)
                }),
        };
        if let Some((a, why)) = bad {
            return Err(config_err(
                format!("outlets[{k}]"),
                format!("crosses the periodic {} faces ({why})", AXES[a]),
            ));
        }
    }
    for (k, m) in cfg.meshes.iter().enumerate() {
        for v in &m.mesh.vertices {
            if let Some(a) = axes().find(|&a| !(lo[a] <= v[a] && v[a] <= hi[a])) {
                return Err(config_err(
                    format!("meshes[{k}]"),
                    format!(
                        "reaches past the periodic {} faces (a vertex at {} = {} m, outside \
                         [{}, {}] m): a mesh must stay inside the periodic box",
                        AXES[a], AXES[a], v[a], lo[a], hi[a]
                    ),
                ));
            }
        }
    }
    Ok(PeriodicDomain::new(*b))
}

impl Solver {
    /// The ghost width: the largest diameter the run can hold (declared, present, or
    /// `extra_d`) plus the skin, plus the cohesion's reach. No listed pair reaches further
    /// (half-skins are capped to fit, [`Solver::rebuild`]).
    pub(super) fn ghost_width(&self, extra_d: f64) -> f64 {
        let w = self.largest_diameter(extra_d) + self.lists.skin;
        if self.coh_reach > 0.0 {
            w + self.coh_reach
        } else {
            w
        }
    }

    /// The largest diameter present (over every rank), declared, or `extra_d`.
    fn largest_diameter(&self, extra_d: f64) -> f64 {
        let mut d = [self
            .diameter
            .iter()
            .copied()
            .fold(self.max_diameter.max(extra_d), f64::max)];
        if let Some(dom) = &self.domain
            && dom.ranks() > 1
        {
            dom.max_f64(&mut d);
        }
        d[0]
    }

    /// Refuse, by name, a periodic axis not longer than two ghost widths (a particle could
    /// then reach a particle and its image, or its own image). `extra_d`: the largest
    /// diameter about to be added.
    pub(super) fn check_ghost_width(&self, extra_d: f64) -> Result<(), SolverError> {
        let Some(d) = &self.domain else {
            return Ok(());
        };
        let w = self.ghost_width(extra_d);
        d.check_width(w)
            .map_err(|why| config_err("decomposition", why))?;
        let (lo, hi) = d.global_box();
        for k in (0..3).filter(|&k| d.periodic()[k]) {
            let l = hi[k] - lo[k];
            if !(l > 2.0 * w) {
                return Err(config_err(
                    "periodic",
                    format!(
                        "the periodic {} axis is {l} m long, not longer than two ghost widths \
                         2 × {w} m (largest diameter {} m + skin {} m + cohesion reach {} m)",
                        AXES[k],
                        self.largest_diameter(extra_d),
                        self.lists.skin,
                        self.coh_reach
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Where a particle centred at `p` lies outside the periodic box along a periodic axis:
    /// the message, or None.
    pub(super) fn outside_periodic_box(&self, p: &Vec3) -> Option<String> {
        let d = self.domain.as_ref()?;
        let (lo, hi) = d.global_box();
        (0..3)
            .find(|&k| d.periodic()[k] && !(lo[k] <= p[k] && p[k] < hi[k]))
            .map(|k| {
                format!(
                    "centre {} = {} m is outside the periodic box [{}, {}) m",
                    AXES[k], p[k], lo[k], hi[k]
                )
            })
    }

    /// At a rebuild: particles past a periodic face are shifted back by the period, with
    /// their wall springs' contact points; the energy budget follows the potential energy
    /// the shift changes (gravity along a periodic axis).
    pub(super) fn wrap_periodic(&mut self) {
        let Some(d) = self.domain.as_mut() else {
            return;
        };
        let mut moved = Vec::new();
        d.wrap(&self.pos, &mut moved);
        for (i, s) in moved {
            let i = i as usize;
            let p = &mut self.pos[i];
            *p = Vec3::new(shifted(p.x, s.x), shifted(p.y, s.y), shifted(p.z, s.z));
            for h in &mut self.walls.hist[i] {
                let q = &mut h.point;
                *q = Vec3::new(shifted(q.x, s.x), shifted(q.y, s.y), shifted(q.z, s.z));
            }
            self.guard
                .events
                .add(-(self.mass[i] * self.gravity.dot(&s)));
            self.wraps += 1;
        }
    }

    /// The ghost layer of the owned particles at `pos` (the positions at a build) with the
    /// current radii and half-skins.
    pub(super) fn ghost_layer_at(&mut self, pos: &[Vec3]) -> GhostTable {
        let w = self.layer_width();
        let mut g = GhostTable::default();
        if let Some(d) = self.domain.as_mut() {
            let src = GhostSource {
                id: &self.id,
                pos,
                radius: &self.radius,
                half_skin: &self.lists.half_skin,
            };
            d.ghost_layer(&src, w, &mut g);
        }
        g
    }

    /// The width of the ghost layer at a rebuild: no listed pair reaches further than
    /// r_i + h_i + r_j + h_j (+ the cohesion's reach) ≤ 2 max(r + h) + reach (over every
    /// rank), nor than the ghost width of the checks.
    pub(super) fn layer_width(&self) -> f64 {
        let reach = self
            .radius
            .iter()
            .zip(&self.lists.half_skin)
            .map(|(r, h)| r + h)
            .fold(0.0, f64::max);
        let mut w = [if self.coh_reach > 0.0 {
            2.0 * reach + self.coh_reach
        } else {
            2.0 * reach
        }];
        if let Some(d) = &self.domain
            && d.ranks() > 1
        {
            d.max_f64(&mut w);
        }
        w[0].max(self.ghost_width(0.0))
    }

    /// Along a periodic axis the ghost layer must stay under half the period (a particle
    /// would otherwise reach a particle and its image): cap the half-skins to r + h ≤ L/4
    /// (the widening for fast particles is what is capped; the checks keep L above two
    /// ghost widths, so skin/2 always fits).
    pub(super) fn cap_half_skins(&mut self) {
        let Some(d) = &self.domain else {
            return;
        };
        let (lo, hi) = d.global_box();
        let Some(l) = (0..3)
            .filter(|&k| d.periodic()[k])
            .map(|k| hi[k] - lo[k])
            .reduce(f64::min)
        else {
            return;
        };
        let most = 0.25 * l * (1.0 - 1e-12) - 0.5 * self.coh_reach;
        for (h, r) in self.lists.half_skin.iter_mut().zip(&self.radius) {
            *h = h.min(most - r);
        }
    }

    /// Every step: the ghosts' packed state from their sources (`kp`, `kin` sized to owned +
    /// ghosts).
    pub(super) fn forward_ghosts(&mut self) {
        let n = self.pos.len();
        let m = n + self.ghosts.len();
        self.kp.resize(m, [0.0; 4]);
        self.kin.resize(m, Kin::default());
        if let Some(d) = self.domain.as_mut() {
            d.forward(n, &mut self.kp, &mut self.kin);
        }
    }

    /// The global id of packed index `j` (an owned particle or a ghost).
    pub(super) fn id_of(&self, j: usize) -> u64 {
        let n = self.pos.len();
        if j < n {
            self.id[j]
        } else {
            self.ghosts.id[j - n]
        }
    }

    /// The separation `d` reduced to its nearest periodic image.
    pub(super) fn nearest_image(&self, mut d: Vec3) -> Vec3 {
        if let Some(dom) = &self.domain {
            let (lo, hi) = dom.global_box();
            for k in (0..3).filter(|&k| dom.periodic()[k]) {
                let l = hi[k] - lo[k];
                if d[k] > 0.5 * l {
                    d[k] -= l;
                } else if d[k] < -0.5 * l {
                    d[k] += l;
                }
            }
        }
        d
    }
}
