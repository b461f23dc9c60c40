//! Every decoder the binary exposes to the network or to files, fed 10⁵ random and
//! mutated inputs each: SSL-Vision, tracked vision, referee, simulator feedback, the
//! official log file and the 31-byte radio frame. None may panic; the log reader must
//! stop (with a record or an error) within a bounded number of calls.
//!
//! The mutated inputs start from real bytes: the messages of the recorded RobôCIn log
//! (`data/`), and messages our own encoders write. Crafted floods add the
//! worst cases random bytes rarely reach: a 64 KiB datagram that is nothing but empty
//! repeated sub-messages or zero varints, at every field path up to two deep (fields
//! 1–20) and three deep (fields 1–5).
//!
//! **Allocation.** This test binary counts every heap byte with `allocation-counter`
//! (a per-thread counting global allocator; the `unsafe` is in that crate, ours stays
//! `unsafe`-free). Each decode is measured alone, and its peak live bytes are checked:
//! a datagram decoder may hold at most the largest datagram (64 KiB, its strings) plus
//! the element `Vec`s its limits allow (`max_element_heap`, checked before decoding) plus
//! [`FIXED_BYTES`]; the log reader holds at most its configured record cap plus its
//! fixed buffers, whatever sizes the record headers claim. The measured
//! figures go to `target/reliability/decoders.json` for RELIABILITY.md.

use std::io::Cursor;
use std::sync::Mutex;

use prost::Message;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use smallsize_board::{FrameReceiver, RadioFrame, Telemetry};
use smallsize_protocol::wire::{
    RobotControlResponse, SimulatorResponse, SslWrapperPacket, TrackerWrapperPacket,
};
use smallsize_protocol::{
    Bounded, LogReader, LogReaderSettings, LogWriter, MessageType, ProtocolError, decode,
    max_element_heap, wire,
};

/// Inputs per decoder.
const INPUTS: usize = 100_000;
/// The largest UDP datagram: nothing on the network is longer.
const DATAGRAM: usize = 65_536;
/// Heap bytes any decode may hold besides its datagram's worth and its element `Vec`s:
/// prost's boxed `DecodeError` with its field stack (200 bytes measured for a 1-byte
/// input), and the 8-byte minimum capacity of short strings (a 1-byte string costs 3 wire
/// bytes and holds 8; the strings of counted elements at their limits).
const FIXED_BYTES: u64 = 4096;
/// Fixed buffers of a log reader beyond the record it holds: two 8 KiB `BufReader`s and
/// the gzip decoder's window and state.
const LOG_READER_OVERHEAD: u64 = 128 << 10;

const RECORDING: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/robocin-lab-2023-03-01.log.gz");

#[path = "support/reliability.rs"]
mod reliability;

/// Serialises the updates of `target/reliability/decoders.json`.
static FIGURES: Mutex<()> = Mutex::new(());

/// Records the measured `figures` of decoder `name` in `target/reliability/decoders.json`
/// (merged with what other tests, or earlier runs, wrote there), and checks RELIABILITY.md's
/// row `name` against `figures["row"]`.
fn report(name: &str, figures: serde_json::Value) {
    let _guard = FIGURES.lock().unwrap_or_else(|e| e.into_inner());
    let path = reliability::figures_dir().join("decoders.json");
    let mut all: serde_json::Map<String, serde_json::Value> =
        std::fs::read(&path).ok().and_then(|b| serde_json::from_slice(&b).ok()).unwrap_or_default();
    all.insert(name.to_string(), figures.clone());
    reliability::write_figures("decoders.json", &serde_json::Value::Object(all));
    let row: Vec<String> = figures["row"]
        .as_array()
        .expect("a row")
        .iter()
        .map(|c| c.as_str().expect("cells are text").to_string())
        .collect();
    reliability::check_row(name, &row);
}

/// Runs `f` alone on this thread's counter and returns its result and the peak heap bytes
/// it held at once.
fn peak<T>(f: impl FnOnce() -> T) -> (T, u64) {
    let mut out = None;
    let info = allocation_counter::measure(|| out = Some(f()));
    (out.expect("the closure ran"), info.bytes_max)
}

/// The first vision and referee payloads of the recording.
fn recorded_payloads() -> (Vec<Vec<u8>>, Vec<Vec<u8>>) {
    let file = std::fs::File::open(RECORDING).expect("the shared recording is present");
    let mut reader = LogReader::new(file).unwrap();
    let (mut vision, mut referee) = (Vec::new(), Vec::new());
    while let Some(record) = reader.next_record().unwrap() {
        match record.message_type.id() {
            4 if vision.len() < 40 => vision.push(record.payload),
            3 if referee.len() < 10 => referee.push(record.payload),
            _ => {}
        }
        if vision.len() >= 40 && referee.len() >= 10 {
            break;
        }
    }
    assert!(vision.len() >= 40 && referee.len() >= 10, "the recording has both kinds");
    (vision, referee)
}

/// One random input: pure noise, or a seed with a few mutations (bit flips, byte
/// overwrites, insertions of runs such as 0xFF varint prefixes, deletions, truncation).
fn attack(rng: &mut Pcg64Mcg, seeds: &[Vec<u8>], max_len: usize) -> Vec<u8> {
    if seeds.is_empty() || rng.random_bool(0.2) {
        let len = rng.random_range(0..=max_len.min(2048));
        return (0..len).map(|_| rng.random()).collect();
    }
    let mut bytes = seeds[rng.random_range(0..seeds.len())].clone();
    for _ in 0..rng.random_range(1..=8) {
        let len = bytes.len();
        match rng.random_range(0..5) {
            0 if len > 0 => {
                let i = rng.random_range(0..len);
                bytes[i] ^= 1 << rng.random_range(0..8);
            }
            1 if len > 0 => {
                let i = rng.random_range(0..len);
                bytes[i] = rng.random();
            }
            2 => {
                let i = rng.random_range(0..=len);
                let fill: u8 = if rng.random_bool(0.5) { 0xFF } else { rng.random() };
                let run = rng.random_range(1..=12);
                bytes.splice(i..i, std::iter::repeat_n(fill, run));
            }
            3 if len > 0 => {
                let i = rng.random_range(0..len);
                let j = rng.random_range(i..=len.min(i + 16));
                bytes.drain(i..j);
            }
            _ => bytes.truncate(rng.random_range(0..=len)),
        }
    }
    bytes.truncate(max_len);
    bytes
}

fn varint(mut v: u64, out: &mut Vec<u8>) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

fn tag(field: u32, wire_type: u32, out: &mut Vec<u8>) {
    varint(u64::from(field << 3 | wire_type), out);
}

/// Wraps `inner` as length-delimited field `field`.
fn wrapped(field: u32, inner: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(inner.len() + 8);
    tag(field, 2, &mut out);
    varint(inner.len() as u64, &mut out);
    out.extend_from_slice(inner);
    out
}

/// Datagrams of at most 64 KiB that are one repeated element as many times as fits,
/// under every path of length-delimited fields up to two deep (fields 1–20) and three
/// deep (fields 1–5), of every element field 1–20: empty sub-messages,
/// zero varints, and one packed run of zeros. These are the cheapest wire bytes per
/// decoded element, so they bound what random inputs can reach.
fn floods() -> Vec<Vec<u8>> {
    let mut paths: Vec<Vec<u32>> = vec![vec![]];
    for a in 1..=20 {
        paths.push(vec![a]);
        for b in 1..=20 {
            paths.push(vec![a, b]);
            if a <= 5 && b <= 5 {
                for c in 1..=5 {
                    paths.push(vec![a, b, c]);
                }
            }
        }
    }
    let mut out = Vec::new();
    for path in &paths {
        let room = DATAGRAM - 4 * path.len() - 8;
        for element in 1..=20 {
            let mut empty_messages = Vec::new();
            let mut zero_varints = Vec::new();
            while empty_messages.len() + 3 <= room {
                tag(element, 2, &mut empty_messages);
                empty_messages.push(0);
            }
            while zero_varints.len() + 3 <= room {
                tag(element, 0, &mut zero_varints);
                zero_varints.push(0);
            }
            let packed = wrapped(element, &vec![0u8; room - 8]);
            for mut bytes in [empty_messages, zero_varints, packed] {
                for &field in path.iter().rev() {
                    bytes = wrapped(field, &bytes);
                }
                assert!(bytes.len() <= DATAGRAM);
                out.push(bytes);
            }
        }
    }
    out
}

/// Pads `message` towards 64 KiB with `text` set to a string of the rest.
fn pad_to_datagram<M: Message>(message: &mut M, text: impl Fn(&mut M) -> &mut String) {
    let room = DATAGRAM - message.encoded_len() - 8;
    *text(message) = "x".repeat(room);
    assert!(message.encoded_len() <= DATAGRAM);
}

/// Accepted datagrams at the worst the limits allow: every counted field of the decoder
/// at its limit (game events nested so each `MultipleFouls` holds a `Vec` of its own),
/// the rest of the 64 KiB one long string. They must decode, and within the bound.
fn at_the_limits() -> (Vec<u8>, Vec<u8>) {
    use smallsize_protocol::Repeated;
    use wire::{
        GameEvent, SslDetectionBall, SslDetectionFrame, SslDetectionRobot, SslFieldCircularArc,
        SslFieldLineSegment, SslGeometryCameraCalibration, SslGeometryData, game_event,
    };
    let n = |f: Repeated| f.limit() as usize;
    let mut geometry = SslGeometryData {
        calib: vec![SslGeometryCameraCalibration::default(); n(Repeated::CameraCalibrations)],
        ..Default::default()
    };
    geometry.field.field_lines = vec![SslFieldLineSegment::default(); n(Repeated::FieldLines)];
    geometry.field.field_arcs = vec![SslFieldCircularArc::default(); n(Repeated::FieldArcs)];
    let mut vision = SslWrapperPacket {
        source: None,
        detection: Some(SslDetectionFrame {
            balls: vec![SslDetectionBall::default(); n(Repeated::DetectionBalls)],
            robots_yellow: vec![SslDetectionRobot::default(); n(Repeated::RobotsYellow)],
            robots_blue: vec![SslDetectionRobot::default(); n(Repeated::RobotsBlue)],
            ..Default::default()
        }),
        geometry: Some(geometry),
    };
    pad_to_datagram(&mut vision, |v| {
        &mut v.geometry.as_mut().expect("geometry").field.field_lines[0].name
    });
    // 32 game events: 16 that each hold one caused event (16 `Vec`s of one element).
    let leaf = GameEvent { origin: vec!["a".into(); 4], ..Default::default() };
    let fouls = GameEvent {
        origin: vec!["b".into(); 4],
        event: Some(game_event::Event::MultipleFouls(game_event::MultipleFouls {
            by_team: 1,
            caused_game_events: vec![leaf],
        })),
        ..Default::default()
    };
    let mut referee = wire::Referee {
        game_events: vec![fouls; n(Repeated::GameEvents) / 2],
        ..Default::default()
    };
    referee.yellow.yellow_card_times = vec![1; n(Repeated::YellowCardTimes)];
    pad_to_datagram(&mut referee, |r| r.status_message.get_or_insert_default());
    assert!(decode::<SslWrapperPacket>(&vision.encode_to_vec()).is_ok());
    assert!(decode::<wire::Referee>(&referee.encode_to_vec()).is_ok());
    (vision.encode_to_vec(), referee.encode_to_vec())
}

/// A datagram that sends string field `field` (under the length-delimited `path`) twice,
/// the second one byte longer, filling 64 KiB: protobuf keeps the last, and prost would
/// grow the first one's buffer to twice its size while holding it (96 KiB from 64 KiB of
/// wire). The walk refuses a singular field sent twice, so it must be refused.
fn regrown_string(path: &[u32], field: u32) -> Vec<u8> {
    let half = (DATAGRAM - 8 * path.len() - 16) / 2;
    let mut inner = Vec::new();
    for len in [half - 1, half] {
        tag(field, 2, &mut inner);
        varint(len as u64, &mut inner);
        inner.extend(std::iter::repeat_n(b'x', len));
    }
    for &f in path.iter().rev() {
        inner = wrapped(f, &inner);
    }
    assert!(inner.len() <= DATAGRAM, "{}", inner.len());
    inner
}

/// What hammering one decoder found.
#[derive(Debug, Default)]
struct Tally {
    /// Peak heap bytes allowed for any input: [`DATAGRAM`] + the decoder's
    /// `max_element_heap` + [`FIXED_BYTES`].
    bound: u64,
    inputs: usize,
    accepted: usize,
    /// Largest peak heap bytes of one decode.
    peak_bytes: u64,
    /// Largest peak per input byte.
    peak_per_byte: f64,
}

impl Tally {
    fn add(&mut self, len: usize, accepted: bool, peak: u64) {
        self.inputs += 1;
        self.accepted += usize::from(accepted);
        self.peak_bytes = self.peak_bytes.max(peak);
        if len >= 1024 {
            self.peak_per_byte = self.peak_per_byte.max(peak as f64 / len as f64);
        }
        assert!(
            peak <= self.bound,
            "a {len}-byte datagram held {peak} heap bytes, over the bound of {}",
            self.bound
        );
    }

    fn json(&self) -> serde_json::Value {
        let bound = self.bound;
        serde_json::json!({
            "row": [
                self.inputs.to_string(),
                self.accepted.to_string(),
                self.peak_bytes.to_string(),
                format!("{:.2}", self.peak_per_byte),
                bound.to_string(),
            ],
            "inputs": self.inputs,
            "accepted": self.accepted,
            "peak_bytes": self.peak_bytes,
            "peak_per_input_byte": (self.peak_per_byte * 100.0).round() / 100.0,
            "bound_bytes": bound,
        })
    }
}

/// Decodes `INPUTS` attacks, every flood and the `crafted` inputs as `M`, each under the
/// allocation counter; decoded messages are encoded again (they must stay encodable).
fn hammer<M: Bounded>(seed: u64, seeds: &[Vec<u8>], crafted: &[Vec<u8>]) -> Tally {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let bound = DATAGRAM as u64 + max_element_heap::<M>() as u64 + FIXED_BYTES;
    let mut tally = Tally { bound, ..Tally::default() };
    let inputs = (0..INPUTS)
        .map(|_| attack(&mut rng, seeds, DATAGRAM))
        .chain(floods())
        .chain(crafted.iter().cloned());
    for input in inputs {
        // The decode alone is measured (its result is dropped inside); re-encoding a
        // decoded message would hold a second datagram's worth.
        let (accepted, bytes) = peak(|| decode::<M>(&input).is_ok());
        if accepted {
            let message = decode::<M>(&input).expect("decoded once");
            drop(message.encode_to_vec());
        }
        tally.add(input.len(), accepted, bytes);
    }
    assert!(tally.peak_bytes <= bound);
    tally
}

#[test]
fn the_allocation_counter_sees_this_threads_heap() {
    // Without this the bounds below would hold trivially.
    let (_, bytes) = peak(|| std::hint::black_box(vec![1u8; 100_000]));
    assert!((100_000..110_000).contains(&bytes), "counted {bytes}");
    let (_, none) = peak(|| std::hint::black_box(3u64.pow(2)));
    assert_eq!(none, 0);
}

#[test]
fn vision_decoder_survives_random_and_mutated_datagrams() {
    let (vision, _) = recorded_payloads();
    // The unmutated seeds decode: the attack starts from valid packets.
    assert!(vision.iter().all(|v| decode::<SslWrapperPacket>(v).is_ok()));
    let tally =
        hammer::<SslWrapperPacket>(1, &vision, &[at_the_limits().0, regrown_string(&[2, 1, 6], 1)]);
    assert!(tally.accepted < tally.inputs, "some attacks must be refused");
    // The SI conversion never panics either, and loses no detection without saying so:
    // every wire robot and ball is either in the frame or in its refused list.
    let mut rng = Pcg64Mcg::seed_from_u64(10);
    let (mut frames, mut refused) = (0, 0);
    for _ in 0..INPUTS / 10 {
        let Ok(packet) = decode::<SslWrapperPacket>(&attack(&mut rng, &vision, DATAGRAM)) else {
            continue;
        };
        let Some(d) = &packet.detection else { continue };
        if let Ok(c) = smallsize_protocol::vision_frame_from_wire(d) {
            let on_wire = d.robots_yellow.len() + d.robots_blue.len() + d.balls.len();
            assert_eq!(c.frame.robots.len() + c.frame.balls.len() + c.refused.len(), on_wire);
            frames += 1;
            refused += c.refused.len();
        }
    }
    eprintln!("vision: {frames} mutated detection frames converted, {refused} detections refused");
    assert!(frames > 0, "no mutated detection frame converted: the check shows nothing");
    report("vision", tally.json());
}

#[test]
fn referee_decoder_survives_random_and_mutated_datagrams() {
    let (_, referee) = recorded_payloads();
    assert!(referee.iter().all(|r| decode::<wire::Referee>(r).is_ok()));
    let tally = hammer::<wire::Referee>(2, &referee, &[at_the_limits().1, regrown_string(&[], 20)]);
    assert!(tally.accepted < tally.inputs);
    // The SI conversion never panics either, whatever decoded.
    let mut rng = Pcg64Mcg::seed_from_u64(20);
    for _ in 0..INPUTS / 10 {
        if let Ok(r) = decode::<wire::Referee>(&attack(&mut rng, &referee, DATAGRAM)) {
            let _ = smallsize_protocol::referee_from_wire(&r);
        }
    }
    report("referee", tally.json());
}

#[test]
fn tracked_vision_decoder_survives_random_and_mutated_datagrams() {
    let tracked = TrackerWrapperPacket {
        uuid: "tracker".into(),
        source_name: Some("smallsize".into()),
        tracked_frame: None,
    };
    let seeds = vec![tracked.encode_to_vec()];
    let tally = hammer::<TrackerWrapperPacket>(3, &seeds, &[regrown_string(&[], 1)]);
    assert!(tally.accepted < tally.inputs);
    report("tracked_vision", tally.json());
}

#[test]
fn simulator_feedback_decoders_survive_random_and_mutated_datagrams() {
    let seeds = vec![
        RobotControlResponse::default().encode_to_vec(),
        SimulatorResponse::default().encode_to_vec(),
    ];
    report(
        "robot_control_response",
        hammer::<RobotControlResponse>(4, &seeds, &[regrown_string(&[1], 1)]).json(),
    );
    report(
        "simulator_response",
        hammer::<SimulatorResponse>(5, &seeds, &[regrown_string(&[1], 3)]).json(),
    );
}

/// A small valid log, plain and gzip.
fn seed_logs() -> Vec<Vec<u8>> {
    let (vision, referee) = recorded_payloads();
    let mut plain = LogWriter::new(Vec::new()).unwrap();
    let mut gzip = LogWriter::new_gzip(Vec::new()).unwrap();
    for (i, payload) in vision.iter().take(4).chain(referee.iter().take(2)).enumerate() {
        let kind = if i < 4 { MessageType::from_id(4) } else { MessageType::from_id(3) };
        plain.write_record(i as i64 * 1_000_000, kind, payload).unwrap();
        gzip.write_record(i as i64 * 1_000_000, kind, payload).unwrap();
    }
    vec![plain.finish().unwrap(), gzip.finish().unwrap()]
}

/// Opens `input` with `settings` and reads every record; returns the records read, the
/// first error and the peak heap bytes of the whole reader's life.
fn read_all(input: &[u8], settings: LogReaderSettings) -> (usize, Option<ProtocolError>, u64) {
    let bound = input.len() + 2;
    let ((records, error), bytes) = peak(|| {
        let mut reader = match LogReader::with_settings(Cursor::new(input), settings) {
            Ok(r) => r,
            Err(e) => return (0, Some(e)),
        };
        // Each call consumes at least one record header, so a file ends within its length.
        let mut records = 0;
        loop {
            match reader.next_record() {
                Ok(Some(record)) => {
                    assert!(
                        record.payload.len() <= settings.max_record_bytes as usize,
                        "a record beyond the cap was held"
                    );
                    records += 1;
                    assert!(records <= bound, "the reader did not make progress");
                }
                Ok(None) => return (records, None),
                Err(e) => return (records, Some(e)),
            }
        }
    });
    assert!(
        bytes <= u64::from(settings.max_record_bytes) + LOG_READER_OVERHEAD,
        "the reader held {bytes} bytes with a cap of {}",
        settings.max_record_bytes
    );
    (records, error, bytes)
}

#[test]
fn log_reader_survives_random_and_mutated_files_within_its_record_cap() {
    let seeds = seed_logs();
    let settings = LogReaderSettings { max_record_bytes: 4096 };
    let mut rng = Pcg64Mcg::seed_from_u64(6);
    let (mut records, mut peak_bytes) = (0usize, 0u64);
    for _ in 0..INPUTS {
        let input = attack(&mut rng, &seeds, 1 << 16);
        let (n, _, bytes) = read_all(&input, settings);
        records += n;
        peak_bytes = peak_bytes.max(bytes);
    }
    assert!(records > 0, "mutated logs still yield some records");
    let bound = u64::from(settings.max_record_bytes) + LOG_READER_OVERHEAD;
    report(
        "log_file",
        serde_json::json!({
            "row": [
                INPUTS.to_string(),
                records.to_string(),
                peak_bytes.to_string(),
                "–".to_string(),
                bound.to_string(),
            ],
            "inputs": INPUTS,
            "records": records,
            "record_cap_bytes": settings.max_record_bytes,
            "peak_bytes": peak_bytes,
            "bound_bytes": u64::from(settings.max_record_bytes) + LOG_READER_OVERHEAD,
        }),
    );
}

/// A log whose single record of type `kind` claims `size` bytes and holds `present`.
fn claiming(kind: i32, size: i32, present: usize, gzip: bool) -> Vec<u8> {
    let mut bytes = b"SSL_LOG_FILE".to_vec();
    bytes.extend_from_slice(&1i32.to_be_bytes());
    bytes.extend_from_slice(&0i64.to_be_bytes());
    bytes.extend_from_slice(&kind.to_be_bytes());
    bytes.extend_from_slice(&size.to_be_bytes());
    bytes.extend(std::iter::repeat_n(0x5a, present));
    if gzip {
        use std::io::Write;
        let mut z = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        z.write_all(&bytes).unwrap();
        z.finish().unwrap()
    } else {
        bytes
    }
}

#[test]
fn a_record_claiming_2_gb_is_refused_without_allocating_it() {
    let two_gb = i32::MAX; // 2 GiB − 1, the largest size a record header can claim
    let (mut worst, mut claims) = (0, 0);
    for gzip in [false, true] {
        for cap in [4096, 1 << 20, smallsize_protocol::DEFAULT_MAX_RECORD_BYTES] {
            let settings = LogReaderSettings { max_record_bytes: cap };
            for kind in [3, 4, 5, 6] {
                // Decoded types: refused by the cap before anything is allocated.
                let (records, error, bytes) =
                    read_all(&claiming(kind, two_gb, 100, gzip), settings);
                claims += 1;
                assert_eq!(records, 0);
                assert!(
                    matches!(error, Some(ProtocolError::RecordTooLarge { max, .. }) if max == u64::from(cap)),
                    "type {kind}, cap {cap}: {error:?}"
                );
                assert!(bytes < LOG_READER_OVERHEAD, "type {kind}: {bytes} bytes held");
                worst = worst.max(bytes);
            }
            // A type the reader does not decode is skipped by streaming; the file ends first.
            let (_, error, bytes) = read_all(&claiming(1, two_gb, 100, gzip), settings);
            claims += 2; // this one, and the streamed skip below
            assert!(matches!(error, Some(ProtocolError::RecordTooLarge { .. })), "{error:?}");
            worst = worst.max(bytes);
            let mut reader =
                LogReader::with_settings(Cursor::new(claiming(1, two_gb, 100, gzip)), settings)
                    .unwrap();
            let (result, bytes) = peak(|| reader.next_message());
            assert!(matches!(result, Err(ProtocolError::Truncated { .. })), "{result:?}");
            assert!(bytes < LOG_READER_OVERHEAD, "skipping held {bytes} bytes");
            worst = worst.max(bytes);
            // A record of exactly the cap is read; one byte more is refused.
            let cap_i = i32::try_from(cap).unwrap();
            let (records, error, _) = read_all(&claiming(4, cap_i, cap as usize, gzip), settings);
            assert_eq!((records, error.is_none()), (1, true), "cap {cap}: {error:?}");
            let (records, error, _) =
                read_all(&claiming(4, cap_i + 1, cap as usize + 1, gzip), settings);
            assert_eq!(records, 0);
            assert!(matches!(error, Some(ProtocolError::RecordTooLarge { .. })), "{error:?}");
        }
    }
    report(
        "log_file_2gb_claim",
        serde_json::json!({
            "row": [claims.to_string(), "0".to_string(), worst.to_string(), "–".to_string(),
                    LOG_READER_OVERHEAD.to_string()],
            "peak_bytes": worst,
        }),
    );
}

#[test]
fn radio_decoders_survive_random_and_mutated_bytes() {
    let mut rng = Pcg64Mcg::seed_from_u64(7);
    let frame = RadioFrame::default().encode().to_vec();
    let seeds = vec![frame];
    let mut receiver = FrameReceiver::default();
    let (mut frames, mut peak_bytes) = (0, 0);
    for _ in 0..INPUTS {
        let input = attack(&mut rng, &seeds, 64);
        let (found, bytes) = peak(|| {
            if let Ok(f) = RadioFrame::decode(&input) {
                assert_eq!(RadioFrame::decode(&f.encode()), Ok(f), "accepted frames re-encode");
            }
            let _ = Telemetry::decode(&input);
            input.iter().filter(|&&byte| matches!(receiver.push(byte), Some(Ok(_)))).count()
        });
        frames += found;
        peak_bytes = peak_bytes.max(bytes);
    }
    assert!(frames > 0, "the receiver still finds intact frames in the stream");
    // The radio path is fixed-size arrays: it allocates nothing at all.
    assert_eq!(peak_bytes, 0, "the radio decoders allocated");
    report(
        "radio",
        serde_json::json!({
            "row": [INPUTS.to_string(), frames.to_string(), "0".to_string(), "–".to_string(),
                    "0".to_string()],
            "inputs": INPUTS,
            "frames": frames,
            "peak_bytes": 0,
        }),
    );
}
