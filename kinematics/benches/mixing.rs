//! Forward map + saturation for one robot, against two baselines measured in the same
//! group: the thesis's (6.5) evaluated per wheel with fresh trigonometry each call, and a
//! general heap-allocated matrix–vector product (nalgebra `DMatrix`).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DMatrix, DVector, Isometry2, Vector2};
use smallsize_kinematics::{PoseController, RobotGeometry};
use smallsize_types::{BodyVelocity, THESIS_WHEEL_ANGLES_DEG, WHEEL_CONTACT_RADIUS_M};

/// A fixed spread of commands (no RNG needed): some feasible, most saturating; about
/// 40 % ask for more rotation (|ω| > 35 rad/s) than the wheels can give alone, which
/// sends rotation-first down its O(N²) path.
fn commands() -> Vec<BodyVelocity> {
    (0..256)
        .map(|i| {
            let t = f64::from(i) * 0.173;
            BodyVelocity::new(4.0 * t.cos(), 4.0 * (1.7 * t).sin(), 50.0 * (0.6 * t).sin())
        })
        .collect()
}

/// Baseline 1: (6.5) per wheel from the angles, trigonometry every call (rigid-body sign
/// of the `y_n` term, as the crate uses), then direction-preserving scaling. The angles
/// come in as run-time data (through `black_box`), as from a configuration, so the
/// compiler cannot fold the trigonometry away.
fn naive_trig(angles_deg: &[f64; 4], v: &BodyVelocity, limit: f64) -> [f64; 4] {
    let mut s = [0.0; 4];
    for (n, deg) in angles_deg.iter().enumerate() {
        let a = deg.to_radians();
        let (x, y) = (WHEEL_CONTACT_RADIUS_M * a.sin(), WHEEL_CONTACT_RADIUS_M * a.cos());
        s[n] =
            -v.linear.x * a.cos() + v.linear.y * a.sin() + (x * a.sin() + y * a.cos()) * v.angular;
    }
    let peak = s.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    if peak > limit {
        let k = limit / peak;
        s.iter_mut().for_each(|x| *x *= k);
    }
    s
}

/// Baseline 2: the same mixing matrix as a general dynamic matrix (allocating product).
fn dynamic_matvec(j: &DMatrix<f64>, v: &BodyVelocity, limit: f64) -> DVector<f64> {
    let u = DVector::from_vec(vec![v.linear.x, v.linear.y, v.angular]);
    let mut s = j * u;
    let peak = s.amax();
    if peak > limit {
        s *= limit / peak;
    }
    s
}

fn bench(c: &mut Criterion) {
    let robot = RobotGeometry::thesis();
    let limit = robot.rim_speed_limit();
    let j = DMatrix::from_column_slice(4, 3, robot.mixing_matrix().as_slice());
    let cmds = commands();
    // Same answers before timing anything.
    for v in &cmds {
        let ours = robot.saturate_preserving_direction(v).unwrap().wheels.rim;
        let a = naive_trig(&THESIS_WHEEL_ANGLES_DEG, v, limit);
        let b = dynamic_matvec(&j, v, limit);
        for n in 0..4 {
            assert!((ours[n] - a[n]).abs() < 1e-12 && (ours[n] - b[n]).abs() < 1e-12);
        }
    }

    let mut g = c.benchmark_group("forward_map_plus_saturation_256_commands");
    g.bench_function("crate_preserving_direction", |b| {
        b.iter(|| {
            for v in &cmds {
                black_box(robot.saturate_preserving_direction(black_box(v)).unwrap());
            }
        })
    });
    g.bench_function("crate_rotation_first", |b| {
        b.iter(|| {
            for v in &cmds {
                black_box(robot.saturate_rotation_first(black_box(v)).unwrap());
            }
        })
    });
    let spin_limited: Vec<BodyVelocity> =
        cmds.iter().map(|v| BodyVelocity { angular: 40.0 + v.angular.abs(), ..*v }).collect();
    g.bench_function("crate_rotation_first_all_spin_limited", |b| {
        b.iter(|| {
            for v in &spin_limited {
                black_box(robot.saturate_rotation_first(black_box(v)).unwrap());
            }
        })
    });
    g.bench_function("crate_forward_map_only", |b| {
        b.iter(|| {
            for v in &cmds {
                black_box(robot.rim_speeds(black_box(v)));
            }
        })
    });
    g.bench_function("baseline_naive_trig_per_wheel", |b| {
        b.iter(|| {
            for v in &cmds {
                black_box(naive_trig(black_box(&THESIS_WHEEL_ANGLES_DEG), black_box(v), limit));
            }
        })
    });
    g.bench_function("baseline_dynamic_matvec", |b| {
        b.iter(|| {
            for v in &cmds {
                black_box(dynamic_matvec(&j, black_box(v), limit));
            }
        })
    });
    g.finish();

    // The whole per-robot kinematics step of the binary: pose control (6.6), then
    // rotation-first saturation and wheel speeds.
    let controller = PoseController::thesis(1.0 / 60.0, 1.0).unwrap();
    let poses: Vec<(Isometry2<f64>, Isometry2<f64>)> = (0..256)
        .map(|i| {
            let t = f64::from(i) * 0.311;
            (
                Isometry2::new(Vector2::new(3.0 * t.sin(), 2.0 * t.cos()), 3.0 * (0.7 * t).sin()),
                Isometry2::new(Vector2::new(t.cos(), -(1.3 * t).sin()), (0.4 * t).cos()),
            )
        })
        .collect();
    let mut g = c.benchmark_group("per_robot_step_256_robots");
    g.bench_function("pose_control_only", |b| {
        b.iter(|| {
            for (now, target) in &poses {
                black_box(controller.command(black_box(now), black_box(target)).unwrap());
            }
        })
    });
    g.bench_function("pose_control_plus_rotation_first", |b| {
        b.iter(|| {
            for (now, target) in &poses {
                let v = controller.command(black_box(now), black_box(target)).unwrap();
                black_box(robot.saturate_rotation_first(&v).unwrap());
            }
        })
    });
    g.finish();

    let mut g = c.benchmark_group("odometry_256_measurements");
    let rims: Vec<_> = cmds.iter().map(|v| robot.rim_speeds(v)).collect();
    g.bench_function("crate_precomputed_pinv", |b| {
        b.iter(|| {
            for s in &rims {
                black_box(robot.odometry(black_box(s)));
            }
        })
    });
    g.bench_function("baseline_svd_solve_each_call", |b| {
        b.iter(|| {
            for s in &rims {
                let svd = j.clone().svd(true, true);
                let s = DVector::from_column_slice(s.as_slice());
                black_box(svd.solve(black_box(&s), 1e-12).unwrap());
            }
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
