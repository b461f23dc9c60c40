//! What the AI assumes but cannot know exactly, against a world that differs.
//!
//! The AI's ball predictor assumes [`BallModel::SSL`] (the slide → roll switch at 0.6 of
//! the kick speed); the built-in simulator's ball is a spinning solid sphere whose
//! friction makes it start to roll at 5/7 of the kick speed ([`BallModel::SOLID_SPHERE`]),
//! an independent physical model (the simulator integrates the ball's spin, it does not
//! evaluate the two-phase formula). These tests bound what the difference costs, and check
//! that with the true model the same predictor does markedly better, so the error is the
//! assumption's and not the predictor's.

use nalgebra::{Point2, Vector2};
use smallsize_estimation::{BallPredictor, BallSample};
use smallsize_sim::{BallTruth, PhysicsParams, PhysicsWorld};
use smallsize_types::{BallModel, FieldGeometry};

/// The AI's window (frames) and frame period (s).
const WINDOW: usize = 6;
const FRAME_S: f64 = 1.0 / 60.0;
/// How far ahead the prediction is checked, s.
const HORIZON_S: f64 = 1.0;

/// Runs a ball from `start` in the simulator; returns the first `WINDOW` frame samples and
/// the true position `HORIZON_S` after the last sample.
fn run(start: BallTruth) -> (Vec<BallSample>, Point2<f64>) {
    let params = PhysicsParams::default();
    assert_eq!(params.ball.model, BallModel::SOLID_SPHERE, "the simulator's true ball");
    let field = FieldGeometry::division_a();
    let mut world = PhysicsWorld::for_field(params, &field, 1).unwrap();
    world.place_ball(start).unwrap();
    let steps_per_frame = 1000.0 * FRAME_S;
    let mut samples = Vec::new();
    let mut t = 0.0;
    while samples.len() < WINDOW {
        let b = world.ball();
        samples.push(BallSample { t, x: b.position.x, y: b.position.y });
        for _ in 0..steps_per_frame.round() as usize {
            world.step(0.001).unwrap();
        }
        t += steps_per_frame.round() * 0.001;
    }
    let last = samples.last().unwrap().t;
    while t < last + HORIZON_S - 1e-9 {
        world.step(0.001).unwrap();
        t += 0.001;
    }
    (samples, world.ball().position)
}

fn error(model: BallModel, samples: &[BallSample], truth: Point2<f64>) -> f64 {
    let predictor = BallPredictor::new(model, WINDOW).unwrap();
    let fit = predictor.fit(samples).unwrap();
    let p = fit.at(&model, fit.t + HORIZON_S).position;
    (Point2::new(p[0], p[1]) - truth).norm()
}

fn kicked(speed: f64, dir: f64) -> BallTruth {
    let v = Vector2::new(dir.cos(), dir.sin()) * speed;
    BallTruth {
        velocity: v,
        roll_velocity: Vector2::zeros(),
        ..BallTruth::at_rest(Point2::new(-4.0, 0.0))
    }
}

fn rolling(speed: f64, dir: f64) -> BallTruth {
    let v = Vector2::new(dir.cos(), dir.sin()) * speed;
    BallTruth { velocity: v, roll_velocity: v, ..BallTruth::at_rest(Point2::new(-4.0, 0.0)) }
}

/// A freshly kicked ball 1 s ahead: the assumed switch costs at most 0.35 m over the
/// kick speeds the rules allow (the slide ends 0.1–0.2 s later than the AI expects), and
/// the true model predicts the same samples at least twice as well.
#[test]
fn a_kicked_ball_is_predicted_within_the_cost_of_the_assumed_switch() {
    for speed in [2.0, 4.0, 6.5] {
        for dir in [0.0, 0.4, -1.0] {
            let (samples, truth) = run(kicked(speed, dir));
            let assumed = error(BallModel::SSL, &samples, truth);
            let exact = error(BallModel::SOLID_SPHERE, &samples, truth);
            println!(
                "kick {speed} m/s, {dir} rad: assumed {assumed:.3} m, true model {exact:.3} m"
            );
            assert!(assumed < 0.35, "{speed} m/s {dir} rad: {assumed} m");
            assert!(exact < 0.5 * assumed.max(0.02), "{speed} m/s {dir} rad: {exact} vs {assumed}");
        }
    }
}

/// A rolling ball decelerates alike in both models: the assumption costs nothing there.
#[test]
fn a_rolling_ball_is_predicted_alike_by_both_models() {
    for speed in [0.5, 1.5, 2.5] {
        let (samples, truth) = run(rolling(speed, 0.3));
        let assumed = error(BallModel::SSL, &samples, truth);
        let exact = error(BallModel::SOLID_SPHERE, &samples, truth);
        println!("rolling {speed} m/s: assumed {assumed:.3} m, true model {exact:.3} m");
        assert!(assumed < 0.05, "{speed} m/s: {assumed} m");
        assert!((assumed - exact).abs() < 0.02, "{speed} m/s: {assumed} vs {exact}");
    }
}
