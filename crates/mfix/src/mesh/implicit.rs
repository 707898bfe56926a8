//! Implicit shapes as MFiX's GUI defines them (VTK's implicit functions: negative inside),
//! their placement, and their boolean combinations.
//!
//! - sphere: |p|² − r²; box: the signed distance to the box of sides `lengthx/y/z`;
//!   cylinder: x² + z² − r² about the y axis, cut to |y| ≤ h/2; cone: y² + z² − x²·(r/h)²
//!   about the x axis, cut to 0 ≤ x ≤ h (apex at x = 0) and shifted by h/2 along its axis;
//!   quadric: a0x² + a1y² + a2z² + a3xy + a4yz + a5xz + a6x + a7y + a8z + a9.
//! - placement: the point p is taken to the shape's frame as Rz·Ry·Rx·(p − c) (rotations in
//!   degrees, about x, then y, then z).
//! - union: the minimum; intersection: the maximum; difference: the first child's value,
//!   raised to −f of each other child where that is larger.

/// One implicit shape or combination.
#[derive(Debug, Clone, PartialEq)]
pub enum Implicit {
    /// |p|² − r².
    Sphere {
        /// Radius, m.
        r: f64,
    },
    /// The box of the given full side lengths about the origin.
    Box {
        /// Side lengths, m.
        size: [f64; 3],
    },
    /// A cylinder about the y axis, height `h` centred on the origin.
    Cylinder {
        /// Radius, m.
        r: f64,
        /// Height, m.
        h: f64,
    },
    /// A cone about the x axis, apex at x = −h/2 in its frame after the GUI's shift.
    Cone {
        /// Base radius, m.
        r: f64,
        /// Height, m.
        h: f64,
    },
    /// A general quadric, coefficients a0 … a9.
    Quadric {
        /// The coefficients.
        a: [f64; 10],
    },
    /// A shape moved and turned.
    Placed {
        /// Centre c, m.
        centre: [f64; 3],
        /// Rotations about x, y, z, degrees.
        rotation: [f64; 3],
        /// The shape in its own frame.
        shape: Box<Implicit>,
    },
    /// min over the children.
    Union(Vec<Implicit>),
    /// max over the children.
    Intersection(Vec<Implicit>),
    /// The first child minus the others.
    Difference(Vec<Implicit>),
}

/// `p` rotated by `deg` degrees about axis `axis` (0, 1, 2), right-handed.
fn rotate(p: [f64; 3], axis: usize, deg: f64) -> [f64; 3] {
    if deg == 0.0 {
        return p;
    }
    let (s, c) = deg.to_radians().sin_cos();
    let (u, w) = match axis {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    };
    let mut q = p;
    q[u] = c * p[u] - s * p[w];
    q[w] = s * p[u] + c * p[w];
    q
}

impl Implicit {
    /// The value at `p`: negative inside, positive outside.
    pub fn value(&self, p: [f64; 3]) -> f64 {
        let [x, y, z] = p;
        match self {
            Implicit::Sphere { r } => x * x + y * y + z * z - r * r,
            Implicit::Box { size } => {
                let d: [f64; 3] = std::array::from_fn(|a| p[a].abs() - 0.5 * size[a]);
                if d.iter().all(|v| *v <= 0.0) {
                    d[0].max(d[1]).max(d[2])
                } else {
                    d.iter().map(|v| v.max(0.0).powi(2)).sum::<f64>().sqrt()
                }
            }
            Implicit::Cylinder { r, h } => {
                (x * x + z * z - r * r).max(y - 0.5 * h).max(-y - 0.5 * h)
            }
            Implicit::Cone { r, h } => {
                // The GUI shifts the cone by h/2 along its axis: apex at local x = 0.
                let xl = x + 0.5 * h;
                let t = r / h;
                (y * y + z * z - xl * xl * t * t).max(xl - h).max(-xl)
            }
            Implicit::Quadric { a } => {
                a[0] * x * x
                    + a[1] * y * y
                    + a[2] * z * z
                    + a[3] * x * y
                    + a[4] * y * z
                    + a[5] * x * z
                    + a[6] * x
                    + a[7] * y
                    + a[8] * z
                    + a[9]
            }
            Implicit::Placed {
                centre,
                rotation,
                shape,
            } => {
                let mut q = [x - centre[0], y - centre[1], z - centre[2]];
                for (axis, deg) in rotation.iter().enumerate() {
                    q = rotate(q, axis, *deg);
                }
                shape.value(q)
            }
            Implicit::Union(c) => c.iter().map(|s| s.value(p)).fold(f64::INFINITY, f64::min),
            Implicit::Intersection(c) => c
                .iter()
                .map(|s| s.value(p))
                .fold(f64::NEG_INFINITY, f64::max),
            Implicit::Difference(c) => {
                let mut it = c.iter();
                let first = it.next().map_or(f64::INFINITY, |s| s.value(p));
                it.fold(first, |v, s| v.max(-s.value(p)))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_are_negative_inside_and_placed_as_the_gui_places_them() {
        let cyl = Implicit::Cylinder { r: 0.5, h: 1.0 };
        assert!(cyl.value([0.0, 0.0, 0.0]) < 0.0);
        assert!(cyl.value([0.0, 0.6, 0.0]) > 0.0 && cyl.value([0.6, 0.0, 0.0]) > 0.0);
        assert_eq!(cyl.value([0.5, 0.0, 0.0]), 0.0);
        // MFiX's hopper_3d cone: r = 0.5, h = 0.6, centre y = −0.8, turned −90° about z: a
        // funnel with its apex at y = −1.1 and radius 0.5 at y = −0.5.
        let cone = Implicit::Placed {
            centre: [0.0, -0.8, 0.0],
            rotation: [0.0, 0.0, -90.0],
            shape: Box::new(Implicit::Cone { r: 0.5, h: 0.6 }),
        };
        assert!(cone.value([0.0, -1.0, 0.0]) < 0.0);
        assert!(cone.value([0.0, -1.2, 0.0]) > 0.0);
        // Radius r·(y + 1.1)/0.6 at height y: 0.25 at y = −0.8.
        assert!(cone.value([0.24, -0.8, 0.0]) < 0.0 && cone.value([0.26, -0.8, 0.0]) > 0.0);
        assert!(cone.value([0.0, -0.8, 0.24]) < 0.0 && cone.value([0.0, -0.8, 0.26]) > 0.0);
        assert!(cone.value([0.45, -0.52, 0.0]) < 0.0 && cone.value([0.0, -0.48, 0.0]) > 0.0);
        let b = Implicit::Box {
            size: [2.0, 1.0, 1.0],
        };
        assert_eq!(b.value([0.0, 0.0, 0.0]), -0.5);
        assert_eq!(b.value([2.0, 0.0, 0.0]), 1.0);
        let s = Implicit::Sphere { r: 1.0 };
        let u = Implicit::Union(vec![s.clone(), b.clone()]);
        let d = Implicit::Difference(vec![b.clone(), s.clone()]);
        let i = Implicit::Intersection(vec![b, s]);
        assert!(u.value([0.9, 0.0, 0.0]) < 0.0 && u.value([0.0, 0.9, 0.0]) < 0.0);
        assert!(d.value([0.9, 0.0, 0.0]) > 0.0 && d.value([0.99, 0.4, 0.4]) < 0.0);
        assert!(i.value([0.0, 0.0, 0.0]) < 0.0 && i.value([0.0, 0.9, 0.0]) > 0.0);
    }
}
