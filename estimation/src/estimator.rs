//! Delay-compensated pose estimators: the thesis's augmented-state Kalman estimator and a
//! reduced form with the same output and O(1) work per frame.
//!
//! Per frame `t` the caller
//! 1. passes the vision pose, if one arrived, to `correct`: it measures `s(t−D)`;
//! 2. reads `estimate()`, the compensated current pose `ŝ(t|t)`, to compute the command;
//! 3. passes the commanded field-frame velocity and the time it is applied to `predict`.
//!
//! A dropped vision frame is a frame without step 1 (prediction only). The heading is
//! unwrapped internally: the innovation `θ_z − θ̂` is wrapped to `(−π, π]`, so a measurement
//! that jumps from `+π` to `−π` is a small step; [`Pose::theta`] of an estimate is wrapped.
//! [`Pose`], [`FieldVelocity`] and [`wrap_angle`] are `smallsize_types`'.
#![allow(non_snake_case)]

use faer::{Col, Mat};
use smallsize_types::{FieldVelocity, Pose, wrap_angle};

use crate::EstimationError;
use crate::delay::{DelaySystem, POSE_DIM, PoseNoise, random_walk_variance};
use crate::kalman::steady_state_kalman;

fn check_pose(pose: Pose, input: &'static str) -> Result<(), EstimationError> {
    if pose.is_finite() { Ok(()) } else { Err(EstimationError::NonFinite { input }) }
}

fn check_step(u: FieldVelocity, dt: f64) -> Result<(), EstimationError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(EstimationError::InvalidPeriod { period: dt });
    }
    if u.is_finite() { Ok(()) } else { Err(EstimationError::NonFinite { input: "velocity" }) }
}

/// Innovation `z − ŝ` with the heading difference wrapped to `(−π, π]`.
fn innovation(z: [f64; 3], predicted: [f64; 3]) -> [f64; 3] {
    [z[0] - predicted[0], z[1] - predicted[1], wrap_angle(z[2] - predicted[2])]
}

/// The thesis's estimator on the augmented state `s_a = [s(t), …, s(t−D)]` (m = 3(D+1)),
/// with the steady-state gain `M` from [`steady_state_kalman`] (and so from the DARE).
///
/// Correction `ŝ_a ← ŝ_a + M(z − Cŝ_a)`; prediction `ŝ_a ← Aŝ_a + G·dt·u`, a dense m×m
/// product as written in (6.12). A `dt` other than the design period `T` scales the input
/// exactly; the gain stays the one designed for `T` (an approximation; the reduced
/// [`DelayCompensator`] with [`GainSchedule::TimeVarying`] honours `dt` in the gain too).
#[derive(Debug, Clone)]
pub struct AugmentedEstimator {
    system: DelaySystem,
    A: Mat<f64>,
    M: Mat<f64>,
    state: Col<f64>,
    scratch: Col<f64>,
}

impl AugmentedEstimator {
    /// An estimator for `system` with noise `noise`, every stored pose set to `initial`.
    ///
    /// # Errors
    /// Bad noise, a non-finite initial pose, or DARE failure.
    pub fn new(
        system: DelaySystem,
        noise: &PoseNoise,
        initial: Pose,
    ) -> Result<Self, EstimationError> {
        check_pose(initial, "initial")?;
        let model = system.noise_model(noise)?;
        let A = system.a();
        let gains = steady_state_kalman(A.as_ref(), system.c().as_ref(), &model)?;
        let m = system.state_dim();
        let init = initial.to_array();
        let state = Col::from_fn(m, |i| init[i % POSE_DIM]);
        Ok(Self { system, A, M: gains.m, state, scratch: Col::zeros(m) })
    }

    /// The system this estimator was designed for.
    pub fn system(&self) -> DelaySystem {
        self.system
    }

    /// The innovation gain `M` (m×3).
    pub fn gain(&self) -> &Mat<f64> {
        &self.M
    }

    fn slot(&self, i: usize) -> [f64; 3] {
        core::array::from_fn(|k| self.state[POSE_DIM * i + k])
    }

    /// Corrects with a vision pose that measures `s(t−D)` (m, m, rad, any heading branch).
    ///
    /// # Errors
    /// [`EstimationError::NonFinite`] (`"measurement"`); the state is then unchanged.
    pub fn correct(&mut self, measurement: Pose) -> Result<Pose, EstimationError> {
        check_pose(measurement, "measurement")?;
        let e = innovation(measurement.to_array(), self.slot(self.system.delay()));
        // ŝ_a ← ŝ_a + M e
        for k in 0..POSE_DIM {
            for i in 0..self.state.nrows() {
                self.state[i] += self.M[(i, k)] * e[k];
            }
        }
        Ok(self.estimate())
    }

    /// Advances one frame with command `u` applied for `dt` seconds (> 0).
    ///
    /// # Errors
    /// [`EstimationError::InvalidPeriod`] or [`EstimationError::NonFinite`]; state unchanged.
    pub fn predict(&mut self, u: FieldVelocity, dt: f64) -> Result<(), EstimationError> {
        check_step(u, dt)?;
        // ŝ_a ← A ŝ_a + G dt u
        faer::linalg::matmul::matmul(
            self.scratch.as_mut(),
            faer::Accum::Replace,
            self.A.as_ref(),
            self.state.as_ref(),
            1.0,
            faer::Par::Seq,
        );
        core::mem::swap(&mut self.state, &mut self.scratch);
        let d = u.displacement(dt);
        for k in 0..POSE_DIM {
            self.state[k] += d[k];
        }
        Ok(())
    }

    /// The compensated current pose `ŝ(t)` (heading wrapped to `(−π, π]`).
    pub fn estimate(&self) -> Pose {
        let s = self.slot(0);
        Pose::new(s[0], s[1], wrap_angle(s[2]))
    }

    /// The filtered estimate of the pose the camera sees, `ŝ(t−D)` (heading wrapped).
    pub fn delayed_estimate(&self) -> Pose {
        let s = self.slot(self.system.delay());
        Pose::new(s[0], s[1], wrap_angle(s[2]))
    }
}

/// How [`DelayCompensator`] computes its gain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GainSchedule {
    /// The steady-state gain designed for the nominal period `T`: identical output to
    /// [`AugmentedEstimator`].
    SteadyState,
    /// A per-coordinate Kalman variance propagated with the actual `dt` of each frame and
    /// grown over dropped frames; equals [`GainSchedule::SteadyState`] when every frame
    /// lasts `T` and carries a measurement.
    TimeVarying,
}

/// The reduced delay compensator: a filtered estimate of `s(t−D)` plus the stored
/// displacements `dt·u` of the last `D` frames replayed forward,
/// `ŝ(t) = ŝ(t−D) + Σ dt·u`. O(1) work and memory `O(D)` per robot, no m×m matrix.
#[derive(Debug, Clone)]
pub struct DelayCompensator {
    noise: PoseNoise,
    schedule: GainSchedule,
    steady_gain: [f64; 3],
    /// Predictor variance of `s(t−D)` per coordinate (m², m², rad²).
    variance: [f64; 3],
    /// Estimate of `s(t−D)`, heading unwrapped.
    oldest: [f64; 3],
    /// Ring buffer of the last `D` frames: displacement (m, m, rad) and its `dt` (s).
    pending: Vec<([f64; 3], f64)>,
    head: usize,
    sum: [f64; 3],
}

impl DelayCompensator {
    /// A compensator for `system` with noise `noise`, at rest at `initial` (the `D` stored
    /// displacements are zero).
    ///
    /// # Errors
    /// Bad noise or a non-finite initial pose.
    pub fn new(
        system: DelaySystem,
        noise: &PoseNoise,
        schedule: GainSchedule,
        initial: Pose,
    ) -> Result<Self, EstimationError> {
        noise.validate()?;
        check_pose(initial, "initial")?;
        let T = system.period();
        let steady_gain = system.structured_gain(noise)?;
        let variance = core::array::from_fn(|k| {
            random_walk_variance(noise.process_variance(k, T), noise.measurement_variance(k))
        });
        Ok(Self {
            noise: *noise,
            schedule,
            steady_gain,
            variance,
            oldest: initial.to_array(),
            pending: vec![([0.0; 3], T); system.delay()],
            head: 0,
            sum: [0.0; 3],
        })
    }

    /// Corrects with a vision pose that measures `s(t−D)` (m, m, rad, any heading branch).
    ///
    /// # Errors
    /// [`EstimationError::NonFinite`] (`"measurement"`); the state is then unchanged.
    pub fn correct(&mut self, measurement: Pose) -> Result<Pose, EstimationError> {
        check_pose(measurement, "measurement")?;
        let e = innovation(measurement.to_array(), self.oldest);
        for k in 0..POSE_DIM {
            let gain = match self.schedule {
                GainSchedule::SteadyState => self.steady_gain[k],
                GainSchedule::TimeVarying => {
                    // K = σ²/(σ² + r), σ² ← (1 − K)σ²
                    let r = self.noise.measurement_variance(k);
                    let gain = self.variance[k] / (self.variance[k] + r);
                    self.variance[k] *= 1.0 - gain;
                    gain
                }
            };
            self.oldest[k] += gain * e[k];
        }
        Ok(self.estimate())
    }

    /// Advances one frame with command `u` applied for `dt` seconds (> 0).
    ///
    /// # Errors
    /// [`EstimationError::InvalidPeriod`] or [`EstimationError::NonFinite`]; state unchanged.
    pub fn predict(&mut self, u: FieldVelocity, dt: f64) -> Result<(), EstimationError> {
        check_step(u, dt)?;
        let d = u.displacement(dt);
        let (leaving, leaving_dt) = if self.pending.is_empty() {
            (d, dt)
        } else {
            let old = core::mem::replace(&mut self.pending[self.head], (d, dt));
            self.head += 1;
            for k in 0..POSE_DIM {
                self.sum[k] += d[k] - old.0[k];
            }
            if self.head == self.pending.len() {
                // Re-sum once per D frames so rounding does not drift (amortised O(1)).
                self.head = 0;
                self.sum = [0.0; 3];
                for (p, _) in &self.pending {
                    for k in 0..POSE_DIM {
                        self.sum[k] += p[k];
                    }
                }
            }
            old
        };
        // ŝ(t−D+1) = ŝ(t−D) + dt·u(t−D); σ² += (σ_v dt)²
        for k in 0..POSE_DIM {
            self.oldest[k] += leaving[k];
            if self.schedule == GainSchedule::TimeVarying {
                self.variance[k] += self.noise.process_variance(k, leaving_dt);
            }
        }
        Ok(())
    }

    /// The compensated current pose `ŝ(t) = ŝ(t−D) + Σ dt·u` (heading wrapped).
    pub fn estimate(&self) -> Pose {
        let s: [f64; 3] = core::array::from_fn(|k| self.oldest[k] + self.sum[k]);
        Pose::new(s[0], s[1], wrap_angle(s[2]))
    }

    /// The filtered estimate of the pose the camera sees, `ŝ(t−D)` (heading wrapped).
    pub fn delayed_estimate(&self) -> Pose {
        let s = self.oldest;
        Pose::from_array([s[0], s[1], wrap_angle(s[2])])
    }

    /// Current predictor standard deviation of `s(t−D)` per coordinate (m, m, rad); the
    /// compensated pose adds the process noise of the `D` replayed frames.
    pub fn delayed_std(&self) -> [f64; 3] {
        self.variance.map(f64::sqrt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64Mcg;
    use std::f64::consts::PI;

    // Pins the shared `smallsize_types::wrap_angle` (this crate's own before the vocabulary
    // crate) that the innovation and the estimates wrap the heading with.
    #[test]
    fn wrap_angle_range() {
        for k in -20..20 {
            let a = k as f64 * 0.77;
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI);
            assert!(
                ((a - w) / (2.0 * PI)).fract().abs() < 1e-12
                    || ((a - w) / (2.0 * PI)).fract().abs() > 1.0 - 1e-12
            );
        }
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
    }

    #[test]
    fn non_finite_input_is_rejected_and_state_kept() {
        let sys = DelaySystem::new(4, 1.0 / 60.0).unwrap();
        let mut c = DelayCompensator::new(
            sys,
            &PoseNoise::TYPICAL,
            GainSchedule::TimeVarying,
            Pose::default(),
        )
        .unwrap();
        let before = c.estimate();
        assert_eq!(
            c.correct(Pose::new(f64::NAN, 0.0, 0.0)),
            Err(EstimationError::NonFinite { input: "measurement" })
        );
        assert!(c.predict(FieldVelocity::new(f64::INFINITY, 0.0, 0.0), 0.01).is_err());
        assert!(c.predict(FieldVelocity::default(), 0.0).is_err());
        assert_eq!(c.estimate(), before);
        let mut a = AugmentedEstimator::new(sys, &PoseNoise::TYPICAL, Pose::default()).unwrap();
        assert!(a.correct(Pose::new(0.0, f64::NAN, 0.0)).is_err());
        assert_eq!(a.estimate(), before);
    }

    #[test]
    fn heading_wrap_is_a_small_step() {
        let sys = DelaySystem::new(2, 1.0 / 60.0).unwrap();
        let mut c = DelayCompensator::new(
            sys,
            &PoseNoise::TYPICAL,
            GainSchedule::SteadyState,
            Pose::new(0.0, 0.0, PI - 0.01),
        )
        .unwrap();
        // Measurement on the other branch, 0.02 rad further counter-clockwise.
        c.correct(Pose::new(0.0, 0.0, -PI + 0.01)).unwrap();
        let theta = c.estimate().theta;
        let step = wrap_angle(theta - (PI - 0.01));
        assert!(step > 0.0 && step < 0.02, "{step}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        #[test]
        fn reduced_equals_augmented(seed in any::<u64>(), d in 0usize..12, drop in 0.0f64..0.5) {
            let mut rng = Pcg64Mcg::seed_from_u64(seed);
            let sys = DelaySystem::new(d, 1.0 / 60.0).unwrap();
            let noise = PoseNoise::TYPICAL;
            let start = Pose::new(rng.random_range(-4.0..4.0), rng.random_range(-3.0..3.0),
                rng.random_range(-PI..PI));
            let mut aug = AugmentedEstimator::new(sys, &noise, start).unwrap();
            let mut red = DelayCompensator::new(sys, &noise, GainSchedule::SteadyState, start)
                .unwrap();
            for _ in 0..300 {
                if rng.random::<f64>() >= drop {
                    let z = Pose::new(rng.random_range(-4.0..4.0), rng.random_range(-3.0..3.0),
                        rng.random_range(-PI..PI));
                    aug.correct(z).unwrap();
                    red.correct(z).unwrap();
                }
                let (ea, er) = (aug.estimate(), red.estimate());
                prop_assert!((ea.x - er.x).abs() < 1e-9 && (ea.y - er.y).abs() < 1e-9);
                prop_assert!(wrap_angle(ea.theta - er.theta).abs() < 1e-9);
                let u = FieldVelocity::new(rng.random_range(-3.0..3.0),
                    rng.random_range(-3.0..3.0), rng.random_range(-10.0..10.0));
                let dt = rng.random_range(0.01..0.04);
                aug.predict(u, dt).unwrap();
                red.predict(u, dt).unwrap();
            }
        }

        #[test]
        fn time_varying_variance_stays_positive_and_bounded(
            seed in any::<u64>(), drop in 0.0f64..0.9,
        ) {
            let mut rng = Pcg64Mcg::seed_from_u64(seed);
            let sys = DelaySystem::new(8, 1.0 / 60.0).unwrap();
            let mut c = DelayCompensator::new(sys, &PoseNoise::TYPICAL,
                GainSchedule::TimeVarying, Pose::default()).unwrap();
            for _ in 0..2000 {
                if rng.random::<f64>() >= drop {
                    c.correct(Pose::new(0.0, 0.0, 0.0)).unwrap();
                    // After a correction σ ≤ the measurement σ.
                    for (s, m) in c.delayed_std().iter().zip(PoseNoise::TYPICAL.measurement_std) {
                        prop_assert!(*s > 0.0 && *s <= m * (1.0 + 1e-12));
                    }
                }
                c.predict(FieldVelocity::default(), rng.random_range(0.005..0.05)).unwrap();
            }
        }
    }

    #[test]
    fn time_varying_equals_steady_state_at_nominal_rate() {
        let sys = DelaySystem::new(8, 1.0 / 60.0).unwrap();
        let n = PoseNoise::TYPICAL;
        let mut a =
            DelayCompensator::new(sys, &n, GainSchedule::SteadyState, Pose::default()).unwrap();
        let mut b =
            DelayCompensator::new(sys, &n, GainSchedule::TimeVarying, Pose::default()).unwrap();
        let mut rng = Pcg64Mcg::seed_from_u64(7);
        for _ in 0..500 {
            let z = Pose::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), 0.3);
            a.correct(z).unwrap();
            b.correct(z).unwrap();
            let u = FieldVelocity::new(1.0, -0.5, 2.0);
            a.predict(u, 1.0 / 60.0).unwrap();
            b.predict(u, 1.0 / 60.0).unwrap();
        }
        let (ea, eb) = (a.estimate(), b.estimate());
        assert!((ea.x - eb.x).abs() < 1e-12 && (ea.y - eb.y).abs() < 1e-12);
    }

    /// Issue #12, numerical faults: the delay compensator's (and the augmented
    /// estimator's) constructors reject NaN and non-positive (indefinite) noise, a
    /// non-finite initial pose and a bad period with typed errors.
    #[test]
    fn constructor_faults_are_typed_errors() {
        for period in [0.0, -1.0 / 60.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                DelaySystem::new(8, period),
                Err(EstimationError::InvalidPeriod { .. })
            ));
        }
        let sys = DelaySystem::new(8, 1.0 / 60.0).unwrap();
        let schedule = GainSchedule::TimeVarying;
        let mut nan = PoseNoise::TYPICAL;
        nan.velocity_std[1] = f64::NAN;
        let mut negative = PoseNoise::TYPICAL;
        negative.measurement_std[2] = -0.01;
        let mut zero = PoseNoise::TYPICAL;
        zero.measurement_std[0] = 0.0;
        for (noise, want) in [
            (nan, EstimationError::NonFinite { input: "velocity_std" }),
            (
                negative,
                EstimationError::OutOfRange {
                    name: "measurement_std",
                    value: -0.01,
                    expected: "> 0",
                },
            ),
            (
                zero,
                EstimationError::OutOfRange {
                    name: "measurement_std",
                    value: 0.0,
                    expected: "> 0",
                },
            ),
        ] {
            let got = DelayCompensator::new(sys, &noise, schedule, Pose::default());
            assert_eq!(got.unwrap_err(), want);
            let got = AugmentedEstimator::new(sys, &noise, Pose::default());
            assert_eq!(got.unwrap_err(), want);
        }
        let bad_pose = Pose::new(0.0, f64::INFINITY, 0.0);
        assert_eq!(
            DelayCompensator::new(sys, &PoseNoise::TYPICAL, schedule, bad_pose).unwrap_err(),
            EstimationError::NonFinite { input: "initial" }
        );
        assert_eq!(
            AugmentedEstimator::new(sys, &PoseNoise::TYPICAL, bad_pose).unwrap_err(),
            EstimationError::NonFinite { input: "initial" }
        );
        let mut c =
            DelayCompensator::new(sys, &PoseNoise::TYPICAL, schedule, Pose::default()).unwrap();
        for dt in [f64::NAN, -0.01, f64::INFINITY] {
            assert!(matches!(
                c.predict(FieldVelocity::default(), dt),
                Err(EstimationError::InvalidPeriod { .. })
            ));
        }
        assert!(c.estimate().x.is_finite());
    }
}
