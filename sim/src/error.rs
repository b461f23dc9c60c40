//! The crate's one error type.

use smallsize_types::Team;

/// Everything that can go wrong when configuring or driving the simulator.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A parameter is outside its documented range (or not finite).
    #[error("parameter `{name}` = {value} is out of range: {expected}")]
    OutOfRange {
        /// The parameter's name, as spelled in its struct.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// The allowed range in words.
        expected: &'static str,
    },
    /// A command or teleport named a robot id outside 0…15.
    #[error("robot id {id} is not in 0..=15")]
    InvalidRobotId {
        /// The rejected id.
        id: u8,
    },
    /// A command was sent to a robot that is not on the field.
    #[error("robot {team:?} {id} is not on the field")]
    UnknownRobot {
        /// The robot's team.
        team: Team,
        /// The robot's id.
        id: u8,
    },
    /// Wheel speeds were given for a different number of wheels than the geometry has.
    #[error("got {got} wheel speeds, the wheel geometry has {expected} wheels")]
    WheelCount {
        /// Number of wheel speeds received.
        got: usize,
        /// Number of wheels of the geometry.
        expected: usize,
    },
    /// The wheel geometry cannot produce every body velocity (its matrix has rank below 3).
    #[error("wheel geometry is singular (smallest pivot {pivot:e})")]
    SingularWheelGeometry {
        /// The smallest pivot met while factorising `JᵀJ`.
        pivot: f64,
    },
    /// The vision configuration has no camera.
    #[error("vision needs at least one camera")]
    NoCamera,
}
