//! The field as Foxglove draws it: `foxglove.SceneUpdate` messages (the SDK's well-known
//! schema, descriptors embedded) for the 3D panel, in one frame `field` (x, y as the SSL
//! field frame, z up, metres).
//!
//! Two channels: `/scene/field` carries the field lines and goals (one entity, re-sent once
//! a second so a late viewer gets it), `/scene` carries what moves: every robot (cylinder
//! in its team's colour, an arrow for its heading, its id), the ball, and for each robot the
//! AI controls its planned path and target this frame. Each `/scene` message first deletes
//! every older entity of the topic, so robots that left the field vanish.

use std::collections::BTreeMap;

use foxglove::messages::{
    ArrowPrimitive, Color, CubePrimitive, CylinderPrimitive, LinePrimitive, Point3, Pose,
    Quaternion, SceneEntity, SceneEntityDeletion, SceneUpdate, SpherePrimitive, TextPrimitive,
    Timestamp, Vector3, line_primitive, scene_entity_deletion,
};
use nalgebra::{Isometry2, Point2};
use prost::Message;
use smallsize_protocol::{VisionFrame, VisionGeometry};
use smallsize_types::Team;

/// Frame id of every entity.
pub const FRAME_ID: &str = "field";
/// Robot diameter and height drawn, m (rules: ≤ 0.18 × 0.15).
const ROBOT_DIAMETER_M: f64 = 0.18;
const ROBOT_HEIGHT_M: f64 = 0.15;
/// Ball diameter, m.
const BALL_DIAMETER_M: f64 = 0.043;
/// Field line width drawn, m (rules: 0.01).
const LINE_M: f64 = 0.01;
/// Points on the centre circle.
const CIRCLE_POINTS: usize = 64;
/// Vision robots unseen for this long leave the scene, s.
const VISION_FORGET_S: f64 = 0.5;

/// A robot as the scene draws it: field frame, m and rad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneRobot {
    /// Team colour.
    pub team: Team,
    /// Robot id.
    pub id: u8,
    /// Position, m.
    pub position: Point2<f64>,
    /// Heading, rad, counter-clockwise from +x.
    pub orientation: f64,
}

/// One controlled robot's plan this frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenePlan {
    /// Team colour.
    pub team: Team,
    /// Robot id.
    pub id: u8,
    /// Planned path from the robot to its target, m (at least the start).
    pub path: Vec<Point2<f64>>,
    /// Target pose, m and rad.
    pub target: Isometry2<f64>,
}

/// What moves, at one instant.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SceneFrame {
    /// Time of the frame, s (simulated, or the AI clock in `play`).
    pub t_s: f64,
    /// Every robot on the field.
    pub robots: Vec<SceneRobot>,
    /// The ball: position, m, and height above the ground, m.
    pub ball: Option<(Point2<f64>, f64)>,
    /// Plans of the robots the AI controls.
    pub plans: Vec<ScenePlan>,
}

/// Entity-id counts of a scene, for tests and logs.
pub fn entity_ids(update: &SceneUpdate) -> Vec<&str> {
    update.entities.iter().map(|e| e.id.as_str()).collect()
}

fn timestamp(t_s: f64) -> Timestamp {
    Timestamp::saturating_from_epoch_secs_f64(t_s.max(0.0))
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

fn team_color(team: Team, alpha: f64) -> Color {
    match team {
        Team::Blue => color(0.15, 0.35, 1.0, alpha),
        Team::Yellow => color(1.0, 0.85, 0.1, alpha),
    }
}

fn team_name(team: Team) -> &'static str {
    match team {
        Team::Blue => "blue",
        Team::Yellow => "yellow",
    }
}

fn point(x: f64, y: f64, z: f64) -> Point3 {
    Point3 { x, y, z }
}

/// A pose at (x, y, z) with heading `yaw` (rad) about +z.
fn pose(x: f64, y: f64, z: f64, yaw: f64) -> Pose {
    // q = (0, 0, sin(ψ/2), cos(ψ/2))
    let (s, c) = (0.5 * yaw).sin_cos();
    Pose {
        position: Some(Vector3 { x, y, z }),
        orientation: Some(Quaternion { x: 0.0, y: 0.0, z: s, w: c }),
    }
}

fn line(
    kind: line_primitive::Type,
    points: Vec<Point3>,
    c: Color,
    thickness: f64,
) -> LinePrimitive {
    LinePrimitive {
        r#type: kind as i32,
        pose: Some(pose(0.0, 0.0, 0.0, 0.0)),
        thickness,
        scale_invariant: false,
        points,
        color: Some(c),
        colors: Vec::new(),
        indices: Vec::new(),
    }
}

fn entity(id: String, t_s: f64) -> SceneEntity {
    SceneEntity {
        timestamp: Some(timestamp(t_s)),
        frame_id: FRAME_ID.into(),
        id,
        ..Default::default()
    }
}

/// The field (`/scene/field`): the grass, touch and goal lines, halfway and centre lines,
/// centre circle, both defense areas and both goals, from the geometry packet's SI view.
pub fn field_scene(g: &VisionGeometry, t_s: f64) -> SceneUpdate {
    let (hl, hw) = (0.5 * g.field_length, 0.5 * g.field_width);
    let white = color(1.0, 1.0, 1.0, 1.0);
    let z = 0.001;
    let mut field = entity("field".into(), t_s);
    let b = g.boundary_width;
    field.cubes.push(CubePrimitive {
        pose: Some(pose(0.0, 0.0, -0.005, 0.0)),
        size: Some(Vector3 { x: g.field_length + 2.0 * b, y: g.field_width + 2.0 * b, z: 0.01 }),
        color: Some(color(0.1, 0.45, 0.15, 1.0)),
    });
    let corners = vec![point(-hl, -hw, z), point(hl, -hw, z), point(hl, hw, z), point(-hl, hw, z)];
    field.lines.push(line(line_primitive::Type::LineLoop, corners, white, LINE_M));
    field.lines.push(line(
        line_primitive::Type::LineList,
        vec![point(0.0, -hw, z), point(0.0, hw, z), point(-hl, 0.0, z), point(hl, 0.0, z)],
        white,
        LINE_M,
    ));
    let r = g.center_circle_radius.unwrap_or(0.5);
    let circle = (0..CIRCLE_POINTS)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / CIRCLE_POINTS as f64;
            point(r * a.cos(), r * a.sin(), z)
        })
        .collect();
    field.lines.push(line(line_primitive::Type::LineLoop, circle, white, LINE_M));
    for side in [-1.0, 1.0] {
        let x = side * hl;
        if let (Some(depth), Some(width)) = (g.defense_area_depth, g.defense_area_width) {
            let inner = x - side * depth;
            let area = vec![
                point(x, -0.5 * width, z),
                point(inner, -0.5 * width, z),
                point(inner, 0.5 * width, z),
                point(x, 0.5 * width, z),
            ];
            field.lines.push(line(line_primitive::Type::LineStrip, area, white, LINE_M));
        }
        let back = x + side * g.goal_depth;
        let gw = 0.5 * g.goal_width;
        let goal = vec![
            point(x, -gw, 0.02),
            point(back, -gw, 0.02),
            point(back, gw, 0.02),
            point(x, gw, 0.02),
        ];
        field.lines.push(line(
            line_primitive::Type::LineStrip,
            goal,
            color(0.1, 0.1, 0.1, 1.0),
            0.02,
        ));
    }
    SceneUpdate { deletions: Vec::new(), entities: vec![field] }
}

/// What moves (`/scene`): a deletion of all older entities, then one entity per robot
/// (`robot/<team>/<id>`), the ball (`ball`), and one per plan (`plan/<team>/<id>`).
pub fn moving_scene(frame: &SceneFrame) -> SceneUpdate {
    let t = frame.t_s;
    let mut entities = Vec::with_capacity(frame.robots.len() + frame.plans.len() + 1);
    for r in &frame.robots {
        let (x, y, th) = (r.position.x, r.position.y, r.orientation);
        let mut e = entity(format!("robot/{}/{}", team_name(r.team), r.id), t);
        e.cylinders.push(CylinderPrimitive {
            pose: Some(pose(x, y, 0.5 * ROBOT_HEIGHT_M, th)),
            size: Some(Vector3 { x: ROBOT_DIAMETER_M, y: ROBOT_DIAMETER_M, z: ROBOT_HEIGHT_M }),
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: Some(team_color(r.team, 1.0)),
        });
        e.arrows.push(ArrowPrimitive {
            pose: Some(pose(x, y, ROBOT_HEIGHT_M + 0.01, th)),
            shaft_length: 0.08,
            shaft_diameter: 0.02,
            head_length: 0.05,
            head_diameter: 0.05,
            color: Some(color(0.9, 0.1, 0.1, 1.0)),
        });
        e.texts.push(TextPrimitive {
            pose: Some(pose(x, y, ROBOT_HEIGHT_M + 0.1, 0.0)),
            billboard: true,
            font_size: 14.0,
            scale_invariant: true,
            color: Some(color(1.0, 1.0, 1.0, 1.0)),
            text: r.id.to_string(),
        });
        entities.push(e);
    }
    if let Some((p, h)) = frame.ball {
        let mut e = entity("ball".into(), t);
        e.spheres.push(SpherePrimitive {
            pose: Some(pose(p.x, p.y, h + 0.5 * BALL_DIAMETER_M, 0.0)),
            size: Some(Vector3 { x: BALL_DIAMETER_M, y: BALL_DIAMETER_M, z: BALL_DIAMETER_M }),
            color: Some(color(1.0, 0.45, 0.0, 1.0)),
        });
        entities.push(e);
    }
    for plan in &frame.plans {
        let mut e = entity(format!("plan/{}/{}", team_name(plan.team), plan.id), t);
        let c = team_color(plan.team, 0.8);
        if plan.path.len() >= 2 {
            let points = plan.path.iter().map(|p| point(p.x, p.y, 0.02)).collect();
            e.lines.push(line(line_primitive::Type::LineStrip, points, c, 0.015));
        }
        let (tx, ty) = (plan.target.translation.x, plan.target.translation.y);
        let heading = plan.target.rotation.angle();
        e.arrows.push(ArrowPrimitive {
            pose: Some(pose(tx, ty, 0.02, heading)),
            shaft_length: 0.1,
            shaft_diameter: 0.015,
            head_length: 0.05,
            head_diameter: 0.05,
            color: Some(c),
        });
        entities.push(e);
    }
    let deletions = vec![SceneEntityDeletion {
        timestamp: Some(timestamp(t)),
        r#type: scene_entity_deletion::Type::All as i32,
        id: String::new(),
    }];
    SceneUpdate { deletions, entities }
}

/// The encoded message.
pub fn encode(update: &SceneUpdate) -> Vec<u8> {
    update.encode_to_vec()
}

/// The newest robots and ball vision reported, for scenes in `play` (where vision is all
/// there is): each robot's latest observation, forgotten after 0.5 s without one.
#[derive(Debug, Clone, Default)]
pub struct VisionScene {
    robots: BTreeMap<(u8, u8), (f64, SceneRobot)>,
    ball: Option<(f64, Point2<f64>)>,
}

impl VisionScene {
    /// Takes in one camera frame.
    pub fn absorb(&mut self, frame: &VisionFrame) {
        let t = frame.t_capture;
        for r in &frame.robots {
            if !(r.position.x.is_finite() && r.position.y.is_finite() && r.orientation.is_finite())
            {
                continue;
            }
            let robot = SceneRobot {
                team: r.team,
                id: r.id,
                position: r.position,
                orientation: r.orientation,
            };
            let slot = self.robots.entry((r.team as u8, r.id)).or_insert((t, robot));
            if t >= slot.0 {
                *slot = (t, robot);
            }
        }
        if let Some(b) = frame.balls.iter().max_by(|a, b| a.confidence.total_cmp(&b.confidence))
            && b.position.x.is_finite()
            && b.position.y.is_finite()
            && self.ball.is_none_or(|(seen, _)| t >= seen)
        {
            self.ball = Some((t, b.position));
        }
    }

    /// The scene at capture time `now` (s, vision's clock) with `plans`.
    pub fn frame(&mut self, now: f64, t_s: f64, plans: Vec<ScenePlan>) -> SceneFrame {
        self.robots.retain(|_, (seen, _)| now - *seen < VISION_FORGET_S);
        if self.ball.is_some_and(|(seen, _)| now - seen >= VISION_FORGET_S) {
            self.ball = None;
        }
        SceneFrame {
            t_s,
            robots: self.robots.values().map(|(_, r)| *r).collect(),
            ball: self.ball.map(|(_, p)| (p, 0.0)),
            plans,
        }
    }

    /// Newest capture time seen, s.
    pub fn newest_capture(&self) -> Option<f64> {
        self.robots.values().map(|(t, _)| *t).chain(self.ball.map(|(t, _)| t)).reduce(f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use smallsize_protocol::{BallObservation, RobotObservation};

    fn geometry() -> VisionGeometry {
        VisionGeometry::from_field(&smallsize_sim::SimConfig::division_b().field)
    }

    #[test]
    fn the_field_has_its_lines_and_both_goals_inside_the_boundary() {
        let g = geometry();
        let update = field_scene(&g, 0.0);
        assert_eq!(entity_ids(&update), ["field"]);
        let field = &update.entities[0];
        // outline, halfway and centre lines, circle, 2 defense areas, 2 goals
        assert_eq!(field.lines.len(), 7);
        let reach_x = 0.5 * g.field_length + g.goal_depth + 1e-9;
        let reach_y = 0.5 * g.field_width + 1e-9;
        for p in field.lines.iter().flat_map(|l| &l.points) {
            assert!(p.x.abs() <= reach_x && p.y.abs() <= reach_y, "{p:?} outside the field");
        }
        let circle = &field.lines[2].points;
        for p in circle {
            let r = (p.x * p.x + p.y * p.y).sqrt();
            assert!((r - g.center_circle_radius.unwrap()).abs() < 1e-12);
        }
    }

    #[test]
    fn a_robot_heading_becomes_a_yaw_quaternion() {
        let frame = SceneFrame {
            t_s: 1.5,
            robots: vec![SceneRobot {
                team: Team::Yellow,
                id: 4,
                position: Point2::new(1.0, -2.0),
                orientation: std::f64::consts::FRAC_PI_2,
            }],
            ball: Some((Point2::new(0.1, 0.2), 0.0)),
            plans: vec![ScenePlan {
                team: Team::Yellow,
                id: 4,
                path: vec![Point2::new(1.0, -2.0), Point2::new(0.0, 0.0)],
                target: Isometry2::new(nalgebra::Vector2::new(0.0, 0.0), 0.3),
            }],
        };
        let update = moving_scene(&frame);
        assert_eq!(entity_ids(&update), ["robot/yellow/4", "ball", "plan/yellow/4"]);
        assert_eq!(update.deletions.len(), 1);
        let arrow = update.entities[0].arrows[0].pose.unwrap();
        let q = arrow.orientation.unwrap();
        // Rotating +x by q gives the heading direction (cos θ, sin θ).
        let heading = (2.0 * q.z * q.w).atan2(1.0 - 2.0 * q.z * q.z);
        assert!((heading - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert_eq!(update.entities[2].lines[0].points.len(), 2);
        let decoded = SceneUpdate::decode(encode(&update).as_slice()).unwrap();
        assert_eq!(decoded, update);
    }

    #[test]
    fn vision_scene_keeps_the_newest_observation_and_forgets_stale_robots() {
        let observation = |id, x| RobotObservation {
            team: Team::Blue,
            id,
            position: Point2::new(x, 0.0),
            orientation: 0.0,
            confidence: 1.0,
        };
        let frame = |t, robots, balls| VisionFrame {
            t_capture: t,
            t_sent: t,
            robots,
            balls,
            ..VisionFrame::default()
        };
        let mut scene = VisionScene::default();
        let ball = |x| vec![BallObservation { position: Point2::new(x, 0.5), confidence: 0.9 }];
        scene.absorb(&frame(1.0, vec![observation(1, 1.0), observation(2, 2.0)], ball(0.5)));
        // An older frame from another camera moves neither robot 1 nor the ball back.
        scene.absorb(&frame(0.9, vec![observation(1, -1.0)], ball(-0.5)));
        scene.absorb(&frame(1.4, vec![observation(1, 1.5), observation(3, f64::NAN)], vec![]));
        let f = scene.frame(1.45, 1.45, Vec::new());
        let xs: Vec<f64> = f.robots.iter().map(|r| r.position.x).collect();
        assert_eq!(xs, [1.5, 2.0]);
        assert_eq!(f.ball.map(|b| b.0.x), Some(0.5));
        let f = scene.frame(1.6, 1.6, Vec::new());
        assert_eq!(f.robots.len(), 1, "robot 2 last seen 0.6 s ago is forgotten");
        assert!(f.ball.is_none());
    }
}
