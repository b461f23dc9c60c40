//! The wheel layout: where each wheel touches the floor, which way it drives, and the
//! drivetrain that turns motor speed into rim speed. The [`Wheel`] type and the thesis
//! robot's parameters (drive angles, contact radius, wheel radius, gear ratio, motor speed)
//! are `smallsize_types`'; this module builds the validated layout from them.
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | `α_n` | thesis drive angle of wheel `n` (§6.2) | rad |
//! | `β_n` | drive angle: direction of positive rim motion, from robot `+x`, CCW | rad |
//! | `d_n = (cos β_n, sin β_n)` | drive direction | – |
//! | `p_n = (x_n, y_n)` | contact point, robot frame | m |
//! | `J` | `N × 3` mixing matrix, row `n` = `[d_nx, d_ny, x_n d_ny − y_n d_nx]` | –, –, m |
//! | `J⁺ = (JᵀJ)⁻¹Jᵀ` | least-squares inverse, precomputed once | |
//! | `P = I − J J⁺` | projector onto wheel speeds no rigid motion explains | |

use nalgebra::{Cholesky, Matrix3, SMatrix};
use smallsize_types::{GEAR_RATIO, THESIS_MOTOR_SPEED_LIMIT_RPM, WHEEL_RADIUS_M, Wheel};

use crate::KinematicsError;

/// Least reciprocal condition number (smallest over largest singular value) of the mixing
/// matrix with its ω column divided by the layout size `max |p_n|`, accepted by
/// [`RobotGeometry::new`].
pub const RANK_TOLERANCE: f64 = 1e-6;

/// Two contact points closer than this (m) are the same wheel.
pub const DUPLICATE_WHEEL_DISTANCE_M: f64 = 1e-6;

/// Revolutions per minute in one rad/s: `60 / 2π`.
pub const RPM_PER_RAD_PER_S: f64 = 60.0 / std::f64::consts::TAU;

/// Converts rpm to rad/s.
pub fn rpm_to_rad_per_s(rpm: f64) -> f64 {
    rpm / RPM_PER_RAD_PER_S
}

/// Converts rad/s to rpm.
pub fn rad_per_s_to_rpm(rad_per_s: f64) -> f64 {
    rad_per_s * RPM_PER_RAD_PER_S
}

/// The drivetrain shared by all wheels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drivetrain {
    /// Wheel radius, m, > 0.
    pub wheel_radius: f64,
    /// Motor revolutions per wheel revolution, > 0 (a reversing gearbox is modelled by
    /// flipping the wheel's drive angle by π).
    pub gear_ratio: f64,
    /// Largest motor speed magnitude, rad/s, > 0.
    pub motor_speed_limit: f64,
}

impl Drivetrain {
    /// The thesis robot: [`THESIS_MOTOR_SPEED_LIMIT_RPM`] motors with the assumed
    /// [`WHEEL_RADIUS_M`] and [`GEAR_RATIO`].
    pub fn thesis() -> Self {
        Self {
            wheel_radius: WHEEL_RADIUS_M,
            gear_ratio: GEAR_RATIO,
            motor_speed_limit: rpm_to_rad_per_s(THESIS_MOTOR_SPEED_LIMIT_RPM),
        }
    }

    /// Largest rim speed magnitude, m/s: `motor_speed_limit / gear_ratio · wheel_radius`.
    pub fn rim_speed_limit(&self) -> f64 {
        self.motor_speed_limit / self.gear_ratio * self.wheel_radius
    }

    fn validate(&self) -> Result<(), KinematicsError> {
        for (field, value) in [
            ("wheel_radius", self.wheel_radius),
            ("gear_ratio", self.gear_ratio),
            ("motor_speed_limit", self.motor_speed_limit),
        ] {
            if !value.is_finite() {
                return Err(KinematicsError::NonFinite { field, wheel: None });
            }
            if value <= 0.0 {
                return Err(KinematicsError::NonPositive { field, value });
            }
        }
        Ok(())
    }
}

impl Default for Drivetrain {
    fn default() -> Self {
        Self::thesis()
    }
}

/// A validated layout of `N` omni wheels with its precomputed mixing matrix `J` and
/// least-squares inverse `J⁺`. `N = 4` (the thesis robot) is the default; 3- and
/// 5-wheel robots use the same API.
///
/// Everything is stored in fixed-size arrays: no method allocates.
#[derive(Debug, Clone, PartialEq)]
#[allow(non_snake_case)]
pub struct RobotGeometry<const N: usize = 4> {
    wheels: [Wheel; N],
    drivetrain: Drivetrain,
    /// `J`, `N × 3`: rim speeds (m/s) from `[v_x, v_y, ω]`.
    pub(crate) J: SMatrix<f64, N, 3>,
    /// `J⁺ = (JᵀJ)⁻¹Jᵀ`, `3 × N`.
    pub(crate) J_pinv: SMatrix<f64, 3, N>,
    /// `P = I − J J⁺`, `N × N`.
    pub(crate) P: SMatrix<f64, N, N>,
    pub(crate) rim_limit: f64,
    pub(crate) rim_per_wheel_rad: f64,
    pub(crate) rpm_per_rim: f64,
}

impl RobotGeometry<4> {
    /// The thesis robot: [`Wheel::thesis`] (drive angles
    /// [`THESIS_WHEEL_ANGLES_DEG`](smallsize_types::THESIS_WHEEL_ANGLES_DEG) at
    /// [`WHEEL_CONTACT_RADIUS_M`](smallsize_types::WHEEL_CONTACT_RADIUS_M)),
    /// [`Drivetrain::thesis`].
    pub fn thesis() -> Self {
        Self::new(Wheel::thesis(), Drivetrain::thesis())
            .expect("the thesis layout is a valid geometry (pinned by a unit test)")
    }
}

impl Default for RobotGeometry<4> {
    fn default() -> Self {
        Self::thesis()
    }
}

impl<const N: usize> RobotGeometry<N> {
    /// A layout from the thesis's drive angles `α_n` (rad) with all contact points at
    /// `contact_radius` (m); see [`Wheel::from_thesis_angle`].
    pub fn from_thesis_angles(
        alpha: [f64; N],
        contact_radius: f64,
        drivetrain: Drivetrain,
    ) -> Result<Self, KinematicsError> {
        check_radius(contact_radius)?;
        check_angles(&alpha)?;
        Self::new(alpha.map(|a| Wheel::from_thesis_angle(a, contact_radius)), drivetrain)
    }

    /// A layout of wheels at polar angles `phi_n` (rad) and `contact_radius` (m), driving
    /// counter-clockwise; see [`Wheel::tangential`].
    pub fn from_polar_angles(
        phi: [f64; N],
        contact_radius: f64,
        drivetrain: Drivetrain,
    ) -> Result<Self, KinematicsError> {
        check_radius(contact_radius)?;
        check_angles(&phi)?;
        Self::new(phi.map(|a| Wheel::tangential(a, contact_radius)), drivetrain)
    }

    /// A layout from explicit wheels.
    ///
    /// # Errors
    /// [`KinematicsError::NonFinite`] / [`KinematicsError::NonPositive`] for a bad value,
    /// [`KinematicsError::DuplicateWheel`] when two contact points coincide, and
    /// [`KinematicsError::RankDeficient`] when the wheels do not span all three body
    /// velocities (always the case for `N < 3`).
    #[allow(non_snake_case)]
    pub fn new(wheels: [Wheel; N], drivetrain: Drivetrain) -> Result<Self, KinematicsError> {
        drivetrain.validate()?;
        for (i, w) in wheels.iter().enumerate() {
            if !(w.position.x.is_finite() && w.position.y.is_finite()) {
                return Err(KinematicsError::NonFinite { field: "position", wheel: Some(i) });
            }
            if !w.drive_angle.is_finite() {
                return Err(KinematicsError::NonFinite { field: "drive_angle", wheel: Some(i) });
            }
        }
        for i in 0..N {
            for j in i + 1..N {
                let distance = (wheels[i].position - wheels[j].position).norm();
                if distance < DUPLICATE_WHEEL_DISTANCE_M {
                    return Err(KinematicsError::DuplicateWheel { first: i, second: j, distance });
                }
            }
        }

        // Row n of J: rim speed = d·(v + ω ẑ×p) = d_x v_x + d_y v_y + (x d_y − y d_x) ω.
        let mut J = SMatrix::<f64, N, 3>::zeros();
        for (n, w) in wheels.iter().enumerate() {
            let d = w.drive_direction();
            let p = w.position;
            J[(n, 0)] = d.x;
            J[(n, 1)] = d.y;
            J[(n, 2)] = p.x * d.y - p.y * d.x;
        }

        // Rank test, scale-free: the ω column is in metres, so divide it by the layout's
        // size L = max |p_n| (all its entries are ≤ L), then compare the singular values
        // of J·diag(1, 1, 1/L), i.e. the square roots of the eigenvalues of D JᵀJ D.
        let G: Matrix3<f64> = J.transpose() * J;
        let size = wheels.iter().map(|w| w.position.coords.norm()).fold(0.0, f64::max);
        let reciprocal_condition = if size > 0.0 {
            let D = Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, 1.0, 1.0 / size));
            let eig = (D * G * D).symmetric_eigenvalues();
            let (lo, hi) = (eig.min().max(0.0), eig.max());
            if hi > 0.0 { (lo / hi).sqrt() } else { 0.0 }
        } else {
            0.0
        };
        if reciprocal_condition.is_nan() || reciprocal_condition < RANK_TOLERANCE {
            return Err(KinematicsError::RankDeficient {
                reciprocal_condition,
                tolerance: RANK_TOLERANCE,
            });
        }

        // J⁺ = (JᵀJ)⁻¹Jᵀ by a Cholesky solve, once, here; never an inverse at run time.
        let chol = Cholesky::new(G).ok_or(KinematicsError::RankDeficient {
            reciprocal_condition,
            tolerance: RANK_TOLERANCE,
        })?;
        let J_pinv = chol.solve(&J.transpose());
        // P = I − J J⁺
        let P = SMatrix::<f64, N, N>::identity() - J * J_pinv;

        let rim_per_wheel_rad = drivetrain.wheel_radius;
        Ok(Self {
            wheels,
            drivetrain,
            J,
            J_pinv,
            P,
            rim_limit: drivetrain.rim_speed_limit(),
            rim_per_wheel_rad,
            rpm_per_rim: drivetrain.gear_ratio / drivetrain.wheel_radius * RPM_PER_RAD_PER_S,
        })
    }

    /// The wheels, in the order of every wheel-speed vector.
    pub fn wheels(&self) -> &[Wheel; N] {
        &self.wheels
    }

    /// The drivetrain.
    pub fn drivetrain(&self) -> &Drivetrain {
        &self.drivetrain
    }

    /// The mixing matrix `J` (`N × 3`): rim speeds in m/s from `[v_x, v_y, ω]`.
    pub fn mixing_matrix(&self) -> &SMatrix<f64, N, 3> {
        &self.J
    }

    /// The least-squares inverse `J⁺ = (JᵀJ)⁻¹Jᵀ` (`3 × N`).
    pub fn pseudo_inverse(&self) -> &SMatrix<f64, 3, N> {
        &self.J_pinv
    }

    /// Largest rim speed magnitude any wheel may be commanded, m/s.
    pub fn rim_speed_limit(&self) -> f64 {
        self.rim_limit
    }
}

fn check_radius(contact_radius: f64) -> Result<(), KinematicsError> {
    if !contact_radius.is_finite() {
        return Err(KinematicsError::NonFinite { field: "contact_radius", wheel: None });
    }
    if contact_radius <= 0.0 {
        return Err(KinematicsError::NonPositive {
            field: "contact_radius",
            value: contact_radius,
        });
    }
    Ok(())
}

fn check_angles(angles: &[f64]) -> Result<(), KinematicsError> {
    match angles.iter().position(|a| !a.is_finite()) {
        Some(i) => Err(KinematicsError::NonFinite { field: "angle", wheel: Some(i) }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point2;
    use proptest::prelude::*;
    use smallsize_types::{THESIS_WHEEL_ANGLES_DEG, WHEEL_CONTACT_RADIUS_M};

    #[test]
    fn thesis_geometry_is_valid_and_matches_its_constants() {
        let g = RobotGeometry::thesis();
        assert_eq!(g.wheels().len(), 4);
        for (w, a) in g.wheels().iter().zip(THESIS_WHEEL_ANGLES_DEG) {
            assert!((w.position.coords.norm() - WHEEL_CONTACT_RADIUS_M).abs() < 1e-15);
            // Axle through the centre: the drive direction is perpendicular to the radius.
            assert!(w.drive_direction().dot(&w.position.coords).abs() < 1e-15);
            assert!((w.drive_angle - (180.0 - a).to_radians()).abs() < 1e-15);
        }
        let rpm = rad_per_s_to_rpm(g.drivetrain().motor_speed_limit);
        assert!((rpm - 4370.0).abs() < 1e-9);
    }

    #[test]
    fn thesis_layout_puts_the_wide_gap_in_front() {
        // Polar angles 90° − α: front pair ±68.54° from +x, rear pair −132.48° / +132.44°:
        // the 137° gap faces +x (kicker). The thesis's rear angles sum to 540.04°, so the
        // rear pair is 0.04° off mirror symmetry; the front pair is exact.
        let g = RobotGeometry::thesis();
        let polar: Vec<f64> =
            g.wheels().iter().map(|w| w.position.y.atan2(w.position.x).to_degrees()).collect();
        let expect = [68.54, -68.54, -132.48, 132.44];
        for (p, e) in polar.iter().zip(expect) {
            assert!((p - e).abs() < 1e-9, "{polar:?}");
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn thesis_layout_is_mirror_symmetric_about_the_x_axis_up_to_the_rear_offset(i in 0usize..4) {
            // α ↔ 180° − α swaps the wheel pairs (1, 2) and (3, 4), i.e. reflects the
            // contact points R(sin α, cos α) about the x axis. Front pair exactly; rear
            // pair within the thesis's 0.04°.
            let mirror = [1usize, 0, 3, 2][i];
            let sum = THESIS_WHEEL_ANGLES_DEG[i] + THESIS_WHEEL_ANGLES_DEG[mirror];
            let offset_deg = if i < 2 { (sum - 180.0).abs() } else { (sum - 540.0).abs() };
            if i < 2 {
                prop_assert!(offset_deg < 1e-9);
            } else {
                prop_assert!((offset_deg - 0.04).abs() < 1e-9);
            }
            let g = RobotGeometry::thesis();
            let (p, q) = (g.wheels()[i].position, g.wheels()[mirror].position);
            let tol = WHEEL_CONTACT_RADIUS_M * offset_deg.to_radians() + 1e-15;
            prop_assert!((p.x - q.x).abs() <= tol && (p.y + q.y).abs() <= tol);
        }

        #[test]
        fn a_nan_anywhere_is_a_typed_error(which in 0usize..7, wheel in 0usize..4) {
            let mut wheels = *RobotGeometry::thesis().wheels();
            let mut dt = Drivetrain::thesis();
            match which {
                0 => wheels[wheel].position.x = f64::NAN,
                1 => wheels[wheel].position.y = f64::INFINITY,
                2 => wheels[wheel].drive_angle = f64::NAN,
                3 => dt.wheel_radius = f64::NAN,
                4 => dt.gear_ratio = f64::NEG_INFINITY,
                5 => dt.motor_speed_limit = f64::NAN,
                _ => {
                    let mut a = THESIS_WHEEL_ANGLES_DEG.map(f64::to_radians);
                    a[wheel] = f64::NAN;
                    let e = RobotGeometry::from_thesis_angles(a, 0.08, dt).unwrap_err();
                    prop_assert_eq!(e, KinematicsError::NonFinite { field: "angle", wheel: Some(wheel) });
                    return Ok(());
                }
            }
            let e = RobotGeometry::new(wheels, dt).unwrap_err();
            let is_non_finite = matches!(e, KinematicsError::NonFinite { .. });
            prop_assert!(is_non_finite, "{:?}", e);
        }

        #[test]
        fn two_wheels_at_the_same_angle_is_a_typed_error(
            i in 0usize..4, j in 0usize..4, turns in -2i32..=2,
        ) {
            prop_assume!(i != j);
            let mut a = THESIS_WHEEL_ANGLES_DEG.map(f64::to_radians);
            // Same angle, possibly written a whole number of turns apart.
            a[j] = a[i] + f64::from(turns) * std::f64::consts::TAU;
            let e = RobotGeometry::from_thesis_angles(a, 0.08, Drivetrain::thesis()).unwrap_err();
            let is_duplicate = matches!(
                e,
                KinematicsError::DuplicateWheel { first, second, .. }
                    if first == i.min(j) && second == i.max(j)
            );
            prop_assert!(is_duplicate, "{:?}", e);
        }

        #[test]
        fn random_three_wheel_layouts_are_accepted_unless_degenerate(
            phi in proptest::array::uniform3(-3.1..3.1f64),
        ) {
            // Independent check: for tangential wheels at one radius, J is singular iff
            // det J = 0; det J = R·Σ sin(φ_j − φ_i) over the cyclic pairs (closed form
            // of the 3 × 3 determinant with rows [−sin φ, cos φ, R]).
            let r = 0.09;
            let det = r * ((phi[1] - phi[0]).sin() + (phi[2] - phi[1]).sin() + (phi[0] - phi[2]).sin());
            let g = RobotGeometry::from_polar_angles(phi, r, Drivetrain::thesis());
            if let Ok(g) = &g {
                prop_assert!((g.mixing_matrix().determinant() - det).abs() < 1e-12);
            }
            if det.abs() > 1e-4 {
                prop_assert!(g.is_ok(), "{:?}", g);
            }
        }
    }

    #[test]
    fn rank_deficient_layouts_are_typed_errors() {
        let dt = Drivetrain::thesis();
        let rank = |e: KinematicsError| matches!(e, KinematicsError::RankDeficient { .. });
        // All four wheels parallel: no sideways motion.
        let parallel = [(0.05, 0.05), (-0.05, 0.05), (-0.05, -0.05), (0.05, -0.05)]
            .map(|(x, y)| Wheel { position: Point2::new(x, y), drive_angle: 0.0 });
        assert!(rank(RobotGeometry::new(parallel, dt).unwrap_err()));
        // Wheels whose axles do not point at the centre but whose drive lines all pass
        // through it: no torque about the centre, ω unobservable.
        let radial = [0.0, 1.0, 2.0, 4.0].map(|phi: f64| Wheel {
            position: Point2::new(0.08 * phi.cos(), 0.08 * phi.sin()),
            drive_angle: phi,
        });
        assert!(rank(RobotGeometry::new(radial, dt).unwrap_err()));
        // Two wheels can never span three body velocities.
        assert!(rank(RobotGeometry::from_polar_angles([0.0, 2.0], 0.08, dt).unwrap_err()));
        // Three wheels at two angles: a duplicate, caught before the rank test.
        let e = RobotGeometry::from_polar_angles([0.0, 1.0, 1.0], 0.08, dt).unwrap_err();
        assert_eq!(e, KinematicsError::DuplicateWheel { first: 1, second: 2, distance: 0.0 });
    }

    #[test]
    fn non_positive_parameters_are_typed_errors() {
        let mut dt = Drivetrain::thesis();
        dt.gear_ratio = 0.0;
        assert_eq!(
            RobotGeometry::thesis().clone_with(dt).unwrap_err(),
            KinematicsError::NonPositive { field: "gear_ratio", value: 0.0 }
        );
        let e = RobotGeometry::from_thesis_angles([0.1, 1.0, 2.0], -0.1, Drivetrain::thesis());
        assert_eq!(
            e.unwrap_err(),
            KinematicsError::NonPositive { field: "contact_radius", value: -0.1 }
        );
    }

    impl RobotGeometry<4> {
        fn clone_with(&self, dt: Drivetrain) -> Result<Self, KinematicsError> {
            Self::new(self.wheels, dt)
        }
    }
}
