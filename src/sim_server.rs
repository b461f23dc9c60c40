//! `smallsize sim-server`: the built-in simulator behind the standard simulator protocol
//! (ssl-simulation-protocol), so any SSL AI, ours included, can play in it.
//!
//! - Vision: one `SSL_WrapperPacket` per camera frame the simulator delivers, plus a
//!   geometry packet about once per simulated second (and at start), to every `--vision`
//!   destination (multicast or unicast).
//! - Referee: the automatic referee as the game controller's `Referee`, ten times per
//!   simulated second and whenever its command changes, to every `--referee` destination.
//! - Robot control: `RobotControl` on the blue and yellow ports, each answered with a
//!   `RobotControlResponse` (errors, dribbler contact) to the sender.
//! - Simulator control: `SimulatorCommand` on the control port (ball and robot teleports,
//!   simulation speed), answered with a `SimulatorResponse`.
//! - The game controller's team connection (`--team-port`, TCP, off by default; the game
//!   controller's own is 10008): a team registers and may change its keeper
//!   (`desired_keeper`), see [`crate::gc_team`].
//! - Legacy grSim commands (`--grsim-port`, off by default; grSim itself listens on 20011):
//!   `grSim_Packet` for either team (`isteamyellow` selects it), `veltangent` / `velnormal`
//!   / `velangular` the robot-frame forward, leftward (m/s) and turn rate (rad/s),
//!   `kickspeedx` / `kickspeedz` a flat kick or (with `kickspeedz > 0`) a chip at their
//!   combined speed, `spinner` the dribbler; `wheelsspeed` is refused. Replacements place
//!   robots (`dir` in degrees, `turnon = false` takes one off) and the ball. No reply (grSim
//!   answers on a separate status port, which this server does not serve).
//!
//! **The field other teams see.** The geometry packet carries the sizes and the field
//! lines and arcs as SSL-Vision draws them (`smallsize_sim::geometry_message`). Referee
//! messages carry the automatic referee's game events (one per foul and stoppage, upstream
//! types; `smallsize_sim::game_event_to_wire`), each team's foul counter, yellow cards
//! (every third foul; 120 s of play each) with their times left, placement failures, the
//! robots it may field, and its keeper id (`--blue-keeper`, `--yellow-keeper`). The sides are
//! chosen with `--blue-side` and switch at half time (`blue_team_on_positive_half` flips for
//! the second half; kickoff and defense-area rules follow the sides). Neither the simulator
//! protocol nor this server offers a way for a team to change its keeper during the match
//! (the game controller's team protocol is not served): only the options set them. A
//! referee packet goes out ten times per simulated second, whenever the command changes and
//! whenever a game event is added.
//!
//! **Stale commands.** A robot whose last command is older than `command_timeout_s` of
//! *simulated* time (0.2 s by default) is commanded to stop, once, until its team sends
//! it a new command: a team that stops sending cannot leave its robots driving.
//!
//! Malformed datagrams are counted and ignored. Pacing is real time times `--speed`
//! (simulated seconds per wall second); the simulator steps at its fixed `dt`.

use std::collections::HashMap;
use std::io;
use std::net::{Ipv4Addr, SocketAddr, SocketAddrV4, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{Context, Result};
use nalgebra::{Point2, Rotation2, Vector2};
use prost::Message;
use smallsize_protocol::wire::{self, robot_move_command};
use smallsize_protocol::{
    decode, field_geometry_to_wire, referee_to_wire, team_from_wire, wrapper_from_vision_frame,
};
use smallsize_sim::{
    BallTruth, Dribbler, Drive, KickRequest, SimCommand, SimConfig, Simulator, Teleport,
};
use smallsize_types::{GoalSide, Stage, Team};

use crate::clock::MonotonicClock;
use crate::game::Division;
use crate::gc_team::{TeamPort, TeamPortCounts};
use crate::net::{MAX_DATAGRAM, bind_receiver, bind_sender};

/// Datagrams read from one socket per loop pass at most (the rest wait for the next pass,
/// so a flood cannot stall the simulation).
const MAX_READS_PER_PASS: usize = 256;
/// Physics steps per loop pass at most (sockets are served between passes).
const MAX_STEPS_PER_PASS: usize = 200;
/// Simulated time between two referee packets, s.
const REFEREE_PERIOD_S: f64 = 0.1;
/// Simulated time between two geometry packets, s.
const GEOMETRY_PERIOD_S: f64 = 1.0;
/// A robot that travelled at least this far counts as moved, m.
const MOVED_M: f64 = 0.1;

/// Everything `sim-server` is told.
#[derive(Debug, Clone)]
pub struct ServerOptions {
    /// Division (field and robots per team).
    pub division: Division,
    /// Seed of the simulation.
    pub seed: u64,
    /// Simulated seconds per wall second (1 = real time).
    pub speed: f64,
    /// Stop after this many simulated seconds (`None`: until the match ends).
    pub duration_s: Option<f64>,
    /// Vision destinations.
    pub vision: Vec<SocketAddrV4>,
    /// Referee destinations.
    pub referee: Vec<SocketAddrV4>,
    /// Interface for outgoing multicast (`0.0.0.0`: the kernel's choice).
    pub interface: Ipv4Addr,
    /// Address the command ports are bound on.
    pub bind: Ipv4Addr,
    /// Blue robot-control port.
    pub blue_port: u16,
    /// Yellow robot-control port.
    pub yellow_port: u16,
    /// Simulator-control port.
    pub control_port: u16,
    /// Legacy grSim command port (`grSim_Packet`), if served.
    pub grsim_port: Option<u16>,
    /// TCP port of the game controller's team connection (registration, keeper changes),
    /// if served (the game controller's own is 10008).
    pub team_port: Option<u16>,
    /// Keeper id of the blue team.
    pub blue_keeper: u8,
    /// Keeper id of the yellow team.
    pub yellow_keeper: u8,
    /// The half blue defends in the first half (the sides switch at half time).
    pub blue_side: GoalSide,
    /// A robot whose last command is older than this (simulated s) is stopped.
    pub command_timeout_s: f64,
    /// Vision latency, frames.
    pub vision_delay_frames: u32,
    /// Vision position noise σ, m.
    pub vision_noise_m: f64,
    /// Print a status line to stderr every this many wall seconds (0: never).
    pub status_every_s: f64,
}

/// Counters of one robot-control port.
#[derive(Debug, Clone, Copy, Default)]
pub struct TeamCounts {
    /// `RobotControl` packets decoded.
    pub packets: u64,
    /// Robot commands applied.
    pub robot_commands: u64,
    /// Robot commands refused (unknown robot, bad values, unsupported move).
    pub refused: u64,
    /// Datagrams that were not a `RobotControl`.
    pub malformed: u64,
    /// Times a robot was stopped because its commands went stale.
    pub stale_stops: u64,
    /// Robots that travelled at least 0.1 m.
    pub robots_moved: u32,
    /// Distance travelled by all the team's robots, m.
    pub distance_m: f64,
}

/// Counters of the legacy grSim port.
#[derive(Debug, Clone, Copy, Default)]
pub struct GrSimCounts {
    /// `grSim_Packet`s decoded.
    pub packets: u64,
    /// Of those, packets with blue commands.
    pub blue_packets: u64,
    /// Of those, packets with yellow commands.
    pub yellow_packets: u64,
    /// Robot commands applied.
    pub robot_commands: u64,
    /// Robot commands refused (unknown robot, bad values, wheel speeds).
    pub refused: u64,
    /// Robot and ball replacements applied.
    pub replacements: u64,
    /// Replacements refused.
    pub replacements_refused: u64,
    /// Datagrams that were not a `grSim_Packet`.
    pub malformed: u64,
}

/// What a server run did; printed as one JSON line at the end.
#[derive(Debug, Clone, Default)]
pub struct ServerSummary {
    /// Simulated time, s.
    pub simulated_s: f64,
    /// Wall time, s.
    pub wall_s: f64,
    /// Vision detection packets sent (per destination counted once).
    pub vision_packets: u64,
    /// Geometry packets sent.
    pub geometry_packets: u64,
    /// Referee packets sent.
    pub referee_packets: u64,
    /// Sends that failed (e.g. no multicast route).
    pub send_errors: u64,
    /// Blue robot control.
    pub blue: TeamCounts,
    /// Yellow robot control.
    pub yellow: TeamCounts,
    /// Simulator commands decoded.
    pub sim_commands: u64,
    /// Datagrams on the control port that were not a `SimulatorCommand`.
    pub sim_malformed: u64,
    /// The legacy grSim port.
    pub grsim: GrSimCounts,
    /// The game controller's team connections.
    pub team_port: TeamPortCounts,
    /// Score of blue and yellow.
    pub score: (u32, u32),
    /// Fouls of blue and yellow.
    pub fouls: (u32, u32),
    /// Yellow cards of blue and yellow.
    pub yellow_cards: (u32, u32),
    /// Game events the referee recorded.
    pub game_events: u32,
    /// Whether blue defended the positive half at the end.
    pub blue_on_positive_half: bool,
}

impl ServerSummary {
    /// The summary as one JSON object.
    pub fn to_json(&self) -> serde_json::Value {
        let team = |c: &TeamCounts| {
            serde_json::json!({
                "packets": c.packets,
                "robot_commands": c.robot_commands,
                "refused": c.refused,
                "malformed": c.malformed,
                "stale_stops": c.stale_stops,
                "robots_moved": c.robots_moved,
                "distance_m": c.distance_m,
            })
        };
        serde_json::json!({
            "simulated_s": self.simulated_s,
            "wall_s": self.wall_s,
            "vision_packets": self.vision_packets,
            "geometry_packets": self.geometry_packets,
            "referee_packets": self.referee_packets,
            "send_errors": self.send_errors,
            "blue": team(&self.blue),
            "yellow": team(&self.yellow),
            "sim_commands": self.sim_commands,
            "sim_malformed": self.sim_malformed,
            "grsim": {
                "packets": self.grsim.packets,
                "blue_packets": self.grsim.blue_packets,
                "yellow_packets": self.grsim.yellow_packets,
                "robot_commands": self.grsim.robot_commands,
                "refused": self.grsim.refused,
                "replacements": self.grsim.replacements,
                "replacements_refused": self.grsim.replacements_refused,
                "malformed": self.grsim.malformed,
            },
            "team_port": {
                "connections": self.team_port.connections,
                "accepted": self.team_port.accepted,
                "rejected": self.team_port.rejected,
                "keeper_changes": self.team_port.keeper_changes,
            },
            "score": {"blue": self.score.0, "yellow": self.score.1},
            "fouls": {"blue": self.fouls.0, "yellow": self.fouls.1},
            "yellow_cards": {"blue": self.yellow_cards.0, "yellow": self.yellow_cards.1},
            "game_events": self.game_events,
            "blue_on_positive_half": self.blue_on_positive_half,
        })
    }
}

/// The error code of a move command the simulator does not support.
pub const UNSUPPORTED_MOVE: &str = "UNSUPPORTED_MOVE";

/// One simulator error for a response.
fn error(code: &str, message: String) -> wire::SimulatorError {
    wire::SimulatorError { code: Some(code.into()), message: Some(message) }
}

/// The simulator commands a `RobotControl` asks for, and the errors for what it cannot
/// do. `orientation` gives a robot's heading (rad) for global-velocity moves; a robot it
/// does not know is refused. Absent moves mean "stand still"; `kick_speed > 0` arms a flat
/// kick when `kick_angle` is 0 and a chip otherwise; `dribbler_speed > 0` spins the
/// dribbler. Wheel-velocity moves are refused as unsupported (the wire's wheel order is
/// not the simulator's).
pub fn commands_from_wire(
    control: &wire::RobotControl,
    orientation: impl Fn(u8) -> Option<f64>,
) -> (Vec<(u8, SimCommand)>, Vec<wire::SimulatorError>) {
    let mut out = Vec::with_capacity(control.robot_commands.len());
    let mut errors = Vec::new();
    for c in &control.robot_commands {
        let Ok(id) = u8::try_from(c.id) else {
            errors.push(error("INVALID_ROBOT_ID", format!("robot id {} is not 0…15", c.id)));
            continue;
        };
        let drive = match c.move_command.as_ref().and_then(|m| m.command.as_ref()) {
            None => Drive::BodyVelocity { v_robot: Vector2::zeros(), omega: 0.0 },
            Some(robot_move_command::Command::LocalVelocity(v)) => Drive::BodyVelocity {
                v_robot: Vector2::new(f64::from(v.forward), f64::from(v.left)),
                omega: f64::from(v.angular),
            },
            Some(robot_move_command::Command::GlobalVelocity(v)) => {
                let Some(theta) = orientation(id) else {
                    errors.push(error("UNKNOWN_ROBOT", format!("robot {id} is not on the field")));
                    continue;
                };
                let field = Vector2::new(f64::from(v.vel_x), f64::from(v.vel_y));
                Drive::BodyVelocity {
                    v_robot: Rotation2::new(-theta) * field,
                    omega: f64::from(v.vel_angular),
                }
            }
            Some(robot_move_command::Command::WheelVelocity(_)) => {
                errors.push(error(
                    UNSUPPORTED_MOVE,
                    format!("robot {id}: wheel velocities are not supported"),
                ));
                continue;
            }
        };
        let speed = f64::from(c.kick_speed.unwrap_or(0.0));
        let kick = if speed > 0.0 {
            if c.kick_angle.unwrap_or(0.0) > 0.0 {
                Some(KickRequest::Chip { speed })
            } else {
                Some(KickRequest::Flat { speed })
            }
        } else {
            None
        };
        let dribbler =
            if c.dribbler_speed.unwrap_or(0.0) > 0.0 { Dribbler::On } else { Dribbler::Off };
        out.push((id, SimCommand { drive, kick, dribbler }));
    }
    (out, errors)
}

/// The team and simulator commands of a legacy `grSim_Commands`, and one refusal message
/// per robot command it cannot apply. `isteamyellow` picks the team; `veltangent`,
/// `velnormal` and `velangular` are the robot-frame forward and leftward speed (m/s) and
/// the turn rate (rad/s, counter-clockwise); `kickspeedz > 0` arms a chip at the speed
/// `hypot(kickspeedx, kickspeedz)`, else `kickspeedx > 0` a flat kick at `kickspeedx`;
/// `spinner` turns the dribbler on. Robot ids above 15 and wheel-speed commands
/// (`wheelsspeed`; grSim's wheel order is not the simulator's) are refused.
pub fn grsim_commands_from_wire(
    commands: &wire::GrSimCommands,
) -> (Team, Vec<(u8, SimCommand)>, Vec<String>) {
    let team = if commands.isteamyellow { Team::Yellow } else { Team::Blue };
    let mut out = Vec::with_capacity(commands.robot_commands.len());
    let mut refused = Vec::new();
    for c in &commands.robot_commands {
        let Some(id) = u8::try_from(c.id).ok().filter(|&id| id <= 15) else {
            refused.push(format!("robot id {} is not 0…15", c.id));
            continue;
        };
        if c.wheelsspeed {
            refused.push(format!("robot {id}: wheel speeds are not supported"));
            continue;
        }
        let (kx, kz) = (f64::from(c.kickspeedx), f64::from(c.kickspeedz));
        let kick = if kz > 0.0 {
            Some(KickRequest::Chip { speed: kx.max(0.0).hypot(kz) })
        } else if kx > 0.0 {
            Some(KickRequest::Flat { speed: kx })
        } else {
            None
        };
        let drive = Drive::BodyVelocity {
            v_robot: Vector2::new(f64::from(c.veltangent), f64::from(c.velnormal)),
            omega: f64::from(c.velangular),
        };
        let dribbler = if c.spinner { Dribbler::On } else { Dribbler::Off };
        out.push((id, SimCommand { drive, kick, dribbler }));
    }
    (team, out, refused)
}

/// The teleports of a legacy `grSim_Replacement` (metres; a robot's `dir` in degrees;
/// `turnon = false` takes the robot off the field; the ball keeps what is not given, at
/// rest unless `vx`/`vy` are), and one message per replacement that cannot apply.
pub fn grsim_replacements_from_wire(
    replacement: &wire::GrSimReplacement,
    ball: &BallTruth,
) -> (Vec<Teleport>, Vec<String>) {
    let mut out = Vec::new();
    let mut refused = Vec::new();
    if let Some(b) = &replacement.ball {
        let position = Point2::new(b.x.unwrap_or(ball.position.x), b.y.unwrap_or(ball.position.y));
        let velocity = Vector2::new(b.vx.unwrap_or(0.0), b.vy.unwrap_or(0.0));
        out.push(Teleport::Ball(BallTruth {
            velocity,
            roll_velocity: velocity,
            ..BallTruth::at_rest(position)
        }));
    }
    for r in &replacement.robots {
        let Some(id) = u8::try_from(r.id).ok().filter(|&id| id <= 15) else {
            refused.push(format!("replacement: robot id {} is not 0…15", r.id));
            continue;
        };
        let team = if r.yellowteam { Team::Yellow } else { Team::Blue };
        if r.turnon == Some(false) {
            out.push(Teleport::RemoveRobot { team, id });
        } else {
            out.push(Teleport::Robot {
                team,
                id,
                position: Point2::new(r.x, r.y),
                orientation: r.dir.to_radians(),
            });
        }
    }
    (out, refused)
}

/// What a `SimulatorCommand` asks for: the teleports, a new speed factor, and errors for
/// what is not supported. `ball` is the ball's current state (a teleport without `x`/`y`
/// keeps its position); `robot_pose` gives a robot's position (m) and heading (rad)
/// for a teleport that leaves them out. Teleported robots are put at rest: velocities
/// and `by_force` are refused with an error, the rest of the command still applies.
pub fn teleports_from_wire(
    command: &wire::SimulatorCommand,
    ball: &BallTruth,
    robot_pose: impl Fn(Team, u8) -> Option<(Point2<f64>, f64)>,
) -> (Vec<Teleport>, Option<f64>, Vec<wire::SimulatorError>) {
    let mut teleports = Vec::new();
    let mut errors = Vec::new();
    let mut speed = None;
    if command.config.is_some() {
        errors.push(error("UNSUPPORTED_CONFIG", "simulator configuration is not supported".into()));
    }
    let Some(control) = &command.control else { return (teleports, speed, errors) };
    if let Some(b) = &control.teleport_ball {
        let f = |v: Option<f32>, default: f64| v.map_or(default, f64::from);
        let position = Point2::new(f(b.x, ball.position.x), f(b.y, ball.position.y));
        let velocity = Vector2::new(f(b.vx, 0.0), f(b.vy, 0.0));
        if b.by_force.unwrap_or(false) {
            errors.push(error("UNSUPPORTED_BY_FORCE", "ball: by_force is not supported".into()));
        }
        teleports.push(Teleport::Ball(BallTruth {
            position,
            height: f(b.z, 0.0),
            velocity,
            vertical_velocity: f(b.vz, 0.0),
            roll_velocity: if b.roll.unwrap_or(false) { velocity } else { Vector2::zeros() },
        }));
    }
    for r in &control.teleport_robot {
        let team = r.id.team.and_then(team_from_wire);
        let id = r.id.id.and_then(|i| u8::try_from(i).ok()).filter(|&i| i <= 15);
        let (Some(team), Some(id)) = (team, id) else {
            errors.push(error("INVALID_ROBOT_ID", format!("teleport: bad robot id {:?}", r.id)));
            continue;
        };
        if r.present == Some(false) {
            teleports.push(Teleport::RemoveRobot { team, id });
            continue;
        }
        let current = robot_pose(team, id);
        let (position, orientation) = match (r.x, r.y, current) {
            (Some(x), Some(y), _) => (
                Point2::new(f64::from(x), f64::from(y)),
                r.orientation.map(f64::from).or(current.map(|c| c.1)).unwrap_or(0.0),
            ),
            (x, y, Some((p, theta))) => (
                Point2::new(x.map_or(p.x, f64::from), y.map_or(p.y, f64::from)),
                r.orientation.map_or(theta, f64::from),
            ),
            _ => {
                errors.push(error(
                    "MISSING_POSITION",
                    format!("teleport: robot {id} is new and needs x and y"),
                ));
                continue;
            }
        };
        let moving = [r.v_x, r.v_y, r.v_angular].iter().any(|v| v.is_some_and(|v| v != 0.0));
        if moving || r.by_force.unwrap_or(false) {
            errors.push(error(
                "UNSUPPORTED_TELEPORT",
                format!("teleport: robot {id} is placed at rest (velocity/by_force ignored)"),
            ));
        }
        teleports.push(Teleport::Robot { team, id, position, orientation });
    }
    if let Some(s) = control.simulation_speed {
        let s = f64::from(s);
        if s.is_finite() && s > 0.0 {
            speed = Some(s);
        } else {
            errors.push(error("INVALID_SPEED", format!("simulation speed {s} must be > 0")));
        }
    }
    (teleports, speed, errors)
}

/// The `SSL_WrapperPacket` carrying the simulator's field geometry: its sizes and its
/// lines and arcs as SSL-Vision draws them.
pub fn geometry_packet(config: &SimConfig) -> Result<Vec<u8>> {
    let geometry = field_geometry_to_wire(&smallsize_sim::geometry_message(&config.field))?;
    Ok(wire::SslWrapperPacket { detection: None, geometry: Some(geometry), source: None }
        .encode_to_vec())
}

/// Receives one datagram without blocking: its bytes and sender, or `None`.
fn try_recv<'a>(
    socket: &UdpSocket,
    buf: &'a mut [u8],
) -> io::Result<Option<(&'a [u8], SocketAddr)>> {
    match socket.recv_from(buf) {
        Ok((n, from)) => Ok(Some((&buf[..n], from))),
        Err(e)
            if matches!(
                e.kind(),
                io::ErrorKind::WouldBlock
                    | io::ErrorKind::TimedOut
                    | io::ErrorKind::ConnectionRefused
            ) =>
        {
            Ok(None)
        }
        Err(e) => Err(e),
    }
}

fn bind_port(bind: Ipv4Addr, port: u16, interface: Ipv4Addr) -> Result<UdpSocket> {
    let addr = SocketAddrV4::new(bind, port);
    let socket = bind_receiver(addr, interface, Duration::from_millis(1))
        .with_context(|| format!("cannot bind {addr}"))?;
    socket.set_nonblocking(true)?;
    Ok(socket)
}

struct Server {
    sim: Simulator,
    sender: UdpSocket,
    options: ServerOptions,
    summary: ServerSummary,
    /// Simulated time of each robot's last command, and whether it was stopped since.
    last_command: HashMap<(Team, u8), (f64, bool)>,
    /// Distance travelled per robot, m, and its last position.
    travel: HashMap<(Team, u8), (f64, Point2<f64>)>,
    /// The referee command counter and game event count last sent.
    referee_sent: Option<(u32, u32)>,
}

impl Server {
    fn send(&mut self, bytes: &[u8], to: &[SocketAddrV4]) -> bool {
        let mut ok = false;
        for addr in to {
            match self.sender.send_to(bytes, addr) {
                Ok(_) => ok = true,
                Err(_) => self.summary.send_errors += 1,
            }
        }
        ok
    }

    fn counts(&mut self, team: Team) -> &mut TeamCounts {
        match team {
            Team::Blue => &mut self.summary.blue,
            Team::Yellow => &mut self.summary.yellow,
        }
    }

    /// Handles one datagram on a team's robot-control port; returns the reply.
    fn robot_control(&mut self, team: Team, bytes: &[u8]) -> Option<Vec<u8>> {
        let Ok(control) = decode::<wire::RobotControl>(bytes) else {
            self.counts(team).malformed += 1;
            return None;
        };
        self.counts(team).packets += 1;
        let world = self.sim.world();
        let (commands, mut errors) =
            commands_from_wire(&control, |id| world.robot(team, id).map(|r| r.orientation));
        let mut refused = errors.len() as u64;
        let now = self.sim.time();
        let mut applied = 0;
        for (id, command) in commands {
            match self.sim.set_command(team, id, &command) {
                Ok(()) => {
                    applied += 1;
                    self.last_command.insert((team, id), (now, false));
                }
                Err(e) => {
                    refused += 1;
                    errors.push(error("REFUSED", format!("robot {id}: {e}")));
                }
            }
        }
        let counts = self.counts(team);
        counts.robot_commands += applied;
        counts.refused += refused;
        let holder = self.sim.world().ball_holder();
        let feedback = control
            .robot_commands
            .iter()
            .filter(|c| c.id <= 15)
            .map(|c| wire::RobotFeedback {
                id: c.id,
                dribbler_ball_contact: Some(holder == Some((team, c.id as u8))),
                custom: None,
            })
            .collect();
        Some(wire::RobotControlResponse { errors, feedback }.encode_to_vec())
    }

    /// Handles one datagram on the legacy grSim port (no reply).
    fn grsim_packet(&mut self, bytes: &[u8]) {
        let Ok(packet) = decode::<wire::GrSimPacket>(bytes) else {
            self.summary.grsim.malformed += 1;
            return;
        };
        self.summary.grsim.packets += 1;
        if let Some(commands) = &packet.commands {
            let (team, commands, refused) = grsim_commands_from_wire(commands);
            match team {
                Team::Blue => self.summary.grsim.blue_packets += 1,
                Team::Yellow => self.summary.grsim.yellow_packets += 1,
            }
            self.summary.grsim.refused += refused.len() as u64;
            let now = self.sim.time();
            for (id, command) in commands {
                if self.sim.set_command(team, id, &command).is_ok() {
                    self.summary.grsim.robot_commands += 1;
                    self.last_command.insert((team, id), (now, false));
                } else {
                    self.summary.grsim.refused += 1;
                }
            }
        }
        if let Some(replacement) = &packet.replacement {
            let (teleports, refused) =
                grsim_replacements_from_wire(replacement, self.sim.world().ball());
            self.summary.grsim.replacements_refused += refused.len() as u64;
            for t in teleports {
                if self.sim.teleport(t).is_ok() {
                    self.summary.grsim.replacements += 1;
                    if let Teleport::Robot { team, id, position, .. } = t {
                        self.travel.entry((team, id)).or_insert((0.0, position)).1 = position;
                    }
                } else {
                    self.summary.grsim.replacements_refused += 1;
                }
            }
        }
    }

    /// Sends the referee message when `force`, when its command changed or when a game
    /// event was added since the last one sent.
    fn send_referee(&mut self, force: bool) -> Result<()> {
        let r = self.sim.referee();
        let key = (r.command_counter, r.event_count);
        if !force && self.referee_sent == Some(key) {
            return Ok(());
        }
        self.referee_sent = Some(key);
        let bytes = referee_to_wire(&self.sim.referee_message())?.encode_to_vec();
        let to = self.options.referee.clone();
        if self.send(&bytes, &to) {
            self.summary.referee_packets += 1;
        }
        Ok(())
    }

    /// Handles one datagram on the simulator-control port; returns the reply.
    fn simulator_command(&mut self, bytes: &[u8], pacing: &mut Pacing) -> Option<Vec<u8>> {
        let Ok(command) = decode::<wire::SimulatorCommand>(bytes) else {
            self.summary.sim_malformed += 1;
            return None;
        };
        self.summary.sim_commands += 1;
        let world = self.sim.world();
        let (teleports, speed, mut errors) =
            teleports_from_wire(&command, world.ball(), |team, id| {
                world.robot(team, id).map(|r| (r.position, r.orientation))
            });
        for t in teleports {
            if let Err(e) = self.sim.teleport(t) {
                errors.push(error("TELEPORT_REFUSED", e.to_string()));
            } else if let Teleport::Robot { team, id, position, .. } = t {
                self.travel.entry((team, id)).or_insert((0.0, position)).1 = position;
            }
        }
        if let Some(s) = speed {
            pacing.set_speed(s, self.sim.time());
        }
        Some(wire::SimulatorResponse { errors }.encode_to_vec())
    }

    /// Stops robots whose commands went stale.
    fn stop_stale(&mut self) {
        let now = self.sim.time();
        let timeout = self.options.command_timeout_s;
        let stale: Vec<(Team, u8)> = self
            .last_command
            .iter()
            .filter(|(_, (t, stopped))| !stopped && now - t > timeout)
            .map(|(k, _)| *k)
            .collect();
        // A fixed order: the simulator draws command noise per command.
        let mut stale = stale;
        stale.sort_by_key(|&(team, id)| (team == Team::Yellow, id));
        for (team, id) in stale {
            let _ = self.sim.set_command(team, id, &SimCommand::stop());
            self.last_command.insert((team, id), (now, true));
            self.counts(team).stale_stops += 1;
        }
    }

    fn track_travel(&mut self) {
        for r in self.sim.world().robots() {
            let entry = self.travel.entry((r.team, r.id)).or_insert((0.0, r.position));
            entry.0 += nalgebra::distance(&r.position, &entry.1);
            entry.1 = r.position;
        }
    }
}

/// Wall-clock pacing with a speed factor that may change mid-run.
#[derive(Debug)]
struct Pacing {
    clock: MonotonicClock,
    wall_anchor: f64,
    sim_anchor: f64,
    speed: f64,
}

impl Pacing {
    fn target(&self) -> f64 {
        self.sim_anchor + (self.clock.elapsed_s() - self.wall_anchor) * self.speed
    }
    fn set_speed(&mut self, speed: f64, sim_now: f64) {
        self.wall_anchor = self.clock.elapsed_s();
        self.sim_anchor = sim_now;
        self.speed = speed;
    }
}

/// Runs the server until the match ends, `duration_s` simulated seconds have passed or
/// `stop` is set (by a signal).
pub fn run(options: ServerOptions, stop: &AtomicBool) -> Result<ServerSummary> {
    anyhow::ensure!(options.speed.is_finite() && options.speed > 0.0, "--speed must be > 0");
    anyhow::ensure!(
        options.command_timeout_s.is_finite() && options.command_timeout_s > 0.0,
        "--command-timeout must be > 0"
    );
    let (mut config, robots) = match options.division {
        Division::A => (SimConfig::division_a(), 11),
        Division::B => (SimConfig::division_b(), 6),
    };
    config.vision.latency_frames = options.vision_delay_frames;
    config.vision.position_noise_sigma = options.vision_noise_m;
    config.referee.blue_keeper = options.blue_keeper;
    config.referee.yellow_keeper = options.yellow_keeper;
    config.referee.blue_side_first_half = options.blue_side;
    let sim = Simulator::with_teams(config, options.seed, robots)?;
    let geometry = geometry_packet(sim.config())?;
    let blue = bind_port(options.bind, options.blue_port, options.interface)?;
    let yellow = bind_port(options.bind, options.yellow_port, options.interface)?;
    let control = bind_port(options.bind, options.control_port, options.interface)?;
    let grsim = options
        .grsim_port
        .map(|port| bind_port(options.bind, port, options.interface))
        .transpose()?;
    let sender = bind_sender(options.interface).context("cannot open the sending socket")?;
    let mut team_port = options
        .team_port
        .map(|port| TeamPort::bind(SocketAddrV4::new(options.bind, port)))
        .transpose()?;
    let grsim_addr = match &grsim {
        Some(s) => format!(", grSim commands {}", s.local_addr()?),
        None => String::new(),
    } + &match &team_port {
        Some(t) => format!(", team connections (TCP) {}", t.local_addr()?),
        None => String::new(),
    };
    eprintln!(
        "sim-server: vision → {:?}, referee → {:?}; robot control blue {}, yellow {}, \
         simulator control {}{grsim_addr} (speed {}×; blue defends {} first, keepers blue {} \
         yellow {})",
        options.vision,
        options.referee,
        blue.local_addr()?,
        yellow.local_addr()?,
        control.local_addr()?,
        options.speed,
        if options.blue_side == GoalSide::PositiveX { "+x" } else { "−x" },
        options.blue_keeper,
        options.yellow_keeper,
    );
    let mut pacing = Pacing {
        clock: MonotonicClock::start(),
        wall_anchor: 0.0,
        sim_anchor: 0.0,
        speed: options.speed,
    };
    let mut server = Server {
        sim,
        sender,
        options: options.clone(),
        summary: ServerSummary::default(),
        last_command: HashMap::new(),
        travel: HashMap::new(),
        referee_sent: None,
    };
    server.track_travel();
    let mut buf = vec![0u8; MAX_DATAGRAM];
    let (mut next_geometry, mut next_referee, mut next_status) = (0.0, 0.0, options.status_every_s);
    let end = options.duration_s.unwrap_or(f64::INFINITY);
    loop {
        // Serve the command ports.
        for (socket, team) in
            [(&blue, Some(Team::Blue)), (&yellow, Some(Team::Yellow)), (&control, None)]
        {
            for _ in 0..MAX_READS_PER_PASS {
                let Some((bytes, from)) = try_recv(socket, &mut buf)? else { break };
                let reply = match team {
                    Some(team) => server.robot_control(team, bytes),
                    None => server.simulator_command(bytes, &mut pacing),
                };
                if let Some(reply) = reply
                    && socket.send_to(&reply, from).is_err()
                {
                    server.summary.send_errors += 1;
                }
            }
        }
        if let Some(socket) = &grsim {
            for _ in 0..MAX_READS_PER_PASS {
                let Some((bytes, _)) = try_recv(socket, &mut buf)? else { break };
                server.grsim_packet(bytes);
            }
        }
        if let Some(port) = &mut team_port {
            let sim = &mut server.sim;
            port.poll(&mut |team, id| sim.set_keeper(team, id).map_err(|e| e.to_string()));
            server.summary.team_port = port.counts;
        }
        // Step the simulation up to the paced time.
        let target = pacing.target().min(end);
        let mut steps = 0;
        while server.sim.time() + 0.5 * server.sim.dt() < target && steps < MAX_STEPS_PER_PASS {
            let frames = server.sim.step();
            steps += 1;
            for frame in &frames {
                let bytes = wrapper_from_vision_frame(frame)?.encode_to_vec();
                let to = server.options.vision.clone();
                if server.send(&bytes, &to) {
                    server.summary.vision_packets += 1;
                }
            }
            server.track_travel();
            server.stop_stale();
            // A new command or game event goes out at once, not at the next period.
            server.send_referee(false)?;
        }
        let now = server.sim.time();
        if now >= next_geometry {
            next_geometry = now + GEOMETRY_PERIOD_S;
            let to = server.options.vision.clone();
            if server.send(&geometry, &to) {
                server.summary.geometry_packets += 1;
            }
        }
        if now >= next_referee {
            next_referee = now + REFEREE_PERIOD_S;
            server.send_referee(true)?;
        } else {
            server.send_referee(false)?;
        }
        let wall = pacing.clock.elapsed_s();
        if options.status_every_s > 0.0 && wall >= next_status {
            next_status = wall + options.status_every_s;
            let s = server.sim.referee().score;
            eprintln!(
                "sim-server: t={:.1} s  vision {}  commands blue {} yellow {}  malformed {}  \
                 score {}–{}",
                now,
                server.summary.vision_packets,
                server.summary.blue.packets,
                server.summary.yellow.packets,
                server.summary.blue.malformed
                    + server.summary.yellow.malformed
                    + server.summary.sim_malformed,
                s.blue,
                s.yellow
            );
        }
        if now + 0.5 * server.sim.dt() >= end
            || server.sim.referee().stage == Stage::PostGame
            || stop.load(Ordering::Relaxed)
        {
            break;
        }
        if steps < MAX_STEPS_PER_PASS {
            std::thread::sleep(Duration::from_micros(500));
        }
    }
    let mut summary = server.summary.clone();
    summary.simulated_s = server.sim.time();
    summary.wall_s = pacing.clock.elapsed_s();
    let r = server.sim.referee();
    summary.score = (r.score.blue, r.score.yellow);
    summary.fouls = (r.blue_discipline.fouls, r.yellow_discipline.fouls);
    summary.yellow_cards = (r.blue_discipline.yellow_cards, r.yellow_discipline.yellow_cards);
    summary.game_events = r.event_count;
    summary.blue_on_positive_half = r.blue_side == GoalSide::PositiveX;
    for (&(team, _), &(distance, _)) in &server.travel {
        let counts = match team {
            Team::Blue => &mut summary.blue,
            Team::Yellow => &mut summary.yellow,
        };
        counts.distance_m += distance;
        counts.robots_moved += u32::from(distance >= MOVED_M);
    }
    Ok(summary)
}

/// The league's layouts written out by hand, for the tests.
#[cfg(test)]
#[path = "../tests/support/upstream_wire.rs"]
mod upstream_wire;

#[cfg(test)]
mod tests {
    use super::*;

    fn local(id: u32, forward: f32, left: f32, angular: f32) -> wire::RobotCommand {
        wire::RobotCommand {
            id,
            move_command: Some(wire::RobotMoveCommand {
                command: Some(robot_move_command::Command::LocalVelocity(
                    wire::MoveLocalVelocity { forward, left, angular },
                )),
            }),
            kick_speed: None,
            kick_angle: None,
            dribbler_speed: None,
        }
    }

    #[test]
    fn local_velocity_kick_and_dribbler_map_to_the_simulator_command() {
        let mut flat = local(3, 1.5, -0.25, 2.0);
        flat.kick_speed = Some(4.0);
        flat.kick_angle = Some(0.0);
        flat.dribbler_speed = Some(500.0);
        let mut chip = local(4, 0.0, 0.0, 0.0);
        chip.kick_speed = Some(3.0);
        chip.kick_angle = Some(45.0);
        let control = wire::RobotControl { robot_commands: vec![flat, chip] };
        let (cmds, errors) = commands_from_wire(&control, |_| Some(0.0));
        assert!(errors.is_empty());
        assert_eq!(cmds.len(), 2);
        assert_eq!(cmds[0].0, 3);
        assert_eq!(
            cmds[0].1.drive,
            Drive::BodyVelocity { v_robot: Vector2::new(1.5, -0.25), omega: 2.0 }
        );
        assert_eq!(cmds[0].1.kick, Some(KickRequest::Flat { speed: 4.0 }));
        assert_eq!(cmds[0].1.dribbler, Dribbler::On);
        assert_eq!(cmds[1].1.kick, Some(KickRequest::Chip { speed: 3.0 }));
        assert_eq!(cmds[1].1.dribbler, Dribbler::Off);
    }

    #[test]
    fn our_own_robot_control_round_trips_through_the_server_mapping() {
        use smallsize_ai::Order;
        use smallsize_strategy::KickIntent as Kick;
        use smallsize_types::BodyVelocity;
        let orders = [
            Order {
                id: 2,
                velocity: BodyVelocity { linear: Vector2::new(0.5, 0.25), angular: -1.0 },
                kick: Kick::Flat { speed_mps: 5.0 },
                dribbler: true,
            },
            Order {
                id: 0,
                velocity: BodyVelocity { linear: Vector2::zeros(), angular: 0.0 },
                kick: Kick::None,
                dribbler: false,
            },
        ];
        let bytes = smallsize_ai::robot_control(&orders).encode_to_vec();
        let control = decode::<wire::RobotControl>(&bytes).unwrap();
        let (cmds, errors) = commands_from_wire(&control, |_| None);
        assert!(errors.is_empty());
        for (order, (id, cmd)) in orders.iter().zip(&cmds) {
            assert_eq!(*id, order.id);
            assert_eq!(cmd, &crate::game::sim_command(order));
        }
    }

    #[test]
    fn global_velocity_is_turned_into_the_robot_frame() {
        let control = wire::RobotControl {
            robot_commands: vec![wire::RobotCommand {
                id: 1,
                move_command: Some(wire::RobotMoveCommand {
                    command: Some(robot_move_command::Command::GlobalVelocity(
                        wire::MoveGlobalVelocity { vel_x: 0.0, vel_y: 1.0, vel_angular: 0.5 },
                    )),
                }),
                kick_speed: None,
                kick_angle: None,
                dribbler_speed: None,
            }],
        };
        // Facing +y: a field velocity along +y is straight ahead.
        let (cmds, errors) = commands_from_wire(&control, |_| Some(std::f64::consts::FRAC_PI_2));
        assert!(errors.is_empty());
        let Drive::BodyVelocity { v_robot, omega } = cmds[0].1.drive else { panic!() };
        assert!((v_robot - Vector2::new(1.0, 0.0)).norm() < 1e-6);
        assert_eq!(omega, 0.5);
        // Unknown robot: refused.
        let (cmds, errors) = commands_from_wire(&control, |_| None);
        assert!(cmds.is_empty());
        assert_eq!(errors.len(), 1);
    }

    #[test]
    fn wheel_velocity_and_bad_ids_are_refused_with_errors() {
        let mut wheel = local(1, 0.0, 0.0, 0.0);
        wheel.move_command = Some(wire::RobotMoveCommand {
            command: Some(robot_move_command::Command::WheelVelocity(wire::MoveWheelVelocity {
                front_right: 1.0,
                back_right: 1.0,
                back_left: 1.0,
                front_left: 1.0,
            })),
        });
        let control = wire::RobotControl { robot_commands: vec![wheel, local(300, 1.0, 0.0, 0.0)] };
        let (cmds, errors) = commands_from_wire(&control, |_| Some(0.0));
        assert!(cmds.is_empty());
        assert_eq!(errors.len(), 2);
        assert_eq!(errors[0].code.as_deref(), Some(UNSUPPORTED_MOVE));
        assert!(errors[0].message.as_deref().is_some_and(|m| m.contains("wheel")));
    }

    fn teleport_robot(team: wire::Team, id: u32) -> wire::TeleportRobot {
        wire::TeleportRobot {
            id: wire::RobotId { id: Some(id), team: Some(team as i32) },
            x: None,
            y: None,
            orientation: None,
            v_x: None,
            v_y: None,
            v_angular: None,
            present: None,
            by_force: None,
        }
    }

    #[test]
    fn simulator_command_maps_to_teleports_and_speed() {
        let mut placed = teleport_robot(wire::Team::Yellow, 5);
        placed.x = Some(1.0);
        placed.y = Some(-2.0);
        placed.orientation = Some(1.5);
        let mut nudged = teleport_robot(wire::Team::Blue, 2);
        nudged.y = Some(0.5);
        let mut removed = teleport_robot(wire::Team::Blue, 3);
        removed.present = Some(false);
        let command = wire::SimulatorCommand {
            control: Some(wire::SimulatorControl {
                teleport_ball: Some(wire::TeleportBall {
                    x: Some(0.5),
                    y: None,
                    z: None,
                    vx: Some(2.0),
                    vy: Some(0.0),
                    vz: None,
                    teleport_safely: None,
                    roll: Some(true),
                    by_force: None,
                }),
                teleport_robot: vec![placed, nudged, removed],
                simulation_speed: Some(3.0),
            }),
            config: None,
        };
        let ball = BallTruth::at_rest(Point2::new(-1.0, 0.25));
        let (teleports, speed, errors) = teleports_from_wire(&command, &ball, |team, id| {
            (team == Team::Blue && id == 2).then(|| (Point2::new(-3.0, 1.0), 0.75))
        });
        assert!(errors.is_empty(), "{errors:?}");
        assert_eq!(speed, Some(3.0));
        assert_eq!(
            teleports[0],
            Teleport::Ball(BallTruth {
                position: Point2::new(0.5, 0.25),
                height: 0.0,
                velocity: Vector2::new(2.0, 0.0),
                vertical_velocity: 0.0,
                roll_velocity: Vector2::new(2.0, 0.0),
            })
        );
        let Teleport::Robot { team, id, position, orientation } = teleports[1] else { panic!() };
        assert_eq!((team, id), (Team::Yellow, 5));
        assert!((position - Point2::new(1.0, -2.0)).norm() < 1e-6);
        assert!((orientation - 1.5).abs() < 1e-6);
        assert_eq!(
            teleports[2],
            Teleport::Robot {
                team: Team::Blue,
                id: 2,
                position: Point2::new(-3.0, 0.5),
                orientation: 0.75
            }
        );
        assert_eq!(teleports[3], Teleport::RemoveRobot { team: Team::Blue, id: 3 });
    }

    #[test]
    fn a_new_robot_without_position_and_a_bad_speed_are_errors() {
        let command = wire::SimulatorCommand {
            control: Some(wire::SimulatorControl {
                teleport_ball: None,
                teleport_robot: vec![teleport_robot(wire::Team::Blue, 9)],
                simulation_speed: Some(-1.0),
            }),
            config: None,
        };
        let ball = BallTruth::at_rest(Point2::origin());
        let (teleports, speed, errors) = teleports_from_wire(&command, &ball, |_, _| None);
        assert!(teleports.is_empty());
        assert_eq!(speed, None);
        assert_eq!(errors.len(), 2);
    }

    #[test]
    fn the_geometry_packet_gives_back_the_simulated_field() {
        let config = SimConfig::division_b();
        let bytes = geometry_packet(&config).unwrap();
        let packet = smallsize_protocol::decode_wrapper(&bytes).unwrap();
        let g = smallsize_protocol::field_geometry_from_wire(&packet.geometry.unwrap()).unwrap();
        assert!((g.field_length - config.field.length()).abs() < 1e-3);
        assert!((g.field_width - config.field.width()).abs() < 1e-3);
        assert_eq!((g.lines.len(), g.arcs.len()), (12, 1), "SSL-Vision's markings");
        smallsize_ai::PlayingField::from_wire(&g).unwrap();
        // A reader that only takes the lines and arcs gets the same field.
        let lines_only = smallsize_protocol::VisionGeometry {
            defense_area_depth: None,
            defense_area_width: None,
            center_circle_radius: None,
            ..g.clone()
        };
        let derived = lines_only.derive_field().unwrap();
        assert!(derived.derived.iter().any(|s| s.contains("field lines")), "{derived:?}");
        assert!((derived.field.defense_depth() - config.field.defense_depth()).abs() < 1e-9);
        assert!(
            (derived.field.defense_half_width() - config.field.defense_half_width()).abs() < 1e-9
        );
        assert_eq!(derived.field.center_circle_radius(), config.field.center_circle_radius());
    }

    /// A server on ephemeral loopback ports, not yet running its loop.
    fn test_server() -> Server {
        let options = ServerOptions {
            division: Division::B,
            seed: 7,
            speed: 1.0,
            duration_s: Some(0.1),
            vision: Vec::new(),
            referee: Vec::new(),
            interface: Ipv4Addr::UNSPECIFIED,
            bind: Ipv4Addr::LOCALHOST,
            blue_port: 0,
            yellow_port: 0,
            control_port: 0,
            grsim_port: None,
            team_port: None,
            blue_keeper: 0,
            yellow_keeper: 0,
            blue_side: GoalSide::NegativeX,
            command_timeout_s: 0.2,
            vision_delay_frames: 8,
            vision_noise_m: 0.0,
            status_every_s: 0.0,
        };
        Server {
            sim: Simulator::with_teams(SimConfig::division_b(), 7, 6).unwrap(),
            sender: bind_sender(Ipv4Addr::UNSPECIFIED).unwrap(),
            options,
            summary: ServerSummary::default(),
            last_command: HashMap::new(),
            travel: HashMap::new(),
            referee_sent: None,
        }
    }

    use super::upstream_wire;

    fn grsim_robot(id: u32) -> wire::GrSimRobotCommand {
        wire::GrSimRobotCommand {
            id,
            kickspeedx: 0.0,
            kickspeedz: 0.0,
            veltangent: 0.0,
            velnormal: 0.0,
            velangular: 0.0,
            spinner: false,
            wheelsspeed: false,
            wheel1: None,
            wheel2: None,
            wheel3: None,
            wheel4: None,
        }
    }

    #[test]
    fn grsim_commands_map_to_robot_frame_velocities_kicks_and_the_dribbler() {
        let mut drive = grsim_robot(2);
        (drive.veltangent, drive.velnormal, drive.velangular, drive.spinner) =
            (1.25, -0.5, 2.0, true);
        let mut flat = grsim_robot(3);
        flat.kickspeedx = 4.0;
        let mut chip = grsim_robot(4);
        (chip.kickspeedx, chip.kickspeedz) = (3.0, 4.0);
        let mut wheels = grsim_robot(5);
        wheels.wheelsspeed = true;
        let commands = wire::GrSimCommands {
            timestamp: 0.0,
            isteamyellow: true,
            robot_commands: vec![drive, flat, chip, wheels, grsim_robot(16)],
        };
        let (team, cmds, refused) = grsim_commands_from_wire(&commands);
        assert_eq!(team, Team::Yellow);
        assert_eq!(refused.len(), 2, "wheel speeds and id 16: {refused:?}");
        assert_eq!(cmds.len(), 3);
        assert_eq!(cmds[0].0, 2);
        assert_eq!(
            cmds[0].1.drive,
            Drive::BodyVelocity { v_robot: Vector2::new(1.25, -0.5), omega: 2.0 }
        );
        assert_eq!((cmds[0].1.kick, cmds[0].1.dribbler), (None, Dribbler::On));
        assert_eq!(cmds[1].1.kick, Some(KickRequest::Flat { speed: 4.0 }));
        assert_eq!(cmds[2].1.kick, Some(KickRequest::Chip { speed: 5.0 }));
        let blue = wire::GrSimCommands { isteamyellow: false, ..commands };
        assert_eq!(grsim_commands_from_wire(&blue).0, Team::Blue);
    }

    #[test]
    fn grsim_replacements_place_robots_in_degrees_and_the_ball() {
        let replacement = wire::GrSimReplacement {
            ball: Some(wire::GrSimBallReplacement {
                x: Some(1.0),
                y: None,
                vx: Some(2.0),
                vy: None,
            }),
            robots: vec![
                wire::GrSimRobotReplacement {
                    x: -1.0,
                    y: 0.5,
                    dir: 90.0,
                    id: 3,
                    yellowteam: false,
                    turnon: None,
                },
                wire::GrSimRobotReplacement {
                    x: 0.0,
                    y: 0.0,
                    dir: 0.0,
                    id: 4,
                    yellowteam: true,
                    turnon: Some(false),
                },
                wire::GrSimRobotReplacement {
                    x: 0.0,
                    y: 0.0,
                    dir: 0.0,
                    id: 99,
                    yellowteam: true,
                    turnon: None,
                },
            ],
        };
        let ball = BallTruth::at_rest(Point2::new(0.0, -0.75));
        let (teleports, refused) = grsim_replacements_from_wire(&replacement, &ball);
        assert_eq!(refused.len(), 1);
        let Teleport::Ball(b) = teleports[0] else { panic!() };
        assert_eq!((b.position, b.velocity), (Point2::new(1.0, -0.75), Vector2::new(2.0, 0.0)));
        let Teleport::Robot { team, id, position, orientation } = teleports[1] else { panic!() };
        assert_eq!((team, id, position), (Team::Blue, 3, Point2::new(-1.0, 0.5)));
        assert!((orientation - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert_eq!(teleports[2], Teleport::RemoveRobot { team: Team::Yellow, id: 4 });
    }

    #[test]
    fn a_grsim_packet_in_upstreams_layout_drives_the_robot_it_names() {
        let mut server = test_server();
        // Blue 1 faces +x (kickoff formation): forward is +x, leftward is +y.
        let start = server.sim.world().robot(Team::Blue, 1).unwrap().position;
        let forward = upstream_wire::GrSimRobot { id: 1, veltangent: 1.0, ..Default::default() };
        let left = upstream_wire::GrSimRobot { id: 2, velnormal: 1.0, ..Default::default() };
        let turn = upstream_wire::GrSimRobot { id: 3, velangular: 2.0, ..Default::default() };
        let bytes = upstream_wire::grsim_packet(0.0, false, &[forward, left, turn]);
        let start2 = server.sim.world().robot(Team::Blue, 2).unwrap().position;
        let heading3 = server.sim.world().robot(Team::Blue, 3).unwrap().orientation;
        for _ in 0..5 {
            server.grsim_packet(&bytes);
            for _ in 0..100 {
                server.sim.step();
            }
        }
        assert_eq!(server.summary.grsim.packets, 5);
        assert_eq!(server.summary.grsim.blue_packets, 5);
        assert_eq!(server.summary.grsim.robot_commands, 15);
        let world = server.sim.world();
        let moved = world.robot(Team::Blue, 1).unwrap().position - start;
        assert!(moved.x > 0.3 && moved.y.abs() < 0.05, "forward: {moved}");
        let moved = world.robot(Team::Blue, 2).unwrap().position - start2;
        assert!(moved.y > 0.3 && moved.x.abs() < 0.05, "leftward: {moved}");
        let turned = world.robot(Team::Blue, 3).unwrap().orientation - heading3;
        assert!(turned > 0.5, "counter-clockwise: {turned}");
        // Yellow's packets go to yellow robots; junk is counted.
        let bytes = upstream_wire::grsim_packet(0.0, true, &[forward]);
        server.grsim_packet(&bytes);
        assert_eq!(server.summary.grsim.yellow_packets, 1);
        server.grsim_packet(&[0xFF; 12]);
        assert_eq!(server.summary.grsim.malformed, 1);
        assert_eq!(server.summary.grsim.refused, 0);
    }

    #[test]
    fn a_grsim_kick_and_replacement_move_the_ball() {
        let mut server = test_server();
        // Ball just in front of blue 2 (facing +x), then a flat kick at 3 m/s.
        let p = server.sim.world().robot(Team::Blue, 2).unwrap().position;
        let replacement = wire::GrSimReplacement {
            ball: Some(wire::GrSimBallReplacement {
                x: Some(p.x + 0.11),
                y: Some(p.y),
                vx: None,
                vy: None,
            }),
            robots: Vec::new(),
        };
        let mut kick = grsim_robot(2);
        (kick.kickspeedx, kick.veltangent) = (3.0, 0.3);
        let packet = wire::GrSimPacket {
            commands: Some(wire::GrSimCommands {
                timestamp: 0.0,
                isteamyellow: false,
                robot_commands: vec![kick],
            }),
            replacement: Some(replacement),
        };
        server.grsim_packet(&packet.encode_to_vec());
        assert_eq!(server.summary.grsim.replacements, 1);
        for _ in 0..300 {
            server.sim.step();
        }
        let ball = server.sim.world().ball();
        assert!(ball.velocity.x > 2.0, "kicked along +x: {}", ball.velocity);
    }

    #[test]
    fn robot_control_replies_decode_with_upstreams_layout() {
        let mut server = test_server();
        let good = upstream_wire::LocalCommand { id: 1, forward: 0.5, ..Default::default() };
        let bad = upstream_wire::LocalCommand { id: 12, forward: 0.5, ..Default::default() };
        let reply = server
            .robot_control(Team::Blue, &upstream_wire::robot_control(&[good, bad]))
            .expect("upstream's RobotControl decodes");
        let (errors, feedback) = upstream_wire::decode_robot_control_response(&reply).unwrap();
        assert_eq!(feedback.iter().map(|f| f.id).collect::<Vec<_>>(), vec![1, 12]);
        assert_eq!(feedback[0].dribbler_ball_contact, Some(false));
        assert_eq!(errors.len(), 1, "{errors:?}");
        assert_eq!(errors[0].code.as_deref(), Some("REFUSED"));
        assert!(errors[0].message.as_deref().is_some_and(|m| m.contains("robot 12")));
    }

    #[test]
    fn a_new_game_event_is_sent_at_once_and_decodes_with_its_type() {
        let listener = UdpSocket::bind("127.0.0.1:0").unwrap();
        listener.set_read_timeout(Some(Duration::from_secs(2))).unwrap();
        let SocketAddr::V4(addr) = listener.local_addr().unwrap() else { unreachable!() };
        let mut server = test_server();
        let mut config = SimConfig::division_b();
        config.referee.grace_period = 0.2;
        server.sim = Simulator::with_teams(config, 7, 6).unwrap();
        server.options.referee = vec![addr];
        server.send_referee(false).unwrap();
        server.send_referee(false).unwrap();
        assert_eq!(server.summary.referee_packets, 1, "nothing new: nothing sent");
        // Blue 4 drives at 2.5 m/s during the stop: a foul after the grace period.
        let fast = SimCommand::velocity(Vector2::new(0.0, 2.5), 0.0);
        server.sim.set_command(Team::Blue, 4, &fast).unwrap();
        while server.sim.referee().event_count == 0 {
            assert!(server.sim.time() < 5.0, "no foul flagged");
            server.sim.step();
        }
        server.send_referee(false).unwrap();
        assert_eq!(server.summary.referee_packets, 2, "the new event went out");
        let mut buf = vec![0u8; MAX_DATAGRAM];
        let mut last = None;
        for _ in 0..2 {
            let (n, _) = listener.recv_from(&mut buf).unwrap();
            last = Some(smallsize_protocol::decode_referee(&buf[..n]).unwrap());
        }
        let r = last.unwrap();
        assert_eq!(r.game_events.len(), 1);
        let e = &r.game_events[0];
        assert_eq!(e.r#type, Some(wire::game_event::Type::BotTooFastInStop as i32));
        assert_eq!(r.blue.foul_counter, Some(1));
    }

    #[test]
    fn server_options_reach_the_referee_and_its_messages() {
        let mut config = SimConfig::division_b();
        config.referee.blue_keeper = 3;
        config.referee.yellow_keeper = 5;
        config.referee.blue_side_first_half = GoalSide::PositiveX;
        let sim = Simulator::with_teams(config, 1, 6).unwrap();
        let r = referee_to_wire(&sim.referee_message()).unwrap();
        assert_eq!((r.blue.goalkeeper, r.yellow.goalkeeper), (3, 5));
        assert_eq!(r.blue_team_on_positive_half, Some(true));
        assert_eq!((r.blue.foul_counter, r.blue.max_allowed_bots), (Some(0), Some(6)));
        let keeper = sim.world().robot(Team::Blue, 0).unwrap().position;
        assert!(keeper.x > 3.0, "blue's formation is on +x: {keeper}");
    }

    #[test]
    fn junk_datagrams_are_counted_and_ignored_by_both_decode_paths() {
        use rand::{RngExt, SeedableRng};
        let mut server = test_server();
        let mut pacing = Pacing {
            clock: MonotonicClock::start(),
            wall_anchor: 0.0,
            sim_anchor: 0.0,
            speed: 1.0,
        };
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(11);
        let good = smallsize_ai::robot_control(&[]).encode_to_vec();
        let mut junk_seen = 0;
        for n in 0..2000 {
            let len = rng.random_range(0..200);
            let mut bytes: Vec<u8> = (0..len).map(|_| rng.random()).collect();
            if n % 3 == 0 {
                bytes.insert(0, 0x0A); // a plausible field-1 length-delimited start
            }
            let ok_robot = decode::<wire::RobotControl>(&bytes).is_ok();
            let ok_sim = decode::<wire::SimulatorCommand>(&bytes).is_ok();
            junk_seen += u64::from(!ok_robot);
            assert_eq!(server.robot_control(Team::Blue, &bytes).is_some(), ok_robot);
            assert_eq!(server.simulator_command(&bytes, &mut pacing).is_some(), ok_sim);
        }
        assert!(junk_seen > 1000, "the junk must mostly be undecodable ({junk_seen})");
        assert_eq!(server.summary.blue.malformed, junk_seen);
        assert!(server.robot_control(Team::Blue, &good).is_some());
        // The simulation still runs after the junk.
        for _ in 0..100 {
            server.sim.step();
        }
        assert!(server.sim.time() > 0.09);
    }

    #[test]
    fn non_finite_and_unknown_robot_commands_are_refused_with_errors() {
        let mut server = test_server();
        let control = wire::RobotControl {
            robot_commands: vec![
                local(1, f32::NAN, 0.0, 0.0),
                local(12, 1.0, 0.0, 0.0), // division B has robots 0…5
                local(2, 0.5, 0.0, 0.0),
            ],
        };
        let reply = server.robot_control(Team::Yellow, &control.encode_to_vec()).unwrap();
        let reply = decode::<wire::RobotControlResponse>(&reply).unwrap();
        assert_eq!(reply.errors.len(), 2, "{:?}", reply.errors);
        assert_eq!(server.summary.yellow.refused, 2);
        assert_eq!(server.summary.yellow.robot_commands, 1);
        // NaN teleports are refused too, and the world stays finite.
        let mut nan = teleport_robot(wire::Team::Blue, 1);
        nan.x = Some(f32::NAN);
        nan.y = Some(0.0);
        let command = wire::SimulatorCommand {
            control: Some(wire::SimulatorControl {
                teleport_ball: None,
                teleport_robot: vec![nan],
                simulation_speed: None,
            }),
            config: None,
        };
        let mut pacing = Pacing {
            clock: MonotonicClock::start(),
            wall_anchor: 0.0,
            sim_anchor: 0.0,
            speed: 1.0,
        };
        let reply = server.simulator_command(&command.encode_to_vec(), &mut pacing).unwrap();
        let reply = decode::<wire::SimulatorResponse>(&reply).unwrap();
        assert_eq!(reply.errors.len(), 1);
        for _ in 0..50 {
            server.sim.step();
        }
        assert!(server.sim.world().robots().all(|r| r.position.x.is_finite()));
    }

    #[test]
    fn a_robot_whose_commands_stop_is_stopped_after_the_timeout() {
        let mut server = test_server();
        let mut order = local(1, 1.0, 0.0, 0.0);
        order.dribbler_speed = Some(0.0);
        let bytes = wire::RobotControl { robot_commands: vec![order] }.encode_to_vec();
        server.robot_control(Team::Blue, &bytes).unwrap();
        assert_eq!(server.summary.blue.robot_commands, 1);
        for _ in 0..150 {
            server.sim.step();
            server.stop_stale();
        }
        assert_eq!(server.summary.blue.stale_stops, 0, "0.15 s is not stale yet");
        let moving = server.sim.world().robot(Team::Blue, 1).unwrap().velocity.norm();
        assert!(moving > 0.5, "the robot drives while commanded ({moving} m/s)");
        for _ in 0..400 {
            server.sim.step();
            server.stop_stale();
        }
        assert_eq!(server.summary.blue.stale_stops, 1, "stopped once, not every step");
        let v = server.sim.world().robot(Team::Blue, 1).unwrap().velocity.norm();
        assert!(v < 0.05, "the robot has stopped ({v} m/s)");
    }
}
