//! The whole simulator: physics, vision and referee stepped together at a fixed `dt`.

use nalgebra::Point2;
use smallsize_protocol::{RefereeState, TeamInfo, VisionFrame, VisionGeometry};
use smallsize_types::{Division, FieldGeometry, GoalSide, Team};

use crate::SimError;
use crate::events::{game_event_to_wire, wire_event_count};
use crate::field::field_markings;
use crate::physics::{BallTruth, PhysicsParams, PhysicsWorld};
use crate::referee::{AutoReferee, MatchState, RefereeConfig};
use crate::robot::{SimCommand, WheelGeometry};
use crate::vision::{VisionConfig, VisionEmulator};

/// Everything that configures a [`Simulator`].
#[derive(Debug, Clone)]
pub struct SimConfig {
    /// The field (its walls, goals and defense areas; the robot count per team is the
    /// referee's [`RefereeConfig::division`]).
    pub field: FieldGeometry,
    /// Physical parameters of robots and ball.
    pub physics: PhysicsParams,
    /// The wheels, for [`crate::Drive::WheelSpeeds`] commands.
    pub wheels: WheelGeometry,
    /// Cameras, rate, noise, latency, drops, occlusion.
    pub vision: VisionConfig,
    /// Rules and timings of the automatic referee.
    pub referee: RefereeConfig,
    /// The fixed physics step, s (`0 < dt ≤ 0.02`; 0.001 by default).
    pub dt: f64,
}

impl SimConfig {
    /// Division A (12 × 9 m, 11 robots a team) with 2 × 2 cameras at 60 Hz.
    pub fn division_a() -> Self {
        let field = Division::A.field();
        let vision = VisionConfig::grid(&field, 2, 2).expect("preset field is valid");
        SimConfig::with(Division::A, field, vision)
    }

    /// Division B (9 × 6 m, 6 robots a team) with 2 × 1 cameras at 60 Hz.
    pub fn division_b() -> Self {
        let field = Division::B.field();
        let vision = VisionConfig::grid(&field, 2, 1).expect("preset field is valid");
        SimConfig::with(Division::B, field, vision)
    }

    fn with(division: Division, field: FieldGeometry, vision: VisionConfig) -> Self {
        SimConfig {
            field,
            physics: PhysicsParams::default(),
            wheels: WheelGeometry::thesis(),
            vision,
            referee: RefereeConfig { division, ..RefereeConfig::default() },
            dt: 0.001,
        }
    }
}

/// Most wire `GameEvent`s (a card's listed fouls included) one referee message carries;
/// the protocol crate refuses a message with more than 32.
pub const MAX_WIRE_GAME_EVENTS: usize = 24;

/// What a simulator sends in its geometry packet for `field`: the sizes
/// ([`VisionGeometry::from_field`]) and the markings as SSL-Vision draws them
/// ([`field_markings`], lines as thick as the packet's `line_thickness`).
pub fn geometry_message(field: &FieldGeometry) -> VisionGeometry {
    let mut g = VisionGeometry::from_field(field);
    let (lines, arcs) = field_markings(field, g.line_thickness.unwrap_or(0.01));
    g.lines = lines;
    g.arcs = arcs;
    g
}

/// A teleport, as the simulator-control protocol asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Teleport {
    /// Put a robot (adding it if absent) at rest at a pose.
    Robot {
        /// The robot's team.
        team: Team,
        /// The robot's id, 0…15.
        id: u8,
        /// Centre, m, field frame.
        position: Point2<f64>,
        /// Heading, rad, counter-clockwise from `+x`.
        orientation: f64,
    },
    /// Take a robot off the field.
    RemoveRobot {
        /// The robot's team.
        team: Team,
        /// The robot's id.
        id: u8,
    },
    /// Replace the ball's state.
    Ball(BallTruth),
}

/// Kickoff formation: `count` robot positions (m, field frame) in the half `side`,
/// outside the centre circle, rows spread across the field.
pub fn formation(field: &FieldGeometry, side: GoalSide, count: usize) -> Vec<Point2<f64>> {
    let s = side.sign();
    let mut out = Vec::with_capacity(count);
    if count == 0 {
        return out;
    }
    let half_length = field.length() / 2.0;
    // The keeper in front of its goal, the others in columns of up to four.
    out.push(Point2::new(s * (half_length - 0.3), 0.0));
    let columns = (count - 1).div_ceil(4).max(1);
    let depth = half_length - field.defense_depth() - 0.4;
    for k in 0..count - 1 {
        let (c, r) = (k / 4, k % 4);
        let in_column = (count - 1 - c * 4).min(4);
        let x =
            s * (field.center_circle_radius() + 0.3 + depth * (c as f64 + 0.5) / columns as f64);
        let y = field.width() * ((r as f64 + 0.5) / in_column as f64 - 0.5) * 0.8;
        out.push(Point2::new(x.clamp(-depth - 0.6, depth + 0.6), y));
    }
    out
}

/// The simulator: a [`PhysicsWorld`], a [`VisionEmulator`] and an [`AutoReferee`], stepped
/// together at a fixed `dt`. Everything random is drawn from generators seeded with the
/// seed given to [`Simulator::new`]: the same seed, configuration and commands give the
/// same match.
#[derive(Debug, Clone)]
pub struct Simulator {
    config: SimConfig,
    world: PhysicsWorld,
    vision: VisionEmulator,
    referee: AutoReferee,
}

/// Stream constant separating the vision noise from the physics noise.
const VISION_STREAM: u64 = 0x9E37_79B9_7F4A_7C15;

impl Simulator {
    /// A simulator with no robots and the ball at the centre.
    pub fn new(config: SimConfig, seed: u64) -> Result<Self, SimError> {
        if !(config.dt.is_finite() && config.dt > 0.0 && config.dt <= 0.02) {
            return Err(SimError::OutOfRange {
                name: "dt",
                value: config.dt,
                expected: "0 < dt ≤ 0.02 s",
            });
        }
        let mut world = PhysicsWorld::for_field(config.physics, &config.field, seed)?;
        world.set_wheel_geometry(config.wheels.clone());
        let vision = VisionEmulator::new(config.vision.clone(), seed ^ VISION_STREAM)?;
        let referee = AutoReferee::new(config.referee, config.field)?;
        Ok(Simulator { config, world, vision, referee })
    }

    /// A simulator with `robots_per_team` robots of each team in kickoff formation
    /// (robot 0 of each team in front of its goal) and the ball at the centre.
    pub fn with_teams(
        config: SimConfig,
        seed: u64,
        robots_per_team: usize,
    ) -> Result<Self, SimError> {
        if robots_per_team > 16 {
            return Err(SimError::OutOfRange {
                name: "robots_per_team",
                value: robots_per_team as f64,
                expected: "at most 16 (ids 0…15)",
            });
        }
        let mut sim = Simulator::new(config, seed)?;
        for team in [Team::Blue, Team::Yellow] {
            let side = sim.referee.state().side_of(team);
            let facing = if side == GoalSide::NegativeX { 0.0 } else { std::f64::consts::PI };
            for (id, p) in
                formation(&sim.config.field, side, robots_per_team).into_iter().enumerate()
            {
                sim.world.place_robot(team, id as u8, p, facing)?;
            }
        }
        Ok(sim)
    }

    /// The configuration.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The fixed step, s.
    pub fn dt(&self) -> f64 {
        self.config.dt
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.world.time()
    }

    /// The true world (ground truth for tests and logs).
    pub fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    /// The referee's state as the game controller would send it (SI view of the
    /// `Referee` message; `smallsize-protocol` encodes it): score, keepers, foul counters,
    /// cards (the running cards' times left), placement failures, the robots each team may
    /// have on the field, the side blue defends, and the game events since the game last
    /// continued ([`MatchState::events`], newest kept when there are more than
    /// [`MAX_WIRE_GAME_EVENTS`] wire events with the fouls a card lists).
    pub fn referee_message(&self) -> RefereeState {
        let r = self.referee();
        let team_info = |team: Team, name: &str, score: u32| {
            let d = r.discipline(team);
            TeamInfo {
                name: name.into(),
                score,
                red_cards: d.red_cards,
                yellow_card_times: d.yellow_card_times.clone(),
                yellow_cards: d.yellow_cards,
                goalkeeper: u32::from(r.keeper(team)),
                foul_counter: Some(d.fouls),
                ball_placement_failures: Some(d.placement_failures),
                can_place_ball: Some(true),
                max_allowed_bots: u32::try_from(r.max_robots(team)).ok(),
                ..TeamInfo::default()
            }
        };
        let mut budget = MAX_WIRE_GAME_EVENTS;
        let mut game_events: Vec<_> = r
            .events
            .iter()
            .rev()
            .take_while(|e| {
                let n = wire_event_count(e);
                let fits = n <= budget;
                budget = budget.saturating_sub(n);
                fits
            })
            .map(game_event_to_wire)
            .collect();
        game_events.reverse();
        RefereeState {
            source_identifier: Some("smallsize-sim".into()),
            packet_timestamp: self.time(),
            stage: r.stage,
            stage_time_left: Some(r.stage_time_left),
            command: r.command,
            command_counter: r.command_counter,
            command_timestamp: r.command_time,
            yellow: team_info(Team::Yellow, "smallsize yellow", r.score.yellow),
            blue: team_info(Team::Blue, "smallsize blue", r.score.blue),
            designated_position: r.designated_position,
            blue_team_on_positive_half: Some(r.blue_side == GoalSide::PositiveX),
            next_command: r.next_command,
            game_events,
            current_action_time_remaining: None,
            status_message: None,
        }
    }

    /// The field as the vision geometry packet describes it (SI; `smallsize-protocol`
    /// encodes it for the wire): [`geometry_message`] of the configured field.
    pub fn geometry_message(&self) -> VisionGeometry {
        geometry_message(&self.config().field)
    }

    /// Makes robot `id` the keeper of `team` from now on ([`AutoReferee::set_keeper`]).
    ///
    /// # Errors
    /// [`SimError::InvalidRobotId`] for an id above 15.
    pub fn set_keeper(&mut self, team: Team, id: u8) -> Result<(), SimError> {
        self.referee.set_keeper(team, id)
    }

    /// What the referee says now: its state of the match.
    pub fn referee(&self) -> &MatchState {
        self.referee.state()
    }

    /// Sends a command to a robot; it holds until the next one.
    pub fn set_command(&mut self, team: Team, id: u8, cmd: &SimCommand) -> Result<(), SimError> {
        self.world.set_command(team, id, cmd)
    }

    /// Applies a teleport.
    pub fn teleport(&mut self, teleport: Teleport) -> Result<(), SimError> {
        match teleport {
            Teleport::Robot { team, id, position, orientation } => {
                self.world.place_robot(team, id, position, orientation)
            }
            Teleport::RemoveRobot { team, id } => {
                self.world.remove_robot(team, id);
                Ok(())
            }
            Teleport::Ball(ball) => self.world.place_ball(ball),
        }
    }

    /// Advances physics, referee and vision by one step and returns the camera frames
    /// delivered during it (usually none; one per camera at the frame rate).
    pub fn step(&mut self) -> Vec<VisionFrame> {
        let dt = self.config.dt;
        self.world.advance(dt);
        if let Some(p) = self.referee.update(&self.world, dt) {
            self.world
                .place_ball(BallTruth::at_rest(p))
                .expect("the referee places the ball at a finite point");
        }
        let mut frames = Vec::new();
        self.vision.update(&self.world, &mut frames);
        frames
    }
}
