//! The lattice frame: `h` against gravity, `a` and `b` horizontal.

use crate::error::SeedError;

/// An orthonormal frame `(a, h, b)` with `h = −ĝ`.
///
/// With gravity along a coordinate axis the frame is a signed permutation of the world axes
/// (so lattice coordinates map to world coordinates without rounding): `h = ∓` that axis,
/// `a` the lower-numbered remaining axis and `b` the other (gravity −y gives `a = x`,
/// `h = y`, `b = z`, MFiX's rows along x and layers along y).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Unit vectors of `a`, `h`, `b` in world coordinates.
    pub axes: [[f64; 3]; 3],
    /// For an axis-aligned frame: which world axis each lattice axis is, and its sign.
    pub aligned: Option<[(usize, f64); 3]>,
}

impl Frame {
    /// The frame for gravity direction `g` (any length).
    ///
    /// # Errors
    /// [`SeedError::BadGravity`] when `g` is zero or not finite.
    pub fn from_gravity(g: [f64; 3]) -> Result<Self, SeedError> {
        let n = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        if !(n.is_finite() && n > 0.0) {
            return Err(SeedError::BadGravity { value: g });
        }
        let nonzero: Vec<usize> = (0..3).filter(|&k| g[k] != 0.0).collect();
        if let [u] = nonzero[..] {
            let sign = -g[u].signum();
            let others: Vec<usize> = (0..3).filter(|&k| k != u).collect();
            let unit = |k: usize, s: f64| {
                let mut v = [0.0; 3];
                v[k] = s;
                v
            };
            return Ok(Frame {
                axes: [unit(others[0], 1.0), unit(u, sign), unit(others[1], 1.0)],
                aligned: Some([(others[0], 1.0), (u, sign), (others[1], 1.0)]),
            });
        }
        let h = [-g[0] / n, -g[1] / n, -g[2] / n];
        // Start `a` from the world axis least aligned with h.
        let m = (0..3)
            .min_by(|&i, &j| h[i].abs().total_cmp(&h[j].abs()))
            .unwrap_or(0);
        let mut e = [0.0; 3];
        e[m] = 1.0;
        let dot = e[0] * h[0] + e[1] * h[1] + e[2] * h[2];
        let mut a = [e[0] - dot * h[0], e[1] - dot * h[1], e[2] - dot * h[2]];
        let an = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        a = a.map(|c| c / an);
        // b = a × h keeps the frame right-handed with (a, h, b) like (x, y, z).
        let b = [
            a[1] * h[2] - a[2] * h[1],
            a[2] * h[0] - a[0] * h[2],
            a[0] * h[1] - a[1] * h[0],
        ];
        Ok(Frame {
            axes: [a, h, b],
            aligned: None,
        })
    }

    /// World coordinates of lattice-frame point `l`.
    #[inline]
    pub fn to_world(&self, l: [f64; 3]) -> [f64; 3] {
        if let Some(al) = self.aligned {
            let mut p = [0.0; 3];
            for (c, &(k, s)) in al.iter().enumerate() {
                p[k] = s * l[c];
            }
            return p;
        }
        let [a, h, b] = self.axes;
        [0, 1, 2].map(|k| a[k] * l[0] + h[k] * l[1] + b[k] * l[2])
    }

    /// Lattice-frame coordinates of world point `p`.
    #[inline]
    pub fn to_local(&self, p: [f64; 3]) -> [f64; 3] {
        if let Some(al) = self.aligned {
            return al.map(|(k, s)| s * p[k]);
        }
        self.axes.map(|e| e[0] * p[0] + e[1] * p[1] + e[2] * p[2])
    }

    /// Map per-world-axis factors onto the lattice axes.
    ///
    /// # Errors
    /// [`SeedError::AnisotropicFactorsWithTiltedGravity`] when the frame is tilted and the
    /// factors differ between axes.
    pub(crate) fn map_factors(
        &self,
        g: [f64; 3],
        space: [f64; 3],
        rand: [f64; 3],
    ) -> Result<([f64; 3], [f64; 3]), SeedError> {
        match self.aligned {
            Some(al) => Ok((al.map(|(k, _)| space[k]), al.map(|(k, _)| rand[k]))),
            None => {
                let iso = |f: [f64; 3]| f[0] == f[1] && f[1] == f[2];
                if iso(space) && iso(rand) {
                    Ok((space, rand))
                } else {
                    Err(SeedError::AnisotropicFactorsWithTiltedGravity {
                        gravity: g,
                        space,
                        rand,
                    })
                }
            }
        }
    }

    /// Bounds in the lattice frame of the world box `[lo, hi]`.
    pub(crate) fn local_bounds(&self, lo: [f64; 3], hi: [f64; 3]) -> ([f64; 3], [f64; 3]) {
        let mut llo = [f64::INFINITY; 3];
        let mut lhi = [f64::NEG_INFINITY; 3];
        for c in 0..8 {
            let p = [0, 1, 2].map(|k| if c >> k & 1 == 1 { hi[k] } else { lo[k] });
            let l = self.to_local(p);
            for k in 0..3 {
                llo[k] = llo[k].min(l[k]);
                lhi[k] = lhi[k].max(l[k]);
            }
        }
        (llo, lhi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_gravity_is_mfix_frame() {
        let f = Frame::from_gravity([0.0, -9.80665, 0.0]).unwrap();
        assert_eq!(f.axes, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        assert_eq!(f.to_world([1.0, 2.0, 3.0]), [1.0, 2.0, 3.0]);
        let f = Frame::from_gravity([0.0, 0.0, 3.0]).unwrap();
        assert_eq!(f.to_world([1.0, 2.0, 3.0]), [1.0, 3.0, -2.0]);
        assert_eq!(f.to_local([1.0, 3.0, -2.0]), [1.0, 2.0, 3.0]);
    }

    #[test]
    fn tilted_frame_is_orthonormal_and_inverts() {
        let f = Frame::from_gravity([1.0, -2.0, 0.5]).unwrap();
        for i in 0..3 {
            for j in 0..3 {
                let d: f64 = (0..3).map(|k| f.axes[i][k] * f.axes[j][k]).sum();
                assert!((d - if i == j { 1.0 } else { 0.0 }).abs() < 1e-14);
            }
        }
        let g = [1.0, -2.0, 0.5];
        let gn = (1.0f64 + 4.0 + 0.25).sqrt();
        for (h, g) in f.axes[1].iter().zip(g) {
            assert!((h + g / gn).abs() < 1e-15);
        }
        let p = [0.3, -0.2, 0.7];
        let q = f.to_world(f.to_local(p));
        for k in 0..3 {
            assert!((p[k] - q[k]).abs() < 1e-15);
        }
        assert!(matches!(
            Frame::from_gravity([0.0; 3]),
            Err(SeedError::BadGravity { .. })
        ));
    }
}
