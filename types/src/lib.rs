//! The shared vocabulary of the smallsize crates: each concept that more than one crate
//! speaks of, defined once.
//!
//! | concept | type |
//! |---|---|
//! | angle wrapping into `(−π, π]` | [`wrap_angle`] |
//! | SI pose and velocities (field and robot frame) | [`Pose`], [`FieldVelocity`], [`BodyVelocity`] |
//! | the two teams | [`Team`] |
//! | the field and its defense areas, per division | [`FieldGeometry`], [`FieldFacts`], [`DefenseAreaShape`], [`Division`] |
//! | field ends and the team frame | [`FieldEnd`], [`GoalSide`] |
//! | the referee's command and the game stage | [`RefereeCommand`], [`Stage`] |
//! | robot and ball parameters, rule limits | [`Wheel`], [`BallModel`], [`ROBOT_RADIUS_M`], [`STOP_BALL_DISTANCE_M`], … |
//!
//! Everything is SI: metres, seconds, radians, kilograms. The *field frame* has its origin
//! at the centre of the field, `x` from goal to goal and `y` to the left; the *team frame*
//! is the field frame turned so that our goal is at negative `x` ([`GoalSide`] converts).
//!
//! ```
//! use smallsize_types::{Division, FieldEnd, Team, wrap_angle};
//! use nalgebra::Point2;
//!
//! let field = Division::B.field();
//! assert_eq!(field.length(), 9.0);
//! // The penalty mark region: 0.5 m in front of our defense area is outside it.
//! let p = Point2::new(-4.5 + 1.5, 0.0);
//! assert!((field.defense_area_distance(p, FieldEnd::Ours) - 0.5).abs() < 1e-12);
//! assert_eq!(Team::Blue.opponent(), Team::Yellow);
//! assert!((wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
//! ```

#![warn(missing_docs)]

mod angle;
mod error;
mod field;
mod motion;
mod physical;
mod referee;
mod team;

pub use angle::wrap_angle;
pub use error::TypesError;
pub use field::{DefenseAreaShape, Division, FieldEnd, FieldFacts, FieldGeometry, GoalSide};
pub use motion::{BodyVelocity, FieldVelocity, Pose};
pub use physical::{
    BALL_MASS_KG, BALL_RADIUS_M, BallModel, GEAR_RATIO, GRAVITY_M_S2, MAX_BALL_SPEED_MPS,
    PLACEMENT_TOLERANCE_M, ROBOT_MAX_HEIGHT_M, ROBOT_RADIUS_M, STOP_BALL_DISTANCE_M,
    STOP_SPEED_LIMIT_MPS, THESIS_MOTOR_SPEED_LIMIT_RPM, THESIS_WHEEL_ANGLES_DEG,
    WHEEL_CONTACT_RADIUS_M, WHEEL_RADIUS_M, Wheel,
};
pub use referee::{RefereeCommand, STAGES, Stage};
pub use team::Team;
