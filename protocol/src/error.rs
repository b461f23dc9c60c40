use thiserror::Error;

/// What can go wrong when reading or writing the SSL wire formats and log files.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ProtocolError {
    /// A value on the wire is NaN or infinite.
    #[error("non-finite value in field `{field}`")]
    NonFinite {
        /// The wire field that held it.
        field: &'static str,
    },
    /// The bytes are not a valid protobuf encoding of the expected message.
    #[error("cannot decode `{message}`: {source}")]
    Decode {
        /// The message type that was expected.
        message: &'static str,
        /// prost's description of the problem.
        source: prost::DecodeError,
    },
    /// A repeated field holds more elements than any legal SSL packet does; checked
    /// before decoding, so the decoded message never holds them.
    #[error("`{field}` has {count} elements, more than the limit of {limit}")]
    TooManyElements {
        /// The official message and field name.
        field: &'static str,
        /// Elements counted so far (the walk stops at the first one over the limit).
        count: u32,
        /// The field's limit ([`Repeated::limit`](crate::Repeated::limit)).
        limit: u32,
    },
    /// A singular string, bytes or sub-message field comes twice in one message.
    /// Protobuf would merge them; no SSL sender writes that, and refusing it keeps a
    /// decoded message's strings within the input's size.
    #[error("`{message}`: singular field {field} repeated (key at byte {offset})")]
    DuplicateField {
        /// The message type that was expected.
        message: &'static str,
        /// The field number on the wire.
        field: u32,
        /// Offset of the second key in the input, bytes.
        offset: usize,
    },
    /// The bytes are not protobuf wire format (from [`count_elements`](crate::count_elements);
    /// [`decode`](crate::decode) reports prost's own [`ProtocolError::Decode`]).
    #[error("malformed `{message}` at byte {offset}: {reason}")]
    MalformedWire {
        /// The message type that was expected.
        message: &'static str,
        /// Offset of the bad key, varint or length in the input, bytes.
        offset: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// A robot id outside the league's 0…15.
    #[error("robot id {id} is outside 0..=15")]
    RobotIdOutOfRange {
        /// The id on the wire.
        id: u32,
    },
    /// A message lacks a field its proto2 definition marks `required`.
    #[error("`{message}` lacks its required field `{field}`")]
    MissingRequired {
        /// The message type decoded.
        message: &'static str,
        /// The missing field, `Message.field`.
        field: &'static str,
    },
    /// A field is missing that the conversion needs.
    #[error("missing field `{field}`")]
    MissingField {
        /// The missing wire field.
        field: &'static str,
    },
    /// The packet's sizes do not make a playable field (a defense area wider than the
    /// field, a goal wider than the field, …).
    #[error("unplayable field: {0}")]
    Field(#[from] smallsize_types::TypesError),
    /// A geometry value that no field can have (zero or negative length, …).
    #[error("invalid geometry: `{field}` = {value}")]
    InvalidGeometry {
        /// The wire field.
        field: &'static str,
        /// The value found, in the wire's unit.
        value: f64,
    },
    /// A value that does not fit the wire type it must be written as.
    #[error("value {value} of `{field}` does not fit the wire type")]
    OutOfWireRange {
        /// The field being written.
        field: &'static str,
        /// The value, in the wire's unit.
        value: f64,
    },
    /// The log does not start with `SSL_LOG_FILE`.
    #[error("not an SSL log file: header is {found:?}")]
    BadLogHeader {
        /// The first bytes found (up to 12).
        found: Vec<u8>,
    },
    /// The log's version is not 1.
    #[error("unsupported SSL log version {version}")]
    UnsupportedLogVersion {
        /// The version found.
        version: i32,
    },
    /// A log record claims a negative payload size.
    #[error("log record at byte {offset} claims a negative size {size}")]
    NegativeRecordSize {
        /// Offset of the record in the uncompressed log, bytes.
        offset: u64,
        /// The claimed size, bytes.
        size: i32,
    },
    /// A log record claims more bytes than the reader's cap allows.
    #[error("log record at byte {offset} claims {size} bytes, more than the cap of {max}")]
    RecordTooLarge {
        /// Offset of the record in the uncompressed log, bytes.
        offset: u64,
        /// The claimed size, bytes.
        size: u64,
        /// The reader's cap, bytes.
        max: u64,
    },
    /// The log ends inside a record.
    #[error("log truncated at byte {offset}: needed {needed} more bytes")]
    Truncated {
        /// Offset where the data ran out, bytes of uncompressed log.
        offset: u64,
        /// How many more bytes the record needed.
        needed: u64,
    },
    /// A payload too large for the log format's `int32` size.
    #[error("payload of {size} bytes does not fit a log record")]
    PayloadTooLarge {
        /// Payload size, bytes.
        size: usize,
    },
    /// The trailing index record is malformed.
    #[error("malformed log index: {reason}")]
    BadIndex {
        /// What is wrong with it.
        reason: &'static str,
    },
    /// Reading or writing the underlying stream failed (includes gzip errors).
    #[error("I/O error: {0}")]
    Io(#[from] std::io::Error),
}
