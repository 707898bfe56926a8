//! Prescribed rigid motion (walls and particle groups that move as one body): the motions a
//! DEM engineer prescribes in LIGGGHTS (`fix move/mesh`: `rotate`, `linear`, `wiggle`,
//! `riggle`, their `/variable` forms) and MFiX 25 (keyframed `is_wall_vel`, `is_wall_omega`,
//! `des_rigid_motion_*`), and surface velocities of walls that do not move (`surface_vel`,
//! MFiX's `bc_wall_vel`, `bc_wall_omega`).
//!
//! A pose is a closed-form function of time: each motion's angle or displacement is the exact
//! integral of its (constant or tabulated) rate, so nothing accumulates step by step, every
//! rank computes the same bits, and a restart needs only the time.
//!
//! Several motions on one body compose in the order given: the first acts in the lab frame,
//! each later one in the frame carried by those before it (LIGGGHTS' rule for several
//! `fix move/mesh` on one mesh): pose = P₁ ∘ P₂ ∘ … ∘ Pₙ. A paddle shaft on a vibrating table is
//! `[wiggle, rotate]`; MFiX's `R_z·R_y·R_x` about a centre plus a translation is
//! `[translate, rotate z, rotate y, rotate x]`.

mod pose;
mod signal;

pub use pose::{Pose, Twist};
pub use signal::{Interp, Signal, Table, TableError};

use polydem_core::Vec3;

/// One rigid motion, relative to the frame it acts in.
#[derive(Debug, Clone, PartialEq)]
pub enum Motion {
    /// Rotation about a fixed axis through `center` at angular speed `omega` (rad/s,
    /// right-handed about `axis`); the angle is ∫₀ᵗ ω.
    Rotate {
        /// A point of the axis, m.
        center: Vec3,
        /// Unit axis.
        axis: Vec3,
        /// Angular speed, rad/s.
        omega: Signal,
    },
    /// Translation at velocity `velocity` (m/s, per component); the displacement is ∫₀ᵗ v.
    Translate {
        /// Velocity components, m/s.
        velocity: [Signal; 3],
    },
    /// Sinusoidal translation (LIGGGHTS' `wiggle`): displacement A·sin(2πt/T + φ).
    Wiggle {
        /// Amplitude vector A, m.
        amplitude: Vec3,
        /// Period T, s.
        period: f64,
        /// Phase φ, rad.
        phase: f64,
    },
    /// Sinusoidal rotation (LIGGGHTS' `riggle`): angle θ_A·sin(2πt/T + φ) about `axis`
    /// through `center`.
    Riggle {
        /// A point of the axis, m.
        center: Vec3,
        /// Unit axis.
        axis: Vec3,
        /// Amplitude θ_A, rad.
        amplitude: f64,
        /// Period T, s.
        period: f64,
        /// Phase φ, rad.
        phase: f64,
    },
}

impl Motion {
    /// The pose at time `t`.
    pub fn pose(&self, t: f64) -> Pose {
        match self {
            Motion::Rotate {
                center,
                axis,
                omega,
            } => Pose::rotation_about(center, axis, omega.integral(t)),
            Motion::Translate { velocity } => Pose::translation_by(Vec3::new(
                velocity[0].integral(t),
                velocity[1].integral(t),
                velocity[2].integral(t),
            )),
            Motion::Wiggle {
                amplitude,
                period,
                phase,
            } => {
                Pose::translation_by(amplitude * (std::f64::consts::TAU * t / period + phase).sin())
            }
            Motion::Riggle {
                center,
                axis,
                amplitude,
                period,
                phase,
            } => Pose::rotation_about(
                center,
                axis,
                amplitude * (std::f64::consts::TAU * t / period + phase).sin(),
            ),
        }
    }

    /// The velocity field at time `t` (in the frame the motion acts in).
    pub fn twist(&self, t: f64) -> Twist {
        match self {
            Motion::Rotate {
                center,
                axis,
                omega,
            } => Twist::about(center, axis * omega.value(t)),
            Motion::Translate { velocity } => Twist {
                omega: Vec3::zeros(),
                v0: Vec3::new(
                    velocity[0].value(t),
                    velocity[1].value(t),
                    velocity[2].value(t),
                ),
            },
            Motion::Wiggle {
                amplitude,
                period,
                phase,
            } => {
                let w = std::f64::consts::TAU / period;
                Twist {
                    omega: Vec3::zeros(),
                    v0: amplitude * (w * (w * t + phase).cos()),
                }
            }
            Motion::Riggle {
                center,
                axis,
                amplitude,
                period,
                phase,
            } => {
                let w = std::f64::consts::TAU / period;
                Twist::about(center, axis * (amplitude * w * (w * t + phase).cos()))
            }
        }
    }
}

/// Motions composed in order (see the module doc); empty: at rest.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MotionChain {
    /// The motions, the lab-frame one first.
    pub motions: Vec<Motion>,
}

impl MotionChain {
    /// Whether nothing moves.
    pub fn is_static(&self) -> bool {
        self.motions.is_empty()
    }

    /// The pose at `t`: P₁(t) ∘ … ∘ Pₙ(t).
    pub fn pose(&self, t: f64) -> Pose {
        self.motions
            .iter()
            .fold(Pose::IDENTITY, |acc, m| acc.then_inner(&m.pose(t)))
    }

    /// The pose and the velocity field (world frame) at `t`.
    pub fn pose_and_twist(&self, t: f64) -> (Pose, Twist) {
        let mut pose = Pose::IDENTITY;
        let mut twist = Twist::ZERO;
        for m in &self.motions {
            twist = Twist::compose(&pose, &twist, &m.twist(t));
            pose = pose.then_inner(&m.pose(t));
        }
        (pose, twist)
    }
}

/// The velocity of a wall's surface that does not move it (a conveyor belt, a drum shell
/// whose mesh stays put): v(x) = v + ω × (x − c), tangential part only at a contact (the
/// surface cannot move along its own normal without moving).
///
/// MFiX 25 differs here (`get_stl_data.f`, `CFRELVEL_WALL` in `calc_collision_wall_mod.f`): for
/// a BC wall with `bc_wall_vel`/`bc_wall_omega` it takes one velocity per facet, at its
/// centroid, v + ω × (centroid − c), splits it into the facet normal's part and the rest, and
/// subtracts both from the particle's: the normal part enters the normal relative velocity
/// (the dashpot) although the geometry stays. polydem takes the velocity at the contact point
/// and drops its normal part. The two agree wherever the field is tangent to the surface at the
/// contact — a belt moving in its plane, a cylindrical shell or an end plate turning about its
/// own axis — up to the centroid's offset, ω × (contact − centroid), at most ω times a facet's
/// size; they differ for a field with a normal part (a plane given a velocity across itself, a
/// shell turning about an axis off its own), where MFiX's dashpot sees a wall approaching that
/// never moves. A wall whose geometry moves ([`MotionChain`]) has its exact rigid velocity at
/// the contact point, normal part included, as MFiX's moving internal surfaces (theirs the
/// vertices' one-step finite difference, averaged over the facet).
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceVelocity {
    /// Translational velocity components, m/s.
    pub velocity: [Signal; 3],
    /// Angular velocity components, rad/s.
    pub omega: [Signal; 3],
    /// Centre of rotation components, m.
    pub center: [Signal; 3],
}

impl SurfaceVelocity {
    /// The surface's velocity at the point `x` at time `t` (before the tangential projection).
    pub fn velocity_at(&self, t: f64, x: &Vec3) -> Vec3 {
        let v = |s: &[Signal; 3]| Vec3::new(s[0].value(t), s[1].value(t), s[2].value(t));
        v(&self.velocity) + v(&self.omega).cross(&(x - v(&self.center)))
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;

    fn close(a: &Vec3, b: &Vec3, tol: f64) -> bool {
        (a - b).norm() <= tol
    }

    fn chain() -> MotionChain {
        let omega = Table::new(vec![0.0, 1.0, 2.0], vec![0.0, 3.0, -1.0], Interp::Linear).unwrap();
        MotionChain {
            motions: vec![
                Motion::Wiggle {
                    amplitude: Vec3::new(0.01, 0.0, 0.02),
                    period: 0.25,
                    phase: 0.3,
                },
                Motion::Rotate {
                    center: Vec3::new(0.1, -0.2, 0.05),
                    axis: Vec3::new(1.0, 2.0, 2.0) / 3.0,
                    omega: Signal::Table {
                        table: Arc::new(omega),
                        scale: 2.0,
                    },
                },
                Motion::Translate {
                    velocity: [Signal::Const(0.3), Signal::Const(0.0), Signal::Const(-0.1)],
                },
                Motion::Riggle {
                    center: Vec3::new(0.0, 0.0, 0.1),
                    axis: Vec3::new(0.0, 0.0, 1.0),
                    amplitude: 0.2,
                    period: 0.5,
                    phase: 0.0,
                },
            ],
        }
    }

    #[test]
    fn twist_is_the_time_derivative_of_the_pose() {
        // Central differences of the composed pose against the composed twist, at material
        // points of the reference geometry; error O(h²) of the second derivative ~ 1e-7.
        let c = chain();
        let h = 1e-6;
        for &t in &[0.1, 0.7, 1.3, 2.4] {
            let (p, tw) = c.pose_and_twist(t);
            for x in [
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(0.3, -0.1, 0.2),
                Vec3::new(-0.5, 0.4, 0.0),
            ] {
                let fd = (c.pose(t + h).apply(&x) - c.pose(t - h).apply(&x)) / (2.0 * h);
                let v = tw.velocity_at(&p.apply(&x));
                assert!(
                    close(&fd, &v, 1e-6 * (1.0 + v.norm())),
                    "t {t}: {fd:?} vs {v:?}"
                );
            }
        }
    }

    #[test]
    fn rotation_pose_is_rigid_and_about_its_axis() {
        let c = Vec3::new(1.0, 2.0, 3.0);
        let a = Vec3::new(0.0, 0.6, 0.8);
        let p = Pose::rotation_about(&c, &a, 0.7);
        // Points on the axis stay; distances are kept; the inverse undoes it.
        assert!(close(&p.apply(&(c + a * 5.0)), &(c + a * 5.0), 1e-14));
        let x = Vec3::new(-0.3, 0.2, 0.9);
        let y = Vec3::new(0.4, 0.1, -0.2);
        assert!(((p.apply(&x) - p.apply(&y)).norm() - (x - y).norm()).abs() < 1e-14);
        assert!(close(&p.inverse_apply(&p.apply(&x)), &x, 1e-14));
        assert!((p.rotation.determinant() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn wiggle_and_riggle_return_each_period() {
        let w = Motion::Wiggle {
            amplitude: Vec3::new(0.0, 0.003, 0.0),
            period: 0.02,
            phase: 0.0,
        };
        let r = Motion::Riggle {
            center: Vec3::zeros(),
            axis: Vec3::z(),
            amplitude: 15f64.to_radians(),
            period: 0.5,
            phase: 0.4,
        };
        let x = Vec3::new(0.2, 0.1, 0.0);
        for k in 0..5 {
            let t = 0.013 + k as f64 * 0.02;
            assert!(close(&w.pose(t).apply(&x), &w.pose(0.013).apply(&x), 1e-15));
            let t = 0.1 + k as f64 * 0.5;
            assert!(close(&r.pose(t).apply(&x), &r.pose(0.1).apply(&x), 1e-14));
        }
        // The wiggle's largest excursion is its amplitude.
        let top = w.pose(0.005).apply(&x) - x;
        assert!((top.y - 0.003).abs() < 1e-15);
    }

    #[test]
    fn displacement_bound_holds() {
        let c = chain();
        let (center, radius) = (Vec3::new(0.05, 0.0, 0.1), 0.2);
        let a = c.pose(0.8);
        let b = c.pose(0.83);
        let bound = b.displacement_bound(&a, &center, radius);
        for k in 0..200 {
            let s = k as f64 * 0.1;
            let x = center
                + Vec3::new(s.sin(), (1.3 * s).cos(), (0.7 * s).sin()).normalize()
                    * radius
                    * (k % 7) as f64
                    / 6.0;
            let d = (b.apply(&x) - a.apply(&x)).norm();
            assert!(d <= bound, "{d} > {bound}");
        }
        // Tight for a pure rotation's farthest point.
        let p0 = Pose::rotation_about(&Vec3::zeros(), &Vec3::z(), 0.0);
        let p1 = Pose::rotation_about(&Vec3::zeros(), &Vec3::z(), 0.1);
        let x = Vec3::new(radius, 0.0, 0.0);
        let d = (p1.apply(&x) - p0.apply(&x)).norm();
        let bd = p1.displacement_bound(&p0, &Vec3::zeros(), radius);
        assert!(bd >= d && bd < d * (1.0 + 1e-7));
    }

    #[test]
    fn surface_velocity() {
        let s = SurfaceVelocity {
            velocity: [0.5.into(), 0.0.into(), 0.0.into()],
            omega: [0.0.into(), 0.0.into(), 2.0.into()],
            center: [0.0.into(), 1.0.into(), 0.0.into()],
        };
        let v = s.velocity_at(0.0, &Vec3::new(1.0, 1.0, 0.0));
        assert!(close(&v, &Vec3::new(0.5, 2.0, 0.0), 1e-15));
    }
}
