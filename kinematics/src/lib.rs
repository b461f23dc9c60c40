//! Omni-wheel kinematics of an SSL robot (thesis §6.2–6.3): wheel mixing, its
//! least-squares inverse with a slip residual, field ↔ robot frames, the pose controller
//! (6.6) and saturation that keeps the commanded direction.
//!
//! The vocabulary it speaks comes from `smallsize_types`: the velocities
//! [`BodyVelocity`] and [`FieldVelocity`], the [`Wheel`], and the thesis robot's
//! parameters ([`THESIS_WHEEL_ANGLES_DEG`], [`THESIS_MOTOR_SPEED_LIMIT_RPM`],
//! [`WHEEL_CONTACT_RADIUS_M`], [`WHEEL_RADIUS_M`], [`GEAR_RATIO`]). Import them from there;
//! this crate adds the layout ([`RobotGeometry`], [`Drivetrain`]), the frame rotations, the
//! pose controller and saturation.
//!
//! # Frames and units
//! - **Robot frame**: origin at the robot centre, `x` forward (through the kicker), `y`
//!   to the left, angles and `ω` counter-clockwise seen from above. [`BodyVelocity`]
//!   `[v_x, v_y, ω]` is in m/s, m/s, rad/s.
//! - **Field frame**: the vision frame in metres; a robot pose is an
//!   [`Isometry2`](nalgebra::Isometry2) (centre, heading `θ` from field `+x` to robot
//!   `+x`). [`FieldVelocity`] is in m/s, m/s, rad/s. Cross with [`field_to_robot`] and
//!   [`robot_to_field`].
//! - **Wheel speeds**: [`WheelSpeeds`] in rim m/s, wheel rad/s and motor rpm. A positive
//!   speed moves the wheel's contact point along its drive direction `d_n`.
//!
//! # Model
//! Wheel `n` touches the floor at `p_n = (x_n, y_n)` and pushes along the unit vector
//! `d_n`. A rigid motion moves the contact point at `v + ω ẑ × p_n`, so its rim speed is
//!
//! ```text
//! s_n = d_n · (v + ω ẑ × p_n) = d_nx v_x + d_ny v_y + (x_n d_ny − y_n d_nx) ω,
//! s   = J [v_x, v_y, ω]ᵀ          (J: N × 3, the mixing matrix)
//! ```
//!
//! Odometry inverts this by least squares, `u = J⁺ s` with `J⁺ = (JᵀJ)⁻¹Jᵀ` computed
//! once per geometry by a Cholesky solve (no inverse at run time); the residual
//! `(I − J J⁺) s` is what no rigid motion explains, a wheel-slip indicator (one
//! dimension for four wheels, none for three).
//!
//! # Sign convention, checked against thesis (6.5)
//! The thesis prints `ω_n = −v_x cos α_n + v_y sin α_n + (x_n sin α_n − y_n cos α_n) ω`
//! with `α = 21.46°, 158.54°, 222.48°, 317.56°` and calls `ω_n` the wheel speed, though its
//! unit is m/s (a rim speed). Its translation terms fix the drive directions:
//! `d_n = (−cos α_n, sin α_n)`. For those, the rigid-body rotation term is
//! `x_n sin α_n + y_n cos α_n`: the printed `− y_n cos α_n` is inconsistent with its own
//! translation terms for any layout (it is correct only if `y_n` is measured opposite to
//! `v_y`). A unit test shows the printed form asks a pure rotation for wheel speeds with a
//! non-zero slip residual. This crate therefore uses (6.5) with the `y_n` sign flipped,
//! which equals the rigid-body formula above. For the thesis robot the contact points are
//! `p_n = R (sin α_n, cos α_n)` (axles through the centre, `d_n` the counter-clockwise
//! tangent), at polar angles ±68.54° (front pair) and −132.48° / +132.44° (rear pair):
//! `α_n` is the angle of wheel `n`'s radial line from the lateral axis, the 137° front
//! gap holds the kicker, and a pure rotation `ω` drives every wheel at `R ω`. The
//! thesis's rear angles sum to 540.04°, so that pair is 0.04° off mirror symmetry (kept
//! as published; the tests allow for it).
//!
//! The thesis gives no wheel radius, gear ratio or wheel-circle radius; the defaults
//! ([`WHEEL_RADIUS_M`], [`GEAR_RATIO`], [`WHEEL_CONTACT_RADIUS_M`]) are assumptions,
//! chosen so that the 4370 rpm motors give the thesis's ~3 m/s top speed.
//!
//! # Saturation
//! Both variants send `(λ v, κ ω)` with `λ, κ ∈ [0, 1]`, so the direction of travel is
//! kept exactly. [`RobotGeometry::saturate_preserving_direction`] uses one factor
//! `λ = κ` (the robot keeps its arc): the largest feasible multiple of the command, a
//! 1-D LP in closed form. [`RobotGeometry::saturate_rotation_first`] maximises the
//! rotation `κ` first, then the speed `λ` along the commanded direction: a
//! lexicographic 2-D LP, solved in closed form by eliminating `λ`. See [`Saturated`].
//!
//! # Example
//! ```
//! use smallsize_kinematics::RobotGeometry;
//! use smallsize_types::BodyVelocity;
//!
//! let robot = RobotGeometry::thesis(); // 4 wheels, 21.46°, 158.54°, 222.48°, 317.56°
//! let mut lines = Vec::new();
//! for (name, v) in [
//!     ("1 m/s forward ", BodyVelocity::new(1.0, 0.0, 0.0)),
//!     ("1 m/s sideways", BodyVelocity::new(0.0, 1.0, 0.0)),
//!     ("1 rad/s       ", BodyVelocity::new(0.0, 0.0, 1.0)),
//! ] {
//!     let w = robot.wheel_speeds(&v);
//!     let rim: Vec<String> = w.rim.iter().map(|s| format!("{s:+.4}")).collect();
//!     let rpm: Vec<String> = w.motor_rpm.iter().map(|s| format!("{s:+.0}")).collect();
//!     let line = format!("{name}: rim m/s [{}]  motor rpm [{}]", rim.join(", "), rpm.join(", "));
//!     println!("{line}");
//!     lines.push(line);
//! }
//! // 1 m/s forward : rim m/s [-0.9307, +0.9307, +0.7375, -0.7380]  motor rpm [-1448, +1448, +1148, -1148]
//! // 1 m/s sideways: rim m/s [+0.3659, +0.3659, -0.6753, -0.6748]  motor rpm [+569, +569, -1051, -1050]
//! // 1 rad/s       : rim m/s [+0.0800, +0.0800, +0.0800, +0.0800]  motor rpm [+124, +124, +124, +124]
//! // (also `cargo run -p smallsize-kinematics --example wheel_speeds`)
//! assert!(lines[0].contains("[-0.9307, +0.9307, +0.7375, -0.7380]"));
//! assert!(lines[1].contains("[+0.3659, +0.3659, -0.6753, -0.6748]"));
//! assert!(lines[2].contains("[+0.0800, +0.0800, +0.0800, +0.0800]"));
//! let fwd = robot.rim_speeds(&BodyVelocity::new(1.0, 0.0, 0.0));
//! assert!((fwd[0] + 21.46f64.to_radians().cos()).abs() < 1e-12);
//!
//! // Odometry round trip and the saturated command sent to the motors.
//! let odo = robot.odometry(&fwd);
//! assert!((odo.velocity.linear.x - 1.0).abs() < 1e-12 && odo.slip_norm() < 1e-12);
//! let sent = robot.saturate_rotation_first(&BodyVelocity::new(5.0, 0.0, 2.0))?;
//! assert!(sent.wheels.rim.amax() <= robot.rim_speed_limit() * (1.0 + 1e-12));
//! assert_eq!(sent.velocity.angular, 2.0);
//! # Ok::<(), smallsize_kinematics::KinematicsError>(())
//! ```
//!
//! [`BodyVelocity`]: smallsize_types::BodyVelocity
//! [`FieldVelocity`]: smallsize_types::FieldVelocity
//! [`Wheel`]: smallsize_types::Wheel
//! [`THESIS_WHEEL_ANGLES_DEG`]: smallsize_types::THESIS_WHEEL_ANGLES_DEG
//! [`THESIS_MOTOR_SPEED_LIMIT_RPM`]: smallsize_types::THESIS_MOTOR_SPEED_LIMIT_RPM
//! [`WHEEL_CONTACT_RADIUS_M`]: smallsize_types::WHEEL_CONTACT_RADIUS_M
//! [`WHEEL_RADIUS_M`]: smallsize_types::WHEEL_RADIUS_M
//! [`GEAR_RATIO`]: smallsize_types::GEAR_RATIO
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod control;
mod error;
mod frames;
mod geometry;
mod mixing;
mod saturation;

pub use control::PoseController;
pub use error::KinematicsError;
pub use frames::{field_to_robot, robot_to_field};
pub use geometry::{
    DUPLICATE_WHEEL_DISTANCE_M, Drivetrain, RANK_TOLERANCE, RPM_PER_RAD_PER_S, RobotGeometry,
    rad_per_s_to_rpm, rpm_to_rad_per_s,
};
pub use mixing::{Odometry, WheelSpeeds};
pub use saturation::Saturated;
