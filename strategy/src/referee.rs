//! The game state machine the referee's commands drive.
//!
//! [`GameStateMachine`] turns the command stream ([`RefereeCommand`] of
//! `smallsize-types`; the protocol crate converts the wire's integers), `next_command`,
//! the stage and the ball into a [`GameSituation`] from our team's point of view: the
//! commands name a [`Team`] by its colour, the situation a [`Side`] (us or them).

use nalgebra::Point2;
use smallsize_types::{GoalSide, RefereeCommand, Stage, Team};

/// Distance the ball must travel after a kickoff, free kick or penalty start before the
/// game is running, m (current SSL rules).
pub const BALL_MOVED_DISTANCE_M: f64 = 0.05;

/// A break or the end of the game: robots stand still whatever the command.
fn is_break(stage: Stage) -> bool {
    matches!(
        stage,
        Stage::NormalHalfTime
            | Stage::ExtraTimeBreak
            | Stage::ExtraHalfTime
            | Stage::PenaltyShootoutBreak
            | Stage::PostGame
    )
}

/// Which team, from our point of view.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// Our team.
    Us,
    /// The opponent.
    Them,
}

impl Side {
    fn of(team: Team, ours: Team) -> Self {
        if team == ours { Side::Us } else { Side::Them }
    }
}

/// The referee facts the strategy reads from one game-controller message.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefereeInput {
    /// The current command.
    pub command: RefereeCommand,
    /// The message's `command_counter`: a change marks a new command even when the value
    /// repeats.
    pub command_counter: u32,
    /// The announced next command (`next_command`), if any.
    pub next_command: Option<RefereeCommand>,
    /// The current stage.
    pub stage: Stage,
    /// Ball placement target (`designated_position`) in the field frame, m.
    pub designated_position: Option<Point2<f64>>,
    /// Our colour.
    pub our_color: Team,
    /// Which half we defend (from `blue_team_on_positive_half`).
    pub our_goal_side: GoalSide,
    /// Our goalkeeper's robot id (`TeamInfo.goalkeeper`).
    pub our_goalkeeper_id: Option<u32>,
    /// Our score.
    pub our_score: u32,
    /// Their score.
    pub their_score: u32,
}

/// Our team's view of the game state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GameState {
    /// Robots stand still (HALT, breaks, post game, before the first message).
    Halt,
    /// STOP: keep 0.5 m from the ball, at most 1.5 m/s.
    Stop,
    /// A timeout: treated like stop.
    Timeout,
    /// Kickoff prepared, not yet started.
    PrepareKickoff(Side),
    /// Kickoff started (NORMAL_START), ball not yet moved 0.05 m.
    Kickoff(Side),
    /// Penalty prepared, not yet started.
    PreparePenalty(Side),
    /// Penalty started, ball not yet moved 0.05 m.
    Penalty(Side),
    /// A direct (or deprecated indirect) free kick, ball not yet moved 0.05 m.
    FreeKick(Side),
    /// Ball placement to the designated position (team frame, m).
    BallPlacement(Side, Point2<f64>),
    /// Running play: both teams may play the ball.
    Running,
}

/// What a state is heading to, from `next_command` (team-relative).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Upcoming {
    /// A kickoff for the team.
    Kickoff(Side),
    /// A penalty for the team.
    Penalty(Side),
    /// A free kick for the team.
    FreeKick(Side),
    /// Force start.
    ForceStart,
    /// Anything else announced.
    Other,
}

/// The game situation the strategy plans for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GameSituation {
    /// Current state.
    pub state: GameState,
    /// What `next_command` announces.
    pub upcoming: Option<Upcoming>,
    /// The current stage (`None` before the first referee message).
    pub stage: Option<Stage>,
    /// Who scored most recently (from a deprecated GOAL command or a score change).
    pub last_goal: Option<Side>,
    /// The last command that was not understood (an [`RefereeCommand::Unknown`] or an
    /// out-of-order NORMAL_START), kept for logging.
    pub last_ignored: Option<RefereeCommand>,
}

/// The referee-driven game state machine (team frame).
#[derive(Debug, Clone)]
pub struct GameStateMachine {
    situation: GameSituation,
    last_counter: Option<u32>,
    last_command: Option<RefereeCommand>,
    last_scores: Option<(u32, u32)>,
    /// Ball position when the current kick state began, team frame.
    kick_reference: Option<Point2<f64>>,
}

impl Default for GameStateMachine {
    fn default() -> Self {
        Self::new()
    }
}

impl GameStateMachine {
    /// A machine in [`GameState::Halt`].
    pub fn new() -> Self {
        Self {
            situation: GameSituation {
                state: GameState::Halt,
                upcoming: None,
                stage: None,
                last_goal: None,
                last_ignored: None,
            },
            last_counter: None,
            last_command: None,
            last_scores: None,
            kick_reference: None,
        }
    }

    /// The current situation.
    pub fn situation(&self) -> &GameSituation {
        &self.situation
    }

    /// Feeds one frame: the latest referee message (or `None` if none has arrived yet)
    /// and the ball position in the team frame (or `None` if unseen). Returns the
    /// situation after the frame.
    pub fn update(
        &mut self,
        referee: Option<&RefereeInput>,
        ball: Option<Point2<f64>>,
    ) -> &GameSituation {
        if let Some(r) = referee {
            self.apply_referee(r);
        }
        self.apply_ball(ball);
        &self.situation
    }

    fn apply_referee(&mut self, r: &RefereeInput) {
        let ours = r.our_color;
        let side = r.our_goal_side;
        self.situation.upcoming = r.next_command.map(|c| upcoming_of(c, ours));
        let stage_changed = self.situation.stage != Some(r.stage);
        self.situation.stage = Some(r.stage);

        let scores = (r.our_score, r.their_score);
        if let Some((us, them)) = self.last_scores {
            if r.our_score > us {
                self.situation.last_goal = Some(Side::Us);
            } else if r.their_score > them {
                self.situation.last_goal = Some(Side::Them);
            }
        }
        self.last_scores = Some(scores);

        let is_new =
            self.last_counter != Some(r.command_counter) || self.last_command != Some(r.command);
        self.last_counter = Some(r.command_counter);
        self.last_command = Some(r.command);

        if is_break(r.stage) {
            self.situation.state = GameState::Halt;
            self.kick_reference = None;
            return;
        }
        if !is_new && !stage_changed {
            // Placement target may be refined while the command stands.
            if let (GameState::BallPlacement(t, _), Some(p)) =
                (self.situation.state, r.designated_position)
            {
                self.situation.state = GameState::BallPlacement(t, side.field_to_team(p));
            }
            return;
        }
        if !is_new {
            // A stage change out of a break re-applies the standing command.
            if self.situation.state != GameState::Halt {
                return;
            }
        }
        self.transition(r.command, ours, r.designated_position.map(|p| side.field_to_team(p)));
    }

    fn transition(&mut self, cmd: RefereeCommand, ours: Team, target: Option<Point2<f64>>) {
        use RefereeCommand as C;
        let side = |t: Team| Side::of(t, ours);
        let prev = self.situation.state;
        let next = match cmd {
            C::Halt => GameState::Halt,
            C::Stop => GameState::Stop,
            C::NormalStart => match prev {
                GameState::PrepareKickoff(t) => GameState::Kickoff(t),
                GameState::PreparePenalty(t) => GameState::Penalty(t),
                // Already started: a repeated NORMAL_START changes nothing.
                s @ (GameState::Kickoff(_) | GameState::Penalty(_) | GameState::Running) => s,
                _ => {
                    // Out of order (e.g. straight after STOP): the game controller means
                    // play on, so treat it as a force start.
                    self.situation.last_ignored = Some(cmd);
                    GameState::Running
                }
            },
            C::ForceStart => GameState::Running,
            C::PrepareKickoff(t) => GameState::PrepareKickoff(side(t)),
            C::PreparePenalty(t) => GameState::PreparePenalty(side(t)),
            C::DirectFree(t) | C::IndirectFree(t) => GameState::FreeKick(side(t)),
            C::Timeout(_) => GameState::Timeout,
            C::Goal(t) => {
                self.situation.last_goal = Some(side(t));
                GameState::Stop
            }
            C::BallPlacement(t) => match target {
                Some(p) if p.x.is_finite() && p.y.is_finite() => {
                    GameState::BallPlacement(side(t), p)
                }
                // No usable target: behave as in stop.
                _ => {
                    self.situation.last_ignored = Some(cmd);
                    GameState::Stop
                }
            },
            C::Unknown(_) => {
                self.situation.last_ignored = Some(cmd);
                prev
            }
        };
        if next != prev {
            self.kick_reference = None;
        }
        self.situation.state = next;
    }

    fn apply_ball(&mut self, ball: Option<Point2<f64>>) {
        let ball = ball.filter(|b| b.x.is_finite() && b.y.is_finite());
        let waiting = matches!(
            self.situation.state,
            GameState::Kickoff(_) | GameState::Penalty(_) | GameState::FreeKick(_)
        );
        if !waiting {
            self.kick_reference = None;
            return;
        }
        let Some(b) = ball else { return };
        match self.kick_reference {
            None => self.kick_reference = Some(b),
            Some(r) => {
                if (b - r).norm() >= BALL_MOVED_DISTANCE_M {
                    self.situation.state = GameState::Running;
                    self.kick_reference = None;
                }
            }
        }
    }
}

fn upcoming_of(c: RefereeCommand, ours: Team) -> Upcoming {
    use RefereeCommand as C;
    let side = |t: Team| Side::of(t, ours);
    match c {
        C::PrepareKickoff(t) => Upcoming::Kickoff(side(t)),
        C::PreparePenalty(t) => Upcoming::Penalty(side(t)),
        C::DirectFree(t) | C::IndirectFree(t) => Upcoming::FreeKick(side(t)),
        C::ForceStart => Upcoming::ForceStart,
        _ => Upcoming::Other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use smallsize_types::STAGES;

    fn input(command: RefereeCommand, counter: u32) -> RefereeInput {
        RefereeInput {
            command,
            command_counter: counter,
            next_command: None,
            stage: Stage::NormalFirstHalf,
            designated_position: Some(Point2::new(1.0, 2.0)),
            our_color: Team::Blue,
            our_goal_side: GoalSide::PositiveX,
            our_goalkeeper_id: Some(0),
            our_score: 0,
            their_score: 0,
        }
    }

    /// Every command the game controller knows, both colours for the team commands (the
    /// proptest draws from these; indices past the end become `Unknown`).
    const COMMANDS: [RefereeCommand; 18] = [
        RefereeCommand::Halt,
        RefereeCommand::Stop,
        RefereeCommand::NormalStart,
        RefereeCommand::ForceStart,
        RefereeCommand::PrepareKickoff(Team::Yellow),
        RefereeCommand::PrepareKickoff(Team::Blue),
        RefereeCommand::PreparePenalty(Team::Yellow),
        RefereeCommand::PreparePenalty(Team::Blue),
        RefereeCommand::DirectFree(Team::Yellow),
        RefereeCommand::DirectFree(Team::Blue),
        RefereeCommand::IndirectFree(Team::Yellow),
        RefereeCommand::IndirectFree(Team::Blue),
        RefereeCommand::Timeout(Team::Yellow),
        RefereeCommand::Timeout(Team::Blue),
        RefereeCommand::Goal(Team::Yellow),
        RefereeCommand::Goal(Team::Blue),
        RefereeCommand::BallPlacement(Team::Yellow),
        RefereeCommand::BallPlacement(Team::Blue),
    ];

    fn command_of(i: i32) -> RefereeCommand {
        usize::try_from(i)
            .ok()
            .and_then(|i| COMMANDS.get(i).copied())
            .unwrap_or(RefereeCommand::Unknown(i))
    }

    fn stage_of(i: i32) -> Stage {
        usize::try_from(i).ok().and_then(|i| STAGES.get(i).copied()).unwrap_or(Stage::Unknown(i))
    }

    #[test]
    fn commands_name_the_side_by_our_colour() {
        // We are blue: a yellow free kick is theirs, a blue one ours.
        let mut m = GameStateMachine::new();
        m.update(Some(&input(RefereeCommand::IndirectFree(Team::Yellow), 1)), None);
        assert_eq!(m.situation().state, GameState::FreeKick(Side::Them));
        m.update(Some(&input(RefereeCommand::DirectFree(Team::Blue), 2)), None);
        assert_eq!(m.situation().state, GameState::FreeKick(Side::Us));
        let mut r = input(RefereeCommand::Goal(Team::Yellow), 3);
        r.our_color = Team::Yellow;
        m.update(Some(&r), None);
        assert_eq!(m.situation().last_goal, Some(Side::Us));
        assert_eq!(stage_of(13), Stage::PostGame);
        assert_eq!(stage_of(99), Stage::Unknown(99));
        assert_eq!(command_of(-3), RefereeCommand::Unknown(-3));
    }

    #[test]
    fn kickoff_becomes_running_after_five_centimetres() {
        let mut m = GameStateMachine::new();
        m.update(
            Some(&input(RefereeCommand::PrepareKickoff(Team::Blue), 1)),
            Some(Point2::origin()),
        );
        assert_eq!(m.situation().state, GameState::PrepareKickoff(Side::Us));
        m.update(Some(&input(RefereeCommand::NormalStart, 2)), Some(Point2::origin()));
        assert_eq!(m.situation().state, GameState::Kickoff(Side::Us));
        m.update(Some(&input(RefereeCommand::NormalStart, 2)), Some(Point2::new(0.049, 0.0)));
        assert_eq!(m.situation().state, GameState::Kickoff(Side::Us));
        m.update(Some(&input(RefereeCommand::NormalStart, 2)), Some(Point2::new(0.051, 0.0)));
        assert_eq!(m.situation().state, GameState::Running);
    }

    #[test]
    fn placement_target_is_mirrored_into_the_team_frame() {
        let mut m = GameStateMachine::new();
        m.update(Some(&input(RefereeCommand::BallPlacement(Team::Yellow), 1)), None);
        assert_eq!(
            m.situation().state,
            GameState::BallPlacement(Side::Them, Point2::new(-1.0, -2.0))
        );
    }

    #[test]
    fn unknown_commands_keep_the_state() {
        let mut m = GameStateMachine::new();
        m.update(Some(&input(RefereeCommand::Stop, 1)), None);
        m.update(Some(&input(RefereeCommand::Unknown(42), 2)), None);
        assert_eq!(m.situation().state, GameState::Stop);
        assert_eq!(m.situation().last_ignored, Some(RefereeCommand::Unknown(42)));
    }

    #[test]
    fn breaks_halt_whatever_the_command() {
        let mut m = GameStateMachine::new();
        let mut r = input(RefereeCommand::Stop, 1);
        r.stage = Stage::NormalHalfTime;
        m.update(Some(&r), None);
        assert_eq!(m.situation().state, GameState::Halt);
        r.stage = Stage::NormalSecondHalfPre;
        m.update(Some(&r), None);
        assert_eq!(m.situation().state, GameState::Stop);
    }

    proptest! {
        #[test]
        fn any_command_stream_never_panics(
            stream in proptest::collection::vec((-2i32..20, 0u32..4, -1i32..15, any::<bool>()), 1..60)
        ) {
            let mut m = GameStateMachine::new();
            let mut counter = 0;
            for (cmd, bump, stage, ball_far) in stream {
                counter += bump;
                let mut r = input(command_of(cmd), counter);
                r.stage = stage_of(stage);
                let ball = if ball_far { Point2::new(1.0, 0.0) } else { Point2::origin() };
                let s = *m.update(Some(&r), Some(ball));
                if is_break(r.stage) {
                    prop_assert_eq!(s.state, GameState::Halt);
                }
            }
        }
    }
}
