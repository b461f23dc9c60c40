//! The pre-decode element walk: its counts equal what prost decodes, malformed wire is
//! refused without panic, every recorded packet is within the limits, and inputs over a
//! limit are refused before decoding.

use proptest::collection::vec;
use proptest::prelude::*;
use prost::Message;
use smallsize_protocol::wire::{
    self, GameEvent, GameEventProposalGroup, Referee, SslDetectionBall, SslDetectionFrame,
    SslDetectionRobot, SslFieldCircularArc, SslFieldLineSegment, SslGeometryCameraCalibration,
    SslGeometryData, SslWrapperPacket, TrackedBall, TrackedFrame, TrackedRobot,
    TrackerWrapperPacket, game_event,
};
use smallsize_protocol::{
    LogMessage, LogReader, ProtocolError, Repeated, count_elements, decode, decode_referee,
    decode_wrapper, max_element_heap,
};

const LOG: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../data/robocin-lab-2023-03-01.log.gz");

fn len(n: usize) -> u32 {
    u32::try_from(n).unwrap()
}

/// Game events, nested through `MultipleFouls` up to `depth` levels.
fn game_event(depth: u32) -> BoxedStrategy<GameEvent> {
    let leaf = (vec("[a-z]{0,3}", 0..4), any::<bool>())
        .prop_map(|(origin, with_id)| GameEvent {
            origin,
            id: with_id.then(|| "e".to_string()),
            ..Default::default()
        })
        .boxed();
    if depth == 0 {
        return leaf;
    }
    prop_oneof![
        leaf,
        (vec(game_event(depth - 1), 0..4), vec("[a-z]{0,3}", 0..3)).prop_map(|(caused, origin)| {
            GameEvent {
                origin,
                event: Some(game_event::Event::MultipleFouls(game_event::MultipleFouls {
                    by_team: 1,
                    caused_game_events: caused,
                })),
                ..Default::default()
            }
        }),
    ]
    .boxed()
}

fn referee() -> impl Strategy<Value = Referee> {
    (
        vec(game_event(2), 0..6),
        vec(vec(game_event(1), 0..4), 0..4),
        vec(any::<u32>(), 0..5),
        vec(0u32..200, 0..5),
    )
        .prop_map(|(events, proposals, yellow_cards, blue_cards)| {
            let mut r = Referee { game_events: events, ..Default::default() };
            r.game_event_proposals = proposals
                .into_iter()
                .map(|game_events| GameEventProposalGroup { game_events, ..Default::default() })
                .collect();
            r.yellow.yellow_card_times = yellow_cards;
            r.blue.yellow_card_times = blue_cards;
            r
        })
}

fn all_events(events: &[GameEvent], total: &mut u32, origins: &mut u32) {
    for e in events {
        *total += 1;
        *origins += len(e.origin.len());
        if let Some(game_event::Event::MultipleFouls(f)) = &e.event {
            all_events(&f.caused_game_events, total, origins);
        }
    }
}

fn wrapper() -> impl Strategy<Value = SslWrapperPacket> {
    (0usize..5, 0usize..12, 0usize..12, proptest::option::of((0usize..20, 0usize..5, 0usize..9)))
        .prop_map(|(balls, yellow, blue, geometry)| SslWrapperPacket {
            source: None,
            detection: Some(SslDetectionFrame {
                balls: vec![SslDetectionBall { confidence: 0.5, ..Default::default() }; balls],
                robots_yellow: vec![SslDetectionRobot { x: 1.0, ..Default::default() }; yellow],
                robots_blue: vec![SslDetectionRobot::default(); blue],
                ..Default::default()
            }),
            geometry: geometry.map(|(lines, arcs, cams)| {
                let mut g = SslGeometryData {
                    calib: vec![SslGeometryCameraCalibration::default(); cams],
                    ..Default::default()
                };
                g.field.field_lines =
                    vec![SslFieldLineSegment { name: "line".into(), ..Default::default() }; lines];
                g.field.field_arcs = vec![SslFieldCircularArc::default(); arcs];
                g
            }),
        })
}

fn tracked() -> impl Strategy<Value = TrackerWrapperPacket> {
    (0usize..5, 0usize..40, vec(0i32..4, 0..5)).prop_map(|(balls, robots, capabilities)| {
        TrackerWrapperPacket {
            uuid: "u".into(),
            source_name: None,
            tracked_frame: Some(TrackedFrame {
                balls: vec![TrackedBall::default(); balls],
                robots: vec![TrackedRobot::default(); robots],
                capabilities,
                ..Default::default()
            }),
        }
    })
}

/// `a` and `b` encoded one after the other: protobuf merges them (repeated fields append).
fn concat(a: &impl Message, b: &impl Message) -> Vec<u8> {
    let mut bytes = a.encode_to_vec();
    bytes.extend(b.encode_to_vec());
    bytes
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn referee_counts_equal_decoded_lengths(a in referee(), b in referee(), merge: bool) {
        let bytes = if merge { concat(&a, &b) } else { a.encode_to_vec() };
        let counts = count_elements::<Referee>(&bytes).unwrap();
        let decoded = Referee::decode(bytes.as_slice()).unwrap();
        let (mut events, mut origins) = (0, 0);
        all_events(&decoded.game_events, &mut events, &mut origins);
        for group in &decoded.game_event_proposals {
            all_events(&group.game_events, &mut events, &mut origins);
        }
        prop_assert_eq!(counts.get(Repeated::GameEvents), events);
        prop_assert_eq!(counts.get(Repeated::GameEventOrigins), origins);
        prop_assert_eq!(
            counts.get(Repeated::GameEventProposals),
            len(decoded.game_event_proposals.len())
        );
        prop_assert_eq!(
            counts.get(Repeated::YellowCardTimes),
            len(decoded.yellow.yellow_card_times.len() + decoded.blue.yellow_card_times.len())
        );
    }

    #[test]
    fn vision_counts_equal_decoded_lengths(a in wrapper(), b in wrapper(), merge: bool) {
        let bytes = if merge { concat(&a, &b) } else { a.encode_to_vec() };
        let counts = count_elements::<SslWrapperPacket>(&bytes).unwrap();
        let decoded = SslWrapperPacket::decode(bytes.as_slice()).unwrap();
        let d = decoded.detection.unwrap();
        prop_assert_eq!(counts.get(Repeated::DetectionBalls), len(d.balls.len()));
        prop_assert_eq!(counts.get(Repeated::RobotsYellow), len(d.robots_yellow.len()));
        prop_assert_eq!(counts.get(Repeated::RobotsBlue), len(d.robots_blue.len()));
        let g = decoded.geometry.unwrap_or_default();
        prop_assert_eq!(counts.get(Repeated::FieldLines), len(g.field.field_lines.len()));
        prop_assert_eq!(counts.get(Repeated::FieldArcs), len(g.field.field_arcs.len()));
        prop_assert_eq!(counts.get(Repeated::CameraCalibrations), len(g.calib.len()));
    }

    #[test]
    fn tracked_counts_equal_decoded_lengths(a in tracked(), b in tracked(), merge: bool) {
        let bytes = if merge { concat(&a, &b) } else { a.encode_to_vec() };
        let counts = count_elements::<TrackerWrapperPacket>(&bytes).unwrap();
        let f = TrackerWrapperPacket::decode(bytes.as_slice()).unwrap().tracked_frame.unwrap();
        prop_assert_eq!(counts.get(Repeated::TrackedBalls), len(f.balls.len()));
        prop_assert_eq!(counts.get(Repeated::TrackedRobots), len(f.robots.len()));
        prop_assert_eq!(counts.get(Repeated::TrackerCapabilities), len(f.capabilities.len()));
    }

    /// Whatever the bytes, the walk returns; when it calls them malformed, prost refuses
    /// them too, and a decode never holds more elements than a limit.
    #[test]
    fn arbitrary_bytes_never_panic_the_walk(bytes in vec(any::<u8>(), 0..512)) {
        match count_elements::<Referee>(&bytes) {
            Err(ProtocolError::MalformedWire { .. }) => {
                prop_assert!(Referee::decode(bytes.as_slice()).is_err());
            }
            Err(e) => prop_assert!(false, "unexpected {e}"),
            Ok(_) => {}
        }
        let _ = count_elements::<SslWrapperPacket>(&bytes);
        if let Ok(r) = decode_referee(&bytes) {
            prop_assert!(r.game_events.len() as u32 <= Repeated::GameEvents.limit());
        }
    }
}

#[test]
fn malformed_wire_is_refused() {
    let cases: [(&[u8], &str); 6] = [
        // Field 16 (game events), length-delimited, a varint that never ends.
        (&[0x82, 0x01, 0xff, 0xff, 0xff], "truncated varint"),
        // Eleven continuation bytes: longer than any 64-bit varint.
        (
            &[0x08, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x01],
            "varint overflows 64 bits",
        ),
        // Game events claiming 100 bytes with 2 present.
        (&[0x82, 0x01, 100, 0x00, 0x00], "length beyond the buffer"),
        // A fixed64 with 3 bytes.
        (&[0x09, 1, 2, 3], "truncated fixed-size value"),
        // Wire type 7 does not exist.
        (&[0x0f], "invalid wire type"),
        // Field number 0.
        (&[0x00, 0x00], "field number 0"),
    ];
    for (bytes, reason) in cases {
        let err = count_elements::<Referee>(bytes).unwrap_err();
        assert!(
            matches!(err, ProtocolError::MalformedWire { reason: r, .. } if r == reason),
            "{bytes:?}: {err}"
        );
        // The decoder refuses them with prost's own error.
        assert!(matches!(decode_referee(bytes), Err(ProtocolError::Decode { .. })), "{bytes:?}");
    }
    // A truncated length inside a nested game event is found at its offset.
    let mut inner = GameEvent { origin: vec!["GC".into()], ..Default::default() }.encode_to_vec();
    inner.truncate(inner.len() - 1);
    let mut bytes = vec![0x82, 0x01, u8::try_from(inner.len()).unwrap()];
    bytes.extend(&inner);
    assert!(matches!(
        count_elements::<Referee>(&bytes),
        Err(ProtocolError::MalformedWire { offset: 5, reason: "length beyond the buffer", .. })
    ));
    // Groups are skipped as prost skips them, unmatched ends refused.
    assert!(count_elements::<Referee>(&[0xab, 0x02, 0x08, 0x01, 0xac, 0x02]).is_ok());
    assert!(count_elements::<Referee>(&[0xab, 0x02, 0xb4, 0x02]).is_err());
    assert!(count_elements::<Referee>(&[0x0c]).is_err());
    // Nesting deeper than prost's limit of 100.
    let mut nested: Vec<u8> = Vec::new();
    for _ in 0..60 {
        // GameEvent { multiple_fouls (34) { caused_game_events (2) { nested } } }
        let mut caused = vec![0x12];
        varint(nested.len(), &mut caused);
        caused.extend(&nested);
        let mut event = vec![0x92, 0x02];
        varint(caused.len(), &mut event);
        event.extend(&caused);
        nested = event;
    }
    let mut referee = vec![0x82, 0x01];
    varint(nested.len(), &mut referee);
    referee.extend(&nested);
    assert!(matches!(
        count_elements::<Referee>(&referee),
        Err(ProtocolError::MalformedWire { reason: "nested too deep", .. })
    ));
    assert!(decode_referee(&referee).is_err());
}

fn varint(mut n: usize, out: &mut Vec<u8>) {
    while n >= 0x80 {
        out.push((n as u8) | 0x80);
        n >>= 7;
    }
    out.push(n as u8);
}

#[test]
fn one_element_over_a_limit_is_refused_and_the_limit_itself_accepted() {
    for extra in [0, 1] {
        let n = Repeated::RobotsBlue.limit() as usize + extra;
        let packet = SslWrapperPacket {
            source: None,
            detection: Some(SslDetectionFrame {
                robots_blue: vec![SslDetectionRobot::default(); n],
                ..Default::default()
            }),
            geometry: None,
        };
        let result = decode_wrapper(&packet.encode_to_vec());
        if extra == 0 {
            assert_eq!(result.unwrap().detection.unwrap().robots_blue.len(), n);
        } else {
            assert!(matches!(
                result,
                Err(ProtocolError::TooManyElements {
                    field: "SSL_DetectionFrame.robots_blue",
                    count: 33,
                    limit: 32
                })
            ));
        }
    }
    // Spread over top-level events and proposal groups, game events add up to one total.
    let mut spread = Referee { game_events: vec![GameEvent::default(); 20], ..Default::default() };
    spread.game_event_proposals = vec![
        GameEventProposalGroup {
            game_events: vec![GameEvent::default(); 13],
            ..Default::default()
        };
        1
    ];
    assert!(matches!(
        decode::<Referee>(&spread.encode_to_vec()),
        Err(ProtocolError::TooManyElements { field: "GameEvent (all)", count: 33, .. })
    ));
    spread.game_event_proposals[0].game_events.pop();
    assert!(decode::<Referee>(&spread.encode_to_vec()).is_ok());
    // Packed card times count one element per varint.
    let mut r = Referee::default();
    r.yellow.yellow_card_times = vec![300; 65];
    assert!(matches!(
        decode::<Referee>(&r.encode_to_vec()),
        Err(ProtocolError::TooManyElements { count: 65, limit: 64, .. })
    ));
}

#[test]
fn a_singular_string_or_message_sent_twice_is_refused() {
    // Two referee messages one after the other: protobuf merges them, prost would regrow
    // the status message's buffer; the walk refuses the second `yellow` (field 7).
    let r = Referee { status_message: Some("x".repeat(100)), ..Default::default() };
    let bytes = concat(&r, &r);
    assert!(matches!(
        decode_referee(&bytes),
        Err(ProtocolError::DuplicateField { message: "Referee", field: 7, .. })
    ));
    // A string twice in one message, even in a nested element.
    let mut line = SslFieldLineSegment { name: "a".into(), ..Default::default() }.encode_to_vec();
    line.extend(SslFieldLineSegment { name: "bb".into(), ..Default::default() }.encode_to_vec());
    let mut field_size = vec![0x32];
    varint(line.len(), &mut field_size);
    field_size.extend(&line);
    let mut geometry = vec![0x0a];
    varint(field_size.len(), &mut geometry);
    geometry.extend(&field_size);
    let mut wrapper = vec![0x12];
    varint(geometry.len(), &mut wrapper);
    wrapper.extend(&geometry);
    assert!(SslWrapperPacket::decode(wrapper.as_slice()).is_ok(), "legal protobuf");
    assert!(matches!(
        decode_wrapper(&wrapper),
        Err(ProtocolError::DuplicateField { message: "SSL_WrapperPacket", field: 1, .. })
    ));
    // Counting alone does not refuse it.
    assert_eq!(count_elements::<SslWrapperPacket>(&wrapper).unwrap().get(Repeated::FieldLines), 1);
}

#[test]
fn the_limits_bound_element_heap_to_a_small_constant() {
    // What max_element_heap adds up, printed for RELIABILITY.md.
    for f in Repeated::ALL {
        eprintln!("{:40} limit {:4} × {:4} B", f.name(), f.limit(), f.element_bytes());
        assert!(f.limit().is_power_of_two(), "{}", f.name());
    }
    let bounds = [
        ("SSL_WrapperPacket", max_element_heap::<SslWrapperPacket>()),
        ("TrackerWrapperPacket", max_element_heap::<TrackerWrapperPacket>()),
        ("Referee", max_element_heap::<Referee>()),
        ("RobotControlResponse", max_element_heap::<wire::RobotControlResponse>()),
        ("SimulatorResponse", max_element_heap::<wire::SimulatorResponse>()),
        ("RobotControl", max_element_heap::<wire::RobotControl>()),
        ("SimulatorCommand", max_element_heap::<wire::SimulatorCommand>()),
        ("grSim_Packet", max_element_heap::<wire::GrSimPacket>()),
        ("SimulationSyncRequest", max_element_heap::<wire::SimulationSyncRequest>()),
        ("SimulationSyncResponse", max_element_heap::<wire::SimulationSyncResponse>()),
    ];
    for (name, bytes) in bounds {
        eprintln!("{name:22} element heap at most {bytes} B");
        // The datagram decoders the binary listens with stay within 32 KiB; the
        // synchronous simulation's multi-camera response within 64 KiB.
        let most = if name == "SimulationSyncResponse" { 64 << 10 } else { 32 << 10 };
        assert!(bytes > 0 && bytes <= most, "{name}: {bytes}");
    }
    // The referee's reaches every game-event field.
    let events = Repeated::GameEvents;
    assert!(max_element_heap::<Referee>() >= 4 * events.limit() as usize * events.element_bytes());
}

#[test]
fn every_recorded_packet_is_within_the_limits() {
    let file = std::fs::File::open(LOG).expect("the shared recording is present");
    let mut reader = LogReader::new(file).unwrap();
    let mut most = [0u32; Repeated::ALL.len()];
    let mut packets = 0;
    while let Some(record) = reader.next_record().unwrap() {
        let counts = match record.message_type.id() {
            3 => count_elements::<Referee>(&record.payload).unwrap(),
            4 => count_elements::<SslWrapperPacket>(&record.payload).unwrap(),
            5 => count_elements::<TrackerWrapperPacket>(&record.payload).unwrap(),
            _ => continue,
        };
        packets += 1;
        for (i, f) in Repeated::ALL.into_iter().enumerate() {
            most[i] = most[i].max(counts.get(f));
        }
    }
    assert!(packets > 1000, "{packets}");
    for (i, f) in Repeated::ALL.into_iter().enumerate() {
        eprintln!("{:40} most {:3} of limit {}", f.name(), most[i], f.limit());
        assert!(most[i] <= f.limit(), "{}", f.name());
    }
    // And the reader (which decodes through the walk) accepts every record.
    let file = std::fs::File::open(LOG).unwrap();
    let mut decoded = 0;
    for message in LogReader::new(file).unwrap().messages() {
        assert!(matches!(
            message.unwrap().message,
            LogMessage::Vision(_) | LogMessage::Referee(_) | LogMessage::Tracked(_)
        ));
        decoded += 1;
    }
    assert_eq!(decoded, packets);
}
