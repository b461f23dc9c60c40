//! Body velocity → wheel speeds (thesis (6.5)) and back (least-squares odometry with a
//! slip residual).

use nalgebra::SVector;
use smallsize_types::BodyVelocity;

use crate::RobotGeometry;

/// The speed of each wheel in three units. Index `n` is wheel `n` of the geometry; a
/// positive speed moves the wheel's contact point along its drive direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelSpeeds<const N: usize = 4> {
    /// Rim (contact point) speed, m/s.
    pub rim: SVector<f64, N>,
    /// Wheel angular speed, rad/s: `rim / wheel_radius`.
    pub wheel: SVector<f64, N>,
    /// Motor speed, rpm: `wheel · gear_ratio · 60 / 2π`.
    pub motor_rpm: SVector<f64, N>,
}

/// Body velocity estimated from measured wheel speeds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Odometry<const N: usize = 4> {
    /// Least-squares body velocity `J⁺ s`, robot frame (m/s, m/s, rad/s).
    pub velocity: BodyVelocity,
    /// The part of the measured rim speeds that no rigid motion explains,
    /// `(I − J J⁺) s`, m/s per wheel. Zero (to rounding) when the wheels roll without
    /// slipping; always zero for a 3-wheel robot, which cannot observe slip.
    pub slip_residual: SVector<f64, N>,
}

impl<const N: usize> Odometry<N> {
    /// Euclidean norm of [`Odometry::slip_residual`], m/s.
    pub fn slip_norm(&self) -> f64 {
        self.slip_residual.norm()
    }
}

impl<const N: usize> RobotGeometry<N> {
    /// Rim speeds (m/s) for a body velocity, thesis (6.5) in the rigid-body form
    /// `s_n = d_n · (v + ω ẑ × p_n)`: one `N × 3` matrix–vector product.
    #[inline]
    pub fn rim_speeds(&self, velocity: &BodyVelocity) -> SVector<f64, N> {
        self.J * velocity.to_vector()
    }

    /// Wheel speeds in all three units for a body velocity.
    #[inline]
    pub fn wheel_speeds(&self, velocity: &BodyVelocity) -> WheelSpeeds<N> {
        self.wheel_speeds_from_rim(&self.rim_speeds(velocity))
    }

    /// Wheel speeds in all three units from rim speeds (m/s).
    #[inline]
    pub fn wheel_speeds_from_rim(&self, rim: &SVector<f64, N>) -> WheelSpeeds<N> {
        WheelSpeeds {
            rim: *rim,
            wheel: rim / self.rim_per_wheel_rad,
            motor_rpm: rim * self.rpm_per_rim,
        }
    }

    /// Rim speeds (m/s) from wheel angular speeds (rad/s).
    pub fn rim_from_wheel(&self, wheel: &SVector<f64, N>) -> SVector<f64, N> {
        wheel * self.rim_per_wheel_rad
    }

    /// Rim speeds (m/s) from motor speeds (rpm), e.g. as the encoders report them.
    pub fn rim_from_motor_rpm(&self, motor_rpm: &SVector<f64, N>) -> SVector<f64, N> {
        motor_rpm / self.rpm_per_rim
    }

    /// Odometry: the least-squares body velocity for measured rim speeds (m/s) through
    /// the precomputed `J⁺`, and the slip residual. Non-finite measurements propagate
    /// into non-finite outputs.
    #[inline]
    pub fn odometry(&self, rim: &SVector<f64, N>) -> Odometry<N> {
        Odometry {
            velocity: BodyVelocity::from_vector(&(self.J_pinv * rim)),
            slip_residual: self.P * rim,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Drivetrain;
    use nalgebra::{Matrix3, Vector3, Vector4};
    use proptest::prelude::*;
    use smallsize_types::{THESIS_WHEEL_ANGLES_DEG, WHEEL_CONTACT_RADIUS_M};

    /// Thesis (6.5) exactly as printed, for wheel `n` at `(x, y)`:
    /// `−v_x cos α + v_y sin α + (x sin α − y cos α) ω`.
    fn eq_6_5_as_printed(alpha: f64, x: f64, y: f64, v: &Vector3<f64>) -> f64 {
        let (s, c) = alpha.sin_cos();
        -v.x * c + v.y * s + (x * s - y * c) * v.z
    }

    fn thesis_alpha() -> [f64; 4] {
        THESIS_WHEEL_ANGLES_DEG.map(f64::to_radians)
    }

    fn body() -> impl Strategy<Value = Vector3<f64>> {
        (-4.0..4.0f64, -4.0..4.0f64, -15.0..15.0f64).prop_map(|(a, b, c)| Vector3::new(a, b, c))
    }

    #[test]
    fn translation_matches_eq_6_5_and_rotation_is_the_rigid_body_term() {
        let g = RobotGeometry::thesis();
        for (w, alpha) in g.wheels().iter().zip(thesis_alpha()) {
            let (x, y) = (w.position.x, w.position.y);
            for v in [
                Vector3::new(1.0, 0.0, 0.0),
                Vector3::new(0.0, 1.0, 0.0),
                Vector3::new(0.7, -1.1, 0.0),
            ] {
                let ours = g.rim_speeds(&BodyVelocity::from_vector(&v));
                let n = g.wheels().iter().position(|u| u == w).unwrap();
                assert!((ours[n] - eq_6_5_as_printed(alpha, x, y, &v)).abs() < 1e-15);
            }
            // Rotation: (6.5) with the sign of the y_n term flipped, x sin α + y cos α.
            let n = g.wheels().iter().position(|u| u == w).unwrap();
            let expected = x * alpha.sin() + y * alpha.cos();
            assert!((g.mixing_matrix()[(n, 2)] - expected).abs() < 1e-15);
        }
    }

    #[test]
    fn eq_6_5_as_printed_commands_the_wrong_motion() {
        // Pins the documented correction. With the printed y-term sign, the wheel speeds
        // for a pure +1 rad/s rotation are those of a different rigid motion: the robot
        // would turn the other way at about half the rate and drift sideways.
        let g = RobotGeometry::thesis();
        let v = Vector3::new(0.0, 0.0, 1.0);
        let printed = Vector4::from_fn(|n, _| {
            let p = g.wheels()[n].position;
            eq_6_5_as_printed(thesis_alpha()[n], p.x, p.y, &v)
        });
        let odo = g.odometry(&printed);
        assert!(odo.velocity.angular < -0.4, "{:?}", odo.velocity);
        assert!(odo.velocity.linear.y.abs() > 0.01, "{:?}", odo.velocity);
        // Whereas ours realises the command: every wheel turns at R ω, no slip.
        let ours = g.rim_speeds(&BodyVelocity::from_vector(&v));
        let back = g.odometry(&ours);
        assert!((back.velocity.to_vector() - v).norm() < 1e-12 && back.slip_norm() < 1e-15);
    }

    #[test]
    fn four_wheel_patterns_for_the_doc_example_cases() {
        let g = RobotGeometry::thesis();
        let a = thesis_alpha();
        let fwd = g.rim_speeds(&BodyVelocity::new(1.0, 0.0, 0.0));
        let side = g.rim_speeds(&BodyVelocity::new(0.0, 1.0, 0.0));
        let rot = g.rim_speeds(&BodyVelocity::new(0.0, 0.0, 1.0));
        for n in 0..4 {
            assert!((fwd[n] + a[n].cos()).abs() < 1e-15);
            assert!((side[n] - a[n].sin()).abs() < 1e-15);
            assert!((rot[n] - WHEEL_CONTACT_RADIUS_M).abs() < 1e-15);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        #[test]
        fn forward_then_inverse_is_the_identity(v in body()) {
            let g = RobotGeometry::thesis();
            let odo = g.odometry(&g.rim_speeds(&BodyVelocity::from_vector(&v)));
            prop_assert!((odo.velocity.to_vector() - v).norm() < 1e-12 * (1.0 + v.norm()));
            // A rigid motion leaves no slip residual.
            prop_assert!(odo.slip_norm() < 1e-12 * (1.0 + v.norm()));
        }

        #[test]
        fn forward_then_inverse_is_the_identity_on_three_and_five_wheels(
            v in body(), r in 0.05..0.1f64,
        ) {
            let g3 = RobotGeometry::from_polar_angles([0.5, 2.6, 4.4], r, Drivetrain::thesis()).unwrap();
            let back = g3.odometry(&g3.rim_speeds(&BodyVelocity::from_vector(&v)));
            prop_assert!((back.velocity.to_vector() - v).norm() < 1e-11 * (1.0 + v.norm()));
            let g5 = RobotGeometry::from_polar_angles([0.3, 1.5, 2.5, 3.9, 5.1], r, Drivetrain::thesis()).unwrap();
            let back = g5.odometry(&g5.rim_speeds(&BodyVelocity::from_vector(&v)));
            prop_assert!((back.velocity.to_vector() - v).norm() < 1e-11 * (1.0 + v.norm()));
            prop_assert!(back.slip_norm() < 1e-11 * (1.0 + v.norm()));
        }

        #[test]
        fn mixing_is_linear(u in body(), w in body(), a in -3.0..3.0f64, b in -3.0..3.0f64) {
            let g = RobotGeometry::thesis();
            let lhs = g.rim_speeds(&BodyVelocity::from_vector(&(u * a + w * b)));
            let rhs = g.rim_speeds(&BodyVelocity::from_vector(&u)) * a
                + g.rim_speeds(&BodyVelocity::from_vector(&w)) * b;
            prop_assert!((lhs - rhs).norm() < 1e-12 * (1.0 + lhs.norm()));
        }

        #[test]
        fn pure_rotation_turns_every_wheel_alike(omega in -20.0..20.0f64) {
            let g = RobotGeometry::thesis();
            let s = g.rim_speeds(&BodyVelocity::new(0.0, 0.0, omega));
            for n in 0..4 {
                // Axles through the centre: every contact point moves at R ω.
                prop_assert!((s[n] - WHEEL_CONTACT_RADIUS_M * omega).abs() < 1e-12);
            }
        }

        #[test]
        fn pure_translation_is_mirror_symmetric(vx in -4.0..4.0f64, vy in -4.0..4.0f64) {
            // The layout is symmetric about the x axis with wheels (1,2) and (3,4) mirror
            // images: forward motion drives mirror wheels oppositely, sideways motion
            // alike. Front pair exactly; the rear pair within the thesis's 0.04° offset
            // (|Δs| ≤ |v| · 0.04° in rad, as sin and cos are 1-Lipschitz).
            let g = RobotGeometry::thesis();
            let rear_offset = (THESIS_WHEEL_ANGLES_DEG[2] + THESIS_WHEEL_ANGLES_DEG[3] - 540.0).abs();
            let f = g.rim_speeds(&BodyVelocity::new(vx, 0.0, 0.0));
            prop_assert!((f[0] + f[1]).abs() < 1e-12);
            prop_assert!((f[2] + f[3]).abs() <= vx.abs() * rear_offset.to_radians() + 1e-12);
            let s = g.rim_speeds(&BodyVelocity::new(0.0, vy, 0.0));
            prop_assert!((s[0] - s[1]).abs() < 1e-12);
            prop_assert!((s[2] - s[3]).abs() <= vy.abs() * rear_offset.to_radians() + 1e-12);
            // Front wheels have the larger forward share (21.46° < 42.48° from lateral).
            prop_assert!(f[0].abs() >= f[3].abs());
        }

        #[test]
        fn slip_residual_is_the_component_along_the_null_vector(
            s in proptest::array::uniform4(-4.0..4.0f64),
        ) {
            // Independent reference: the null vector n of Jᵀ (4 × 3) from the signed
            // 3 × 3 minors (generalised cross product); residual = (n·s) n / |n|².
            let g = RobotGeometry::thesis();
            let j = g.mixing_matrix();
            let minor = |skip: usize| {
                let rows: Vec<usize> = (0..4).filter(|&r| r != skip).collect();
                Matrix3::from_fn(|r, c| j[(rows[r], c)]).determinant()
            };
            let n = Vector4::new(minor(0), -minor(1), minor(2), -minor(3));
            prop_assert!((j.transpose() * n).norm() < 1e-14);
            let s = Vector4::from(s);
            let expected = n * (n.dot(&s) / n.norm_squared());
            let odo = g.odometry(&s);
            prop_assert!((odo.slip_residual - expected).norm() < 1e-12);
            // Non-zero exactly when s is not a rigid motion (s ∉ range J ⇔ n·s ≠ 0).
            let off_range = n.dot(&s).abs() / n.norm();
            prop_assert!((odo.slip_norm() - off_range).abs() < 1e-12);
        }

        #[test]
        fn unit_conversions_round_trip(s in proptest::array::uniform4(-4.0..4.0f64)) {
            let g = RobotGeometry::thesis();
            let s = Vector4::from(s);
            let w = g.wheel_speeds_from_rim(&s);
            prop_assert!((g.rim_from_wheel(&w.wheel) - s).norm() < 1e-12);
            prop_assert!((g.rim_from_motor_rpm(&w.motor_rpm) - s).norm() < 1e-12);
            // Independent: rpm = s / r · G · 60 / 2π.
            let dt = g.drivetrain();
            let rpm0 = s[0] / dt.wheel_radius * dt.gear_ratio * 60.0 / std::f64::consts::TAU;
            prop_assert!((w.motor_rpm[0] - rpm0).abs() < 1e-9);
        }
    }

    #[test]
    fn slip_is_detected_when_one_wheel_spins_freely() {
        let g = RobotGeometry::thesis();
        let mut s = g.rim_speeds(&BodyVelocity::new(1.5, 0.3, 2.0));
        s[2] += 0.5; // wheel 3 slips by 0.5 m/s
        assert!(g.odometry(&s).slip_norm() > 0.1);
    }
}
