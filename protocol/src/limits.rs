//! Element limits checked before prost decodes a message: the bound on decoded heap.
//!
//! prost decodes every repeated sub-message into a struct, so a 64 KiB datagram of empty
//! repeated elements (2 or 3 wire bytes each) would decode into megabytes. Before
//! decoding, [`count_elements`] walks the protobuf wire format once, without allocating:
//! it reads tags and varints, skips scalars, groups and unknown fields, and recurses into
//! the length-delimited fields that are sub-messages holding repeated fields (depth at
//! most 100, prost's own limit). It adds up, over the whole input, the elements of every
//! repeated field that decodes into heap ([`Repeated`]), and [`decode`](crate::decode)
//! refuses the input with [`ProtocolError::TooManyElements`] when one count exceeds its
//! [`Repeated::limit`]. The totals are per field over the whole input, not per parent,
//! so repeated and merged parents (protobuf merges a singular sub-message sent twice)
//! cannot multiply them (singular parents sent twice are refused anyway, see below).
//!
//! Each limit is generous: at least twice what a legal SSL packet can carry (the reason
//! is next to each one), and a power of two, so a `Vec` holding at most the limit never
//! grows past it. With these limits the `Vec`s of an accepted message hold at most
//! [`max_element_heap`] bytes, whatever the input. Strings hold at most their wire length
//! (at least 8 bytes when not empty): the walk also refuses a singular string, bytes or
//! sub-message field sent twice in one message ([`ProtocolError::DuplicateField`]), since
//! prost would grow the first string's buffer for a longer second one while holding it.
//! The one `bytes` field (`RobotFeedback.custom`) is capped, as prost copies it twice. `tests/decoders_under_attack.rs` measures the
//! peak.

use crate::error::ProtocolError;
use crate::wire;

/// The repeated fields that decode into heap, counted over a whole message.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Repeated {
    /// `SSL_DetectionFrame.balls`.
    DetectionBalls,
    /// `SSL_DetectionFrame.robots_yellow`.
    RobotsYellow,
    /// `SSL_DetectionFrame.robots_blue`.
    RobotsBlue,
    /// `SSL_GeometryFieldSize.field_lines`.
    FieldLines,
    /// `SSL_GeometryFieldSize.field_arcs`.
    FieldArcs,
    /// `SSL_GeometryData.calib`: one per camera.
    CameraCalibrations,
    /// `TrackedFrame.balls`.
    TrackedBalls,
    /// `TrackedFrame.robots`.
    TrackedRobots,
    /// `TrackedFrame.capabilities` (packed or not).
    TrackerCapabilities,
    /// Every `GameEvent` of a referee message: `Referee.game_events`,
    /// `GameEventProposalGroup.game_events` and `MultipleFouls.caused_game_events`.
    GameEvents,
    /// `Referee.game_event_proposals`.
    GameEventProposals,
    /// `GameEvent.origin`, over every game event.
    GameEventOrigins,
    /// `Referee.TeamInfo.yellow_card_times`, both teams.
    YellowCardTimes,
    /// `SimulatorError`s of `RobotControlResponse.errors` or `SimulatorResponse.errors`.
    SimulatorErrors,
    /// `RobotControlResponse.feedback`.
    RobotFeedback,
    /// `RobotControl.robot_commands`.
    RobotCommands,
    /// `SimulatorControl.teleport_robot`.
    TeleportRobots,
    /// `SimulatorConfig.robot_specs`.
    RobotSpecs,
    /// `grSim_Commands.robot_commands`.
    GrSimRobotCommands,
    /// `grSim_Replacement.robots`.
    GrSimReplacements,
    /// Bytes (not elements) of every `RobotFeedback.custom` (a `google.protobuf.Any`),
    /// together: prost copies a `bytes` field twice while decoding it.
    FeedbackCustomBytes,
    /// Simulator-specific `google.protobuf.Any`s of a simulator configuration:
    /// `RobotSpecs.custom` of every robot and `RealismConfig.custom`, together.
    SimulatorCustom,
    /// `SimulationSyncResponse.detection`: one detection frame per camera.
    SyncDetectionFrames,
    /// Balls of every frame of a `SimulationSyncResponse`.
    SyncDetectionBalls,
    /// Robots (both teams) of every frame of a `SimulationSyncResponse`.
    SyncDetectionRobots,
}

const COUNTED: usize = 25;

impl Repeated {
    /// Every counted field.
    pub const ALL: [Repeated; COUNTED] = [
        Repeated::DetectionBalls,
        Repeated::RobotsYellow,
        Repeated::RobotsBlue,
        Repeated::FieldLines,
        Repeated::FieldArcs,
        Repeated::CameraCalibrations,
        Repeated::TrackedBalls,
        Repeated::TrackedRobots,
        Repeated::TrackerCapabilities,
        Repeated::GameEvents,
        Repeated::GameEventProposals,
        Repeated::GameEventOrigins,
        Repeated::YellowCardTimes,
        Repeated::SimulatorErrors,
        Repeated::RobotFeedback,
        Repeated::RobotCommands,
        Repeated::TeleportRobots,
        Repeated::RobotSpecs,
        Repeated::GrSimRobotCommands,
        Repeated::GrSimReplacements,
        Repeated::FeedbackCustomBytes,
        Repeated::SimulatorCustom,
        Repeated::SyncDetectionFrames,
        Repeated::SyncDetectionBalls,
        Repeated::SyncDetectionRobots,
    ];

    /// The official message and field name.
    pub const fn name(self) -> &'static str {
        match self {
            Repeated::DetectionBalls => "SSL_DetectionFrame.balls",
            Repeated::RobotsYellow => "SSL_DetectionFrame.robots_yellow",
            Repeated::RobotsBlue => "SSL_DetectionFrame.robots_blue",
            Repeated::FieldLines => "SSL_GeometryFieldSize.field_lines",
            Repeated::FieldArcs => "SSL_GeometryFieldSize.field_arcs",
            Repeated::CameraCalibrations => "SSL_GeometryData.calib",
            Repeated::TrackedBalls => "TrackedFrame.balls",
            Repeated::TrackedRobots => "TrackedFrame.robots",
            Repeated::TrackerCapabilities => "TrackedFrame.capabilities",
            Repeated::GameEvents => "GameEvent (all)",
            Repeated::GameEventProposals => "Referee.game_event_proposals",
            Repeated::GameEventOrigins => "GameEvent.origin",
            Repeated::YellowCardTimes => "Referee.TeamInfo.yellow_card_times",
            Repeated::SimulatorErrors => "SimulatorError",
            Repeated::RobotFeedback => "RobotControlResponse.feedback",
            Repeated::RobotCommands => "RobotControl.robot_commands",
            Repeated::TeleportRobots => "SimulatorControl.teleport_robot",
            Repeated::RobotSpecs => "SimulatorConfig.robot_specs",
            Repeated::GrSimRobotCommands => "grSim_Commands.robot_commands",
            Repeated::GrSimReplacements => "grSim_Replacement.robots",
            Repeated::FeedbackCustomBytes => "RobotFeedback.custom (bytes)",
            Repeated::SimulatorCustom => "RobotSpecs.custom, RealismConfig.custom",
            Repeated::SyncDetectionFrames => "SimulationSyncResponse.detection",
            Repeated::SyncDetectionBalls => "SimulationSyncResponse.detection.balls",
            Repeated::SyncDetectionRobots => "SimulationSyncResponse.detection.robots_*",
        }
    }

    /// The most elements of this field one message may hold (over the whole message).
    pub const fn limit(self) -> u32 {
        match self {
            // SSL-Vision reports every ball blob it accepts; one real ball, and its
            // default filter passes a handful of candidates. 32 is far above any frame.
            Repeated::DetectionBalls => 32,
            // At most 11 robots per team on the field (division A), ids 0–15: a camera
            // sees each at most once, and vision false positives add a few. 32 per team.
            Repeated::RobotsYellow | Repeated::RobotsBlue => 32,
            // The official geometry has about 10 line segments and 1 arc (centre circle);
            // older vision configurations add penalty arcs. 32 and 16 leave room.
            Repeated::FieldLines => 32,
            Repeated::FieldArcs => 16,
            // Division A fields use up to 8 cameras; 16.
            Repeated::CameraCalibrations => 16,
            // A tracker tracks one ball, a few candidates at most: 16.
            Repeated::TrackedBalls => 16,
            // At most 2 × 16 ids: 32 tracked robots; 64.
            Repeated::TrackedRobots => 64,
            // The `Capability` enum has 4 values; 16.
            Repeated::TrackerCapabilities => 16,
            // The game controller lists the game events since the last command change:
            // a few per stoppage; proposals and multiple-foul causes hold a few more.
            // 32 game events in total.
            Repeated::GameEvents => 32,
            // One group per proposed event: 32.
            Repeated::GameEventProposals => 32,
            // Each event names its origin (game controller or an auto referee, at most
            // a few): 4 per counted event at the limit, 128.
            Repeated::GameEventOrigins => 128,
            // A yellow card lasts 120 s of play; a team has at most 11 robots on
            // the field, so a handful of running cards: 64 for both teams.
            Repeated::YellowCardTimes => 64,
            // A simulator reports a few errors per request: 64.
            Repeated::SimulatorErrors => 64,
            // One feedback per robot of one team: 16 ids; 32.
            Repeated::RobotFeedback => 32,
            // One command per robot of one team: 16 ids; 32.
            Repeated::RobotCommands => 32,
            // Both teams' robots: 32; 64.
            Repeated::TeleportRobots => 64,
            // Both teams' robots: 32; 64.
            Repeated::RobotSpecs => 64,
            // One command per robot of one team (grSim): 32.
            Repeated::GrSimRobotCommands => 32,
            // Both teams' robots: 32; 64.
            Repeated::GrSimReplacements => 64,
            // Simulator-specific feedback: a few flags per robot in an `Any` with a type
            // URL of some 40 characters; 128 bytes for each of 32 robots.
            Repeated::FeedbackCustomBytes => 4096,
            // Simulator-specific extensions: one per robot (32 robots) or a few for the
            // realism settings; a command carrying both for every robot exceeds 32 and
            // is refused (send the two in separate commands).
            Repeated::SimulatorCustom => 32,
            // Division A uses up to 8 cameras: 16 frames, each within the limits of a
            // single frame: 16 × 16 balls, 16 × 32 robots of both teams.
            Repeated::SyncDetectionFrames => 16,
            Repeated::SyncDetectionBalls => 256,
            Repeated::SyncDetectionRobots => 512,
        }
    }

    /// Heap bytes of one element as prost decodes it (`size_of` of its Rust type).
    pub const fn element_bytes(self) -> usize {
        use std::mem::size_of;
        match self {
            Repeated::DetectionBalls => size_of::<wire::SslDetectionBall>(),
            Repeated::RobotsYellow | Repeated::RobotsBlue => size_of::<wire::SslDetectionRobot>(),
            Repeated::FieldLines => size_of::<wire::SslFieldLineSegment>(),
            Repeated::FieldArcs => size_of::<wire::SslFieldCircularArc>(),
            Repeated::CameraCalibrations => size_of::<wire::SslGeometryCameraCalibration>(),
            Repeated::TrackedBalls => size_of::<wire::TrackedBall>(),
            Repeated::TrackedRobots => size_of::<wire::TrackedRobot>(),
            Repeated::TrackerCapabilities => size_of::<i32>(),
            Repeated::GameEvents => size_of::<wire::GameEvent>(),
            Repeated::GameEventProposals => size_of::<wire::GameEventProposalGroup>(),
            Repeated::GameEventOrigins => size_of::<String>(),
            Repeated::YellowCardTimes => size_of::<u32>(),
            Repeated::SimulatorErrors => size_of::<wire::SimulatorError>(),
            Repeated::RobotFeedback => size_of::<wire::RobotFeedback>(),
            Repeated::RobotCommands => size_of::<wire::RobotCommand>(),
            Repeated::TeleportRobots => size_of::<wire::TeleportRobot>(),
            Repeated::RobotSpecs => size_of::<wire::RobotSpecs>(),
            Repeated::GrSimRobotCommands => size_of::<wire::GrSimRobotCommand>(),
            Repeated::GrSimReplacements => size_of::<wire::GrSimRobotReplacement>(),
            // The bytes are in the datagram already; prost's second copy of one value
            // is what this charges (1.5 × the limit covers it).
            Repeated::FeedbackCustomBytes => 1,
            Repeated::SimulatorCustom => size_of::<prost_types::Any>(),
            Repeated::SyncDetectionFrames => size_of::<wire::SslDetectionFrame>(),
            Repeated::SyncDetectionBalls => size_of::<wire::SslDetectionBall>(),
            Repeated::SyncDetectionRobots => size_of::<wire::SslDetectionRobot>(),
        }
    }
}

/// Most heap bytes the `Vec`s of counted fields can hold at once in one decoded `M`:
/// for each field reachable from `M`, `Vec`s of at most `limit` elements. A field whose
/// elements can sit in several `Vec`s (game events inside `MultipleFouls` and proposal
/// groups) is charged 4 × limit, since a `Vec` of one element already reserves 4; the
/// others 1.5 × limit (a `Vec` that grows holds its old and new buffer for a moment).
/// Strings and bytes are not in this figure: they hold their wire length (at least 8
/// bytes each when not empty).
pub fn max_element_heap<M: Bounded>() -> usize {
    let mut reached = [false; COUNTED];
    reach(M::schema(), 0, &mut reached);
    Repeated::ALL
        .into_iter()
        .filter(|f| reached[*f as usize])
        .map(|f| {
            let bytes = f.limit() as usize * f.element_bytes();
            match f {
                Repeated::GameEvents => 4 * bytes,
                _ => bytes + bytes / 2,
            }
        })
        .sum()
}

/// Marks the fields reachable from `schema` (the schemas' cycles are short: depth 8
/// reaches everything).
fn reach(schema: &Schema, depth: u32, reached: &mut [bool; COUNTED]) {
    if depth > 8 {
        return;
    }
    for (_, rule) in schema.fields {
        match rule {
            Rule::Message(sub) => reach(sub, depth + 1, reached),
            Rule::Elements(field, sub) => {
                reached[*field as usize] = true;
                if let Some(sub) = sub {
                    reach(sub, depth + 1, reached);
                }
            }
            Rule::Varints(field) => reached[*field as usize] = true,
            Rule::Bytes(field, sub) => {
                reached[*field as usize] = true;
                reach(sub, depth + 1, reached);
            }
            Rule::Text => {}
        }
    }
}

/// Elements counted per [`Repeated`] field in one input.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ElementCounts([u32; COUNTED]);

impl ElementCounts {
    /// The elements of `field` in the input.
    pub fn get(&self, field: Repeated) -> u32 {
        self.0[field as usize]
    }
}

/// How a field of a walked message is treated.
enum Rule {
    /// A singular sub-message holding counted fields or strings: walked; at most once.
    Message(&'static Schema),
    /// A singular string or bytes field: at most once (a second, longer one would regrow
    /// the first one's buffer while it is held).
    Text,
    /// A repeated field whose elements are counted; sub-messages are walked too.
    Elements(Repeated, Option<&'static Schema>),
    /// A repeated varint field (packed or not) whose elements are counted.
    Varints(Repeated),
    /// A singular length-delimited field whose payload bytes are counted (at most once),
    /// walked as the message `Schema`.
    Bytes(Repeated, &'static Schema),
}

/// The fields of one message that the walk cares about; every other field is skipped.
pub struct Schema {
    fields: &'static [(u32, Rule)],
}

impl std::fmt::Debug for Schema {
    // The schemas are cyclic (game events hold game events): list field numbers only.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.fields.iter().map(|(n, _)| n)).finish()
    }
}

/// A prost message with a [`Schema`]: [`decode`](crate::decode) checks its counts first.
pub trait Bounded: prost::Message + Default {
    /// The official message name.
    const NAME: &'static str;
    /// What the pre-decode walk counts in it.
    fn schema() -> &'static Schema;
}

static DETECTION_FRAME: Schema = Schema {
    fields: &[
        (5, Rule::Elements(Repeated::DetectionBalls, None)),
        (6, Rule::Elements(Repeated::RobotsYellow, None)),
        (7, Rule::Elements(Repeated::RobotsBlue, None)),
    ],
};
/// `SSL_FieldLineSegment` and `SSL_FieldCircularArc`: `name` is field 1 of both.
static NAMED_SHAPE: Schema = Schema { fields: &[(1, Rule::Text)] };
static FIELD_SIZE: Schema = Schema {
    fields: &[
        (6, Rule::Elements(Repeated::FieldLines, Some(&NAMED_SHAPE))),
        (7, Rule::Elements(Repeated::FieldArcs, Some(&NAMED_SHAPE))),
    ],
};
static GEOMETRY: Schema = Schema {
    fields: &[
        (1, Rule::Message(&FIELD_SIZE)),
        (2, Rule::Elements(Repeated::CameraCalibrations, None)),
    ],
};
static WRAPPER: Schema =
    Schema { fields: &[(1, Rule::Message(&DETECTION_FRAME)), (2, Rule::Message(&GEOMETRY))] };
static TRACKED_FRAME: Schema = Schema {
    fields: &[
        (3, Rule::Elements(Repeated::TrackedBalls, None)),
        (4, Rule::Elements(Repeated::TrackedRobots, None)),
        (6, Rule::Varints(Repeated::TrackerCapabilities)),
    ],
};
static TRACKER_WRAPPER: Schema =
    Schema { fields: &[(1, Rule::Text), (2, Rule::Text), (3, Rule::Message(&TRACKED_FRAME))] };
static TEAM_INFO: Schema =
    Schema { fields: &[(1, Rule::Text), (4, Rule::Varints(Repeated::YellowCardTimes))] };
/// `GameEvent.Goal`: `message` (9).
static GOAL: Schema = Schema { fields: &[(9, Rule::Text)] };
/// `GameEvent.UnsportingBehaviorMinor` and `…Major`: `reason` (2).
static UNSPORTING: Schema = Schema { fields: &[(2, Rule::Text)] };
/// `GameEvent.PenaltyKickFailed`: `reason` (3).
static PENALTY_KICK_FAILED: Schema = Schema { fields: &[(3, Rule::Text)] };
static GAME_EVENT: Schema = Schema {
    fields: &[
        (50, Rule::Text),
        (41, Rule::Elements(Repeated::GameEventOrigins, None)),
        (34, Rule::Message(&MULTIPLE_FOULS)),
        // The event variants that hold strings: goal, possible and invalid goal,
        // unsporting behaviour minor and major, penalty kick failed.
        (8, Rule::Message(&GOAL)),
        (39, Rule::Message(&GOAL)),
        (44, Rule::Message(&GOAL)),
        (35, Rule::Message(&UNSPORTING)),
        (36, Rule::Message(&UNSPORTING)),
        (45, Rule::Message(&PENALTY_KICK_FAILED)),
    ],
};
static MULTIPLE_FOULS: Schema =
    Schema { fields: &[(2, Rule::Elements(Repeated::GameEvents, Some(&GAME_EVENT)))] };
static PROPOSAL_GROUP: Schema = Schema {
    fields: &[(1, Rule::Elements(Repeated::GameEvents, Some(&GAME_EVENT))), (3, Rule::Text)],
};
static REFEREE: Schema = Schema {
    fields: &[
        (7, Rule::Message(&TEAM_INFO)),
        (8, Rule::Message(&TEAM_INFO)),
        (16, Rule::Elements(Repeated::GameEvents, Some(&GAME_EVENT))),
        (17, Rule::Elements(Repeated::GameEventProposals, Some(&PROPOSAL_GROUP))),
        (18, Rule::Text),
        (20, Rule::Text),
    ],
};
/// `google.protobuf.Any`: `type_url` (1), `value` (2).
static ANY: Schema = Schema { fields: &[(1, Rule::Text), (2, Rule::Text)] };
static ROBOT_FEEDBACK: Schema =
    Schema { fields: &[(3, Rule::Bytes(Repeated::FeedbackCustomBytes, &ANY))] };
/// The game controller's team connection: no repeated fields; its strings once each.
static RCON: Schema = Schema { fields: &[(1, Rule::Text)] };
/// `SimulatorError`: `code` (1), `message` (2).
static SIMULATOR_ERROR: Schema = Schema { fields: &[(1, Rule::Text), (2, Rule::Text)] };
static ROBOT_CONTROL_RESPONSE: Schema = Schema {
    fields: &[
        (1, Rule::Elements(Repeated::SimulatorErrors, Some(&SIMULATOR_ERROR))),
        (2, Rule::Elements(Repeated::RobotFeedback, Some(&ROBOT_FEEDBACK))),
    ],
};
static SIMULATOR_RESPONSE: Schema =
    Schema { fields: &[(1, Rule::Elements(Repeated::SimulatorErrors, Some(&SIMULATOR_ERROR)))] };
static ROBOT_CONTROL: Schema =
    Schema { fields: &[(1, Rule::Elements(Repeated::RobotCommands, None))] };
static SIMULATOR_CONTROL: Schema =
    Schema { fields: &[(2, Rule::Elements(Repeated::TeleportRobots, None))] };
/// `RobotSpecs`: its simulator-specific `custom` (14).
static ROBOT_SPECS: Schema =
    Schema { fields: &[(14, Rule::Elements(Repeated::SimulatorCustom, Some(&ANY)))] };
/// `RealismConfig`: its simulator-specific `custom` (1).
static REALISM_CONFIG: Schema =
    Schema { fields: &[(1, Rule::Elements(Repeated::SimulatorCustom, Some(&ANY)))] };
static SIMULATOR_CONFIG: Schema = Schema {
    fields: &[
        (1, Rule::Message(&GEOMETRY)),
        (2, Rule::Elements(Repeated::RobotSpecs, Some(&ROBOT_SPECS))),
        (3, Rule::Message(&REALISM_CONFIG)),
    ],
};
static SIMULATOR_COMMAND: Schema = Schema {
    fields: &[(1, Rule::Message(&SIMULATOR_CONTROL)), (2, Rule::Message(&SIMULATOR_CONFIG))],
};
static SYNC_DETECTION_FRAME: Schema = Schema {
    fields: &[
        (5, Rule::Elements(Repeated::SyncDetectionBalls, None)),
        (6, Rule::Elements(Repeated::SyncDetectionRobots, None)),
        (7, Rule::Elements(Repeated::SyncDetectionRobots, None)),
    ],
};
static SYNC_REQUEST: Schema = Schema {
    fields: &[(2, Rule::Message(&SIMULATOR_COMMAND)), (3, Rule::Message(&ROBOT_CONTROL))],
};
static SYNC_RESPONSE: Schema = Schema {
    fields: &[
        (1, Rule::Elements(Repeated::SyncDetectionFrames, Some(&SYNC_DETECTION_FRAME))),
        (2, Rule::Message(&ROBOT_CONTROL_RESPONSE)),
    ],
};
static GRSIM_COMMANDS: Schema =
    Schema { fields: &[(3, Rule::Elements(Repeated::GrSimRobotCommands, None))] };
static GRSIM_REPLACEMENT: Schema =
    Schema { fields: &[(2, Rule::Elements(Repeated::GrSimReplacements, None))] };
static GRSIM_PACKET: Schema = Schema {
    fields: &[(1, Rule::Message(&GRSIM_COMMANDS)), (2, Rule::Message(&GRSIM_REPLACEMENT))],
};

macro_rules! bounded {
    ($($ty:ty => $name:literal, $schema:ident;)*) => {$(
        impl Bounded for $ty {
            const NAME: &'static str = $name;
            fn schema() -> &'static Schema {
                &$schema
            }
        }
    )*};
}

bounded! {
    wire::SslWrapperPacket => "SSL_WrapperPacket", WRAPPER;
    wire::TrackerWrapperPacket => "TrackerWrapperPacket", TRACKER_WRAPPER;
    wire::Referee => "Referee", REFEREE;
    wire::RobotControlResponse => "RobotControlResponse", ROBOT_CONTROL_RESPONSE;
    wire::SimulatorResponse => "SimulatorResponse", SIMULATOR_RESPONSE;
    wire::RobotControl => "RobotControl", ROBOT_CONTROL;
    wire::SimulatorCommand => "SimulatorCommand", SIMULATOR_COMMAND;
    wire::GrSimPacket => "grSim_Packet", GRSIM_PACKET;
    wire::SimulationSyncRequest => "SimulationSyncRequest", SYNC_REQUEST;
    wire::SimulationSyncResponse => "SimulationSyncResponse", SYNC_RESPONSE;
    wire::TeamRegistration => "TeamRegistration", RCON;
    wire::TeamToController => "TeamToController", RCON;
    wire::ControllerToTeam => "ControllerToTeam", RCON;
}

/// Deepest nesting the walk follows (prost's recursion limit).
const MAX_DEPTH: u32 = 100;

/// Why the walk stopped.
#[derive(Debug, PartialEq, Eq)]
pub(crate) enum ScanError {
    /// The bytes are not protobuf wire format (at `offset` of the input).
    Malformed { offset: usize, reason: &'static str },
    /// A count exceeded its limit.
    TooMany { field: Repeated, count: u32 },
    /// A singular string, bytes or sub-message field sent twice in one message (key at
    /// `offset`).
    Duplicate { field: u32, offset: usize },
}

struct Walk<'a> {
    bytes: &'a [u8],
    counts: ElementCounts,
    enforce: bool,
}

impl Walk<'_> {
    fn malformed<T>(at: usize, reason: &'static str) -> Result<T, ScanError> {
        Err(ScanError::Malformed { offset: at, reason })
    }

    /// Reads a varint at `*pos` (before `end`), as prost does: at most 10 bytes, the
    /// tenth at most 1.
    fn varint(&self, pos: &mut usize, end: usize) -> Result<u64, ScanError> {
        let start = *pos;
        // Most keys and lengths are one byte.
        if let Some(&byte) = self.bytes[..end].get(start)
            && byte < 0x80
        {
            *pos += 1;
            return Ok(u64::from(byte));
        }
        let mut value = 0u64;
        for i in 0..10 {
            let Some(&byte) = self.bytes.get(*pos).filter(|_| *pos < end) else {
                return Self::malformed(start, "truncated varint");
            };
            *pos += 1;
            if i == 9 && byte > 1 {
                return Self::malformed(start, "varint overflows 64 bits");
            }
            value |= u64::from(byte & 0x7f) << (7 * i);
            if byte < 0x80 {
                return Ok(value);
            }
        }
        Self::malformed(start, "varint overflows 64 bits")
    }

    fn add(&mut self, field: Repeated, n: u32) -> Result<(), ScanError> {
        let count = &mut self.counts.0[field as usize];
        *count = count.saturating_add(n);
        if self.enforce && *count > field.limit() {
            return Err(ScanError::TooMany { field, count: *count });
        }
        Ok(())
    }

    /// Reads one key at `*pos`; returns (field number, wire type).
    fn key(&self, pos: &mut usize, end: usize) -> Result<(u32, u8), ScanError> {
        let at = *pos;
        let key = self.varint(pos, end)?;
        if key > u64::from(u32::MAX) {
            return Self::malformed(at, "invalid key");
        }
        let (number, wire_type) = ((key >> 3) as u32, (key & 7) as u8);
        if number == 0 {
            return Self::malformed(at, "field number 0");
        }
        Ok((number, wire_type))
    }

    /// Skips the value of a field of `wire_type` (a group up to its end tag); for a
    /// length-delimited one returns its payload's range.
    fn skip(
        &self,
        number: u32,
        wire_type: u8,
        pos: &mut usize,
        end: usize,
        depth: u32,
    ) -> Result<Option<(usize, usize)>, ScanError> {
        let at = *pos;
        let len = match wire_type {
            0 => {
                self.varint(pos, end)?;
                0
            }
            1 => 8,
            5 => 4,
            2 => {
                let len = self.varint(pos, end)?;
                if len > (end - *pos) as u64 {
                    return Self::malformed(at, "length beyond the buffer");
                }
                let start = *pos;
                *pos += len as usize;
                return Ok(Some((start, *pos)));
            }
            3 => {
                if depth >= MAX_DEPTH {
                    return Self::malformed(at, "nested too deep");
                }
                loop {
                    let (inner, inner_type) = self.key(pos, end)?;
                    if inner_type == 4 {
                        if inner != number {
                            return Self::malformed(at, "unmatched end group");
                        }
                        break 0;
                    }
                    self.skip(inner, inner_type, pos, end, depth + 1)?;
                }
            }
            4 => return Self::malformed(at, "unexpected end group"),
            _ => return Self::malformed(at, "invalid wire type"),
        };
        if len > end - *pos {
            return Self::malformed(at, "truncated fixed-size value");
        }
        *pos += len;
        Ok(None)
    }

    /// Walks the message `schema` in `bytes[start..end]`.
    fn message(
        &mut self,
        schema: &Schema,
        start: usize,
        end: usize,
        depth: u32,
    ) -> Result<(), ScanError> {
        if depth > MAX_DEPTH {
            return Self::malformed(start, "nested too deep");
        }
        let mut pos = start;
        // Singular length-delimited fields seen in this message, by index in `schema`.
        let mut seen = 0u64;
        while pos < end {
            let at = pos;
            let (number, wire_type) = self.key(&mut pos, end)?;
            let payload = self.skip(number, wire_type, &mut pos, end, depth)?;
            let Some(index) = schema.fields.iter().position(|(n, _)| *n == number) else {
                continue;
            };
            let rule = &schema.fields[index].1;
            if matches!(rule, Rule::Message(_) | Rule::Text | Rule::Bytes(..)) && payload.is_some()
            {
                if self.enforce && seen & (1 << index) != 0 {
                    return Err(ScanError::Duplicate { field: number, offset: at });
                }
                seen |= 1 << index;
            }
            match (rule, payload) {
                (Rule::Message(sub), Some((s, e))) => self.message(sub, s, e, depth + 1)?,
                (Rule::Elements(field, sub), Some((s, e))) => {
                    self.add(*field, 1)?;
                    if let Some(sub) = sub {
                        self.message(sub, s, e, depth + 1)?;
                    }
                }
                (Rule::Varints(field), Some((s, e))) => {
                    // Packed: one element per byte that ends a varint.
                    let n = self.bytes[s..e].iter().filter(|&&b| b < 0x80).count();
                    self.add(*field, u32::try_from(n).unwrap_or(u32::MAX))?;
                }
                (Rule::Varints(field), None) if wire_type == 0 => self.add(*field, 1)?,
                (Rule::Bytes(field, sub), Some((s, e))) => {
                    self.add(*field, u32::try_from(e - s).unwrap_or(u32::MAX))?;
                    self.message(sub, s, e, depth + 1)?;
                }
                // A wire type the field does not have: prost refuses it.
                _ => {}
            }
        }
        Ok(())
    }
}

fn walk(bytes: &[u8], schema: &Schema, enforce: bool) -> Result<ElementCounts, ScanError> {
    let mut walk = Walk { bytes, counts: ElementCounts::default(), enforce };
    walk.message(schema, 0, bytes.len(), 0)?;
    Ok(walk.counts)
}

/// Checks `bytes` against the limits of `M` without decoding it.
pub(crate) fn check<M: Bounded>(bytes: &[u8]) -> Result<(), ScanError> {
    walk(bytes, M::schema(), true).map(drop)
}

/// Counts, without allocating or decoding, the elements of every [`Repeated`] field in
/// `bytes` read as an `M` (no limit applied).
///
/// Bytes that are not protobuf wire format give [`ProtocolError::MalformedWire`].
pub fn count_elements<M: Bounded>(bytes: &[u8]) -> Result<ElementCounts, ProtocolError> {
    walk(bytes, M::schema(), false).map_err(|e| match e {
        ScanError::Malformed { offset, reason } => {
            ProtocolError::MalformedWire { message: M::NAME, offset, reason }
        }
        ScanError::TooMany { field, count } => {
            ProtocolError::TooManyElements { field: field.name(), count, limit: field.limit() }
        }
        ScanError::Duplicate { field, offset } => {
            ProtocolError::DuplicateField { message: M::NAME, field, offset }
        }
    })
}
