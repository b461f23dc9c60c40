//! Lenient decoding of any wire message, and the schemas for MCAP.

use crate::error::ProtocolError;
use crate::limits::{Bounded, ScanError, check};

/// The encoded `google.protobuf.FileDescriptorSet` of every `.proto` in this crate (with
/// the imported `google/protobuf/any.proto`), as MCAP's protobuf schema encoding wants
/// it. Schema names are the official, package-less names: `SSL_WrapperPacket`,
/// `Referee`, `TrackerWrapperPacket`, `RobotControl`, `grSim_Packet`, ….
pub const FILE_DESCRIPTOR_SET: &[u8] =
    include_bytes!(concat!(env!("OUT_DIR"), "/ssl_descriptor_set.bin"));

/// Decodes one message of type `M` from `bytes`, after checking its element counts.
///
/// Lenient where protobuf is: unknown fields are skipped, unknown enum values are kept as
/// their integer. Strict where SSL software relies on the schema: a message (or
/// sub-message) without a field its proto2 definition marks `required` is refused with
/// [`ProtocolError::MissingRequired`] instead of reading the field as zero (a referee
/// message cut before its `command` would otherwise read as HALT). Malformed bytes
/// (truncation, wrong wire types, length prefixes beyond the buffer, nesting deeper than
/// 100) give [`ProtocolError::Decode`]. Before prost runs, an allocation-free walk of the
/// wire format ([`count_elements`](crate::count_elements)) counts the elements of every
/// repeated field that decodes into heap and refuses the input with
/// [`ProtocolError::TooManyElements`] when one exceeds its
/// [`Repeated::limit`](crate::Repeated::limit), and with
/// [`ProtocolError::DuplicateField`] when a singular string, bytes or sub-message field
/// comes twice in one message (legal protobuf that merges, but no SSL sender writes it,
/// and a longer second string would regrow the first's buffer): a decoded message holds
/// at most
/// [`max_element_heap`](crate::max_element_heap) bytes of `Vec`s plus its strings and
/// bytes, however its input was crafted.
pub fn decode<M: Bounded>(bytes: &[u8]) -> Result<M, ProtocolError> {
    decode_named(bytes, std::any::type_name::<M>())
}

/// [`decode`] reporting `message` as the type's name in errors.
pub(crate) fn decode_named<M: Bounded>(
    bytes: &[u8],
    message: &'static str,
) -> Result<M, ProtocolError> {
    match check::<M>(bytes) {
        Ok(()) => {
            let decoded =
                M::decode(bytes).map_err(|source| ProtocolError::Decode { message, source })?;
            // Only what decodes is checked for absent required fields: a malformed
            // message keeps prost's description of what is wrong.
            crate::required::check(bytes, M::NAME)
                .map_err(|m| ProtocolError::MissingRequired { message, field: m.0 })?;
            Ok(decoded)
        }
        Err(ScanError::TooMany { field, count }) => {
            Err(ProtocolError::TooManyElements { field: field.name(), count, limit: field.limit() })
        }
        Err(ScanError::Duplicate { field, offset }) => {
            Err(ProtocolError::DuplicateField { message, field, offset })
        }
        // prost stops at the same byte (or earlier, inside a field the walk skips) and
        // describes the problem its own way.
        Err(ScanError::Malformed { offset, reason }) => match M::decode(bytes) {
            Err(source) => Err(ProtocolError::Decode { message, source }),
            Ok(_) => Err(ProtocolError::MalformedWire { message, offset, reason }),
        },
    }
}
