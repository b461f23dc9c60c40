//! The radio packets (thesis §2.2, figs. 2.2–2.3) and the link budget.
//!
//! **Command frame** (host → robots, 60 Hz), 31 bytes:
//!
//! | byte | content |
//! |---|---|
//! | 0 | start byte [`START_BYTE`] `0xFF` |
//! | 1 + 5·n … 4 + 5·n | wheel speeds 1…4 of robot slot `n` (0…5), excess-127 |
//! | 5 + 5·n | kick/dribble byte of robot slot `n` |
//!
//! A wheel speed `s ∈ −127…127` (command units, ±127 = full scale) travels as `s + 127`
//! (0…254), so `0xFF` never appears in a payload and a receiver resynchronises on it.
//! The kick/dribble byte is `0 D K K P P P P`: bit 7 reserved (0), bit 6 dribbler on,
//! bits 5–4 kick kind (00 none, 01 flat, 10 chip, 11 reserved), bits 3–0 kick power
//! 0…15 (0 unless a kick is requested).
//!
//! **Telemetry** (robot → host, 1 Hz), 7 bytes: start byte [`TELEMETRY_START_BYTE`]
//! `0xA5`, robot ID (0…15), battery voltage as u16 little-endian in 10 mV, kicker-capacitor
//! voltage as u16 little-endian in 100 mV, then a CRC-8 (polynomial 0x07, initial 0) over
//! bytes 0…5.
//!
//! Decoders take any byte slice and return a typed [`BoardError`]; they never panic.

use crate::description::Radio;
use crate::error::BoardError;

/// Bytes per robot in a radio frame: four wheel speeds and a kick/dribble byte.
pub const BYTES_PER_ROBOT: usize = 5;
/// Robot slots in a command frame (thesis: 6 robots per team).
pub const ROBOTS_PER_FRAME: usize = 6;
/// Length of the thesis's command frame, bytes (31).
pub const FRAME_LEN: usize = radio_frame_len(ROBOTS_PER_FRAME);
/// Command frame start byte.
pub const START_BYTE: u8 = 0xFF;
/// Telemetry packet length, bytes.
pub const TELEMETRY_LEN: usize = 7;
/// Telemetry start byte.
pub const TELEMETRY_START_BYTE: u8 = 0xA5;
/// Battery voltage resolution of the telemetry, V per count.
pub const BATTERY_LSB_V: f64 = 0.01;
/// Capacitor voltage resolution of the telemetry, V per count.
pub const CAPACITOR_LSB_V: f64 = 0.1;
/// Largest robot ID (four switches).
pub const MAX_ROBOT_ID: u8 = 15;

/// Length of a radio frame for `robots` robots: a start byte then 5 bytes per robot.
pub const fn radio_frame_len(robots: usize) -> usize {
    1 + BYTES_PER_ROBOT * robots
}

/// One wheel's speed command, −127…127 command units (±127 = full scale; positive = the
/// wheel's forward direction as the firmware defines it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct WheelCommand(i8);

impl WheelCommand {
    /// Full-scale magnitude, command units.
    pub const FULL_SCALE: i8 = 127;

    /// A command of `units` (−127…127).
    ///
    /// # Errors
    /// [`BoardError::OutOfRange`] for −128.
    pub fn new(units: i8) -> Result<Self, BoardError> {
        if units == i8::MIN {
            Err(BoardError::OutOfRange {
                field: "wheel_units",
                value: -128.0,
                min: -127.0,
                max: 127.0,
            })
        } else {
            Ok(Self(units))
        }
    }

    /// The command for wheel speed `speed_rad_per_s` (rad/s) when ±127 means
    /// `full_scale_rad_per_s`: rounded to the nearest unit, saturated at ±127.
    ///
    /// # Errors
    /// [`BoardError::InvalidParameter`] for a non-finite speed or a full scale that is not
    /// finite and positive.
    pub fn from_rad_per_s(
        speed_rad_per_s: f64,
        full_scale_rad_per_s: f64,
    ) -> Result<Self, BoardError> {
        if !speed_rad_per_s.is_finite() {
            return Err(BoardError::InvalidParameter {
                field: "speed_rad_per_s",
                value: speed_rad_per_s,
                reason: "must be finite",
            });
        }
        if !(full_scale_rad_per_s.is_finite() && full_scale_rad_per_s > 0.0) {
            return Err(BoardError::InvalidParameter {
                field: "full_scale_rad_per_s",
                value: full_scale_rad_per_s,
                reason: "must be finite and > 0",
            });
        }
        let units =
            libm::round(speed_rad_per_s / full_scale_rad_per_s * 127.0).clamp(-127.0, 127.0);
        // In −127…127 after the clamp, so the cast is exact.
        Ok(Self(units as i8))
    }

    /// The command, −127…127 units.
    pub fn units(self) -> i8 {
        self.0
    }

    /// The commanded speed, rad/s, for a given full scale.
    pub fn to_rad_per_s(self, full_scale_rad_per_s: f64) -> f64 {
        f64::from(self.0) / 127.0 * full_scale_rad_per_s
    }

    fn to_wire(self) -> u8 {
        // s + 127 ∈ 0…254
        (i16::from(self.0) + 127) as u8
    }

    fn from_wire(byte: u8, index: usize) -> Result<Self, BoardError> {
        if byte == START_BYTE {
            return Err(BoardError::ReservedValue {
                index,
                value: byte,
                reason: "start byte inside a wheel speed",
            });
        }
        Ok(Self((i16::from(byte) - 127) as i8))
    }
}

/// Which kicker fires.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum KickKind {
    /// No kick.
    #[default]
    None,
    /// Flat kick.
    Flat,
    /// Chip kick.
    Chip,
}

/// A kick request: kind and power level 0…15 (power is 0 when the kind is `None`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct KickCommand {
    kind: KickKind,
    power: u8,
}

impl KickCommand {
    /// Largest power level.
    pub const MAX_POWER: u8 = 15;

    /// No kick.
    pub const NONE: Self = Self { kind: KickKind::None, power: 0 };

    /// A kick of `kind` at `power` (0…15).
    ///
    /// # Errors
    /// [`BoardError::OutOfRange`] for power above 15, or a non-zero power without a kick.
    pub fn new(kind: KickKind, power: u8) -> Result<Self, BoardError> {
        let max = if kind == KickKind::None { 0 } else { Self::MAX_POWER };
        if power > max {
            return Err(BoardError::OutOfRange {
                field: "kick_power",
                value: f64::from(power),
                min: 0.0,
                max: f64::from(max),
            });
        }
        Ok(Self { kind, power })
    }

    /// The kick kind.
    pub fn kind(self) -> KickKind {
        self.kind
    }

    /// The power level, 0…15.
    pub fn power(self) -> u8 {
        self.power
    }
}

/// One robot's slot in the command frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RadioCommand {
    /// Wheel speeds, wheels 1…4 in the order of the kinematics crate.
    pub wheels: [WheelCommand; 4],
    /// Kick request.
    pub kick: KickCommand,
    /// Dribbler on.
    pub dribble: bool,
}

impl RadioCommand {
    fn kick_byte(&self) -> u8 {
        let kind = match self.kick.kind {
            KickKind::None => 0u8,
            KickKind::Flat => 1,
            KickKind::Chip => 2,
        };
        (u8::from(self.dribble) << 6) | (kind << 4) | (self.kick.power & 0x0F)
    }

    fn from_kick_byte(byte: u8, index: usize) -> Result<(KickCommand, bool), BoardError> {
        if byte & 0x80 != 0 {
            return Err(BoardError::ReservedValue {
                index,
                value: byte,
                reason: "bit 7 of the kick byte is reserved",
            });
        }
        let kind = match (byte >> 4) & 0x03 {
            0 => KickKind::None,
            1 => KickKind::Flat,
            2 => KickKind::Chip,
            _ => {
                return Err(BoardError::ReservedValue {
                    index,
                    value: byte,
                    reason: "kick kind 3 is reserved",
                });
            }
        };
        let power = byte & 0x0F;
        if kind == KickKind::None && power != 0 {
            return Err(BoardError::ReservedValue {
                index,
                value: byte,
                reason: "kick power without a kick",
            });
        }
        Ok((KickCommand { kind, power }, byte & 0x40 != 0))
    }
}

/// The 31-byte command frame for six robot slots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RadioFrame {
    /// Slots 0…5; a robot reads the slot of its ID.
    pub robots: [RadioCommand; ROBOTS_PER_FRAME],
}

impl RadioFrame {
    /// The frame's bytes.
    pub fn encode(&self) -> [u8; FRAME_LEN] {
        let mut out = [0u8; FRAME_LEN];
        out[0] = START_BYTE;
        for (n, robot) in self.robots.iter().enumerate() {
            let base = 1 + BYTES_PER_ROBOT * n;
            for (w, wheel) in robot.wheels.iter().enumerate() {
                out[base + w] = wheel.to_wire();
            }
            out[base + 4] = robot.kick_byte();
        }
        out
    }

    /// Decodes a frame from exactly [`FRAME_LEN`] bytes.
    ///
    /// # Errors
    /// [`BoardError::WrongLength`], [`BoardError::BadStartByte`] or
    /// [`BoardError::ReservedValue`].
    pub fn decode(bytes: &[u8]) -> Result<Self, BoardError> {
        if bytes.len() != FRAME_LEN {
            return Err(BoardError::WrongLength { expected: FRAME_LEN, actual: bytes.len() });
        }
        if bytes[0] != START_BYTE {
            return Err(BoardError::BadStartByte { expected: START_BYTE, actual: bytes[0] });
        }
        let mut frame = Self::default();
        for (n, robot) in frame.robots.iter_mut().enumerate() {
            let base = 1 + BYTES_PER_ROBOT * n;
            for w in 0..4 {
                robot.wheels[w] = WheelCommand::from_wire(bytes[base + w], base + w)?;
            }
            let (kick, dribble) = RadioCommand::from_kick_byte(bytes[base + 4], base + 4)?;
            robot.kick = kick;
            robot.dribble = dribble;
        }
        Ok(frame)
    }
}

/// Reassembles command frames from a byte stream (a UART), resynchronising on the start
/// byte. Allocation-free; the caller owns it and feeds bytes as they arrive.
#[derive(Debug, Clone)]
pub struct FrameReceiver {
    buf: [u8; FRAME_LEN],
    len: usize,
    dropped: u32,
}

impl Default for FrameReceiver {
    fn default() -> Self {
        Self::new()
    }
}

impl FrameReceiver {
    /// A receiver waiting for a start byte.
    pub const fn new() -> Self {
        Self { buf: [0; FRAME_LEN], len: 0, dropped: 0 }
    }

    /// Feeds one byte; returns a decoded frame (or its error) when 31 bytes since a start
    /// byte have arrived.
    pub fn push(&mut self, byte: u8) -> Option<Result<RadioFrame, BoardError>> {
        if byte == START_BYTE {
            if self.len > 0 {
                self.dropped = self.dropped.saturating_add(1);
            }
            self.buf[0] = byte;
            self.len = 1;
            return None;
        }
        if self.len == 0 {
            return None;
        }
        self.buf[self.len] = byte;
        self.len += 1;
        if self.len == FRAME_LEN {
            self.len = 0;
            return Some(RadioFrame::decode(&self.buf));
        }
        None
    }

    /// Partial frames abandoned because a start byte arrived early.
    pub fn dropped(&self) -> u32 {
        self.dropped
    }
}

/// CRC-8, polynomial x⁸ + x² + x + 1 (0x07), initial value 0, no reflection.
pub fn crc8(bytes: &[u8]) -> u8 {
    let mut crc = 0u8;
    for &b in bytes {
        crc ^= b;
        for _ in 0..8 {
            crc = if crc & 0x80 != 0 { (crc << 1) ^ 0x07 } else { crc << 1 };
        }
    }
    crc
}

/// The 1 Hz telemetry a robot sends: its ID, battery and kicker-capacitor voltage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Telemetry {
    /// Robot ID, 0…15.
    pub robot_id: u8,
    /// Battery voltage, V (0…655.35, 10 mV steps on the wire).
    pub battery_voltage_v: f64,
    /// Kicker capacitor voltage, V (0…6553.5, 0.1 V steps on the wire).
    pub capacitor_voltage_v: f64,
}

fn to_counts(field: &'static str, value: f64, lsb: f64) -> Result<u16, BoardError> {
    let max = f64::from(u16::MAX) * lsb;
    let counts = libm::round(value / lsb);
    if !(value.is_finite() && (0.0..=f64::from(u16::MAX)).contains(&counts)) {
        return Err(BoardError::OutOfRange { field, value, min: 0.0, max });
    }
    // In 0…65535 after the check, so the cast is exact.
    Ok(counts as u16)
}

impl Telemetry {
    /// The packet's bytes; voltages are rounded to the nearest step.
    ///
    /// # Errors
    /// [`BoardError::OutOfRange`] for an ID above 15 or a voltage that is negative,
    /// non-finite or too large for its field.
    pub fn encode(&self) -> Result<[u8; TELEMETRY_LEN], BoardError> {
        if self.robot_id > MAX_ROBOT_ID {
            return Err(BoardError::OutOfRange {
                field: "robot_id",
                value: f64::from(self.robot_id),
                min: 0.0,
                max: f64::from(MAX_ROBOT_ID),
            });
        }
        let b =
            to_counts("battery_voltage_v", self.battery_voltage_v, BATTERY_LSB_V)?.to_le_bytes();
        let c = to_counts("capacitor_voltage_v", self.capacitor_voltage_v, CAPACITOR_LSB_V)?
            .to_le_bytes();
        let mut out = [TELEMETRY_START_BYTE, self.robot_id, b[0], b[1], c[0], c[1], 0];
        out[6] = crc8(&out[..6]);
        Ok(out)
    }

    /// Decodes a packet from exactly [`TELEMETRY_LEN`] bytes.
    ///
    /// # Errors
    /// [`BoardError::WrongLength`], [`BoardError::BadStartByte`],
    /// [`BoardError::BadChecksum`] or [`BoardError::ReservedValue`] (ID above 15).
    pub fn decode(bytes: &[u8]) -> Result<Self, BoardError> {
        if bytes.len() != TELEMETRY_LEN {
            return Err(BoardError::WrongLength { expected: TELEMETRY_LEN, actual: bytes.len() });
        }
        if bytes[0] != TELEMETRY_START_BYTE {
            return Err(BoardError::BadStartByte {
                expected: TELEMETRY_START_BYTE,
                actual: bytes[0],
            });
        }
        let computed = crc8(&bytes[..6]);
        if computed != bytes[6] {
            return Err(BoardError::BadChecksum { computed, received: bytes[6] });
        }
        if bytes[1] > MAX_ROBOT_ID {
            return Err(BoardError::ReservedValue {
                index: 1,
                value: bytes[1],
                reason: "robot ID above 15",
            });
        }
        Ok(Self {
            robot_id: bytes[1],
            battery_voltage_v: f64::from(u16::from_le_bytes([bytes[2], bytes[3]])) * BATTERY_LSB_V,
            capacitor_voltage_v: f64::from(u16::from_le_bytes([bytes[4], bytes[5]]))
                * CAPACITOR_LSB_V,
        })
    }
}

/// Payload bit rate of the command frames, bit/s: `len·8·rate` (thesis: 31·8·60 = 14 880).
pub fn command_bit_rate_bps(radio: &Radio) -> f64 {
    radio_frame_len(radio.robots as usize) as f64 * 8.0 * radio.frame_rate_hz
}

/// Air time of one 802.15.4 packet carrying `payload_bytes`, s: bits over the RF rate plus
/// the idle time (inter-frame space, back-off, CCA).
pub fn packet_air_time_s(radio: &Radio, payload_bytes: usize) -> f64 {
    (payload_bytes as f64 + f64::from(radio.packet_overhead_bytes)) * 8.0 / radio.rf_bit_rate_bps
        + radio.packet_idle_time_s
}

/// Fraction of the channel's time used by command frames and all robots' telemetry.
pub fn rf_utilisation(radio: &Radio) -> f64 {
    let frames =
        packet_air_time_s(radio, radio_frame_len(radio.robots as usize)) * radio.frame_rate_hz;
    let telemetry =
        packet_air_time_s(radio, TELEMETRY_LEN) * radio.telemetry_rate_hz * f64::from(radio.robots);
    frames + telemetry
}

/// Fraction of the UART's time used by the command frames.
pub fn uart_utilisation(radio: &Radio) -> f64 {
    radio_frame_len(radio.robots as usize) as f64
        * f64::from(radio.uart_bits_per_byte)
        * radio.frame_rate_hz
        / radio.uart_baud
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thesis_frame_is_31_bytes_and_14880_bits_per_second() {
        assert_eq!(FRAME_LEN, 31);
        assert_eq!(command_bit_rate_bps(&Radio::default()), 14_880.0);
    }

    #[test]
    fn crc8_check_value() {
        // The standard check value of CRC-8 (poly 0x07, init 0) over "123456789".
        assert_eq!(crc8(b"123456789"), 0xF4);
    }

    #[test]
    fn wheel_wire_extremes() {
        assert_eq!(WheelCommand::new(-127).unwrap().to_wire(), 0);
        assert_eq!(WheelCommand::new(127).unwrap().to_wire(), 254);
        assert!(WheelCommand::new(-128).is_err());
        assert_eq!(WheelCommand::from_rad_per_s(1.0e9, 10.0).unwrap().units(), 127);
    }

    #[test]
    fn kick_byte_layout() {
        let r = RadioCommand {
            wheels: [WheelCommand::default(); 4],
            kick: KickCommand::new(KickKind::Chip, 9).unwrap(),
            dribble: true,
        };
        assert_eq!(r.kick_byte(), 0b0110_1001);
        assert!(KickCommand::new(KickKind::None, 1).is_err());
        assert!(KickCommand::new(KickKind::Flat, 16).is_err());
    }

    #[test]
    fn receiver_resynchronises() {
        let frame = RadioFrame::default().encode();
        let mut rx = FrameReceiver::new();
        // Garbage, a truncated frame, then a whole one.
        let mut got = None;
        for &b in [1u8, 2, 3].iter().chain(&frame[..10]).chain(&frame) {
            if let Some(r) = rx.push(b) {
                got = Some(r);
            }
        }
        assert_eq!(got, Some(Ok(RadioFrame::default())));
        assert_eq!(rx.dropped(), 1);
    }
}
