//! Malformed input gives typed errors, never a panic or an unbounded allocation.

use std::io::Read;

use proptest::collection::vec;
use proptest::prelude::*;
use prost::Message;

use smallsize_protocol::wire::*;
use smallsize_protocol::{
    LogReader, LogReaderSettings, LogWriter, MessageType, ProtocolError, VisionGeometry, decode,
    decode_referee, decode_wrapper, field_geometry_from_wire, field_geometry_to_wire,
    referee_from_wire, vision_frame_from_wire,
};

/// Feeds `bytes` to every decoder; each must return, whatever it returns.
fn decode_everything(bytes: &[u8]) {
    if let Ok(w) = decode_wrapper(bytes) {
        if let Some(d) = &w.detection {
            let _ = vision_frame_from_wire(d);
        }
        if let Some(g) = &w.geometry {
            let _ = field_geometry_from_wire(g);
        }
    }
    if let Ok(r) = decode_referee(bytes) {
        let _ = referee_from_wire(&r);
    }
    let _ = decode::<TrackerWrapperPacket>(bytes);
    let _ = decode::<RobotControl>(bytes);
    let _ = decode::<RobotControlResponse>(bytes);
    let _ = decode::<SimulatorCommand>(bytes);
    let _ = decode::<SimulatorResponse>(bytes);
    let _ = decode::<SimulationSyncRequest>(bytes);
    let _ = decode::<SimulationSyncResponse>(bytes);
    let _ = decode::<GrSimPacket>(bytes);
}

fn sample_wrapper() -> SslWrapperPacket {
    let robot = SslDetectionRobot {
        confidence: 0.9,
        robot_id: Some(5),
        x: 1000.0,
        y: -500.0,
        orientation: Some(0.3),
        pixel_x: 10.0,
        pixel_y: 20.0,
        height: Some(150.0),
    };
    SslWrapperPacket {
        source: None,
        detection: Some(SslDetectionFrame {
            frame_number: 7,
            t_capture: 1.0,
            t_sent: 1.01,
            t_capture_camera: None,
            camera_id: 2,
            balls: vec![],
            robots_yellow: vec![robot],
            robots_blue: vec![],
        }),
        geometry: Some(field_geometry_to_wire(&VisionGeometry::division_a()).unwrap()),
    }
}

fn log_bytes() -> Vec<u8> {
    let mut writer = LogWriter::new(Vec::new()).unwrap();
    writer.write_vision(1, &sample_wrapper()).unwrap();
    writer.write_record(2, MessageType::Other(99), &[1, 2, 3]).unwrap();
    writer.finish_with_index().unwrap()
}

fn read_all(bytes: &[u8], max: u32) -> Result<usize, ProtocolError> {
    let mut reader = LogReader::with_settings(bytes, LogReaderSettings { max_record_bytes: max })?;
    let mut n = 0;
    while reader.next_message()?.is_some() {
        n += 1;
    }
    Ok(n)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn arbitrary_bytes_never_panic_any_decoder(bytes in vec(any::<u8>(), 0..256)) {
        decode_everything(&bytes);
    }

    #[test]
    fn mutated_valid_packets_never_panic(flips in vec((any::<prop::sample::Index>(), any::<u8>()), 1..6)) {
        let mut bytes = sample_wrapper().encode_to_vec();
        for (i, v) in flips {
            let i = i.index(bytes.len());
            bytes[i] = v;
        }
        decode_everything(&bytes);
    }

    #[test]
    fn every_truncation_of_a_packet_is_handled(cut in any::<prop::sample::Index>()) {
        let bytes = sample_wrapper().encode_to_vec();
        decode_everything(&bytes[..cut.index(bytes.len())]);
    }

    #[test]
    fn arbitrary_log_bytes_give_errors_not_panics(body in vec(any::<u8>(), 0..256), with_header: bool) {
        let mut bytes = if with_header { b"SSL_LOG_FILE\0\0\0\x01".to_vec() } else { Vec::new() };
        bytes.extend_from_slice(&body);
        let _ = read_all(&bytes, 1024);
        // Raw record reading too.
        if let Ok(mut reader) = LogReader::new(bytes.as_slice()) {
            while let Ok(Some(_)) = reader.next_record() {}
        }
    }

    #[test]
    fn every_truncation_of_a_log_is_an_error_or_a_prefix(cut in any::<prop::sample::Index>()) {
        let bytes = log_bytes();
        let cut = cut.index(bytes.len());
        match read_all(&bytes[..cut], 1 << 20) {
            Ok(n) => prop_assert!(n <= 1),
            Err(ProtocolError::Truncated { .. } | ProtocolError::BadLogHeader { .. } | ProtocolError::Decode { .. }) => {}
            Err(other) => prop_assert!(false, "unexpected error {other}"),
        }
    }
}

#[test]
fn huge_length_prefix_is_a_decode_error() {
    // Field 1 (detection), wire type 2, length 2^32 - 1, then nothing.
    let bytes = [0x0a, 0xff, 0xff, 0xff, 0xff, 0x0f];
    assert!(matches!(decode_wrapper(&bytes), Err(ProtocolError::Decode { .. })));
}

#[test]
fn wrong_wire_type_is_a_decode_error() {
    // Field 1 (detection) sent as a varint instead of a length-delimited message.
    let bytes = [0x08, 0x01];
    assert!(matches!(decode_wrapper(&bytes), Err(ProtocolError::Decode { .. })));
    // Referee.command (field 4) as a fixed64.
    let bytes = [0x21, 0, 0, 0, 0, 0, 0, 0, 0];
    assert!(matches!(decode_referee(&bytes), Err(ProtocolError::Decode { .. })));
}

#[test]
fn unknown_fields_and_enum_values_are_tolerated() {
    let mut bytes = smallsize_protocol::wire::Referee::default().encode_to_vec();
    // Field 99 varint 7 (unknown), command = 200 (unknown enum value).
    bytes.extend_from_slice(&[0x98, 0x06, 0x07, 0x20, 0xc8, 0x01]);
    let wire = decode_referee(&bytes).unwrap();
    let state = referee_from_wire(&wire).unwrap();
    assert_eq!(state.command, smallsize_types::RefereeCommand::Unknown(200));
}

/// What the wire never sent is never acted on: a referee datagram without its `command`
/// (an empty one, or one cut short) is refused, not read as HALT.
#[test]
fn a_message_without_a_required_field_is_refused() {
    assert!(matches!(
        decode_referee(&[]),
        Err(ProtocolError::MissingRequired { field: "Referee.packet_timestamp", .. })
    ));
    let full = smallsize_protocol::wire::Referee::default().encode_to_vec();
    assert!(decode_referee(&full).is_ok());
    // Every strict prefix that still parses lacks a required field (the required ones
    // come first and last in prost's field order): none is accepted.
    for cut in 0..full.len() {
        assert!(decode_referee(&full[..cut]).is_err(), "a {cut}-byte prefix was accepted");
    }
}

#[test]
fn bad_header_version_and_sizes_are_typed_errors() {
    assert!(matches!(
        LogReader::new(&b"NOT_A_LOG_FILE_AT_ALL"[..]),
        Err(ProtocolError::BadLogHeader { .. })
    ));
    assert!(matches!(LogReader::new(&b""[..]), Err(ProtocolError::BadLogHeader { .. })));
    assert!(matches!(
        LogReader::new(&b"SSL_LOG_FILE\0\0\0\x02"[..]),
        Err(ProtocolError::UnsupportedLogVersion { version: 2 })
    ));
    assert!(matches!(
        LogReader::new(&b"SSL_LOG_FILE\0\0"[..]),
        Err(ProtocolError::Truncated { .. })
    ));

    let mut negative = b"SSL_LOG_FILE\0\0\0\x01".to_vec();
    negative.extend_from_slice(&0i64.to_be_bytes());
    negative.extend_from_slice(&4i32.to_be_bytes());
    negative.extend_from_slice(&(-5i32).to_be_bytes());
    assert!(matches!(
        read_all(&negative, 1024),
        Err(ProtocolError::NegativeRecordSize { offset: 16, size: -5 })
    ));
}

/// A record claiming 2 GB on a vision type is refused before any allocation; on a type
/// the reader skips, it is streamed past (and here found truncated).
#[test]
fn huge_record_size_is_refused_without_allocating() {
    let mut huge = b"SSL_LOG_FILE\0\0\0\x01".to_vec();
    huge.extend_from_slice(&0i64.to_be_bytes());
    huge.extend_from_slice(&4i32.to_be_bytes());
    huge.extend_from_slice(&i32::MAX.to_be_bytes());
    assert!(matches!(
        read_all(&huge, 1 << 20),
        Err(ProtocolError::RecordTooLarge { size: 2_147_483_647, max: 1_048_576, .. })
    ));
    huge[24..28].copy_from_slice(&42i32.to_be_bytes());
    assert!(matches!(
        read_all(&huge, 1 << 20),
        Err(ProtocolError::Truncated { needed: 2_147_483_647, .. })
    ));
}

/// A gzip stream that is corrupt in the middle is an I/O error, not a panic.
#[test]
fn corrupt_gzip_is_an_io_error() {
    let mut writer = LogWriter::new_gzip(Vec::new()).unwrap();
    for i in 0..50 {
        writer.write_vision(i, &sample_wrapper()).unwrap();
    }
    let mut bytes = writer.finish().unwrap();
    let mid = bytes.len() / 2;
    for b in &mut bytes[mid..mid + 16] {
        *b ^= 0x5a;
    }
    let result = read_all(&bytes, 1 << 20);
    assert!(result.is_err(), "corruption went unnoticed: {result:?}");
    // The plain bytes of a well-formed gzip log decode to the same records as plain.
    let mut plain = Vec::new();
    flate2::read::GzDecoder::new(
        LogWriter::new_gzip(Vec::new()).unwrap().finish().unwrap().as_slice(),
    )
    .read_to_end(&mut plain)
    .unwrap();
    assert_eq!(plain, b"SSL_LOG_FILE\0\0\0\x01");
}

#[test]
fn bad_index_is_a_typed_error() {
    let mut bytes = log_bytes();
    let n = bytes.len();
    bytes[n - 1] = b'X'; // INDEXEX
    assert!(matches!(read_all(&bytes, 1 << 20), Err(ProtocolError::BadIndex { .. })));
}
