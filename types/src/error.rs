use thiserror::Error;

/// What can be wrong with a field or a parameter set.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TypesError {
    /// A value was NaN or infinite.
    #[error("value `{field}` is not finite")]
    NonFinite {
        /// The offending field.
        field: &'static str,
    },
    /// A value lies outside its allowed range.
    #[error("value `{field}` = {value} is outside [{min}, {max}]")]
    OutOfRange {
        /// The offending field.
        field: &'static str,
        /// The value passed.
        value: f64,
        /// Least allowed value.
        min: f64,
        /// Greatest allowed value.
        max: f64,
    },
    /// The field facts do not describe a playable field.
    #[error("inconsistent field geometry: {reason}")]
    InconsistentGeometry {
        /// What is inconsistent.
        reason: &'static str,
    },
}
