//! An automatic referee: the game controller's state machine plus the checks an
//! auto-referee makes (goals, ball out, stop distance and speed, defense areas, robot
//! count, kickoff positions).

use nalgebra::Point2;
use smallsize_types::{
    Division, FieldGeometry, GoalSide, MAX_BALL_SPEED_MPS, PLACEMENT_TOLERANCE_M, RefereeCommand,
    STOP_BALL_DISTANCE_M, STOP_SPEED_LIMIT_MPS, Stage, Team,
};

use crate::SimError;
use crate::field::{ball_out, check_field, free_kick_position, goal_entered, in_defense_box};
use crate::physics::PhysicsWorld;

/// What a foul was.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FoulKind {
    /// A team has more robots on the field than the division allows.
    TooManyRobots {
        /// The team.
        team: Team,
        /// Robots on the field.
        count: usize,
        /// The limit.
        max: usize,
    },
    /// A robot came nearer than the stop distance to the ball (edge to ball centre, m).
    StopDistance {
        /// The team.
        team: Team,
        /// The robot.
        id: u8,
        /// Its distance, m.
        distance: f64,
    },
    /// A robot moved faster than allowed during stop.
    StopSpeed {
        /// The team.
        team: Team,
        /// The robot.
        id: u8,
        /// Its speed, m/s.
        speed: f64,
    },
    /// A robot touched the ball with its centre inside the opponent's defense area.
    AttackerInDefenseArea {
        /// The team.
        team: Team,
        /// The robot.
        id: u8,
    },
    /// A robot other than the keeper touched the ball inside its own defense area.
    DefenderInDefenseArea {
        /// The team.
        team: Team,
        /// The robot.
        id: u8,
    },
    /// A robot stood where the kickoff rules forbid while preparing a kickoff.
    KickoffPosition {
        /// The team.
        team: Team,
        /// The robot.
        id: u8,
    },
    /// The ball moved faster than the rules allow (m/s).
    BallTooFast {
        /// The ball's speed, m/s.
        speed: f64,
    },
}

/// A foul and when it was flagged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Foul {
    /// Simulated time, s.
    pub time: f64,
    /// What happened.
    pub kind: FoulKind,
}

/// Goals of both teams.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Score {
    /// Goals of the blue team.
    pub blue: u32,
    /// Goals of the yellow team.
    pub yellow: u32,
}

/// Everything the referee tells the teams, in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct MatchState {
    /// The part of the match: [`Stage::NormalFirstHalf`], [`Stage::NormalHalfTime`],
    /// [`Stage::NormalSecondHalf`] or [`Stage::PostGame`] (this referee uses no other).
    pub stage: Stage,
    /// Time left in the stage, s.
    pub stage_time_left: f64,
    /// The present command: halt, stop, normal or force start, or a kickoff, direct free
    /// kick or ball placement for a team (this referee issues no other).
    pub command: RefereeCommand,
    /// Number of commands issued so far (the wire's `command_counter`).
    pub command_counter: u32,
    /// Simulated time the present command was issued, s.
    pub command_time: f64,
    /// The command that will follow the present one, if the referee knows it.
    pub next_command: Option<RefereeCommand>,
    /// Where the ball must be for the coming restart, m, field frame.
    pub designated_position: Option<Point2<f64>>,
    /// Goals so far.
    pub score: Score,
    /// The half the blue team defends.
    pub blue_side: GoalSide,
    /// Whether the ball is in play (after a restart was taken or a force start).
    pub ball_in_play: bool,
    /// Every foul flagged so far, oldest first.
    pub fouls: Vec<Foul>,
}

impl MatchState {
    /// The half `team` defends.
    pub fn side_of(&self, team: Team) -> GoalSide {
        match team {
            Team::Blue => self.blue_side,
            Team::Yellow => self.blue_side.opposite(),
        }
    }
}

/// Rules and timings of the automatic referee.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefereeConfig {
    /// Length of each half, s (SSL: 300).
    pub half_duration: f64,
    /// Length of the half-time break, s.
    pub half_time_break: f64,
    /// Time in stop before a restart begins, s.
    pub stop_duration: f64,
    /// Time between prepare-kickoff and normal start, s.
    pub prepare_duration: f64,
    /// Time a team has to take a kickoff or free kick before force start, s.
    pub restart_timeout: f64,
    /// Time a team has to place the ball before the referee places it, s.
    pub placement_timeout: f64,
    /// Distance within which a placed ball counts as at the designated position, m
    /// (default [`PLACEMENT_TOLERANCE_M`]).
    pub placement_tolerance: f64,
    /// Distance robots keep from the ball during stop, m (edge to ball centre; default
    /// [`STOP_BALL_DISTANCE_M`]).
    pub stop_distance: f64,
    /// Largest robot speed during stop, m/s (default [`STOP_SPEED_LIMIT_MPS`]).
    pub stop_max_speed: f64,
    /// Time after a command before its distance and speed rules are checked, s.
    pub grace_period: f64,
    /// Keeper id of the blue team.
    pub blue_keeper: u8,
    /// Keeper id of the yellow team.
    pub yellow_keeper: u8,
    /// The team that kicks off the first half (the other kicks off the second).
    pub first_kickoff: Team,
    /// The half the blue team defends in the first half.
    pub blue_side_first_half: GoalSide,
    /// The division whose robot count applies ([`Division::max_robots`] a team); the
    /// default is division B.
    pub division: Division,
}

impl Default for RefereeConfig {
    fn default() -> Self {
        RefereeConfig {
            half_duration: 300.0,
            half_time_break: 60.0,
            stop_duration: 2.0,
            prepare_duration: 2.0,
            restart_timeout: 10.0,
            placement_timeout: 15.0,
            placement_tolerance: PLACEMENT_TOLERANCE_M,
            stop_distance: STOP_BALL_DISTANCE_M,
            stop_max_speed: STOP_SPEED_LIMIT_MPS,
            grace_period: 2.0,
            blue_keeper: 0,
            yellow_keeper: 0,
            first_kickoff: Team::Blue,
            blue_side_first_half: GoalSide::NegativeX,
            division: Division::B,
        }
    }
}

impl RefereeConfig {
    /// Checks every duration and distance.
    pub fn validate(&self) -> Result<(), SimError> {
        for (name, value) in [
            ("half_duration", self.half_duration),
            ("placement_tolerance", self.placement_tolerance),
            ("stop_max_speed", self.stop_max_speed),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(SimError::OutOfRange { name, value, expected: "finite and > 0" });
            }
        }
        for (name, value) in [
            ("half_time_break", self.half_time_break),
            ("stop_duration", self.stop_duration),
            ("prepare_duration", self.prepare_duration),
            ("restart_timeout", self.restart_timeout),
            ("placement_timeout", self.placement_timeout),
            ("stop_distance", self.stop_distance),
            ("grace_period", self.grace_period),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(SimError::OutOfRange { name, value, expected: "finite and >= 0" });
            }
        }
        for id in [self.blue_keeper, self.yellow_keeper] {
            if id > 15 {
                return Err(SimError::InvalidRobotId { id });
            }
        }
        Ok(())
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum RestartKind {
    Kickoff,
    FreeKick,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Restart {
    kind: RestartKind,
    team: Team,
    position: Point2<f64>,
}

impl Restart {
    fn command(&self) -> RefereeCommand {
        match self.kind {
            RestartKind::Kickoff => RefereeCommand::PrepareKickoff(self.team),
            RestartKind::FreeKick => RefereeCommand::DirectFree(self.team),
        }
    }
}

/// Distance a ball must move from its restart position to be in play, m.
const IN_PLAY_DISTANCE_M: f64 = 0.05;
/// Speed under which a placed ball counts as still, m/s.
const STILL_SPEED_M_S: f64 = 0.1;
/// Distance of a free kick from the line the ball crossed, m.
const FREE_KICK_INSET_M: f64 = 0.2;

/// The automatic referee: call [`AutoReferee::update`] after every physics step.
#[derive(Debug, Clone)]
pub struct AutoReferee {
    config: RefereeConfig,
    field: FieldGeometry,
    state: MatchState,
    restart: Option<Restart>,
    last_touch: Option<(Team, u8)>,
    /// Robots already flagged during the present command (no repeated flags).
    flagged: Vec<(Team, u8, u8)>,
    too_many: [bool; 2],
    ball_too_fast: bool,
}

impl AutoReferee {
    /// A referee for a match on `field`, starting in the first half with a stop before
    /// the first kickoff.
    pub fn new(config: RefereeConfig, field: FieldGeometry) -> Result<Self, SimError> {
        config.validate()?;
        check_field(&field)?;
        let restart = Restart {
            kind: RestartKind::Kickoff,
            team: config.first_kickoff,
            position: Point2::origin(),
        };
        Ok(AutoReferee {
            config,
            field,
            state: MatchState {
                stage: Stage::NormalFirstHalf,
                stage_time_left: config.half_duration,
                command: RefereeCommand::Stop,
                command_counter: 0,
                command_time: 0.0,
                next_command: Some(restart.command()),
                designated_position: Some(restart.position),
                score: Score::default(),
                blue_side: config.blue_side_first_half,
                ball_in_play: false,
                fouls: Vec::new(),
            },
            restart: Some(restart),
            last_touch: None,
            flagged: Vec::new(),
            too_many: [false; 2],
            ball_too_fast: false,
        })
    }

    /// What the referee tells the teams now.
    pub fn state(&self) -> &MatchState {
        &self.state
    }

    /// The robot that touched the ball last.
    pub fn last_touch(&self) -> Option<(Team, u8)> {
        self.last_touch
    }

    fn issue(&mut self, command: RefereeCommand, t: f64) {
        self.state.command = command;
        self.state.command_counter += 1;
        self.state.command_time = t;
        self.flagged.clear();
    }

    fn stop_for(&mut self, restart: Restart, t: f64) {
        self.restart = Some(restart);
        self.state.ball_in_play = false;
        self.state.designated_position = Some(restart.position);
        self.state.next_command = Some(restart.command());
        self.issue(RefereeCommand::Stop, t);
    }

    fn flag(&mut self, t: f64, kind: FoulKind) {
        self.state.fouls.push(Foul { time: t, kind });
    }

    fn flag_once(&mut self, t: f64, team: Team, id: u8, rule: u8, kind: FoulKind) {
        if !self.flagged.contains(&(team, id, rule)) {
            self.flagged.push((team, id, rule));
            self.flag(t, kind);
        }
    }

    /// Looks at the world after a step of `dt` seconds and advances the game. Returns
    /// `Some(p)` when the referee places the ball itself (a placement timed out): the
    /// caller must then put the ball at rest at `p` (m, field frame).
    pub fn update(&mut self, world: &PhysicsWorld, dt: f64) -> Option<Point2<f64>> {
        let t = world.time();
        if self.state.stage == Stage::PostGame {
            return None;
        }
        if let Some(&touch) = world.touches().first() {
            self.last_touch = Some(touch);
        }
        if self.state.command != RefereeCommand::Halt {
            self.state.stage_time_left -= dt;
        }
        if self.state.stage_time_left <= 0.0 {
            self.next_stage(t);
            return None;
        }
        if self.state.stage == Stage::NormalHalfTime {
            return None;
        }
        self.check_robot_count(world, t);
        self.check_ball_speed(world, t);
        self.check_stop_rules(world, t);
        let placed = self.advance_restart(world, t);
        if self.state.ball_in_play {
            self.check_play(world, t);
        }
        placed
    }

    fn next_stage(&mut self, t: f64) {
        match self.state.stage {
            Stage::NormalFirstHalf => {
                self.state.stage = Stage::NormalHalfTime;
                self.state.stage_time_left = self.config.half_time_break;
                self.restart = None;
                self.state.ball_in_play = false;
                self.state.designated_position = None;
                self.state.next_command =
                    Some(RefereeCommand::PrepareKickoff(self.config.first_kickoff.opponent()));
                self.issue(RefereeCommand::Stop, t);
            }
            Stage::NormalHalfTime => {
                self.state.stage = Stage::NormalSecondHalf;
                self.state.stage_time_left = self.config.half_duration;
                self.state.blue_side = self.state.blue_side.opposite();
                let restart = Restart {
                    kind: RestartKind::Kickoff,
                    team: self.config.first_kickoff.opponent(),
                    position: Point2::origin(),
                };
                self.stop_for(restart, t);
            }
            // The second half, and any stage this referee does not use.
            _ => {
                self.state.stage = Stage::PostGame;
                self.state.stage_time_left = 0.0;
                self.restart = None;
                self.state.ball_in_play = false;
                self.state.next_command = None;
                self.state.designated_position = None;
                self.issue(RefereeCommand::Halt, t);
            }
        }
    }

    fn check_robot_count(&mut self, world: &PhysicsWorld, t: f64) {
        for (k, team) in [Team::Blue, Team::Yellow].into_iter().enumerate() {
            let count = world.robots().filter(|r| r.team == team).count();
            let max = self.config.division.max_robots();
            let over = count > max;
            if over && !self.too_many[k] {
                self.flag(t, FoulKind::TooManyRobots { team, count, max });
            }
            self.too_many[k] = over;
        }
    }

    fn check_ball_speed(&mut self, world: &PhysicsWorld, t: f64) {
        let b = world.ball();
        let speed = (b.velocity.norm_squared() + b.vertical_velocity.powi(2)).sqrt();
        let fast = speed > MAX_BALL_SPEED_MPS + 0.05;
        if fast && !self.ball_too_fast {
            self.flag(t, FoulKind::BallTooFast { speed });
        }
        self.ball_too_fast = fast;
    }

    /// Stop distance and speed, and kickoff positions, after the grace period.
    fn check_stop_rules(&mut self, world: &PhysicsWorld, t: f64) {
        if self.state.ball_in_play || t - self.state.command_time < self.config.grace_period {
            return;
        }
        let exempt = match self.state.command {
            RefereeCommand::Stop => None,
            RefereeCommand::BallPlacement(team)
            | RefereeCommand::DirectFree(team)
            | RefereeCommand::PrepareKickoff(team) => Some(team),
            RefereeCommand::NormalStart if !self.state.ball_in_play => self.restart.map(|r| r.team),
            _ => return,
        };
        let rp = world.params().robot;
        let ball = world.ball().position;
        let kickoff = matches!(
            self.state.command,
            RefereeCommand::PrepareKickoff(_) | RefereeCommand::NormalStart
        );
        let robots: Vec<_> = world.robots().copied().collect();
        for r in robots {
            if Some(r.team) != exempt {
                let distance = (r.position - ball).norm() - rp.radius;
                if distance < self.config.stop_distance {
                    let kind = FoulKind::StopDistance { team: r.team, id: r.id, distance };
                    self.flag_once(t, r.team, r.id, 0, kind);
                }
            }
            if self.state.command == RefereeCommand::Stop {
                let speed = r.velocity.norm();
                if speed > self.config.stop_max_speed {
                    let kind = FoulKind::StopSpeed { team: r.team, id: r.id, speed };
                    self.flag_once(t, r.team, r.id, 1, kind);
                }
            }
            if kickoff {
                let own = self.state.side_of(r.team).sign() * r.position.x >= -rp.radius;
                let in_circle = r.position.coords.norm() < self.field.center_circle_radius();
                let legal =
                    if Some(r.team) == exempt { own || in_circle } else { own && !in_circle };
                if !legal {
                    let kind = FoulKind::KickoffPosition { team: r.team, id: r.id };
                    self.flag_once(t, r.team, r.id, 2, kind);
                }
            }
        }
    }

    /// Moves through stop → placement → restart → in play.
    fn advance_restart(&mut self, world: &PhysicsWorld, t: f64) -> Option<Point2<f64>> {
        let since = t - self.state.command_time;
        let ball = world.ball();
        let restart = self.restart?;
        let placed = (ball.position - restart.position).norm() <= self.config.placement_tolerance
            && ball.velocity.norm() < STILL_SPEED_M_S
            && !ball.is_airborne()
            && world.ball_holder().is_none();
        match self.state.command {
            RefereeCommand::Stop if since >= self.config.stop_duration => {
                if placed {
                    self.state.next_command = match restart.kind {
                        RestartKind::Kickoff => Some(RefereeCommand::NormalStart),
                        RestartKind::FreeKick => None,
                    };
                    self.issue(restart.command(), t);
                } else {
                    self.state.next_command = Some(RefereeCommand::Stop);
                    self.issue(RefereeCommand::BallPlacement(restart.team), t);
                }
                None
            }
            RefereeCommand::BallPlacement(_) => {
                if placed && since >= 0.5 {
                    self.stop_for(restart, t);
                    None
                } else if since >= self.config.placement_timeout {
                    self.stop_for(restart, t);
                    Some(restart.position)
                } else {
                    None
                }
            }
            RefereeCommand::PrepareKickoff(_) if since >= self.config.prepare_duration => {
                self.state.next_command = None;
                self.issue(RefereeCommand::NormalStart, t);
                None
            }
            RefereeCommand::NormalStart | RefereeCommand::DirectFree(_)
                if !self.state.ball_in_play =>
            {
                if (ball.position - restart.position).norm() > IN_PLAY_DISTANCE_M {
                    self.state.ball_in_play = true;
                    self.state.designated_position = None;
                } else if since >= self.config.restart_timeout {
                    self.state.ball_in_play = true;
                    self.state.designated_position = None;
                    self.issue(RefereeCommand::ForceStart, t);
                }
                None
            }
            _ => None,
        }
    }

    /// Goals, ball out of the field and defense-area fouls while the ball is in play.
    fn check_play(&mut self, world: &PhysicsWorld, t: f64) {
        let b = world.ball();
        let r = world.params().ball.radius;
        if let Some(side) = goal_entered(&self.field, b.position, r) {
            let conceding =
                if self.state.side_of(Team::Blue) == side { Team::Blue } else { Team::Yellow };
            match conceding {
                Team::Blue => self.state.score.yellow += 1,
                Team::Yellow => self.state.score.blue += 1,
            }
            let restart =
                Restart { kind: RestartKind::Kickoff, team: conceding, position: Point2::origin() };
            self.stop_for(restart, t);
            return;
        }
        if ball_out(&self.field, b.position, r) {
            let team =
                self.last_touch.map_or(self.config.first_kickoff.opponent(), |(t, _)| t.opponent());
            let position = free_kick_position(&self.field, b.position, FREE_KICK_INSET_M);
            self.stop_for(Restart { kind: RestartKind::FreeKick, team, position }, t);
            return;
        }
        for &(team, id) in world.touches() {
            let Some(robot) = world.robot(team, id) else { continue };
            let own = self.state.side_of(team);
            let kind = if in_defense_box(&self.field, own.opposite(), robot.position, 0.0) {
                FoulKind::AttackerInDefenseArea { team, id }
            } else if in_defense_box(&self.field, own, robot.position, 0.0)
                && id != self.keeper(team)
            {
                FoulKind::DefenderInDefenseArea { team, id }
            } else {
                continue;
            };
            self.flag(t, kind);
            let position = free_kick_position(&self.field, b.position, FREE_KICK_INSET_M);
            self.stop_for(
                Restart { kind: RestartKind::FreeKick, team: team.opponent(), position },
                t,
            );
            return;
        }
    }

    fn keeper(&self, team: Team) -> u8 {
        match team {
            Team::Blue => self.config.blue_keeper,
            Team::Yellow => self.config.yellow_keeper,
        }
    }
}
