//! Rigid poses and their velocity fields (twists).

use polydem_core::Vec3;
use polydem_core::nalgebra::Matrix3;

/// A rigid pose: a point X of the reference geometry is at `rotation · X + translation`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Proper rotation.
    pub rotation: Matrix3<f64>,
    /// Translation, m.
    pub translation: Vec3,
}

impl Default for Pose {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Pose {
    /// The reference geometry where it is.
    pub const IDENTITY: Pose = Pose {
        rotation: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        translation: Vec3::new(0.0, 0.0, 0.0),
    };

    /// A rotation by `angle` (rad, right-handed) about the axis `axis` (unit) through `center`.
    pub fn rotation_about(center: &Vec3, axis: &Vec3, angle: f64) -> Pose {
        let (s, c) = angle.sin_cos();
        let (x, y, z) = (axis.x, axis.y, axis.z);
        let k = 1.0 - c;
        // Rodrigues' formula, written out so every rank and restart gets the same bits.
        let r = Matrix3::new(
            c + x * x * k,
            x * y * k - z * s,
            x * z * k + y * s,
            y * x * k + z * s,
            c + y * y * k,
            y * z * k - x * s,
            z * x * k - y * s,
            z * y * k + x * s,
            c + z * z * k,
        );
        Pose {
            rotation: r,
            translation: center - r * center,
        }
    }

    /// A translation by `d`.
    pub fn translation_by(d: Vec3) -> Pose {
        Pose {
            rotation: Matrix3::identity(),
            translation: d,
        }
    }

    /// Where the reference point `x` is.
    #[inline]
    pub fn apply(&self, x: &Vec3) -> Vec3 {
        self.rotation * x + self.translation
    }

    /// A reference-frame direction in the world.
    #[inline]
    pub fn rotate(&self, v: &Vec3) -> Vec3 {
        self.rotation * v
    }

    /// The reference point now at the world point `x`.
    #[inline]
    pub fn inverse_apply(&self, x: &Vec3) -> Vec3 {
        self.rotation.tr_mul(&(x - self.translation))
    }

    /// A world direction in the reference frame.
    #[inline]
    pub fn inverse_rotate(&self, v: &Vec3) -> Vec3 {
        self.rotation.tr_mul(v)
    }

    /// `self ∘ inner`: first `inner`, then `self`.
    pub fn then_inner(&self, inner: &Pose) -> Pose {
        Pose {
            rotation: self.rotation * inner.rotation,
            translation: self.rotation * inner.translation + self.translation,
        }
    }

    /// An upper bound on how far any point of the reference geometry within `radius` of the
    /// reference point `center` has moved between the pose `earlier` and this one:
    /// |Δ(centre)| + ‖R_Δ − I‖·radius, where ‖R_Δ − I‖ = 2 sin(θ/2) = √(3 − tr R_Δ) for the
    /// relative rotation R_Δ = R·R_earlierᵀ by θ (with a relative margin for rounding).
    pub fn displacement_bound(&self, earlier: &Pose, center: &Vec3, radius: f64) -> f64 {
        let moved = (self.apply(center) - earlier.apply(center)).norm();
        let rel = self.rotation * earlier.rotation.transpose();
        let trace: f64 = rel.trace();
        let chord = (3.0 - trace).max(0.0).sqrt();
        (moved + chord * radius) * (1.0 + 1e-9) + 1e-15 * (center.norm() + radius)
    }
}

/// The velocity field of a rigid motion: the material point at `x` moves at `v0 + ω × x`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Twist {
    /// Angular velocity, rad/s.
    pub omega: Vec3,
    /// Velocity of the material point at the origin, m/s.
    pub v0: Vec3,
}

impl Twist {
    /// No motion.
    pub const ZERO: Twist = Twist {
        omega: Vec3::new(0.0, 0.0, 0.0),
        v0: Vec3::new(0.0, 0.0, 0.0),
    };

    /// A rotation at angular velocity `omega` about an axis through `center`.
    pub fn about(center: &Vec3, omega: Vec3) -> Twist {
        Twist {
            omega,
            v0: -omega.cross(center),
        }
    }

    /// Velocity of the material point at `x`, m/s.
    #[inline]
    pub fn velocity_at(&self, x: &Vec3) -> Vec3 {
        self.v0 + self.omega.cross(x)
    }

    /// The twist of `outer ∘ inner` given `outer`'s pose and twist and `inner`'s twist in
    /// `outer`'s frame: ω = ω_o + R_o ω_i, v0 = v0_o + R_o v0_i − (R_o ω_i) × t_o.
    pub fn compose(outer_pose: &Pose, outer: &Twist, inner: &Twist) -> Twist {
        let w = outer_pose.rotation * inner.omega;
        Twist {
            omega: outer.omega + w,
            v0: outer.v0 + outer_pose.rotation * inner.v0 - w.cross(&outer_pose.translation),
        }
    }
}
