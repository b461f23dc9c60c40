//! SSL wire formats and official log files: the one place where millimetres exist.
//!
//! Everything outside this crate sees SI values in the field frame: metres, seconds and
//! radians, with the origin at the centre of the field, `x` along the field's length as
//! SSL-Vision reports it, `y` to its left, and angles counter-clockwise from `+x`.
//!
//! - [`wire`]: prost messages byte-compatible with the official definitions (proto2, as
//!   published): SSL-Vision `SSL_WrapperPacket` (detection, geometry with lines, arcs,
//!   calibration and ball models), tracked vision `TrackerWrapperPacket`, the game
//!   controller's `Referee` with game events, the ssl-simulation-protocol (robot control
//!   with wheel/local/global moves, simulator control and config, feedback, errors,
//!   synchronous stepping) and the legacy `grSim_Packet`. [`decode`] decodes any of them;
//!   [`FILE_DESCRIPTOR_SET`] holds their schemas.
//! - Conversion, each in one tested function: [`vision_frame_from_wire`] /
//!   [`vision_frame_to_wire`] (mm ↔ m, heading wrapped to `(−π, π]`), [`CameraMerger`]
//!   (latest frame per camera, confidence-weighted merge), [`field_geometry_from_wire`] /
//!   [`field_geometry_to_wire`] (mm ↔ m, a [`VisionGeometry`] whose
//!   [`VisionGeometry::field_facts`] build a `smallsize_types::FieldGeometry`; the
//!   straight-kick ball model as a `smallsize_types::BallModel`), [`referee_from_wire`] /
//!   [`referee_to_wire`] (µs ↔ s, designated position mm ↔ m, the command and stage as
//!   `smallsize_types::RefereeCommand` and `smallsize_types::Stage` through
//!   [`command_from_wire`] / [`command_to_wire`] and [`stage_from_wire`] /
//!   [`stage_to_wire`]).
//! - The shared vocabulary (teams, commands, stages, ball model, angle wrapping) is
//!   `smallsize-types`'s; this crate converts it to and from the wire.
//! - Bad input is refused with a typed [`ProtocolError`], never a panic, and at the
//!   smallest level that holds it. A detection frame whose `t_capture` or `t_sent` is not
//!   finite is refused whole (`Err`); a single robot or ball with a non-finite coordinate,
//!   heading or confidence, a robot id above 15 or no id is refused alone: the frame
//!   converts with every other detection, and [`ConvertedFrame::refused`] lists each
//!   refused one with its [`Detection`] position on the wire and its error.
//! - Decoded size is bounded: [`decode`] (and [`decode_wrapper`], [`decode_referee`], the
//!   log reader) first walks the wire format without allocating ([`count_elements`]) and
//!   refuses a message holding more elements of a repeated field than its
//!   [`Repeated::limit`] (well above any legal packet) with
//!   [`ProtocolError::TooManyElements`], or a singular field sent twice with
//!   [`ProtocolError::DuplicateField`]; a decoded message then holds its strings plus at
//!   most [`max_element_heap`] bytes of `Vec`s (12 KiB for `SSL_WrapperPacket`, 31 KiB for
//!   `Referee`).
//! - Logs: [`LogReader`] and [`LogWriter`] stream `SSL_LOG_FILE` version 1, plain or
//!   gzip, with the optional trailing index, over a `Read`/`Write` the caller opens.
//!
//! Decoding, conversion and merging of division A detection frames, and the cost of the
//! element-count walk, are timed by `cargo bench -p smallsize-protocol --bench decode`
//! (baselines: copying the bytes and prost's decode alone); the last measured figures are
//! in the repository's `BENCHMARKS.md`.
//!
//! Units on the wire: SSL-Vision and the referee's designated position use millimetres
//! and seconds (`f64` Unix or camera time); the referee uses microseconds; tracked vision,
//! game events and the simulator protocols already use metres.
//!
//! ```
//! use smallsize_protocol::{
//!     BallObservation, RobotObservation, VisionFrame, decode_wrapper, encode_vision_frame,
//!     vision_frame_from_wire,
//! };
//! use smallsize_types::Team;
//! use nalgebra::Point2;
//!
//! let frame = VisionFrame {
//!     camera_id: 2,
//!     frame_number: 17,
//!     t_capture: 12.5,
//!     t_sent: 12.51,
//!     robots: vec![RobotObservation {
//!         team: Team::Yellow,
//!         id: 5,
//!         position: Point2::new(1.0, -0.5),
//!         orientation: 0.25,
//!         confidence: 0.9,
//!     }],
//!     balls: vec![BallObservation { position: Point2::new(1.98, 0.04), confidence: 0.8 }],
//! };
//! // What a simulator sends: millimetres on the wire.
//! let bytes = encode_vision_frame(&frame)?;
//! let packet = decode_wrapper(&bytes)?;
//! let detection = packet.detection.as_ref().expect("a detection frame");
//! assert_eq!(detection.robots_yellow[0].x, 1000.0);
//! // What the AI sees: metres again.
//! let back = vision_frame_from_wire(detection)?;
//! assert!(back.refused.is_empty(), "a clean frame refuses nothing");
//! assert!((back.frame.robots[0].position.y + 0.5).abs() < 1e-6);
//! # Ok::<(), smallsize_protocol::ProtocolError>(())
//! ```
#![warn(missing_docs)]

mod codec;
mod error;
mod frame;
mod geometry;
mod limits;
mod logfile;
mod referee;
mod required;
mod vision;
pub mod wire;

pub use codec::{FILE_DESCRIPTOR_SET, decode};
pub use error::ProtocolError;
pub use frame::{BallObservation, RobotObservation, VisionFrame, m_to_mm, mm_to_m};
pub use geometry::{
    ChipModel, DerivedField, FieldArc, FieldLine, VisionGeometry, field_geometry_from_wire,
    field_geometry_to_wire,
};
pub use limits::{Bounded, ElementCounts, Repeated, Schema, count_elements, max_element_heap};
pub use logfile::{
    DEFAULT_MAX_RECORD_BYTES, LOG_HEADER, LOG_VERSION, LogMessage, LogReader, LogReaderSettings,
    LogRecord, LogStats, LogWriter, MessageType, Messages, TimedMessage, parse_index,
};
pub use referee::{
    RefereeState, TeamInfo, command_from_wire, command_to_wire, decode_referee, referee_from_wire,
    referee_to_wire, stage_from_wire, stage_to_wire, team_from_wire, team_to_wire,
};
pub use vision::{
    CameraMerger, ConvertedFrame, Detection, MergeSettings, MergedFrame, RefusedDetection,
    decode_wrapper, encode_vision_frame, merge_frames, mirror_frame, vision_frame_from_wire,
    vision_frame_to_wire, wrapper_from_vision_frame,
};
