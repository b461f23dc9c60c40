//! Cost of one strategy frame (11 v 11, division A) beside the Hungarian assignment of the
//! same size alone, its innermost algorithm.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Isometry2, Point2, Vector2};
use smallsize_strategy::*;
use smallsize_types::{FieldGeometry, GoalSide, RefereeCommand, Stage, Team};

fn world(n: u32) -> WorldView {
    WorldView {
        ours: (0..n)
            .map(|id| RobotView {
                id,
                pose: Isometry2::new(
                    Vector2::new(-4.0 + 0.4 * id as f64, -3.0 + 0.55 * id as f64),
                    0.0,
                ),
                velocity: Vector2::zeros(),
            })
            .collect(),
        theirs: (0..n)
            .map(|id| RobotView {
                id,
                pose: Isometry2::new(
                    Vector2::new(1.0 + 0.35 * id as f64, 3.5 - 0.6 * id as f64),
                    3.1,
                ),
                velocity: Vector2::zeros(),
            })
            .collect(),
        ball: Some(BallView { position: Point2::new(-1.2, 0.7), velocity: Vector2::zeros() }),
        our_goal_line_crossing: None,
    }
}

fn referee(command: RefereeCommand) -> RefereeInput {
    RefereeInput {
        command,
        command_counter: 1,
        next_command: None,
        stage: Stage::NormalFirstHalf,
        designated_position: None,
        our_color: Team::Blue,
        our_goal_side: GoalSide::NegativeX,
        our_goalkeeper_id: Some(0),
        our_score: 0,
        their_score: 0,
    }
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("strategy_tick");
    let w = world(11);
    for (name, cmd) in [
        ("update_11v11_stop", RefereeCommand::Stop),
        ("update_11v11_running", RefereeCommand::ForceStart),
    ] {
        let mut s = Strategy::new(StrategyConfig::new(FieldGeometry::division_a())).unwrap();
        let r = referee(cmd);
        g.bench_function(name, |b| b.iter(|| std::hint::black_box(s.update(&w, Some(&r)))));
    }
    // Baseline: the 10 × 10 assignment alone.
    let costs: Vec<Vec<f64>> = (0..10)
        .map(|i| (0..10).map(|j| ((i * 7 + j * 3) % 11) as f64 * 0.37 + 0.1 * j as f64).collect())
        .collect();
    g.bench_function("baseline_hungarian_10x10", |b| {
        b.iter(|| std::hint::black_box(assign_min_cost(&costs).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
