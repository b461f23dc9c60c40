//! Shared scenario helpers for the strategy integration tests.
#![allow(dead_code)]

use nalgebra::{Isometry2, Point2, Vector2};
use smallsize_strategy::*;
use smallsize_types::{
    FieldEnd, FieldGeometry, GoalSide, MAX_BALL_SPEED_MPS, RefereeCommand, STOP_BALL_DISTANCE_M,
    STOP_SPEED_LIMIT_MPS, Stage, Team,
};

/// A referee message for blue (us) with the given command.
pub fn referee(command: RefereeCommand, counter: u32, side: GoalSide) -> RefereeInput {
    RefereeInput {
        command,
        command_counter: counter,
        next_command: None,
        stage: Stage::NormalFirstHalf,
        designated_position: None,
        our_color: Team::Blue,
        our_goal_side: side,
        our_goalkeeper_id: Some(0),
        our_score: 0,
        their_score: 0,
    }
}

/// Our robots spread over our half of the field frame (goal on `side`), theirs over
/// their half, and the ball.
pub fn world(field: &FieldGeometry, side: GoalSide, n: u32, ball: Point2<f64>) -> WorldView {
    let l = field.length();
    let w = field.width();
    let team = |p: Point2<f64>| side.team_to_field(p);
    let ours = (0..n)
        .map(|id| {
            let p = team(Point2::new(
                -l * 0.4 + 0.35 * (id % 4) as f64,
                -w * 0.3 + 0.55 * (id / 4) as f64 + 0.1 * id as f64,
            ));
            RobotView { id, pose: Isometry2::new(p.coords, 0.0), velocity: Vector2::zeros() }
        })
        .collect();
    let theirs = (0..n)
        .map(|id| {
            let p =
                team(Point2::new(l * 0.3 - 0.4 * (id % 3) as f64, -w * 0.35 + 0.6 * id as f64 % w));
            RobotView { id, pose: Isometry2::new(p.coords, 3.1), velocity: Vector2::zeros() }
        })
        .collect();
    WorldView {
        ours,
        theirs,
        ball: Some(BallView { position: ball, velocity: Vector2::zeros() }),
        our_goal_line_crossing: None,
    }
}

/// Target of an intent in the team frame.
pub fn team_target(i: &RobotCommandIntent, side: GoalSide) -> Point2<f64> {
    side.field_to_team(Point2::from(i.target.translation.vector))
}

/// Checks the rules that hold in every state: no non-goalie target in a defense area,
/// kicks ≤ 6.5 m/s, targets in the field or its boundary area.
pub fn check_always(
    field: &FieldGeometry,
    cfg: &StrategyConfig,
    side: GoalSide,
    intents: &[RobotCommandIntent],
) {
    for i in intents {
        let p = team_target(i, side);
        let out = field.facts().boundary_width_m - cfg.robot_radius_m + 1e-6;
        assert!(
            p.x.abs() <= field.length() / 2.0 + out && p.y.abs() <= field.width() / 2.0 + out,
            "{:?} at {p} is off the field",
            i.role
        );
        if i.role != Role::Goalkeeper && i.role != Role::Halted {
            for end in [FieldEnd::Ours, FieldEnd::Theirs] {
                let d = field.defense_area_distance(p, end);
                assert!(
                    d >= cfg.robot_radius_m - 1e-6,
                    "{:?} at {p} is {d} m from the {end:?} area",
                    i.role
                );
            }
        }
        match i.kick {
            KickIntent::Flat { speed_mps } | KickIntent::Chip { speed_mps } => {
                assert!(speed_mps > 0.0 && speed_mps <= MAX_BALL_SPEED_MPS)
            }
            KickIntent::None => {}
        }
    }
}

/// Checks the keep-out rules: ≥ 0.5 m + robot radius from the ball and no kick.
pub fn check_keep_out(
    cfg: &StrategyConfig,
    side: GoalSide,
    ball: Point2<f64>,
    intents: &[RobotCommandIntent],
) {
    let ball = side.field_to_team(ball);
    for i in intents {
        let p = team_target(i, side);
        assert!(
            (p - ball).norm() >= STOP_BALL_DISTANCE_M + cfg.robot_radius_m - 1e-6,
            "{:?} at {p} too close to the ball {ball}",
            i.role
        );
        assert_eq!(i.kick, KickIntent::None);
    }
}

/// Checks the stop rules: the keep-out rules and ≤ 1.5 m/s.
pub fn check_stop(
    cfg: &StrategyConfig,
    side: GoalSide,
    ball: Point2<f64>,
    intents: &[RobotCommandIntent],
) {
    check_keep_out(cfg, side, ball, intents);
    for i in intents {
        assert!(i.max_speed_mps <= STOP_SPEED_LIMIT_MPS);
    }
}

/// The set of roles in the intents.
pub fn roles(intents: &[RobotCommandIntent]) -> Vec<Role> {
    let mut r: Vec<Role> = intents.iter().map(|i| i.role).collect();
    r.sort();
    r
}
