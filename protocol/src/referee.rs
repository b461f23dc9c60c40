//! The game controller's `Referee` message in SI units: seconds instead of
//! microseconds, metres instead of millimetres, typed commands and stages.

use nalgebra::Point2;

use crate::error::ProtocolError;
use smallsize_types::{RefereeCommand, STAGES, Stage, Team};

use crate::frame::{m_to_mm, mm_to_m};
use crate::wire::{self, GameEvent, referee};

/// Microseconds on the wire per second.
const US_PER_S: f64 = 1.0e6;

fn us_to_s(us: f64) -> f64 {
    us / US_PER_S
}

fn s_to_us(s: f64, field: &'static str) -> Result<f64, ProtocolError> {
    if !s.is_finite() {
        return Err(ProtocolError::NonFinite { field });
    }
    Ok((s * US_PER_S).round())
}

fn s_to_u64_us(s: f64, field: &'static str) -> Result<u64, ProtocolError> {
    let us = s_to_us(s, field)?;
    // 2^64 as f64; `as` saturates, so check the range explicitly.
    if !(0.0..18_446_744_073_709_551_616.0).contains(&us) {
        return Err(ProtocolError::OutOfWireRange { field, value: us });
    }
    Ok(us as u64)
}

fn s_to_i64_us(s: f64, field: &'static str) -> Result<i64, ProtocolError> {
    let us = s_to_us(s, field)?;
    if !(-9_223_372_036_854_775_808.0..9_223_372_036_854_775_808.0).contains(&us) {
        return Err(ProtocolError::OutOfWireRange { field, value: us });
    }
    Ok(us as i64)
}

fn s_to_u32_us(s: f64, field: &'static str) -> Result<u32, ProtocolError> {
    let us = s_to_us(s, field)?;
    if !(0.0..=f64::from(u32::MAX)).contains(&us) {
        return Err(ProtocolError::OutOfWireRange { field, value: us });
    }
    Ok(us as u32)
}

/// Converts the wire's command value; unknown values become [`RefereeCommand::Unknown`].
#[allow(deprecated)] // the deprecated commands still appear in old logs
pub fn command_from_wire(value: i32) -> RefereeCommand {
    use RefereeCommand as C;
    use referee::Command as W;
    match W::try_from(value) {
        Ok(W::Halt) => C::Halt,
        Ok(W::Stop) => C::Stop,
        Ok(W::NormalStart) => C::NormalStart,
        Ok(W::ForceStart) => C::ForceStart,
        Ok(W::PrepareKickoffYellow) => C::PrepareKickoff(Team::Yellow),
        Ok(W::PrepareKickoffBlue) => C::PrepareKickoff(Team::Blue),
        Ok(W::PreparePenaltyYellow) => C::PreparePenalty(Team::Yellow),
        Ok(W::PreparePenaltyBlue) => C::PreparePenalty(Team::Blue),
        Ok(W::DirectFreeYellow) => C::DirectFree(Team::Yellow),
        Ok(W::DirectFreeBlue) => C::DirectFree(Team::Blue),
        Ok(W::IndirectFreeYellow) => C::IndirectFree(Team::Yellow),
        Ok(W::IndirectFreeBlue) => C::IndirectFree(Team::Blue),
        Ok(W::TimeoutYellow) => C::Timeout(Team::Yellow),
        Ok(W::TimeoutBlue) => C::Timeout(Team::Blue),
        Ok(W::GoalYellow) => C::Goal(Team::Yellow),
        Ok(W::GoalBlue) => C::Goal(Team::Blue),
        Ok(W::BallPlacementYellow) => C::BallPlacement(Team::Yellow),
        Ok(W::BallPlacementBlue) => C::BallPlacement(Team::Blue),
        Err(_) => C::Unknown(value),
    }
}

/// The wire's value of a command ([`RefereeCommand::Unknown`] keeps its value).
#[allow(deprecated)]
pub fn command_to_wire(command: RefereeCommand) -> i32 {
    use RefereeCommand as C;
    use referee::Command as W;
    let pick = |team: Team, yellow: W, blue: W| match team {
        Team::Yellow => yellow,
        Team::Blue => blue,
    };
    let w = match command {
        C::Halt => W::Halt,
        C::Stop => W::Stop,
        C::NormalStart => W::NormalStart,
        C::ForceStart => W::ForceStart,
        C::PrepareKickoff(t) => pick(t, W::PrepareKickoffYellow, W::PrepareKickoffBlue),
        C::PreparePenalty(t) => pick(t, W::PreparePenaltyYellow, W::PreparePenaltyBlue),
        C::DirectFree(t) => pick(t, W::DirectFreeYellow, W::DirectFreeBlue),
        C::IndirectFree(t) => pick(t, W::IndirectFreeYellow, W::IndirectFreeBlue),
        C::Timeout(t) => pick(t, W::TimeoutYellow, W::TimeoutBlue),
        C::Goal(t) => pick(t, W::GoalYellow, W::GoalBlue),
        C::BallPlacement(t) => pick(t, W::BallPlacementYellow, W::BallPlacementBlue),
        C::Unknown(v) => return v,
    };
    w as i32
}

/// Converts the wire's stage value (0…13 as published, the order of [`STAGES`]); others
/// become [`Stage::Unknown`].
pub fn stage_from_wire(value: i32) -> Stage {
    usize::try_from(value)
        .ok()
        .and_then(|i| STAGES.get(i).copied())
        .unwrap_or(Stage::Unknown(value))
}

/// The wire's value of a stage ([`Stage::Unknown`] keeps its value).
pub fn stage_to_wire(stage: Stage) -> i32 {
    match stage {
        Stage::Unknown(v) => v,
        known => STAGES.iter().position(|s| *s == known).map_or(-1, |i| i as i32),
    }
}

/// One team's state as the referee reports it (times in s).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TeamInfo {
    /// Team name (empty if the operator typed none).
    pub name: String,
    /// Goals scored.
    pub score: u32,
    /// Red cards so far.
    pub red_cards: u32,
    /// Time left on each active yellow card, s, ascending.
    pub yellow_card_times: Vec<f64>,
    /// Yellow cards so far.
    pub yellow_cards: u32,
    /// Timeouts left.
    pub timeouts: u32,
    /// Timeout time left, s.
    pub timeout_time: f64,
    /// Pattern number of the goalkeeper (0…15 in a valid game).
    pub goalkeeper: u32,
    /// Fouls counting towards the next yellow card.
    pub foul_counter: Option<u32>,
    /// Consecutive ball placement failures.
    pub ball_placement_failures: Option<u32>,
    /// Whether the team may place the ball.
    pub can_place_ball: Option<bool>,
    /// Robots allowed on the field.
    pub max_allowed_bots: Option<u32>,
    /// The team asked to substitute robots.
    pub bot_substitution_intent: Option<bool>,
    /// The team may substitute robots now.
    pub bot_substitution_allowed: Option<bool>,
    /// Substitutions left in this half.
    pub bot_substitutions_left: Option<u32>,
}

/// The referee message in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct RefereeState {
    /// Identifier of the sending game controller.
    pub source_identifier: Option<String>,
    /// Unix time the packet was sent, s.
    pub packet_timestamp: f64,
    /// Coarse stage.
    pub stage: Stage,
    /// Time left in the stage, s; negative when over time.
    pub stage_time_left: Option<f64>,
    /// Current command.
    pub command: RefereeCommand,
    /// Commands issued since the controller started (mod 2³²).
    pub command_counter: u32,
    /// Unix time the command was issued, s.
    pub command_timestamp: f64,
    /// Yellow team.
    pub yellow: TeamInfo,
    /// Blue team.
    pub blue: TeamInfo,
    /// Ball placement target, m, field frame; present for placement commands.
    pub designated_position: Option<Point2<f64>>,
    /// True if blue defends the goal at `+x`.
    pub blue_team_on_positive_half: Option<bool>,
    /// Command that follows the current stoppage.
    pub next_command: Option<RefereeCommand>,
    /// Game events since the last running state (wire type; its locations are already m).
    pub game_events: Vec<GameEvent>,
    /// Time until the current action times out, s; may be negative.
    pub current_action_time_remaining: Option<f64>,
    /// Message for the spectators.
    pub status_message: Option<String>,
}

impl RefereeState {
    /// The info of one team.
    pub fn team(&self, team: Team) -> &TeamInfo {
        match team {
            Team::Yellow => &self.yellow,
            Team::Blue => &self.blue,
        }
    }
}

/// Converts the wire's team colour; `UNKNOWN` and unknown values give `None`.
pub fn team_from_wire(value: i32) -> Option<Team> {
    match wire::Team::try_from(value) {
        Ok(wire::Team::Yellow) => Some(Team::Yellow),
        Ok(wire::Team::Blue) => Some(Team::Blue),
        _ => None,
    }
}

/// The wire's team colour.
pub fn team_to_wire(team: Team) -> i32 {
    match team {
        Team::Yellow => wire::Team::Yellow as i32,
        Team::Blue => wire::Team::Blue as i32,
    }
}

/// Decodes the bytes of one referee UDP packet or log record (lenient: unknown fields
/// and enum values pass).
pub fn decode_referee(bytes: &[u8]) -> Result<wire::Referee, ProtocolError> {
    crate::codec::decode_named(bytes, "Referee")
}

fn team_info_from_wire(t: &referee::TeamInfo) -> TeamInfo {
    TeamInfo {
        name: t.name.clone(),
        score: t.score,
        red_cards: t.red_cards,
        yellow_card_times: t.yellow_card_times.iter().map(|&us| us_to_s(f64::from(us))).collect(),
        yellow_cards: t.yellow_cards,
        timeouts: t.timeouts,
        timeout_time: us_to_s(f64::from(t.timeout_time)),
        goalkeeper: t.goalkeeper,
        foul_counter: t.foul_counter,
        ball_placement_failures: t.ball_placement_failures,
        can_place_ball: t.can_place_ball,
        max_allowed_bots: t.max_allowed_bots,
        bot_substitution_intent: t.bot_substitution_intent,
        bot_substitution_allowed: t.bot_substitution_allowed,
        bot_substitutions_left: t.bot_substitutions_left,
    }
}

fn team_info_to_wire(t: &TeamInfo) -> Result<referee::TeamInfo, ProtocolError> {
    Ok(referee::TeamInfo {
        name: t.name.clone(),
        score: t.score,
        red_cards: t.red_cards,
        yellow_card_times: t
            .yellow_card_times
            .iter()
            .map(|&s| s_to_u32_us(s, "TeamInfo.yellow_card_times"))
            .collect::<Result<_, _>>()?,
        yellow_cards: t.yellow_cards,
        timeouts: t.timeouts,
        timeout_time: s_to_u32_us(t.timeout_time, "TeamInfo.timeout_time")?,
        goalkeeper: t.goalkeeper,
        foul_counter: t.foul_counter,
        ball_placement_failures: t.ball_placement_failures,
        can_place_ball: t.can_place_ball,
        max_allowed_bots: t.max_allowed_bots,
        bot_substitution_intent: t.bot_substitution_intent,
        bot_substitution_allowed: t.bot_substitution_allowed,
        bot_substitutions_left: t.bot_substitutions_left,
        ..Default::default()
    })
}

/// Converts a referee message (µs, mm) to a [`RefereeState`] (s, m).
///
/// Unknown commands and stages are kept as `Unknown(value)`. Errors only on a
/// non-finite designated position.
pub fn referee_from_wire(r: &wire::Referee) -> Result<RefereeState, ProtocolError> {
    let designated_position = match &r.designated_position {
        Some(p) => {
            let (x, y) = (f64::from(p.x), f64::from(p.y));
            if !(x.is_finite() && y.is_finite()) {
                return Err(ProtocolError::NonFinite { field: "Referee.designated_position" });
            }
            Some(Point2::new(mm_to_m(x), mm_to_m(y)))
        }
        None => None,
    };
    Ok(RefereeState {
        source_identifier: r.source_identifier.clone(),
        packet_timestamp: us_to_s(r.packet_timestamp as f64),
        stage: stage_from_wire(r.stage),
        stage_time_left: r.stage_time_left.map(|us| us_to_s(us as f64)),
        command: command_from_wire(r.command),
        command_counter: r.command_counter,
        command_timestamp: us_to_s(r.command_timestamp as f64),
        yellow: team_info_from_wire(&r.yellow),
        blue: team_info_from_wire(&r.blue),
        designated_position,
        blue_team_on_positive_half: r.blue_team_on_positive_half,
        next_command: r.next_command.map(command_from_wire),
        game_events: r.game_events.clone(),
        current_action_time_remaining: r.current_action_time_remaining.map(|us| us_to_s(us as f64)),
        status_message: r.status_message.clone(),
    })
}

/// Converts a [`RefereeState`] (s, m) to the wire message (µs rounded to the nearest
/// microsecond, mm), as a simulated game controller sends it.
pub fn referee_to_wire(state: &RefereeState) -> Result<wire::Referee, ProtocolError> {
    let designated_position = match state.designated_position {
        Some(p) => {
            let x = m_to_mm(p.x);
            let y = m_to_mm(p.y);
            if !(x.is_finite() && y.is_finite()) || x.abs().max(y.abs()) > f64::from(f32::MAX) {
                return Err(ProtocolError::OutOfWireRange {
                    field: "designated_position",
                    value: x.abs().max(y.abs()),
                });
            }
            Some(referee::Point { x: x as f32, y: y as f32 })
        }
        None => None,
    };
    Ok(wire::Referee {
        source_identifier: state.source_identifier.clone(),
        match_type: None,
        packet_timestamp: s_to_u64_us(state.packet_timestamp, "packet_timestamp")?,
        stage: stage_to_wire(state.stage),
        stage_time_left: state
            .stage_time_left
            .map(|s| s_to_i64_us(s, "stage_time_left"))
            .transpose()?,
        command: command_to_wire(state.command),
        command_counter: state.command_counter,
        command_timestamp: s_to_u64_us(state.command_timestamp, "command_timestamp")?,
        yellow: team_info_to_wire(&state.yellow)?,
        blue: team_info_to_wire(&state.blue)?,
        designated_position,
        blue_team_on_positive_half: state.blue_team_on_positive_half,
        next_command: state.next_command.map(command_to_wire),
        game_events: state.game_events.clone(),
        game_event_proposals: Vec::new(),
        current_action_time_remaining: state
            .current_action_time_remaining
            .map(|s| s_to_i64_us(s, "current_action_time_remaining"))
            .transpose()?,
        status_message: state.status_message.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every published command value maps to a typed command and back; 18+ stay unknown.
    #[test]
    fn every_command_and_stage_value_round_trips() {
        for v in -2..40 {
            let c = command_from_wire(v);
            assert_eq!(command_to_wire(c), v);
            assert_eq!(matches!(c, RefereeCommand::Unknown(_)), !(0..18).contains(&v), "value {v}");
            let s = stage_from_wire(v);
            assert_eq!(stage_to_wire(s), v);
            assert_eq!(matches!(s, Stage::Unknown(_)), !(0..14).contains(&v), "value {v}");
        }
        assert_eq!(command_from_wire(16), RefereeCommand::BallPlacement(Team::Yellow));
        assert_eq!(command_from_wire(9).team(), Some(Team::Blue));
        assert_eq!(stage_from_wire(13), Stage::PostGame);
    }

    #[test]
    fn times_and_designated_position_are_converted() {
        let wire = wire::Referee {
            packet_timestamp: 1_677_688_317_123_456,
            stage_time_left: Some(-2_500_000),
            command: 17,
            designated_position: Some(referee::Point { x: 1500.0, y: -250.0 }),
            next_command: Some(9),
            blue: referee::TeamInfo {
                goalkeeper: 7,
                yellow_card_times: vec![120_000_000],
                ..Default::default()
            },
            ..Default::default()
        };
        let state = referee_from_wire(&wire).unwrap();
        assert!((state.packet_timestamp - 1_677_688_317.123_456).abs() < 1e-6);
        assert_eq!(state.stage_time_left, Some(-2.5));
        assert_eq!(state.command, RefereeCommand::BallPlacement(Team::Blue));
        assert_eq!(state.designated_position, Some(Point2::new(1.5, -0.25)));
        assert_eq!(state.next_command, Some(RefereeCommand::DirectFree(Team::Blue)));
        assert_eq!(state.team(Team::Blue).goalkeeper, 7);
        assert_eq!(state.blue.yellow_card_times, vec![120.0]);
        assert_eq!(referee_to_wire(&state).unwrap().packet_timestamp, wire.packet_timestamp);
    }

    #[test]
    fn negative_or_non_finite_times_do_not_fit_the_wire() {
        let mut state = referee_from_wire(&wire::Referee::default()).unwrap();
        state.packet_timestamp = -1.0;
        assert!(matches!(referee_to_wire(&state), Err(ProtocolError::OutOfWireRange { .. })));
        state.packet_timestamp = f64::NAN;
        assert!(matches!(referee_to_wire(&state), Err(ProtocolError::NonFinite { .. })));
    }
}
