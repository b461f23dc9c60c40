//! Poses and rigid-body velocities, SI, on nalgebra.
//!
//! Both frames are right-handed with angles counter-clockwise positive. The *field frame*
//! has its origin at the centre of the field and `x` from goal to goal; the *robot frame*
//! has `x` forward and `y` to the robot's left.

use nalgebra::{Isometry2, Point2, Vector2, Vector3};

use crate::wrap_angle;

/// A planar pose in the field frame: position (m) and heading `θ` (rad, counter-clockwise
/// from the field's `+x` axis).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    /// x position, m, field frame.
    pub x: f64,
    /// y position, m, field frame.
    pub y: f64,
    /// Heading, rad, counter-clockwise from the field's `+x` axis.
    pub theta: f64,
}

impl Pose {
    /// A pose from its coordinates (m, m, rad).
    pub const fn new(x: f64, y: f64, theta: f64) -> Self {
        Self { x, y, theta }
    }

    /// The position, m, field frame.
    pub fn position(&self) -> Point2<f64> {
        Point2::new(self.x, self.y)
    }

    /// The pose as an isometry (translation = position, rotation = heading).
    pub fn to_isometry(&self) -> Isometry2<f64> {
        Isometry2::new(Vector2::new(self.x, self.y), self.theta)
    }

    /// The pose of an isometry, its heading in `(−π, π]`.
    pub fn from_isometry(iso: &Isometry2<f64>) -> Self {
        let t = iso.translation.vector;
        Self { x: t.x, y: t.y, theta: wrap_angle(iso.rotation.angle()) }
    }

    /// The stacked vector `[x, y, θ]` (m, m, rad).
    pub fn to_array(self) -> [f64; 3] {
        [self.x, self.y, self.theta]
    }

    /// A pose from the stacked vector `[x, y, θ]` (m, m, rad).
    pub fn from_array(v: [f64; 3]) -> Self {
        Self { x: v[0], y: v[1], theta: v[2] }
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.theta.is_finite()
    }
}

/// A rigid-body velocity in the **robot** frame (`x` forward, `y` left).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyVelocity {
    /// Velocity of the robot centre `[v_x, v_y]`, m/s, robot frame.
    pub linear: Vector2<f64>,
    /// Angular velocity `ω`, rad/s, positive counter-clockwise (seen from above).
    pub angular: f64,
}

/// A rigid-body velocity in the **field** frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FieldVelocity {
    /// Velocity of the robot centre `[ẋ, ẏ]`, m/s, field frame.
    pub linear: Vector2<f64>,
    /// Angular velocity `θ̇`, rad/s, positive counter-clockwise (same in both frames).
    pub angular: f64,
}

macro_rules! velocity_helpers {
    ($t:ty) => {
        impl $t {
            /// From components: `v_x`, `v_y` in m/s and `ω` in rad/s.
            pub const fn new(vx: f64, vy: f64, omega: f64) -> Self {
                Self { linear: Vector2::new(vx, vy), angular: omega }
            }

            /// From the stacked vector `[v_x, v_y, ω]` (m/s, m/s, rad/s).
            pub fn from_vector(v: &Vector3<f64>) -> Self {
                Self::new(v.x, v.y, v.z)
            }

            /// The stacked vector `[v_x, v_y, ω]` (m/s, m/s, rad/s).
            pub fn to_vector(&self) -> Vector3<f64> {
                Vector3::new(self.linear.x, self.linear.y, self.angular)
            }

            /// Whether every component is finite.
            pub fn is_finite(&self) -> bool {
                self.linear.x.is_finite() && self.linear.y.is_finite() && self.angular.is_finite()
            }
        }
    };
}
velocity_helpers!(BodyVelocity);
velocity_helpers!(FieldVelocity);

impl FieldVelocity {
    /// Displacement `[Δx, Δy, Δθ]` (m, m, rad) over `dt` seconds at this velocity.
    pub fn displacement(&self, dt: f64) -> [f64; 3] {
        [self.linear.x * dt, self.linear.y * dt, self.angular * dt]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn pose_round_trips_through_an_isometry(
            x in -10.0..10.0f64, y in -10.0..10.0f64, t in -3.1..3.1f64
        ) {
            let p = Pose::new(x, y, t);
            let back = Pose::from_isometry(&p.to_isometry());
            prop_assert!((back.x - x).abs() < 1e-12 && (back.y - y).abs() < 1e-12);
            prop_assert!(wrap_angle(back.theta - t).abs() < 1e-12);
            prop_assert_eq!(Pose::from_array(p.to_array()), p);
        }

        #[test]
        fn velocity_round_trips_through_its_vector(
            vx in -5.0..5.0f64, vy in -5.0..5.0f64, w in -10.0..10.0f64
        ) {
            let v = FieldVelocity::new(vx, vy, w);
            prop_assert_eq!(FieldVelocity::from_vector(&v.to_vector()), v);
            let d = v.displacement(0.5);
            prop_assert_eq!(d, [vx * 0.5, vy * 0.5, w * 0.5]);
        }
    }

    #[test]
    fn finiteness() {
        assert!(Pose::new(1.0, 2.0, 3.0).is_finite());
        assert!(!Pose::new(f64::NAN, 2.0, 3.0).is_finite());
        assert!(!BodyVelocity::new(0.0, f64::INFINITY, 0.0).is_finite());
    }
}
