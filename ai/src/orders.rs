//! The AI's orders on the wire: the standard simulator protocol's `RobotControl`, grSim's
//! legacy packet and the thesis board's 31-byte radio frame, plus the safe-stop rule for
//! robots the AI has forgotten.

use std::collections::BTreeSet;

use smallsize_board::{KickCommand, KickKind, RadioFrame, WheelCommand};
use smallsize_kinematics::RobotGeometry;
use smallsize_protocol::wire::{self, robot_move_command};
use smallsize_strategy::KickIntent;
use smallsize_types::{BodyVelocity, MAX_BALL_SPEED_MPS, Team};

use crate::Order;

/// Elevation of a chip kick, degrees (both wire formats take a speed and an angle, or its
/// horizontal and vertical parts).
pub const CHIP_ANGLE_DEG: f64 = 45.0;
/// Dribbler speed sent for "on" in the simulator protocol, rpm.
pub const DRIBBLER_ON_RPM: f32 = 1000.0;

/// The orders as the ssl-simulation-protocol's `RobotControl` (robot-frame velocities,
/// kick speed in m/s and angle in degrees, dribbler in rpm).
pub fn robot_control(orders: &[Order]) -> wire::RobotControl {
    wire::RobotControl {
        robot_commands: orders
            .iter()
            .map(|o| {
                let (kick_speed, kick_angle) = match o.kick {
                    KickIntent::None => (None, None),
                    KickIntent::Flat { speed_mps } => (Some(speed_mps as f32), Some(0.0)),
                    KickIntent::Chip { speed_mps } => {
                        (Some(speed_mps as f32), Some(CHIP_ANGLE_DEG as f32))
                    }
                };
                wire::RobotCommand {
                    id: u32::from(o.id),
                    move_command: Some(wire::RobotMoveCommand {
                        command: Some(robot_move_command::Command::LocalVelocity(
                            wire::MoveLocalVelocity {
                                forward: o.velocity.linear.x as f32,
                                left: o.velocity.linear.y as f32,
                                angular: o.velocity.angular as f32,
                            },
                        )),
                    }),
                    kick_speed,
                    kick_angle,
                    dribbler_speed: Some(if o.dribbler { DRIBBLER_ON_RPM } else { 0.0 }),
                }
            })
            .collect(),
    }
}

/// The orders as a legacy `grSim_Packet` for `team` at `timestamp` s. Chip kicks are split
/// into horizontal and vertical speed at [`CHIP_ANGLE_DEG`].
pub fn grsim_packet(team: Team, timestamp: f64, orders: &[Order]) -> wire::GrSimPacket {
    let robot_commands = orders
        .iter()
        .map(|o| {
            let (kx, kz) = match o.kick {
                KickIntent::None => (0.0, 0.0),
                KickIntent::Flat { speed_mps } => (speed_mps, 0.0),
                KickIntent::Chip { speed_mps } => {
                    let a = CHIP_ANGLE_DEG.to_radians();
                    (speed_mps * a.cos(), speed_mps * a.sin())
                }
            };
            wire::GrSimRobotCommand {
                id: u32::from(o.id),
                kickspeedx: kx as f32,
                kickspeedz: kz as f32,
                veltangent: o.velocity.linear.x as f32,
                velnormal: o.velocity.linear.y as f32,
                velangular: o.velocity.angular as f32,
                spinner: o.dribbler,
                wheelsspeed: false,
                wheel1: None,
                wheel2: None,
                wheel3: None,
                wheel4: None,
            }
        })
        .collect();
    wire::GrSimPacket {
        commands: Some(wire::GrSimCommands {
            timestamp,
            isteamyellow: team == Team::Yellow,
            robot_commands,
        }),
        replacement: None,
    }
}

/// The orders as the board's 31-byte radio frame: wheel speeds from the kinematics
/// (±127 = the drivetrain's top wheel speed), kick power 1…15 in proportion to the kick
/// speed over [`MAX_BALL_SPEED_MPS`]. Robots with ids above 5 have no slot and are
/// returned as skipped.
pub fn radio_frame(geometry: &RobotGeometry, orders: &[Order]) -> (RadioFrame, Vec<u8>) {
    let d = geometry.drivetrain();
    let full_scale = d.motor_speed_limit / d.gear_ratio;
    let mut frame = RadioFrame::default();
    let mut skipped = Vec::new();
    for o in orders {
        let Some(slot) = frame.robots.get_mut(usize::from(o.id)) else {
            skipped.push(o.id);
            continue;
        };
        let speeds = geometry.wheel_speeds(&o.velocity);
        for (w, cmd) in slot.wheels.iter_mut().enumerate() {
            *cmd = WheelCommand::from_rad_per_s(speeds.wheel[w], full_scale).unwrap_or_default();
        }
        let power = |speed: f64| {
            ((speed / MAX_BALL_SPEED_MPS * f64::from(KickCommand::MAX_POWER)).round() as u8)
                .clamp(1, KickCommand::MAX_POWER)
        };
        slot.kick = match o.kick {
            KickIntent::None => KickCommand::NONE,
            KickIntent::Flat { speed_mps } => {
                KickCommand::new(KickKind::Flat, power(speed_mps)).unwrap_or(KickCommand::NONE)
            }
            KickIntent::Chip { speed_mps } => {
                KickCommand::new(KickKind::Chip, power(speed_mps)).unwrap_or(KickCommand::NONE)
            }
        };
        slot.dribble = o.dribbler;
    }
    (frame, skipped)
}

/// Adds a stop order for every robot in `known` that has none, remembers the ids, and
/// sorts the orders by id: a robot the AI has forgotten keeps receiving stops.
pub fn with_stops(orders: &mut Vec<Order>, known: &mut BTreeSet<u8>) {
    known.extend(orders.iter().map(|o| o.id));
    for &id in known.iter() {
        if !orders.iter().any(|o| o.id == id) {
            orders.push(Order {
                id,
                velocity: BodyVelocity::default(),
                kick: KickIntent::None,
                dribbler: false,
            });
        }
    }
    orders.sort_by_key(|o| o.id);
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;
    use prost::Message;

    fn order(id: u8, vx: f64, vy: f64, w: f64, kick: KickIntent, dribbler: bool) -> Order {
        Order {
            id,
            velocity: BodyVelocity { linear: Vector2::new(vx, vy), angular: w },
            kick,
            dribbler,
        }
    }

    #[test]
    fn grsim_packet_carries_the_orders_in_grsim_units() {
        let orders = [
            order(1, 1.0, -0.5, 2.0, KickIntent::Flat { speed_mps: 4.0 }, true),
            order(7, 0.0, 0.0, 0.0, KickIntent::Chip { speed_mps: 2.0 }, false),
        ];
        let bytes = grsim_packet(Team::Yellow, 12.5, &orders).encode_to_vec();
        let packet = smallsize_protocol::decode::<wire::GrSimPacket>(&bytes).unwrap();
        let c = packet.commands.unwrap();
        assert!(c.isteamyellow);
        assert_eq!(c.timestamp, 12.5);
        assert_eq!(c.robot_commands.len(), 2);
        let r = &c.robot_commands[0];
        assert_eq!((r.id, r.veltangent, r.velnormal, r.velangular), (1, 1.0, -0.5, 2.0));
        assert_eq!((r.kickspeedx, r.kickspeedz, r.spinner, r.wheelsspeed), (4.0, 0.0, true, false));
        let chip = &c.robot_commands[1];
        let total = f64::from(chip.kickspeedx).hypot(f64::from(chip.kickspeedz));
        assert!((total - 2.0).abs() < 1e-5);
        assert!((chip.kickspeedx - chip.kickspeedz).abs() < 1e-5, "45°");
        assert!(!grsim_packet(Team::Blue, 0.0, &[]).commands.unwrap().isteamyellow);
    }

    #[test]
    fn radio_frame_holds_kinematic_wheel_speeds_and_kicks() {
        let geometry = RobotGeometry::thesis();
        let v = BodyVelocity { linear: Vector2::new(1.0, 0.3), angular: 1.0 };
        let orders = [
            order(2, 1.0, 0.3, 1.0, KickIntent::Chip { speed_mps: 6.5 }, true),
            order(9, 1.0, 0.0, 0.0, KickIntent::None, false),
        ];
        let (frame, skipped) = radio_frame(&geometry, &orders);
        assert_eq!(skipped, vec![9]);
        let bytes = frame.encode();
        assert_eq!(bytes.len(), 31);
        let back = RadioFrame::decode(&bytes).unwrap();
        let slot = back.robots[2];
        let d = geometry.drivetrain();
        let full_scale = d.motor_speed_limit / d.gear_ratio;
        let expected = geometry.wheel_speeds(&v);
        for w in 0..4 {
            let got = slot.wheels[w].to_rad_per_s(full_scale);
            // One command unit of resolution (unless saturated).
            let want = expected.wheel[w].clamp(-full_scale, full_scale);
            assert!((got - want).abs() <= full_scale / 127.0, "wheel {w}: {got} vs {want}");
        }
        assert_eq!(slot.kick.kind(), KickKind::Chip);
        assert_eq!(slot.kick.power(), KickCommand::MAX_POWER);
        assert!(slot.dribble);
        // Unused slots stay idle.
        assert_eq!(back.robots[0], smallsize_board::RadioCommand::default());
    }

    #[test]
    fn robots_the_ai_forgot_keep_getting_stop_orders() {
        let mut known = BTreeSet::new();
        let mut first = vec![
            order(3, 1.0, 0.0, 0.0, KickIntent::None, false),
            order(1, 0.5, 0.0, 0.0, KickIntent::None, false),
        ];
        with_stops(&mut first, &mut known);
        assert_eq!(first.iter().map(|o| o.id).collect::<Vec<_>>(), vec![1, 3]);
        let mut later = Vec::new();
        with_stops(&mut later, &mut known);
        assert_eq!(later.len(), 2);
        assert!(
            later.iter().all(|o| o.velocity.linear.norm() == 0.0 && o.kick == KickIntent::None)
        );
    }
}
