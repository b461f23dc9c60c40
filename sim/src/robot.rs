//! Robots: their parameters, the commands they take, the wheel geometry and the drive model.

use std::f64::consts::PI;

use nalgebra::{Cholesky, Matrix3, Point2, Rotation2, Vector2, Vector3};
use smallsize_types::{
    ROBOT_MAX_HEIGHT_M, ROBOT_RADIUS_M, Team, WHEEL_RADIUS_M, Wheel, wrap_angle,
};

use crate::SimError;

/// Physical and drive parameters of every robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotParams {
    /// Radius of the round hull, m (0.09 for the 0.18 m rule limit).
    pub radius: f64,
    /// Distance from the centre to the flat front (the dribbler), m, `< radius`.
    pub front_distance: f64,
    /// Height, m (balls in the air above it pass over).
    pub height: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Largest translational speed, m/s.
    pub max_speed: f64,
    /// Largest translational acceleration (field frame), m/s².
    pub max_acceleration: f64,
    /// Largest angular speed, rad/s.
    pub max_angular_speed: f64,
    /// Largest angular acceleration, rad/s².
    pub max_angular_acceleration: f64,
    /// Time constant of the first-order actuator lag, s (`0` = no lag).
    pub lag_time_constant: f64,
    /// Standard deviation of the noise added to each commanded body velocity component, m/s.
    pub command_noise_sigma: f64,
    /// Standard deviation of the noise added to each commanded angular speed, rad/s.
    pub command_noise_sigma_angular: f64,
    /// Elevation of chip kicks, rad.
    pub chip_angle: f64,
    /// Time the kicker needs between two kicks, s.
    pub kick_cooldown: f64,
}

impl Default for RobotParams {
    fn default() -> Self {
        RobotParams {
            radius: ROBOT_RADIUS_M,
            front_distance: 0.075,
            height: ROBOT_MAX_HEIGHT_M,
            mass: 2.5,
            max_speed: 3.0,
            max_acceleration: 4.0,
            max_angular_speed: 10.0,
            max_angular_acceleration: 40.0,
            lag_time_constant: 0.04,
            command_noise_sigma: 0.01,
            command_noise_sigma_angular: 0.02,
            chip_angle: 45f64.to_radians(),
            kick_cooldown: 0.1,
        }
    }
}

impl RobotParams {
    /// Checks finiteness and ranges of every field.
    pub fn validate(&self) -> Result<(), SimError> {
        let positive = [
            ("radius", self.radius),
            ("height", self.height),
            ("mass", self.mass),
            ("max_speed", self.max_speed),
            ("max_acceleration", self.max_acceleration),
            ("max_angular_speed", self.max_angular_speed),
            ("max_angular_acceleration", self.max_angular_acceleration),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(SimError::OutOfRange { name, value, expected: "finite and > 0" });
            }
        }
        let non_negative = [
            ("lag_time_constant", self.lag_time_constant),
            ("command_noise_sigma", self.command_noise_sigma),
            ("command_noise_sigma_angular", self.command_noise_sigma_angular),
            ("kick_cooldown", self.kick_cooldown),
        ];
        for (name, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return Err(SimError::OutOfRange { name, value, expected: "finite and >= 0" });
            }
        }
        if !(self.front_distance > 0.0 && self.front_distance < self.radius) {
            return Err(SimError::OutOfRange {
                name: "front_distance",
                value: self.front_distance,
                expected: "0 < front_distance < radius",
            });
        }
        if !(self.chip_angle > 0.0 && self.chip_angle < std::f64::consts::FRAC_PI_2) {
            return Err(SimError::OutOfRange {
                name: "chip_angle",
                value: self.chip_angle,
                expected: "0 < chip_angle < π/2",
            });
        }
        Ok(())
    }

    /// Half the width of the flat front, m.
    pub fn front_half_width(&self) -> f64 {
        (self.radius * self.radius - self.front_distance * self.front_distance).sqrt()
    }
}

/// The wheels of a robot, mapping body velocities to wheel speeds and back.
///
/// Wheel `n` turns at `ω_n = d_n · (v + ω ẑ × p_n) / r_w` rad/s: the component of the
/// contact point's velocity along the drive direction `d_n`, over the wheel radius.
#[derive(Debug, Clone)]
pub struct WheelGeometry {
    rows: Vec<[f64; 3]>,
    normal: Cholesky<f64, nalgebra::U3>,
}

impl WheelGeometry {
    /// Builds the geometry from its wheels (contact point and drive direction of positive
    /// wheel speed, robot frame: `x` forward through the dribbler, `y` left) and the wheel
    /// radius `wheel_radius` (m).
    pub fn new(wheels: &[Wheel], wheel_radius: f64) -> Result<Self, SimError> {
        if !(wheel_radius.is_finite() && wheel_radius > 0.0) {
            return Err(SimError::OutOfRange {
                name: "wheel_radius",
                value: wheel_radius,
                expected: "finite and > 0",
            });
        }
        let rows: Vec<[f64; 3]> = wheels
            .iter()
            .map(|w| {
                let d = w.drive_direction();
                let p = w.position;
                // ω_n r_w = d·v + ω (p_x d_y − p_y d_x)
                [d.x / wheel_radius, d.y / wheel_radius, (p.x * d.y - p.y * d.x) / wheel_radius]
            })
            .collect();
        if rows.iter().flatten().any(|v| !v.is_finite()) {
            return Err(SimError::OutOfRange {
                name: "wheels",
                value: f64::NAN,
                expected: "finite positions and directions",
            });
        }
        // JᵀJ
        let mut jtj = Matrix3::zeros();
        for r in &rows {
            let v = Vector3::new(r[0], r[1], r[2]);
            jtj += v * v.transpose();
        }
        let scale = jtj.diagonal().max().max(f64::MIN_POSITIVE);
        let normal = Cholesky::new(jtj)
            .filter(|c| c.l_dirty().diagonal().min().powi(2) > 1e-10 * scale)
            .ok_or(SimError::SingularWheelGeometry { pivot: jtj.determinant() })?;
        Ok(WheelGeometry { rows, normal })
    }

    /// Four wheels on a circle of radius `wheel_base` (m), at the contact angles `angles`
    /// (rad, from the robot's `+x`), each driving tangentially (counter-clockwise positive).
    pub fn tangential(
        angles: &[f64],
        wheel_base: f64,
        wheel_radius: f64,
    ) -> Result<Self, SimError> {
        let wheels: Vec<Wheel> = angles.iter().map(|&a| Wheel::tangential(a, wheel_base)).collect();
        WheelGeometry::new(&wheels, wheel_radius)
    }

    /// The thesis robot: [`Wheel::thesis`] (drive angles 21.46°, 158.54°, 222.48° and
    /// 317.56° read as thesis (6.5), contacts `WHEEL_CONTACT_RADIUS_M` = 0.08 m from the
    /// centre) with [`WHEEL_RADIUS_M`] (0.027 m) wheels.
    pub fn thesis() -> Self {
        WheelGeometry::new(&Wheel::thesis(), WHEEL_RADIUS_M)
            .expect("four spread wheels are regular")
    }

    /// Number of wheels.
    pub fn wheel_count(&self) -> usize {
        self.rows.len()
    }

    /// Wheel speeds, rad/s, for a body velocity `v_robot` (m/s, robot frame) and angular
    /// speed `omega` (rad/s, counter-clockwise).
    pub fn wheel_speeds(&self, v_robot: Vector2<f64>, omega: f64) -> Vec<f64> {
        self.rows.iter().map(|r| r[0] * v_robot.x + r[1] * v_robot.y + r[2] * omega).collect()
    }

    /// The body velocity (m/s, robot frame) and angular speed (rad/s) that best explain
    /// `wheel_speeds` (rad/s) in the least-squares sense: `(JᵀJ)⁻¹ Jᵀ ω` by Cholesky.
    pub fn body_velocity(&self, wheel_speeds: &[f64]) -> Result<(Vector2<f64>, f64), SimError> {
        if wheel_speeds.len() != self.rows.len() {
            return Err(SimError::WheelCount {
                got: wheel_speeds.len(),
                expected: self.rows.len(),
            });
        }
        if let Some(&bad) = wheel_speeds.iter().find(|w| !(w.is_finite() && w.abs() <= 1.0e6)) {
            return Err(SimError::OutOfRange {
                name: "wheel_speeds",
                value: bad,
                expected: "finite, |ω| ≤ 1e6 rad/s",
            });
        }
        // Jᵀ ω
        let mut rhs = Vector3::zeros();
        for (r, &w) in self.rows.iter().zip(wheel_speeds) {
            rhs += Vector3::new(r[0], r[1], r[2]) * w;
        }
        let x = self.normal.solve(&rhs);
        Ok((Vector2::new(x[0], x[1]), x[2]))
    }
}

/// How a robot is told to move.
#[derive(Debug, Clone, PartialEq)]
pub enum Drive {
    /// A body velocity: `v_robot` m/s in the robot frame (`x` forward), `omega` rad/s
    /// counter-clockwise.
    BodyVelocity {
        /// Translational velocity, m/s, robot frame.
        v_robot: Vector2<f64>,
        /// Angular speed, rad/s, counter-clockwise.
        omega: f64,
    },
    /// Wheel speeds, rad/s, one per wheel of the simulator's [`WheelGeometry`].
    WheelSpeeds(Vec<f64>),
}

/// A kick request; the kicker fires when the ball touches the dribbler face.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum KickRequest {
    /// Flat kick along the robot's heading at `speed` m/s (capped at
    /// [`smallsize_types::MAX_BALL_SPEED_MPS`], 6.5).
    Flat {
        /// Ball speed relative to the robot, m/s.
        speed: f64,
    },
    /// Chip kick at the robot's chip angle, total speed `speed` m/s (capped at
    /// [`smallsize_types::MAX_BALL_SPEED_MPS`], 6.5).
    Chip {
        /// Ball speed relative to the robot, m/s.
        speed: f64,
    },
}

/// The dribbler's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Dribbler {
    /// Not spinning: the ball bounces off the front.
    #[default]
    Off,
    /// Spinning: a ball touching the front is held there.
    On,
}

/// Everything one robot is told in one command. It holds until the next command.
#[derive(Debug, Clone, PartialEq)]
pub struct SimCommand {
    /// The motion.
    pub drive: Drive,
    /// An armed kick, or `None`.
    pub kick: Option<KickRequest>,
    /// The dribbler.
    pub dribbler: Dribbler,
}

impl SimCommand {
    /// A command to stand still with kicker and dribbler off.
    pub fn stop() -> Self {
        SimCommand {
            drive: Drive::BodyVelocity { v_robot: Vector2::zeros(), omega: 0.0 },
            kick: None,
            dribbler: Dribbler::Off,
        }
    }

    /// A body-velocity command (m/s robot frame, rad/s) with kicker and dribbler off.
    pub fn velocity(v_robot: Vector2<f64>, omega: f64) -> Self {
        SimCommand { drive: Drive::BodyVelocity { v_robot, omega }, ..SimCommand::stop() }
    }
}

/// The true state of one robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotTruth {
    /// The robot's team.
    pub team: Team,
    /// Robot id within the team, 0…15.
    pub id: u8,
    /// Centre, m, field frame.
    pub position: Point2<f64>,
    /// Heading, rad, counter-clockwise from `+x`, in `(−π, π]`.
    pub orientation: f64,
    /// Velocity of the centre, m/s, field frame.
    pub velocity: Vector2<f64>,
    /// Angular speed, rad/s, counter-clockwise.
    pub angular_velocity: f64,
}

impl RobotTruth {
    /// The robot's velocity in its own frame, m/s.
    pub fn velocity_robot(&self) -> Vector2<f64> {
        Rotation2::new(-self.orientation) * self.velocity
    }
}

/// A robot inside the physics: its state plus the drive's hidden state.
#[derive(Debug, Clone)]
pub(crate) struct Robot {
    pub state: RobotTruth,
    /// Commanded body velocity with its noise, m/s robot frame, and rad/s.
    pub target: (Vector2<f64>, f64),
    /// The actuator lag's output, m/s robot frame, and rad/s.
    pub lagged: (Vector2<f64>, f64),
    pub kick: Option<KickRequest>,
    pub dribbler: Dribbler,
    /// Time until the kicker is charged, s.
    pub cooldown: f64,
}

impl Robot {
    pub fn new(state: RobotTruth) -> Self {
        Robot {
            state,
            target: (Vector2::zeros(), 0.0),
            lagged: (Vector2::zeros(), 0.0),
            kick: None,
            dribbler: Dribbler::Off,
            cooldown: 0.0,
        }
    }

    /// Advances the drive by `dt`: limits, first-order lag, acceleration limits, then the
    /// pose by explicit Euler.
    pub fn drive(&mut self, p: &RobotParams, dt: f64, alpha: f64) {
        let (mut v_cmd, mut w_cmd) = self.target;
        if v_cmd.norm() > p.max_speed {
            v_cmd *= p.max_speed / v_cmd.norm();
        }
        w_cmd = w_cmd.clamp(-p.max_angular_speed, p.max_angular_speed);
        // y ← y + (u − y)·alpha, alpha = 1 − e^{−dt/τ} (see `lag_alpha`)
        self.lagged.0 += (v_cmd - self.lagged.0) * alpha;
        self.lagged.1 += (w_cmd - self.lagged.1) * alpha;

        let s = &mut self.state;
        let rot = Rotation2::new(s.orientation);
        let wanted = rot * self.lagged.0;
        let mut dv = wanted - s.velocity;
        let dv_max = p.max_acceleration * dt;
        if dv.norm() > dv_max {
            dv *= dv_max / dv.norm();
        }
        s.velocity += dv;
        let dw_max = p.max_angular_acceleration * dt;
        s.angular_velocity += (self.lagged.1 - s.angular_velocity).clamp(-dw_max, dw_max);

        s.position += s.velocity * dt;
        let th = s.orientation + s.angular_velocity * dt;
        s.orientation = if th > -PI && th <= PI { th } else { wrap_angle(th) };
        self.cooldown = (self.cooldown - dt).max(0.0);
    }
}

/// The lag filter's gain for one step: `1 − e^{−dt/τ}` (1 without lag).
pub(crate) fn lag_alpha(p: &RobotParams, dt: f64) -> f64 {
    if p.lag_time_constant > 0.0 { 1.0 - (-dt / p.lag_time_constant).exp() } else { 1.0 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use smallsize_types::WHEEL_CONTACT_RADIUS_M;

    #[test]
    fn collinear_wheels_are_singular() {
        let w = Wheel { position: Point2::new(0.0, 0.08), drive_angle: 0.0 };
        let err = WheelGeometry::new(&[w, w, w], 0.025).unwrap_err();
        assert!(matches!(err, SimError::SingularWheelGeometry { .. }));
    }

    #[test]
    fn wrong_wheel_count_is_an_error() {
        let g = WheelGeometry::thesis();
        assert_eq!(
            g.body_velocity(&[1.0, 2.0]).unwrap_err(),
            SimError::WheelCount { got: 2, expected: 4 }
        );
    }

    #[test]
    fn pure_rotation_turns_every_tangential_wheel_alike() {
        let g = WheelGeometry::thesis();
        for w in g.wheel_speeds(Vector2::zeros(), 2.0) {
            // ω_n = R ω / r_w
            assert!((w - WHEEL_CONTACT_RADIUS_M * 2.0 / WHEEL_RADIUS_M).abs() < 1e-12);
        }
    }

    proptest! {
        #[test]
        fn body_to_wheels_to_body_round_trips(
            vx in -3.0f64..3.0, vy in -3.0f64..3.0, w in -10.0f64..10.0
        ) {
            let g = WheelGeometry::thesis();
            let speeds = g.wheel_speeds(Vector2::new(vx, vy), w);
            let (v, w2) = g.body_velocity(&speeds).unwrap();
            prop_assert!((v.x - vx).abs() < 1e-9 && (v.y - vy).abs() < 1e-9);
            prop_assert!((w2 - w).abs() < 1e-9);
        }

        #[test]
        fn wrapped_angles_stay_in_range(a in -100.0f64..100.0) {
            let r = wrap_angle(a);
            prop_assert!(r > -std::f64::consts::PI - 1e-12 && r <= std::f64::consts::PI + 1e-12);
            prop_assert!(((r - a) / std::f64::consts::TAU - ((r - a) / std::f64::consts::TAU).round()).abs() < 1e-9);
        }

        #[test]
        fn drive_respects_speed_and_acceleration_limits(
            vx in -10.0f64..10.0, vy in -10.0f64..10.0, w in -50.0f64..50.0
        ) {
            let p = RobotParams::default();
            let mut r = Robot::new(RobotTruth {
                team: Team::Blue, id: 0, position: Point2::origin(), orientation: 0.3,
                velocity: Vector2::zeros(), angular_velocity: 0.0,
            });
            r.target = (Vector2::new(vx, vy), w);
            let dt = 0.001;
            for _ in 0..2000 {
                let before = r.state.velocity;
                r.drive(&p, dt, lag_alpha(&p, dt));
                prop_assert!((r.state.velocity - before).norm() <= p.max_acceleration * dt + 1e-12);
                prop_assert!(r.state.velocity.norm() <= p.max_speed + 1e-9);
                prop_assert!(r.state.angular_velocity.abs() <= p.max_angular_speed + 1e-9);
            }
        }
    }
}
