//! The delay-augmented plant of thesis (6.8–6.13), its noise model and the closed-form
//! structure of its steady-state Kalman solution.
//!
//! Slot `i` of the augmented state holds `s(t−i)`, `i = 0…D`:
//! `A` = identity block on top, then a block shift (6.9); `B = T·[I 0 … 0]ᵀ` (the thesis's
//! `[I 0 … 0]ᵀ` with the input scaled so that `u` is a velocity); `C = [0 … 0 I]` (6.11).
//! Process noise enters the newest pose (`G = [I 0 … 0]ᵀ`), measurement noise the oldest.
//!
//! Structure (used by the reduced estimator, and checked against [`crate::solve_dare`]):
//! the predictor covariance is `P_ij = Π + min(D−i, D−j)·Q_w` where `Π` solves the
//! `3×3` random-walk DARE `Π(Π + R)⁻¹Π = Q_w`, and every block of the innovation gain `M`
//! equals `K = Π(Π + R)⁻¹`. With diagonal `Q_w`, `R` (the [`PoseNoise`] model) `Π` is
//! diagonal with `Π_k = (q_k + √(q_k² + 4 q_k r_k))/2`.
#![allow(non_snake_case)]

use faer::Mat;

use crate::EstimationError;
use crate::kalman::{Covariance, KalmanGains, NoiseModel};

/// Pose dimension: `[x, y, θ]`.
pub(crate) const POSE_DIM: usize = 3;

/// Noise of the pose plant, per coordinate `[x, y, θ]`, field frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseNoise {
    /// Standard deviation of the executed minus the commanded velocity, held over a frame:
    /// m/s, m/s, rad/s (each > 0). The per-frame process covariance is `diag(σ_v·dt)²`.
    pub velocity_std: [f64; 3],
    /// Standard deviation of the vision measurement: m, m, rad (each > 0).
    pub measurement_std: [f64; 3],
}

impl PoseNoise {
    /// SSL-Vision-like defaults: vision σ = 2 mm, 2 mm, 0.01 rad; velocity tracking
    /// σ = 0.1 m/s, 0.1 m/s, 0.5 rad/s.
    pub const TYPICAL: Self =
        Self { velocity_std: [0.1, 0.1, 0.5], measurement_std: [0.002, 0.002, 0.01] };

    pub(crate) fn validate(&self) -> Result<(), EstimationError> {
        for (&v, name) in self
            .velocity_std
            .iter()
            .zip(["velocity_std"; 3])
            .chain(self.measurement_std.iter().zip(["measurement_std"; 3]))
        {
            if !v.is_finite() {
                return Err(EstimationError::NonFinite { input: name });
            }
            if v <= 0.0 {
                return Err(EstimationError::OutOfRange { name, value: v, expected: "> 0" });
            }
        }
        Ok(())
    }

    /// Process variance of coordinate `k` over a step of `dt` seconds: `(σ_v,k·dt)²`.
    pub(crate) fn process_variance(&self, k: usize, dt: f64) -> f64 {
        (self.velocity_std[k] * dt).powi(2)
    }

    /// Measurement variance of coordinate `k`: `σ_m,k²`.
    pub(crate) fn measurement_variance(&self, k: usize) -> f64 {
        self.measurement_std[k].powi(2)
    }
}

/// Steady-state predictor variance `Π` of a random walk with per-step variance `q` observed
/// with noise variance `r`: the positive root of `Π² = q(Π + r)`.
pub(crate) fn random_walk_variance(q: f64, r: f64) -> f64 {
    // Π = (q + √(q² + 4qr))/2, written to avoid cancellation.
    0.5 * (q + (q * q + 4.0 * q * r).sqrt())
}

/// The plant `s(t+1) = s(t) + T·u(t)` augmented with `D` frames of measurement delay,
/// state `s_a(t) = [s(t), s(t−1), …, s(t−D)]` of dimension `m = 3(D + 1)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DelaySystem {
    delay: usize,
    period: f64,
}

impl DelaySystem {
    /// A system with `delay` frames of latency and frame period `period` (s, > 0).
    ///
    /// # Errors
    /// [`EstimationError::InvalidPeriod`] if `period` is not positive and finite.
    pub fn new(delay: usize, period: f64) -> Result<Self, EstimationError> {
        if !(period.is_finite() && period > 0.0) {
            return Err(EstimationError::InvalidPeriod { period });
        }
        Ok(Self { delay, period })
    }

    /// Delay `D`, frames.
    pub fn delay(&self) -> usize {
        self.delay
    }

    /// Frame period `T`, s.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// State dimension `m = 3(D + 1)`.
    pub fn state_dim(&self) -> usize {
        POSE_DIM * (self.delay + 1)
    }

    /// `A` (m×m, 6.9): `s(t)` keeps itself, slot `i` takes slot `i−1`. Singular for `D ≥ 1`.
    pub fn a(&self) -> Mat<f64> {
        let m = self.state_dim();
        Mat::from_fn(m, m, |i, j| {
            let top = i < POSE_DIM && j == i;
            let shift = i >= POSE_DIM && j + POSE_DIM == i;
            if top || shift { 1.0 } else { 0.0 }
        })
    }

    /// `B = T·[I 0 … 0]ᵀ` (m×3, 6.10, s): input `u = [vx, vy, ω]` in m/s, m/s, rad/s.
    pub fn b(&self) -> Mat<f64> {
        let m = self.state_dim();
        Mat::from_fn(m, POSE_DIM, |i, j| if i == j { self.period } else { 0.0 })
    }

    /// `C = [0 … 0 I]` (3×m, 6.11): the camera sees `s(t−D)`.
    pub fn c(&self) -> Mat<f64> {
        let m = self.state_dim();
        let off = m - POSE_DIM;
        Mat::from_fn(POSE_DIM, m, |i, j| if j == off + i { 1.0 } else { 0.0 })
    }

    /// `G = [I 0 … 0]ᵀ` (m×3): process noise enters the newest pose.
    pub fn g(&self) -> Mat<f64> {
        let m = self.state_dim();
        Mat::from_fn(m, POSE_DIM, |i, j| if i == j { 1.0 } else { 0.0 })
    }

    /// The noise model (6.14–6.15) for one frame `T`: `G` as [`Self::g`], `H = 0`, `N = 0`,
    /// `Q = diag(σ_v·T)²` (m², m², rad²), `R = diag(σ_m)²`.
    ///
    /// # Errors
    /// [`EstimationError::OutOfRange`]/[`EstimationError::NonFinite`] for a bad deviation.
    pub fn noise_model(&self, noise: &PoseNoise) -> Result<NoiseModel, EstimationError> {
        noise.validate()?;
        let T = self.period;
        let q = Covariance::from_std_devs(&noise.velocity_std.map(|s| s * T))?;
        let r = Covariance::from_std_devs(&noise.measurement_std)?;
        NoiseModel::uncorrelated(self.g().as_ref(), q, r)
    }

    /// The steady-state predictor covariance `P` (m×m) from the closed form
    /// `P_ij = Π + min(D−i, D−j)·Q_w` (no Riccati iteration).
    ///
    /// # Errors
    /// As [`Self::noise_model`].
    pub fn structured_covariance(&self, noise: &PoseNoise) -> Result<Mat<f64>, EstimationError> {
        noise.validate()?;
        let D = self.delay;
        let m = self.state_dim();
        let mut P = Mat::zeros(m, m);
        for k in 0..POSE_DIM {
            let q = noise.process_variance(k, self.period);
            let pi = random_walk_variance(q, noise.measurement_variance(k));
            for i in 0..=D {
                for j in 0..=D {
                    P[(POSE_DIM * i + k, POSE_DIM * j + k)] = pi + (D - i.max(j)) as f64 * q;
                }
            }
        }
        Ok(P)
    }

    /// The steady-state Kalman estimator of this system from its closed-form structure,
    /// without a Riccati iteration (its cost is in `BENCHMARKS.md`): the same
    /// `L`, `M`, `P`, `Z` as [`crate::steady_state_kalman`] on [`Self::noise_model`]
    /// (`iterations` = 0, `relative_residual` = the DARE residual of the closed form).
    ///
    /// Per coordinate `k` with `q = (σ_v,k T)²`, `r = σ_m,k²`, `Π = (q + √(q² + 4qr))/2`:
    /// `P_ij = Π + min(D−i, D−j)q`, every block of `M` is `Π/(Π + r)`, `L = AM`,
    /// `Z_ij = Πr/(Π + r) + min(D−i, D−j)q`.
    ///
    /// # Errors
    /// As [`Self::noise_model`].
    pub fn kalman_gains(&self, noise: &PoseNoise) -> Result<KalmanGains, EstimationError> {
        noise.validate()?;
        let D = self.delay;
        let m = self.state_dim();
        let mut P = Mat::zeros(m, m);
        let mut Z = Mat::zeros(m, m);
        let mut M = Mat::zeros(m, POSE_DIM);
        for k in 0..POSE_DIM {
            let q = noise.process_variance(k, self.period);
            let r = noise.measurement_variance(k);
            let pi = random_walk_variance(q, r);
            let gain = pi / (pi + r);
            for i in 0..=D {
                M[(POSE_DIM * i + k, k)] = gain;
                for j in 0..=D {
                    let walk = (D - i.max(j)) as f64 * q;
                    P[(POSE_DIM * i + k, POSE_DIM * j + k)] = pi + walk;
                    Z[(POSE_DIM * i + k, POSE_DIM * j + k)] = pi * r / (pi + r) + walk;
                }
            }
        }
        // L = A M: slot 0 keeps its gain, slot i takes slot i−1's (all equal here).
        let L = &self.a() * &M;
        let model = self.noise_model(noise)?;
        let relative_residual = crate::dare_residual(
            self.a().transpose(),
            self.c().transpose(),
            model.process_covariance().as_ref(),
            model.r_bar().as_ref(),
            None,
            P.as_ref(),
        )?;
        Ok(KalmanGains { l: L, m: M, p: P, z: Z, iterations: 0, relative_residual })
    }

    /// The steady-state innovation gain of the oldest pose, per coordinate:
    /// `K_k = Π_k/(Π_k + r_k)` (dimensionless, in `(0, 1)`). Every block of `M` equals it.
    ///
    /// # Errors
    /// As [`Self::noise_model`].
    pub fn structured_gain(&self, noise: &PoseNoise) -> Result<[f64; 3], EstimationError> {
        noise.validate()?;
        Ok(core::array::from_fn(|k| {
            let r = noise.measurement_variance(k);
            let pi = random_walk_variance(noise.process_variance(k, self.period), r);
            pi / (pi + r)
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{solve_dare, spectral_radius, steady_state_kalman};
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn state_dimension_is_three_per_stored_pose(d in 0usize..200, t in 1e-4f64..1.0) {
            let sys = DelaySystem::new(d, t).unwrap();
            prop_assert_eq!(sys.state_dim(), 3 * (d + 1));
        }

        #[test]
        fn non_positive_periods_are_rejected(t in -1.0f64..=0.0) {
            prop_assert!(DelaySystem::new(8, t).is_err());
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        #[test]
        fn closed_form_structure_solves_the_dare(
            d in 0usize..12,
            sv in proptest::array::uniform3(0.01f64..2.0),
            sm in proptest::array::uniform3(0.0005f64..0.05),
        ) {
            let sys = DelaySystem::new(d, 1.0 / 60.0).unwrap();
            let noise = PoseNoise { velocity_std: sv, measurement_std: sm };
            let model = sys.noise_model(&noise).unwrap();
            let (a, c) = (sys.a(), sys.c());
            let gq = model.process_covariance();
            let sol = solve_dare(a.transpose(), c.transpose(), gq.as_ref(),
                model.r_bar().as_ref(), None).unwrap();
            // Each coordinate is a delay chain that the solver recognises for D ≥ 1 (x and y
            // are identical only when their noise is).
            prop_assert_eq!(sol.blocks(), 3);
            if d > 0 {
                prop_assert_eq!(sol.closed_form_blocks(), sol.distinct_blocks());
            }
            let p = sys.structured_covariance(&noise).unwrap();
            let err = (sol.x() - &p).norm_l2() / p.norm_l2();
            prop_assert!(err < 1e-10, "relative difference {err}");
            let k = steady_state_kalman(a.as_ref(), c.as_ref(), &model).unwrap();
            let gain = sys.structured_gain(&noise).unwrap();
            for i in 0..=d {
                for axis in 0..3 {
                    let mi = k.m[(3 * i + axis, axis)];
                    prop_assert!((mi - gain[axis]).abs() < 1e-9, "{mi} vs {}", gain[axis]);
                }
            }
            let acl = &a - &k.l * &c;
            prop_assert!(spectral_radius(acl.as_ref()).unwrap() < 1.0);
            let closed = sys.kalman_gains(&noise).unwrap();
            for (x, y, name) in [(&closed.l, &k.l, "L"), (&closed.m, &k.m, "M"), (&closed.p, &k.p, "P"), (&closed.z, &k.z, "Z")] {
                let err = (x - y).norm_l2() / y.norm_l2();
                prop_assert!(err < 1e-9, "{name}: {err}");
            }
            prop_assert!(closed.relative_residual < 1e-13);
        }
    }

    #[test]
    fn bad_noise_is_rejected() {
        let sys = DelaySystem::new(8, 1.0 / 60.0).unwrap();
        let mut noise = PoseNoise::TYPICAL;
        noise.measurement_std[2] = 0.0;
        assert!(matches!(sys.noise_model(&noise), Err(EstimationError::OutOfRange { .. })));
        noise.measurement_std[2] = f64::NAN;
        assert!(matches!(sys.structured_gain(&noise), Err(EstimationError::NonFinite { .. })));
    }
}
