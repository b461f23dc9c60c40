//! Simulated seconds per wall second for 11 v 11 robots at a 1 ms physics step.
//!
//! One iteration is one simulated second (1000 steps). Baselines in the same group: a
//! plain explicit-Euler loop over the same 23 bodies (no limits, no contacts) and the
//! world with the ball alone; and the whole simulator (physics + vision + referee).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::{Point2, Vector2};
use smallsize_sim::{BallTruth, PhysicsParams, PhysicsWorld, SimCommand, SimConfig, Simulator};
use smallsize_types::{FieldGeometry, Team};
use std::hint::black_box;

const DT: f64 = 0.001;
const STEPS_PER_SECOND: usize = 1000;

/// Every robot weaves at up to 2.5 m/s (body frame), commands re-sent at 60 Hz: they
/// meet each other, the walls and the ball.
fn command(k: usize, i: usize) -> SimCommand {
    let t = k as f64 * DT;
    let a = 0.7 + 0.13 * i as f64;
    SimCommand::velocity(
        Vector2::new(2.5 * (a * t).cos(), 2.5 * (1.3 * a * t).sin()),
        0.5 * (a * t).sin(),
    )
}

fn eleven_a_side() -> PhysicsWorld {
    let field = FieldGeometry::division_a();
    let mut w = PhysicsWorld::for_field(PhysicsParams::default(), &field, 1).unwrap();
    for (team, sx) in [(Team::Blue, -1.0), (Team::Yellow, 1.0)] {
        for id in 0..11u8 {
            let p = Point2::new(sx * (0.5 + 0.5 * (id % 4) as f64), -4.0 + 0.7 * id as f64);
            w.place_robot(team, id, p, 0.0).unwrap();
        }
    }
    let v = Vector2::new(3.0, 1.7);
    w.place_ball(BallTruth { velocity: v, ..BallTruth::at_rest(Point2::origin()) }).unwrap();
    w
}

fn run_world(w: &mut PhysicsWorld, k: &mut usize) {
    let ids: Vec<(Team, u8)> = w.robots().map(|r| (r.team, r.id)).collect();
    for _ in 0..STEPS_PER_SECOND {
        if k.is_multiple_of(16) {
            for (i, &(team, id)) in ids.iter().enumerate() {
                w.set_command(team, id, &command(*k, i)).unwrap();
            }
        }
        w.step(DT).unwrap();
        *k += 1;
    }
}

/// The baseline integrator: `x += v dt` for 23 bodies, velocities set like the commands.
fn run_plain(bodies: &mut [(Point2<f64>, Vector2<f64>)], k: &mut usize) {
    for _ in 0..STEPS_PER_SECOND {
        if k.is_multiple_of(16) {
            for (i, b) in bodies.iter_mut().enumerate() {
                if let smallsize_sim::Drive::BodyVelocity { v_robot, .. } = command(*k, i).drive {
                    b.1 = v_robot;
                }
            }
        }
        for b in bodies.iter_mut() {
            b.0 += b.1 * DT;
        }
        *k += 1;
    }
}

fn physics(c: &mut Criterion) {
    let mut g = c.benchmark_group("sim_second_11v11_1ms");
    // throughput in physics steps: divide by 1000 for simulated seconds per wall second
    g.throughput(Throughput::Elements(STEPS_PER_SECOND as u64));
    g.bench_function("plain_euler_23_bodies", |b| {
        let mut bodies: Vec<_> =
            (0..23).map(|i| (Point2::new(i as f64 * 0.3, 0.0), Vector2::zeros())).collect();
        let mut k = 0;
        b.iter(|| {
            run_plain(&mut bodies, &mut k);
            black_box(&bodies);
        })
    });
    g.bench_function("world_ball_only", |b| {
        let field = FieldGeometry::division_a();
        let mut w = PhysicsWorld::for_field(PhysicsParams::default(), &field, 1).unwrap();
        let v = Vector2::new(3.0, 1.7);
        w.place_ball(BallTruth { velocity: v, ..BallTruth::at_rest(Point2::origin()) }).unwrap();
        let mut k = 0;
        b.iter(|| {
            run_world(&mut w, &mut k);
            black_box(w.ball());
        })
    });
    g.bench_function("world_11v11", |b| {
        let mut w = eleven_a_side();
        let mut k = 0;
        b.iter(|| {
            run_world(&mut w, &mut k);
            black_box(w.ball());
        })
    });
    g.bench_function("simulator_11v11_with_vision_and_referee", |b| {
        let mut sim = Simulator::with_teams(SimConfig::division_a(), 1, 11).unwrap();
        let ids: Vec<(Team, u8)> = sim.world().robots().map(|r| (r.team, r.id)).collect();
        let mut k = 0usize;
        b.iter(|| {
            let mut frames = 0;
            for _ in 0..STEPS_PER_SECOND {
                if k.is_multiple_of(16) {
                    for (i, &(team, id)) in ids.iter().enumerate() {
                        sim.set_command(team, id, &command(k, i)).unwrap();
                    }
                }
                frames += sim.step().len();
                k += 1;
            }
            black_box(frames);
        })
    });
    g.finish();
}

criterion_group!(benches, physics);
criterion_main!(benches);
