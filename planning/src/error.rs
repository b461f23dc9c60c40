use smallsize_types::TypesError;
use thiserror::Error;

/// What can go wrong when planning.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PlanningError {
    /// A scene or configuration value was NaN or infinite.
    #[error("value `{field}` is not finite")]
    NonFinite {
        /// The offending field.
        field: &'static str,
    },
    /// A size or probability that must be non-negative (or positive) was not.
    #[error("value `{field}` = {value} is out of range")]
    Negative {
        /// The offending field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A rectangle with `max < min`.
    #[error("rectangle min {min:?} exceeds max {max:?}")]
    InvertedRect {
        /// Given minimum corner, m.
        min: [f64; 2],
        /// Given maximum corner, m.
        max: [f64; 2],
    },
    /// A direction that must be a unit vector was not.
    #[error("direction `{field}` is not a unit vector")]
    NotUnit {
        /// The offending field.
        field: &'static str,
    },
    /// The field, shrunk by the robot radius, leaves no room for the robot centre.
    #[error(
        "field {length} × {width} m with margin {margin} m leaves no room for radius {robot_radius} m"
    )]
    NoRoom {
        /// Field length, m.
        length: f64,
        /// Field width, m.
        width: f64,
        /// Boundary margin, m.
        margin: f64,
        /// Robot radius, m.
        robot_radius: f64,
    },
    /// Target probabilities must each lie in [0, 1] and sum to at most 1.
    #[error("target probabilities goal {p_goal} and waypoint {p_waypoint} are invalid")]
    BadProbabilities {
        /// Probability of the goal as target.
        p_goal: f64,
        /// Probability of a cached waypoint as target.
        p_waypoint: f64,
    },
    /// A configuration count (node budget, cache capacity) was zero.
    #[error("`{field}` must be at least 1")]
    ZeroCount {
        /// The offending field.
        field: &'static str,
    },
    /// A count beyond what the planner can index.
    #[error("`{field}` = {value} is too large")]
    TooLarge {
        /// The offending field.
        field: &'static str,
        /// Its value.
        value: usize,
    },
    /// No free point was found near a start or goal that lies inside an obstacle.
    #[error("no free point within {searched} m of {point:?}")]
    NoFreeSpace {
        /// The blocked point, m.
        point: [f64; 2],
        /// Search radius, m.
        searched: f64,
    },
    /// The planner name is not one of `rrt`, `goal-rrt`, `errt`.
    #[error("unknown planner `{0}` (expected rrt, goal-rrt or errt)")]
    UnknownPlanner(String),
    /// The field a scene describes is not a valid field.
    #[error(transparent)]
    Field(#[from] TypesError),
    /// The scene JSON could not be parsed.
    #[error("scene JSON: {0}")]
    SceneJson(String),
    /// A path needs at least two points.
    #[error("a path needs at least 2 points, got {0}")]
    ShortPath(usize),
    /// The QP smoother's solver did not return a solution.
    #[error("QP smoothing failed: {status}")]
    QpFailed {
        /// The solver's status, as text.
        status: String,
    },
}
