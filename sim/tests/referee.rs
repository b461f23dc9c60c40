//! The automatic referee through whole restarts, halves and fouls, and a full scripted
//! match that is reproduced exactly by its seed.

mod common;

mod support;

use support::{fast_config, rolling, run_until, start_play};

use nalgebra::{Point2, Vector2};
use smallsize_sim::{
    BallTruth, FoulKind, RobotTruth, SimCommand, Simulator, Teleport, in_defense_box, in_field,
};
use smallsize_types::{GoalSide, RefereeCommand, Stage, Team};

#[test]
fn kickoff_goal_and_kickoff_for_the_conceding_team() {
    let mut sim = Simulator::with_teams(fast_config(), 1, 6).unwrap();
    assert_eq!(sim.referee().command, RefereeCommand::Stop);
    assert_eq!(sim.referee().next_command, Some(RefereeCommand::PrepareKickoff(Team::Blue)));
    assert!(run_until(&mut sim, 2.0, |s| s.referee().command
        == RefereeCommand::PrepareKickoff(Team::Blue)));
    start_play(&mut sim, 5.0);
    // Blue defends the negative half, so a ball into the positive goal is Blue's goal.
    assert_eq!(sim.referee().side_of(Team::Blue), GoalSide::NegativeX);
    sim.teleport(rolling(Point2::new(4.4, 0.2), Vector2::new(1.0, 0.0))).unwrap();
    assert!(run_until(&mut sim, 1.0, |s| s.referee().score.blue == 1));
    let r = sim.referee();
    assert_eq!((r.score.blue, r.score.yellow), (1, 0));
    assert_eq!(r.command, RefereeCommand::Stop);
    assert_eq!(r.next_command, Some(RefereeCommand::PrepareKickoff(Team::Yellow)));
    assert_eq!(r.designated_position, Some(Point2::origin()));
    // Nobody fetches the ball from the goal: placement, then the referee places it.
    assert!(run_until(&mut sim, 1.0, |s| s.referee().command
        == RefereeCommand::BallPlacement(Team::Yellow)));
    assert!(run_until(&mut sim, 1.5, |s| s.world().ball().position == Point2::origin()));
    assert!(run_until(&mut sim, 2.0, |s| s.referee().command
        == RefereeCommand::PrepareKickoff(Team::Yellow)));
    assert!(run_until(&mut sim, 1.0, |s| s.referee().command == RefereeCommand::NormalStart));
    assert!(!sim.referee().ball_in_play);
    // Nobody kicks: after the restart timeout the referee forces the start.
    assert!(run_until(&mut sim, 3.5, |s| s.referee().command == RefereeCommand::ForceStart));
    assert!(sim.referee().ball_in_play);
}

#[test]
fn ball_out_gives_a_free_kick_to_the_other_team_after_placement() {
    let mut sim = Simulator::with_teams(fast_config(), 2, 6).unwrap();
    start_play(&mut sim, 5.0);
    // Blue 3 pushes the ball over the left touch line.
    let r = sim.config().physics.robot.radius + sim.config().physics.ball.radius;
    sim.teleport(Teleport::Robot {
        team: Team::Blue,
        id: 3,
        position: Point2::new(1.0, 2.6 - r + 0.002),
        orientation: 0.0,
    })
    .unwrap();
    sim.teleport(rolling(Point2::new(1.0, 2.6), Vector2::new(0.0, 2.0))).unwrap();
    assert!(run_until(&mut sim, 1.0, |s| s.referee().command == RefereeCommand::Stop));
    let r = sim.referee().clone();
    assert_eq!(r.next_command, Some(RefereeCommand::DirectFree(Team::Yellow)));
    let p = r.designated_position.unwrap();
    assert!((p - Point2::new(1.0, 2.8)).norm() < 0.05, "{p}");
    assert!(run_until(&mut sim, 1.0, |s| s.referee().command
        == RefereeCommand::BallPlacement(Team::Yellow)));
    assert!(run_until(&mut sim, 3.0, |s| s.referee().command
        == RefereeCommand::DirectFree(Team::Yellow)));
    assert!((sim.world().ball().position - p).norm() < 1e-9);
    sim.teleport(rolling(p, Vector2::new(1.0, -1.0))).unwrap();
    assert!(run_until(&mut sim, 1.0, |s| s.referee().ball_in_play));
    // Once the kick is taken the distance rule is over (regression: it was still checked).
    let fouls = sim.referee().fouls.len();
    let near = sim.world().ball().position + Vector2::new(0.0, 0.15);
    let id = 2;
    sim.teleport(Teleport::Robot { team: Team::Blue, id, position: near, orientation: 0.0 })
        .unwrap();
    run_until(&mut sim, 1.0, |_| false);
    assert_eq!(sim.referee().fouls.len(), fouls);
}

#[test]
fn halves_swap_sides_and_the_final_whistle_halts() {
    let mut cfg = fast_config();
    cfg.referee.half_duration = 5.0;
    let mut sim = Simulator::with_teams(cfg, 3, 6).unwrap();
    assert!(run_until(&mut sim, 6.0, |s| s.referee().stage == Stage::NormalHalfTime));
    assert!((sim.time() - 5.0).abs() < 0.002);
    assert_eq!(sim.referee().command, RefereeCommand::Stop);
    assert!(run_until(&mut sim, 2.0, |s| s.referee().stage == Stage::NormalSecondHalf));
    assert_eq!(sim.referee().side_of(Team::Blue), GoalSide::PositiveX);
    assert_eq!(sim.referee().next_command, Some(RefereeCommand::PrepareKickoff(Team::Yellow)));
    assert!(run_until(&mut sim, 6.0, |s| s.referee().stage == Stage::PostGame));
    assert!((sim.time() - 11.0).abs() < 0.003);
    assert_eq!(sim.referee().command, RefereeCommand::Halt);
    let counter = sim.referee().command_counter;
    run_until(&mut sim, 1.0, |_| false);
    assert_eq!(sim.referee().command_counter, counter, "nothing happens after the whistle");
}

#[test]
fn stop_rules_and_robot_count_are_flagged() {
    let mut cfg = fast_config();
    cfg.referee.stop_duration = 5.0;
    let mut sim = Simulator::with_teams(cfg, 4, 6).unwrap();
    // Yellow 2 stands 0.3 m from the ball during stop; Blue 4 drives at 2.5 m/s.
    sim.teleport(Teleport::Robot {
        team: Team::Yellow,
        id: 2,
        position: Point2::new(0.3, 0.0),
        orientation: 0.0,
    })
    .unwrap();
    sim.set_command(Team::Blue, 4, &SimCommand::velocity(Vector2::new(0.0, 2.5), 0.0)).unwrap();
    run_until(&mut sim, 0.4, |_| false);
    assert!(sim.referee().fouls.is_empty(), "nothing is flagged in the grace period");
    run_until(&mut sim, 0.5, |_| false);
    let fouls: Vec<_> = sim.referee().fouls.iter().map(|f| f.kind).collect();
    assert!(fouls.iter().any(|k| matches!(k,
        FoulKind::StopDistance { team: Team::Yellow, id: 2, distance, .. } if (distance - 0.21).abs() < 0.01)));
    assert!(fouls.iter().any(|k| matches!(k,
        FoulKind::StopSpeed { team: Team::Blue, id: 4, speed } if *speed > 1.5)));
    run_until(&mut sim, 0.5, |_| false);
    assert_eq!(sim.referee().fouls.len(), fouls.len(), "each robot is flagged once per command");
    sim.teleport(Teleport::Robot {
        team: Team::Blue,
        id: 9,
        position: Point2::new(-2.0, -2.0),
        orientation: 0.0,
    })
    .unwrap();
    sim.step();
    assert!(matches!(
        sim.referee().fouls.last().unwrap().kind,
        FoulKind::TooManyRobots { team: Team::Blue, count: 7, max: 6 }
    ));
}

/// Puts `team`'s robot `id` just behind the ball (on the −x side) and the ball rolling
/// away from it, so that the robot touches the ball in the next step.
fn touch_ball(sim: &mut Simulator, team: Team, id: u8, ball: Point2<f64>) {
    let r = sim.config().physics.robot.radius + sim.config().physics.ball.radius;
    let orientation = std::f64::consts::PI; // back to the ball: the round hull touches
    sim.teleport(Teleport::Robot {
        team,
        id,
        position: ball - Vector2::new(r - 0.002, 0.0),
        orientation,
    })
    .unwrap();
    sim.teleport(rolling(ball, Vector2::new(0.3, 0.0))).unwrap();
}

#[test]
fn defense_area_touches_are_fouls_with_a_free_kick_outside() {
    let mut sim = Simulator::with_teams(fast_config(), 5, 6).unwrap();
    start_play(&mut sim, 5.0);
    // Blue attacks the positive goal; Blue 2 inside the positive defense area.
    touch_ball(&mut sim, Team::Blue, 2, Point2::new(4.0, 0.6));
    assert!(run_until(&mut sim, 0.1, |s| s.referee().command == RefereeCommand::Stop));
    let r = sim.referee().clone();
    assert!(matches!(
        r.fouls.last().unwrap().kind,
        FoulKind::AttackerInDefenseArea { team: Team::Blue, id: 2 }
    ));
    assert_eq!(r.next_command, Some(RefereeCommand::DirectFree(Team::Yellow)));
    let p = r.designated_position.unwrap();
    let field = sim.config().field;
    assert!(!in_defense_box(&field, GoalSide::PositiveX, p, 0.19) && in_field(&field, p), "{p}");

    let mut sim = Simulator::with_teams(fast_config(), 6, 6).unwrap();
    start_play(&mut sim, 5.0);
    // The yellow keeper may touch in its own area; Yellow 3 may not.
    touch_ball(&mut sim, Team::Yellow, 0, Point2::new(4.0, -0.3));
    run_until(&mut sim, 0.1, |_| false);
    assert!(sim.referee().ball_in_play && sim.referee().fouls.is_empty());
    touch_ball(&mut sim, Team::Yellow, 3, Point2::new(4.0, 0.6));
    assert!(run_until(&mut sim, 0.1, |s| s.referee().command == RefereeCommand::Stop));
    assert!(matches!(
        sim.referee().fouls.last().unwrap().kind,
        FoulKind::DefenderInDefenseArea { team: Team::Yellow, id: 3 }
    ));
    assert_eq!(sim.referee().next_command, Some(RefereeCommand::DirectFree(Team::Blue)));
}

/// Everything a match run leaves behind, for comparisons.
#[derive(Debug, PartialEq)]
struct MatchRecord {
    commands: Vec<(u64, RefereeCommand)>,
    score: (u32, u32),
    robots: Vec<RobotTruth>,
    ball: BallTruth,
    fouls: usize,
    vision_frames: usize,
    last_frame: Option<smallsize_protocol::VisionFrame>,
}

fn play_match(seed: u64, half: f64) -> MatchRecord {
    let mut cfg = fast_config();
    cfg.referee.half_duration = half;
    cfg.referee.placement_timeout = 2.0;
    cfg.vision.drop_probability = 0.05;
    let mut sim = Simulator::with_teams(cfg, seed, 6).unwrap();
    let mut ai = common::Scripted::default();
    let mut commands = vec![(0, sim.referee().command)];
    let (mut step, mut vision_frames, mut last_frame) = (0u64, 0, None);
    while sim.referee().stage != Stage::PostGame {
        if step.is_multiple_of(16) {
            ai.control(&mut sim);
        }
        let frames = sim.step();
        vision_frames += frames.len();
        if let Some(f) = frames.into_iter().last() {
            last_frame = Some(f);
        }
        step += 1;
        if commands.last().unwrap().1 != sim.referee().command {
            commands.push((step, sim.referee().command));
        }
        assert!(step < 10_000_000);
    }
    let r = sim.referee();
    MatchRecord {
        commands,
        score: (r.score.blue, r.score.yellow),
        robots: sim.world().robots().copied().collect(),
        ball: *sim.world().ball(),
        fouls: r.fouls.len(),
        vision_frames,
        last_frame,
    }
}

#[test]
fn a_scripted_match_is_played_to_the_end_and_reproduced_by_its_seed() {
    let a = play_match(9, 25.0);
    let b = play_match(9, 25.0);
    assert_eq!(a, b, "same seed, same match");
    let c = play_match(10, 25.0);
    assert_ne!(a.robots, c.robots, "another seed draws other noise");

    // The match went through its phases.
    let cmds: Vec<RefereeCommand> = a.commands.iter().map(|c| c.1).collect();
    assert_eq!(cmds.last(), Some(&RefereeCommand::Halt));
    assert!(cmds.contains(&RefereeCommand::PrepareKickoff(Team::Blue)));
    assert!(cmds.contains(&RefereeCommand::PrepareKickoff(Team::Yellow)), "second-half kickoff");
    assert!(cmds.iter().filter(|c| **c == RefereeCommand::NormalStart).count() >= 2);
    // Each kickoff is prepared, then started.
    for w in cmds.windows(2) {
        if let RefereeCommand::PrepareKickoff(_) = w[0] {
            assert!(matches!(w[1], RefereeCommand::NormalStart | RefereeCommand::Stop), "{w:?}");
        }
    }
    println!(
        "scripted match: score {:?}, {} commands, {} fouls, {} frames",
        a.score,
        a.commands.len(),
        a.fouls,
        a.vision_frames
    );
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(16))]
    /// Whoever pushes the ball out over any line, the other team gets the free kick, at
    /// a legal spot: inside the field and clear of both defense areas.
    #[test]
    fn ball_out_anywhere_restarts_for_the_other_team_at_a_legal_spot(
        along in -0.95f64..0.95, line in 0usize..4, yellow in proptest::bool::ANY, id in 1u8..6,
    ) {
        let mut sim = Simulator::with_teams(fast_config(), 8, 6).unwrap();
        start_play(&mut sim, 5.0);
        let field = sim.config().field;
        let (hl, hw) = (field.length() / 2.0, field.width() / 2.0);
        // a point 0.1 m inside one of the four lines (avoiding the goal mouths) and outward
        let (p, out): (Point2<f64>, Vector2<f64>) = match line {
            0 => (Point2::new(along * hl, hw - 0.1), Vector2::y()),
            1 => (Point2::new(along * hl, -hw + 0.1), -Vector2::y()),
            2 => (Point2::new(hl - 0.1, (0.6 + 0.4 * along.abs()) * hw.copysign(along)), Vector2::x()),
            _ => (Point2::new(-hl + 0.1, (0.6 + 0.4 * along.abs()) * hw.copysign(along)), -Vector2::x()),
        };
        let team = if yellow { Team::Yellow } else { Team::Blue };
        let r = sim.config().physics.robot.radius + sim.config().physics.ball.radius;
        let heading = out.y.atan2(out.x) + std::f64::consts::PI;
        sim.teleport(Teleport::Robot { team, id, position: p - out * (r - 0.002), orientation: heading })
            .unwrap();
        sim.teleport(rolling(p, out * 1.5)).unwrap();
        proptest::prop_assert!(run_until(&mut sim, 1.0, |s| s.referee().command == RefereeCommand::Stop));
        let other = if yellow { Team::Blue } else { Team::Yellow };
        let r = sim.referee();
        proptest::prop_assert_eq!(r.next_command, Some(RefereeCommand::DirectFree(other)));
        let q = r.designated_position.unwrap();
        proptest::prop_assert!(in_field(&field, q));
        proptest::prop_assert!(!in_defense_box(&field, GoalSide::NegativeX, q, 0.19));
        proptest::prop_assert!(!in_defense_box(&field, GoalSide::PositiveX, q, 0.19));
    }
}
