use smallsize_estimation::EstimationError;
use smallsize_kinematics::KinematicsError;
use smallsize_planning::PlanningError;
use smallsize_protocol::ProtocolError;
use smallsize_strategy::StrategyError;
use smallsize_types::TypesError;
use thiserror::Error;

/// Everything the team AI can refuse: a configuration value, a field, or a model one of
/// the crates it composes rejects.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum AiError {
    /// A configuration value out of its range.
    #[error("configuration key `{key}` = {value}: expected {expected}")]
    Config {
        /// The key, `section.name`.
        key: String,
        /// The value as written.
        value: String,
        /// What the key accepts.
        expected: String,
    },
    /// Not TOML, an unknown key or a value of the wrong type (the parser's message names
    /// the key, line and column).
    #[error("{source_name}: {message}")]
    Parse {
        /// Where the text came from (a file name), for the message.
        source_name: String,
        /// The parser's message.
        message: String,
    },
    /// A geometry packet the AI cannot play on.
    #[error("unusable geometry: {reason}")]
    Geometry {
        /// Why.
        reason: String,
    },
    /// A steady-state estimator gain outside `(0, 1]` (an absurd frame period or noise).
    #[error("the steady-state gain {gain} is not in (0, 1]")]
    Gain {
        /// The offending gain.
        gain: f64,
    },
    /// The field facts are not a playable field.
    #[error(transparent)]
    Field(#[from] TypesError),
    /// The estimator refused its model.
    #[error(transparent)]
    Estimation(#[from] EstimationError),
    /// The kinematics refused the wheel layout or the controller.
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    /// The planner refused its settings.
    #[error(transparent)]
    Planning(#[from] PlanningError),
    /// The strategy refused its settings.
    #[error(transparent)]
    Strategy(#[from] StrategyError),
    /// A wire message could not be encoded or decoded.
    #[error(transparent)]
    Protocol(#[from] ProtocolError),
}

impl AiError {
    /// A [`AiError::Config`] for `key` holding `value`.
    pub(crate) fn config(
        key: &str,
        value: impl std::fmt::Debug,
        expected: impl Into<String>,
    ) -> Self {
        AiError::Config { key: key.into(), value: format!("{value:?}"), expected: expected.into() }
    }
}
