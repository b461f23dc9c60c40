//! The real lab recording `data/robocin-lab-2023-03-01.log.gz` (vendored at the repository
//! root), checked against the counts and values its README (`data/README.md`) states
//! (measured independently of this crate).

use std::collections::BTreeMap;
use std::fs::File;

use smallsize_protocol::{
    LogMessage, LogReader, field_geometry_from_wire, referee_from_wire, vision_frame_from_wire,
};
use smallsize_types::{RefereeCommand, Stage, Team};

const LOG: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../data/robocin-lab-2023-03-01.log.gz");

#[test]
fn robocin_lab_log_matches_its_readme() {
    let file = File::open(LOG).expect("the shared data file exists");
    let mut reader = LogReader::new(file).expect("valid header");

    let (mut vision, mut referee, mut geometry) = (0usize, 0usize, 0usize);
    let mut per_camera: BTreeMap<u32, usize> = BTreeMap::new();
    let mut last_frame: BTreeMap<u32, u32> = BTreeMap::new();
    let mut dropped: BTreeMap<u32, u32> = BTreeMap::new();
    let mut gaps: BTreeMap<u32, u32> = BTreeMap::new();
    let (mut first_ts, mut last_ts) = (i64::MAX, i64::MIN);
    let mut robot_detections = 0usize;
    let (mut x_min, mut x_max, mut y_min, mut y_max) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    let (mut ball_sum_x, mut ball_sum_y, mut balls) = (0.0, 0.0, 0usize);
    let (mut ball_x_min, mut ball_x_max) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut field = None;
    let mut t_capture_min = f64::INFINITY;

    for message in reader.messages() {
        let message = message.expect("every record decodes");
        first_ts = first_ts.min(message.timestamp_ns);
        last_ts = last_ts.max(message.timestamp_ns);
        match message.message {
            LogMessage::Vision(packet) => {
                vision += 1;
                if let Some(g) = &packet.geometry {
                    geometry += 1;
                    field = Some(field_geometry_from_wire(g).expect("valid geometry"));
                }
                if let Some(d) = &packet.detection {
                    let converted = vision_frame_from_wire(d).expect("valid detection frame");
                    assert!(converted.refused.is_empty(), "{:?}", converted.refused);
                    let frame = converted.frame;
                    *per_camera.entry(frame.camera_id).or_default() += 1;
                    if let Some(prev) = last_frame.insert(frame.camera_id, frame.frame_number) {
                        let missing = frame.frame_number.saturating_sub(prev + 1);
                        *dropped.entry(frame.camera_id).or_default() += missing;
                        *gaps.entry(frame.camera_id).or_default() += u32::from(missing > 0);
                    }
                    t_capture_min = t_capture_min.min(frame.t_capture);
                    for robot in &frame.robots {
                        assert_eq!((robot.team, robot.id), (Team::Yellow, 5));
                        robot_detections += 1;
                        x_min = x_min.min(robot.position.x);
                        x_max = x_max.max(robot.position.x);
                        y_min = y_min.min(robot.position.y);
                        y_max = y_max.max(robot.position.y);
                    }
                    for ball in &frame.balls {
                        balls += 1;
                        ball_sum_x += ball.position.x;
                        ball_sum_y += ball.position.y;
                        ball_x_min = ball_x_min.min(ball.position.x);
                        ball_x_max = ball_x_max.max(ball.position.x);
                    }
                }
            }
            LogMessage::Referee(wire) => {
                referee += 1;
                let state = referee_from_wire(&wire).expect("valid referee");
                assert_eq!(state.command, RefereeCommand::Halt);
                assert_eq!(state.stage, Stage::NormalFirstHalf);
            }
            LogMessage::Tracked(_) => panic!("the README lists no tracked vision"),
        }
    }

    assert_eq!(vision, 1435);
    assert_eq!(referee, 1383);
    assert_eq!(geometry, 78);
    assert_eq!(per_camera, BTreeMap::from([(2, 699), (3, 658)]));
    // The README's "3 dropped frames on camera 2 and 42 on camera 3" counts the gaps in
    // the frame numbers; two of camera 3's gaps are two frames wide, so 44 frames are
    // missing there (cross-checked with an independent Python parse of the file).
    assert_eq!(gaps, BTreeMap::from([(2, 3), (3, 42)]));
    assert_eq!(dropped, BTreeMap::from([(2, 3), (3, 44)]));
    assert_eq!(reader.stats().records, 2818);
    let duration = (last_ts - first_ts) as f64 * 1e-9;
    assert!((duration - 23.829).abs() < 1e-3, "duration {duration} s");

    let field = field.expect("a geometry packet");
    assert_eq!((field.field_length, field.field_width), (7.8, 5.4));

    assert_eq!(robot_detections, 733);
    assert!((x_min - 0.31).abs() < 0.01 && (x_max - 2.96).abs() < 0.01, "x {x_min}…{x_max}");
    assert!((y_min + 2.27).abs() < 0.01 && (y_max - 2.39).abs() < 0.01, "y {y_min}…{y_max}");

    let (bx, by) = (ball_sum_x / balls as f64, ball_sum_y / balls as f64);
    assert!((bx - 1.98).abs() < 0.01 && (by - 0.04).abs() < 0.01, "ball at ({bx}, {by})");
    // The README's ±6 mm of vision noise: the spread stays within a few centimetres.
    assert!(ball_x_max - ball_x_min < 0.05, "ball spread {}", ball_x_max - ball_x_min);
    // A camera clock, not Unix time.
    assert!((1.0e7..1.1e7).contains(&t_capture_min), "t_capture {t_capture_min}");
}
