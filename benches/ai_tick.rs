//! The AI tick for 11 robots (estimation + strategy + planning + kinematics, one team):
//! 60 s of a simulated 11 v 11 match (division A, 8 frames of delay) are recorded once
//! (the tick times of that closed-loop match are printed too), then replayed frame by
//! frame through one blue `TeamAi`. Criterion times one tick on
//! average; the per-tick median, p99 and max over whole passes (wall and thread CPU time)
//! are printed beside it. Baseline in the same run: the same AI without the per-frame
//! planner node budgets (the planner then runs to its 2000-node query limit).
//!
//! The replayed robots do not follow this AI's commands (they follow the recorded match's),
//! so the inputs are realistic and identical for both variants.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use smallsize::clock::{MonotonicClock, thread_cpu_time};
use smallsize::game::{Division, Recording, quantile, record};
use smallsize_ai::{AiConfig, TeamAi};
use smallsize_types::Team;

const RECORD_S: f64 = 60.0;
const PASSES: usize = 3;

fn fresh(recording: &Recording, config: &AiConfig) -> TeamAi {
    let mut c = config.clone();
    c.frame_period_s = recording.frame_period_s;
    TeamAi::new(c, recording.field.clone()).expect("valid AI")
}

/// Per-tick wall and CPU times, µs, sorted, over `PASSES` passes.
fn per_tick(recording: &Recording, config: &AiConfig) -> (Vec<u64>, Vec<u64>) {
    let clock = MonotonicClock::start();
    let (mut wall, mut cpu) = (Vec::new(), Vec::new());
    for _ in 0..PASSES {
        let mut ai = fresh(recording, config);
        for t in &recording.ticks {
            let c0 = thread_cpu_time();
            let w0 = clock.elapsed();
            black_box(ai.tick(t.now, t.frames.clone(), Some(&t.referee)));
            wall.push((clock.elapsed() - w0).as_micros() as u64);
            if let (Some(a), Some(b)) = (c0, thread_cpu_time()) {
                cpu.push(b.saturating_sub(a).as_micros() as u64);
            }
        }
    }
    wall.sort_unstable();
    cpu.sort_unstable();
    (wall, cpu)
}

fn bench(c: &mut Criterion) {
    let budgeted = AiConfig::new(Team::Blue);
    let mut unbounded = budgeted.clone();
    unbounded.planner_nodes_per_robot = usize::MAX;
    unbounded.planner_nodes_per_tick = usize::MAX;
    let recording = record(Division::A, 1, RECORD_S, &budgeted).expect("the match records");
    // Closed loop: the AIs' own match, every robot following its AI.
    let baseline_match = record(Division::A, 1, RECORD_S, &unbounded).expect("the match records");
    for (name, r) in [("budgeted", &recording), ("unbounded (baseline)", &baseline_match)] {
        for (team, t) in ["blue", "yellow"].iter().zip(&r.times) {
            println!(
                "ai_tick closed loop 11 v 11, {name}, {team}: {} ticks; wall median {} µs, \
                 p99 {} µs; CPU median {} µs, p99 {} µs, max {} µs",
                t.wall_micros.len(),
                quantile(&t.wall_micros, 0.5),
                quantile(&t.wall_micros, 0.99),
                quantile(&t.cpu_micros, 0.5),
                quantile(&t.cpu_micros, 0.99),
                t.cpu_micros.last().copied().unwrap_or(0),
            );
        }
    }

    let mut p99 = Vec::new();
    for (name, config) in [("budgeted", &budgeted), ("unbounded (baseline)", &unbounded)] {
        let (wall, cpu) = per_tick(&recording, config);
        println!(
            "ai_tick replay 11 robots, {name}: {} ticks; wall median {} µs, p99 {} µs, max {} µs; \
             CPU median {} µs, p99 {} µs, max {} µs",
            wall.len(),
            quantile(&wall, 0.5),
            quantile(&wall, 0.99),
            wall.last().copied().unwrap_or(0),
            quantile(&cpu, 0.5),
            quantile(&cpu, 0.99),
            cpu.last().copied().unwrap_or(0),
        );
        p99.push(quantile(&cpu, 0.99).max(1));
    }
    println!("ai_tick CPU p99, baseline / budgeted: {:.2}", p99[1] as f64 / p99[0] as f64);

    let mut group = c.benchmark_group("ai_tick_11_robots");
    group.measurement_time(Duration::from_secs(5));
    for (name, config) in [("budgeted", &budgeted), ("unbounded", &unbounded)] {
        group.bench_function(name, |b| {
            let mut ai = fresh(&recording, config);
            let mut i = 0;
            b.iter(|| {
                if i == recording.ticks.len() {
                    ai = fresh(&recording, config);
                    i = 0;
                }
                let t = &recording.ticks[i];
                i += 1;
                black_box(ai.tick(t.now, t.frames.clone(), Some(&t.referee)))
            });
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
