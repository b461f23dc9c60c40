//! Property tests of the whole strategy: whatever the world, no target breaks the stop
//! distance or enters a defense area (goalkeeper excepted), kicks stay ≤ 6.5 m/s and the
//! stop speed limit holds.

mod common;

use common::*;
use nalgebra::{Isometry2, Point2, Vector2};
use proptest::prelude::*;
use smallsize_strategy::Strategy;
use smallsize_strategy::*;
use smallsize_types::{FieldGeometry, GoalSide, RefereeCommand, STOP_SPEED_LIMIT_MPS, Team};

fn field_of(i: usize) -> FieldGeometry {
    [FieldGeometry::robocup_2013(), FieldGeometry::division_a(), FieldGeometry::division_b()][i]
}

/// Commands that leave the strategy in a state with ball keep-out for us.
const KEEP_OUT: [RefereeCommand; 4] = [
    RefereeCommand::Stop,
    RefereeCommand::DirectFree(Team::Yellow),
    RefereeCommand::Timeout(Team::Yellow),
    RefereeCommand::BallPlacement(Team::Yellow),
];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn no_target_breaks_the_rules(
        which in 0usize..3,
        positive in any::<bool>(),
        cmd in 0usize..4,
        ball in (-0.98f64..0.98, -0.98f64..0.98),
        ours in proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0, -3.0f64..3.0), 1..12),
        theirs in proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0), 0..12),
        placement in (-0.9f64..0.9, -0.9f64..0.9),
    ) {
        let field = field_of(which);
        let side = if positive { GoalSide::PositiveX } else { GoalSide::NegativeX };
        let cfg = StrategyConfig::new(field);
        let mut s = Strategy::new(cfg).unwrap();
        let (hl, hw) = (field.length() / 2.0, field.width() / 2.0);
        let ball = Point2::new(ball.0 * hl, ball.1 * hw);
        let world = WorldView {
            ours: ours.iter().enumerate().map(|(id, &(x, y, a))| RobotView {
                id: id as u32,
                pose: Isometry2::new(Vector2::new(x * hl, y * hw), a),
                velocity: Vector2::zeros(),
            }).collect(),
            theirs: theirs.iter().enumerate().map(|(id, &(x, y))| RobotView {
                id: id as u32,
                pose: Isometry2::new(Vector2::new(x * hl, y * hw), 0.0),
                velocity: Vector2::zeros(),
            }).collect(),
            ball: Some(BallView { position: ball, velocity: Vector2::zeros() }),
            our_goal_line_crossing: None,
        };
        let mut r = referee(KEEP_OUT[cmd], 1, side);
        let target = Point2::new(placement.0 * hl, placement.1 * hw);
        r.designated_position = Some(target);
        let out = s.update(&world, Some(&r));
        prop_assert_eq!(out.len(), ours.len());
        check_always(&field, &cfg, side, &out);
        check_keep_out(&cfg, side, ball, &out);
        if KEEP_OUT[cmd] != RefereeCommand::DirectFree(Team::Yellow) {
            prop_assert!(out.iter().all(|i| i.max_speed_mps <= STOP_SPEED_LIMIT_MPS));
        }
        if KEEP_OUT[cmd] == RefereeCommand::BallPlacement(Team::Yellow) {
            for i in &out {
                let p = Point2::from(i.target.translation.vector);
                prop_assert!(distance_to_segment(p, ball, target) >= cfg.stop_keep_out_m - 1e-6);
            }
        }
        // Then running play from the same world: still no defense-area target, kicks legal.
        let mut r2 = r;
        r2.command = RefereeCommand::ForceStart;
        r2.command_counter = 2;
        let out = s.update(&world, Some(&r2));
        check_always(&field, &cfg, side, &out);
    }
}

#[test]
fn non_finite_input_is_ignored_not_a_panic() {
    let field = FieldGeometry::division_b();
    let mut s = Strategy::new(StrategyConfig::new(field)).unwrap();
    let mut w = world(&field, GoalSide::NegativeX, 6, Point2::origin());
    w.ours[2].pose = Isometry2::new(Vector2::new(f64::NAN, 0.0), 0.0);
    w.theirs[1].pose = Isometry2::new(Vector2::new(f64::INFINITY, 0.0), 0.0);
    w.ball = Some(BallView { position: Point2::new(f64::NAN, 1.0), velocity: Vector2::zeros() });
    w.our_goal_line_crossing = Some(Point2::new(-4.5, f64::NAN));
    let out = s.update(&w, Some(&referee(RefereeCommand::ForceStart, 1, GoalSide::NegativeX)));
    assert_eq!(out.len(), 5);
    assert!(out.iter().all(|i| i.target.translation.vector.iter().all(|v| v.is_finite())));
}

#[test]
fn config_is_validated() {
    let mut cfg = StrategyConfig::new(FieldGeometry::division_a());
    cfg.shot_speed_mps = 8.0;
    assert!(matches!(Strategy::new(cfg), Err(StrategyError::OutOfRange { .. })));
    let mut cfg = StrategyConfig::new(FieldGeometry::division_a());
    cfg.stop_speed_limit_mps = 1.6;
    assert!(matches!(Strategy::new(cfg), Err(StrategyError::OutOfRange { .. })));
    let mut cfg = StrategyConfig::new(FieldGeometry::division_a());
    cfg.stop_keep_out_m = 0.4;
    assert!(matches!(Strategy::new(cfg), Err(StrategyError::OutOfRange { .. })));
}

#[test]
fn goalie_follows_the_predicted_crossing() {
    let field = FieldGeometry::division_b();
    let side = GoalSide::PositiveX;
    let mut s = Strategy::new(StrategyConfig::new(field)).unwrap();
    let mut w = world(&field, side, 6, side.team_to_field(Point2::new(-2.0, 0.5)));
    // Crossing of our goal line at team y = −0.3 (field frame mirrored).
    w.our_goal_line_crossing = Some(side.team_to_field(Point2::new(-4.5, -0.3)));
    let out = s.update(&w, Some(&referee(RefereeCommand::ForceStart, 1, side)));
    let g = out.iter().find(|i| i.role == Role::Goalkeeper).unwrap();
    let p = team_target(g, side);
    assert!((p.y + 0.3).abs() < 1e-9, "{p}");
    assert!(p.x < -4.3);
}

#[test]
fn shot_avoids_a_keeper_in_the_goal() {
    let field = FieldGeometry::division_b();
    let side = GoalSide::NegativeX;
    let mut s = Strategy::new(StrategyConfig::new(field)).unwrap();
    let ball = Point2::new(2.5, 0.0);
    let mut w = world(&field, side, 6, ball);
    w.theirs = vec![RobotView {
        id: 0,
        pose: Isometry2::new(Vector2::new(4.4, 0.2), 0.0),
        velocity: Vector2::zeros(),
    }];
    let out = s.update(&w, Some(&referee(RefereeCommand::ForceStart, 1, side)));
    let f = out.iter().find(|i| i.role == Role::BallFollower).unwrap();
    // Facing the lower half of the goal, away from the keeper at y = +0.2.
    let heading = f.target.rotation.angle();
    let aim_y = ball.y + heading.tan() * (4.5 - ball.x);
    assert!(aim_y < 0.0 && aim_y > -0.5, "{aim_y}");
}

/// Two robots almost equally suited for two roles: without stickiness vision jitter swaps
/// their roles frame after frame, with it they keep them.
#[test]
fn stickiness_stops_roles_from_flipping() {
    use rand::SeedableRng;
    let field = FieldGeometry::division_b();
    let side = GoalSide::NegativeX;
    let flips = |stickiness_m: f64| {
        let mut cfg = StrategyConfig::new(field);
        cfg.stickiness_m = stickiness_m;
        let mut s = Strategy::new(cfg).unwrap();
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
        let mut w = world(&field, side, 3, Point2::new(1.0, 0.0));
        let r = referee(RefereeCommand::ForceStart, 1, side);
        let mut last: Option<Vec<Role>> = None;
        let mut flips = 0;
        for _ in 0..60 {
            for (k, robot) in w.ours.iter_mut().enumerate().skip(1) {
                let jitter =
                    Vector2::new(rng.random_range(-0.01..0.01), rng.random_range(-0.01..0.01));
                let base = Vector2::new(-1.0, 0.05 * k as f64);
                robot.pose = Isometry2::new(base + jitter, 0.0);
            }
            let roles: Vec<Role> = s.update(&w, Some(&r)).iter().map(|i| i.role).collect();
            if last.as_ref().is_some_and(|l| *l != roles) {
                flips += 1;
            }
            last = Some(roles);
        }
        flips
    };
    let loose = flips(0.0);
    let sticky = flips(StrategyConfig::new(field).stickiness_m);
    assert!(loose > 5, "the scenario should be a near tie: {loose} flips without stickiness");
    assert_eq!(sticky, 0);
}
