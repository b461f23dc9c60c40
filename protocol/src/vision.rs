//! SSL-Vision detection frames ↔ [`VisionFrame`], and the merging of camera frames.
//!
//! SSL-Vision's axis convention is the family's field frame: origin at the centre
//! spot, `x` along the field's length, `y` to its left, angles counter-clockwise from
//! `+x`. Conversion therefore only rescales millimetres to metres and wraps headings into
//! `(−π, π]`; which goal a team defends is the referee's `blue_team_on_positive_half`,
//! and [`mirror_frame`] turns a frame by π for a team that wants its own goal at `−x`.

use std::collections::BTreeMap;
use std::f64::consts::PI;

use nalgebra::Point2;
use prost::Message;
use smallsize_types::{Team, wrap_angle};

use crate::error::ProtocolError;
use crate::frame::{BallObservation, RobotObservation, VisionFrame, m_to_mm, mm_to_m};
use crate::wire::{SslDetectionBall, SslDetectionFrame, SslDetectionRobot, SslWrapperPacket};

/// Largest robot id the league uses.
const MAX_ROBOT_ID: u32 = 15;

fn finite(value: f64, field: &'static str) -> Result<f64, ProtocolError> {
    if value.is_finite() { Ok(value) } else { Err(ProtocolError::NonFinite { field }) }
}

/// Decodes the bytes of one vision UDP packet or log record.
///
/// Unknown fields and enum values are skipped; required proto2 fields that are absent
/// read as zero (prost's proto2 semantics), so the conversion functions check values.
pub fn decode_wrapper(bytes: &[u8]) -> Result<SslWrapperPacket, ProtocolError> {
    crate::codec::decode_named(bytes, "SSL_WrapperPacket")
}

/// Which detection of an `SSL_DetectionFrame` a [`RefusedDetection`] was.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Detection {
    /// `robots_yellow[index]` or `robots_blue[index]` of the wire frame.
    Robot {
        /// The list it was in: [`Team::Yellow`] for `robots_yellow`.
        team: Team,
        /// Its position in that list, counted from 0.
        index: usize,
    },
    /// `balls[index]` of the wire frame, counted from 0.
    Ball {
        /// Its position in the list, counted from 0.
        index: usize,
    },
}

/// One detection that [`vision_frame_from_wire`] left out of its frame, and why.
#[derive(Debug)]
pub struct RefusedDetection {
    /// Where it was in the wire frame.
    pub detection: Detection,
    /// Why it was refused: [`ProtocolError::NonFinite`] (the first non-finite field),
    /// [`ProtocolError::RobotIdOutOfRange`] or [`ProtocolError::MissingField`] (a robot
    /// without `robot_id`).
    pub error: ProtocolError,
}

/// What [`vision_frame_from_wire`] made of one detection frame: the valid detections in
/// SI units, and every detection it refused.
///
/// Each wire detection ends up in exactly one place: `frame.robots.len() +
/// frame.balls.len() + refused.len()` equals the number of robots and balls on the wire.
/// The refused ones are not in `frame`; count or log them (`refused.len()`), since a
/// camera that keeps sending them is a fault someone should see.
#[derive(Debug)]
#[must_use = "the frame is in `.frame`, and `.refused` lists the detections that were left out"]
pub struct ConvertedFrame {
    /// The frame with every valid detection, m, s, rad, field frame.
    pub frame: VisionFrame,
    /// The refused detections, in wire order (yellow robots, blue robots, balls); empty
    /// for a clean frame (no allocation then).
    pub refused: Vec<RefusedDetection>,
}

fn robot_from_wire(
    robot: &SslDetectionRobot,
    team: Team,
) -> Result<RobotObservation, ProtocolError> {
    // A robot without an id cannot be told apart from its team-mates.
    let id = robot
        .robot_id
        .ok_or(ProtocolError::MissingField { field: "SSL_DetectionRobot.robot_id" })?;
    if id > MAX_ROBOT_ID {
        return Err(ProtocolError::RobotIdOutOfRange { id });
    }
    let x = finite(f64::from(robot.x), "SSL_DetectionRobot.x")?;
    let y = finite(f64::from(robot.y), "SSL_DetectionRobot.y")?;
    let orientation =
        finite(f64::from(robot.orientation.unwrap_or(0.0)), "SSL_DetectionRobot.orientation")?;
    let confidence = finite(f64::from(robot.confidence), "SSL_DetectionRobot.confidence")?;
    Ok(RobotObservation {
        team,
        id: id as u8,
        position: Point2::new(mm_to_m(x), mm_to_m(y)),
        orientation: wrap_angle(orientation),
        confidence,
    })
}

fn ball_from_wire(ball: &SslDetectionBall) -> Result<BallObservation, ProtocolError> {
    let x = finite(f64::from(ball.x), "SSL_DetectionBall.x")?;
    let y = finite(f64::from(ball.y), "SSL_DetectionBall.y")?;
    let confidence = finite(f64::from(ball.confidence), "SSL_DetectionBall.confidence")?;
    Ok(BallObservation { position: Point2::new(mm_to_m(x), mm_to_m(y)), confidence })
}

/// Converts one SSL-Vision detection frame (mm) to a [`VisionFrame`] (m, s, rad),
/// refusing bad detections one by one.
///
/// Two levels of refusal:
/// - **The frame** (`Err`): a non-finite `t_capture` or `t_sent`. Without a capture time
///   no detection of the frame can be placed in time, so nothing is converted.
/// - **One detection** (listed in [`ConvertedFrame::refused`], the rest of the frame is
///   kept): a robot or ball with a non-finite `x`, `y`, `orientation` or `confidence`
///   ([`ProtocolError::NonFinite`], naming the first such field), a robot id above 15
///   ([`ProtocolError::RobotIdOutOfRange`]), or a robot without `robot_id`
///   ([`ProtocolError::MissingField`]).
///
/// Every `camera_id` and `frame_number` is accepted (the wire's `uint32`), and so are
/// finite coordinates far outside any field: telling a field's detections from a
/// phantom's needs the geometry, which the caller has. Kept robots come yellow first,
/// then blue, each in wire order; a robot without an orientation gets heading 0 rad.
pub fn vision_frame_from_wire(frame: &SslDetectionFrame) -> Result<ConvertedFrame, ProtocolError> {
    let t_capture = finite(frame.t_capture, "SSL_DetectionFrame.t_capture")?;
    let t_sent = finite(frame.t_sent, "SSL_DetectionFrame.t_sent")?;
    let mut refused = Vec::new();
    let mut robots = Vec::with_capacity(frame.robots_yellow.len() + frame.robots_blue.len());
    for (list, team) in [(&frame.robots_yellow, Team::Yellow), (&frame.robots_blue, Team::Blue)] {
        for (index, robot) in list.iter().enumerate() {
            match robot_from_wire(robot, team) {
                Ok(seen) => robots.push(seen),
                Err(error) => refused
                    .push(RefusedDetection { detection: Detection::Robot { team, index }, error }),
            }
        }
    }
    let mut balls = Vec::with_capacity(frame.balls.len());
    for (index, ball) in frame.balls.iter().enumerate() {
        match ball_from_wire(ball) {
            Ok(seen) => balls.push(seen),
            Err(error) => {
                refused.push(RefusedDetection { detection: Detection::Ball { index }, error })
            }
        }
    }
    Ok(ConvertedFrame {
        frame: VisionFrame {
            camera_id: frame.camera_id,
            frame_number: frame.frame_number,
            t_capture,
            t_sent,
            robots,
            balls,
        },
        refused,
    })
}

fn wire_mm(m: f64, field: &'static str) -> Result<f32, ProtocolError> {
    let mm = m_to_mm(finite(m, field)?);
    if mm.abs() > f64::from(f32::MAX) {
        return Err(ProtocolError::OutOfWireRange { field, value: mm });
    }
    Ok(mm as f32)
}

fn wire_f32(value: f64, field: &'static str) -> Result<f32, ProtocolError> {
    let value = finite(value, field)?;
    if value.abs() > f64::from(f32::MAX) {
        return Err(ProtocolError::OutOfWireRange { field, value });
    }
    Ok(value as f32)
}

/// Converts a [`VisionFrame`] (m) to an SSL-Vision detection frame (mm), as a simulator
/// emits it. Pixel coordinates are unknown and written as 0; robot heights are not set.
pub fn vision_frame_to_wire(frame: &VisionFrame) -> Result<SslDetectionFrame, ProtocolError> {
    let mut wire = SslDetectionFrame {
        frame_number: frame.frame_number,
        t_capture: finite(frame.t_capture, "VisionFrame.t_capture")?,
        t_sent: finite(frame.t_sent, "VisionFrame.t_sent")?,
        t_capture_camera: None,
        camera_id: frame.camera_id,
        ..Default::default()
    };
    for robot in &frame.robots {
        if u32::from(robot.id) > MAX_ROBOT_ID {
            return Err(ProtocolError::RobotIdOutOfRange { id: robot.id.into() });
        }
        let detection = SslDetectionRobot {
            confidence: wire_f32(robot.confidence, "RobotObservation.confidence")?,
            robot_id: Some(robot.id.into()),
            x: wire_mm(robot.position.x, "RobotObservation.position.x")?,
            y: wire_mm(robot.position.y, "RobotObservation.position.y")?,
            orientation: Some(wire_f32(
                wrap_angle(finite(robot.orientation, "RobotObservation.orientation")?),
                "RobotObservation.orientation",
            )?),
            pixel_x: 0.0,
            pixel_y: 0.0,
            height: None,
        };
        match robot.team {
            Team::Yellow => wire.robots_yellow.push(detection),
            Team::Blue => wire.robots_blue.push(detection),
        }
    }
    for ball in &frame.balls {
        wire.balls.push(SslDetectionBall {
            confidence: wire_f32(ball.confidence, "BallObservation.confidence")?,
            area: None,
            x: wire_mm(ball.position.x, "BallObservation.position.x")?,
            y: wire_mm(ball.position.y, "BallObservation.position.y")?,
            z: None,
            pixel_x: 0.0,
            pixel_y: 0.0,
        });
    }
    Ok(wire)
}

/// Wraps [`vision_frame_to_wire`] in an `SSL_WrapperPacket` without geometry.
pub fn wrapper_from_vision_frame(frame: &VisionFrame) -> Result<SslWrapperPacket, ProtocolError> {
    Ok(SslWrapperPacket {
        detection: Some(vision_frame_to_wire(frame)?),
        geometry: None,
        source: None,
    })
}

/// Encodes a [`VisionFrame`] as the bytes of one vision UDP packet.
pub fn encode_vision_frame(frame: &VisionFrame) -> Result<Vec<u8>, ProtocolError> {
    Ok(wrapper_from_vision_frame(frame)?.encode_to_vec())
}

/// Turns a frame by π about the field centre: `(x, y, θ) → (−x, −y, θ + π)`.
///
/// Applying it twice gives the original frame back (up to rounding). Use it when the
/// team's own goal is at `+x` and the rest of the stack expects it at `−x`.
pub fn mirror_frame(frame: &VisionFrame) -> VisionFrame {
    let mut out = frame.clone();
    for robot in &mut out.robots {
        robot.position = Point2::new(-robot.position.x, -robot.position.y);
        robot.orientation = wrap_angle(robot.orientation + PI);
    }
    for ball in &mut out.balls {
        ball.position = Point2::new(-ball.position.x, -ball.position.y);
    }
    out
}

/// Settings of the [`CameraMerger`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MergeSettings {
    /// A camera's latest frame is dropped once it is this much older than the newest
    /// frame of any camera, s (> 0). SSL-Vision cameras run at 30…75 Hz.
    pub max_frame_age: f64,
    /// Ball detections of different cameras closer than this are one ball, m (≥ 0).
    pub ball_merge_radius: f64,
}

impl Default for MergeSettings {
    /// 0.1 s of staleness and 0.1 m for balls (half a robot diameter plus noise).
    fn default() -> Self {
        Self { max_frame_age: 0.1, ball_merge_radius: 0.1 }
    }
}

/// The world as all cameras currently see it, in the field frame (m, s, rad).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MergedFrame {
    /// Capture time of the newest camera frame that contributed, s (camera clock).
    pub t_capture: f64,
    /// The cameras whose frames were merged, ascending.
    pub cameras: Vec<u32>,
    /// One observation per `(team, id)`, sorted by team (blue first) then id; position is
    /// the confidence-weighted mean, heading the weighted circular mean, confidence the
    /// largest of the cameras'.
    pub robots: Vec<RobotObservation>,
    /// Ball clusters, most confident first; position is the confidence-weighted mean.
    pub balls: Vec<BallObservation>,
}

/// Keeps the latest frame of every camera and merges them into one view.
///
/// The caller owns it and feeds frames in arrival order; it reads no clock: staleness is
/// judged on the frames' own `t_capture`.
#[derive(Debug, Clone, Default)]
pub struct CameraMerger {
    settings: MergeSettings,
    latest: BTreeMap<u32, VisionFrame>,
}

impl CameraMerger {
    /// A merger with the given settings.
    pub fn new(settings: MergeSettings) -> Self {
        Self { settings, latest: BTreeMap::new() }
    }

    /// The settings in use.
    pub fn settings(&self) -> MergeSettings {
        self.settings
    }

    /// Stores `frame` as its camera's latest (replacing an older one; a frame older than
    /// the stored one of the same camera is ignored) and returns the merged view.
    pub fn push(&mut self, frame: VisionFrame) -> MergedFrame {
        let newer =
            self.latest.get(&frame.camera_id).is_none_or(|old| frame.t_capture >= old.t_capture);
        if newer {
            self.latest.insert(frame.camera_id, frame);
        }
        self.merged()
    }

    /// The merged view of the stored frames.
    pub fn merged(&self) -> MergedFrame {
        let newest = self.latest.values().map(|f| f.t_capture).fold(f64::NEG_INFINITY, f64::max);
        let fresh: Vec<&VisionFrame> = self
            .latest
            .values()
            .filter(|f| newest - f.t_capture <= self.settings.max_frame_age)
            .collect();
        merge_frames(&fresh, self.settings.ball_merge_radius)
    }
}

struct RobotSum {
    weight: f64,
    x: f64,
    y: f64,
    sin: f64,
    cos: f64,
    confidence: f64,
}

/// Merges simultaneous frames of different cameras (see [`MergedFrame`] for the rules).
///
/// Detections with zero confidence still count, with a tiny weight, so that a camera
/// reporting confidence 0 does not make a robot vanish.
pub fn merge_frames(frames: &[&VisionFrame], ball_merge_radius: f64) -> MergedFrame {
    const MIN_WEIGHT: f64 = 1e-9;
    let mut robots: BTreeMap<(u8, u8), RobotSum> = BTreeMap::new();
    let mut clusters: Vec<(f64, f64, f64, f64)> = Vec::new(); // (Σw·x, Σw·y, Σw, max confidence)
    let mut merged = MergedFrame { t_capture: f64::NEG_INFINITY, ..Default::default() };
    for frame in frames {
        merged.t_capture = merged.t_capture.max(frame.t_capture);
        merged.cameras.push(frame.camera_id);
        for robot in &frame.robots {
            let team = match robot.team {
                Team::Blue => 0,
                Team::Yellow => 1,
            };
            let w = robot.confidence.max(MIN_WEIGHT);
            let sum = robots.entry((team, robot.id)).or_insert(RobotSum {
                weight: 0.0,
                x: 0.0,
                y: 0.0,
                sin: 0.0,
                cos: 0.0,
                confidence: 0.0,
            });
            sum.weight += w;
            sum.x += w * robot.position.x;
            sum.y += w * robot.position.y;
            sum.sin += w * robot.orientation.sin();
            sum.cos += w * robot.orientation.cos();
            sum.confidence = sum.confidence.max(robot.confidence);
        }
        for ball in &frame.balls {
            let w = ball.confidence.max(MIN_WEIGHT);
            let near = clusters.iter_mut().find(|c| {
                let (cx, cy) = (c.0 / c.2, c.1 / c.2);
                (cx - ball.position.x).hypot(cy - ball.position.y) <= ball_merge_radius
            });
            match near {
                Some(c) => {
                    c.0 += w * ball.position.x;
                    c.1 += w * ball.position.y;
                    c.2 += w;
                    c.3 = c.3.max(ball.confidence);
                }
                None => {
                    clusters.push((w * ball.position.x, w * ball.position.y, w, ball.confidence))
                }
            }
        }
    }
    if frames.is_empty() {
        merged.t_capture = 0.0;
    }
    merged.cameras.sort_unstable();
    merged.cameras.dedup();
    merged.robots = robots
        .into_iter()
        .map(|((team, id), s)| RobotObservation {
            team: if team == 0 { Team::Blue } else { Team::Yellow },
            id,
            position: Point2::new(s.x / s.weight, s.y / s.weight),
            orientation: wrap_angle(s.sin.atan2(s.cos)),
            confidence: s.confidence,
        })
        .collect();
    merged.balls = clusters
        .into_iter()
        .map(|(x, y, w, confidence)| BallObservation {
            position: Point2::new(x / w, y / w),
            confidence,
        })
        .collect();
    merged.balls.sort_by(|a, b| b.confidence.total_cmp(&a.confidence));
    merged
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn robot(
        team: Team,
        id: u8,
        x: f64,
        y: f64,
        orientation: f64,
        confidence: f64,
    ) -> RobotObservation {
        RobotObservation { team, id, position: Point2::new(x, y), orientation, confidence }
    }

    fn frame(
        camera_id: u32,
        t: f64,
        robots: Vec<RobotObservation>,
        balls: Vec<(f64, f64, f64)>,
    ) -> VisionFrame {
        VisionFrame {
            camera_id,
            frame_number: 1,
            t_capture: t,
            t_sent: t,
            robots,
            balls: balls
                .into_iter()
                .map(|(x, y, confidence)| BallObservation {
                    position: Point2::new(x, y),
                    confidence,
                })
                .collect(),
        }
    }

    #[test]
    fn wrap_angle_lands_in_the_half_open_interval() {
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(0.5 + 4.0 * PI) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn merger_weights_by_confidence_and_handles_the_angle_seam() {
        let mut merger = CameraMerger::new(MergeSettings::default());
        merger.push(frame(
            0,
            1.0,
            vec![robot(Team::Blue, 3, 1.0, 0.0, PI - 0.1, 0.75)],
            vec![(0.0, 0.0, 0.5)],
        ));
        let merged = merger.push(frame(
            1,
            1.01,
            vec![
                robot(Team::Blue, 3, 2.0, 1.0, -PI + 0.1, 0.25),
                robot(Team::Yellow, 3, 0.0, 0.0, 0.0, 0.5),
            ],
            vec![(0.05, 0.0, 0.5), (3.0, 3.0, 0.9)],
        ));
        assert_eq!(merged.cameras, vec![0, 1]);
        assert_eq!(merged.t_capture, 1.01);
        assert_eq!(merged.robots.len(), 2);
        let blue = merged.robots[0];
        assert_eq!((blue.team, blue.id), (Team::Blue, 3));
        // Weighted mean: (0.75·1 + 0.25·2) / 1 = 1.25; y = 0.25.
        assert!((blue.position.x - 1.25).abs() < 1e-12 && (blue.position.y - 0.25).abs() < 1e-12);
        // The circular mean of π−0.1 and −π+0.1 is near π, not near 0.
        assert!(blue.orientation.abs() > 3.0, "orientation {}", blue.orientation);
        assert_eq!(blue.confidence, 0.75);
        // Balls within 0.1 m merge; the far one stays separate and, more confident, comes first.
        assert_eq!(merged.balls.len(), 2);
        assert_eq!(merged.balls[0].position, Point2::new(3.0, 3.0));
        assert!((merged.balls[1].position.x - 0.025).abs() < 1e-12);
    }

    #[test]
    fn stale_cameras_and_old_frames_are_dropped() {
        let mut merger =
            CameraMerger::new(MergeSettings { max_frame_age: 0.05, ball_merge_radius: 0.1 });
        merger.push(frame(0, 1.0, vec![robot(Team::Blue, 1, 1.0, 0.0, 0.0, 1.0)], vec![]));
        let merged =
            merger.push(frame(1, 1.2, vec![robot(Team::Blue, 2, 0.0, 0.0, 0.0, 1.0)], vec![]));
        assert_eq!(merged.cameras, vec![1]);
        assert_eq!(merged.robots.len(), 1);
        // An older frame of camera 1 does not replace the newer one.
        let merged = merger.push(frame(1, 1.1, vec![], vec![]));
        assert_eq!(merged.robots.len(), 1);
        assert_eq!(merged.t_capture, 1.2);
    }

    /// A wire frame of camera 3 at 10 s with `robots` yellow robots (id = index, at
    /// `(100·i, −50·i)` mm) and `balls` balls (at `(10·i, 20·i)` mm).
    fn wire_frame(robots: u32, balls: u32) -> SslDetectionFrame {
        SslDetectionFrame {
            frame_number: 7,
            t_capture: 10.0,
            t_sent: 10.01,
            camera_id: 3,
            robots_yellow: (0..robots)
                .map(|i| SslDetectionRobot {
                    confidence: 0.9,
                    robot_id: Some(i),
                    x: 100.0 * i as f32,
                    y: -50.0 * i as f32,
                    orientation: Some(0.5),
                    ..Default::default()
                })
                .collect(),
            balls: (0..balls)
                .map(|i| SslDetectionBall {
                    confidence: 0.8,
                    x: 10.0 * i as f32,
                    y: 20.0 * i as f32,
                    ..Default::default()
                })
                .collect(),
            ..Default::default()
        }
    }

    #[test]
    fn a_bad_robot_is_refused_alone_and_its_team_mates_kept() {
        let mut wire = wire_frame(4, 2);
        wire.robots_yellow[0].robot_id = None;
        wire.robots_yellow[1].robot_id = Some(16);
        wire.robots_yellow[2].x = f32::NAN;
        let converted = vision_frame_from_wire(&wire).unwrap();
        let ids: Vec<u8> = converted.frame.robots.iter().map(|r| r.id).collect();
        assert_eq!(ids, vec![3]);
        assert_eq!(converted.frame.robots[0].position, Point2::new(0.3, -0.15));
        assert_eq!(converted.frame.balls.len(), 2);
        assert_eq!((converted.frame.camera_id, converted.frame.t_capture), (3, 10.0));
        let refused: Vec<_> = converted.refused.iter().map(|r| r.detection).collect();
        assert_eq!(
            refused,
            (0..3).map(|index| Detection::Robot { team: Team::Yellow, index }).collect::<Vec<_>>()
        );
        assert!(matches!(
            converted.refused[0].error,
            ProtocolError::MissingField { field: "SSL_DetectionRobot.robot_id" }
        ));
        assert!(matches!(converted.refused[1].error, ProtocolError::RobotIdOutOfRange { id: 16 }));
        assert!(matches!(
            converted.refused[2].error,
            ProtocolError::NonFinite { field: "SSL_DetectionRobot.x" }
        ));
    }

    #[test]
    fn a_bad_ball_is_refused_alone_and_a_clean_frame_refuses_nothing() {
        let mut wire = wire_frame(2, 3);
        assert!(vision_frame_from_wire(&wire).unwrap().refused.is_empty());
        wire.balls[1].confidence = f32::INFINITY;
        let converted = vision_frame_from_wire(&wire).unwrap();
        assert_eq!(converted.frame.robots.len(), 2);
        let kept: Vec<_> = converted.frame.balls.iter().map(|b| b.position).collect();
        assert_eq!(kept, vec![Point2::new(0.0, 0.0), Point2::new(0.02, 0.04)]);
        assert_eq!(converted.refused.len(), 1);
        assert_eq!(converted.refused[0].detection, Detection::Ball { index: 1 });
        assert!(matches!(
            converted.refused[0].error,
            ProtocolError::NonFinite { field: "SSL_DetectionBall.confidence" }
        ));
    }

    #[test]
    fn a_frame_without_a_finite_time_is_refused_whole() {
        for (t_capture, t_sent, field) in [
            (f64::NAN, 1.0, "SSL_DetectionFrame.t_capture"),
            (f64::INFINITY, 1.0, "SSL_DetectionFrame.t_capture"),
            (1.0, f64::NEG_INFINITY, "SSL_DetectionFrame.t_sent"),
        ] {
            let wire = SslDetectionFrame { t_capture, t_sent, ..wire_frame(3, 1) };
            match vision_frame_from_wire(&wire) {
                Err(ProtocolError::NonFinite { field: f }) => assert_eq!(f, field),
                other => panic!("expected NonFinite {{ {field} }}, got {other:?}"),
            }
        }
    }

    /// How a proptest poisons one detection (balls have no orientation and no id).
    #[derive(Debug, Clone, Copy)]
    enum Poison {
        X(f32),
        Y(f32),
        Confidence(f32),
        Orientation(f32),
        Id(u32),
        NoId,
    }

    fn non_finite() -> impl Strategy<Value = f32> {
        prop_oneof![Just(f32::NAN), Just(f32::INFINITY), Just(f32::NEG_INFINITY)]
    }

    fn ball_poison() -> impl Strategy<Value = Poison> {
        prop_oneof![
            non_finite().prop_map(Poison::X),
            non_finite().prop_map(Poison::Y),
            non_finite().prop_map(Poison::Confidence),
        ]
    }

    fn robot_poison() -> impl Strategy<Value = Poison> {
        prop_oneof![
            3 => ball_poison(),
            1 => non_finite().prop_map(Poison::Orientation),
            1 => (16u32..).prop_map(Poison::Id),
            1 => Just(Poison::NoId),
        ]
    }

    /// A valid robot `(id, x mm, y mm, orientation rad, confidence)`, maybe poisoned.
    type WireRobot = ((u32, f32, f32, f32, f32), Option<Poison>);
    /// A valid ball `(x mm, y mm, confidence)`, maybe poisoned.
    type WireBall = ((f32, f32, f32), Option<Poison>);

    fn wire_robot() -> impl Strategy<Value = WireRobot> {
        (
            (0u32..=15, -7.0e3f32..7.0e3, -5.0e3f32..5.0e3, -10.0f32..10.0, 0.0f32..=1.0),
            proptest::option::weighted(0.3, robot_poison()),
        )
    }

    fn wire_ball() -> impl Strategy<Value = WireBall> {
        (
            (-7.0e3f32..7.0e3, -5.0e3f32..5.0e3, 0.0f32..=1.0),
            proptest::option::weighted(0.3, ball_poison()),
        )
    }

    fn robot_to_wire(
        &((id, x, y, orientation, confidence), poison): &WireRobot,
    ) -> SslDetectionRobot {
        let mut r = SslDetectionRobot {
            confidence,
            robot_id: Some(id),
            x,
            y,
            orientation: Some(orientation),
            ..Default::default()
        };
        match poison {
            Some(Poison::X(v)) => r.x = v,
            Some(Poison::Y(v)) => r.y = v,
            Some(Poison::Confidence(v)) => r.confidence = v,
            Some(Poison::Orientation(v)) => r.orientation = Some(v),
            Some(Poison::Id(id)) => r.robot_id = Some(id),
            Some(Poison::NoId) => r.robot_id = None,
            None => {}
        }
        r
    }

    fn ball_to_wire(&((x, y, confidence), poison): &WireBall) -> SslDetectionBall {
        let mut b = SslDetectionBall { confidence, x, y, ..Default::default() };
        match poison {
            Some(Poison::X(v)) => b.x = v,
            Some(Poison::Y(v)) => b.y = v,
            Some(Poison::Confidence(v)) => b.confidence = v,
            _ => {}
        }
        b
    }

    /// Whether `error` is the one `poison` must cause.
    fn error_fits(error: &ProtocolError, poison: Poison, ball: bool) -> bool {
        let field = |robot: &str, ball_field: &str| matches!(error, ProtocolError::NonFinite { field } if *field == if ball { ball_field } else { robot });
        match poison {
            Poison::X(_) => field("SSL_DetectionRobot.x", "SSL_DetectionBall.x"),
            Poison::Y(_) => field("SSL_DetectionRobot.y", "SSL_DetectionBall.y"),
            Poison::Confidence(_) => {
                field("SSL_DetectionRobot.confidence", "SSL_DetectionBall.confidence")
            }
            Poison::Orientation(_) => field("SSL_DetectionRobot.orientation", ""),
            Poison::Id(id) => {
                matches!(error, ProtocolError::RobotIdOutOfRange { id: e } if *e == id)
            }
            Poison::NoId => matches!(
                error,
                ProtocolError::MissingField { field: "SSL_DetectionRobot.robot_id" }
            ),
        }
    }

    proptest! {
        /// Random frames with random detections poisoned: every valid detection comes
        /// through unchanged (against the closed form mm / 1000 and the wrapped heading,
        /// and against the frame built from the valid ones alone), and every poisoned one
        /// is refused, exactly once, at its wire position and with its own error.
        #[test]
        fn poisoned_detections_are_refused_one_by_one(
            yellow in proptest::collection::vec(wire_robot(), 0..12),
            blue in proptest::collection::vec(wire_robot(), 0..12),
            balls in proptest::collection::vec(wire_ball(), 0..6),
            camera_id: u32,
            frame_number: u32,
            t_capture in -1.0e9f64..1.0e9,
        ) {
            let build = |keep: &dyn Fn(&Option<Poison>) -> bool| SslDetectionFrame {
                frame_number,
                t_capture,
                t_sent: t_capture + 0.01,
                camera_id,
                robots_yellow: yellow.iter().filter(|r| keep(&r.1)).map(robot_to_wire).collect(),
                robots_blue: blue.iter().filter(|r| keep(&r.1)).map(robot_to_wire).collect(),
                balls: balls.iter().filter(|b| keep(&b.1)).map(ball_to_wire).collect(),
                ..Default::default()
            };
            let converted = vision_frame_from_wire(&build(&|_| true)).unwrap();

            let mut robots = Vec::new();
            let mut refused = Vec::new();
            for (list, team) in [(&yellow, Team::Yellow), (&blue, Team::Blue)] {
                for (index, &((id, x, y, orientation, confidence), poison)) in list.iter().enumerate() {
                    match poison {
                        Some(p) => refused.push((Detection::Robot { team, index }, p, false)),
                        None => robots.push(RobotObservation {
                            team,
                            id: id as u8,
                            position: Point2::new(f64::from(x) / 1000.0, f64::from(y) / 1000.0),
                            orientation: wrap_angle(f64::from(orientation)),
                            confidence: f64::from(confidence),
                        }),
                    }
                }
            }
            let mut kept_balls = Vec::new();
            for (index, &((x, y, confidence), poison)) in balls.iter().enumerate() {
                match poison {
                    Some(p) => refused.push((Detection::Ball { index }, p, true)),
                    None => kept_balls.push(BallObservation {
                        position: Point2::new(f64::from(x) / 1000.0, f64::from(y) / 1000.0),
                        confidence: f64::from(confidence),
                    }),
                }
            }
            prop_assert_eq!(&converted.frame.robots, &robots);
            prop_assert_eq!(&converted.frame.balls, &kept_balls);
            prop_assert_eq!(
                (converted.frame.camera_id, converted.frame.frame_number, converted.frame.t_capture),
                (camera_id, frame_number, t_capture)
            );
            prop_assert_eq!(converted.refused.len(), refused.len());
            for (got, (detection, poison, ball)) in converted.refused.iter().zip(&refused) {
                prop_assert_eq!(got.detection, *detection);
                prop_assert!(error_fits(&got.error, *poison, *ball), "{:?} for {:?}", got.error, poison);
            }
            let clean = vision_frame_from_wire(&build(&|p| p.is_none())).unwrap();
            prop_assert!(clean.refused.is_empty());
            prop_assert_eq!(clean.frame, converted.frame);
        }

        #[test]
        fn mirroring_twice_is_the_identity(x in -6.0f64..6.0, y in -4.5f64..4.5, th in -3.0f64..3.0) {
            let f = frame(0, 0.0, vec![robot(Team::Blue, 1, x, y, th, 1.0)], vec![(x, y, 1.0)]);
            let once = mirror_frame(&f);
            prop_assert!((once.robots[0].position.x + x).abs() < 1e-12);
            let twice = mirror_frame(&once);
            prop_assert!((twice.robots[0].position - f.robots[0].position).norm() < 1e-12);
            prop_assert!(wrap_angle(twice.robots[0].orientation - th).abs() < 1e-9);
        }

        /// One camera's frame merges to itself (up to the sort by team and id).
        #[test]
        fn merging_one_frame_keeps_its_robots(n in 0usize..16, x in -6.0f64..6.0, c in 0.01f64..1.0) {
            let robots: Vec<_> = (0..n).map(|i| robot(Team::Yellow, i as u8, x + i as f64, -x, 0.1 * i as f64, c)).collect();
            let f = frame(4, 2.0, robots.clone(), vec![]);
            let merged = merge_frames(&[&f], 0.1);
            prop_assert_eq!(merged.robots.len(), n);
            for (a, b) in robots.iter().zip(&merged.robots) {
                prop_assert!((a.position - b.position).norm() < 1e-12);
                prop_assert!(wrap_angle(a.orientation - b.orientation).abs() < 1e-12);
            }
        }

        /// The merged position of a robot seen by several cameras lies within the
        /// bounding box of its detections.
        #[test]
        fn merged_position_is_a_convex_combination(
            dets in proptest::collection::vec((-6.0f64..6.0, -4.5f64..4.5, 0.0f64..1.0), 1..6),
        ) {
            let frames: Vec<VisionFrame> = dets
                .iter()
                .enumerate()
                .map(|(i, &(x, y, c))| frame(i as u32, 0.0, vec![robot(Team::Blue, 0, x, y, 0.0, c)], vec![]))
                .collect();
            let refs: Vec<&VisionFrame> = frames.iter().collect();
            let merged = merge_frames(&refs, 0.1);
            let p = merged.robots[0].position;
            let (lo, hi) = dets.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), d| (lo.min(d.0), hi.max(d.0)));
            prop_assert!(p.x >= lo - 1e-9 && p.x <= hi + 1e-9);
        }
    }
}
