//! The rotations of a velocity between the robot and field frames. The velocities,
//! [`BodyVelocity`] and [`FieldVelocity`], are `smallsize_types`'.
//!
//! Both frames are right-handed with angles counter-clockwise positive. The robot pose in
//! the field is an [`Isometry2`]: translation = robot centre (m, field frame), rotation =
//! heading `θ` (rad, from field `+x` to robot `+x`).

use nalgebra::Isometry2;
use smallsize_types::{BodyVelocity, FieldVelocity};

/// Expresses a field-frame velocity in the robot frame of a robot at `pose`:
/// `v_robot = R(θ)ᵀ v`, `ω` unchanged. `R(θ)ᵀ` is the matrix `r(θ)` of thesis (6.6).
pub fn field_to_robot(velocity: &FieldVelocity, pose: &Isometry2<f64>) -> BodyVelocity {
    BodyVelocity {
        linear: pose.rotation.inverse_transform_vector(&velocity.linear),
        angular: velocity.angular,
    }
}

/// Expresses a robot-frame velocity of a robot at `pose` in the field frame:
/// `v = R(θ) v_robot`, `ω` unchanged.
pub fn robot_to_field(velocity: &BodyVelocity, pose: &Isometry2<f64>) -> FieldVelocity {
    FieldVelocity {
        linear: pose.rotation.transform_vector(&velocity.linear),
        angular: velocity.angular,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;
    use proptest::prelude::*;
    use smallsize_types::wrap_angle;
    use std::f64::consts::PI;

    fn pose(x: f64, y: f64, theta: f64) -> Isometry2<f64> {
        Isometry2::new(Vector2::new(x, y), theta)
    }

    #[test]
    fn quarter_turn_maps_field_x_to_robot_minus_y() {
        // A robot facing field +y has field +x on its right, i.e. robot −y.
        let v = field_to_robot(&FieldVelocity::new(1.0, 0.0, 0.3), &pose(2.0, -1.0, PI / 2.0));
        assert!((v.linear - Vector2::new(0.0, -1.0)).norm() < 1e-15);
        assert_eq!(v.angular, 0.3);
    }

    #[test]
    fn thesis_matrix_r_theta_is_field_to_robot() {
        // r(θ) of (6.6), written out from the thesis.
        let theta = 0.7_f64;
        let (s, c) = theta.sin_cos();
        let e = Vector2::new(0.4, -1.3);
        let by_thesis = Vector2::new(c * e.x + s * e.y, -s * e.x + c * e.y);
        let v = field_to_robot(&FieldVelocity::new(e.x, e.y, 0.0), &pose(0.0, 0.0, theta));
        assert!((v.linear - by_thesis).norm() < 1e-15);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        #[test]
        fn frame_transforms_round_trip(
            vx in -5.0..5.0f64, vy in -5.0..5.0f64, w in -20.0..20.0f64,
            x in -6.0..6.0f64, y in -4.5..4.5f64, theta in -10.0..10.0f64,
        ) {
            let p = pose(x, y, theta);
            let v = FieldVelocity::new(vx, vy, w);
            let back = robot_to_field(&field_to_robot(&v, &p), &p);
            prop_assert!((back.linear - v.linear).norm() < 1e-12);
            prop_assert_eq!(back.angular, w);
            let b = BodyVelocity::new(vx, vy, w);
            let back = field_to_robot(&robot_to_field(&b, &p), &p);
            prop_assert!((back.linear - b.linear).norm() < 1e-12);
            // A rotation keeps the speed.
            let r = field_to_robot(&v, &p);
            prop_assert!((r.linear.norm() - v.linear.norm()).abs() < 1e-12);
        }

        #[test]
        fn wrap_angle_lands_in_half_open_interval_and_keeps_the_direction(a in -100.0..100.0f64) {
            let w = wrap_angle(a);
            prop_assert!(w > -PI && w <= PI);
            prop_assert!((w.sin() - a.sin()).abs() < 1e-9 && (w.cos() - a.cos()).abs() < 1e-9);
        }
    }

    // This test and `wrap_angle_lands_in_half_open_interval_…` above pin the shared
    // `smallsize_types::wrap_angle` (this crate's own before the vocabulary crate), which
    // this crate's tests and its users compare headings with.
    #[test]
    fn wrap_angle_edges() {
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert_eq!(wrap_angle(0.0), 0.0);
        assert!(wrap_angle(f64::NAN).is_nan());
    }
}
