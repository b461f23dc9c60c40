//! The physics against closed forms: ball travel under the two-phase friction model,
//! kicks, chips, wall bounces, and robots driving at a commanded body velocity.

use nalgebra::{Point2, Rotation2, Vector2};
use proptest::prelude::*;
use smallsize_sim::{
    BallParams, BallTruth, Drive, KickRequest, PhysicsParams, PhysicsWorld, SimCommand,
};
use smallsize_types::{
    BallModel, FieldGeometry, GRAVITY_M_S2, GoalSide, MAX_BALL_SPEED_MPS, Team, wrap_angle,
};

const DT: f64 = 0.001;

fn open_world(params: PhysicsParams) -> PhysicsWorld {
    PhysicsWorld::new(params, Vec::new(), 3).unwrap()
}

/// Rolls a ball from the origin at `v0` until it stops; returns (distance, time).
fn roll_out(params: PhysicsParams, v0: Vector2<f64>) -> (f64, f64) {
    let mut w = open_world(params);
    w.place_ball(BallTruth { velocity: v0, ..BallTruth::at_rest(Point2::origin()) }).unwrap();
    while w.ball().velocity.norm() > 0.0 {
        w.step(DT).unwrap();
        assert!(w.time() < 60.0);
    }
    (w.ball().position.coords.norm(), w.time())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Two-phase model: distance `v0²(1−f²)/(2a_s) + f²v0²/(2a_r)` and stop time
    /// `v0(1−f)/a_s + f v0/a_r`, within 2 %, for SSL-like parameter ranges.
    #[test]
    fn ball_travel_matches_the_closed_form(
        v0 in 0.3f64..MAX_BALL_SPEED_MPS,
        angle in -3.1f64..3.1,
        a_slide in 2.0f64..5.0,
        a_roll in 0.2f64..0.6,
        f in 0.55f64..0.75,
    ) {
        let ball = BallParams {
            model: BallModel { sliding_deceleration: a_slide, rolling_deceleration: a_roll, switch_ratio: f },
            ..BallParams::default()
        };
        let params = PhysicsParams { ball, ..PhysicsParams::default() };
        let v = Rotation2::new(angle) * Vector2::new(v0, 0.0);
        let (d, t) = roll_out(params, v);
        // independent closed form, written out here rather than taken from the crate
        let d_ref = v0 * v0 * (1.0 - f * f) / (2.0 * a_slide) + f * f * v0 * v0 / (2.0 * a_roll);
        let t_ref = v0 * (1.0 - f) / a_slide + f * v0 / a_roll;
        prop_assert!((d - d_ref).abs() <= 0.02 * d_ref, "distance {d} vs {d_ref}");
        prop_assert!((t - t_ref).abs() <= 0.02 * t_ref, "time {t} vs {t_ref}");
        prop_assert!((ball.model.travel_distance(v0) - d_ref).abs() < 1e-9 * d_ref);
    }
}

#[test]
fn the_switch_to_rolling_happens_at_f_times_the_kick_speed() {
    let params = PhysicsParams::default();
    let mut w = open_world(params);
    let v0 = 5.0;
    w.place_ball(BallTruth {
        velocity: Vector2::new(v0, 0.0),
        ..BallTruth::at_rest(Point2::origin())
    })
    .unwrap();
    while (w.ball().velocity - w.ball().roll_velocity).norm() > 0.0 {
        w.step(DT).unwrap();
    }
    let f = params.ball.model.switch_ratio;
    let v = w.ball().velocity.norm();
    assert!((v - f * v0).abs() < 0.01 * v0, "rolls from {v}, expected {}", f * v0);
    // time of the sliding phase: v0(1 − f)/a_s
    let t_ref = v0 * (1.0 - f) / params.ball.model.sliding_deceleration;
    assert!((w.time() - t_ref).abs() < 2.0 * DT);
}

/// A robot at rest with an armed flat kicker and the ball on its front: the ball leaves
/// at the kick speed along the heading and travels the closed-form distance.
#[test]
fn a_flat_kick_travels_the_closed_form_distance() {
    for speed in [2.0, 4.0, 6.5, 9.0] {
        let params = PhysicsParams::default();
        let mut w = open_world(params);
        let heading = 0.7f64;
        w.place_robot(Team::Blue, 3, Point2::origin(), heading).unwrap();
        let dir = Vector2::new(heading.cos(), heading.sin());
        let start = Point2::origin() + dir * (params.robot.front_distance + params.ball.radius);
        w.place_ball(BallTruth::at_rest(start)).unwrap();
        let cmd = SimCommand { kick: Some(KickRequest::Flat { speed }), ..SimCommand::stop() };
        w.set_command(Team::Blue, 3, &cmd).unwrap();
        w.step(DT).unwrap();
        assert_eq!(w.kicks().len(), 1);
        let v0 = speed.min(MAX_BALL_SPEED_MPS);
        let v = w.ball().velocity;
        assert!(
            (v.norm() - v0).abs() < 1e-3 && (v.normalize() - dir).norm() < 1e-3,
            "{v} {v0} {dir}"
        );
        let kicked_at = w.ball().position;
        while w.ball().velocity.norm() > 0.0 {
            w.step(DT).unwrap();
        }
        let d = (w.ball().position - kicked_at).norm();
        let d_ref = params.ball.model.travel_distance(v0);
        assert!((d - d_ref).abs() < 0.02 * d_ref, "{speed}: {d} vs {d_ref}");
    }
}

/// The first flight of a chip kick is the ballistic range `v² sin 2α / g`, and the ball
/// passes over a robot standing in its path.
#[test]
fn a_chip_flies_the_ballistic_range_over_a_robot() {
    let params = PhysicsParams::default();
    let mut w = open_world(params);
    w.place_robot(Team::Yellow, 0, Point2::origin(), 0.0).unwrap();
    w.place_robot(Team::Blue, 5, Point2::new(1.0, 0.0), 0.0).unwrap();
    let start = Point2::new(params.robot.front_distance + params.ball.radius, 0.0);
    w.place_ball(BallTruth::at_rest(start)).unwrap();
    let speed = 5.0;
    let cmd = SimCommand { kick: Some(KickRequest::Chip { speed }), ..SimCommand::stop() };
    w.set_command(Team::Yellow, 0, &cmd).unwrap();
    w.step(DT).unwrap();
    let mut touched_blue = false;
    let mut max_height = 0.0f64;
    while w.ball().is_airborne() && w.ball().vertical_velocity > -1e9 {
        w.step(DT).unwrap();
        touched_blue |= w.touches().iter().any(|&(t, _)| t == Team::Blue);
        max_height = max_height.max(w.ball().height);
        if w.ball().height == 0.0 {
            break;
        }
    }
    let a = params.robot.chip_angle;
    let range = speed * speed * (2.0 * a).sin() / GRAVITY_M_S2;
    let d = w.ball().position.x - start.x;
    assert!((d - range).abs() < 0.02 * range, "{d} vs {range}");
    let apex = (speed * a.sin()).powi(2) / (2.0 * GRAVITY_M_S2);
    assert!((max_height - apex).abs() < 0.02 * apex);
    assert!(!touched_blue, "the chip passes over the robot at 1 m");
}

/// Ball against a wall: the tangential velocity is kept, the normal one reversed and
/// scaled by the restitution.
#[test]
fn a_wall_bounce_follows_the_restitution_law() {
    let field = FieldGeometry::division_b();
    let params = PhysicsParams::default();
    let mut w = PhysicsWorld::for_field(params, &field, 0).unwrap();
    let wall_y = field.width() / 2.0 + field.boundary_width();
    let v_in = Vector2::new(1.5, 3.0);
    w.place_ball(BallTruth {
        velocity: v_in,
        roll_velocity: v_in,
        ..BallTruth::at_rest(Point2::new(0.0, wall_y - 0.2))
    })
    .unwrap();
    let mut before = w.ball().velocity;
    loop {
        w.step(DT).unwrap();
        if w.ball().velocity.y < 0.0 {
            break;
        }
        before = w.ball().velocity;
    }
    let after = w.ball().velocity;
    let e = params.ball.restitution_wall;
    // one step of friction either side of the contact is allowed for
    let slack = 2.0 * params.ball.model.sliding_deceleration * DT;
    assert!((after.x - before.x).abs() < slack, "{before} -> {after}");
    assert!((after.y + e * before.y).abs() < slack, "{before} -> {after}");
}

/// Mean body-frame velocity of a robot over `window` s after `settle` s of a command
/// re-sent at 60 Hz (each send draws new command noise).
fn measured_body_velocity(cmd: &SimCommand, settle: f64, window: f64) -> (Vector2<f64>, f64) {
    let mut w = open_world(PhysicsParams::default());
    w.place_robot(Team::Blue, 2, Point2::origin(), 0.4).unwrap();
    let steps_per_frame = 16;
    let (mut sum_v, mut sum_w, mut n) = (Vector2::zeros(), 0.0, 0usize);
    let mut k = 0usize;
    while w.time() < settle + window {
        if k.is_multiple_of(steps_per_frame) {
            w.set_command(Team::Blue, 2, cmd).unwrap();
        }
        let before = *w.robot(Team::Blue, 2).unwrap();
        w.step(DT).unwrap();
        let after = *w.robot(Team::Blue, 2).unwrap();
        if w.time() > settle {
            // displacement over the step, seen in the robot frame at the step's start
            let dp = (after.position - before.position) / DT;
            sum_v += Rotation2::new(-before.orientation) * dp;
            sum_w += wrap_angle(after.orientation - before.orientation) / DT;
            n += 1;
        }
        k += 1;
    }
    (sum_v / n as f64, sum_w / n as f64)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    /// After the lag, the robot moves at the commanded body velocity within 1 %, also
    /// while turning (within the acceleration limit) and with default command noise.
    #[test]
    fn a_robot_moves_at_its_commanded_body_velocity(
        speed in 0.3f64..2.5, dir in -3.1f64..3.1, omega in -1.5f64..1.5,
    ) {
        let v = Rotation2::new(dir) * Vector2::new(speed, 0.0);
        let (v_meas, w_meas) =
            measured_body_velocity(&SimCommand::velocity(v, omega), 1.5, 2.0);
        prop_assert!((v_meas - v).norm() <= 0.01 * speed, "{v_meas} vs {v}");
        prop_assert!((w_meas - omega).abs() <= 0.01 * omega.abs() + 0.005, "{w_meas} vs {omega}");
    }
}

/// Wheel speeds from the wheel geometry drive the robot like the body velocity they
/// encode.
#[test]
fn wheel_speed_commands_drive_like_body_velocities() {
    let g = smallsize_sim::WheelGeometry::thesis();
    let v = Vector2::new(1.2, -0.5);
    let speeds = g.wheel_speeds(v, 0.8);
    let cmd = SimCommand { drive: Drive::WheelSpeeds(speeds), ..SimCommand::stop() };
    let (v_meas, w_meas) = measured_body_velocity(&cmd, 1.5, 2.0);
    assert!((v_meas - v).norm() <= 0.01 * v.norm(), "{v_meas}");
    assert!((w_meas - 0.8).abs() <= 0.01 * 0.8);
    let err = PhysicsWorld::new(PhysicsParams::default(), Vec::new(), 0)
        .and_then(|mut w| {
            w.place_robot(Team::Blue, 0, Point2::origin(), 0.0)?;
            w.set_command(
                Team::Blue,
                0,
                &SimCommand { drive: Drive::WheelSpeeds(vec![1.0; 3]), ..SimCommand::stop() },
            )
        })
        .unwrap_err();
    assert_eq!(err, smallsize_sim::SimError::WheelCount { got: 3, expected: 4 });
}

/// A robot with its dribbler on catches a rolling ball and carries it while turning;
/// switching the dribbler off releases it.
#[test]
fn the_dribbler_holds_the_ball_while_turning() {
    let params = PhysicsParams::default();
    let mut w = open_world(params);
    w.place_robot(Team::Blue, 1, Point2::origin(), 0.0).unwrap();
    w.place_ball(BallTruth {
        velocity: Vector2::new(-0.5, 0.0),
        roll_velocity: Vector2::new(-0.5, 0.0),
        ..BallTruth::at_rest(Point2::new(0.3, 0.0))
    })
    .unwrap();
    let on = SimCommand { dribbler: smallsize_sim::Dribbler::On, ..SimCommand::stop() };
    w.set_command(Team::Blue, 1, &on).unwrap();
    for _ in 0..1000 {
        w.step(DT).unwrap();
    }
    assert_eq!(w.ball_holder(), Some((Team::Blue, 1)));
    let turn = SimCommand {
        dribbler: smallsize_sim::Dribbler::On,
        ..SimCommand::velocity(Vector2::zeros(), 2.0)
    };
    w.set_command(Team::Blue, 1, &turn).unwrap();
    for _ in 0..1000 {
        w.step(DT).unwrap();
    }
    let r = *w.robot(Team::Blue, 1).unwrap();
    let local = Rotation2::new(-r.orientation) * (w.ball().position - r.position);
    let front = params.robot.front_distance + params.ball.radius;
    assert_eq!(w.ball_holder(), Some((Team::Blue, 1)));
    assert!((local.x - front).abs() < 1e-9 && local.y.abs() < 0.01, "{local}");
    w.set_command(Team::Blue, 1, &SimCommand::velocity(Vector2::zeros(), 2.0)).unwrap();
    w.step(DT).unwrap();
    assert_eq!(w.ball_holder(), None);
}

/// Shoots a ball among standing robots (no commands: their drives only brake) inside
/// the division B walls for 4 s; checks that the total energy, translational plus the
/// ball's spin `½ m |v_roll|² / k`, never rises from one step to the next. Returns the
/// number of robot touches.
fn shoot_among_robots(speed: f64, dir: f64, from: Point2<f64>) -> Result<usize, String> {
    let field = FieldGeometry::division_b();
    let params = PhysicsParams::default();
    let mut w = PhysicsWorld::for_field(params, &field, 1).unwrap();
    for (team, side) in [(Team::Blue, GoalSide::NegativeX), (Team::Yellow, GoalSide::PositiveX)] {
        for (id, p) in smallsize_sim::formation(&field, side, 6).into_iter().enumerate() {
            w.place_robot(team, id as u8, p, 0.3 * id as f64).unwrap();
        }
    }
    let v = Rotation2::new(dir) * Vector2::new(speed, 0.0);
    w.place_ball(BallTruth { velocity: v, ..BallTruth::at_rest(from) }).unwrap();
    let f = params.ball.model.switch_ratio;
    let k = f / (1.0 - f);
    let energy = |w: &PhysicsWorld| {
        w.kinetic_energy() + 0.5 * params.ball.mass * w.ball().roll_velocity.norm_squared() / k
    };
    let mut e = energy(&w);
    let mut hits = 0;
    for _ in 0..4000 {
        w.step(DT).unwrap();
        hits += w.touches().len();
        let e2 = energy(&w);
        if e2 > e * (1.0 + 1e-12) + 1e-15 {
            return Err(format!("{e} -> {e2} at {}", w.time()));
        }
        e = e2;
    }
    Ok(hits)
}

#[test]
fn energy_never_rises_when_the_ball_hits_robots() {
    // straight at the blue keeper in front of its goal, then at a yellow field player
    let field = FieldGeometry::division_b();
    let keeper = smallsize_sim::formation(&field, GoalSide::NegativeX, 6)[0];
    let hits = shoot_among_robots(6.5, std::f64::consts::PI, Point2::new(0.0, keeper.y)).unwrap();
    assert!(hits > 0);
    let target = smallsize_sim::formation(&field, GoalSide::PositiveX, 6)[1];
    let d = target - Point2::new(0.0, 0.0);
    let hits = shoot_among_robots(6.5, d.y.atan2(d.x), Point2::origin()).unwrap();
    assert!(hits > 0);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// The same from anywhere, in any direction, at any legal speed.
    #[test]
    fn energy_never_rises_through_collisions_in_a_full_field(
        speed in 1.0f64..MAX_BALL_SPEED_MPS, dir in -3.1f64..3.1,
        x in -3.0f64..3.0, y in -2.0f64..2.0,
    ) {
        let result = shoot_among_robots(speed, dir, Point2::new(x, y));
        prop_assert!(result.is_ok(), "{result:?}");
    }
}
