use thiserror::Error;

/// What can go wrong in strategy.
///
/// Only constructors and the assignment solver return errors; the per-frame
/// [`Strategy::update`](crate::Strategy::update) sanitises its inputs and never fails. A
/// bad field is refused where it is built, by `smallsize_types::FieldGeometry::new`.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum StrategyError {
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
    /// A cost matrix row has a different length than the first row.
    #[error("cost matrix row {row} has {len} entries, expected {expected}")]
    RaggedCostMatrix {
        /// Index of the offending row.
        row: usize,
        /// Its length.
        len: usize,
        /// Length of row 0.
        expected: usize,
    },
}
