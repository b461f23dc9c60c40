//! The robot's and the ball's physical parameters, and the rule limits every crate keeps.
//!
//! Values marked **assumed** are not given by the thesis or the rules; they are the
//! family's defaults for a typical robot, and every crate that models a robot takes them
//! from here, so the simulator's robot and the AI's model of it agree unless a caller
//! changes one of them on purpose.

use nalgebra::{Point2, Vector2};

use crate::TypesError;

/// Largest robot radius the rules allow (0.18 m diameter), m.
pub const ROBOT_RADIUS_M: f64 = 0.09;
/// Largest robot height the rules allow, m.
pub const ROBOT_MAX_HEIGHT_M: f64 = 0.15;
/// Ball radius (43 mm golf ball), m.
pub const BALL_RADIUS_M: f64 = 0.0215;
/// Ball mass (golf ball), kg.
pub const BALL_MASS_KG: f64 = 0.046;
/// Fastest a kicked ball may leave a robot (current rules), m/s.
pub const MAX_BALL_SPEED_MPS: f64 = 6.5;
/// During STOP robots keep at least this distance to the ball, m.
pub const STOP_BALL_DISTANCE_M: f64 = 0.5;
/// During STOP robots move at most this fast, m/s.
pub const STOP_SPEED_LIMIT_MPS: f64 = 1.5;
/// A placed ball is accepted within this distance of the designated position, m.
pub const PLACEMENT_TOLERANCE_M: f64 = 0.15;
/// Standard gravity, m/s².
pub const GRAVITY_M_S2: f64 = 9.81;

/// Wheel drive angles `α_n` of the thesis robot, degrees (thesis §6.2).
pub const THESIS_WHEEL_ANGLES_DEG: [f64; 4] = [21.46, 158.54, 222.48, 317.56];
/// Rated speed of the thesis's 30 W brushless motors, rpm (thesis §6.2).
pub const THESIS_MOTOR_SPEED_LIMIT_RPM: f64 = 4370.0;
/// Distance from the robot centre to each wheel's contact point, m. **Assumed**: the
/// thesis gives no value; 0.080 m fits the 0.18 m robot diameter.
pub const WHEEL_CONTACT_RADIUS_M: f64 = 0.080;
/// Wheel radius, m. **Assumed** (the thesis gives none): a common 54 mm SSL omni wheel.
pub const WHEEL_RADIUS_M: f64 = 0.027;
/// Motor revolutions per wheel revolution. **Assumed** (the thesis gives none): with
/// [`WHEEL_RADIUS_M`] and the 4370 rpm motors the thesis layout's top forward speed is
/// 3.02 m/s, the thesis's "about 3 m/s".
pub const GEAR_RATIO: f64 = 4.4;

/// One omni wheel: where it touches the floor and which way it pushes (robot frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wheel {
    /// Contact point, m, robot frame.
    pub position: Point2<f64>,
    /// Drive angle `β`: direction of positive rim motion, rad, from robot `+x`, CCW.
    pub drive_angle: f64,
}

impl Wheel {
    /// A wheel from the thesis's drive angle `α` (rad) at `contact_radius` (m) from the
    /// centre, axle pointing at the centre.
    ///
    /// Thesis (6.5) multiplies `v_x` by `−cos α` and `v_y` by `sin α`, so the drive
    /// direction is `d = (−cos α, sin α)`, i.e. `β = π − α`. The contact point is the one
    /// for which `d` is the counter-clockwise tangent, `p = R (sin α, cos α)`: `α` is the
    /// angle between the wheel's radial line and the robot's lateral (`y`) axis.
    pub fn from_thesis_angle(alpha: f64, contact_radius: f64) -> Self {
        let (s, c) = alpha.sin_cos();
        Self {
            position: Point2::new(contact_radius * s, contact_radius * c),
            drive_angle: std::f64::consts::PI - alpha,
        }
    }

    /// A wheel at polar angle `phi` (rad, CCW from robot `+x`) and `contact_radius` (m),
    /// axle pointing at the centre, driving counter-clockwise (`β = φ + π/2`).
    pub fn tangential(phi: f64, contact_radius: f64) -> Self {
        let (s, c) = phi.sin_cos();
        Self {
            position: Point2::new(contact_radius * c, contact_radius * s),
            drive_angle: phi + std::f64::consts::FRAC_PI_2,
        }
    }

    /// Unit drive direction `d = (cos β, sin β)`, robot frame.
    pub fn drive_direction(&self) -> Vector2<f64> {
        let (s, c) = self.drive_angle.sin_cos();
        Vector2::new(c, s)
    }

    /// The four wheels of the thesis robot ([`THESIS_WHEEL_ANGLES_DEG`] at
    /// [`WHEEL_CONTACT_RADIUS_M`]).
    pub fn thesis() -> [Wheel; 4] {
        THESIS_WHEEL_ANGLES_DEG
            .map(|a| Wheel::from_thesis_angle(a.to_radians(), WHEEL_CONTACT_RADIUS_M))
    }
}

/// The two-phase ball model: a kicked ball slides at `sliding_deceleration` until its speed
/// has fallen to `switch_ratio` of the kick speed, then rolls at `rolling_deceleration`
/// until it stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallModel {
    /// Deceleration while sliding, m/s² (> 0).
    pub sliding_deceleration: f64,
    /// Deceleration while rolling, m/s² (> 0).
    pub rolling_deceleration: f64,
    /// Speed at the slide → roll switch as a fraction of the kick speed, in `(0, 1]`.
    pub switch_ratio: f64,
}

impl BallModel {
    /// A solid sphere kicked without spin on carpet: slides at 3 m/s², rolls at
    /// 0.3 m/s², starts to roll at 5/7 of the kick speed (where its spin matches its speed).
    /// The built-in simulator's ball.
    pub const SOLID_SPHERE: Self =
        Self { sliding_deceleration: 3.0, rolling_deceleration: 0.3, switch_ratio: 5.0 / 7.0 };

    /// **Assumed** by the AI's ball predictor before it has seen a ball: slide 3 m/s²,
    /// roll 0.3 m/s², switch at 0.6 of the kick speed (a hollow golf ball with a dimpled
    /// surface switches earlier than a solid sphere; fields differ). It differs from
    /// [`BallModel::SOLID_SPHERE`] on purpose: the AI cannot know a field's ball exactly.
    pub const SSL: Self =
        Self { sliding_deceleration: 3.0, rolling_deceleration: 0.3, switch_ratio: 0.6 };

    /// A validated model.
    ///
    /// # Errors
    /// [`TypesError::OutOfRange`] for a deceleration that is not finite and > 0, or a
    /// switch ratio outside `(0, 1]`.
    pub fn new(
        sliding_deceleration: f64,
        rolling_deceleration: f64,
        switch_ratio: f64,
    ) -> Result<Self, TypesError> {
        let model = Self { sliding_deceleration, rolling_deceleration, switch_ratio };
        model.validate()?;
        Ok(model)
    }

    /// Checks the ranges [`BallModel::new`] checks.
    ///
    /// # Errors
    /// As [`BallModel::new`].
    pub fn validate(&self) -> Result<(), TypesError> {
        for (field, value) in [
            ("sliding_deceleration", self.sliding_deceleration),
            ("rolling_deceleration", self.rolling_deceleration),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(TypesError::OutOfRange { field, value, min: 0.0, max: f64::INFINITY });
            }
        }
        if !(self.switch_ratio > 0.0 && self.switch_ratio <= 1.0) {
            return Err(TypesError::OutOfRange {
                field: "switch_ratio",
                value: self.switch_ratio,
                min: 0.0,
                max: 1.0,
            });
        }
        Ok(())
    }

    /// Distance, m, a ball kicked at `v0` m/s travels on an open floor:
    /// `v0²(1 − f²)/(2 a_slide) + f² v0²/(2 a_roll)`.
    pub fn travel_distance(&self, v0: f64) -> f64 {
        let f = self.switch_ratio;
        v0 * v0 * (1.0 - f * f) / (2.0 * self.sliding_deceleration)
            + f * f * v0 * v0 / (2.0 * self.rolling_deceleration)
    }

    /// Time, s, until a ball kicked at `v0` m/s stops: `v0(1 − f)/a_slide + f v0/a_roll`.
    pub fn stop_time(&self, v0: f64) -> f64 {
        let f = self.switch_ratio;
        v0 * (1.0 - f) / self.sliding_deceleration + f * v0 / self.rolling_deceleration
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn presets_validate_and_bad_models_are_refused() {
        assert!(BallModel::SOLID_SPHERE.validate().is_ok());
        assert!(BallModel::SSL.validate().is_ok());
        assert!(BallModel::new(f64::NAN, 0.3, 0.6).is_err());
        assert!(BallModel::new(3.0, 0.0, 0.6).is_err());
        assert!(BallModel::new(3.0, 0.3, 1.2).is_err());
        assert!(BallModel::new(3.0, 0.3, 0.0).is_err());
    }

    #[test]
    fn thesis_wheels_drive_along_the_tangent() {
        for w in Wheel::thesis() {
            assert!((w.position.coords.norm() - WHEEL_CONTACT_RADIUS_M).abs() < 1e-12);
            // The drive direction is perpendicular to the radial line (counter-clockwise).
            let radial = w.position.coords.normalize();
            assert!(radial.dot(&w.drive_direction()).abs() < 1e-12);
            assert!(radial.perp(&w.drive_direction()) > 0.0);
        }
    }

    proptest! {
        /// Travel distance and stop time against a direct integration of the two phases.
        #[test]
        fn travel_matches_an_integration(v0 in 0.1f64..6.5, f in 0.3f64..1.0) {
            let m = BallModel::new(3.0, 0.3, f).unwrap();
            let (mut v, mut x, mut t, h) = (v0, 0.0, 0.0, 1e-5);
            while v > 0.0 {
                let a = if v > f * v0 { m.sliding_deceleration } else { m.rolling_deceleration };
                let nv = (v - a * h).max(0.0);
                x += 0.5 * (v + nv) * h;
                t += h;
                v = nv;
            }
            prop_assert!((x - m.travel_distance(v0)).abs() < 1e-3 * x.max(1.0));
            prop_assert!((t - m.stop_time(v0)).abs() < 1e-3);
        }
    }
}
