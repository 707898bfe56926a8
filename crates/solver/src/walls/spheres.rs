//! A rigid particle group as a wall: spheres fixed in the group's own frame (their reference
//! centres and radii), a bin grid of them for the candidate search, and the contacts of a
//! free sphere with them (two spheres' geometry: the pair kernel's normal, overlap, lever arm
//! and effective radius; the group's side has infinite mass).

use polydem_core::Vec3;

use super::WallContact;

/// The spheres of one rigid group, in its reference frame.
#[derive(Debug, Clone)]
pub(crate) struct SphereGroup {
    /// The phase (1-based).
    pub phase: u32,
    /// Global ids of the group's particles, in the order given.
    pub ids: Vec<u64>,
    /// Diameters, m.
    pub diameter: Vec<f64>,
    /// Reference centres, m.
    pub center: Vec<Vec3>,
    radius: Vec<f64>,
    r_max: f64,
    /// Uniform bins (side `h` from `lo`, `n` per axis), each listing the spheres whose
    /// centre lies in it (CSR).
    lo: Vec3,
    h: f64,
    n: [usize; 3],
    start: Vec<u32>,
    members: Vec<u32>,
}

/// A contact with a sphere of a rigid group: what the wall law needs beyond a wall's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SphereContact {
    /// The group's phase, 0-based (the pair parameters are the two phases').
    pub phase: u32,
    /// The group sphere's radius R, m (the cohesion of a pair takes both radii).
    pub radius: f64,
    /// Effective radius r·R/(r + R), m.
    pub r_eff: f64,
    /// Lever arm from the free particle's centre to the contact point, m (the pair kernel's
    /// (d² + r² − R²)/(2d)).
    pub arm: f64,
}

impl SphereGroup {
    /// The group of spheres (phase `phase`, 1-based) with these ids, diameters and centres.
    pub fn new(phase: u32, ids: Vec<u64>, diameter: Vec<f64>, center: Vec<Vec3>) -> Self {
        let radius: Vec<f64> = diameter.iter().map(|d| 0.5 * d).collect();
        let r_max = radius.iter().copied().fold(0.0, f64::max);
        let mut lo = Vec3::repeat(f64::INFINITY);
        let mut hi = Vec3::repeat(f64::NEG_INFINITY);
        for c in &center {
            lo = lo.inf(c);
            hi = hi.sup(c);
        }
        if center.is_empty() {
            lo = Vec3::zeros();
            hi = Vec3::zeros();
        }
        let ext = hi - lo;
        // Bins about a diameter wide (at most 64 along the longest side).
        let h = (2.0 * r_max).max(ext.max() / 64.0).max(1e-12);
        let n = [0, 1, 2].map(|k| ((ext[k] / h).floor() as usize + 1).min(4096));
        let cell = |c: &Vec3| -> usize {
            let i = |k: usize| (((c[k] - lo[k]) / h).floor().max(0.0) as usize).min(n[k] - 1);
            (i(0) * n[1] + i(1)) * n[2] + i(2)
        };
        let mut count = vec![0u32; n[0] * n[1] * n[2] + 1];
        for c in &center {
            count[cell(c) + 1] += 1;
        }
        for k in 1..count.len() {
            count[k] += count[k - 1];
        }
        let start = count.clone();
        let mut fill = count;
        let mut members = vec![0u32; center.len()];
        for (s, c) in center.iter().enumerate() {
            let b = cell(c);
            members[fill[b] as usize] = s as u32;
            fill[b] += 1;
        }
        Self {
            phase,
            ids,
            diameter,
            center,
            radius,
            r_max,
            lo,
            h,
            n,
            start,
            members,
        }
    }

    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.center.len()
    }

    /// A sphere holding every sphere of the group (centre, radius), m.
    pub fn bounding_sphere(&self) -> (Vec3, f64) {
        if self.center.is_empty() {
            return (Vec3::zeros(), 0.0);
        }
        let mut lo = Vec3::repeat(f64::INFINITY);
        let mut hi = Vec3::repeat(f64::NEG_INFINITY);
        for c in &self.center {
            lo = lo.inf(c);
            hi = hi.sup(c);
        }
        let m = 0.5 * (lo + hi);
        let r = self
            .center
            .iter()
            .zip(&self.radius)
            .map(|(c, r)| (c - m).norm() + r)
            .fold(0.0, f64::max);
        (m, r)
    }

    /// The spheres closer to the reference point `q` than `reach` plus their radius (their
    /// surfaces within `reach` of `q`), in ascending order, into `out`.
    pub fn within(&self, q: &Vec3, reach: f64, out: &mut Vec<u32>) {
        out.clear();
        if self.center.is_empty() {
            return;
        }
        let r = reach + self.r_max;
        let h = self.h;
        let rng = |k: usize| -> Option<(usize, usize)> {
            let a = ((q[k] - r - self.lo[k]) / h).floor();
            let b = ((q[k] + r - self.lo[k]) / h).floor();
            let n = self.n[k] as f64;
            if b < 0.0 || a >= n {
                return None;
            }
            Some((a.max(0.0) as usize, b.min(n - 1.0) as usize))
        };
        let (Some((x0, x1)), Some((y0, y1)), Some((z0, z1))) = (rng(0), rng(1), rng(2)) else {
            return;
        };
        for ix in x0..=x1 {
            for iy in y0..=y1 {
                for iz in z0..=z1 {
                    let c = (ix * self.n[1] + iy) * self.n[2] + iz;
                    for &s in &self.members[self.start[c] as usize..self.start[c + 1] as usize] {
                        let lim = reach + self.radius[s as usize];
                        if (q - self.center[s as usize]).norm_squared() < lim * lim {
                            out.push(s);
                        }
                    }
                }
            }
        }
        out.sort_unstable();
    }

    /// The contacts of a sphere at `q` (the group's frame) of radius `r` with the candidate
    /// spheres `cands`, up to `margin` apart (negative overlap, for the dashpot fraction),
    /// appended to `out` in the group's frame: the normal from the free centre to the group's
    /// sphere, the contact point at the lever arm along it, and as the key the group sphere's
    /// reference centre (its springs are matched to that sphere exactly).
    pub fn contacts(
        &self,
        obj: u32,
        q: &Vec3,
        r: f64,
        margin: f64,
        cands: &[u32],
        out: &mut Vec<WallContact>,
    ) {
        for &s in cands {
            let (c, rs) = (self.center[s as usize], self.radius[s as usize]);
            let d = c - q;
            let dist2 = d.norm_squared();
            let dist = dist2.sqrt();
            if dist == 0.0 {
                continue;
            }
            let overlap = r + rs - dist;
            if overlap <= -margin {
                continue;
            }
            let inv = 1.0 / dist;
            let n = d * inv;
            let arm = 0.5 * (dist2 + r * r - rs * rs) * inv;
            out.push(WallContact {
                obj,
                normal: n,
                overlap,
                point: q + n * arm,
                key: c,
                vel: Vec3::zeros(),
                spin: Vec3::zeros(),
                sphere: Some(SphereContact {
                    phase: self.phase - 1,
                    radius: rs,
                    r_eff: r * rs / (r + rs),
                    arm,
                }),
            });
        }
    }
}
