//! `smallsize play --output grsim` and `--output sim` end to end over loopback against
//! `smallsize sim-server`, with the test in the middle: every command datagram a player
//! sends passes through a relay of the test that reads it with upstream's layout
//! (`tests/support/upstream_wire.rs`, written from RoboCup-SSL/grSim and
//! RoboCup-SSL/ssl-simulation-protocol, not from our `.proto` files), and every reply of the
//! server goes back through it and is read the same way. The test also watches the vision
//! stream, and checks that the robots move the way they were commanded: the velocity seen
//! in vision just after a command points where the command, turned from the robot frame
//! by the robot's heading, points. Neither side counts a decode error.
//!
//! Unicast loopback only; ports are chosen free; every wait is bounded; children are
//! killed when the test fails.
#![allow(clippy::disallowed_methods)] // bounding waits on child processes needs the clock

#[path = "support/children.rs"]
mod children;
#[path = "support/upstream_wire.rs"]
mod upstream_wire;

use std::collections::HashMap;
use std::net::{SocketAddr, UdpSocket};
use std::thread;
use std::time::{Duration, Instant};

use children::{Children, free_ports, spawn, strings, summary, u, wait_exit};
use smallsize_protocol::{decode_referee, decode_wrapper};

/// Server: simulated seconds and speed factor (7 s of wall time).
const SIM_SECONDS: &str = "14";
const SPEED: &str = "2";
/// Wall seconds the players run (they start before the server).
const PLAY_SECONDS: &str = "6";
/// Upper bound on each test's waiting, s.
const DEADLINE_S: u64 = 45;

fn local(port: u16) -> String {
    format!("127.0.0.1:{port}")
}

fn socket(timeout: Option<Duration>) -> UdpSocket {
    let s = UdpSocket::bind("127.0.0.1:0").unwrap();
    match timeout {
        Some(t) => s.set_read_timeout(Some(t)).unwrap(),
        None => s.set_nonblocking(true).unwrap(),
    }
    s
}

/// Which layout a relay reads.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Layout {
    /// `grSim_Packet` to the grSim port; no replies.
    GrSim,
    /// `RobotControl` to a team's port, `RobotControlResponse` back.
    Sim,
}

/// One player → server path through the test.
struct Relay {
    /// The player sends here.
    front: UdpSocket,
    /// The test forwards from here to the server, and the server replies here.
    back: UdpSocket,
    server: SocketAddr,
    player: Option<SocketAddr>,
    layout: Layout,
    /// The team this relay's commands are for (`None`: read from each grSim packet).
    team: Option<bool>,
}

impl Relay {
    fn new(server_port: u16, layout: Layout, yellow: Option<bool>) -> Relay {
        Relay {
            front: socket(None),
            back: socket(None),
            server: local(server_port).parse().unwrap(),
            player: None,
            layout,
            team: yellow,
        }
    }
    fn port(&self) -> u16 {
        self.front.local_addr().unwrap().port()
    }
}

/// One command as the relay read it: sim time (latest vision capture), yellow?, robot,
/// robot-frame forward and leftward speed.
#[derive(Debug, Clone, Copy)]
struct Commanded {
    t: f64,
    yellow: bool,
    id: u32,
    forward: f32,
    left: f32,
}

/// One robot's poses seen in vision: (capture time, x, y, heading), s, m and rad.
type Track = Vec<(f64, f64, f64, f64)>;

/// What the test saw in the middle.
#[derive(Debug, Default)]
struct Observed {
    /// Poses per robot (yellow?, id).
    poses: HashMap<(bool, u32), Track>,
    commands: Vec<Commanded>,
    /// Command datagrams relayed, and those upstream's layout could not read.
    relayed: u64,
    unreadable_commands: Vec<String>,
    /// Replies relayed, those upstream's layout could not read, errors they carried, and
    /// the robot ids their feedback named.
    replies: u64,
    unreadable_replies: Vec<String>,
    reply_errors: u64,
    feedback_ids: Vec<u32>,
    vision_packets: u64,
    bad_vision: u64,
    referee_packets: u64,
    bad_referee: u64,
    /// The last referee message the test decoded.
    last_referee: Option<smallsize_protocol::wire::Referee>,
}

/// Relays and watches until `done` says the players have exited (or the deadline).
fn relay_and_watch(
    relays: &mut [Relay],
    vision: &UdpSocket,
    referee: Option<&UdpSocket>,
    deadline: Instant,
    mut done: impl FnMut() -> bool,
) -> Observed {
    let mut seen = Observed::default();
    let mut buf = vec![0u8; 65_536];
    let mut now_sim = 0.0_f64;
    loop {
        let mut idle = true;
        while let Ok((n, _)) = vision.recv_from(&mut buf) {
            idle = false;
            let Ok(packet) = decode_wrapper(&buf[..n]) else {
                seen.bad_vision += 1;
                continue;
            };
            seen.vision_packets += 1;
            if let Some(d) = packet.detection {
                now_sim = now_sim.max(d.t_capture);
                for (yellow, robots) in [(false, &d.robots_blue), (true, &d.robots_yellow)] {
                    for r in robots {
                        let (Some(id), Some(theta)) = (r.robot_id, r.orientation) else {
                            continue;
                        };
                        let track = seen.poses.entry((yellow, id)).or_default();
                        if track.last().is_none_or(|p| p.0 < d.t_capture) {
                            let (x, y) = (f64::from(r.x) / 1e3, f64::from(r.y) / 1e3);
                            track.push((d.t_capture, x, y, f64::from(theta)));
                        }
                    }
                }
            }
        }
        if let Some(referee) = referee {
            while let Ok((n, _)) = referee.recv_from(&mut buf) {
                idle = false;
                match decode_referee(&buf[..n]) {
                    Ok(r) => {
                        seen.referee_packets += 1;
                        seen.last_referee = Some(r);
                    }
                    Err(_) => seen.bad_referee += 1,
                }
            }
        }
        for relay in relays.iter_mut() {
            while let Ok((n, from)) = relay.front.recv_from(&mut buf) {
                idle = false;
                relay.player = Some(from);
                let bytes = &buf[..n];
                seen.relayed += 1;
                let read = match relay.layout {
                    Layout::GrSim => upstream_wire::decode_grsim_packet(bytes).map(|(y, rs)| {
                        rs.iter().map(|r| (y, r.id, r.veltangent, r.velnormal)).collect::<Vec<_>>()
                    }),
                    Layout::Sim => upstream_wire::decode_robot_control(bytes).map(|cs| {
                        let yellow = relay.team.expect("a sim relay serves one team");
                        cs.iter().map(|c| (yellow, c.id, c.forward, c.left)).collect()
                    }),
                };
                match read {
                    Ok(cmds) => {
                        seen.commands.extend(cmds.into_iter().map(|(yellow, id, forward, left)| {
                            Commanded { t: now_sim, yellow, id, forward, left }
                        }))
                    }
                    Err(e) => seen.unreadable_commands.push(e),
                }
                relay.back.send_to(bytes, relay.server).expect("relay to the server");
            }
            while let Ok((n, _)) = relay.back.recv_from(&mut buf) {
                idle = false;
                seen.replies += 1;
                match upstream_wire::decode_robot_control_response(&buf[..n]) {
                    Ok((errors, feedback)) => {
                        seen.reply_errors += errors.len() as u64;
                        seen.feedback_ids.extend(feedback.iter().map(|f| f.id));
                    }
                    Err(e) => seen.unreadable_replies.push(e),
                }
                if let Some(player) = relay.player {
                    let _ = relay.front.send_to(&buf[..n], player);
                }
            }
        }
        if done() || Instant::now() >= deadline {
            return seen;
        }
        if idle {
            thread::sleep(Duration::from_micros(500));
        }
    }
}

/// The pose of a robot nearest to time `t`, if one within 50 ms.
fn pose_at(track: &[(f64, f64, f64, f64)], t: f64) -> Option<(f64, f64, f64)> {
    let k = track.partition_point(|p| p.0 < t);
    [k.checked_sub(1), Some(k)]
        .into_iter()
        .flatten()
        .filter_map(|i| track.get(i))
        .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
        .filter(|p| (p.0 - t).abs() < 0.05)
        .map(|p| (p.1, p.2, p.3))
}

/// For every command with a clear speed: the cosine between the commanded velocity
/// (robot frame turned to the field by the robot's heading then) and the velocity vision
/// saw over 0.05…0.15 s after it. Returns (cosines of the team, the team's commands).
fn agreement(seen: &Observed, yellow: bool) -> (Vec<f64>, usize) {
    let mut cosines = Vec::new();
    let mut total = 0;
    for c in seen.commands.iter().filter(|c| c.yellow == yellow) {
        total += 1;
        let speed = f64::from(c.forward).hypot(f64::from(c.left));
        let Some(track) = seen.poses.get(&(c.yellow, c.id)) else { continue };
        if speed < 0.4 {
            continue;
        }
        let (Some((_, _, theta)), Some(a), Some(b)) =
            (pose_at(track, c.t), pose_at(track, c.t + 0.05), pose_at(track, c.t + 0.15))
        else {
            continue;
        };
        let (f, l) = (f64::from(c.forward), f64::from(c.left));
        let u = (f * theta.cos() - l * theta.sin(), f * theta.sin() + l * theta.cos());
        let v = ((b.0 - a.0) / 0.1, (b.1 - a.1) / 0.1);
        let vn = v.0.hypot(v.1);
        if vn < 0.2 {
            continue;
        }
        cosines.push((u.0 * v.0 + u.1 * v.1) / (speed * vn));
    }
    (cosines, total)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The checks both tests make on what the relay saw, per team.
fn robots_moved_as_commanded(seen: &Observed, yellow: bool, name: &str) {
    let (cosines, total) = agreement(seen, yellow);
    assert!(total > 1000, "{name}: only {total} robot commands relayed");
    assert!(cosines.len() > 100, "{name}: only {} commands with a clear motion", cosines.len());
    let m = median(cosines.clone());
    let agree = cosines.iter().filter(|&&c| c > 0.7).count() as f64 / cosines.len() as f64;
    eprintln!(
        "{name}: {} moving commands, median cosine {m:.3}, {agree:.2} within 45°",
        cosines.len()
    );
    assert!(m > 0.9, "{name}: robots do not move where commanded (median cosine {m:.3})");
    assert!(agree > 0.7, "{name}: only {agree:.2} of the commands agree within 45°");
    // And they went somewhere: at least three robots travelled 0.3 m.
    let travelled = seen
        .poses
        .iter()
        .filter(|((y, _), track)| {
            *y == yellow
                && track.windows(2).map(|w| (w[1].1 - w[0].1).hypot(w[1].2 - w[0].2)).sum::<f64>()
                    > 0.3
        })
        .count();
    assert!(travelled >= 3, "{name}: only {travelled} robots moved in vision");
}

#[test]
fn play_with_grsim_output_drives_both_teams_through_the_sim_servers_grsim_port() {
    let deadline = Instant::now() + Duration::from_secs(DEADLINE_S);
    let p = free_ports(6);
    let (blue_ctl, yellow_ctl, sim_ctl, grsim_port, blue_vision, yellow_vision) =
        (p[0], p[1], p[2], p[3], p[4], p[5]);
    let vision = socket(None);
    let referee = socket(None);
    let mut relays = [Relay::new(grsim_port, Layout::GrSim, None)];
    let relay = relays[0].port();
    let mut children = Children(Vec::new());
    let mut players = Vec::new();
    for (team, vision_port) in [("blue", blue_vision), ("yellow", yellow_vision)] {
        let args = strings(&[
            "play",
            "--team",
            team,
            "--vision",
            &local(vision_port),
            "--referee",
            "none",
            "--output",
            "grsim",
            "--command-addr",
            &local(relay),
            "--speed",
            SPEED,
            "--duration",
            PLAY_SECONDS,
            "--status-every",
            "0",
        ]);
        players.push(spawn(&mut children, &format!("play {team} (grsim)"), &args));
    }
    for player in &players {
        player.ready.recv_timeout(Duration::from_secs(10)).expect("a player started");
    }
    let server = spawn(
        &mut children,
        "sim-server",
        &strings(&[
            "sim-server",
            "--speed",
            SPEED,
            "--duration",
            SIM_SECONDS,
            "--vision-delay",
            "0",
            "--vision",
            &local(blue_vision),
            "--vision",
            &local(yellow_vision),
            "--vision",
            &local(vision.local_addr().unwrap().port()),
            "--referee",
            &local(referee.local_addr().unwrap().port()),
            "--blue-port",
            &blue_ctl.to_string(),
            "--yellow-port",
            &yellow_ctl.to_string(),
            "--control-port",
            &sim_ctl.to_string(),
            "--grsim-port",
            &grsim_port.to_string(),
        ]),
    );
    server.ready.recv_timeout(Duration::from_secs(10)).expect("the server started");
    let seen = relay_and_watch(&mut relays, &vision, Some(&referee), deadline, || {
        !children.running(0) && !children.running(1)
    });
    let names: Vec<String> = children.0.iter().map(|(n, _)| n.clone()).collect();
    let outputs: Vec<String> =
        (0..3).map(|i| wait_exit(&mut children.0[i].1, &names[i], deadline)).collect();
    let server_stderr = server.lines.join().unwrap();
    drop(players);
    let (blue, yellow, sim) =
        (summary(&outputs[0], "blue"), summary(&outputs[1], "yellow"), summary(&outputs[2], "sim"));
    eprintln!("sim-server: {sim}\nblue: {blue}\nyellow: {yellow}");
    assert!(server_stderr.iter().any(|l| l.contains("grSim commands")), "{server_stderr:?}");

    // Every packet the players sent reads with grSim's own layout, and reached the server.
    assert!(seen.unreadable_commands.is_empty(), "{:?}", &seen.unreadable_commands[..1]);
    assert_eq!(seen.relayed, u(&sim, &["grsim", "packets"]), "relayed = decoded by the server");
    for (team, player) in [("blue", &blue), ("yellow", &yellow)] {
        let packets = u(&sim, &["grsim", &format!("{team}_packets")]);
        assert!(packets > 200, "{team}: {packets} grSim packets");
        assert!(packets <= u(player, &["commands_sent"]));
        assert_eq!(u(player, &["bad_vision"]), 0, "{team}: vision decode errors");
        assert_eq!(u(player, &["bad_referee"]), 0);
        assert!(u(&sim, &[team, "robots_moved"]) >= 3, "{team}: robots did not move: {sim}");
    }
    assert!(u(&sim, &["grsim", "robot_commands"]) >= 5 * u(&sim, &["grsim", "packets"]) / 2);
    assert_eq!(u(&sim, &["grsim", "malformed"]), 0, "server: grSim decode errors");
    assert_eq!(u(&sim, &["grsim", "refused"]), 0, "server: grSim commands refused");
    // The robots went where they were told.
    robots_moved_as_commanded(&seen, false, "blue (grsim)");
    robots_moved_as_commanded(&seen, true, "yellow (grsim)");
    // The test's own reading of the server's streams: nothing undecodable.
    assert_eq!((seen.bad_vision, seen.bad_referee), (0, 0));
    assert!(seen.vision_packets > 500 && seen.referee_packets > 50);
}

#[test]
fn play_with_sim_output_on_chosen_sides_and_keepers_gets_replies_in_upstreams_layout() {
    let deadline = Instant::now() + Duration::from_secs(DEADLINE_S);
    let p = free_ports(7);
    let (blue_ctl, yellow_ctl, sim_ctl) = (p[0], p[1], p[2]);
    let (blue_vision, blue_ref, yellow_vision, yellow_ref) = (p[3], p[4], p[5], p[6]);
    let vision = socket(None);
    let referee = socket(None);
    let mut relays = [
        Relay::new(blue_ctl, Layout::Sim, Some(false)),
        Relay::new(yellow_ctl, Layout::Sim, Some(true)),
    ];
    let mut children = Children(Vec::new());
    let mut players = Vec::new();
    for (team, vision_port, referee_port, relay) in [
        ("blue", blue_vision, blue_ref, relays[0].port()),
        ("yellow", yellow_vision, yellow_ref, relays[1].port()),
    ] {
        let args = strings(&[
            "play",
            "--team",
            team,
            "--vision",
            &local(vision_port),
            "--referee",
            &local(referee_port),
            "--output",
            "sim",
            "--command-addr",
            &local(relay),
            "--speed",
            SPEED,
            "--duration",
            PLAY_SECONDS,
            "--status-every",
            "0",
        ]);
        players.push(spawn(&mut children, &format!("play {team} (sim)"), &args));
    }
    for player in &players {
        player.ready.recv_timeout(Duration::from_secs(10)).expect("a player started");
    }
    let server = spawn(
        &mut children,
        "sim-server",
        &strings(&[
            "sim-server",
            "--speed",
            SPEED,
            "--duration",
            SIM_SECONDS,
            "--vision-delay",
            "0",
            "--blue-side",
            "positive",
            "--blue-keeper",
            "2",
            "--yellow-keeper",
            "4",
            "--vision",
            &local(blue_vision),
            "--vision",
            &local(yellow_vision),
            "--vision",
            &local(vision.local_addr().unwrap().port()),
            "--referee",
            &local(blue_ref),
            "--referee",
            &local(yellow_ref),
            "--referee",
            &local(referee.local_addr().unwrap().port()),
            "--blue-port",
            &blue_ctl.to_string(),
            "--yellow-port",
            &yellow_ctl.to_string(),
            "--control-port",
            &sim_ctl.to_string(),
        ]),
    );
    server.ready.recv_timeout(Duration::from_secs(10)).expect("the server started");
    let seen = relay_and_watch(&mut relays, &vision, Some(&referee), deadline, || {
        !children.running(0) && !children.running(1)
    });
    let names: Vec<String> = children.0.iter().map(|(n, _)| n.clone()).collect();
    let outputs: Vec<String> =
        (0..3).map(|i| wait_exit(&mut children.0[i].1, &names[i], deadline)).collect();
    drop((players, server.lines.join()));
    let (blue, yellow, sim) =
        (summary(&outputs[0], "blue"), summary(&outputs[1], "yellow"), summary(&outputs[2], "sim"));
    eprintln!("sim-server: {sim}\nblue: {blue}\nyellow: {yellow}");

    // Commands: upstream's layout reads every one; the server decoded and applied them.
    assert!(seen.unreadable_commands.is_empty(), "{:?}", &seen.unreadable_commands[..1]);
    let packets = u(&sim, &["blue", "packets"]) + u(&sim, &["yellow", "packets"]);
    assert_eq!(seen.relayed, packets, "relayed = decoded by the server");
    // Replies: upstream's layout reads every one, with no error and feedback per robot.
    assert!(seen.unreadable_replies.is_empty(), "{:?}", &seen.unreadable_replies[..1]);
    assert_eq!(seen.replies, packets, "one reply per command packet");
    assert_eq!(seen.reply_errors, 0);
    assert!(seen.feedback_ids.len() as u64 >= 5 * packets, "feedback for each robot");
    assert!(seen.feedback_ids.iter().all(|&id| id < 6), "division B ids");
    for (team, player) in [("blue", &blue), ("yellow", &yellow)] {
        assert!(u(&sim, &[team, "packets"]) > 200, "{team}: {sim}");
        assert_eq!(u(&sim, &[team, "malformed"]), 0, "server: {team} decode errors");
        assert_eq!(u(&sim, &[team, "refused"]), 0, "server: {team} commands refused");
        assert_eq!(u(player, &["bad_vision"]), 0, "{team}: vision decode errors");
        assert_eq!(u(player, &["bad_referee"]), 0, "{team}: referee decode errors");
        assert!(u(player, &["referee_packets"]) > 50, "{team}: {player}");
        assert!(u(player, &["responses"]) > 200, "{team}: replies reached the player");
        assert_eq!(u(player, &["response_errors"]), 0);
    }
    robots_moved_as_commanded(&seen, false, "blue (sim)");
    robots_moved_as_commanded(&seen, true, "yellow (sim)");

    // Sides and keepers reached the players: each keeper stands in front of the goal of
    // its team's side (blue defends +x).
    let last_x = |yellow: bool, id: u32| seen.poses[&(yellow, id)].last().unwrap().1;
    assert!(last_x(false, 2) > 3.4, "the blue keeper (2) defends +x: x = {}", last_x(false, 2));
    assert!(last_x(true, 4) < -3.4, "the yellow keeper (4) defends −x: x = {}", last_x(true, 4));
    let r = seen.last_referee.as_ref().expect("referee messages");
    assert_eq!(r.blue_team_on_positive_half, Some(true));
    assert_eq!((r.blue.goalkeeper, r.yellow.goalkeeper), (2, 4));
    assert!(r.blue.foul_counter.is_some() && r.yellow.max_allowed_bots.is_some());
    assert_eq!((seen.bad_vision, seen.bad_referee), (0, 0));
}

#[test]
fn the_hand_written_layouts_agree_with_themselves() {
    use upstream_wire::*;
    let robots = [GrSimRobot { id: 3, veltangent: 1.0, velnormal: -0.5, ..Default::default() }];
    let bytes = grsim_packet(1.5, true, &robots);
    assert_eq!(decode_grsim_packet(&bytes).unwrap(), (true, robots.to_vec()));
    let cmds =
        [LocalCommand { id: 2, forward: 0.5, left: 0.25, angular: -1.0, ..Default::default() }];
    assert_eq!(decode_robot_control(&robot_control(&cmds)).unwrap(), cmds.to_vec());
    // RobotFeedback.id as a message (our old, wrong layout) is refused.
    let mut id = Writer::default();
    id.varint(1, 3);
    let mut feedback = Writer::default();
    feedback.message(1, &id.0);
    let mut wrong = Writer::default();
    wrong.message(2, &feedback.0);
    assert!(decode_robot_control_response(&wrong.0).is_err());
    // Our own grSim encoder writes grSim's layout (forward is field 4, not 5).
    use smallsize_ai::Order;
    let order = Order {
        id: 1,
        velocity: smallsize_types::BodyVelocity {
            linear: nalgebra::Vector2::new(1.0, 0.25),
            angular: -0.5,
        },
        kick: smallsize_strategy::KickIntent::None,
        dribbler: true,
    };
    let ours = prost::Message::encode_to_vec(&smallsize_ai::grsim_packet(
        smallsize_types::Team::Blue,
        0.0,
        &[order],
    ));
    let (yellow, read) = decode_grsim_packet(&ours).unwrap();
    assert!(!yellow);
    assert_eq!((read[0].veltangent, read[0].velnormal, read[0].velangular), (1.0, 0.25, -0.5));
    assert!(read[0].spinner);
}

/// One varint-delimited message of the game controller's team protocol, read with
/// upstream's field numbers (ssl-game-controller `proto/rcon/ssl_gc_rcon.proto`):
/// `ControllerToTeam.controller_reply` = 1, `ControllerReply.status_code` = 1 (OK = 1,
/// REJECTED = 2).
fn read_reply(stream: &mut std::net::TcpStream) -> u64 {
    use std::io::Read;
    let mut byte = [0u8; 1];
    let (mut len, mut shift) = (0usize, 0);
    loop {
        stream.read_exact(&mut byte).expect("a reply");
        len |= usize::from(byte[0] & 0x7f) << shift;
        shift += 7;
        if byte[0] & 0x80 == 0 {
            break;
        }
    }
    let mut msg = vec![0u8; len];
    stream.read_exact(&mut msg).expect("the whole reply");
    // 0x0a = field 1, length-delimited: the ControllerReply; inside, 0x08 = status_code.
    assert_eq!(msg.first(), Some(&0x0a), "a controller_reply: {msg:?}");
    let inner = &msg[2..];
    assert_eq!(inner.first(), Some(&0x08), "a status code: {msg:?}");
    u64::from(inner[1])
}

/// `TeamRegistration { team_name = 1, team = 3 }` and `TeamToController { desired_keeper
/// = 2 }`, written byte by byte from upstream's field numbers, each with its varint length.
fn delimited(body: &[u8]) -> Vec<u8> {
    let mut out = vec![u8::try_from(body.len()).unwrap()];
    out.extend_from_slice(body);
    out
}

#[test]
fn a_team_changes_its_keeper_through_the_game_controllers_team_port() {
    use std::io::Write;
    let deadline = Instant::now() + Duration::from_secs(DEADLINE_S);
    let p = free_ports(5);
    let team_port = {
        let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        l.local_addr().unwrap().port()
    };
    let referee = socket(Some(Duration::from_millis(200)));
    let mut children = Children(Vec::new());
    let server = spawn(
        &mut children,
        "sim-server",
        &strings(&[
            "sim-server",
            "--speed",
            "1",
            "--duration",
            "20",
            "--vision",
            &local(p[0]),
            "--referee",
            &local(referee.local_addr().unwrap().port()),
            "--bind",
            "127.0.0.1",
            "--blue-port",
            &p[1].to_string(),
            "--yellow-port",
            &p[2].to_string(),
            "--control-port",
            &p[3].to_string(),
            "--team-port",
            &team_port.to_string(),
        ]),
    );
    server.ready.recv_timeout(Duration::from_secs(20)).expect("sim-server starts");
    let mut stream = loop {
        match std::net::TcpStream::connect(("127.0.0.1", team_port)) {
            Ok(s) => break s,
            Err(_) if Instant::now() < deadline => thread::sleep(Duration::from_millis(50)),
            Err(e) => panic!("cannot connect to the team port: {e}"),
        }
    };
    stream.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    assert_eq!(read_reply(&mut stream), 1, "the controller's greeting");
    // TeamRegistration: team_name "blue" (1), team = BLUE (3 = 2).
    let registration = [0x0a, 4, b'b', b'l', b'u', b'e', 0x18, 2];
    stream.write_all(&delimited(&registration)).unwrap();
    assert_eq!(read_reply(&mut stream), 1, "registration accepted");
    // TeamToController.desired_keeper (2) = 3, then an impossible 40.
    stream.write_all(&delimited(&[0x10, 3])).unwrap();
    assert_eq!(read_reply(&mut stream), 1, "keeper 3 accepted");
    stream.write_all(&delimited(&[0x10, 40])).unwrap();
    assert_eq!(read_reply(&mut stream), 2, "keeper 40 rejected");
    // The referee now names robot 3 as blue's keeper.
    let mut buf = vec![0u8; 65536];
    let keeper = loop {
        assert!(Instant::now() < deadline, "no referee message names the new keeper");
        let Ok(n) = referee.recv(&mut buf) else { continue };
        if let Ok(r) = decode_referee(&buf[..n])
            && r.blue.goalkeeper == 3
        {
            break r.blue.goalkeeper;
        }
    };
    assert_eq!(keeper, 3);
    drop(stream);
    let _ = children.0[0].1.kill();
}
