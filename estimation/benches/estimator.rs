//! Per-frame cost (correct + estimate + predict) of the augmented-state estimator (dense
//! m×m prediction, the thesis's form) beside the reduced compensator, at D = 8 and 100.
#![allow(missing_docs)]

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use smallsize_estimation::{
    AugmentedEstimator, DelayCompensator, DelaySystem, GainSchedule, PoseNoise,
};
use smallsize_types::{FieldVelocity, Pose};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("estimator_frame");
    let z = Pose::new(1.0, -0.5, 3.0);
    let u = FieldVelocity::new(2.0, 1.0, 0.5);
    for d in [8usize, 100] {
        let sys = DelaySystem::new(d, 1.0 / 60.0).unwrap();
        let noise = PoseNoise::TYPICAL;
        let mut aug = AugmentedEstimator::new(sys, &noise, Pose::default()).unwrap();
        group.bench_with_input(BenchmarkId::new("augmented", d), &d, |b, _| {
            b.iter(|| {
                aug.correct(black_box(z)).unwrap();
                let now = aug.estimate();
                aug.predict(black_box(u), 1.0 / 60.0).unwrap();
                now
            })
        });
        for (name, schedule) in [
            ("reduced_steady", GainSchedule::SteadyState),
            ("reduced_time_varying", GainSchedule::TimeVarying),
        ] {
            let mut red = DelayCompensator::new(sys, &noise, schedule, Pose::default()).unwrap();
            group.bench_with_input(BenchmarkId::new(name, d), &d, |b, _| {
                b.iter(|| {
                    red.correct(black_box(z)).unwrap();
                    let now = red.estimate();
                    red.predict(black_box(u), 1.0 / 60.0).unwrap();
                    now
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
