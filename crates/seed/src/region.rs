//! Regions to seed: a box, or a box intersected with the inside of a wall mesh.

use polydem_geometry::{Point3, WallMesh};

use crate::error::SeedError;

/// A solid whose inside particles are seeded into, with walls they must keep clear of.
///
/// Implemented for [`WallMesh`] (inside of the capped closure, distance to the mesh
/// triangles, caps excluded).
pub trait Solid {
    /// True when `p` (m) is inside.
    fn contains(&self, p: [f64; 3]) -> bool;
    /// True when no wall facet is closer to `p` than `clearance` (m).
    fn clear_of_walls(&self, p: [f64; 3], clearance: f64) -> bool;
    /// Axis-aligned bounds of the solid, m.
    fn bounds(&self) -> ([f64; 3], [f64; 3]);
}

impl Solid for WallMesh {
    fn contains(&self, p: [f64; 3]) -> bool {
        self.is_inside(&Point3::from(p))
    }
    fn clear_of_walls(&self, p: [f64; 3], clearance: f64) -> bool {
        // A BVH walk pruned at the clearance is much cheaper than the nearest-facet search
        // for sites far from walls, and allocates nothing when no facet is that close.
        // `triangles_within` is inclusive, so a facet at exactly `clearance` rejects: the
        // particle then cannot touch it.
        let mut near = Vec::new();
        self.triangles_within(&Point3::from(p), clearance, &mut near);
        near.is_empty()
    }
    fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        WallMesh::bounds(self)
    }
}

/// Where to seed: the box `[lo, hi]`, optionally intersected with the inside of a solid.
///
/// The box faces count as walls too (particles keep the wall clearance from them): for
/// MFiX's hopper the box is the domain, whose bottom is a wall.
#[derive(Clone, Copy)]
pub struct Region<'a> {
    lo: [f64; 3],
    hi: [f64; 3],
    solid: Option<&'a dyn Solid>,
    volume: f64,
}

impl std::fmt::Debug for Region<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Region")
            .field("lo", &self.lo)
            .field("hi", &self.hi)
            .field("solid", &self.solid.is_some())
            .field("volume", &self.volume)
            .finish()
    }
}

fn check_box(lo: [f64; 3], hi: [f64; 3]) -> Result<(), SeedError> {
    if (0..3).all(|k| lo[k].is_finite() && hi[k].is_finite() && lo[k] < hi[k]) {
        Ok(())
    } else {
        Err(SeedError::BadBox { lo, hi })
    }
}

/// Relative tolerance on a boundary loop's flatness, of the mesh's bounding-box diagonal.
///
/// A planar rim written to ASCII STL with 6–7 significant digits deviates from its plane by
/// ~1e-7 of the model size; a hole torn into a curved wall deviates by a fraction of the
/// hole's size (millimetres for the hopper), so 1e-5 of the diagonal (2 µm for the 0.22 m
/// hopper) separates the two.
pub const PLANAR_LOOP_TOL_REL: f64 = 1e-5;

impl<'a> Region<'a> {
    /// The box `[lo, hi]` (m).
    ///
    /// # Errors
    /// [`SeedError::BadBox`] for an empty, inverted or non-finite box.
    pub fn new_box(lo: [f64; 3], hi: [f64; 3]) -> Result<Region<'static>, SeedError> {
        check_box(lo, hi)?;
        let volume = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
        Ok(Region {
            lo,
            hi,
            solid: None,
            volume,
        })
    }

    /// The box `[lo, hi]` intersected with the inside of `wall`'s capped closure. The
    /// region volume is the exact volume of that intersection ([`volume_in_box`]).
    ///
    /// # Errors
    /// [`SeedError::BadBox`]; where closure matters, a mesh that cannot be closed:
    /// [`SeedError::NonManifoldEdge`], [`SeedError::InconsistentWinding`],
    /// [`SeedError::BrokenBoundary`], [`SeedError::UnclosableHole`] (a boundary loop that
    /// is not planar within [`PLANAR_LOOP_TOL_REL`]), [`SeedError::EmptyMesh`].
    pub fn in_wall(
        lo: [f64; 3],
        hi: [f64; 3],
        wall: &'a WallMesh,
    ) -> Result<Region<'a>, SeedError> {
        check_box(lo, hi)?;
        check_closable(wall)?;
        let volume = volume_in_box(wall, lo, hi);
        Ok(Region {
            lo,
            hi,
            solid: Some(wall),
            volume,
        })
    }

    /// The box intersected with any [`Solid`], of given region volume `volume` (m³).
    ///
    /// # Errors
    /// [`SeedError::BadBox`], [`SeedError::BadRegionVolume`].
    pub fn with_solid(
        lo: [f64; 3],
        hi: [f64; 3],
        solid: &'a dyn Solid,
        volume: f64,
    ) -> Result<Region<'a>, SeedError> {
        check_box(lo, hi)?;
        Region {
            lo,
            hi,
            solid: Some(solid),
            volume: 0.0,
        }
        .with_volume(volume)
    }

    /// Replace the region volume the solids fraction refers to (e.g. MFiX's cut-cell
    /// `IC_VOL`), m³.
    ///
    /// # Errors
    /// [`SeedError::BadRegionVolume`] unless finite and > 0.
    pub fn with_volume(mut self, volume: f64) -> Result<Self, SeedError> {
        if !(volume.is_finite() && volume > 0.0) {
            return Err(SeedError::BadRegionVolume { value: volume });
        }
        self.volume = volume;
        Ok(self)
    }

    /// Region volume, m³ (what a solids fraction refers to).
    pub fn volume(&self) -> f64 {
        self.volume
    }

    /// The box, m.
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        (self.lo, self.hi)
    }

    /// The solid, if any.
    pub fn solid(&self) -> Option<&'a dyn Solid> {
        self.solid
    }

    /// Bounds of the box intersected with the solid's bounds; `None` when empty.
    pub(crate) fn search_bounds(&self) -> Option<([f64; 3], [f64; 3])> {
        let (mut lo, mut hi) = (self.lo, self.hi);
        if let Some(s) = self.solid {
            let (slo, shi) = s.bounds();
            for k in 0..3 {
                lo[k] = lo[k].max(slo[k]);
                hi[k] = hi[k].min(shi[k]);
            }
        }
        (0..3).all(|k| lo[k] < hi[k]).then_some((lo, hi))
    }

    /// Whether a particle centre at `p` is in the region and at least `clearance` from every
    /// wall (box faces and solid facets).
    #[inline]
    pub fn accepts(&self, p: [f64; 3], clearance: f64) -> bool {
        for ((&x, &lo), &hi) in p.iter().zip(&self.lo).zip(&self.hi) {
            if !(x >= lo + clearance && x <= hi - clearance) {
                return false;
            }
        }
        match self.solid {
            None => true,
            Some(s) => s.clear_of_walls(p, clearance) && s.contains(p),
        }
    }
}

/// Check that `wall` closes into a well-defined solid (see [`Region::in_wall`]).
///
/// # Errors
/// As [`Region::in_wall`].
pub fn check_closable(wall: &WallMesh) -> Result<(), SeedError> {
    let dg = wall.diagnostics();
    if let Some(&[a, b]) = dg.non_manifold_edges.first() {
        return Err(SeedError::NonManifoldEdge { a, b });
    }
    if let Some(&[a, b]) = dg.inconsistent_edges.first() {
        return Err(SeedError::InconsistentWinding { a, b });
    }
    if let Some(ch) = dg.open_chains.first() {
        return Err(SeedError::BrokenBoundary {
            vertex: ch.first().copied().unwrap_or(0),
        });
    }
    let (lo, hi) = wall.bounds();
    let diag = ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2) + (hi[2] - lo[2]).powi(2)).sqrt();
    for l in &dg.boundary_loops {
        if !(l.max_plane_deviation <= PLANAR_LOOP_TOL_REL * diag) {
            return Err(SeedError::UnclosableHole {
                vertices: l.vertices.len(),
                deviation: l.max_plane_deviation,
            });
        }
    }
    if !(wall.enclosed_volume() > 0.0) {
        return Err(SeedError::EmptyMesh {
            triangles: wall.num_triangles(),
        });
    }
    Ok(())
}

/// Exact volume (m³, up to round-off) of the box `[lo, hi]` intersected with the inside of
/// `wall`'s capped closure.
///
/// Method: the winding number of a closed oriented surface is the signed sum of the
/// indicators of the tetrahedra `(O, t)` over its triangles `t`, for any apex `O`; so the
/// volume inside the box is `Σ_t sign(t) · vol(box ∩ tet(O, t))`, each term a convex
/// polyhedron clipped by six planes. With the box containing the mesh this is the enclosed
/// volume.
pub fn volume_in_box(wall: &WallMesh, lo: [f64; 3], hi: [f64; 3]) -> f64 {
    let (mlo, mhi) = wall.bounds();
    let o = [0, 1, 2].map(|k| 0.5 * (mlo[k] + mhi[k]));
    let mut total = 0.0;
    let mut add = |t: [[f64; 3]; 3]| {
        let tet = [o, t[0], t[1], t[2]];
        let six = det3(sub(t[0], o), sub(t[1], o), sub(t[2], o));
        if six == 0.0 {
            return;
        }
        total += six.signum() * tet_box_volume(&tet, six.abs() / 6.0, lo, hi);
    };
    for i in 0..wall.num_triangles() as u32 {
        add(wall.triangle(i).map(|p| [p.x, p.y, p.z]));
    }
    for c in wall.cap_triangles() {
        add(c.map(|p| [p.x, p.y, p.z]));
    }
    // Inward normals give a negative signed sum.
    total * wall.signed_volume().signum()
}

#[inline]
fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
fn det3(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
        + a[2] * (b[0] * c[1] - b[1] * c[0])
}

/// Volume of a tetrahedron (of volume `full`) clipped to the box.
fn tet_box_volume(tet: &[[f64; 3]; 4], full: f64, lo: [f64; 3], hi: [f64; 3]) -> f64 {
    let mut tlo = tet[0];
    let mut thi = tet[0];
    for p in &tet[1..] {
        for k in 0..3 {
            tlo[k] = tlo[k].min(p[k]);
            thi[k] = thi[k].max(p[k]);
        }
    }
    if (0..3).any(|k| thi[k] <= lo[k] || tlo[k] >= hi[k]) {
        return 0.0;
    }
    if (0..3).all(|k| tlo[k] >= lo[k] && thi[k] <= hi[k]) {
        return full;
    }
    let [a, b, c, d] = *tet;
    let mut faces: Vec<Vec<[f64; 3]>> =
        vec![vec![a, b, c], vec![a, b, d], vec![a, c, d], vec![b, c, d]];
    for k in 0..3 {
        if tlo[k] < lo[k] {
            faces = clip(faces, k, lo[k], false);
        }
        if thi[k] > hi[k] {
            faces = clip(faces, k, hi[k], true);
        }
        if faces.is_empty() {
            return 0.0;
        }
    }
    convex_volume(&faces)
}

/// Clip a convex polyhedron (as faces) to `x_k ≤ v` (`below`) or `x_k ≥ v`, closing it with
/// the cap polygon on the plane.
fn clip(faces: Vec<Vec<[f64; 3]>>, k: usize, v: f64, below: bool) -> Vec<Vec<[f64; 3]>> {
    let side = |p: &[f64; 3]| if below { p[k] - v } else { v - p[k] };
    let mut out = Vec::with_capacity(faces.len() + 1);
    let mut cap: Vec<[f64; 3]> = Vec::new();
    for f in faces {
        let mut poly = Vec::with_capacity(f.len() + 2);
        for i in 0..f.len() {
            let p = f[i];
            let q = f[(i + 1) % f.len()];
            let (sp, sq) = (side(&p), side(&q));
            if sp <= 0.0 {
                poly.push(p);
                if sp == 0.0 {
                    cap.push(p);
                }
            }
            if (sp < 0.0 && sq > 0.0) || (sp > 0.0 && sq < 0.0) {
                let t = sp / (sp - sq);
                let mut x = [
                    p[0] + t * (q[0] - p[0]),
                    p[1] + t * (q[1] - p[1]),
                    p[2] + t * (q[2] - p[2]),
                ];
                x[k] = v;
                poly.push(x);
                cap.push(x);
            }
        }
        if poly.len() >= 3 {
            out.push(poly);
        }
    }
    if cap.len() >= 3 {
        // Order the (convex) cap around its centroid in the plane.
        let (u, w) = ((k + 1) % 3, (k + 2) % 3);
        let n = cap.len() as f64;
        let cu = cap.iter().map(|p| p[u]).sum::<f64>() / n;
        let cw = cap.iter().map(|p| p[w]).sum::<f64>() / n;
        cap.sort_by(|p, q| {
            (p[w] - cw)
                .atan2(p[u] - cu)
                .total_cmp(&(q[w] - cw).atan2(q[u] - cu))
        });
        cap.dedup_by(|p, q| p == q);
        if cap.len() >= 3 {
            out.push(cap);
        }
    }
    out
}

/// Volume of a convex polyhedron given by its faces (any orientation).
fn convex_volume(faces: &[Vec<[f64; 3]>]) -> f64 {
    let mut c = [0.0; 3];
    let mut n = 0.0;
    for f in faces {
        for p in f {
            for k in 0..3 {
                c[k] += p[k];
            }
            n += 1.0;
        }
    }
    let c = c.map(|x| x / n);
    let mut v = 0.0;
    for f in faces {
        for i in 1..f.len().saturating_sub(1) {
            v += det3(sub(f[0], c), sub(f[i], c), sub(f[i + 1], c)).abs();
        }
    }
    v / 6.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use polydem_geometry::{HopperParams, box_mesh, hopper};

    #[test]
    fn box_in_box_volume_is_exact() {
        // Closed unit cube (inward and outward normals) cut by an offset box: the overlap is
        // a 0.5 × 0.25 × 1 block, exactly.
        for inward in [false, true] {
            let w = WallMesh::new(&box_mesh([0.0; 3], [1.0; 3], inward)).unwrap();
            let v = volume_in_box(&w, [0.5, -1.0, 0.75], [2.0, 2.0, 2.0]);
            assert!((v - 0.5 * 0.25).abs() < 1e-14, "{v}");
            let v = volume_in_box(&w, [-1.0; 3], [2.0; 3]);
            assert!((v - 1.0).abs() < 1e-14, "{v}");
            assert_eq!(volume_in_box(&w, [1.5; 3], [2.0; 3]), 0.0);
        }
    }

    #[test]
    fn hopper_slices_match_prism_and_frustum() {
        let p = HopperParams::mfix_tutorial();
        let w = WallMesh::new(&hopper(&p)).unwrap();
        let n = 52.0f64;
        let area = |r: f64| 0.5 * n * r * r * (std::f64::consts::TAU / n).sin();
        // Whole hopper: the exact polygonal volume (round-off ~1e-16 relative; 1e-12 bound).
        let all = volume_in_box(&w, [-1.0; 3], [1.0; 3]);
        assert!((all / p.polygonal_volume() - 1.0).abs() < 1e-12, "{all}");
        // A slice of the cylinder is a prism A(R)·h.
        let v = volume_in_box(&w, [-1.0, 0.05, -1.0], [1.0, 0.15, 1.0]);
        assert!((v / (area(0.0625) * 0.1) - 1.0).abs() < 1e-12, "{v}");
        // The cone from y = 0 to 0.0175 (r 12.5 → 37.5 mm) is a frustum h/3 (A1 + A2 + √(A1A2)).
        let (a1, a2) = (area(0.0125), area(0.0375));
        let exact = 0.0175 / 3.0 * (a1 + a2 + (a1 * a2).sqrt());
        let v = volume_in_box(&w, [-1.0, 0.0, -1.0], [1.0, 0.0175, 1.0]);
        assert!((v / exact - 1.0).abs() < 1e-12, "{v} vs {exact}");
        // Half of the hopper (x ≤ axis): exactly half the volume by mirror symmetry of the
        // 52-gon with vertex 0 on +x.
        let v = volume_in_box(&w, [-1.0; 3], [0.0625, 1.0, 1.0]);
        assert!(
            (v / (0.5 * p.polygonal_volume()) - 1.0).abs() < 1e-12,
            "{v}"
        );
    }
}
