//! The thesis's pose controller (6.6): pose error → field velocity → robot velocity.

use nalgebra::Isometry2;
use smallsize_types::{BodyVelocity, FieldVelocity};

use crate::{KinematicsError, field_to_robot};

/// Proportional pose controller of thesis (6.6),
///
/// ```text
/// v = r(θ) · diag(K_p, K_p, K_pθ) · (s_r − s) / T,   r(θ) = [ cos θ  sin θ  0 ]
///                                                           [ −sin θ cos θ  0 ]
///                                                           [ 0      0      1 ]
/// ```
///
/// with `s = [x, y, θ]` the current pose, `s_r` the target pose (both field frame) and
/// `T` the control period. `r(θ) = R(θ)ᵀ` rotates a field vector into the robot frame,
/// so the result is the robot-frame command that [`RobotGeometry::rim_speeds`] takes.
/// The thesis has `K_p = 1` (reach the target in one period, before saturation); the
/// heading error `θ_r − θ` is wrapped to `(−π, π]` so the robot turns the short way (the
/// thesis leaves this implicit).
///
/// [`RobotGeometry::rim_speeds`]: crate::RobotGeometry::rim_speeds
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseController {
    period: f64,
    position_gain: f64,
    heading_gain: f64,
}

impl PoseController {
    /// A controller with period `T` (s, > 0), position gain `K_p` (dimensionless, ≥ 0;
    /// the thesis uses 1) and heading gain `K_pθ` (dimensionless, ≥ 0).
    ///
    /// # Errors
    /// [`KinematicsError::NonFinite`], [`KinematicsError::NonPositive`] for the period,
    /// [`KinematicsError::Negative`] for a gain.
    pub fn new(
        period: f64,
        position_gain: f64,
        heading_gain: f64,
    ) -> Result<Self, KinematicsError> {
        for (field, value) in
            [("period", period), ("position_gain", position_gain), ("heading_gain", heading_gain)]
        {
            if !value.is_finite() {
                return Err(KinematicsError::NonFinite { field, wheel: None });
            }
        }
        if period <= 0.0 {
            return Err(KinematicsError::NonPositive { field: "period", value: period });
        }
        for (field, value) in [("position_gain", position_gain), ("heading_gain", heading_gain)] {
            if value < 0.0 {
                return Err(KinematicsError::Negative { field, value });
            }
        }
        Ok(Self { period, position_gain, heading_gain })
    }

    /// The thesis form: `K_p = 1`, period `T` (s) and heading gain `K_pθ`.
    ///
    /// # Errors
    /// As [`PoseController::new`].
    pub fn thesis(period: f64, heading_gain: f64) -> Result<Self, KinematicsError> {
        Self::new(period, 1.0, heading_gain)
    }

    /// Control period `T`, s.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// Position gain `K_p`, dimensionless.
    pub fn position_gain(&self) -> f64 {
        self.position_gain
    }

    /// Heading gain `K_pθ`, dimensionless.
    pub fn heading_gain(&self) -> f64 {
        self.heading_gain
    }

    /// The field-frame velocity `diag(K_p, K_p, K_pθ)(s_r − s)/T` (m/s, m/s, rad/s).
    pub fn field_velocity(
        &self,
        current: &Isometry2<f64>,
        target: &Isometry2<f64>,
    ) -> FieldVelocity {
        let error = target.translation.vector - current.translation.vector;
        // θ_r − θ wrapped to (−π, π]: the angle of the relative rotation, one atan2.
        let heading_error = current.rotation.angle_to(&target.rotation);
        FieldVelocity {
            linear: error * (self.position_gain / self.period),
            angular: heading_error * (self.heading_gain / self.period),
        }
    }

    /// The robot-frame command of (6.6) for a robot at `current` heading for `target`.
    ///
    /// # Errors
    /// [`KinematicsError::NonFiniteInput`] if either pose is not finite.
    pub fn command(
        &self,
        current: &Isometry2<f64>,
        target: &Isometry2<f64>,
    ) -> Result<BodyVelocity, KinematicsError> {
        for (input, pose) in [("current pose", current), ("target pose", target)] {
            let t = pose.translation.vector;
            let c = pose.rotation.complex();
            if !(t.x.is_finite() && t.y.is_finite() && c.re.is_finite() && c.im.is_finite()) {
                return Err(KinematicsError::NonFiniteInput { input });
            }
        }
        Ok(field_to_robot(&self.field_velocity(current, target), current))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot_to_field;
    use nalgebra::Vector2;
    use proptest::prelude::*;
    use smallsize_types::wrap_angle;
    use std::f64::consts::PI;

    const T: f64 = 1.0 / 60.0;

    fn pose(x: f64, y: f64, theta: f64) -> Isometry2<f64> {
        Isometry2::new(Vector2::new(x, y), theta)
    }

    #[test]
    fn hand_computed_quarter_turn_case() {
        // Robot at the origin facing field +y, target 0.3 m along field +x and 0.1 rad
        // further left: the target is on the robot's right (robot −y).
        let c = PoseController::thesis(T, 0.5).unwrap();
        let v = c.command(&pose(0.0, 0.0, PI / 2.0), &pose(0.3, 0.0, PI / 2.0 + 0.1)).unwrap();
        assert!((v.linear - Vector2::new(0.0, -0.3 / T)).norm() < 1e-9);
        assert!((v.angular - 0.5 * 0.1 / T).abs() < 1e-9);
    }

    #[test]
    fn heading_error_takes_the_short_way_round() {
        let c = PoseController::thesis(T, 1.0).unwrap();
        let v = c.command(&pose(0.0, 0.0, 3.0), &pose(0.0, 0.0, -3.0)).unwrap();
        // −3 − 3 = −6 rad ≡ +0.283 rad: turn left a little, not right by 6 rad.
        assert!((v.angular - (2.0 * PI - 6.0) / T).abs() < 1e-9);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        #[test]
        fn thesis_gains_reach_the_target_in_one_period_through_plant_6_2(
            x in -6.0..6.0f64, y in -4.5..4.5f64, th in -PI..PI,
            xr in -6.0..6.0f64, yr in -4.5..4.5f64, thr in -PI..PI,
        ) {
            // With K_p = K_pθ = 1, one step of s(t+1) = s(t) + T u(t) (6.2), u in the
            // field frame, lands on the target pose.
            let c = PoseController::thesis(T, 1.0).unwrap();
            let (s, sr) = (pose(x, y, th), pose(xr, yr, thr));
            let u = robot_to_field(&c.command(&s, &sr).unwrap(), &s);
            let next = s.translation.vector + u.linear * T;
            prop_assert!((next - sr.translation.vector).norm() < 1e-9);
            let heading = wrap_angle(th + u.angular * T - thr);
            prop_assert!(heading.abs() < 1e-9);
        }

        #[test]
        fn command_scales_with_the_gains(
            ex in -1.0..1.0f64, ey in -1.0..1.0f64, eth in -1.0..1.0f64,
            kp in 0.0..3.0f64, kth in 0.0..3.0f64,
        ) {
            let unit = PoseController::new(T, 1.0, 1.0).unwrap();
            let scaled = PoseController::new(T, kp, kth).unwrap();
            let (s, sr) = (pose(0.2, 0.4, 0.3), pose(0.2 + ex, 0.4 + ey, 0.3 + eth));
            let a = unit.command(&s, &sr).unwrap();
            let b = scaled.command(&s, &sr).unwrap();
            prop_assert!((b.linear - a.linear * kp).norm() < 1e-9);
            prop_assert!((b.angular - a.angular * kth).abs() < 1e-9);
        }
    }

    #[test]
    fn bad_parameters_and_poses_are_typed_errors() {
        assert_eq!(
            PoseController::thesis(0.0, 1.0).unwrap_err(),
            KinematicsError::NonPositive { field: "period", value: 0.0 }
        );
        assert_eq!(
            PoseController::thesis(T, f64::NAN).unwrap_err(),
            KinematicsError::NonFinite { field: "heading_gain", wheel: None }
        );
        assert_eq!(
            PoseController::new(T, -1.0, 1.0).unwrap_err(),
            KinematicsError::Negative { field: "position_gain", value: -1.0 }
        );
        let c = PoseController::thesis(T, 1.0).unwrap();
        assert_eq!(
            c.command(&pose(f64::NAN, 0.0, 0.0), &pose(0.0, 0.0, 0.0)).unwrap_err(),
            KinematicsError::NonFiniteInput { input: "current pose" }
        );
    }
}
