//! Bad input never panics and never poisons the state: arbitrary commands and teleports
//! (NaN, infinities, huge values, absent robots, ids over 15) are either applied or
//! rejected with an error, and the world stays finite.

use nalgebra::{Point2, Vector2};
use proptest::prelude::*;
use smallsize_sim::{
    BallTruth, Dribbler, Drive, KickRequest, SimCommand, SimConfig, Simulator, Teleport,
};
use smallsize_types::Team;

#[derive(Debug, Clone)]
enum Op {
    Command {
        yellow: bool,
        id: u8,
        v: (f64, f64, f64),
        kick: Option<(bool, f64)>,
        dribble: bool,
        wheels: bool,
    },
    Robot {
        yellow: bool,
        id: u8,
        x: f64,
        y: f64,
        th: f64,
    },
    Remove {
        yellow: bool,
        id: u8,
    },
    Ball {
        x: f64,
        y: f64,
        h: f64,
        vx: f64,
        vy: f64,
        vz: f64,
    },
    Step(u16),
}

fn value() -> impl Strategy<Value = f64> {
    prop_oneof![4 => -8.0f64..8.0, 1 => any::<f64>(), 1 => -1.0e300f64..1.0e300, 1 => Just(f64::NAN), 1 => Just(f64::INFINITY)]
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        (
            any::<bool>(),
            0u8..20,
            (value(), value(), value()),
            prop::option::of((any::<bool>(), value())),
            any::<bool>(),
            any::<bool>()
        )
            .prop_map(|(yellow, id, v, kick, dribble, wheels)| Op::Command {
                yellow,
                id,
                v,
                kick,
                dribble,
                wheels
            }),
        (any::<bool>(), 0u8..20, value(), value(), value())
            .prop_map(|(yellow, id, x, y, th)| Op::Robot { yellow, id, x, y, th }),
        (any::<bool>(), 0u8..20).prop_map(|(yellow, id)| Op::Remove { yellow, id }),
        (value(), value(), value(), value(), value(), value())
            .prop_map(|(x, y, h, vx, vy, vz)| Op::Ball { x, y, h, vx, vy, vz }),
        (1u16..300).prop_map(Op::Step),
    ]
}

fn team(yellow: bool) -> Team {
    if yellow { Team::Yellow } else { Team::Blue }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn arbitrary_input_is_applied_or_rejected(ops in prop::collection::vec(op(), 1..40)) {
        let mut sim = Simulator::with_teams(SimConfig::division_b(), 0, 6).unwrap();
        for op in ops {
            let _ = match op {
                Op::Command { yellow, id, v, kick, dribble, wheels } => {
                    let drive = if wheels {
                        sim.config().wheels.wheel_speeds(Vector2::new(v.0, v.1), v.2).into_iter()
                            .map(|w| w * 0.5).collect::<Vec<_>>()
                    } else {
                        vec![]
                    };
                    let drive = if wheels { Drive::WheelSpeeds(drive) }
                        else { Drive::BodyVelocity { v_robot: Vector2::new(v.0, v.1), omega: v.2 } };
                    let kick = kick.map(|(chip, speed)| if chip { KickRequest::Chip { speed } } else { KickRequest::Flat { speed } });
                    let dribbler = if dribble { Dribbler::On } else { Dribbler::Off };
                    sim.set_command(team(yellow), id, &SimCommand { drive, kick, dribbler })
                }
                Op::Robot { yellow, id, x, y, th } => sim.teleport(Teleport::Robot {
                    team: team(yellow), id, position: Point2::new(x, y), orientation: th,
                }),
                Op::Remove { yellow, id } => sim.teleport(Teleport::RemoveRobot { team: team(yellow), id }),
                Op::Ball { x, y, h, vx, vy, vz } => sim.teleport(Teleport::Ball(BallTruth {
                    height: h,
                    velocity: Vector2::new(vx, vy),
                    vertical_velocity: vz,
                    ..BallTruth::at_rest(Point2::new(x, y))
                })),
                Op::Step(n) => {
                    for _ in 0..n {
                        for f in sim.step() {
                            prop_assert!(f.robots.iter().all(|r| r.position.x.is_finite() && r.orientation.is_finite()));
                            prop_assert!(f.balls.iter().all(|b| b.position.y.is_finite()));
                        }
                    }
                    Ok(())
                }
            };
            let b = sim.world().ball();
            prop_assert!(b.position.x.is_finite() && b.position.y.is_finite() && b.height.is_finite());
            prop_assert!(b.velocity.x.is_finite() && b.vertical_velocity.is_finite());
            for r in sim.world().robots() {
                prop_assert!(r.position.x.is_finite() && r.position.y.is_finite());
                prop_assert!(r.velocity.norm().is_finite() && r.orientation.is_finite());
                prop_assert!(r.id <= 15);
            }
        }
    }
}
