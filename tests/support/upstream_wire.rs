//! The league's wire layouts written out by hand, independent of our `.proto` files:
//! field numbers and wire types of RoboCup-SSL/grSim `src/proto/grSim_Commands.proto` and
//! `grSim_Packet.proto`, and RoboCup-SSL/ssl-simulation-protocol
//! `proto/ssl_simulation_robot_control.proto`, `ssl_simulation_robot_feedback.proto` and
//! `ssl_simulation_error.proto` (the same tables `protocol/tests/upstream_field_tables.rs`
//! pins). Tests encode and decode with these so that a drift of our own files shows.
//! Shared by several test binaries (`#[path]` module); not every one uses every function.
#![allow(dead_code)]

/// One field's value as the protobuf wire format carries it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value<'a> {
    /// Wire type 0.
    Varint(u64),
    /// Wire type 1.
    Fixed64(u64),
    /// Wire type 2.
    Len(&'a [u8]),
    /// Wire type 5.
    Fixed32(u32),
}

fn varint(bytes: &[u8], pos: &mut usize) -> Result<u64, String> {
    let mut v = 0u64;
    for shift in (0..64).step_by(7) {
        let b = *bytes.get(*pos).ok_or("truncated varint")?;
        *pos += 1;
        v |= u64::from(b & 0x7F) << shift;
        if b & 0x80 == 0 {
            return Ok(v);
        }
    }
    Err("varint longer than 10 bytes".into())
}

/// Every field of one message, in wire order.
pub fn fields(bytes: &[u8]) -> Result<Vec<(u32, Value<'_>)>, String> {
    let mut out = Vec::new();
    let mut pos = 0;
    while pos < bytes.len() {
        let key = varint(bytes, &mut pos)?;
        let number = u32::try_from(key >> 3).map_err(|_| "field number too large")?;
        let take = |pos: &mut usize, n: usize| -> Result<&[u8], String> {
            let end = pos.checked_add(n).filter(|&e| e <= bytes.len()).ok_or("truncated")?;
            let s = &bytes[*pos..end];
            *pos = end;
            Ok(s)
        };
        let value = match key & 7 {
            0 => Value::Varint(varint(bytes, &mut pos)?),
            1 => Value::Fixed64(u64::from_le_bytes(take(&mut pos, 8)?.try_into().unwrap())),
            2 => {
                let n = usize::try_from(varint(bytes, &mut pos)?).map_err(|_| "length")?;
                Value::Len(take(&mut pos, n)?)
            }
            5 => Value::Fixed32(u32::from_le_bytes(take(&mut pos, 4)?.try_into().unwrap())),
            t => return Err(format!("field {number}: unsupported wire type {t}")),
        };
        out.push((number, value));
    }
    Ok(out)
}

fn as_f32(what: &str, v: Value) -> Result<f32, String> {
    match v {
        Value::Fixed32(b) => Ok(f32::from_bits(b)),
        other => Err(format!("{what}: expected a float (fixed32), got {other:?}")),
    }
}

fn as_varint(what: &str, v: Value) -> Result<u64, String> {
    match v {
        Value::Varint(x) => Ok(x),
        other => Err(format!("{what}: expected a varint, got {other:?}")),
    }
}

fn as_len<'a>(what: &str, v: Value<'a>) -> Result<&'a [u8], String> {
    match v {
        Value::Len(b) => Ok(b),
        other => Err(format!("{what}: expected length-delimited, got {other:?}")),
    }
}

/// A message writer for the few wire types the layouts need.
#[derive(Default)]
pub struct Writer(pub Vec<u8>);

impl Writer {
    fn key(&mut self, number: u32, wire_type: u8) {
        self.raw_varint((u64::from(number) << 3) | u64::from(wire_type));
    }
    fn raw_varint(&mut self, mut v: u64) {
        while v >= 0x80 {
            self.0.push((v as u8) | 0x80);
            v >>= 7;
        }
        self.0.push(v as u8);
    }
    pub fn varint(&mut self, number: u32, v: u64) -> &mut Self {
        self.key(number, 0);
        self.raw_varint(v);
        self
    }
    pub fn float(&mut self, number: u32, v: f32) -> &mut Self {
        self.key(number, 5);
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    pub fn double(&mut self, number: u32, v: f64) -> &mut Self {
        self.key(number, 1);
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    pub fn message(&mut self, number: u32, bytes: &[u8]) -> &mut Self {
        self.key(number, 2);
        self.raw_varint(bytes.len() as u64);
        self.0.extend_from_slice(bytes);
        self
    }
}

/// One `grSim_Robot_Command` (upstream: id 1, kickspeedx 2, kickspeedz 3, veltangent 4,
/// velnormal 5, velangular 6, spinner 7, wheelsspeed 8, wheel1…wheel4 9…12).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GrSimRobot {
    pub id: u32,
    pub kickspeedx: f32,
    pub kickspeedz: f32,
    pub veltangent: f32,
    pub velnormal: f32,
    pub velangular: f32,
    pub spinner: bool,
}

/// A `grSim_Packet` with `grSim_Commands` (timestamp 1, isteamyellow 2, robot_commands 3)
/// in field 1.
pub fn grsim_packet(timestamp: f64, yellow: bool, robots: &[GrSimRobot]) -> Vec<u8> {
    let mut commands = Writer::default();
    commands.double(1, timestamp).varint(2, u64::from(yellow));
    for r in robots {
        let mut w = Writer::default();
        w.varint(1, u64::from(r.id))
            .float(2, r.kickspeedx)
            .float(3, r.kickspeedz)
            .float(4, r.veltangent)
            .float(5, r.velnormal)
            .float(6, r.velangular)
            .varint(7, u64::from(r.spinner))
            .varint(8, 0);
        commands.message(3, &w.0);
    }
    let mut packet = Writer::default();
    packet.message(1, &commands.0);
    packet.0
}

/// The team (`true`: yellow) and robot commands of a `grSim_Packet`, read with upstream's
/// layout; every required field must be there with its wire type.
pub fn decode_grsim_packet(bytes: &[u8]) -> Result<(bool, Vec<GrSimRobot>), String> {
    let mut yellow = None;
    let mut robots = Vec::new();
    for (n, v) in fields(bytes)? {
        if n != 1 {
            continue;
        }
        for (n, v) in fields(as_len("grSim_Packet.commands", v)?)? {
            match n {
                1 if !matches!(v, Value::Fixed64(_)) => {
                    return Err(format!("grSim_Commands.timestamp: not a double: {v:?}"));
                }
                2 => yellow = Some(as_varint("isteamyellow", v)? != 0),
                3 => robots.push(decode_grsim_robot(as_len("robot_commands", v)?)?),
                _ => {}
            }
        }
    }
    Ok((yellow.ok_or("grSim_Commands.isteamyellow is missing")?, robots))
}

fn decode_grsim_robot(bytes: &[u8]) -> Result<GrSimRobot, String> {
    let mut r = GrSimRobot::default();
    let mut seen = [false; 9];
    for (n, v) in fields(bytes)? {
        match n {
            1 => r.id = as_varint("id", v)? as u32,
            2 => r.kickspeedx = as_f32("kickspeedx", v)?,
            3 => r.kickspeedz = as_f32("kickspeedz", v)?,
            4 => r.veltangent = as_f32("veltangent", v)?,
            5 => r.velnormal = as_f32("velnormal", v)?,
            6 => r.velangular = as_f32("velangular", v)?,
            7 => r.spinner = as_varint("spinner", v)? != 0,
            8 => {
                as_varint("wheelsspeed", v)?;
            }
            9..=12 => {
                as_f32("wheel", v)?;
            }
            _ => {}
        }
        if let Some(s) = seen.get_mut(n as usize) {
            *s = true;
        }
    }
    if let Some(missing) = (1..=8).find(|&n| !seen[n]) {
        return Err(format!("grSim_Robot_Command: required field {missing} is missing"));
    }
    Ok(r)
}

/// One robot's local-velocity command of a `RobotControl` (`RobotCommand`: id 1,
/// move_command 2, kick_speed 3, kick_angle 4, dribbler_speed 5; `RobotMoveCommand`:
/// wheel_velocity 1, local_velocity 2, global_velocity 3; `MoveLocalVelocity`: forward 1,
/// left 2, angular 3).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LocalCommand {
    pub id: u32,
    pub forward: f32,
    pub left: f32,
    pub angular: f32,
    pub kick_speed: Option<f32>,
    pub dribbler_speed: Option<f32>,
}

/// A `RobotControl` (robot_commands 1) of local-velocity commands.
pub fn robot_control(commands: &[LocalCommand]) -> Vec<u8> {
    let mut control = Writer::default();
    for c in commands {
        let mut local = Writer::default();
        local.float(1, c.forward).float(2, c.left).float(3, c.angular);
        let mut mv = Writer::default();
        mv.message(2, &local.0);
        let mut cmd = Writer::default();
        cmd.varint(1, u64::from(c.id)).message(2, &mv.0);
        if let Some(k) = c.kick_speed {
            cmd.float(3, k);
        }
        if let Some(d) = c.dribbler_speed {
            cmd.float(5, d);
        }
        control.message(1, &cmd.0);
    }
    control.0
}

/// The commands of a `RobotControl`, read with upstream's layout; a robot without a
/// local-velocity move is read as standing still.
pub fn decode_robot_control(bytes: &[u8]) -> Result<Vec<LocalCommand>, String> {
    let mut out = Vec::new();
    for (n, v) in fields(bytes)? {
        if n != 1 {
            continue;
        }
        let mut c = LocalCommand::default();
        let mut has_id = false;
        for (n, v) in fields(as_len("RobotControl.robot_commands", v)?)? {
            match n {
                1 => {
                    c.id = as_varint("RobotCommand.id", v)? as u32;
                    has_id = true;
                }
                2 => {
                    for (n, v) in fields(as_len("RobotCommand.move_command", v)?)? {
                        if n == 2 {
                            for (n, v) in fields(as_len("local_velocity", v)?)? {
                                match n {
                                    1 => c.forward = as_f32("forward", v)?,
                                    2 => c.left = as_f32("left", v)?,
                                    3 => c.angular = as_f32("angular", v)?,
                                    _ => {}
                                }
                            }
                        }
                    }
                }
                3 => c.kick_speed = Some(as_f32("kick_speed", v)?),
                4 => {
                    as_f32("kick_angle", v)?;
                }
                5 => c.dribbler_speed = Some(as_f32("dribbler_speed", v)?),
                _ => {}
            }
        }
        if !has_id {
            return Err("RobotCommand.id (required) is missing".into());
        }
        out.push(c);
    }
    Ok(out)
}

/// A `SimulatorError` (code 1, message 2, both strings).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SimulatorError {
    pub code: Option<String>,
    pub message: Option<String>,
}

/// A `RobotFeedback` (id 1 `uint32`, required; dribbler_ball_contact 2 `bool`; custom 3
/// `google.protobuf.Any`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RobotFeedback {
    pub id: u32,
    pub dribbler_ball_contact: Option<bool>,
}

fn text(what: &str, v: Value) -> Result<String, String> {
    String::from_utf8(as_len(what, v)?.to_vec()).map_err(|e| format!("{what}: {e}"))
}

/// A `RobotControlResponse` (errors 1, feedback 2) read with upstream's layout: every
/// field must have upstream's wire type (our old layout sent `RobotFeedback.id` as a
/// message, which other teams could not decode).
pub fn decode_robot_control_response(
    bytes: &[u8],
) -> Result<(Vec<SimulatorError>, Vec<RobotFeedback>), String> {
    let mut errors = Vec::new();
    let mut feedback = Vec::new();
    for (n, v) in fields(bytes)? {
        match n {
            1 => {
                let mut e = SimulatorError::default();
                for (n, v) in fields(as_len("RobotControlResponse.errors", v)?)? {
                    match n {
                        1 => e.code = Some(text("SimulatorError.code", v)?),
                        2 => e.message = Some(text("SimulatorError.message", v)?),
                        _ => {}
                    }
                }
                errors.push(e);
            }
            2 => {
                let mut f = RobotFeedback::default();
                let mut has_id = false;
                for (n, v) in fields(as_len("RobotControlResponse.feedback", v)?)? {
                    match n {
                        1 => {
                            f.id = u32::try_from(as_varint("RobotFeedback.id", v)?)
                                .map_err(|_| "RobotFeedback.id is not a uint32")?;
                            has_id = true;
                        }
                        2 => {
                            f.dribbler_ball_contact =
                                Some(as_varint("RobotFeedback.dribbler_ball_contact", v)? != 0)
                        }
                        3 => {
                            as_len("RobotFeedback.custom", v)?;
                        }
                        _ => {}
                    }
                }
                if !has_id {
                    return Err("RobotFeedback.id (required) is missing".into());
                }
                feedback.push(f);
            }
            _ => {}
        }
    }
    Ok((errors, feedback))
}
