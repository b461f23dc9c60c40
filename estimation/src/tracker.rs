//! A constant-velocity tracker for poses seen without commands (a recorded log, an
//! opponent): per coordinate `x`, `y`, `θ` the state `[p, v]` with `p(t+T) = p + T·v`,
//! `v(t+T) = v + w`, `w` white acceleration noise (`G = [T²/2, T]ᵀ`), the camera measuring
//! `p`. The gains come from [`steady_state_kalman`] (this crate's DARE).
//!
//! Camera frames do not arrive on a grid (cameras at about 30 Hz, interleaved, frames
//! dropped) and one steady-state gain assumes a fixed period, so [`TrackerGains`] holds
//! the gains for intervals of `k · grid_s`, `k = 1…max_steps`; each correction uses the gain
//! of its own interval rounded to the grid, and the prediction the exact interval. A longer
//! interval (a robot that left the view) restarts the track.
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | `p` | position `[x, y, θ unwrapped]` | m, m, rad |
//! | `v` | velocity `[ẋ, ẏ, θ̇]` | m/s, m/s, rad/s |
//! | `ν = z − p⁻` | innovation | m, m, rad |
//! | `S = P⁻ₚₚ + σ²_meas` | innovation variance per coordinate | m², m², rad² |

use faer::Mat;
use smallsize_types::wrap_angle;

use crate::{Covariance, EstimationError, NoiseModel, steady_state_kalman};

/// The tracker's noise: white acceleration and measurement σ per coordinate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerNoise {
    /// σ of the white acceleration, m/s², m/s², rad/s² (> 0).
    pub acceleration_std: [f64; 3],
    /// σ of the vision measurement, m, m, rad (> 0).
    pub measurement_std: [f64; 3],
}

impl TrackerNoise {
    /// SSL-Vision on a lab field: 3 mm and 0.02 rad measurement noise, robots that change
    /// speed by up to 4 m/s² and turn rate by 30 rad/s² between frames.
    pub const VISION: Self =
        Self { acceleration_std: [4.0, 4.0, 30.0], measurement_std: [0.003, 0.003, 0.02] };
}

/// The gains of one interval, per coordinate: position gain, velocity gain and the
/// innovation variance `S`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisGain {
    /// Gain from the innovation to the position, dimensionless.
    pub position: f64,
    /// Gain from the innovation to the velocity, 1/s.
    pub velocity: f64,
    /// Innovation variance `S`, m² (rad² for the heading).
    pub innovation_variance: f64,
}

/// Steady-state gains for intervals on a grid (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct TrackerGains {
    grid_s: f64,
    /// Entry `k − 1` for an interval of `k · grid_s`.
    buckets: Vec<[AxisGain; 3]>,
}

impl TrackerGains {
    /// The gains for intervals `grid_s, 2·grid_s, …, max_steps·grid_s` (s).
    ///
    /// # Errors
    /// [`EstimationError::InvalidPeriod`] for a grid that is not finite and > 0,
    /// [`EstimationError::OutOfRange`] for `max_steps = 0`, the noise checks of
    /// [`Covariance::from_std_devs`], and any error of [`steady_state_kalman`].
    #[allow(non_snake_case)]
    pub fn new(
        noise: &TrackerNoise,
        grid_s: f64,
        max_steps: usize,
    ) -> Result<Self, EstimationError> {
        if !(grid_s.is_finite() && grid_s > 0.0) {
            return Err(EstimationError::InvalidPeriod { period: grid_s });
        }
        if max_steps == 0 {
            return Err(EstimationError::OutOfRange {
                name: "max_steps",
                value: 0.0,
                expected: "≥ 1",
            });
        }
        let q = Covariance::from_std_devs(&noise.acceleration_std)?;
        let r = Covariance::from_std_devs(&noise.measurement_std)?;
        let mut buckets = Vec::with_capacity(max_steps);
        for k in 1..=max_steps {
            let T = k as f64 * grid_s;
            // State [x, vx, y, vy, θ, ω]; A = blockdiag([1 T; 0 1]), C picks the positions.
            let A = Mat::from_fn(6, 6, |i, j| match (i, j) {
                _ if i == j => 1.0,
                _ if i % 2 == 0 && j == i + 1 => T,
                _ => 0.0,
            });
            let C = Mat::from_fn(3, 6, |i, j| if j == 2 * i { 1.0 } else { 0.0 });
            // G = blockdiag([T²/2, T]ᵀ): white acceleration held over the interval.
            let G = Mat::from_fn(6, 3, |i, j| match (i / 2 == j, i % 2) {
                (true, 0) => 0.5 * T * T,
                (true, _) => T,
                _ => 0.0,
            });
            let model = NoiseModel::uncorrelated(G.as_ref(), q.clone(), r.clone())?;
            let gains = steady_state_kalman(A.as_ref(), C.as_ref(), &model)?;
            buckets.push(std::array::from_fn(|axis| AxisGain {
                position: gains.m[(2 * axis, axis)],
                velocity: gains.m[(2 * axis + 1, axis)],
                innovation_variance: gains.p[(2 * axis, 2 * axis)]
                    + noise.measurement_std[axis].powi(2),
            }));
        }
        Ok(Self { grid_s, buckets })
    }

    /// The grid step, s.
    pub fn grid_s(&self) -> f64 {
        self.grid_s
    }

    /// The longest interval a track bridges, s (`max_steps · grid_s`).
    pub fn max_interval_s(&self) -> f64 {
        self.buckets.len() as f64 * self.grid_s
    }

    /// The gains for an interval of `dt` s rounded to the grid; `None` beyond
    /// [`TrackerGains::max_interval_s`] or for a `dt` that is not finite and > 0.
    pub fn for_interval(&self, dt: f64) -> Option<&[AxisGain; 3]> {
        if !(dt.is_finite() && dt > 0.0) {
            return None;
        }
        let steps = (dt / self.grid_s).round();
        if steps > self.buckets.len() as f64 {
            return None;
        }
        self.buckets.get((steps as usize).clamp(1, self.buckets.len()) - 1)
    }
}

/// What one measurement did to a track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TrackerUpdate {
    /// Predicted over `dt` and corrected.
    Corrected {
        /// Interval since the last measurement, s.
        dt: f64,
        /// `ν = z − p⁻`, m, m, rad (heading wrapped against the prediction).
        innovation: [f64; 3],
        /// `Σ νₖ²/Sₖ`, dimensionless (3 on average for a consistent filter).
        nis: f64,
    },
    /// A measurement with the same time as the last: ignored.
    Simultaneous,
    /// A measurement older than the last: ignored.
    Late,
    /// An interval beyond the gain table (or a clock that went back a non-finite way):
    /// the track restarted from the measurement.
    Restarted,
}

/// One object's constant-velocity track (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct ConstantVelocityTracker {
    p: [f64; 3],
    v: [f64; 3],
    t: f64,
}

impl ConstantVelocityTracker {
    /// A track that starts at rest at the measurement `z = [x, y, θ]` (m, m, rad) taken at
    /// `t` (s).
    pub fn new(t: f64, z: [f64; 3]) -> Self {
        Self { p: z, v: [0.0; 3], t }
    }

    /// Position `[x, y, θ]`, m, m, rad; the heading unwrapped (it counts whole turns).
    pub fn position(&self) -> [f64; 3] {
        self.p
    }

    /// Velocity `[ẋ, ẏ, θ̇]`, m/s, m/s, rad/s.
    pub fn velocity(&self) -> [f64; 3] {
        self.v
    }

    /// Time of the last measurement, s.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Predicts to `t` (s) and corrects with the measurement `z = [x, y, θ]` (m, m, rad;
    /// the heading is unwrapped against the prediction, so the track never sees a 2π jump).
    pub fn correct(&mut self, t: f64, z: [f64; 3], gains: &TrackerGains) -> TrackerUpdate {
        let dt = t - self.t;
        if dt == 0.0 {
            return TrackerUpdate::Simultaneous;
        }
        if dt < 0.0 {
            return TrackerUpdate::Late;
        }
        let Some(g) = gains.for_interval(dt) else {
            // A gap (or a clock that went back): start again from the measurement.
            (self.p, self.v, self.t) = (z, [0.0; 3], t);
            return TrackerUpdate::Restarted;
        };
        // p⁻ = p + dt·v
        for k in 0..3 {
            self.p[k] += dt * self.v[k];
        }
        let zk = [z[0], z[1], self.p[2] + wrap_angle(z[2] - self.p[2])];
        let mut innovation = [0.0; 3];
        let mut nis = 0.0;
        for k in 0..3 {
            // ν = z − p⁻;  p = p⁻ + Mₚ ν,  v = v + Mᵥ ν
            let nu = zk[k] - self.p[k];
            self.p[k] += g[k].position * nu;
            self.v[k] += g[k].velocity * nu;
            innovation[k] = nu;
            nis += nu * nu / g[k].innovation_variance;
        }
        self.t = t;
        TrackerUpdate::Corrected { dt, innovation, nis }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn gains() -> TrackerGains {
        TrackerGains::new(&TrackerNoise::VISION, 0.005, 50).unwrap()
    }

    /// The steady-state gains of each position–velocity pair against the closed form of
    /// the α–β filter for the discrete white-noise acceleration model (Kalata 1984;
    /// Bar-Shalom, Li & Kirubarajan 2001, §6.5): with the tracking index
    /// `λ = σ_a T² / σ_m`, `λ² = β²/(1 − α)` and `β = 2(2 − α) − 4√(1 − α)`, where
    /// `α` is the position gain and `β = T ·` the velocity gain.
    #[test]
    fn gains_satisfy_the_alpha_beta_relations() {
        let noise = TrackerNoise::VISION;
        let g = gains();
        for k in [1usize, 3, 7, 50] {
            let t = k as f64 * 0.005;
            let gk = g.for_interval(t).unwrap();
            for axis in 0..3 {
                let alpha = gk[axis].position;
                let beta = gk[axis].velocity * t;
                let lambda = noise.acceleration_std[axis] * t * t / noise.measurement_std[axis];
                // Discrete white noise acceleration model: λ² = β²/(1 − α).
                assert!(
                    (beta * beta / (1.0 - alpha) - lambda * lambda).abs()
                        < 1e-8 * lambda.powi(2).max(1e-12),
                    "k {k} axis {axis}: α {alpha} β {beta} λ {lambda}"
                );
                // and β = 2(2 − α) − 4√(1 − α).
                assert!((beta - (2.0 * (2.0 - alpha) - 4.0 * (1.0 - alpha).sqrt())).abs() < 1e-8);
            }
        }
    }

    #[test]
    fn the_gains_are_those_of_a_stable_position_velocity_filter() {
        let noise = TrackerNoise::VISION;
        let g = gains();
        assert!((g.max_interval_s() - 0.25).abs() < 1e-12);
        for k in 1..=50 {
            let bucket = g.for_interval(k as f64 * g.grid_s()).unwrap();
            for (axis, a) in bucket.iter().enumerate() {
                // 0 < M_p < 1 (between prediction and measurement), M_v > 0, and the
                // innovation variance exceeds the measurement's.
                assert!(a.position > 0.0 && a.position < 1.0, "k {k} axis {axis}: {a:?}");
                assert!(a.velocity > 0.0, "k {k} axis {axis}: {a:?}");
                assert!(a.innovation_variance > noise.measurement_std[axis].powi(2));
            }
        }
        // Longer intervals trust the measurement more.
        assert!(
            g.for_interval(0.25).unwrap()[0].position > g.for_interval(0.005).unwrap()[0].position
        );
        assert!(g.for_interval(0.26).is_none() && g.for_interval(0.0).is_none());
    }

    #[test]
    fn a_constant_velocity_track_is_followed_exactly() {
        let g = gains();
        let mut tr = ConstantVelocityTracker::new(0.0, [0.0, 0.0, 0.0]);
        let v = [1.0, -0.5, 0.3];
        let mut t = 0.0;
        for _ in 0..400 {
            t += 1.0 / 60.0;
            tr.correct(t, [v[0] * t, v[1] * t, v[2] * t], &g);
        }
        for k in 0..3 {
            assert!((tr.velocity()[k] - v[k]).abs() < 1e-6, "{:?}", tr.velocity());
        }
    }

    #[test]
    fn gaps_late_and_repeated_measurements() {
        let g = gains();
        let mut tr = ConstantVelocityTracker::new(1.0, [0.0, 0.0, 3.0]);
        assert_eq!(tr.correct(1.0, [0.0; 3], &g), TrackerUpdate::Simultaneous);
        assert_eq!(tr.correct(0.9, [0.0; 3], &g), TrackerUpdate::Late);
        assert!(matches!(tr.correct(1.02, [0.0, 0.0, -3.0], &g), TrackerUpdate::Corrected { .. }));
        // The heading crossed ±π: unwrapped, it went on past π.
        assert!(tr.position()[2] > 3.0);
        assert_eq!(tr.correct(5.0, [1.0, 1.0, 0.1], &g), TrackerUpdate::Restarted);
        assert_eq!(tr.velocity(), [0.0; 3]);
        assert!(TrackerGains::new(&TrackerNoise::VISION, 0.0, 5).is_err());
        assert!(TrackerGains::new(&TrackerNoise::VISION, 0.005, 0).is_err());
        let bad = TrackerNoise { acceleration_std: [f64::NAN, 1.0, 1.0], ..TrackerNoise::VISION };
        assert!(TrackerGains::new(&bad, 0.005, 5).is_err());
    }

    proptest! {
        /// With measurement noise only, the NIS averages to the number of coordinates (3).
        #[test]
        fn nis_is_consistent_on_the_model(seed in 0u64..20) {
            use rand::SeedableRng;
            use rand_distr::{Distribution, Normal};
            let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
            let noise = TrackerNoise::VISION;
            let g = TrackerGains::new(&noise, 1.0 / 60.0, 4).unwrap();
            let n = Normal::new(0.0, 1.0).unwrap();
            let dt = 1.0 / 60.0;
            let (mut p, mut v) = ([0.0f64; 3], [0.0f64; 3]);
            let mut tr = ConstantVelocityTracker::new(0.0, p);
            let (mut sum, mut count) = (0.0, 0.0);
            for step in 1..3000 {
                for k in 0..3 {
                    // Discrete white-noise acceleration, held over the frame.
                    let a = noise.acceleration_std[k] * n.sample(&mut rng);
                    p[k] += v[k] * dt + 0.5 * a * dt * dt;
                    v[k] += a * dt;
                }
                let z = std::array::from_fn(|k| p[k] + noise.measurement_std[k] * n.sample(&mut rng));
                if let TrackerUpdate::Corrected { nis, .. } = tr.correct(step as f64 * dt, z, &g)
                    && step > 100
                {
                    sum += nis;
                    count += 1.0;
                }
            }
            let mean = sum / count;
            // χ²₃ mean over ~2900 samples: 3 ± 0.25 covers far beyond 99 %.
            prop_assert!((mean - 3.0).abs() < 0.25, "mean NIS {mean}");
        }
    }
}
