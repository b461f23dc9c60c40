//! Referee command sequences as a game controller sends them in a real match, checking
//! the resulting state, roles and rule compliance of every target.

mod common;

use common::*;
use nalgebra::{Isometry2, Point2, Vector2};
use smallsize_strategy::*;
use smallsize_types::{
    FieldEnd, FieldGeometry, GoalSide, RefereeCommand, STOP_BALL_DISTANCE_M, STOP_SPEED_LIMIT_MPS,
    Stage, Team,
};

struct Match {
    strategy: Strategy,
    field: FieldGeometry,
    cfg: StrategyConfig,
    side: GoalSide,
    counter: u32,
    world: WorldView,
    last: RefereeInput,
}

impl Match {
    fn new(field: FieldGeometry, side: GoalSide, robots: u32) -> Self {
        let cfg = StrategyConfig::new(field);
        let ball = side.team_to_field(Point2::origin());
        Self {
            strategy: Strategy::new(cfg).unwrap(),
            field,
            cfg,
            side,
            counter: 0,
            world: world(&field, side, robots, ball),
            last: referee(RefereeCommand::Halt, 0, side),
        }
    }

    /// Sends a new command (the counter increments) and runs one frame.
    fn command(&mut self, command: RefereeCommand) -> Vec<RobotCommandIntent> {
        self.counter += 1;
        self.last.command = command;
        self.last.command_counter = self.counter;
        self.frame()
    }

    /// One frame with the standing referee message; checks the always-rules.
    fn frame(&mut self) -> Vec<RobotCommandIntent> {
        let out = self.strategy.update(&self.world, Some(&self.last));
        check_always(&self.field, &self.cfg, self.side, &out);
        out
    }

    fn ball_team(&mut self, p: Point2<f64>) {
        self.world.ball =
            Some(BallView { position: self.side.team_to_field(p), velocity: Vector2::zeros() });
    }

    fn ball_field(&self) -> Point2<f64> {
        self.world.ball.unwrap().position
    }

    fn state(&self) -> GameState {
        self.strategy.situation().state
    }

    /// Moves our robots onto their targets (an ideal controller) for a few frames.
    fn settle(&mut self, frames: usize) -> Vec<RobotCommandIntent> {
        let mut out = self.frame();
        for _ in 0..frames {
            for i in &out {
                if let Some(r) = self.world.ours.iter_mut().find(|r| r.id == i.robot_id) {
                    r.pose = i.target;
                }
            }
            out = self.frame();
        }
        out
    }
}

#[test]
fn halt_sequence_stops_every_robot() {
    let mut m = Match::new(FieldGeometry::division_b(), GoalSide::NegativeX, 6);
    let out = m.frame();
    assert_eq!(m.state(), GameState::Halt);
    assert!(out.iter().all(|i| i.max_speed_mps == 0.0 && i.kick == KickIntent::None));
    m.command(RefereeCommand::Stop);
    m.command(RefereeCommand::ForceStart);
    assert_eq!(m.state(), GameState::Running);
    let out = m.command(RefereeCommand::Halt);
    assert_eq!(m.state(), GameState::Halt);
    assert_eq!(out.len(), 6);
    for i in &out {
        assert_eq!(i.role, Role::Halted);
        assert_eq!(i.max_speed_mps, 0.0);
        let r = m.world.ours.iter().find(|r| r.id == i.robot_id).unwrap();
        assert_eq!(i.target, r.pose);
    }
    // Half time halts whatever the command says.
    m.last.stage = Stage::NormalHalfTime;
    m.command(RefereeCommand::Stop);
    assert_eq!(m.state(), GameState::Halt);
}

#[test]
fn stop_sequence_blocks_the_ball_and_keeps_the_distance() {
    for (field, n, side) in [
        (FieldGeometry::division_b(), 6, GoalSide::NegativeX),
        (FieldGeometry::division_a(), 11, GoalSide::PositiveX),
        (FieldGeometry::robocup_2013(), 6, GoalSide::PositiveX),
    ] {
        let mut m = Match::new(field, side, n);
        m.ball_team(Point2::new(0.8, -0.6));
        let out = m.command(RefereeCommand::Stop);
        assert_eq!(m.state(), GameState::Stop);
        let r = roles(&out);
        assert!(r.contains(&Role::Goalkeeper));
        for s in [Slot::Left, Slot::Middle, Slot::Right] {
            assert!(r.contains(&Role::BallBlocker(s)), "{r:?}");
        }
        check_stop(&m.cfg, side, m.ball_field(), &out);
        // The middle blocker stands on the ball–goal line.
        let mid = out.iter().find(|i| i.role == Role::BallBlocker(Slot::Middle)).unwrap();
        let p = team_target(mid, side);
        let g = field.goal_center(FieldEnd::Ours);
        assert!(distance_to_segment(p, Point2::new(0.8, -0.6), g) < 1e-6);
        // The goalkeeper is the referee's.
        assert_eq!(out.iter().find(|i| i.role == Role::Goalkeeper).unwrap().robot_id, 0);
        // Roles are stable once the robots stand on their targets.
        let settled = m.settle(3);
        let again = m.frame();
        for (a, b) in settled.iter().zip(&again) {
            assert_eq!(a.role, b.role);
        }
    }
}

#[test]
fn kickoff_sequence_ours_then_running() {
    let side = GoalSide::PositiveX;
    let mut m = Match::new(FieldGeometry::division_b(), side, 6);
    m.command(RefereeCommand::Stop);
    let out = m.command(RefereeCommand::PrepareKickoff(Team::Blue));
    assert_eq!(m.state(), GameState::PrepareKickoff(Side::Us));
    assert!(roles(&out).contains(&Role::BallFollower));
    for i in &out {
        let p = team_target(i, side);
        if i.role != Role::BallFollower {
            assert!(p.x <= -m.cfg.robot_radius_m + 1e-9, "{:?} not in own half: {p}", i.role);
            assert!(
                p.coords.norm() >= m.field.center_circle_radius() + m.cfg.robot_radius_m - 1e-9
            );
        }
        assert_eq!(i.kick, KickIntent::None);
    }
    let out = m.settle(3);
    let kicker = out.iter().find(|i| i.role == Role::BallFollower).unwrap().robot_id;
    m.command(RefereeCommand::NormalStart);
    assert_eq!(m.state(), GameState::Kickoff(Side::Us));
    let out = m.settle(3);
    let k = out.iter().find(|i| i.robot_id == kicker).unwrap();
    assert_eq!(k.role, Role::BallFollower);
    assert!(matches!(k.kick, KickIntent::Flat { .. }), "kicker lined up should kick: {k:?}");
    // The ball travels 6 cm: running play; the kicker may not touch it again.
    m.ball_team(Point2::new(0.06, 0.0));
    let out = m.frame();
    assert_eq!(m.state(), GameState::Running);
    let k = out.iter().find(|i| i.robot_id == kicker).unwrap();
    assert_ne!(k.role, Role::BallFollower, "double touch");
}

#[test]
fn kickoff_sequence_theirs_keeps_out_of_the_centre_circle() {
    let side = GoalSide::NegativeX;
    let mut m = Match::new(FieldGeometry::division_a(), side, 11);
    m.command(RefereeCommand::Stop);
    let out = m.command(RefereeCommand::PrepareKickoff(Team::Yellow));
    assert_eq!(m.state(), GameState::PrepareKickoff(Side::Them));
    assert!(!roles(&out).contains(&Role::BallFollower));
    for i in &out {
        let p = team_target(i, side);
        assert!(p.x <= -m.cfg.robot_radius_m + 1e-9);
        assert!(p.coords.norm() >= m.field.center_circle_radius() + m.cfg.robot_radius_m - 1e-9);
    }
    m.command(RefereeCommand::NormalStart);
    assert_eq!(m.state(), GameState::Kickoff(Side::Them));
    m.ball_team(Point2::new(0.0, 0.04));
    m.frame();
    assert_eq!(m.state(), GameState::Kickoff(Side::Them));
    m.ball_team(Point2::new(0.0, 0.051));
    m.frame();
    assert_eq!(m.state(), GameState::Running);
}

#[test]
fn free_kick_sequence_theirs_then_ours() {
    let side = GoalSide::NegativeX;
    let mut m = Match::new(FieldGeometry::division_b(), side, 6);
    m.command(RefereeCommand::ForceStart);
    // Ball out over the touch line: stop, announcing their free kick.
    m.ball_team(Point2::new(-1.0, 2.9));
    m.last.next_command = Some(RefereeCommand::DirectFree(Team::Yellow));
    m.command(RefereeCommand::Stop);
    assert_eq!(m.strategy.situation().upcoming, Some(Upcoming::FreeKick(Side::Them)));
    let out = m.command(RefereeCommand::DirectFree(Team::Yellow));
    assert_eq!(m.state(), GameState::FreeKick(Side::Them));
    let ball = side.field_to_team(m.ball_field());
    for i in &out {
        assert!(
            (team_target(i, side) - ball).norm()
                >= STOP_BALL_DISTANCE_M + m.cfg.robot_radius_m - 1e-6
        );
        assert_eq!(i.kick, KickIntent::None);
    }
    assert!(roles(&out).contains(&Role::BallBlocker(Slot::Middle)));
    m.ball_team(Point2::new(-0.9, 2.9));
    m.frame();
    assert_eq!(m.state(), GameState::Running);

    // Our (deprecated indirect) free kick: the follower lines up and kicks.
    m.last.next_command = Some(RefereeCommand::IndirectFree(Team::Blue));
    let out = m.command(RefereeCommand::Stop);
    assert!(roles(&out).contains(&Role::BallFollower));
    check_stop(&m.cfg, side, m.ball_field(), &out);
    m.last.next_command = None;
    m.command(RefereeCommand::IndirectFree(Team::Blue));
    assert_eq!(m.state(), GameState::FreeKick(Side::Us));
    let out = m.settle(4);
    let f = out.iter().find(|i| i.role == Role::BallFollower).unwrap();
    assert!(matches!(f.kick, KickIntent::Flat { .. } | KickIntent::Chip { .. }), "{f:?}");
}

#[test]
fn goal_sequence_records_the_scorer_and_restarts() {
    let side = GoalSide::PositiveX;
    let mut m = Match::new(FieldGeometry::division_b(), side, 6);
    m.command(RefereeCommand::ForceStart);
    // Modern game controller: STOP with a new score, next command their kickoff.
    m.last.our_score = 1;
    m.last.next_command = Some(RefereeCommand::PrepareKickoff(Team::Yellow));
    m.ball_team(Point2::new(4.4, 0.2));
    let out = m.command(RefereeCommand::Stop);
    assert_eq!(m.state(), GameState::Stop);
    assert_eq!(m.strategy.situation().last_goal, Some(Side::Us));
    check_stop(&m.cfg, side, m.ball_field(), &out);
    // Deprecated GOAL command from an old referee box.
    m.command(RefereeCommand::Goal(Team::Yellow));
    assert_eq!(m.state(), GameState::Stop);
    assert_eq!(m.strategy.situation().last_goal, Some(Side::Them));
    m.ball_team(Point2::origin());
    m.command(RefereeCommand::PrepareKickoff(Team::Yellow));
    assert_eq!(m.state(), GameState::PrepareKickoff(Side::Them));
}

#[test]
fn ball_placement_sequence_theirs_and_ours() {
    let side = GoalSide::NegativeX;
    let mut m = Match::new(FieldGeometry::division_b(), side, 6);
    m.command(RefereeCommand::Stop);
    // Theirs: keep out of the corridor from the ball to the target.
    let target = Point2::new(-2.0, 1.0);
    m.ball_team(Point2::new(0.5, -1.0));
    m.last.designated_position = Some(side.team_to_field(target));
    let out = m.command(RefereeCommand::BallPlacement(Team::Yellow));
    assert_eq!(m.state(), GameState::BallPlacement(Side::Them, target));
    for i in &out {
        let p = team_target(i, side);
        assert!(
            distance_to_segment(p, Point2::new(0.5, -1.0), target) >= m.cfg.stop_keep_out_m - 1e-6,
            "{:?}",
            i.role
        );
        assert!(i.max_speed_mps <= STOP_SPEED_LIMIT_MPS);
    }
    // Ours: one placer approaches from behind, carries the ball with the dribbler.
    m.last.next_command = Some(RefereeCommand::DirectFree(Team::Blue));
    let out = m.command(RefereeCommand::BallPlacement(Team::Blue));
    assert_eq!(m.state(), GameState::BallPlacement(Side::Us, target));
    let placer = out.iter().find(|i| i.role == Role::BallPlacer).unwrap().robot_id;
    for i in out.iter().filter(|i| i.robot_id != placer) {
        assert!(
            (team_target(i, side) - Point2::new(0.5, -1.0)).norm() >= m.cfg.stop_keep_out_m - 1e-6
        );
    }
    // Put the placer on the ball, facing the target: it carries.
    let ball = Point2::new(0.5, -1.0);
    let pose = behind_ball_pose(ball, target, m.cfg.robot_radius_m + m.cfg.ball_radius_m);
    let r = m.world.ours.iter_mut().find(|r| r.id == placer).unwrap();
    r.pose = Isometry2::new(
        side.team_to_field(Point2::from(pose.translation.vector)).coords,
        pose.rotation.angle(),
    );
    let out = m.frame();
    let p = out.iter().find(|i| i.robot_id == placer).unwrap();
    assert!(p.dribbler_on);
    let t = team_target(p, side);
    assert!((t - target).norm() < m.cfg.robot_radius_m + m.cfg.ball_radius_m);
    // Ball at the target: the placer lets go and backs off.
    m.ball_team(target + Vector2::new(0.05, 0.0));
    let out = m.frame();
    let p = out.iter().find(|i| i.robot_id == placer).unwrap();
    assert!(!p.dribbler_on);
    assert!((team_target(p, side) - target).norm() > 0.5);
    // Then the announced free kick.
    m.command(RefereeCommand::DirectFree(Team::Blue));
    assert_eq!(m.state(), GameState::FreeKick(Side::Us));
}

#[test]
fn penalty_sequence_theirs_then_ours() {
    let field = FieldGeometry::division_b();
    let side = GoalSide::PositiveX;
    let mut m = Match::new(field, side, 6);
    m.command(RefereeCommand::Stop);
    // Their penalty at our goal.
    let mark = Point2::new(field.goal_line_x(FieldEnd::Ours) + 6.0, 0.0);
    m.ball_team(mark);
    let out = m.command(RefereeCommand::PreparePenalty(Team::Yellow));
    assert_eq!(m.state(), GameState::PreparePenalty(Side::Them));
    for i in &out {
        let p = team_target(i, side);
        if i.role == Role::Goalkeeper {
            assert!((p.x - field.goal_line_x(FieldEnd::Ours)).abs() <= m.cfg.robot_radius_m);
        } else {
            assert!(
                p.x >= mark.x + PENALTY_CLEARANCE_M + m.cfg.robot_radius_m - 1e-9,
                "{:?} {p}",
                i.role
            );
        }
    }
    m.command(RefereeCommand::NormalStart);
    assert_eq!(m.state(), GameState::Penalty(Side::Them));
    m.ball_team(mark + Vector2::new(-0.2, 0.0));
    m.frame();
    assert_eq!(m.state(), GameState::Running);

    // Our penalty at their goal.
    m.command(RefereeCommand::Stop);
    let mark = Point2::new(field.goal_line_x(FieldEnd::Theirs) - 6.0, 0.0);
    m.ball_team(mark);
    let out = m.command(RefereeCommand::PreparePenalty(Team::Blue));
    assert_eq!(m.state(), GameState::PreparePenalty(Side::Us));
    let r = roles(&out);
    assert!(r.contains(&Role::BallFollower));
    for i in out.iter().filter(|i| !matches!(i.role, Role::BallFollower | Role::Goalkeeper)) {
        assert!(
            team_target(i, side).x <= mark.x - PENALTY_CLEARANCE_M - m.cfg.robot_radius_m + 1e-9
        );
    }
    m.command(RefereeCommand::NormalStart);
    assert_eq!(m.state(), GameState::Penalty(Side::Us));
    let out = m.settle(4);
    let f = out.iter().find(|i| i.role == Role::BallFollower).unwrap();
    assert!(matches!(f.kick, KickIntent::Flat { .. }), "{f:?}");
}

#[test]
fn timeout_and_unknown_commands() {
    let mut m = Match::new(FieldGeometry::division_a(), GoalSide::NegativeX, 11);
    let out = m.command(RefereeCommand::Timeout(Team::Blue));
    assert_eq!(m.state(), GameState::Timeout);
    check_stop(&m.cfg, GoalSide::NegativeX, m.ball_field(), &out);
    m.command(RefereeCommand::Unknown(99));
    assert_eq!(m.state(), GameState::Timeout);
    // NORMAL_START without a prepared kick plays on.
    m.command(RefereeCommand::Stop);
    m.command(RefereeCommand::NormalStart);
    assert_eq!(m.state(), GameState::Running);
}

#[test]
fn fewer_robots_and_missing_goalkeeper() {
    for n in 0..=6 {
        let mut m = Match::new(FieldGeometry::division_b(), GoalSide::NegativeX, n);
        m.last.our_goalkeeper_id = Some(42); // not on the field
        let out = m.command(RefereeCommand::Stop);
        assert_eq!(out.len(), n as usize);
        if n > 0 {
            assert!(roles(&out).contains(&Role::Goalkeeper));
        }
        check_stop(&m.cfg, GoalSide::NegativeX, m.ball_field(), &out);
    }
}
