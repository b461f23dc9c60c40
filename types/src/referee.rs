//! The referee's vocabulary: the command to both teams and the stage of the game, as the
//! game controller's `Referee` message defines them (the wire's integers are converted in
//! `smallsize-protocol`).

use crate::Team;

/// The fine state of play the referee commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RefereeCommand {
    /// All robots stop at once.
    Halt,
    /// Robots slow down (≤ 1.5 m/s) and keep ≥ 0.5 m from the ball.
    Stop,
    /// The prepared kickoff or penalty may be taken.
    NormalStart,
    /// The ball is free for both teams.
    ForceStart,
    /// The team moves into kickoff position.
    PrepareKickoff(Team),
    /// The team moves into penalty position.
    PreparePenalty(Team),
    /// The team takes a direct free kick.
    DirectFree(Team),
    /// The team takes an indirect free kick (deprecated by the rules).
    IndirectFree(Team),
    /// The team is in a timeout.
    Timeout(Team),
    /// The team scored (deprecated: watch the score instead).
    Goal(Team),
    /// The team places the ball at the designated position.
    BallPlacement(Team),
    /// A value this crate does not know; kept so that newer controllers do not break us.
    Unknown(i32),
}

impl RefereeCommand {
    /// The team the command is for, if it names one.
    pub fn team(self) -> Option<Team> {
        match self {
            Self::PrepareKickoff(t)
            | Self::PreparePenalty(t)
            | Self::DirectFree(t)
            | Self::IndirectFree(t)
            | Self::Timeout(t)
            | Self::Goal(t)
            | Self::BallPlacement(t) => Some(t),
            Self::Halt | Self::Stop | Self::NormalStart | Self::ForceStart | Self::Unknown(_) => {
                None
            }
        }
    }

    /// Whether the command stops play (HALT, STOP, a timeout or a goal).
    pub fn is_stoppage(self) -> bool {
        matches!(self, Self::Halt | Self::Stop | Self::Timeout(_) | Self::Goal(_))
    }
}

/// The coarse stage of the game.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Stage {
    /// Before the first half.
    NormalFirstHalfPre,
    /// First half.
    NormalFirstHalf,
    /// Half time.
    NormalHalfTime,
    /// Before the second half.
    NormalSecondHalfPre,
    /// Second half.
    NormalSecondHalf,
    /// Break before extra time.
    ExtraTimeBreak,
    /// Before the first extra half.
    ExtraFirstHalfPre,
    /// First extra half.
    ExtraFirstHalf,
    /// Extra half time.
    ExtraHalfTime,
    /// Before the second extra half.
    ExtraSecondHalfPre,
    /// Second extra half.
    ExtraSecondHalf,
    /// Break before the shootout.
    PenaltyShootoutBreak,
    /// Penalty shootout.
    PenaltyShootout,
    /// Game over.
    PostGame,
    /// A value this crate does not know.
    Unknown(i32),
}

/// Every known stage in the wire's order (stage `i` is sent as `i`).
pub const STAGES: [Stage; 14] = [
    Stage::NormalFirstHalfPre,
    Stage::NormalFirstHalf,
    Stage::NormalHalfTime,
    Stage::NormalSecondHalfPre,
    Stage::NormalSecondHalf,
    Stage::ExtraTimeBreak,
    Stage::ExtraFirstHalfPre,
    Stage::ExtraFirstHalf,
    Stage::ExtraHalfTime,
    Stage::ExtraSecondHalfPre,
    Stage::ExtraSecondHalf,
    Stage::PenaltyShootoutBreak,
    Stage::PenaltyShootout,
    Stage::PostGame,
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_name_their_team() {
        assert_eq!(RefereeCommand::DirectFree(Team::Blue).team(), Some(Team::Blue));
        assert_eq!(RefereeCommand::Stop.team(), None);
        assert!(RefereeCommand::Halt.is_stoppage());
        assert!(!RefereeCommand::ForceStart.is_stoppage());
    }

    #[test]
    fn stages_are_distinct_and_in_wire_order() {
        for (i, a) in STAGES.iter().enumerate() {
            for b in &STAGES[i + 1..] {
                assert_ne!(a, b);
            }
        }
        assert_eq!(STAGES[0], Stage::NormalFirstHalfPre);
        assert_eq!(STAGES[13], Stage::PostGame);
    }
}
