//! Round trips: every top-level wire message encodes and decodes to itself; the SI
//! conversions invert each other; a log written is the log read.

use nalgebra::Point2;
use proptest::collection::vec;
use proptest::option;
use proptest::prelude::*;
use prost::Message;

use smallsize_protocol::wire::{self, *};
use smallsize_protocol::{
    BallObservation, LogMessage, LogReader, LogWriter, MessageType, RefereeState, RobotObservation,
    TeamInfo, TimedMessage, VisionFrame, VisionGeometry, decode, field_geometry_from_wire,
    field_geometry_to_wire, referee_from_wire, referee_to_wire, stage_from_wire,
    vision_frame_from_wire, vision_frame_to_wire,
};
use smallsize_types::{RefereeCommand, Team};

fn f() -> impl Strategy<Value = f32> {
    -1.0e4f32..1.0e4
}

fn text() -> impl Strategy<Value = String> {
    "[a-zA-Z0-9 _-]{0,12}"
}

fn vector2() -> impl Strategy<Value = Vector2> {
    (f(), f()).prop_map(|(x, y)| Vector2 { x, y })
}

fn vector3() -> impl Strategy<Value = Vector3> {
    (f(), f(), f()).prop_map(|(x, y, z)| Vector3 { x, y, z })
}

fn robot_id() -> impl Strategy<Value = RobotId> {
    (option::of(0u32..16), option::of(0i32..3)).prop_map(|(id, team)| RobotId { id, team })
}

fn detection_robot() -> impl Strategy<Value = SslDetectionRobot> {
    (f(), option::of(0u32..16), f(), f(), option::of(-3.0f32..3.0), f(), f(), option::of(f()))
        .prop_map(|(confidence, robot_id, x, y, orientation, pixel_x, pixel_y, height)| {
            SslDetectionRobot { confidence, robot_id, x, y, orientation, pixel_x, pixel_y, height }
        })
}

fn detection_ball() -> impl Strategy<Value = SslDetectionBall> {
    (f(), option::of(any::<u32>()), f(), f(), option::of(f()), f(), f()).prop_map(
        |(confidence, area, x, y, z, pixel_x, pixel_y)| SslDetectionBall {
            confidence,
            area,
            x,
            y,
            z,
            pixel_x,
            pixel_y,
        },
    )
}

fn detection_frame() -> impl Strategy<Value = SslDetectionFrame> {
    (
        any::<u32>(),
        -1.0e10f64..1.0e10,
        -1.0e10f64..1.0e10,
        option::of(-1.0e10f64..1.0e10),
        0u32..8,
        vec(detection_ball(), 0..3),
        vec(detection_robot(), 0..4),
        vec(detection_robot(), 0..4),
    )
        .prop_map(
            |(frame_number, t_capture, t_sent, t_capture_camera, camera_id, balls, y, b)| {
                SslDetectionFrame {
                    frame_number,
                    t_capture,
                    t_sent,
                    t_capture_camera,
                    camera_id,
                    balls,
                    robots_yellow: y,
                    robots_blue: b,
                }
            },
        )
}

fn vector2f() -> impl Strategy<Value = Vector2f> {
    (f(), f()).prop_map(|(x, y)| Vector2f { x, y })
}

fn geometry_data() -> impl Strategy<Value = SslGeometryData> {
    let sizes = (
        (any::<i32>(), any::<i32>(), any::<i32>(), any::<i32>(), any::<i32>()),
        (option::of(any::<i32>()), option::of(any::<i32>()), option::of(any::<i32>())),
        (option::of(any::<i32>()), option::of(f()), option::of(f())),
    );
    let line = (text(), vector2f(), vector2f(), f(), option::of(0i32..14)).prop_map(
        |(name, p1, p2, thickness, r#type)| SslFieldLineSegment { name, p1, p2, thickness, r#type },
    );
    let arc = (text(), vector2f(), f(), f(), f(), f(), option::of(0i32..14)).prop_map(
        |(name, center, radius, a1, a2, thickness, r#type)| SslFieldCircularArc {
            name,
            center,
            radius,
            a1,
            a2,
            thickness,
            r#type,
        },
    );
    let calib = (
        (0u32..8, f(), f(), f(), f()),
        (f(), f(), f(), f()),
        (f(), f(), f()),
        (option::of(f()), option::of(0u32..4000)),
    )
        .prop_map(
            |(
                (camera_id, focal_length, ppx, ppy, distortion),
                (q0, q1, q2, q3),
                (tx, ty, tz),
                (wx, w),
            )| {
                SslGeometryCameraCalibration {
                    camera_id,
                    focal_length,
                    principal_point_x: ppx,
                    principal_point_y: ppy,
                    distortion,
                    q0,
                    q1,
                    q2,
                    q3,
                    tx,
                    ty,
                    tz,
                    derived_camera_world_tx: wx,
                    derived_camera_world_ty: wx,
                    derived_camera_world_tz: wx,
                    pixel_image_width: w,
                    pixel_image_height: w,
                }
            },
        );
    let models = option::of((
        option::of((-5.0f64..0.0, -1.0f64..0.0, 0.0f64..1.0)),
        option::of((0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0)),
    ))
    .prop_map(|m| {
        m.map(|(s, c)| SslGeometryModels {
            straight_two_phase: s.map(|(acc_slide, acc_roll, k_switch)| {
                SslBallModelStraightTwoPhase { acc_slide, acc_roll, k_switch }
            }),
            chip_fixed_loss: c.map(|(a, b, z)| SslBallModelChipFixedLoss {
                damping_xy_first_hop: a,
                damping_xy_other_hops: b,
                damping_z: z,
            }),
        })
    });
    (sizes, vec(line, 0..3), vec(arc, 0..3), vec(calib, 0..3), models).prop_map(
        |(((l, w, gw, gd, b), (bg, pd, pw), (cc, br, mr)), lines, arcs, calib, models)| {
            SslGeometryData {
                field: SslGeometryFieldSize {
                    field_length: l,
                    field_width: w,
                    goal_width: gw,
                    goal_depth: gd,
                    boundary_width: b,
                    boundary_width_goal_line: bg,
                    field_lines: lines,
                    field_arcs: arcs,
                    penalty_area_depth: pd,
                    penalty_area_width: pw,
                    center_circle_radius: cc,
                    line_thickness: bg,
                    goal_center_to_penalty_mark: pd,
                    goal_height: cc,
                    ball_radius: br,
                    max_robot_radius: mr,
                    goal_substitution_area_width: pw,
                },
                calib,
                models,
            }
        },
    )
}

fn wrapper() -> impl Strategy<Value = SslWrapperPacket> {
    (option::of(detection_frame()), option::of(geometry_data()))
        .prop_map(|(detection, geometry)| SslWrapperPacket { detection, geometry, source: None })
}

fn tracker() -> impl Strategy<Value = TrackerWrapperPacket> {
    let ball = (vector3(), option::of(vector3()), option::of(0.0f32..1.0))
        .prop_map(|(pos, vel, visibility)| TrackedBall { pos, vel, visibility });
    let robot =
        (
            robot_id(),
            vector2(),
            -3.0f32..3.0,
            option::of(vector2()),
            option::of(f()),
            option::of(0.0f32..1.0),
        )
            .prop_map(|(robot_id, pos, orientation, vel, vel_angular, visibility)| {
                TrackedRobot { robot_id, pos, orientation, vel, vel_angular, visibility }
            });
    let kick = (
        vector2(),
        vector3(),
        0.0f64..2e9,
        option::of(0.0f64..2e9),
        option::of(vector2()),
        option::of(robot_id()),
    )
        .prop_map(|(pos, vel, start_timestamp, stop_timestamp, stop_pos, robot_id)| {
            KickedBall { pos, vel, start_timestamp, stop_timestamp, stop_pos, robot_id }
        });
    let frame = (
        any::<u32>(),
        0.0f64..2e9,
        vec(ball, 0..3),
        vec(robot, 0..4),
        option::of(kick),
        vec(0i32..4, 0..3),
    )
        .prop_map(|(frame_number, timestamp, balls, robots, kicked_ball, capabilities)| {
            TrackedFrame { frame_number, timestamp, balls, robots, kicked_ball, capabilities }
        });
    (text(), option::of(text()), option::of(frame)).prop_map(
        |(uuid, source_name, tracked_frame)| TrackerWrapperPacket {
            uuid,
            source_name,
            tracked_frame,
        },
    )
}

fn game_event() -> impl Strategy<Value = GameEvent> {
    use wire::game_event::{self as ge, Event};
    let team = 0i32..3;
    let event =
        prop_oneof![
            (team.clone(), option::of(0u32..16), option::of(vector2())).prop_map(
                |(by_team, by_bot, location)| Event::BallLeftFieldTouchLine(ge::BallLeftField {
                    by_team,
                    by_bot,
                    location
                })
            ),
            (
                team.clone(),
                option::of(team.clone()),
                option::of(0u32..16),
                option::of(vector2()),
                option::of(f()),
                option::of(text())
            )
                .prop_map(
                    |(by_team, kicking_team, kicking_bot, location, max_ball_height, message)| {
                        Event::Goal(ge::Goal {
                            by_team,
                            kicking_team,
                            kicking_bot,
                            location,
                            kick_location: location,
                            max_ball_height,
                            num_robots_by_team: kicking_bot,
                            last_touch_by_team: None,
                            message,
                        })
                    }
                ),
            (team.clone(), option::of(f()), option::of(f())).prop_map(
                |(by_team, remaining_distance, nearest_own_bot_distance)| Event::PlacementFailed(
                    ge::PlacementFailed { by_team, remaining_distance, nearest_own_bot_distance }
                )
            ),
            (team.clone(), option::of(0u32..16), option::of(vector2()), option::of(f())).prop_map(
                |(by_team, by_bot, location, speed)| Event::BotTooFastInStop(
                    ge::BotTooFastInStop { by_team, by_bot, location, speed }
                )
            ),
            (team, text()).prop_map(|(by_team, reason)| Event::UnsportingBehaviorMinor(
                ge::UnsportingBehaviorMinor { by_team, reason }
            )),
        ];
    (
        option::of(text()),
        option::of(0i32..53),
        vec(text(), 0..2),
        option::of(any::<u64>()),
        option::of(event),
    )
        .prop_map(|(id, r#type, origin, created_timestamp, event)| GameEvent {
            id,
            r#type,
            origin,
            created_timestamp,
            event,
        })
}

fn team_info() -> impl Strategy<Value = referee::TeamInfo> {
    (
        (text(), any::<u32>(), any::<u32>(), vec(any::<u32>(), 0..3), any::<u32>()),
        (any::<u32>(), any::<u32>(), 0u32..16, option::of(any::<u32>()), option::of(any::<u32>())),
        (
            option::of(any::<bool>()),
            option::of(0u32..12),
            option::of(any::<bool>()),
            option::of(any::<u32>()),
        ),
    )
        .prop_map(
            |(
                (name, score, red_cards, yellow_card_times, yellow_cards),
                (timeouts, timeout_time, goalkeeper, foul_counter, fails),
                (can, max, intent, left),
            )| {
                referee::TeamInfo {
                    hull_color: None,
                    name,
                    score,
                    red_cards,
                    yellow_card_times,
                    yellow_cards,
                    timeouts,
                    timeout_time,
                    goalkeeper,
                    foul_counter,
                    ball_placement_failures: fails,
                    can_place_ball: can,
                    max_allowed_bots: max,
                    bot_substitution_intent: intent,
                    ball_placement_failures_reached: can,
                    bot_substitution_allowed: intent,
                    bot_substitutions_left: left,
                    bot_substitution_time_left: left,
                }
            },
        )
}

fn wire_referee() -> impl Strategy<Value = Referee> {
    (
        (option::of(text()), option::of(0i32..4), any::<u64>(), 0i32..14, option::of(any::<i64>())),
        (0i32..18, any::<u32>(), any::<u64>(), team_info(), team_info()),
        (
            option::of((f(), f())),
            option::of(any::<bool>()),
            option::of(0i32..18),
            vec(game_event(), 0..3),
        ),
        (
            option::of(any::<i64>()),
            option::of(text()),
            vec((option::of(text()), vec(game_event(), 0..2), option::of(any::<bool>())), 0..2),
        ),
    )
        .prop_map(
            |(
                (source_identifier, match_type, packet_timestamp, stage, stage_time_left),
                (command, command_counter, command_timestamp, yellow, blue),
                (dp, bpos, next_command, game_events),
                (car, status_message, proposals),
            )| Referee {
                source_identifier,
                match_type,
                packet_timestamp,
                stage,
                stage_time_left,
                command,
                command_counter,
                command_timestamp,
                yellow,
                blue,
                designated_position: dp.map(|(x, y)| referee::Point { x, y }),
                blue_team_on_positive_half: bpos,
                next_command,
                game_events,
                game_event_proposals: proposals
                    .into_iter()
                    .map(|(id, game_events, accepted)| GameEventProposalGroup {
                        id,
                        game_events,
                        accepted,
                    })
                    .collect(),
                current_action_time_remaining: car,
                status_message,
            },
        )
}

fn robot_control() -> impl Strategy<Value = RobotControl> {
    use wire::robot_move_command::Command as Move;
    let mv = prop_oneof![
        (f(), f(), f(), f()).prop_map(|(a, b, c, d)| Move::WheelVelocity(MoveWheelVelocity {
            front_right: a,
            back_right: b,
            back_left: c,
            front_left: d
        })),
        (f(), f(), f()).prop_map(|(forward, left, angular)| Move::LocalVelocity(
            MoveLocalVelocity { forward, left, angular }
        )),
        (f(), f(), f()).prop_map(|(vel_x, vel_y, vel_angular)| Move::GlobalVelocity(
            MoveGlobalVelocity { vel_x, vel_y, vel_angular }
        )),
    ];
    let command = (
        0u32..16,
        option::of(option::of(mv)),
        option::of(0.0f32..10.0),
        option::of(0.0f32..90.0),
        option::of(f()),
    )
        .prop_map(|(id, mv, kick_speed, kick_angle, dribbler_speed)| RobotCommand {
            id,
            move_command: mv.map(|command| RobotMoveCommand { command }),
            kick_speed,
            kick_angle,
            dribbler_speed,
        });
    vec(command, 0..6).prop_map(|robot_commands| RobotControl { robot_commands })
}

fn simulator_command() -> impl Strategy<Value = SimulatorCommand> {
    let ball = (
        option::of(f()),
        option::of(f()),
        option::of(f()),
        option::of(f()),
        option::of(any::<bool>()),
        option::of(any::<bool>()),
    )
        .prop_map(|(x, y, z, vx, safe, force)| TeleportBall {
            x,
            y,
            z,
            vx,
            vy: vx,
            vz: z,
            teleport_safely: safe,
            roll: force,
            by_force: safe,
        });
    let robot = (
        robot_id(),
        option::of(f()),
        option::of(f()),
        option::of(-3.0f32..3.0),
        option::of(f()),
        option::of(any::<bool>()),
    )
        .prop_map(|(id, x, y, orientation, v, present)| TeleportRobot {
            id,
            x,
            y,
            orientation,
            v_x: v,
            v_y: v,
            v_angular: v,
            present,
            by_force: present,
        });
    let control = (option::of(ball), vec(robot, 0..3), option::of(0.0f32..10.0)).prop_map(
        |(teleport_ball, teleport_robot, simulation_speed)| SimulatorControl {
            teleport_ball,
            teleport_robot,
            simulation_speed,
        },
    );
    let specs = (robot_id(), option::of(0.05f32..0.1), option::of(1.0f32..3.0), option::of(f()))
        .prop_map(|(id, radius, mass, kick)| RobotSpecs {
            id,
            radius,
            height: radius,
            mass,
            max_linear_kick_speed: kick,
            max_chip_kick_speed: kick,
            center_to_dribbler: radius,
            limits: mass.map(|m| RobotLimits {
                acc_speedup_absolute_max: Some(m),
                vel_absolute_max: kick,
                ..Default::default()
            }),
            wheel_angles: radius.map(|r| RobotWheelAngles {
                front_right: r,
                back_right: r,
                back_left: r,
                front_left: r,
            }),
            // Simulator-specific specs travel packed in an `Any`.
            custom: mass
                .map(|m| prost_types::Any {
                    type_url: "type.googleapis.com/RobotSpecErForce".into(),
                    value: RobotSpecErForce { shoot_radius: Some(m), dribbler_height: None }
                        .encode_to_vec(),
                })
                .into_iter()
                .collect(),
        });
    let config = (
        option::of(geometry_data()),
        vec(specs, 0..2),
        option::of(any::<i64>()),
        option::of(any::<u32>()),
    )
        .prop_map(|(geometry, robot_specs, delay, vision_port)| SimulatorConfig {
            geometry,
            robot_specs,
            realism_config: delay.map(|d| RealismConfig {
                custom: vec![prost_types::Any {
                    type_url: "type.googleapis.com/RealismConfigErForce".into(),
                    value: RealismConfigErForce { vision_delay: Some(d), ..Default::default() }
                        .encode_to_vec(),
                }],
            }),
            vision_port,
        });
    (option::of(control), option::of(config))
        .prop_map(|(control, config)| SimulatorCommand { control, config })
}

fn simulator_error() -> impl Strategy<Value = SimulatorError> {
    (option::of(text()), option::of(text()))
        .prop_map(|(code, message)| SimulatorError { code, message })
}

fn robot_control_response() -> impl Strategy<Value = RobotControlResponse> {
    let feedback =
        (0u32..16, option::of(any::<bool>()), option::of((text(), vec(any::<u8>(), 0..8))))
            .prop_map(|(id, contact, custom)| RobotFeedback {
                id,
                dribbler_ball_contact: contact,
                custom: custom.map(|(type_url, value)| prost_types::Any { type_url, value }),
            });
    (vec(simulator_error(), 0..2), vec(feedback, 0..4))
        .prop_map(|(errors, feedback)| RobotControlResponse { errors, feedback })
}

fn grsim_packet() -> impl Strategy<Value = GrSimPacket> {
    let command =
        ((0u32..16, f(), f(), f()), (f(), f(), any::<bool>(), any::<bool>(), option::of(f())))
            .prop_map(|((id, kx, kz, vt), (vn, va, spinner, wheelsspeed, w))| GrSimRobotCommand {
                id,
                kickspeedx: kx,
                kickspeedz: kz,
                veltangent: vt,
                velnormal: vn,
                velangular: va,
                spinner,
                wheelsspeed,
                wheel1: w,
                wheel2: w,
                wheel3: w,
                wheel4: w,
            });
    let commands = (0.0f64..1e9, any::<bool>(), vec(command, 0..4)).prop_map(
        |(timestamp, isteamyellow, robot_commands)| GrSimCommands {
            timestamp,
            isteamyellow,
            robot_commands,
        },
    );
    let robot = (
        -6.0f64..6.0,
        -4.5f64..4.5,
        -180.0f64..180.0,
        0u32..16,
        any::<bool>(),
        option::of(any::<bool>()),
    )
        .prop_map(|(x, y, dir, id, yellowteam, turnon)| GrSimRobotReplacement {
            x,
            y,
            dir,
            id,
            yellowteam,
            turnon,
        });
    let ball = (option::of(-6.0f64..6.0), option::of(-4.5f64..4.5), option::of(-5.0f64..5.0))
        .prop_map(|(x, y, v)| GrSimBallReplacement { x, y, vx: v, vy: v });
    let replacement = (option::of(ball), vec(robot, 0..3))
        .prop_map(|(ball, robots)| GrSimReplacement { ball, robots });
    (option::of(commands), option::of(replacement))
        .prop_map(|(commands, replacement)| GrSimPacket { commands, replacement })
}

fn round_trip<M: smallsize_protocol::Bounded + PartialEq + std::fmt::Debug>(
    m: &M,
) -> Result<(), TestCaseError> {
    let bytes = m.encode_to_vec();
    let back: M = decode(&bytes).map_err(|e| TestCaseError::fail(e.to_string()))?;
    prop_assert_eq!(&back, m);
    Ok(())
}

fn si_robot() -> impl Strategy<Value = RobotObservation> {
    (any::<bool>(), 0u8..16, -6.5f64..6.5, -5.0f64..5.0, -3.1f64..3.1, 0.0f64..1.0).prop_map(
        |(yellow, id, x, y, orientation, confidence)| RobotObservation {
            team: if yellow { Team::Yellow } else { Team::Blue },
            id,
            position: Point2::new(x, y),
            orientation,
            confidence,
        },
    )
}

fn si_frame() -> impl Strategy<Value = VisionFrame> {
    (
        0u32..8,
        any::<u32>(),
        0.0f64..2e9,
        0.0f64..2e9,
        vec(si_robot(), 0..12),
        vec((-6.5f64..6.5, -5.0f64..5.0, 0.0f64..1.0), 0..3),
    )
        .prop_map(|(camera_id, frame_number, t_capture, t_sent, robots, balls)| VisionFrame {
            camera_id,
            frame_number,
            t_capture,
            t_sent,
            robots,
            balls: balls
                .into_iter()
                .map(|(x, y, confidence)| BallObservation {
                    position: Point2::new(x, y),
                    confidence,
                })
                .collect(),
        })
}

fn si_command() -> impl Strategy<Value = RefereeCommand> {
    let team = any::<bool>().prop_map(|y| if y { Team::Yellow } else { Team::Blue });
    prop_oneof![
        Just(RefereeCommand::Halt),
        Just(RefereeCommand::Stop),
        Just(RefereeCommand::NormalStart),
        Just(RefereeCommand::ForceStart),
        team.clone().prop_map(RefereeCommand::PrepareKickoff),
        team.clone().prop_map(RefereeCommand::PreparePenalty),
        team.clone().prop_map(RefereeCommand::DirectFree),
        team.clone().prop_map(RefereeCommand::IndirectFree),
        team.clone().prop_map(RefereeCommand::Timeout),
        team.clone().prop_map(RefereeCommand::Goal),
        team.prop_map(RefereeCommand::BallPlacement),
        (18i32..1000).prop_map(RefereeCommand::Unknown),
    ]
}

fn si_team() -> impl Strategy<Value = TeamInfo> {
    (
        text(),
        0u32..20,
        vec(0u32..120_000_000, 0..3),
        0u32..300_000_000,
        0u32..16,
        option::of(0u32..5),
    )
        .prop_map(|(name, score, cards_us, timeout_us, goalkeeper, fouls)| TeamInfo {
            name,
            score,
            red_cards: score / 3,
            // Times that came from whole microseconds, as they do on the wire.
            yellow_card_times: cards_us.iter().map(|&us| f64::from(us) / 1e6).collect(),
            yellow_cards: score,
            timeouts: 4,
            timeout_time: f64::from(timeout_us) / 1e6,
            goalkeeper,
            foul_counter: fouls,
            ball_placement_failures: fouls,
            can_place_ball: fouls.map(|f| f < 3),
            max_allowed_bots: Some(11),
            bot_substitution_intent: None,
            bot_substitution_allowed: Some(false),
            bot_substitutions_left: fouls,
        })
}

fn si_referee() -> impl Strategy<Value = RefereeState> {
    (
        (
            0u64..4_000_000_000_000_000,
            0u64..4_000_000_000_000_000,
            0i32..14,
            option::of(-1_000_000_000i64..1_000_000_000),
        ),
        (si_command(), option::of(si_command()), any::<u32>(), si_team(), si_team()),
        (
            option::of((-6000i32..6000, -4500i32..4500)),
            option::of(any::<bool>()),
            option::of(-100_000_000i64..100_000_000),
        ),
    )
        .prop_map(
            |(
                (packet_us, command_us, stage, left_us),
                (command, next_command, command_counter, yellow, blue),
                (dp, bpos, car),
            )| RefereeState {
                source_identifier: Some("gc".into()),
                packet_timestamp: packet_us as f64 / 1e6,
                stage: stage_from_wire(stage),
                stage_time_left: left_us.map(|us| us as f64 / 1e6),
                command,
                command_counter,
                command_timestamp: command_us as f64 / 1e6,
                yellow,
                blue,
                designated_position: dp
                    .map(|(x, y)| Point2::new(f64::from(x) / 1000.0, f64::from(y) / 1000.0)),
                blue_team_on_positive_half: bpos,
                next_command,
                game_events: Vec::new(),
                current_action_time_remaining: car.map(|us| us as f64 / 1e6),
                status_message: None,
            },
        )
}

fn log_message() -> impl Strategy<Value = TimedMessage> {
    let message = prop_oneof![
        wrapper().prop_map(LogMessage::Vision),
        wire_referee().prop_map(LogMessage::Referee),
        tracker().prop_map(LogMessage::Tracked),
    ];
    (any::<i64>(), message)
        .prop_map(|(timestamp_ns, message)| TimedMessage { timestamp_ns, message })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn vision_wrapper_round_trips(m in wrapper()) { round_trip(&m)?; }

    #[test]
    fn tracker_wrapper_round_trips(m in tracker()) { round_trip(&m)?; }

    #[test]
    fn referee_round_trips(m in wire_referee()) { round_trip(&m)?; }

    #[test]
    fn robot_control_round_trips(m in robot_control()) { round_trip(&m)?; }

    #[test]
    fn simulator_command_round_trips(m in simulator_command()) { round_trip(&m)?; }

    #[test]
    fn simulator_responses_round_trip(errors in vec(simulator_error(), 0..3), r in robot_control_response()) {
        round_trip(&SimulatorResponse { errors })?;
        round_trip(&r)?;
    }

    #[test]
    fn synchronous_simulation_round_trips(
        step in option::of(0.001f32..0.1),
        command in option::of(simulator_command()),
        control in option::of(robot_control()),
        detection in vec(detection_frame(), 0..3),
        response in option::of(robot_control_response()),
    ) {
        round_trip(&SimulationSyncRequest { sim_step: step, simulator_command: command, robot_control: control })?;
        round_trip(&SimulationSyncResponse { detection, robot_control_response: response })?;
    }

    #[test]
    fn grsim_packet_round_trips(m in grsim_packet()) { round_trip(&m)?; }

    /// SI → wire (mm, f32) → SI: positions within f32 rounding of millimetres.
    #[test]
    fn vision_frame_round_trips_through_millimetres(frame in si_frame()) {
        let wire = vision_frame_to_wire(&frame).unwrap();
        let converted = vision_frame_from_wire(&wire).unwrap();
        prop_assert!(converted.refused.is_empty(), "{:?}", converted.refused);
        let back = converted.frame;
        prop_assert_eq!(back.camera_id, frame.camera_id);
        prop_assert_eq!(back.frame_number, frame.frame_number);
        prop_assert_eq!(back.t_capture, frame.t_capture);
        prop_assert_eq!(back.robots.len(), frame.robots.len());
        // The wire groups yellow robots before blue ones; compare team-wise.
        for team in [Team::Yellow, Team::Blue] {
            let a = frame.robots.iter().filter(|r| r.team == team);
            let b = back.robots.iter().filter(|r| r.team == team);
            for (a, b) in a.zip(b) {
                prop_assert_eq!(a.id, b.id);
                prop_assert!((a.position - b.position).norm() < 1e-6);
                prop_assert!((a.orientation - b.orientation).abs() < 1e-6);
                prop_assert!((a.confidence - b.confidence).abs() < 1e-7);
            }
        }
        for (a, b) in frame.balls.iter().zip(&back.balls) {
            prop_assert!((a.position - b.position).norm() < 1e-6);
        }
    }

    /// Whole-microsecond times and whole-millimetre positions survive SI and back exactly.
    #[test]
    fn referee_state_round_trips_through_microseconds(state in si_referee()) {
        let wire = referee_to_wire(&state).unwrap();
        let back = referee_from_wire(&wire).unwrap();
        prop_assert_eq!(&back, &state);
        // And the wire message itself is stable.
        prop_assert_eq!(referee_to_wire(&back).unwrap(), wire);
    }

    /// Whole-millimetre geometry survives wire → SI → wire exactly.
    #[test]
    fn geometry_round_trips_through_metres(
        length in 1i32..20_000, width in 1i32..20_000, goal in 0i32..3000, depth in 0i32..500,
        boundary in 0i32..1000, defense in option::of((1i32..2000, 1i32..5000)),
    ) {
        let mut wire = field_geometry_to_wire(&VisionGeometry::division_b()).unwrap();
        wire.field.field_length = length;
        wire.field.field_width = width;
        wire.field.goal_width = goal;
        wire.field.goal_depth = depth;
        wire.field.boundary_width = boundary;
        wire.field.penalty_area_depth = defense.map(|d| d.0);
        wire.field.penalty_area_width = defense.map(|d| d.1);
        let si = field_geometry_from_wire(&wire).unwrap();
        prop_assert!((si.field_length - f64::from(length) / 1000.0).abs() < 1e-12);
        prop_assert_eq!(field_geometry_to_wire(&si).unwrap(), wire);
    }

    /// Records written are the records read, plain and gzip, with and without index.
    #[test]
    fn log_round_trips(messages in vec(log_message(), 0..6), raw in vec((any::<i64>(), 7i32..100, vec(any::<u8>(), 0..32)), 0..3), indexed: bool) {
        for gzip in [false, true] {
            let mut writer = if gzip { LogWriter::new_gzip(Vec::new()) } else { LogWriter::new(Vec::new()) }.unwrap();
            for m in &messages {
                writer.write_message(m).unwrap();
            }
            for (ts, kind, payload) in &raw {
                writer.write_record(*ts, MessageType::from_id(*kind), payload).unwrap();
            }
            let bytes = if indexed { writer.finish_with_index() } else { writer.finish() }.unwrap();
            prop_assert_eq!(bytes.len() >= 2 && bytes[..2] == [0x1f, 0x8b], gzip);

            let mut reader = LogReader::new(bytes.as_slice()).unwrap();
            let read: Vec<TimedMessage> = reader.messages().collect::<Result<_, _>>().unwrap();
            prop_assert_eq!(&read, &messages);
            prop_assert_eq!(reader.stats().skipped as usize, raw.len() + usize::from(indexed));
            let n = messages.len() + raw.len();
            prop_assert_eq!(reader.stats().records as usize, n + usize::from(indexed));

            // The raw records, and the index pointing at each of them.
            let mut reader = LogReader::new(bytes.as_slice()).unwrap();
            let mut offsets = Vec::new();
            while let Some(record) = reader.next_record().unwrap() {
                if record.message_type != MessageType::Index2021 {
                    offsets.push(record.offset);
                }
            }
            prop_assert_eq!(offsets.len(), n);
            if indexed {
                prop_assert_eq!(reader.index().unwrap(), offsets.as_slice());
            } else {
                prop_assert!(reader.index().is_none());
            }
        }
    }
}
