//! The game controller's team connection (ssl-game-controller rcon team protocol: TCP,
//! every message a protobuf prefixed by its varint length), as much of it as a simulator's
//! referee needs: a team registers, then may ask for another keeper (`desired_keeper`) or
//! ping. Signatures are not checked (the connection is not secured). Every request is
//! answered with a `ControllerReply`; anything else a team may send is answered REJECTED.

use std::io::{ErrorKind, Read, Write};
use std::net::{SocketAddr, SocketAddrV4, TcpListener, TcpStream};

use anyhow::{Context, Result};
use prost::Message;
use smallsize_protocol::wire::{self, controller_reply, controller_to_team, team_to_controller};
use smallsize_types::Team;

/// Connections served at once at most; more are closed at once.
const MAX_CONNECTIONS: usize = 8;
/// Bytes buffered per connection at most (a message of the protocol is tens of bytes).
const MAX_BUFFER: usize = 16 << 10;

/// What the team connections did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TeamPortCounts {
    /// Connections accepted.
    pub connections: u64,
    /// Requests answered OK.
    pub accepted: u64,
    /// Requests answered REJECTED (unknown team, bad keeper id, unsupported request,
    /// undecodable bytes).
    pub rejected: u64,
    /// Keeper changes applied.
    pub keeper_changes: u64,
}

struct Connection {
    stream: TcpStream,
    buf: Vec<u8>,
    team: Option<Team>,
}

/// The listening team port and its connections.
pub struct TeamPort {
    listener: TcpListener,
    connections: Vec<Connection>,
    /// Counters.
    pub counts: TeamPortCounts,
}

impl std::fmt::Debug for TeamPort {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TeamPort").field("connections", &self.connections.len()).finish()
    }
}

fn reply(status: controller_reply::StatusCode, reason: Option<String>) -> Vec<u8> {
    wire::ControllerToTeam {
        msg: Some(controller_to_team::Msg::ControllerReply(wire::ControllerReply {
            status_code: Some(status as i32),
            reason,
            next_token: None,
            verification: None,
        })),
    }
    .encode_length_delimited_to_vec()
}

fn team_by_name(name: &str) -> Option<Team> {
    let name = name.trim().to_ascii_lowercase();
    [Team::Blue, Team::Yellow]
        .into_iter()
        .find(|t| name == t.name() || name == format!("smallsize {}", t.name()))
}

impl TeamPort {
    /// Listens on `addr` (port 0: any free port).
    pub fn bind(addr: SocketAddrV4) -> Result<Self> {
        let listener = TcpListener::bind(addr)
            .with_context(|| format!("cannot listen for teams on {addr}"))?;
        listener.set_nonblocking(true)?;
        Ok(Self { listener, connections: Vec::new(), counts: TeamPortCounts::default() })
    }

    /// The address listened on.
    pub fn local_addr(&self) -> Result<SocketAddr> {
        Ok(self.listener.local_addr()?)
    }

    /// Accepts new connections, reads what arrived and answers every complete message;
    /// `set_keeper(team, id)` applies a keeper change (an `Err` is the reason to reject).
    pub fn poll(&mut self, set_keeper: &mut dyn FnMut(Team, u8) -> Result<(), String>) {
        while let Ok((stream, _)) = self.listener.accept() {
            if self.connections.len() >= MAX_CONNECTIONS || stream.set_nonblocking(true).is_err() {
                continue;
            }
            self.counts.connections += 1;
            let mut c = Connection { stream, buf: Vec::new(), team: None };
            // The controller speaks first; without signatures it sends no token.
            let _ = c.stream.write_all(&reply(controller_reply::StatusCode::Ok, None));
            self.connections.push(c);
        }
        let counts = &mut self.counts;
        self.connections.retain_mut(|c| serve(c, counts, set_keeper));
    }
}

/// Reads and answers; `false` when the connection is closed or misbehaves.
fn serve(
    c: &mut Connection,
    counts: &mut TeamPortCounts,
    set_keeper: &mut dyn FnMut(Team, u8) -> Result<(), String>,
) -> bool {
    let mut chunk = [0u8; 1024];
    loop {
        match c.stream.read(&mut chunk) {
            Ok(0) => return false,
            Ok(n) => {
                c.buf.extend_from_slice(&chunk[..n]);
                if c.buf.len() > MAX_BUFFER {
                    return false;
                }
            }
            Err(e) if e.kind() == ErrorKind::WouldBlock => break,
            Err(e) if e.kind() == ErrorKind::Interrupted => {}
            Err(_) => return false,
        }
    }
    loop {
        let mut slice = &c.buf[..];
        let Ok(len) = prost::encoding::decode_varint(&mut slice) else {
            // An incomplete length prefix waits for more bytes; a malformed one ends it.
            return c.buf.len() < 10;
        };
        let prefix = c.buf.len() - slice.len();
        let Some(end) = usize::try_from(len).ok().and_then(|l| prefix.checked_add(l)) else {
            return false;
        };
        if end > MAX_BUFFER {
            return false;
        }
        if c.buf.len() < end {
            return true;
        }
        let message = c.buf[prefix..end].to_vec();
        c.buf.drain(..end);
        let (status, reason) = answer(c, &message, set_keeper, counts);
        match status {
            controller_reply::StatusCode::Ok => counts.accepted += 1,
            _ => counts.rejected += 1,
        }
        if c.stream.write_all(&reply(status, reason)).is_err() {
            return false;
        }
    }
}

fn answer(
    c: &mut Connection,
    message: &[u8],
    set_keeper: &mut dyn FnMut(Team, u8) -> Result<(), String>,
    counts: &mut TeamPortCounts,
) -> (controller_reply::StatusCode, Option<String>) {
    use controller_reply::StatusCode::{Ok as Accepted, Rejected};
    let Some(team) = c.team else {
        let Ok(r) = smallsize_protocol::decode::<wire::TeamRegistration>(message) else {
            return (Rejected, Some("expected a TeamRegistration".into()));
        };
        let by_colour = match r.team.map(wire::Team::try_from) {
            Some(Ok(wire::Team::Blue)) => Some(Team::Blue),
            Some(Ok(wire::Team::Yellow)) => Some(Team::Yellow),
            _ => None,
        };
        return match by_colour.or_else(|| team_by_name(&r.team_name)) {
            Some(t) => {
                c.team = Some(t);
                (Accepted, None)
            }
            None => (Rejected, Some(format!("unknown team `{}`", r.team_name))),
        };
    };
    let Ok(m) = smallsize_protocol::decode::<wire::TeamToController>(message) else {
        return (Rejected, Some("expected a TeamToController".into()));
    };
    match m.msg {
        Some(team_to_controller::Msg::DesiredKeeper(id)) => {
            let Ok(id) = u8::try_from(id) else {
                return (Rejected, Some(format!("keeper id {id} is not 0…15")));
            };
            match set_keeper(team, id) {
                Ok(()) => {
                    counts.keeper_changes += 1;
                    (Accepted, None)
                }
                Err(reason) => (Rejected, Some(reason)),
            }
        }
        Some(team_to_controller::Msg::Ping(_)) => (Accepted, None),
        Some(_) => (Rejected, Some("not supported by this simulator".into())),
        None => (Rejected, Some("empty request".into())),
    }
}
