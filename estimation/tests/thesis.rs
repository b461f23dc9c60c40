//! The thesis's results (ch. 6) and its gain correction, on simulated data.

use std::f64::consts::PI;

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rand_pcg::Pcg64Mcg;
use smallsize_estimation::{
    AugmentedEstimator, DelayCompensator, DelaySystem, GainSchedule, PoseNoise, spectral_radius,
    steady_state_kalman, thesis_literal_gain,
};
use smallsize_types::{FieldVelocity, Pose, wrap_angle};

const T: f64 = 1.0 / 60.0;

#[test]
fn thesis_gain_6_19_as_printed_is_unstable_and_the_discrete_gain_is_stable() {
    // D = 8, vision σ = 2 mm, 2 mm, 0.01 rad; velocity-tracking σ swept (m/s; heading 5×
    // that in rad/s). (6.19) as printed, L = PCᵀR̄⁻¹, is unstable as soon as the per-frame
    // process variance outweighs the vision variance (σ_v·T > σ_m: from about 0.3 m/s up);
    // the discrete gain L = APCᵀ(CPCᵀ + R̄)⁻¹ is stable for every noise level.
    let sys = DelaySystem::new(8, T).unwrap();
    let (a, c) = (sys.a(), sys.c());
    for sigma_v in [0.1, 0.3, 1.0, 3.0] {
        let noise = PoseNoise {
            velocity_std: [sigma_v, sigma_v, 5.0 * sigma_v],
            measurement_std: [0.002, 0.002, 0.01],
        };
        let model = sys.noise_model(&noise).unwrap();
        let k = steady_state_kalman(a.as_ref(), c.as_ref(), &model).unwrap();
        let literal = thesis_literal_gain(k.p.as_ref(), c.as_ref(), &model).unwrap();
        let rho_literal = spectral_radius((&a - &literal * &c).as_ref()).unwrap();
        let rho_discrete = spectral_radius((&a - &k.l * &c).as_ref()).unwrap();
        println!(
            "σ_v = {sigma_v} m/s: spectral radius of A − LC: (6.19) as printed {rho_literal:.3}, discrete {rho_discrete:.3}"
        );
        assert!(rho_discrete < 1.0, "{rho_discrete}");
        if sigma_v >= 0.3 {
            assert!(rho_literal > 1.0, "σ_v = {sigma_v}: {rho_literal}");
        }
    }
}

/// Simulated robot at 2.5 m/s on a circle of radius 2 m while turning at 1 rad/s; the true
/// velocity is the command plus white noise held over a frame (σ of `PoseNoise::TYPICAL`),
/// vision reports the pose `D` frames late with σ = 2 mm, 2 mm, 0.01 rad (heading wrapped).
struct Run {
    uncompensated_rms: f64,
    compensated_rms: f64,
}

fn simulate(
    seed: u64,
    drop_every: Option<usize>,
    jitter: bool,
    mut step: impl FnMut(Option<Pose>, FieldVelocity, f64) -> Pose,
) -> Run {
    let d = 8;
    let noise = PoseNoise::TYPICAL;
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let unit = Normal::new(0.0, 1.0).unwrap();
    let mut truth = Pose::new(2.0, 0.0, 0.0);
    let mut history: Vec<Pose> = vec![truth; d + 1];
    let (speed, radius) = (2.5, 2.0);
    let mut t: f64 = 0.0;
    let (mut unc, mut comp, mut n) = (0.0, 0.0, 0);
    for frame in 0..1200 {
        // Vision: the pose of D frames ago, noisy, heading wrapped to (−π, π].
        let seen = history[history.len() - 1 - d];
        let z = Pose::new(
            seen.x + noise.measurement_std[0] * unit.sample(&mut rng),
            seen.y + noise.measurement_std[1] * unit.sample(&mut rng),
            wrap_angle(seen.theta + noise.measurement_std[2] * unit.sample(&mut rng)),
        );
        let dropped = drop_every.is_some_and(|k| frame % k == k - 1);
        let dt = if jitter {
            T * (0.8 + 0.4 * rand_distr::Uniform::new(0.0, 1.0).unwrap().sample(&mut rng))
        } else {
            T
        };
        // Command: tangent velocity of the circle, 1 rad/s heading rate.
        let phase = t * speed / radius;
        let u = FieldVelocity::new(-speed * phase.sin(), speed * phase.cos(), 1.0);
        let estimate = step((!dropped).then_some(z), u, dt);
        if frame >= 120 {
            let e2 = |p: Pose| (p.x - truth.x).powi(2) + (p.y - truth.y).powi(2);
            unc += e2(z);
            comp += e2(estimate);
            n += 1;
        }
        // The true robot executes the command with velocity noise.
        truth = Pose::new(
            truth.x + dt * (u.linear.x + noise.velocity_std[0] * unit.sample(&mut rng)),
            truth.y + dt * (u.linear.y + noise.velocity_std[1] * unit.sample(&mut rng)),
            truth.theta + dt * (u.angular + noise.velocity_std[2] * unit.sample(&mut rng)),
        );
        history.push(truth);
        t += dt;
    }
    let _ = PI;
    Run { uncompensated_rms: (unc / n as f64).sqrt(), compensated_rms: (comp / n as f64).sqrt() }
}

#[test]
fn delay_compensation_brings_33_cm_under_1_cm() {
    let sys = DelaySystem::new(8, T).unwrap();
    let start = Pose::new(2.0, 0.0, 0.0);
    let mut aug = AugmentedEstimator::new(sys, &PoseNoise::TYPICAL, start).unwrap();
    let run = simulate(1, None, false, |z, u, dt| {
        if let Some(z) = z {
            aug.correct(z).unwrap();
        }
        let now = aug.estimate();
        aug.predict(u, dt).unwrap();
        now
    });
    println!(
        "augmented: uncompensated RMS {:.1} cm, compensated RMS {:.2} cm",
        100.0 * run.uncompensated_rms,
        100.0 * run.compensated_rms
    );
    // 8 frames × 2.5 m/s / 60 Hz = 33.3 cm.
    assert!((run.uncompensated_rms - 0.333).abs() < 0.01, "{}", run.uncompensated_rms);
    assert!(run.compensated_rms < 0.01, "{}", run.compensated_rms);
}

#[test]
fn reduced_compensator_handles_drops_and_jitter() {
    let sys = DelaySystem::new(8, T).unwrap();
    let start = Pose::new(2.0, 0.0, 0.0);
    for (drop_every, jitter) in
        [(None, false), (Some(17), false), (Some(17), true), (Some(2), true)]
    {
        let mut est =
            DelayCompensator::new(sys, &PoseNoise::TYPICAL, GainSchedule::TimeVarying, start)
                .unwrap();
        let run = simulate(2, drop_every, jitter, |z, u, dt| {
            if let Some(z) = z {
                est.correct(z).unwrap();
            }
            let now = est.estimate();
            est.predict(u, dt).unwrap();
            now
        });
        println!(
            "reduced, drop every {drop_every:?}, jitter {jitter}: uncompensated {:.1} cm, compensated {:.2} cm",
            100.0 * run.uncompensated_rms,
            100.0 * run.compensated_rms
        );
        assert!(run.uncompensated_rms > 0.25);
        assert!(run.compensated_rms < 0.01, "{}", run.compensated_rms);
    }
}
