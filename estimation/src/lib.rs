//! Estimation for SSL robots (thesis ch. 6 and §5.6): a DARE solver, the discrete
//! steady-state Kalman estimator, the delay-augmented pose estimator that compensates
//! vision latency, its O(1)-per-frame reduced form, and the ball predictor.
//!
//! The pose, the velocity, the heading wrap and the ball model are the shared vocabulary
//! of `smallsize_types` ([`Pose`], [`FieldVelocity`], [`wrap_angle`], [`BallModel`]);
//! import them from there. This crate's ball state is [`BallEstimate`].
//!
//! # Model, units, frames
//! Pose `s = [x, y, θ]` (m, m, rad; field frame, θ counter-clockwise from +x), commanded
//! velocity `u = [vx, vy, ω]` (m/s, m/s, rad/s; field frame), frame period `T` (s):
//! `s(t+1) = s(t) + T·u(t)` (6.1–6.3). The camera reports `s(t−D)`, `D` frames late.
//! The augmented state `s_a = [s(t), …, s(t−D)]`, `m = 3(D+1)`, has `A` = identity block
//! on top then a block shift (singular), `B = T·[I 0 … 0]ᵀ`, `C = [0 … 0 I]` (6.8–6.13);
//! see [`DelaySystem`]. Noise: the executed velocity is the command plus white noise held
//! over the frame (σ per coordinate), vision adds white noise ([`PoseNoise`]).
//!
//! # Pieces
//! * [`solve_dare`]: `AᵀXA − X − (AᵀXB + S)(R + BᵀXB)⁻¹(BᵀXA + Sᵀ) + Q = 0` by
//!   structure-preserving doubling (no `A⁻¹`), with block splitting, a small-matrix path
//!   and Newton refinement; typed errors ([`EstimationError`]). A block that is a delay
//!   chain (each pose coordinate of a [`DelaySystem`]) is solved in closed form instead,
//!   verified by its residual ([`DareOptions::structure_detection`]).
//! * [`steady_state_kalman`]: MATLAB `kalman` semantics with `G, H, Q, R, N` (6.14–6.21)
//!   and the **discrete** gains `L = (APCᵀ + N̄)(CPCᵀ + R̄)⁻¹`, `M = PCᵀ(CPCᵀ + R̄)⁻¹`.
//!   The thesis's (6.19) `L = (PCᵀ + N̄)R̄⁻¹` is the continuous-time form
//!   ([`thesis_literal_gain`]): on the delay system it is unstable once the per-frame
//!   process variance outweighs the vision variance, while the discrete gain is stable
//!   for every noise level (`tests/thesis.rs`).
//! * [`DelaySystem::kalman_gains`]: the same gains in closed form (`P_ij = Π + min(D−i,
//!   D−j)·q`), checked against the DARE.
//! * [`AugmentedEstimator`] (the thesis's m-state filter) and [`DelayCompensator`] (the
//!   filtered `s(t−D)` plus the last `D` displacements `dt·u` replayed; identical output,
//!   property-tested to 1e-9). Dropped frames predict only; a variable `dt` scales the
//!   input exactly and, with [`GainSchedule::TimeVarying`], also the gain; the heading
//!   innovation is wrapped so θ crossing ±π is a small step; non-finite input is an error
//!   and leaves the state unchanged. Timestamps of the (unsynchronised) camera clocks are
//!   not used: the caller passes each frame's `dt`.
//! * [`BallPredictor`]: the thesis's 4-point line fit ([`thesis_line_fit`]) as baseline,
//!   a fit of position against time, and the two-phase (slide, then roll) [`BallModel`]
//!   for crossing a line ([`BallEstimate::crossing`]) and the stop point
//!   ([`BallEstimate::stop`]).
//! * [`ConstantVelocityTracker`]: a per-coordinate constant-velocity Kalman tracker for
//!   poses seen without commands (a recorded log, an opponent), `p(t+T) = p + T·v`,
//!   `v(t+T) = v + w`, with steady-state gains per interval on a grid ([`TrackerGains`]).
//!
//! # Accuracy and speed
//! The tests keep true: in the thesis's simulated scenario (`tests/thesis.rs`) the
//! uncompensated position error is the delay's 8 frames × 2.5 m/s / 60 Hz ≈ 33 cm and the
//! compensated error stays under 1 cm, for the augmented estimator and for the reduced
//! compensator with dropped frames and `dt` jitter; on every golden problem
//! (`tests/golden.rs`, goldens from `scripts/dare_golden.py`) the relative residual of
//! [`solve_dare`] is at most scipy's `solve_discrete_are`'s, and where the exact solution
//! is known it is at least as close to it; examples 1.3 and 1.4 of the collection have a
//! singular `R`, which this solver rejects with [`EstimationError::NotPositiveDefinite`].
//! The model-based ball prediction beats the thesis's line fit (`tests/ball.rs`).
//! Measured figures (errors, residuals, DARE and per-frame times against scipy and a
//! naive iteration) are in the repository's `BENCHMARKS.md`, each with the command that
//! regenerates it (`cargo bench -p smallsize-estimation --bench dare`, `--bench
//! estimator`).
//!
//! # Example
//! ```
//! use smallsize_estimation::{DelayCompensator, DelaySystem, GainSchedule, PoseNoise};
//! use smallsize_types::{FieldVelocity, Pose};
//!
//! // 8 frames of vision delay at 60 Hz: m = 3·(8+1) = 27 augmented states.
//! let sys = DelaySystem::new(8, 1.0 / 60.0).unwrap();
//! assert_eq!(sys.state_dim(), 27);
//! let mut est = DelayCompensator::new(sys, &PoseNoise::TYPICAL, GainSchedule::TimeVarying,
//!     Pose::default()).unwrap();
//! for frame in 0..120 {
//!     if frame % 2 == 0 {
//!         // A vision frame arrived (here the robot truly stays at the origin).
//!         est.correct(Pose::new(0.0, 0.0, 0.0)).unwrap();
//!     }
//!     let _now = est.estimate(); // compensated pose for the controller
//!     est.predict(FieldVelocity::new(0.0, 0.0, 0.0), 1.0 / 60.0).unwrap();
//! }
//! assert!(est.estimate().x.abs() < 1e-12);
//! ```
//!
//! [`Pose`]: smallsize_types::Pose
//! [`FieldVelocity`]: smallsize_types::FieldVelocity
//! [`wrap_angle`]: smallsize_types::wrap_angle
//! [`BallModel`]: smallsize_types::BallModel
#![warn(missing_docs)]

mod ball;
mod dare;
mod delay;
mod error;
mod estimator;
mod kalman;
mod small;
mod tracker;

pub use ball::{
    BallEstimate, BallPhase, BallPredictor, BallSample, Crossing, STATIONARY_SPEED, ThesisLine,
    thesis_extrapolate, thesis_line_fit,
};
pub use dare::{DareOptions, DareSolution, dare_residual, solve_dare, solve_dare_with};
pub use delay::{DelaySystem, PoseNoise};
pub use error::EstimationError;
pub use estimator::{AugmentedEstimator, DelayCompensator, GainSchedule};
pub use kalman::{
    Covariance, KalmanGains, NoiseModel, spectral_radius, steady_state_kalman, thesis_literal_gain,
};
pub use tracker::{AxisGain, ConstantVelocityTracker, TrackerGains, TrackerNoise, TrackerUpdate};
