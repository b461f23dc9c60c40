//! A deterministic SSL match simulator: physics on the field plane, vision emulation and
//! an automatic referee. SI units, field frame (origin at the centre, `x` from goal to
//! goal, `y` to the left, angles counter-clockwise from `+x`); `_robot` names the robot
//! frame (`x` forward through the dribbler).
//!
//! # Model
//! - **Robots** are discs of radius 0.09 m cut flat at 0.075 m in front (the dribbler).
//!   A [`SimCommand`] gives a body velocity `(v_robot, ω)` (or wheel speeds, read through
//!   a [`WheelGeometry`] by least squares; [`WheelGeometry::thesis`] is the thesis robot of
//!   `smallsize_types::Wheel::thesis`). Gaussian command noise is drawn once per
//!   command; the target passes a first-order lag `y ← y + (u − y)(1 − e^{−dt/τ})`, then
//!   the field-frame velocity follows it under an acceleration limit, and the pose is
//!   integrated by explicit Euler at the fixed step.
//! - **Ball** (radius 0.0215 m, 46 g): a slip `u = v − v_roll` decelerates `v` by
//!   `a_slide` (≈ 3 m/s²) and spins the ball up until it rolls, which happens at
//!   `f·v₀` (`f = 5/7` for a solid sphere); then `v` decelerates by `a_roll`
//!   (≈ 0.3 m/s²): [`BallParams::model`], by default `smallsize_types::BallModel::SOLID_SPHERE`.
//!   A flat kick travels `v₀²(1 − f²)/(2a_slide) + f²v₀²/(2a_roll)`
//!   (`BallModel::travel_distance`). Chip kicks fly ballistically and bounce with a
//!   restitution; in the air above robot height the ball passes over robots.
//! - **Contacts** (robot–robot as discs, robot–wall, ball–robot with the exact shape,
//!   ball–wall) are frictionless; each is separated along its normal and given the normal
//!   impulse `j = −(1 + e) v_n / (1/m_a + 1/m_b)`, `0 ≤ e ≤ 1`, which changes the kinetic
//!   energy by `−(1 − e²) μ v_n² / 2 ≤ 0`: collisions never add energy. Contacts carry
//!   no friction and no torque (a robot's spin is not changed by a hit).
//! - **Kicks and dribbling**: an armed kicker ([`KickRequest`]) fires when the ball
//!   touches the flat front (speed capped at `smallsize_types::MAX_BALL_SPEED_MPS`); a
//!   spinning dribbler holds a touching ball.
//!
//! This is a purpose-built impulse integrator rather than a general engine such as
//! `rapier2d`: the world is a few discs and segments, the step is fixed, and the tests in
//! `tests/physics.rs` check it against closed forms (ball travel, head-on collisions,
//! ballistic chips, constant-velocity driving) and energy bounds.
//!
//! [`VisionEmulator`] turns the world into [`smallsize_protocol::VisionFrame`]s per
//! camera with noise, whole-frame latency, drops and ball occlusion. [`AutoReferee`]
//! runs the match: kickoffs, goals, ball out → ball placement → free kick, stop → resume,
//! halves (the sides switch at half time) and the final whistle, and flags fouls; it counts
//! fouls and gives yellow cards by the rulebook's basics and records a [`RefereeEvent`] for
//! every foul and stoppage ([`game_event_to_wire`] gives the game controller's
//! `GameEvent`); it speaks `smallsize_types`'s `RefereeCommand` and `Stage`, and names a
//! half by its `GoalSide`. [`Simulator`] steps all three. The ground truth is [`BallTruth`] and [`RobotTruth`].
//!
//! The field is a `smallsize_types::FieldGeometry` (its own methods work in the team
//! frame); [`field_walls`], [`in_field`], [`in_defense_box`], [`goal_mouth`],
//! [`goal_entered`], [`ball_out`] and [`free_kick_position`] read it in the field frame.
//!
//! # Driving it from a server
//! A simulator-protocol server owns one [`Simulator`] and the clock: per received robot
//! command it calls [`Simulator::set_command`] (body velocity or wheel speeds, kick,
//! dribbler), per simulator-control packet [`Simulator::teleport`]; it calls
//! [`Simulator::step`] once per `dt` of wall time and forwards the returned
//! [`smallsize_protocol::VisionFrame`]s (through the protocol crate's wire conversion),
//! the [`MatchState`] from [`Simulator::referee`], and robot feedback from
//! [`PhysicsWorld::touches`] and [`PhysicsWorld::ball_holder`]. The geometry packet is
//! [`geometry_message`] of [`SimConfig::field`]: its sizes and SSL-Vision's field lines and
//! arcs ([`field_markings`]).
//!
//! ```
//! use nalgebra::Vector2;
//! use smallsize_sim::{SimCommand, SimConfig, Simulator};
//! use smallsize_types::{RefereeCommand, Team};
//!
//! let mut sim = Simulator::with_teams(SimConfig::division_b(), 42, 6).unwrap();
//! sim.set_command(Team::Blue, 1, &SimCommand::velocity(Vector2::new(1.0, 0.0), 0.0)).unwrap();
//! let mut frames = 0;
//! for _ in 0..1000 {
//!     frames += sim.step().len(); // one simulated second at dt = 1 ms
//! }
//! assert_eq!(sim.referee().command, RefereeCommand::Stop); // waiting for the first kickoff
//! // 60 Hz, 2 cameras, 8 frames of latency: captures 0…59, the last 8 still in flight.
//! assert_eq!(frames, 2 * (60 - 8));
//! let moved = sim.world().robot(Team::Blue, 1).unwrap().velocity.norm();
//! assert!((moved - 1.0).abs() < 0.05);
//! ```
#![warn(missing_docs)]

mod error;
mod evaluation;
mod events;
mod field;
mod physics;
mod referee;
mod robot;
mod simulator;
mod vision;

pub use error::SimError;
pub use evaluation::{
    CONTACT_GAP_M, ErrorStats, EstimatorFigures, KickStats, KickTracker, possession,
    robots_in_contact,
};
pub use events::{game_event_to_wire, wire_event_count};
pub use field::{
    Segment, ball_out, field_markings, field_walls, free_kick_position, goal_entered, goal_mouth,
    in_defense_box, in_field,
};
pub use physics::{
    BallParams, BallTruth, KickEvent, PhysicsParams, PhysicsWorld, RobotRestitution,
};
pub use referee::{
    AutoReferee, FieldLineCrossed, Foul, FoulKind, MatchState, RefereeConfig, RefereeEvent,
    RefereeEventKind, Score, TeamDiscipline,
};
pub use robot::{Dribbler, Drive, KickRequest, RobotParams, RobotTruth, SimCommand, WheelGeometry};
pub use simulator::{
    MAX_WIRE_GAME_EVENTS, SimConfig, Simulator, Teleport, formation, geometry_message,
};
pub use vision::{Camera, Occlusion, VisionConfig, VisionEmulator};
