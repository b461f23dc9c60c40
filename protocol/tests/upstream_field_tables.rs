//! Pins the field table of every message and enum we share with the league's published
//! `.proto` files, as `/work/plan/UPSTREAM.md` transcribed them (its canonical versions;
//! for grSim the classic grSim_Robot_Command layout 1 to 12, without `triggermode`).
//!
//! The upstream tables are data below, one constant per upstream file, each citing the
//! repository, path and commit it was read from. Our tables are read from the compiled
//! [`FILE_DESCRIPTOR_SET`], so what is checked is what `build.rs` compiled. Fields are
//! compared by number (names may differ only where [`NAMES_MAY_DIFFER`] says so):
//!
//! - every upstream field is ours with the same number, type (for messages and enums the
//!   same referenced type), label and, for a proto2 `default`, the same default;
//! - every upstream enum value is ours with the same number and name;
//! - every field or enum value of ours that upstream lacks sits on a number upstream
//!   neither uses nor reserves in that message, and is listed in [`ALLOWED_EXTRA_FIELDS`]
//!   or [`ALLOWED_EXTRA_VALUES`] with a reason;
//! - every message and enum of ours is upstream's or listed in [`OURS_ONLY`] with a reason.
//!
//! Upstream names carry no package (none of the league's files declares one), so a full
//! name is `Referee.TeamInfo`, `GameEvent.Type`, `google.protobuf.Any`.
//!
//! Types are written `double`, `float`, `int32`, `uint32`, `int64`, `uint64`, `sint64`,
//! `bool`, `string`, `bytes`, `enum <full name>` or `message <full name>`; labels
//! `optional`, `required`, `repeated`, `repeated packed` (`[packed = true]`) or
//! `oneof <oneof name>` (an optional member of that oneof).

use prost::Message;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{DescriptorProto, EnumDescriptorProto, FieldDescriptorProto, FileDescriptorSet};
use smallsize_protocol::FILE_DESCRIPTOR_SET;
use std::collections::{BTreeMap, BTreeSet};

/// One upstream field: (message, number, upstream field name, type, label).
type Field = (&'static str, u32, &'static str, &'static str, &'static str);
/// One upstream enum value: (enum, value name, number).
type Value = (&'static str, &'static str, i32);

/// Every upstream file: (our file that holds its messages and enums, its fields, its enum
/// values).
const UPSTREAM: &[(&str, &[Field], &[Value])] = &[
    ("ssl_vision_detection.proto", VISION_DETECTION, &[]),
    ("ssl_vision_geometry.proto", VISION_GEOMETRY, VISION_GEOMETRY_ENUMS),
    ("ssl_vision_wrapper.proto", VISION_WRAPPER, VISION_WRAPPER_ENUMS),
    ("ssl_gc_common.proto", GC_COMMON, GC_COMMON_ENUMS),
    ("ssl_gc_geometry.proto", GC_GEOMETRY, &[]),
    ("ssl_gc_referee_message.proto", GC_REFEREE, GC_REFEREE_ENUMS),
    ("ssl_gc_game_event.proto", GC_GAME_EVENT, GC_GAME_EVENT_ENUMS),
    ("ssl_vision_detection_tracked.proto", TRACKED_DETECTION, TRACKED_DETECTION_ENUMS),
    ("ssl_vision_wrapper_tracked.proto", TRACKED_WRAPPER, &[]),
    ("ssl_simulation_robot_control.proto", SIM_ROBOT_CONTROL, &[]),
    ("ssl_simulation_robot_feedback.proto", SIM_ROBOT_FEEDBACK, &[]),
    ("ssl_simulation_error.proto", SIM_ERROR, &[]),
    ("ssl_simulation_config.proto", SIM_CONFIG, &[]),
    ("ssl_simulation_control.proto", SIM_CONTROL, &[]),
    ("ssl_simulation_synchronous.proto", SIM_SYNCHRONOUS, &[]),
    ("grSim_Commands.proto", GRSIM_COMMANDS, &[]),
    ("grSim_Replacement.proto", GRSIM_REPLACEMENT, &[]),
    ("grSim_Packet.proto", GRSIM_PACKET, &[]),
    ("ssl_gc_rcon.proto", GC_RCON, GC_RCON_ENUMS),
    ("ssl_gc_rcon_team.proto", GC_RCON_TEAM, GC_RCON_TEAM_ENUMS),
];

/// Upstream messages or enums whose name we spell differently: (upstream, ours, reason).
/// None at the moment; the comparison maps every referenced type through this table.
const RENAMED_TYPES: &[(&str, &str, &str)] = &[];

/// Upstream fields we may lack: (message, number, reason).
const ALLOWED_MISSING_FIELDS: &[(&str, u32, &str)] = &[
    ("GameEvent", 1, DEPRECATED_EVENT),
    ("GameEvent", 9, DEPRECATED_EVENT),
    ("GameEvent", 10, DEPRECATED_EVENT),
    ("GameEvent", 12, DEPRECATED_EVENT),
    ("GameEvent", 16, DEPRECATED_EVENT),
    ("GameEvent", 42, DEPRECATED_EVENT),
    ("GameEvent", 23, DEPRECATED_EVENT),
    ("GameEvent", 25, DEPRECATED_EVENT),
    ("GameEvent", 30, DEPRECATED_EVENT),
    ("GameEvent", 33, DEPRECATED_EVENT),
    (
        "SSL_DetectionFrame",
        9,
        "t_offsets is only in ssl-protocol-defs (VisionProcessor-internal), not in ssl-vision \
         or the game controller's copy; decoders skip it (UPSTREAM.md M4)",
    ),
    (
        "SSL_WrapperPacket",
        4,
        "config (SSL_VPConfig) is only in ssl-protocol-defs: VisionProcessor configuration, \
         outside our scope; decoders skip it (UPSTREAM.md M3)",
    ),
];

const DEPRECATED_EVENT: &str = "deprecated game event: no current game controller sends it, \
     and a decoder skips it, leaving the `event` oneof empty (UPSTREAM.md M7)";

/// Upstream messages we may lack: (message, reason). Their fields are pinned all the same,
/// in case we add them again.
const ALLOWED_MISSING_MESSAGES: &[(&str, &str)] = &[
    ("GameEvent.Prepared", ONLY_DEPRECATED_EVENTS),
    ("GameEvent.IndirectGoal", ONLY_DEPRECATED_EVENTS),
    ("GameEvent.ChippedGoal", ONLY_DEPRECATED_EVENTS),
    ("GameEvent.KickTimeout", ONLY_DEPRECATED_EVENTS),
    ("GameEvent.AttackerTouchedOpponentInDefenseArea", ONLY_DEPRECATED_EVENTS),
    ("GameEvent.DefenderInDefenseAreaPartially", ONLY_DEPRECATED_EVENTS),
    ("GameEvent.MultiplePlacementFailures", ONLY_DEPRECATED_EVENTS),
];

const ONLY_DEPRECATED_EVENTS: &str =
    "used only by deprecated GameEvent oneof members we leave out (UPSTREAM.md M7)";

/// Types that upstream fields refer to but whose tables are not pinned here.
const UNPINNED_UPSTREAM_TYPES: &[(&str, &str)] = &[
    ("google.protobuf.Any", "protobuf's well-known type, compiled from protox's own copy"),
    ("SSL_VPConfig", "ssl-protocol-defs' VisionProcessor configuration, outside our scope"),
];

/// Fields whose name differs from upstream's while number, type and label agree:
/// (message, number, upstream name, our name, reason).
const NAMES_MAY_DIFFER: &[(&str, u32, &str, &str, &str)] = &[
    ("MoveGlobalVelocity", 1, "x", "vel_x", VEL_NAMES),
    ("MoveGlobalVelocity", 2, "y", "vel_y", VEL_NAMES),
    ("MoveGlobalVelocity", 3, "angular", "vel_angular", VEL_NAMES),
];

const VEL_NAMES: &str = "the older upstream file (ssl-simulation-protocol \
     proto/ssl_simulation_robot_control.proto @ 9bec36db3a10a3027e2ea5649bac57958894f7a1) and \
     grSim's copies spell it vel_*; same number and type, so the same wire (UPSTREAM.md M12)";

/// Fields of ours that upstream lacks, each on a number upstream leaves free:
/// (message, number, our name, reason). None at the moment.
const ALLOWED_EXTRA_FIELDS: &[(&str, u32, &str, &str)] = &[];

/// Enum values of ours that upstream lacks, each on a number upstream leaves free:
/// (enum, value name, number, reason). None at the moment.
const ALLOWED_EXTRA_VALUES: &[(&str, &str, i32, &str)] = &[];

/// Numbers upstream reserves: (message, numbers). No field of ours may take them.
const UPSTREAM_RESERVED: &[(&str, &[u32])] = &[
    ("ControllerToTeam", &[2]),
    // RoboCup-SSL/ssl-game-controller proto/state/ssl_gc_referee_message.proto
    //   @ 8c312d9d42c82074f50addbd8a42ab62a10eaf32
    ("Referee", &[11, 13, 14]),
];

/// Upstream `[default = …]`s: (message, number, default). A pinned field not listed here
/// has no default upstream, and must have none in ours.
const UPSTREAM_DEFAULTS: &[(&str, u32, &str)] = &[
    ("Referee", 19, "UNKNOWN_MATCH"),
    ("RobotCommand", 4, "0"),
    ("RobotSpecs", 2, "0.09"),
    ("RobotSpecs", 3, "0.15"),
    ("TeleportBall", 7, "false"),
    ("TeleportBall", 8, "false"),
    ("TeleportBall", 9, "false"),
    ("TeleportRobot", 5, "0"),
    ("TeleportRobot", 6, "0"),
    ("TeleportRobot", 7, "0"),
    ("TeleportRobot", 9, "false"),
];

/// Messages and enums only we define: (our full name, reason).
const OURS_ONLY: &[(&str, &str)] = &[
    (
        "RobotSpecErForce",
        "ER-Force simulator's robot specs, sent packed in a google.protobuf.Any in \
         RobotSpecs.custom (14); upstream defines it in its own file (ssl-simulation-protocol \
         proto/erforce/ssl_simulation_custom_erforce_robot_spec.proto), so no shared field \
         refers to it",
    ),
    (
        "RealismConfigErForce",
        "ER-Force simulator's realism settings, sent packed in a google.protobuf.Any in \
         RealismConfig.custom (1); upstream defines it in its own file (ssl-protocol-defs \
         proto/simulation/erforce/ssl_simulation_custom_erforce_realism.proto), so no shared \
         field refers to it",
    ),
];

// ---------------------------------------------------------------------------------------
// Upstream tables.

// RoboCup-SSL/ssl-vision src/shared/proto/messages_robocup_ssl_detection.proto
//   @ 1b2a7619f15d3ec236d0fb78f9b6380ab9efd7eb
//   (same: RoboCup-SSL/ssl-game-controller proto/vision/ssl_vision_detection.proto
//   @ 66253dd2f81032b0a36699786ea395630e9fc5e9).
// SSL_DetectionFrame 9 t_offsets: RoboCup-SSL/ssl-protocol-defs
//   proto/vision/ssl_vision_detection.proto @ 1a7cc419d5fb5ddd1a40f742ea1a23d4cdcfc245.
#[rustfmt::skip]
const VISION_DETECTION: &[Field] = &[
    ("SSL_DetectionBall", 1, "confidence", "float",  "required"),
    ("SSL_DetectionBall", 2, "area",       "uint32", "optional"),
    ("SSL_DetectionBall", 3, "x",          "float",  "required"),
    ("SSL_DetectionBall", 4, "y",          "float",  "required"),
    ("SSL_DetectionBall", 5, "z",          "float",  "optional"),
    ("SSL_DetectionBall", 6, "pixel_x",    "float",  "required"),
    ("SSL_DetectionBall", 7, "pixel_y",    "float",  "required"),
    ("SSL_DetectionRobot", 1, "confidence",  "float",  "required"),
    ("SSL_DetectionRobot", 2, "robot_id",    "uint32", "optional"),
    ("SSL_DetectionRobot", 3, "x",           "float",  "required"),
    ("SSL_DetectionRobot", 4, "y",           "float",  "required"),
    ("SSL_DetectionRobot", 5, "orientation", "float",  "optional"),
    ("SSL_DetectionRobot", 6, "pixel_x",     "float",  "required"),
    ("SSL_DetectionRobot", 7, "pixel_y",     "float",  "required"),
    ("SSL_DetectionRobot", 8, "height",      "float",  "optional"),
    ("SSL_DetectionFrame", 1, "frame_number",     "uint32",                     "required"),
    ("SSL_DetectionFrame", 2, "t_capture",        "double",                     "required"),
    ("SSL_DetectionFrame", 3, "t_sent",           "double",                     "required"),
    ("SSL_DetectionFrame", 8, "t_capture_camera", "double",                     "optional"),
    ("SSL_DetectionFrame", 4, "camera_id",        "uint32",                     "required"),
    ("SSL_DetectionFrame", 5, "balls",            "message SSL_DetectionBall",  "repeated"),
    ("SSL_DetectionFrame", 6, "robots_yellow",    "message SSL_DetectionRobot", "repeated"),
    ("SSL_DetectionFrame", 7, "robots_blue",      "message SSL_DetectionRobot", "repeated"),
    ("SSL_DetectionFrame", 9, "t_offsets",        "float",                      "repeated"), // ssl-protocol-defs only
];

// RoboCup-SSL/ssl-game-controller proto/vision/ssl_vision_geometry.proto
//   @ 32c078c04249882f295c66f5261420ad94fea136: RoboCup-SSL/ssl-vision
//   src/shared/proto/messages_robocup_ssl_geometry.proto @ 8d21a14682372063075f3cbc223a30da6d8e3731
//   plus SSL_GeometryFieldSize 16 and 17.
#[rustfmt::skip]
const VISION_GEOMETRY: &[Field] = &[
    ("Vector2f", 1, "x", "float", "required"),
    ("Vector2f", 2, "y", "float", "required"),
    ("SSL_FieldLineSegment", 1, "name",      "string",                  "required"),
    ("SSL_FieldLineSegment", 2, "p1",        "message Vector2f",        "required"),
    ("SSL_FieldLineSegment", 3, "p2",        "message Vector2f",        "required"),
    ("SSL_FieldLineSegment", 4, "thickness", "float",                   "required"),
    ("SSL_FieldLineSegment", 5, "type",      "enum SSL_FieldShapeType", "optional"),
    ("SSL_FieldCircularArc", 1, "name",      "string",                  "required"),
    ("SSL_FieldCircularArc", 2, "center",    "message Vector2f",        "required"),
    ("SSL_FieldCircularArc", 3, "radius",    "float",                   "required"),
    ("SSL_FieldCircularArc", 4, "a1",        "float",                   "required"),
    ("SSL_FieldCircularArc", 5, "a2",        "float",                   "required"),
    ("SSL_FieldCircularArc", 6, "thickness", "float",                   "required"),
    ("SSL_FieldCircularArc", 7, "type",      "enum SSL_FieldShapeType", "optional"),
    ("SSL_GeometryFieldSize",  1, "field_length",                 "int32",                        "required"),
    ("SSL_GeometryFieldSize",  2, "field_width",                  "int32",                        "required"),
    ("SSL_GeometryFieldSize",  3, "goal_width",                   "int32",                        "required"),
    ("SSL_GeometryFieldSize",  4, "goal_depth",                   "int32",                        "required"),
    ("SSL_GeometryFieldSize",  5, "boundary_width",               "int32",                        "required"),
    ("SSL_GeometryFieldSize", 16, "boundary_width_goal_line",     "int32",                        "optional"),
    ("SSL_GeometryFieldSize",  6, "field_lines",                  "message SSL_FieldLineSegment", "repeated"),
    ("SSL_GeometryFieldSize",  7, "field_arcs",                   "message SSL_FieldCircularArc", "repeated"),
    ("SSL_GeometryFieldSize",  8, "penalty_area_depth",           "int32",                        "optional"),
    ("SSL_GeometryFieldSize",  9, "penalty_area_width",           "int32",                        "optional"),
    ("SSL_GeometryFieldSize", 10, "center_circle_radius",         "int32",                        "optional"),
    ("SSL_GeometryFieldSize", 11, "line_thickness",               "int32",                        "optional"),
    ("SSL_GeometryFieldSize", 12, "goal_center_to_penalty_mark",  "int32",                        "optional"),
    ("SSL_GeometryFieldSize", 13, "goal_height",                  "int32",                        "optional"),
    ("SSL_GeometryFieldSize", 14, "ball_radius",                  "float",                        "optional"),
    ("SSL_GeometryFieldSize", 15, "max_robot_radius",             "float",                        "optional"),
    ("SSL_GeometryFieldSize", 17, "goal_substitution_area_width", "int32",                        "optional"),
    ("SSL_GeometryCameraCalibration",  1, "camera_id",               "uint32", "required"),
    ("SSL_GeometryCameraCalibration",  2, "focal_length",            "float",  "required"),
    ("SSL_GeometryCameraCalibration",  3, "principal_point_x",       "float",  "required"),
    ("SSL_GeometryCameraCalibration",  4, "principal_point_y",       "float",  "required"),
    ("SSL_GeometryCameraCalibration",  5, "distortion",              "float",  "required"),
    ("SSL_GeometryCameraCalibration",  6, "q0",                      "float",  "required"),
    ("SSL_GeometryCameraCalibration",  7, "q1",                      "float",  "required"),
    ("SSL_GeometryCameraCalibration",  8, "q2",                      "float",  "required"),
    ("SSL_GeometryCameraCalibration",  9, "q3",                      "float",  "required"),
    ("SSL_GeometryCameraCalibration", 10, "tx",                      "float",  "required"),
    ("SSL_GeometryCameraCalibration", 11, "ty",                      "float",  "required"),
    ("SSL_GeometryCameraCalibration", 12, "tz",                      "float",  "required"),
    ("SSL_GeometryCameraCalibration", 13, "derived_camera_world_tx", "float",  "optional"),
    ("SSL_GeometryCameraCalibration", 14, "derived_camera_world_ty", "float",  "optional"),
    ("SSL_GeometryCameraCalibration", 15, "derived_camera_world_tz", "float",  "optional"),
    ("SSL_GeometryCameraCalibration", 16, "pixel_image_width",       "uint32", "optional"),
    ("SSL_GeometryCameraCalibration", 17, "pixel_image_height",      "uint32", "optional"),
    ("SSL_BallModelStraightTwoPhase", 1, "acc_slide", "double", "required"),
    ("SSL_BallModelStraightTwoPhase", 2, "acc_roll",  "double", "required"),
    ("SSL_BallModelStraightTwoPhase", 3, "k_switch",  "double", "required"),
    ("SSL_BallModelChipFixedLoss", 1, "damping_xy_first_hop",  "double", "required"),
    ("SSL_BallModelChipFixedLoss", 2, "damping_xy_other_hops", "double", "required"),
    ("SSL_BallModelChipFixedLoss", 3, "damping_z",             "double", "required"),
    ("SSL_GeometryModels", 1, "straight_two_phase", "message SSL_BallModelStraightTwoPhase", "optional"),
    ("SSL_GeometryModels", 2, "chip_fixed_loss",    "message SSL_BallModelChipFixedLoss",    "optional"),
    ("SSL_GeometryData", 1, "field",  "message SSL_GeometryFieldSize",         "required"),
    ("SSL_GeometryData", 2, "calib",  "message SSL_GeometryCameraCalibration", "repeated"),
    ("SSL_GeometryData", 3, "models", "message SSL_GeometryModels",            "optional"),
];

#[rustfmt::skip]
const VISION_GEOMETRY_ENUMS: &[Value] = &[
    ("SSL_FieldShapeType", "Undefined",                      0),
    ("SSL_FieldShapeType", "CenterCircle",                   1),
    ("SSL_FieldShapeType", "TopTouchLine",                   2),
    ("SSL_FieldShapeType", "BottomTouchLine",                3),
    ("SSL_FieldShapeType", "LeftGoalLine",                   4),
    ("SSL_FieldShapeType", "RightGoalLine",                  5),
    ("SSL_FieldShapeType", "HalfwayLine",                    6),
    ("SSL_FieldShapeType", "CenterLine",                     7),
    ("SSL_FieldShapeType", "LeftPenaltyStretch",             8),
    ("SSL_FieldShapeType", "RightPenaltyStretch",            9),
    ("SSL_FieldShapeType", "LeftFieldLeftPenaltyStretch",   10),
    ("SSL_FieldShapeType", "LeftFieldRightPenaltyStretch",  11),
    ("SSL_FieldShapeType", "RightFieldLeftPenaltyStretch",  12),
    ("SSL_FieldShapeType", "RightFieldRightPenaltyStretch", 13),
];

// RoboCup-SSL/ssl-vision src/shared/proto/messages_robocup_ssl_wrapper.proto
//   @ 9552331f1ef52581b2a8d7169e8644bf2e23e228
//   (same: RoboCup-SSL/ssl-game-controller proto/vision/ssl_vision_wrapper.proto
//   @ 32c078c04249882f295c66f5261420ad94fea136).
// SSL_WrapperPacket 4 config: RoboCup-SSL/ssl-protocol-defs proto/vision/ssl_vision_wrapper.proto
//   @ 02cbc8e6b6ec8e5057d5a2d49d05404efbd53c22.
#[rustfmt::skip]
const VISION_WRAPPER: &[Field] = &[
    ("SSL_WrapperPacket", 1, "detection", "message SSL_DetectionFrame", "optional"),
    ("SSL_WrapperPacket", 2, "geometry",  "message SSL_GeometryData",   "optional"),
    ("SSL_WrapperPacket", 3, "source",    "enum SSL_Source",            "optional"),
    ("SSL_WrapperPacket", 4, "config",    "message SSL_VPConfig",       "optional"), // ssl-protocol-defs only
];

#[rustfmt::skip]
const VISION_WRAPPER_ENUMS: &[Value] = &[
    ("SSL_Source", "SSL_SOURCE_UNKNOWN",           0),
    ("SSL_Source", "SSL_SOURCE_OTHER",             1),
    ("SSL_Source", "SSL_SOURCE_SSL_VISION",        2),
    ("SSL_Source", "SSL_SOURCE_VISION_PROCESSOR",  3),
    ("SSL_Source", "SSL_SOURCE_GRSIM",             4),
    ("SSL_Source", "SSL_SOURCE_ERFORCE_SIM",       5),
];

// RoboCup-SSL/ssl-game-controller proto/ssl_gc_common.proto
//   @ 1e066894d3a9b952d82696eb55efa78c0832adee
//   (same: RoboCup-SSL/grSim src/proto/ssl_gc_common.proto
//   @ 07e4e118ac27472e06b07ba7b6c30c85c05b5031).
#[rustfmt::skip]
const GC_COMMON: &[Field] = &[
    ("RobotId", 1, "id",   "uint32",    "optional"),
    ("RobotId", 2, "team", "enum Team", "optional"),
];

#[rustfmt::skip]
const GC_COMMON_ENUMS: &[Value] = &[
    ("Team", "UNKNOWN",  0),
    ("Team", "YELLOW",   1),
    ("Team", "BLUE",     2),
    ("Division", "DIV_UNKNOWN",  0),
    ("Division", "DIV_A",        1),
    ("Division", "DIV_B",        2),
];

// RoboCup-SSL/ssl-game-controller proto/geom/ssl_gc_geometry.proto
//   @ 671c2937cfb1c3e89d45d59c750f7f3c3ac41e53.
#[rustfmt::skip]
const GC_GEOMETRY: &[Field] = &[
    ("Vector2", 1, "x", "float", "required"),
    ("Vector2", 2, "y", "float", "required"),
    ("Vector3", 1, "x", "float", "required"),
    ("Vector3", 2, "y", "float", "required"),
    ("Vector3", 3, "z", "float", "required"),
];

// RoboCup-SSL/ssl-game-controller proto/state/ssl_gc_referee_message.proto
//   @ 8c312d9d42c82074f50addbd8a42ab62a10eaf32
//   (same fields: RoboCup-SSL/ssl-protocol-defs proto/gamecontroller/ssl_gc_referee_message.proto
//   @ 4388dc72f61dc157bcc1ebf6b167aeb9a69d2694).
#[rustfmt::skip]
const GC_REFEREE: &[Field] = &[
    ("Referee", 18, "source_identifier",             "string",                         "optional"),
    ("Referee", 19, "match_type",                    "enum MatchType",                 "optional"),
    ("Referee",  1, "packet_timestamp",              "uint64",                         "required"),
    ("Referee",  2, "stage",                         "enum Referee.Stage",             "required"),
    ("Referee",  3, "stage_time_left",               "sint64",                         "optional"),
    ("Referee",  4, "command",                       "enum Referee.Command",           "required"),
    ("Referee",  5, "command_counter",               "uint32",                         "required"),
    ("Referee",  6, "command_timestamp",             "uint64",                         "required"),
    ("Referee",  7, "yellow",                        "message Referee.TeamInfo",       "required"),
    ("Referee",  8, "blue",                          "message Referee.TeamInfo",       "required"),
    ("Referee",  9, "designated_position",           "message Referee.Point",          "optional"),
    ("Referee", 10, "blue_team_on_positive_half",    "bool",                           "optional"),
    ("Referee", 12, "next_command",                  "enum Referee.Command",           "optional"),
    ("Referee", 16, "game_events",                   "message GameEvent",              "repeated"),
    ("Referee", 17, "game_event_proposals",          "message GameEventProposalGroup", "repeated"),
    ("Referee", 15, "current_action_time_remaining", "int64",                          "optional"),
    ("Referee", 20, "status_message",                "string",                         "optional"),
    ("Referee.TeamInfo",  1, "name",                            "string",         "required"),
    ("Referee.TeamInfo",  2, "score",                           "uint32",         "required"),
    ("Referee.TeamInfo",  3, "red_cards",                       "uint32",         "required"),
    ("Referee.TeamInfo",  4, "yellow_card_times",               "uint32",         "repeated packed"),
    ("Referee.TeamInfo",  5, "yellow_cards",                    "uint32",         "required"),
    ("Referee.TeamInfo",  6, "timeouts",                        "uint32",         "required"),
    ("Referee.TeamInfo",  7, "timeout_time",                    "uint32",         "required"),
    ("Referee.TeamInfo",  8, "goalkeeper",                      "uint32",         "required"),
    ("Referee.TeamInfo",  9, "foul_counter",                    "uint32",         "optional"),
    ("Referee.TeamInfo", 10, "ball_placement_failures",         "uint32",         "optional"),
    ("Referee.TeamInfo", 12, "can_place_ball",                  "bool",           "optional"),
    ("Referee.TeamInfo", 13, "max_allowed_bots",                "uint32",         "optional"),
    ("Referee.TeamInfo", 14, "bot_substitution_intent",         "bool",           "optional"),
    ("Referee.TeamInfo", 15, "ball_placement_failures_reached", "bool",           "optional"),
    ("Referee.TeamInfo", 16, "bot_substitution_allowed",        "bool",           "optional"),
    ("Referee.TeamInfo", 17, "bot_substitutions_left",          "uint32",         "optional"),
    ("Referee.TeamInfo", 18, "bot_substitution_time_left",      "uint32",         "optional"),
    ("Referee.TeamInfo", 19, "hull_color",                      "enum HullColor", "optional"),
    ("Referee.Point", 1, "x", "float", "required"),
    ("Referee.Point", 2, "y", "float", "required"),
    ("GameEventProposalGroup", 3, "id",          "string",            "optional"),
    ("GameEventProposalGroup", 1, "game_events", "message GameEvent", "repeated"),
    ("GameEventProposalGroup", 2, "accepted",    "bool",              "optional"),
];

#[rustfmt::skip]
const GC_REFEREE_ENUMS: &[Value] = &[
    ("Referee.Stage", "NORMAL_FIRST_HALF_PRE",   0),
    ("Referee.Stage", "NORMAL_FIRST_HALF",       1),
    ("Referee.Stage", "NORMAL_HALF_TIME",        2),
    ("Referee.Stage", "NORMAL_SECOND_HALF_PRE",  3),
    ("Referee.Stage", "NORMAL_SECOND_HALF",      4),
    ("Referee.Stage", "EXTRA_TIME_BREAK",        5),
    ("Referee.Stage", "EXTRA_FIRST_HALF_PRE",    6),
    ("Referee.Stage", "EXTRA_FIRST_HALF",        7),
    ("Referee.Stage", "EXTRA_HALF_TIME",         8),
    ("Referee.Stage", "EXTRA_SECOND_HALF_PRE",   9),
    ("Referee.Stage", "EXTRA_SECOND_HALF",      10),
    ("Referee.Stage", "PENALTY_SHOOTOUT_BREAK", 11),
    ("Referee.Stage", "PENALTY_SHOOTOUT",       12),
    ("Referee.Stage", "POST_GAME",              13),
    ("Referee.Command", "HALT",                    0),
    ("Referee.Command", "STOP",                    1),
    ("Referee.Command", "NORMAL_START",            2),
    ("Referee.Command", "FORCE_START",             3),
    ("Referee.Command", "PREPARE_KICKOFF_YELLOW",  4),
    ("Referee.Command", "PREPARE_KICKOFF_BLUE",    5),
    ("Referee.Command", "PREPARE_PENALTY_YELLOW",  6),
    ("Referee.Command", "PREPARE_PENALTY_BLUE",    7),
    ("Referee.Command", "DIRECT_FREE_YELLOW",      8),
    ("Referee.Command", "DIRECT_FREE_BLUE",        9),
    ("Referee.Command", "INDIRECT_FREE_YELLOW",   10),
    ("Referee.Command", "INDIRECT_FREE_BLUE",     11),
    ("Referee.Command", "TIMEOUT_YELLOW",         12),
    ("Referee.Command", "TIMEOUT_BLUE",           13),
    ("Referee.Command", "GOAL_YELLOW",            14),
    ("Referee.Command", "GOAL_BLUE",              15),
    ("Referee.Command", "BALL_PLACEMENT_YELLOW",  16),
    ("Referee.Command", "BALL_PLACEMENT_BLUE",    17),
    ("MatchType", "UNKNOWN_MATCH",      0),
    ("MatchType", "GROUP_PHASE",        1),
    ("MatchType", "ELIMINATION_PHASE",  2),
    ("MatchType", "FRIENDLY",           3),
    ("HullColor", "HULL_COLOR_UNKNOWN",  0),
    ("HullColor", "HULL_COLOR_DARK",     1),
    ("HullColor", "HULL_COLOR_LIGHT",    2),
];

// RoboCup-SSL/ssl-game-controller proto/state/ssl_gc_game_event.proto
//   @ 671c2937cfb1c3e89d45d59c750f7f3c3ac41e53
//   (same: RoboCup-SSL/ssl-protocol-defs proto/gamecontroller/ssl_gc_game_event.proto
//   @ 41ee8bb6186e1906a7d7621646c4bdfa0005a332).
#[rustfmt::skip]
const GC_GAME_EVENT: &[Field] = &[
    ("GameEvent", 50, "id",                                                "string",                                                 "optional"),
    ("GameEvent", 40, "type",                                              "enum GameEvent.Type",                                    "optional"),
    ("GameEvent", 41, "origin",                                            "string",                                                 "repeated"),
    ("GameEvent", 49, "created_timestamp",                                 "uint64",                                                 "optional"),
    ("GameEvent",  6, "ball_left_field_touch_line",                        "message GameEvent.BallLeftField",                        "oneof event"),
    ("GameEvent",  7, "ball_left_field_goal_line",                         "message GameEvent.BallLeftField",                        "oneof event"),
    ("GameEvent", 11, "aimless_kick",                                      "message GameEvent.AimlessKick",                          "oneof event"),
    ("GameEvent", 19, "attacker_too_close_to_defense_area",                "message GameEvent.AttackerTooCloseToDefenseArea",        "oneof event"),
    ("GameEvent", 31, "defender_in_defense_area",                          "message GameEvent.DefenderInDefenseArea",                "oneof event"),
    ("GameEvent", 43, "boundary_crossing",                                 "message GameEvent.BoundaryCrossing",                     "oneof event"),
    ("GameEvent", 13, "keeper_held_ball",                                  "message GameEvent.KeeperHeldBall",                       "oneof event"),
    ("GameEvent", 17, "bot_dribbled_ball_too_far",                         "message GameEvent.BotDribbledBallTooFar",                "oneof event"),
    ("GameEvent", 24, "bot_pushed_bot",                                    "message GameEvent.BotPushedBot",                         "oneof event"),
    ("GameEvent", 26, "bot_held_ball_deliberately",                        "message GameEvent.BotHeldBallDeliberately",              "oneof event"),
    ("GameEvent", 27, "bot_tipped_over",                                   "message GameEvent.BotTippedOver",                        "oneof event"),
    ("GameEvent", 51, "bot_dropped_parts",                                 "message GameEvent.BotDroppedParts",                      "oneof event"),
    ("GameEvent", 15, "attacker_touched_ball_in_defense_area",             "message GameEvent.AttackerTouchedBallInDefenseArea",     "oneof event"),
    ("GameEvent", 18, "bot_kicked_ball_too_fast",                          "message GameEvent.BotKickedBallTooFast",                 "oneof event"),
    ("GameEvent", 22, "bot_crash_unique",                                  "message GameEvent.BotCrashUnique",                       "oneof event"),
    ("GameEvent", 21, "bot_crash_drawn",                                   "message GameEvent.BotCrashDrawn",                        "oneof event"),
    ("GameEvent", 29, "defender_too_close_to_kick_point",                  "message GameEvent.DefenderTooCloseToKickPoint",          "oneof event"),
    ("GameEvent", 28, "bot_too_fast_in_stop",                              "message GameEvent.BotTooFastInStop",                     "oneof event"),
    ("GameEvent", 20, "bot_interfered_placement",                          "message GameEvent.BotInterferedPlacement",               "oneof event"),
    ("GameEvent", 39, "possible_goal",                                     "message GameEvent.Goal",                                 "oneof event"),
    ("GameEvent",  8, "goal",                                              "message GameEvent.Goal",                                 "oneof event"),
    ("GameEvent", 44, "invalid_goal",                                      "message GameEvent.Goal",                                 "oneof event"),
    ("GameEvent", 14, "attacker_double_touched_ball",                      "message GameEvent.AttackerDoubleTouchedBall",            "oneof event"),
    ("GameEvent",  5, "placement_succeeded",                               "message GameEvent.PlacementSucceeded",                   "oneof event"),
    ("GameEvent", 45, "penalty_kick_failed",                               "message GameEvent.PenaltyKickFailed",                    "oneof event"),
    ("GameEvent",  2, "no_progress_in_game",                               "message GameEvent.NoProgressInGame",                     "oneof event"),
    ("GameEvent",  3, "placement_failed",                                  "message GameEvent.PlacementFailed",                      "oneof event"),
    ("GameEvent", 32, "multiple_cards",                                    "message GameEvent.MultipleCards",                        "oneof event"),
    ("GameEvent", 34, "multiple_fouls",                                    "message GameEvent.MultipleFouls",                        "oneof event"),
    ("GameEvent", 37, "bot_substitution",                                  "message GameEvent.BotSubstitution",                      "oneof event"),
    ("GameEvent", 52, "excessive_bot_substitution",                        "message GameEvent.ExcessiveBotSubstitution",             "oneof event"),
    ("GameEvent", 38, "too_many_robots",                                   "message GameEvent.TooManyRobots",                        "oneof event"),
    ("GameEvent", 46, "challenge_flag",                                    "message GameEvent.ChallengeFlag",                        "oneof event"),
    ("GameEvent", 48, "challenge_flag_handled",                            "message GameEvent.ChallengeFlagHandled",                 "oneof event"),
    ("GameEvent", 47, "emergency_stop",                                    "message GameEvent.EmergencyStop",                        "oneof event"),
    ("GameEvent", 35, "unsporting_behavior_minor",                         "message GameEvent.UnsportingBehaviorMinor",              "oneof event"),
    ("GameEvent", 36, "unsporting_behavior_major",                         "message GameEvent.UnsportingBehaviorMajor",              "oneof event"),
    ("GameEvent",  1, "prepared",                                          "message GameEvent.Prepared",                             "oneof event"),
    ("GameEvent",  9, "indirect_goal",                                     "message GameEvent.IndirectGoal",                         "oneof event"),
    ("GameEvent", 10, "chipped_goal",                                      "message GameEvent.ChippedGoal",                          "oneof event"),
    ("GameEvent", 12, "kick_timeout",                                      "message GameEvent.KickTimeout",                          "oneof event"),
    ("GameEvent", 16, "attacker_touched_opponent_in_defense_area",         "message GameEvent.AttackerTouchedOpponentInDefenseArea", "oneof event"),
    ("GameEvent", 42, "attacker_touched_opponent_in_defense_area_skipped", "message GameEvent.AttackerTouchedOpponentInDefenseArea", "oneof event"),
    ("GameEvent", 23, "bot_crash_unique_skipped",                          "message GameEvent.BotCrashUnique",                       "oneof event"),
    ("GameEvent", 25, "bot_pushed_bot_skipped",                            "message GameEvent.BotPushedBot",                         "oneof event"),
    ("GameEvent", 30, "defender_in_defense_area_partially",                "message GameEvent.DefenderInDefenseAreaPartially",       "oneof event"),
    ("GameEvent", 33, "multiple_placement_failures",                       "message GameEvent.MultiplePlacementFailures",            "oneof event"),
    ("GameEvent.BallLeftField", 1, "by_team",  "enum Team",       "required"),
    ("GameEvent.BallLeftField", 2, "by_bot",   "uint32",          "optional"),
    ("GameEvent.BallLeftField", 3, "location", "message Vector2", "optional"),
    ("GameEvent.AimlessKick", 1, "by_team",       "enum Team",       "required"),
    ("GameEvent.AimlessKick", 2, "by_bot",        "uint32",          "optional"),
    ("GameEvent.AimlessKick", 3, "location",      "message Vector2", "optional"),
    ("GameEvent.AimlessKick", 4, "kick_location", "message Vector2", "optional"),
    ("GameEvent.Goal", 1, "by_team",            "enum Team",       "required"),
    ("GameEvent.Goal", 6, "kicking_team",       "enum Team",       "optional"),
    ("GameEvent.Goal", 2, "kicking_bot",        "uint32",          "optional"),
    ("GameEvent.Goal", 3, "location",           "message Vector2", "optional"),
    ("GameEvent.Goal", 4, "kick_location",      "message Vector2", "optional"),
    ("GameEvent.Goal", 5, "max_ball_height",    "float",           "optional"),
    ("GameEvent.Goal", 7, "num_robots_by_team", "uint32",          "optional"),
    ("GameEvent.Goal", 8, "last_touch_by_team", "uint64",          "optional"),
    ("GameEvent.Goal", 9, "message",            "string",          "optional"),
    ("GameEvent.IndirectGoal", 1, "by_team",       "enum Team",       "required"),
    ("GameEvent.IndirectGoal", 2, "by_bot",        "uint32",          "optional"),
    ("GameEvent.IndirectGoal", 3, "location",      "message Vector2", "optional"),
    ("GameEvent.IndirectGoal", 4, "kick_location", "message Vector2", "optional"),
    ("GameEvent.ChippedGoal", 1, "by_team",         "enum Team",       "required"),
    ("GameEvent.ChippedGoal", 2, "by_bot",          "uint32",          "optional"),
    ("GameEvent.ChippedGoal", 3, "location",        "message Vector2", "optional"),
    ("GameEvent.ChippedGoal", 4, "kick_location",   "message Vector2", "optional"),
    ("GameEvent.ChippedGoal", 5, "max_ball_height", "float",           "optional"),
    ("GameEvent.BotTooFastInStop", 1, "by_team",  "enum Team",       "required"),
    ("GameEvent.BotTooFastInStop", 2, "by_bot",   "uint32",          "optional"),
    ("GameEvent.BotTooFastInStop", 3, "location", "message Vector2", "optional"),
    ("GameEvent.BotTooFastInStop", 4, "speed",    "float",           "optional"),
    ("GameEvent.DefenderTooCloseToKickPoint", 1, "by_team",  "enum Team",       "required"),
    ("GameEvent.DefenderTooCloseToKickPoint", 2, "by_bot",   "uint32",          "optional"),
    ("GameEvent.DefenderTooCloseToKickPoint", 3, "location", "message Vector2", "optional"),
    ("GameEvent.DefenderTooCloseToKickPoint", 4, "distance", "float",           "optional"),
    ("GameEvent.BotCrashDrawn", 1, "bot_yellow",  "uint32",          "optional"),
    ("GameEvent.BotCrashDrawn", 2, "bot_blue",    "uint32",          "optional"),
    ("GameEvent.BotCrashDrawn", 3, "location",    "message Vector2", "optional"),
    ("GameEvent.BotCrashDrawn", 4, "crash_speed", "float",           "optional"),
    ("GameEvent.BotCrashDrawn", 5, "speed_diff",  "float",           "optional"),
    ("GameEvent.BotCrashDrawn", 6, "crash_angle", "float",           "optional"),
    ("GameEvent.BotCrashUnique", 1, "by_team",     "enum Team",       "required"),
    ("GameEvent.BotCrashUnique", 2, "violator",    "uint32",          "optional"),
    ("GameEvent.BotCrashUnique", 3, "victim",      "uint32",          "optional"),
    ("GameEvent.BotCrashUnique", 4, "location",    "message Vector2", "optional"),
    ("GameEvent.BotCrashUnique", 5, "crash_speed", "float",           "optional"),
    ("GameEvent.BotCrashUnique", 6, "speed_diff",  "float",           "optional"),
    ("GameEvent.BotCrashUnique", 7, "crash_angle", "float",           "optional"),
    ("GameEvent.BotPushedBot", 1, "by_team",         "enum Team",       "required"),
    ("GameEvent.BotPushedBot", 2, "violator",        "uint32",          "optional"),
    ("GameEvent.BotPushedBot", 3, "victim",          "uint32",          "optional"),
    ("GameEvent.BotPushedBot", 4, "location",        "message Vector2", "optional"),
    ("GameEvent.BotPushedBot", 5, "pushed_distance", "float",           "optional"),
    ("GameEvent.BotTippedOver", 1, "by_team",       "enum Team",       "required"),
    ("GameEvent.BotTippedOver", 2, "by_bot",        "uint32",          "optional"),
    ("GameEvent.BotTippedOver", 3, "location",      "message Vector2", "optional"),
    ("GameEvent.BotTippedOver", 4, "ball_location", "message Vector2", "optional"),
    ("GameEvent.BotDroppedParts", 1, "by_team",       "enum Team",       "required"),
    ("GameEvent.BotDroppedParts", 2, "by_bot",        "uint32",          "optional"),
    ("GameEvent.BotDroppedParts", 3, "location",      "message Vector2", "optional"),
    ("GameEvent.BotDroppedParts", 4, "ball_location", "message Vector2", "optional"),
    ("GameEvent.DefenderInDefenseArea", 1, "by_team",  "enum Team",       "required"),
    ("GameEvent.DefenderInDefenseArea", 2, "by_bot",   "uint32",          "optional"),
    ("GameEvent.DefenderInDefenseArea", 3, "location", "message Vector2", "optional"),
    ("GameEvent.DefenderInDefenseArea", 4, "distance", "float",           "optional"),
    ("GameEvent.DefenderInDefenseAreaPartially", 1, "by_team",       "enum Team",       "required"),
    ("GameEvent.DefenderInDefenseAreaPartially", 2, "by_bot",        "uint32",          "optional"),
    ("GameEvent.DefenderInDefenseAreaPartially", 3, "location",      "message Vector2", "optional"),
    ("GameEvent.DefenderInDefenseAreaPartially", 4, "distance",      "float",           "optional"),
    ("GameEvent.DefenderInDefenseAreaPartially", 5, "ball_location", "message Vector2", "optional"),
    ("GameEvent.AttackerTouchedBallInDefenseArea", 1, "by_team",  "enum Team",       "required"),
    ("GameEvent.AttackerTouchedBallInDefenseArea", 2, "by_bot",   "uint32",          "optional"),
    ("GameEvent.AttackerTouchedBallInDefenseArea", 3, "location", "message Vector2", "optional"),
    ("GameEvent.AttackerTouchedBallInDefenseArea", 4, "distance", "float",           "optional"),
    ("GameEvent.BotKickedBallTooFast", 1, "by_team",            "enum Team",       "required"),
    ("GameEvent.BotKickedBallTooFast", 2, "by_bot",             "uint32",          "optional"),
    ("GameEvent.BotKickedBallTooFast", 3, "location",           "message Vector2", "optional"),
    ("GameEvent.BotKickedBallTooFast", 4, "initial_ball_speed", "float",           "optional"),
    ("GameEvent.BotKickedBallTooFast", 5, "chipped",            "bool",            "optional"),
    ("GameEvent.BotDribbledBallTooFar", 1, "by_team", "enum Team",       "required"),
    ("GameEvent.BotDribbledBallTooFar", 2, "by_bot",  "uint32",          "optional"),
    ("GameEvent.BotDribbledBallTooFar", 3, "start",   "message Vector2", "optional"),
    ("GameEvent.BotDribbledBallTooFar", 4, "end",     "message Vector2", "optional"),
    ("GameEvent.AttackerTouchedOpponentInDefenseArea", 1, "by_team",  "enum Team",       "required"),
    ("GameEvent.AttackerTouchedOpponentInDefenseArea", 2, "by_bot",   "uint32",          "optional"),
    ("GameEvent.AttackerTouchedOpponentInDefenseArea", 4, "victim",   "uint32",          "optional"),
    ("GameEvent.AttackerTouchedOpponentInDefenseArea", 3, "location", "message Vector2", "optional"),
    ("GameEvent.AttackerDoubleTouchedBall", 1, "by_team",  "enum Team",       "required"),
    ("GameEvent.AttackerDoubleTouchedBall", 2, "by_bot",   "uint32",          "optional"),
    ("GameEvent.AttackerDoubleTouchedBall", 3, "location", "message Vector2", "optional"),
    ("GameEvent.AttackerTooCloseToDefenseArea", 1, "by_team",       "enum Team",       "required"),
    ("GameEvent.AttackerTooCloseToDefenseArea", 2, "by_bot",        "uint32",          "optional"),
    ("GameEvent.AttackerTooCloseToDefenseArea", 3, "location",      "message Vector2", "optional"),
    ("GameEvent.AttackerTooCloseToDefenseArea", 4, "distance",      "float",           "optional"),
    ("GameEvent.AttackerTooCloseToDefenseArea", 5, "ball_location", "message Vector2", "optional"),
    ("GameEvent.BotHeldBallDeliberately", 1, "by_team",  "enum Team",       "required"),
    ("GameEvent.BotHeldBallDeliberately", 2, "by_bot",   "uint32",          "optional"),
    ("GameEvent.BotHeldBallDeliberately", 3, "location", "message Vector2", "optional"),
    ("GameEvent.BotHeldBallDeliberately", 4, "duration", "float",           "optional"),
    ("GameEvent.BotInterferedPlacement", 1, "by_team",  "enum Team",       "required"),
    ("GameEvent.BotInterferedPlacement", 2, "by_bot",   "uint32",          "optional"),
    ("GameEvent.BotInterferedPlacement", 3, "location", "message Vector2", "optional"),
    ("GameEvent.MultipleCards", 1, "by_team", "enum Team", "required"),
    ("GameEvent.MultipleFouls", 1, "by_team",            "enum Team",         "required"),
    ("GameEvent.MultipleFouls", 2, "caused_game_events", "message GameEvent", "repeated"),
    ("GameEvent.MultiplePlacementFailures", 1, "by_team", "enum Team", "required"),
    ("GameEvent.KickTimeout", 1, "by_team",  "enum Team",       "required"),
    ("GameEvent.KickTimeout", 2, "location", "message Vector2", "optional"),
    ("GameEvent.KickTimeout", 3, "time",     "float",           "optional"),
    ("GameEvent.NoProgressInGame", 1, "location", "message Vector2", "optional"),
    ("GameEvent.NoProgressInGame", 2, "time",     "float",           "optional"),
    ("GameEvent.PlacementFailed", 1, "by_team",                  "enum Team", "required"),
    ("GameEvent.PlacementFailed", 2, "remaining_distance",       "float",     "optional"),
    ("GameEvent.PlacementFailed", 3, "nearest_own_bot_distance", "float",     "optional"),
    ("GameEvent.UnsportingBehaviorMinor", 1, "by_team", "enum Team", "required"),
    ("GameEvent.UnsportingBehaviorMinor", 2, "reason",  "string",    "required"),
    ("GameEvent.UnsportingBehaviorMajor", 1, "by_team", "enum Team", "required"),
    ("GameEvent.UnsportingBehaviorMajor", 2, "reason",  "string",    "required"),
    ("GameEvent.KeeperHeldBall", 1, "by_team",  "enum Team",       "required"),
    ("GameEvent.KeeperHeldBall", 2, "location", "message Vector2", "optional"),
    ("GameEvent.KeeperHeldBall", 3, "duration", "float",           "optional"),
    ("GameEvent.PlacementSucceeded", 1, "by_team",    "enum Team", "required"),
    ("GameEvent.PlacementSucceeded", 2, "time_taken", "float",     "optional"),
    ("GameEvent.PlacementSucceeded", 3, "precision",  "float",     "optional"),
    ("GameEvent.PlacementSucceeded", 4, "distance",   "float",     "optional"),
    ("GameEvent.Prepared", 1, "time_taken", "float", "optional"),
    ("GameEvent.BotSubstitution", 1, "by_team", "enum Team", "required"),
    ("GameEvent.ExcessiveBotSubstitution", 1, "by_team", "enum Team", "required"),
    ("GameEvent.ChallengeFlag", 1, "by_team", "enum Team", "required"),
    ("GameEvent.ChallengeFlagHandled", 1, "by_team",  "enum Team", "required"),
    ("GameEvent.ChallengeFlagHandled", 2, "accepted", "bool",      "required"),
    ("GameEvent.EmergencyStop", 1, "by_team", "enum Team", "required"),
    ("GameEvent.TooManyRobots", 1, "by_team",             "enum Team",       "required"),
    ("GameEvent.TooManyRobots", 2, "num_robots_allowed",  "int32",           "optional"),
    ("GameEvent.TooManyRobots", 3, "num_robots_on_field", "int32",           "optional"),
    ("GameEvent.TooManyRobots", 4, "ball_location",       "message Vector2", "optional"),
    ("GameEvent.BoundaryCrossing", 1, "by_team",  "enum Team",       "required"),
    ("GameEvent.BoundaryCrossing", 2, "location", "message Vector2", "optional"),
    ("GameEvent.PenaltyKickFailed", 1, "by_team",  "enum Team",       "required"),
    ("GameEvent.PenaltyKickFailed", 2, "location", "message Vector2", "optional"),
    ("GameEvent.PenaltyKickFailed", 3, "reason",   "string",          "optional"),
];

#[rustfmt::skip]
const GC_GAME_EVENT_ENUMS: &[Value] = &[
    ("GameEvent.Type", "UNKNOWN_GAME_EVENT_TYPE",                            0),
    ("GameEvent.Type", "BALL_LEFT_FIELD_TOUCH_LINE",                         6),
    ("GameEvent.Type", "BALL_LEFT_FIELD_GOAL_LINE",                          7),
    ("GameEvent.Type", "AIMLESS_KICK",                                      11),
    ("GameEvent.Type", "ATTACKER_TOO_CLOSE_TO_DEFENSE_AREA",                19),
    ("GameEvent.Type", "DEFENDER_IN_DEFENSE_AREA",                          31),
    ("GameEvent.Type", "BOUNDARY_CROSSING",                                 41),
    ("GameEvent.Type", "KEEPER_HELD_BALL",                                  13),
    ("GameEvent.Type", "BOT_DRIBBLED_BALL_TOO_FAR",                         17),
    ("GameEvent.Type", "BOT_PUSHED_BOT",                                    24),
    ("GameEvent.Type", "BOT_HELD_BALL_DELIBERATELY",                        26),
    ("GameEvent.Type", "BOT_TIPPED_OVER",                                   27),
    ("GameEvent.Type", "BOT_DROPPED_PARTS",                                 47),
    ("GameEvent.Type", "ATTACKER_TOUCHED_BALL_IN_DEFENSE_AREA",             15),
    ("GameEvent.Type", "BOT_KICKED_BALL_TOO_FAST",                          18),
    ("GameEvent.Type", "BOT_CRASH_UNIQUE",                                  22),
    ("GameEvent.Type", "BOT_CRASH_DRAWN",                                   21),
    ("GameEvent.Type", "DEFENDER_TOO_CLOSE_TO_KICK_POINT",                  29),
    ("GameEvent.Type", "BOT_TOO_FAST_IN_STOP",                              28),
    ("GameEvent.Type", "BOT_INTERFERED_PLACEMENT",                          20),
    ("GameEvent.Type", "EXCESSIVE_BOT_SUBSTITUTION",                        48),
    ("GameEvent.Type", "POSSIBLE_GOAL",                                     39),
    ("GameEvent.Type", "GOAL",                                               8),
    ("GameEvent.Type", "INVALID_GOAL",                                      42),
    ("GameEvent.Type", "ATTACKER_DOUBLE_TOUCHED_BALL",                      14),
    ("GameEvent.Type", "PLACEMENT_SUCCEEDED",                                5),
    ("GameEvent.Type", "PENALTY_KICK_FAILED",                               43),
    ("GameEvent.Type", "NO_PROGRESS_IN_GAME",                                2),
    ("GameEvent.Type", "PLACEMENT_FAILED",                                   3),
    ("GameEvent.Type", "MULTIPLE_CARDS",                                    32),
    ("GameEvent.Type", "MULTIPLE_FOULS",                                    34),
    ("GameEvent.Type", "BOT_SUBSTITUTION",                                  37),
    ("GameEvent.Type", "TOO_MANY_ROBOTS",                                   38),
    ("GameEvent.Type", "CHALLENGE_FLAG",                                    44),
    ("GameEvent.Type", "CHALLENGE_FLAG_HANDLED",                            46),
    ("GameEvent.Type", "EMERGENCY_STOP",                                    45),
    ("GameEvent.Type", "UNSPORTING_BEHAVIOR_MINOR",                         35),
    ("GameEvent.Type", "UNSPORTING_BEHAVIOR_MAJOR",                         36),
    ("GameEvent.Type", "PREPARED",                                           1),
    ("GameEvent.Type", "INDIRECT_GOAL",                                      9),
    ("GameEvent.Type", "CHIPPED_GOAL",                                      10),
    ("GameEvent.Type", "KICK_TIMEOUT",                                      12),
    ("GameEvent.Type", "ATTACKER_TOUCHED_OPPONENT_IN_DEFENSE_AREA",         16),
    ("GameEvent.Type", "ATTACKER_TOUCHED_OPPONENT_IN_DEFENSE_AREA_SKIPPED", 40),
    ("GameEvent.Type", "BOT_CRASH_UNIQUE_SKIPPED",                          23),
    ("GameEvent.Type", "BOT_PUSHED_BOT_SKIPPED",                            25),
    ("GameEvent.Type", "DEFENDER_IN_DEFENSE_AREA_PARTIALLY",                30),
    ("GameEvent.Type", "MULTIPLE_PLACEMENT_FAILURES",                       33),
];

// RoboCup-SSL/ssl-game-controller proto/tracker/ssl_vision_detection_tracked.proto
//   @ 671c2937cfb1c3e89d45d59c750f7f3c3ac41e53.
#[rustfmt::skip]
const TRACKED_DETECTION: &[Field] = &[
    ("TrackedBall", 1, "pos",        "message Vector3", "required"),
    ("TrackedBall", 2, "vel",        "message Vector3", "optional"),
    ("TrackedBall", 3, "visibility", "float",           "optional"),
    ("KickedBall", 1, "pos",             "message Vector2", "required"),
    ("KickedBall", 2, "vel",             "message Vector3", "required"),
    ("KickedBall", 3, "start_timestamp", "double",          "required"),
    ("KickedBall", 4, "stop_timestamp",  "double",          "optional"),
    ("KickedBall", 5, "stop_pos",        "message Vector2", "optional"),
    ("KickedBall", 6, "robot_id",        "message RobotId", "optional"),
    ("TrackedRobot", 1, "robot_id",    "message RobotId", "required"),
    ("TrackedRobot", 2, "pos",         "message Vector2", "required"),
    ("TrackedRobot", 3, "orientation", "float",           "required"),
    ("TrackedRobot", 4, "vel",         "message Vector2", "optional"),
    ("TrackedRobot", 5, "vel_angular", "float",           "optional"),
    ("TrackedRobot", 6, "visibility",  "float",           "optional"),
    ("TrackedFrame", 1, "frame_number", "uint32",               "required"),
    ("TrackedFrame", 2, "timestamp",    "double",               "required"),
    ("TrackedFrame", 3, "balls",        "message TrackedBall",  "repeated"),
    ("TrackedFrame", 4, "robots",       "message TrackedRobot", "repeated"),
    ("TrackedFrame", 5, "kicked_ball",  "message KickedBall",   "optional"),
    ("TrackedFrame", 6, "capabilities", "enum Capability",      "repeated"),
];

#[rustfmt::skip]
const TRACKED_DETECTION_ENUMS: &[Value] = &[
    ("Capability", "CAPABILITY_UNKNOWN",                0),
    ("Capability", "CAPABILITY_DETECT_FLYING_BALLS",    1),
    ("Capability", "CAPABILITY_DETECT_MULTIPLE_BALLS",  2),
    ("Capability", "CAPABILITY_DETECT_KICKED_BALLS",    3),
];

// RoboCup-SSL/ssl-game-controller proto/tracker/ssl_vision_wrapper_tracked.proto
//   @ 671c2937cfb1c3e89d45d59c750f7f3c3ac41e53.
#[rustfmt::skip]
const TRACKED_WRAPPER: &[Field] = &[
    ("TrackerWrapperPacket", 1, "uuid",          "string",               "required"),
    ("TrackerWrapperPacket", 2, "source_name",   "string",               "optional"),
    ("TrackerWrapperPacket", 3, "tracked_frame", "message TrackedFrame", "optional"),
];

// RoboCup-SSL/ssl-simulation-protocol pkg/sim/ssl_simulation_robot_control.pb.go
//   @ 4505b347e8e324799a7c86ce51533a9cb127088c
//   (= RoboCup-SSL/ssl-protocol-defs proto/simulation/ssl_simulation_robot_control.proto
//   @ 6153486a601696628e1cc88eddd8c1a4b79f4722).
#[rustfmt::skip]
const SIM_ROBOT_CONTROL: &[Field] = &[
    ("RobotCommand", 1, "id",             "uint32",                   "required"),
    ("RobotCommand", 2, "move_command",   "message RobotMoveCommand", "optional"),
    ("RobotCommand", 3, "kick_speed",     "float",                    "optional"),
    ("RobotCommand", 4, "kick_angle",     "float",                    "optional"),
    ("RobotCommand", 5, "dribbler_speed", "float",                    "optional"),
    ("RobotMoveCommand", 1, "wheel_velocity",  "message MoveWheelVelocity",  "oneof command"),
    ("RobotMoveCommand", 2, "local_velocity",  "message MoveLocalVelocity",  "oneof command"),
    ("RobotMoveCommand", 3, "global_velocity", "message MoveGlobalVelocity", "oneof command"),
    ("MoveWheelVelocity", 1, "front_right", "float", "required"),
    ("MoveWheelVelocity", 2, "back_right",  "float", "required"),
    ("MoveWheelVelocity", 3, "back_left",   "float", "required"),
    ("MoveWheelVelocity", 4, "front_left",  "float", "required"),
    ("MoveLocalVelocity", 1, "forward", "float", "required"),
    ("MoveLocalVelocity", 2, "left",    "float", "required"),
    ("MoveLocalVelocity", 3, "angular", "float", "required"),
    ("MoveGlobalVelocity", 1, "x",       "float", "required"),
    ("MoveGlobalVelocity", 2, "y",       "float", "required"),
    ("MoveGlobalVelocity", 3, "angular", "float", "required"),
    ("RobotControl", 1, "robot_commands", "message RobotCommand", "repeated"),
];

// RoboCup-SSL/ssl-simulation-protocol pkg/sim/ssl_simulation_robot_feedback.pb.go
//   @ 4505b347e8e324799a7c86ce51533a9cb127088c
//   (= RoboCup-SSL/ssl-protocol-defs proto/simulation/ssl_simulation_robot_feedback.proto
//   @ 6153486a601696628e1cc88eddd8c1a4b79f4722).
#[rustfmt::skip]
const SIM_ROBOT_FEEDBACK: &[Field] = &[
    ("RobotFeedback", 1, "id",                    "uint32",                      "required"),
    ("RobotFeedback", 2, "dribbler_ball_contact", "bool",                        "optional"),
    ("RobotFeedback", 3, "custom",                "message google.protobuf.Any", "optional"),
    ("RobotControlResponse", 1, "errors",   "message SimulatorError", "repeated"),
    ("RobotControlResponse", 2, "feedback", "message RobotFeedback",  "repeated"),
];

// RoboCup-SSL/ssl-simulation-protocol pkg/sim/ssl_simulation_error.pb.go
//   @ 4505b347e8e324799a7c86ce51533a9cb127088c
//   (= RoboCup-SSL/ssl-protocol-defs proto/simulation/ssl_simulation_error.proto
//   @ 6153486a601696628e1cc88eddd8c1a4b79f4722). No enums.
#[rustfmt::skip]
const SIM_ERROR: &[Field] = &[
    ("SimulatorError", 1, "code",    "string", "optional"),
    ("SimulatorError", 2, "message", "string", "optional"),
];

// RoboCup-SSL/ssl-simulation-protocol pkg/sim/ssl_simulation_config.pb.go
//   @ a9b3ab1882c490924dc10e44a26f446558045142
//   (= RoboCup-SSL/ssl-protocol-defs proto/simulation/ssl_simulation_config.proto
//   @ 41ee8bb6186e1906a7d7621646c4bdfa0005a332).
#[rustfmt::skip]
const SIM_CONFIG: &[Field] = &[
    ("RobotLimits", 1, "acc_speedup_absolute_max", "float", "optional"),
    ("RobotLimits", 2, "acc_speedup_angular_max",  "float", "optional"),
    ("RobotLimits", 3, "acc_brake_absolute_max",   "float", "optional"),
    ("RobotLimits", 4, "acc_brake_angular_max",    "float", "optional"),
    ("RobotLimits", 5, "vel_absolute_max",         "float", "optional"),
    ("RobotLimits", 6, "vel_angular_max",          "float", "optional"),
    ("RobotWheelAngles", 1, "front_right", "float", "required"),
    ("RobotWheelAngles", 2, "back_right",  "float", "required"),
    ("RobotWheelAngles", 3, "back_left",   "float", "required"),
    ("RobotWheelAngles", 4, "front_left",  "float", "required"),
    ("RobotSpecs",  1, "id",                    "message RobotId",             "required"),
    ("RobotSpecs",  2, "radius",                "float",                       "optional"),
    ("RobotSpecs",  3, "height",                "float",                       "optional"),
    ("RobotSpecs",  4, "mass",                  "float",                       "optional"),
    ("RobotSpecs",  7, "max_linear_kick_speed", "float",                       "optional"),
    ("RobotSpecs",  8, "max_chip_kick_speed",   "float",                       "optional"),
    ("RobotSpecs",  9, "center_to_dribbler",    "float",                       "optional"),
    ("RobotSpecs", 10, "limits",                "message RobotLimits",         "optional"),
    ("RobotSpecs", 13, "wheel_angles",          "message RobotWheelAngles",    "optional"),
    ("RobotSpecs", 14, "custom",                "message google.protobuf.Any", "repeated"),
    ("RealismConfig", 1, "custom", "message google.protobuf.Any", "repeated"),
    ("SimulatorConfig", 1, "geometry",       "message SSL_GeometryData", "optional"),
    ("SimulatorConfig", 2, "robot_specs",    "message RobotSpecs",       "repeated"),
    ("SimulatorConfig", 3, "realism_config", "message RealismConfig",    "optional"),
    ("SimulatorConfig", 4, "vision_port",    "uint32",                   "optional"),
];

// RoboCup-SSL/ssl-simulation-protocol pkg/sim/ssl_simulation_control.pb.go
//   @ 3ca327f60d994668a4340455b73feb8d30863f10
//   (= proto/ssl_simulation_control.proto @ 580fd1e79689aa2fbfd305593c4fa347aa00de1c
//   = RoboCup-SSL/ssl-protocol-defs proto/simulation/ssl_simulation_control.proto
//   @ 4388dc72f61dc157bcc1ebf6b167aeb9a69d2694).
#[rustfmt::skip]
const SIM_CONTROL: &[Field] = &[
    ("TeleportBall", 1, "x",               "float", "optional"),
    ("TeleportBall", 2, "y",               "float", "optional"),
    ("TeleportBall", 3, "z",               "float", "optional"),
    ("TeleportBall", 4, "vx",              "float", "optional"),
    ("TeleportBall", 5, "vy",              "float", "optional"),
    ("TeleportBall", 6, "vz",              "float", "optional"),
    ("TeleportBall", 7, "teleport_safely", "bool",  "optional"),
    ("TeleportBall", 8, "roll",            "bool",  "optional"),
    ("TeleportBall", 9, "by_force",        "bool",  "optional"),
    ("TeleportRobot", 1, "id",          "message RobotId", "required"),
    ("TeleportRobot", 2, "x",           "float",           "optional"),
    ("TeleportRobot", 3, "y",           "float",           "optional"),
    ("TeleportRobot", 4, "orientation", "float",           "optional"),
    ("TeleportRobot", 5, "v_x",         "float",           "optional"),
    ("TeleportRobot", 6, "v_y",         "float",           "optional"),
    ("TeleportRobot", 7, "v_angular",   "float",           "optional"),
    ("TeleportRobot", 8, "present",     "bool",            "optional"),
    ("TeleportRobot", 9, "by_force",    "bool",            "optional"),
    ("SimulatorControl", 1, "teleport_ball",    "message TeleportBall",  "optional"),
    ("SimulatorControl", 2, "teleport_robot",   "message TeleportRobot", "repeated"),
    ("SimulatorControl", 3, "simulation_speed", "float",                 "optional"),
    ("SimulatorCommand", 1, "control", "message SimulatorControl", "optional"),
    ("SimulatorCommand", 2, "config",  "message SimulatorConfig",  "optional"),
    ("SimulatorResponse", 1, "errors", "message SimulatorError", "repeated"),
];

// RoboCup-SSL/ssl-simulation-protocol pkg/sim/ssl_simulation_synchronous.pb.go
//   @ 4505b347e8e324799a7c86ce51533a9cb127088c
//   (= RoboCup-SSL/ssl-protocol-defs proto/simulation/ssl_simulation_synchronous.proto
//   @ 6153486a601696628e1cc88eddd8c1a4b79f4722).
#[rustfmt::skip]
const SIM_SYNCHRONOUS: &[Field] = &[
    ("SimulationSyncRequest", 1, "sim_step",          "float",                    "optional"),
    ("SimulationSyncRequest", 2, "simulator_command", "message SimulatorCommand", "optional"),
    ("SimulationSyncRequest", 3, "robot_control",     "message RobotControl",     "optional"),
    ("SimulationSyncResponse", 1, "detection",              "message SSL_DetectionFrame",   "repeated"),
    ("SimulationSyncResponse", 2, "robot_control_response", "message RobotControlResponse", "optional"),
];

// Classic grSim layout (UPSTREAM.md G2): RoboCup-SSL/grSim's generated C++
//   proto/grSim_Commands.pb.h @ c2062c6287938c7ab27537f79e0d511d9b2cb484
//   (kVeltangentFieldNumber = 4 … kWheel4FieldNumber = 12). The stored
//   src/proto/grSim_Commands.proto @ 69967e4c7bb2cc377c63c7be4d8d83cc57e633ad (G1) has a
//   `triggermode` at 4 and every later field one higher; grSim's src/sslworld.cpp
//   @ 90f891fb6dfbeb685dc1bb8161c72a0bcf57afd6 never reads it.
#[rustfmt::skip]
const GRSIM_COMMANDS: &[Field] = &[
    ("grSim_Robot_Command",  1, "id",          "uint32", "required"),
    ("grSim_Robot_Command",  2, "kickspeedx",  "float",  "required"),
    ("grSim_Robot_Command",  3, "kickspeedz",  "float",  "required"),
    ("grSim_Robot_Command",  4, "veltangent",  "float",  "required"),
    ("grSim_Robot_Command",  5, "velnormal",   "float",  "required"),
    ("grSim_Robot_Command",  6, "velangular",  "float",  "required"),
    ("grSim_Robot_Command",  7, "spinner",     "bool",   "required"),
    ("grSim_Robot_Command",  8, "wheelsspeed", "bool",   "required"),
    ("grSim_Robot_Command",  9, "wheel1",      "float",  "optional"),
    ("grSim_Robot_Command", 10, "wheel2",      "float",  "optional"),
    ("grSim_Robot_Command", 11, "wheel3",      "float",  "optional"),
    ("grSim_Robot_Command", 12, "wheel4",      "float",  "optional"),
    ("grSim_Commands", 1, "timestamp",      "double",                      "required"),
    ("grSim_Commands", 2, "isteamyellow",   "bool",                        "required"),
    ("grSim_Commands", 3, "robot_commands", "message grSim_Robot_Command", "repeated"),
];

// Current grSim layout as UPSTREAM.md 4.2 infers it: the names RoboCup-SSL/grSim
//   src/sslworld.cpp @ 90f891fb6dfbeb685dc1bb8161c72a0bcf57afd6 reads, numbered as
//   RoboTeamTwente/roboteam_suite proto/grSim_Replacement.proto
//   @ 17686da7435d11efa379e97eebc278e2d207453f (fields 1-5 and 1-4). The only stored upstream
//   .proto (@ 0a9b16d50ff8415332775344579bfd56c612aa25) is an obsolete layout; turnon = 6
//   is not confirmed from a stored upstream .proto.
#[rustfmt::skip]
const GRSIM_REPLACEMENT: &[Field] = &[
    ("grSim_RobotReplacement", 1, "x",          "double", "required"),
    ("grSim_RobotReplacement", 2, "y",          "double", "required"),
    ("grSim_RobotReplacement", 3, "dir",        "double", "required"),
    ("grSim_RobotReplacement", 4, "id",         "uint32", "required"),
    ("grSim_RobotReplacement", 5, "yellowteam", "bool",   "required"),
    ("grSim_RobotReplacement", 6, "turnon",     "bool",   "optional"),
    ("grSim_BallReplacement", 1, "x",  "double", "optional"),
    ("grSim_BallReplacement", 2, "y",  "double", "optional"),
    ("grSim_BallReplacement", 3, "vx", "double", "optional"),
    ("grSim_BallReplacement", 4, "vy", "double", "optional"),
    ("grSim_Replacement", 1, "ball",   "message grSim_BallReplacement",  "optional"),
    ("grSim_Replacement", 2, "robots", "message grSim_RobotReplacement", "repeated"),
];

// RoboCup-SSL/grSim src/proto/grSim_Packet.proto @ 0a9b16d50ff8415332775344579bfd56c612aa25.
#[rustfmt::skip]
const GRSIM_PACKET: &[Field] = &[
    ("grSim_Packet", 1, "commands",    "message grSim_Commands",    "optional"),
    ("grSim_Packet", 2, "replacement", "message grSim_Replacement", "optional"),
];

// ---------------------------------------------------------------------------------------
// Our side, from the compiled descriptor set.

/// Our messages and enums by full name, with the file that defines each.
struct Ours {
    messages: BTreeMap<String, (String, DescriptorProto)>,
    enums: BTreeMap<String, (String, EnumDescriptorProto)>,
}

impl Ours {
    fn load() -> Self {
        let set = FileDescriptorSet::decode(FILE_DESCRIPTOR_SET)
            .expect("FILE_DESCRIPTOR_SET is an encoded FileDescriptorSet");
        let mut ours = Ours { messages: BTreeMap::new(), enums: BTreeMap::new() };
        for file in &set.file {
            // The imported well-known types (google/protobuf/any.proto) are protobuf's.
            if file.name().starts_with("google/protobuf/") {
                continue;
            }
            let prefix = if file.package().is_empty() {
                String::new()
            } else {
                format!("{}.", file.package())
            };
            for e in &file.enum_type {
                ours.enums.insert(format!("{prefix}{}", e.name()), (file.name().into(), e.clone()));
            }
            for m in &file.message_type {
                ours.add_message(file.name(), &prefix, m);
            }
        }
        ours
    }

    fn add_message(&mut self, file: &str, prefix: &str, m: &DescriptorProto) {
        let name = format!("{prefix}{}", m.name());
        for e in &m.enum_type {
            self.enums.insert(format!("{name}.{}", e.name()), (file.into(), e.clone()));
        }
        for nested in &m.nested_type {
            self.add_message(file, &format!("{name}."), nested);
        }
        self.messages.insert(name, (file.into(), m.clone()));
    }
}

/// Our name of an upstream message or enum.
fn our_name(upstream: &str) -> &str {
    RENAMED_TYPES.iter().find(|r| r.0 == upstream).map_or(upstream, |r| r.1)
}

/// An upstream message or enum as failure messages show it.
fn shown(upstream: &str) -> String {
    match our_name(upstream) {
        ours if ours == upstream => upstream.to_string(),
        ours => format!("{upstream} (ours {ours})"),
    }
}

/// An upstream type with the referenced message or enum under our name.
fn our_type_of_upstream(ty: &str) -> String {
    match ty.split_once(' ') {
        Some((kind, name)) => format!("{kind} {}", our_name(name)),
        None => ty.to_string(),
    }
}

fn our_type(f: &FieldDescriptorProto) -> String {
    let referenced = || f.type_name().trim_start_matches('.').to_string();
    match f.r#type() {
        Type::Double => "double".into(),
        Type::Float => "float".into(),
        Type::Int64 => "int64".into(),
        Type::Uint64 => "uint64".into(),
        Type::Int32 => "int32".into(),
        Type::Fixed64 => "fixed64".into(),
        Type::Fixed32 => "fixed32".into(),
        Type::Bool => "bool".into(),
        Type::String => "string".into(),
        Type::Group => format!("group {}", referenced()),
        Type::Message => format!("message {}", referenced()),
        Type::Bytes => "bytes".into(),
        Type::Uint32 => "uint32".into(),
        Type::Enum => format!("enum {}", referenced()),
        Type::Sfixed32 => "sfixed32".into(),
        Type::Sfixed64 => "sfixed64".into(),
        Type::Sint32 => "sint32".into(),
        Type::Sint64 => "sint64".into(),
    }
}

fn our_label(m: &DescriptorProto, f: &FieldDescriptorProto) -> String {
    if let Some(index) = f.oneof_index
        && !f.proto3_optional()
    {
        let oneof = m.oneof_decl.get(index as usize).map_or("?", |o| o.name());
        return format!("oneof {oneof}");
    }
    match f.label() {
        Label::Optional => "optional".into(),
        Label::Required => "required".into(),
        Label::Repeated if f.options.as_ref().is_some_and(|o| o.packed()) => {
            "repeated packed".into()
        }
        Label::Repeated => "repeated".into(),
    }
}

/// `label type name` of one of our fields.
fn describe(m: &DescriptorProto, f: &FieldDescriptorProto) -> String {
    format!("{} {} {}", our_label(m, f), our_type(f), f.name())
}

fn upstream_fields() -> impl Iterator<Item = (&'static str, &'static Field)> {
    UPSTREAM.iter().flat_map(|(file, fields, _)| fields.iter().map(move |f| (*file, f)))
}

fn upstream_values() -> impl Iterator<Item = (&'static str, &'static Value)> {
    UPSTREAM.iter().flat_map(|(file, _, values)| values.iter().map(move |v| (*file, v)))
}

fn upstream_messages() -> BTreeMap<&'static str, &'static str> {
    upstream_fields().map(|(file, f)| (f.0, file)).collect()
}

fn upstream_enums() -> BTreeMap<&'static str, &'static str> {
    upstream_values().map(|(file, v)| (v.0, file)).collect()
}

/// The numbers upstream uses or reserves in `message`.
fn upstream_numbers(message: &str) -> BTreeSet<u32> {
    let used = upstream_fields().filter(|(_, f)| f.0 == message).map(|(_, f)| f.1);
    let reserved = UPSTREAM_RESERVED.iter().filter(|r| r.0 == message).flat_map(|r| r.1.iter());
    used.chain(reserved.copied()).collect()
}

fn missing_message_allowed(message: &str) -> bool {
    ALLOWED_MISSING_MESSAGES.iter().any(|m| m.0 == message)
}

fn report(what: &str, problems: &[String]) {
    assert!(problems.is_empty(), "{} {what}:\n  {}", problems.len(), problems.join("\n  "));
}

/// Checks `message` exists in ours, in `file`; records one problem per message otherwise.
fn find_message<'a>(
    ours: &'a Ours,
    file: &str,
    message: &str,
    reported: &mut BTreeSet<String>,
    problems: &mut Vec<String>,
) -> Option<&'a DescriptorProto> {
    match ours.messages.get(our_name(message)) {
        None => {
            if !missing_message_allowed(message) && reported.insert(message.to_string()) {
                problems
                    .push(format!("{}: upstream message in {file}, ours has none", shown(message)));
            }
            None
        }
        Some((our_file, m)) => {
            if our_file != file && reported.insert(message.to_string()) {
                problems
                    .push(format!("{}: upstream in {file}, ours in {our_file}", shown(message)));
            }
            Some(m)
        }
    }
}

// ---------------------------------------------------------------------------------------
// The checks.

#[test]
fn the_upstream_tables_are_consistent() {
    const TYPES: &[&str] = &[
        "double", "float", "int32", "uint32", "int64", "uint64", "sint32", "sint64", "fixed32",
        "fixed64", "sfixed32", "sfixed64", "bool", "string", "bytes",
    ];
    let messages = upstream_messages();
    let enums = upstream_enums();
    let mut problems = Vec::new();
    let mut numbers = BTreeSet::new();
    let mut names = BTreeSet::new();
    let mut files = BTreeMap::new();
    for (file, &(message, number, name, ty, label)) in upstream_fields() {
        if !numbers.insert((message, number)) {
            problems.push(format!("{message} field {number} is listed twice"));
        }
        if !names.insert((message, name)) {
            problems.push(format!("{message} field {name} is listed twice"));
        }
        if *files.entry(message).or_insert(file) != file {
            problems.push(format!("{message} is listed in two files"));
        }
        let type_known = match ty.split_once(' ') {
            None => TYPES.contains(&ty),
            Some(("enum", e)) => enums.contains_key(e),
            Some(("message", m)) => {
                messages.contains_key(m) || UNPINNED_UPSTREAM_TYPES.iter().any(|u| u.0 == m)
            }
            Some(_) => false,
        };
        if !type_known {
            problems.push(format!("{message} field {number}: unknown type {ty}"));
        }
        let label_known = ["optional", "required", "repeated", "repeated packed"].contains(&label)
            || label.strip_prefix("oneof ").is_some_and(|o| !o.is_empty());
        if !label_known {
            problems.push(format!("{message} field {number}: unknown label {label}"));
        }
    }
    let mut values = BTreeSet::new();
    let mut value_names = BTreeSet::new();
    for (file, &(e, name, number)) in upstream_values() {
        if !values.insert((e, number)) {
            problems.push(format!("enum {e} value {number} is listed twice"));
        }
        if !value_names.insert((e, name)) {
            problems.push(format!("enum {e} value {name} is listed twice"));
        }
        if messages.contains_key(e) || *files.entry(e).or_insert(file) != file {
            problems.push(format!("{e} is listed twice (as two enums or an enum and a message)"));
        }
    }
    let is_upstream_field = |m: &str, n: u32| numbers.contains(&(m, n));
    for &(m, n, _) in ALLOWED_MISSING_FIELDS {
        if !is_upstream_field(m, n) {
            problems.push(format!("ALLOWED_MISSING_FIELDS: {m} field {n} is not upstream's"));
        }
    }
    for &(m, _) in ALLOWED_MISSING_MESSAGES {
        if !messages.contains_key(m) {
            problems.push(format!("ALLOWED_MISSING_MESSAGES: {m} is not upstream's"));
        }
    }
    for &(m, n, upstream, _, _) in NAMES_MAY_DIFFER {
        if !upstream_fields().any(|(_, f)| f.0 == m && f.1 == n && f.2 == upstream) {
            problems.push(format!("NAMES_MAY_DIFFER: {m} field {n} is not upstream's {upstream}"));
        }
    }
    for &(m, n, _) in UPSTREAM_DEFAULTS {
        if !is_upstream_field(m, n) {
            problems.push(format!("UPSTREAM_DEFAULTS: {m} field {n} is not upstream's"));
        }
    }
    for &(m, reserved) in UPSTREAM_RESERVED {
        for &n in reserved {
            if is_upstream_field(m, n) {
                problems.push(format!("UPSTREAM_RESERVED: {m} field {n} is in use upstream"));
            }
        }
    }
    for &(m, n, name, _) in ALLOWED_EXTRA_FIELDS {
        if upstream_numbers(m).contains(&n) {
            problems.push(format!(
                "ALLOWED_EXTRA_FIELDS: {m} field {n} ({name}) is a number upstream uses or reserves"
            ));
        }
    }
    for &(e, name, n, _) in ALLOWED_EXTRA_VALUES {
        if values.contains(&(e, n)) {
            problems
                .push(format!("ALLOWED_EXTRA_VALUES: enum {e} value {n} ({name}) is upstream's"));
        }
    }
    for &(name, _) in OURS_ONLY {
        let upstream = RENAMED_TYPES.iter().find(|r| r.1 == name).map_or(name, |r| r.0);
        if messages.contains_key(upstream) || enums.contains_key(upstream) {
            problems.push(format!("OURS_ONLY: {name} is upstream's"));
        }
    }
    report("inconsistencies in the upstream tables of this test", &problems);
}

#[test]
fn every_upstream_field_is_ours_with_the_same_number_type_and_label() {
    let ours = Ours::load();
    let mut problems = Vec::new();
    let mut reported = BTreeSet::new();
    for (file, &(message, number, name, ty, label)) in upstream_fields() {
        let Some(m) = find_message(&ours, file, message, &mut reported, &mut problems) else {
            continue;
        };
        let Some(f) = m.field.iter().find(|f| f.number() == number as i32) else {
            if !ALLOWED_MISSING_FIELDS.iter().any(|a| a.0 == message && a.1 == number) {
                problems.push(format!(
                    "{} field {number}: upstream {label} {ty} {name}, ours has no field {number}",
                    shown(message)
                ));
            }
            continue;
        };
        if our_type(f) != our_type_of_upstream(ty) || our_label(m, f) != label {
            problems.push(format!(
                "{} field {number}: upstream {label} {ty} {name}, ours {}",
                shown(message),
                describe(m, f)
            ));
        } else if f.name() != name
            && !NAMES_MAY_DIFFER.iter().any(|d| d.0 == message && d.1 == number && d.3 == f.name())
        {
            problems.push(format!(
                "{} field {number}: upstream name {name}, ours {} (number, type and label agree; \
                 list it in NAMES_MAY_DIFFER if the name is meant to differ)",
                shown(message),
                f.name()
            ));
        }
    }
    report("upstream fields differ in ours", &problems);
}

#[test]
fn our_defaults_are_upstreams() {
    let ours = Ours::load();
    let mut problems = Vec::new();
    for (_, &(message, number, name, ty, _)) in upstream_fields() {
        let Some((_, m)) = ours.messages.get(our_name(message)) else { continue };
        let Some(f) = m.field.iter().find(|f| f.number() == number as i32) else { continue };
        let upstream = UPSTREAM_DEFAULTS.iter().find(|d| d.0 == message && d.1 == number);
        let upstream = upstream.map(|d| d.2);
        let same = match (upstream, f.default_value.as_deref()) {
            (None, None) => true,
            (Some(u), Some(o)) if matches!(ty, "float" | "double") => {
                u.parse::<f64>().ok().is_some_and(|u| o.parse::<f64>().ok() == Some(u))
            }
            (u, o) => u == o,
        };
        if !same {
            problems.push(format!(
                "{} field {number} ({name}): upstream default {}, ours {}",
                shown(message),
                upstream.unwrap_or("none"),
                f.default_value.as_deref().unwrap_or("none")
            ));
        }
    }
    report("defaults differ from upstream", &problems);
}

#[test]
fn every_upstream_enum_value_is_ours_with_the_same_number() {
    let ours = Ours::load();
    let mut problems = Vec::new();
    let mut reported = BTreeSet::new();
    for (file, &(e, name, number)) in upstream_values() {
        let Some((our_file, our_enum)) = ours.enums.get(our_name(e)) else {
            if reported.insert(e) {
                problems.push(format!("enum {}: upstream in {file}, ours has none", shown(e)));
            }
            continue;
        };
        if our_file != file && reported.insert(e) {
            problems.push(format!("enum {}: upstream in {file}, ours in {our_file}", shown(e)));
        }
        match our_enum.value.iter().find(|v| v.number() == number) {
            Some(v) if v.name() == name => {}
            Some(v) => problems.push(format!(
                "enum {} value {number}: upstream {name}, ours {}",
                shown(e),
                v.name()
            )),
            None => {
                let elsewhere = our_enum
                    .value
                    .iter()
                    .find(|v| v.name() == name)
                    .map_or(String::new(), |v| format!(" (ours has {name} = {})", v.number()));
                problems.push(format!(
                    "enum {}: upstream {name} = {number}, ours has no value {number}{elsewhere}",
                    shown(e)
                ));
            }
        }
    }
    report("upstream enum values differ in ours", &problems);
}

#[test]
fn our_extra_fields_and_values_sit_on_free_numbers_and_are_listed() {
    let ours = Ours::load();
    let mut problems = Vec::new();
    for (message, _) in upstream_messages() {
        let Some((_, m)) = ours.messages.get(our_name(message)) else { continue };
        let used = upstream_numbers(message);
        let reserved: BTreeSet<u32> = UPSTREAM_RESERVED
            .iter()
            .filter(|r| r.0 == message)
            .flat_map(|r| r.1.iter().copied())
            .collect();
        for f in &m.field {
            let number = f.number() as u32;
            if reserved.contains(&number) {
                problems.push(format!(
                    "{} field {number}: ours {}, but upstream reserves {number}",
                    shown(message),
                    describe(m, f)
                ));
            } else if !used.contains(&number)
                && !ALLOWED_EXTRA_FIELDS
                    .iter()
                    .any(|a| a.0 == message && a.1 == number && a.2 == f.name())
            {
                problems.push(format!(
                    "{} field {number}: ours {}, upstream has no field {number} (list it in \
                     ALLOWED_EXTRA_FIELDS with a reason if the extension is meant)",
                    shown(message),
                    describe(m, f)
                ));
            }
        }
    }
    for &(message, number, name, _) in ALLOWED_EXTRA_FIELDS {
        let present = ours.messages.get(our_name(message)).is_some_and(|(_, m)| {
            m.field.iter().any(|f| f.number() == number as i32 && f.name() == name)
        });
        if !present {
            problems.push(format!(
                "ALLOWED_EXTRA_FIELDS lists {message} field {number} {name}, which ours lacks"
            ));
        }
    }
    for (e, _) in upstream_enums() {
        let Some((_, our_enum)) = ours.enums.get(our_name(e)) else { continue };
        let used: BTreeSet<i32> = upstream_values().filter(|v| v.1.0 == e).map(|v| v.1.2).collect();
        for v in &our_enum.value {
            let listed = ALLOWED_EXTRA_VALUES
                .iter()
                .any(|a| a.0 == e && a.1 == v.name() && a.2 == v.number());
            if !used.contains(&v.number()) && !listed {
                problems.push(format!(
                    "enum {}: ours {} = {}, upstream has no value {} (list it in \
                     ALLOWED_EXTRA_VALUES with a reason if the extension is meant)",
                    shown(e),
                    v.name(),
                    v.number(),
                    v.number()
                ));
            }
        }
    }
    for &(e, name, number, _) in ALLOWED_EXTRA_VALUES {
        let present = ours.enums.get(our_name(e)).is_some_and(|(_, en)| {
            en.value.iter().any(|v| v.number() == number && v.name() == name)
        });
        if !present {
            problems.push(format!(
                "ALLOWED_EXTRA_VALUES lists {e} {name} = {number}, which ours lacks"
            ));
        }
    }
    report("extensions of ours are not on free, listed numbers", &problems);
}

#[test]
fn every_message_and_enum_of_ours_is_upstream_or_listed() {
    let ours = Ours::load();
    let upstream: BTreeSet<&str> =
        upstream_messages().into_keys().chain(upstream_enums().into_keys()).map(our_name).collect();
    let mut problems = Vec::new();
    let kinds = ours
        .messages
        .iter()
        .map(|(name, (file, _))| ("message", name, file))
        .chain(ours.enums.iter().map(|(name, (file, _))| ("enum", name, file)));
    for (kind, name, file) in kinds {
        if !upstream.contains(name.as_str()) && !OURS_ONLY.iter().any(|o| o.0 == name) {
            problems.push(format!(
                "{kind} {name} (ours, in {file}) is not upstream's and not listed in OURS_ONLY"
            ));
        }
    }
    for &(name, _) in OURS_ONLY {
        if !ours.messages.contains_key(name) && !ours.enums.contains_key(name) {
            problems.push(format!("OURS_ONLY lists {name}, which ours lacks"));
        }
    }
    report("types of ours are neither upstream's nor listed", &problems);
}

// RoboCup-SSL/ssl-game-controller proto/rcon/ssl_gc_rcon.proto
//   @ 671c2937cfb1c3e89d45d59c750f7f3c3ac41e53.
#[rustfmt::skip]
const GC_RCON: &[Field] = &[
    ("ControllerReply", 1, "status_code",  "enum ControllerReply.StatusCode",   "optional"),
    ("ControllerReply", 2, "reason",       "string",                            "optional"),
    ("ControllerReply", 3, "next_token",   "string",                            "optional"),
    ("ControllerReply", 4, "verification", "enum ControllerReply.Verification", "optional"),
    ("Signature",       1, "token",        "string",                            "required"),
    ("Signature",       2, "pkcs1v15",     "bytes",                             "required"),
];

#[rustfmt::skip]
const GC_RCON_ENUMS: &[Value] = &[
    ("ControllerReply.StatusCode",   "UNKNOWN_STATUS_CODE",  0),
    ("ControllerReply.StatusCode",   "OK",                   1),
    ("ControllerReply.StatusCode",   "REJECTED",             2),
    ("ControllerReply.Verification", "UNKNOWN_VERIFICATION", 0),
    ("ControllerReply.Verification", "VERIFIED",             1),
    ("ControllerReply.Verification", "UNVERIFIED",           2),
];

// RoboCup-SSL/ssl-game-controller proto/rcon/ssl_gc_rcon_team.proto
//   @ 671c2937cfb1c3e89d45d59c750f7f3c3ac41e53 (ControllerToTeam reserves 2).
#[rustfmt::skip]
const GC_RCON_TEAM: &[Field] = &[
    ("TeamRegistration", 1, "team_name",        "string",                 "required"),
    ("TeamRegistration", 2, "signature",        "message Signature",      "optional"),
    ("TeamRegistration", 3, "team",             "enum Team",              "optional"),
    ("TeamToController", 1, "signature",        "message Signature",      "optional"),
    ("TeamToController", 2, "desired_keeper",   "int32",                  "oneof msg"),
    ("TeamToController", 3, "advantage_choice", "enum AdvantageChoice",   "oneof msg"),
    ("TeamToController", 4, "substitute_bot",   "bool",                   "oneof msg"),
    ("TeamToController", 5, "ping",             "bool",                   "oneof msg"),
    ("ControllerToTeam", 1, "controller_reply", "message ControllerReply", "oneof msg"),
];

#[rustfmt::skip]
const GC_RCON_TEAM_ENUMS: &[Value] = &[
    ("AdvantageChoice", "STOP",     0),
    ("AdvantageChoice", "CONTINUE", 1),
];
