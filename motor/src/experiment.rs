//! The closed wheel loop in simulation: [`SpeedController`] at 1 kHz, reading an emulated
//! encoder through a wrapping 16-bit counter, driving a [`WheelMotor`]; and the thesis's
//! step-down experiment (figs. 3.4–3.6).
//!
//! ## The thesis experiment and the assumptions behind it
//!
//! The thesis reports that the same step down in target speed settles in about 2 s when
//! the wheel coasts (fig. 3.5) and in about 100 ms with braking (fig. 3.6). Its text gives
//! neither the speeds, nor `Kp`, `Kd`, `pwm_min`, `pwm_max`, nor the load, so
//! [`StepExperiment::thesis_figs_3_5_3_6`] states its own:
//!
//! - step from 2000 rpm to 1000 rpm motor speed, after a 1 s lead-in from rest;
//! - EC 45 flat 30 W on 16.8 V, friction from the datasheet no-load current only;
//! - reflected load inertia 6.0·10⁻⁵ kg·m² (6.5× the rotor). For scale: a 2 kg robot on
//!   four omni wheels loads each motor in translation with about `m r² / (2 N²)` (the
//!   squared wheel-direction cosines sum to about 2), 6.0·10⁻⁵ kg·m² for `r` = 28 mm and a
//!   3.6 : 1 gear. The thesis does not say whether the wheel was on the ground;
//! - E4P encoder, 1440 pulses per revolution, counted over the 1 ms window;
//! - `Kp = 0.1`, `Kd = 1.0` PWM counts per rpm, `pwm_min = 13` (the least duty that starts
//!   the bare motor against its friction on 16.8 V), `pwm_max = 600`; brake margin one
//!   and a half counting quantisation steps, 62.5 rpm (the caller picks it in
//!   [`Deceleration::Brake`]).
//!
//! The coast time is set by friction (`J·Δω / T_c`), the brake time by the winding
//! (`τ·ln(ω₀/ω₁)`, `τ = R·J/k²`), so their ratio `k²·Δω / (R·T_c·ln(ω₀/ω₁))` ≈ 22 does not
//! depend on the assumed inertia at all; the inertia only scales both times together.
//! `tests/thesis_step.rs` checks the descent to the target against both closed forms
//! (within 2 % and 3 ms), and that braking settles within 2 % at least ten times faster
//! than coasting, for the chosen gains and for a 3 × 3 grid of gains around them; the
//! last measured times are in the repository's `BENCHMARKS.md`.
//!
//! The gains come from a sweep over `Kp` and `Kd`, not from the thesis: the middle of the
//! range where braking settles fastest is taken. Beyond the brake phase the settling is
//! the PD's recovery: fig. 3.3 keeps updating while the brake is on, so its accumulator
//! sits at `pwm_min` on release and the speed undershoots. Low `Kp` with high `Kd` (e.g.
//! 0.01 / 1.0) instead falls into a brake–drive limit cycle and takes over a second.
//!
//! Settling is judged on the model's true speed: the 1 ms count itself moves in steps of
//! 4.2 % at 1000 rpm and cannot resolve a 2 % band.

use crate::controller::{
    BridgeCommand, Deceleration, PdGains, SpeedController, SpeedControllerConfig,
};
use crate::encoder::PulseResolution;
use crate::error::{MotorError, non_negative, positive};
use crate::model::{Load, MotorParams, SUPPLY_VOLTAGE_V, WheelMotor};
use crate::quadrature::{CounterKind, WrappingCounter16};
use crate::units::{EncoderTicks, Pwm, Rpm};
use core::f64::consts::PI;

/// A step in target speed applied to the closed loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepExperiment {
    /// The motor.
    pub motor: MotorParams,
    /// Its load.
    pub load: Load,
    /// Supply voltage, V.
    pub supply_voltage_v: f64,
    /// The speed loop.
    pub controller: SpeedControllerConfig,
    /// Encoder resolution.
    pub resolution: PulseResolution,
    /// Target during the lead-in, rpm.
    pub initial_target: Rpm,
    /// Target from time zero on, rpm.
    pub final_target: Rpm,
    /// Time the loop runs at `initial_target` from rest before the step, s (≥ 0).
    pub lead_in_s: f64,
    /// Time simulated after the step, s (≥ 0).
    pub duration_s: f64,
    /// Control (and counting window) period, s (> 0); 1 ms in the thesis.
    pub control_period_s: f64,
}

/// The assumed load of the thesis experiment at the motor shaft, kg·m².
pub const THESIS_EXPERIMENT_LOAD_INERTIA_KG_M2: f64 = 6.0e-5;

impl StepExperiment {
    /// The experiment of thesis figs. 3.4–3.6 with the assumptions listed in the module
    /// docs, decelerating by `deceleration`.
    pub fn thesis_figs_3_5_3_6(deceleration: Deceleration) -> StepExperiment {
        StepExperiment {
            motor: MotorParams::EC45_FLAT_30W_24V,
            load: Load { inertia_kg_m2: THESIS_EXPERIMENT_LOAD_INERTIA_KG_M2, ..Load::NONE },
            supply_voltage_v: SUPPLY_VOLTAGE_V,
            controller: SpeedControllerConfig {
                gains: PdGains { kp: 0.1, kd: 1.0 },
                pwm_min: Pwm::saturating(13),
                pwm_max: Pwm::FULL,
                deceleration,
            },
            resolution: PulseResolution::E4P_1440,
            initial_target: Rpm(2000.0),
            final_target: Rpm(1000.0),
            lead_in_s: 1.0,
            duration_s: 3.0,
            control_period_s: 1e-3,
        }
    }

    /// Runs the experiment: an iterator over one [`StepSample`] per control period, from
    /// `-lead_in_s` to `duration_s`. Allocation-free; collect it under `std` to plot.
    pub fn run(&self) -> Result<StepResponse, MotorError> {
        positive("control_period_s", self.control_period_s)?;
        non_negative("lead_in_s", self.lead_in_s)?;
        non_negative("duration_s", self.duration_s)?;
        let motor = WheelMotor::new(self.motor, self.load, self.supply_voltage_v)?;
        let controller = SpeedController::new(self.controller)?;
        let lead = libm::round(self.lead_in_s / self.control_period_s) as i64;
        let after = libm::round(self.duration_s / self.control_period_s) as i64;
        Ok(StepResponse {
            experiment: *self,
            motor,
            controller,
            counter: WrappingCounter16::new(CounterKind::UpDown, 0),
            tick: -lead,
            end: after,
            measured: Rpm(0.0),
        })
    }
}

/// One control period of a [`StepResponse`], taken at the end of the period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepSample {
    /// Time since the step, s (negative during the lead-in).
    pub time_s: f64,
    /// Target speed during the period, rpm.
    pub target: Rpm,
    /// True shaft speed of the model, rpm.
    pub speed: Rpm,
    /// Speed the controller read at the start of the period (pulses counted over the
    /// previous window), rpm.
    pub measured: Rpm,
    /// Command applied during the period.
    pub command: BridgeCommand,
    /// Winding current at the end of the period, A.
    pub current_a: f64,
}

/// The running closed loop; an iterator of [`StepSample`].
#[derive(Debug, Clone)]
pub struct StepResponse {
    experiment: StepExperiment,
    motor: WheelMotor,
    controller: SpeedController,
    counter: WrappingCounter16,
    tick: i64,
    end: i64,
    measured: Rpm,
}

impl StepResponse {
    /// Encoder pulses the shaft angle has produced, as the 16-bit up/down register holds
    /// them.
    fn register(&self) -> u16 {
        let ppr = self.experiment.resolution.pulses_per_rev() as f64;
        let pulses = libm::floor(self.motor.angle_rad() * ppr / (2.0 * PI)) as i64;
        pulses as u16
    }

    fn advance(&mut self) -> Result<StepSample, MotorError> {
        let exp = &self.experiment;
        let target = if self.tick < 0 { exp.initial_target } else { exp.final_target };
        let command = self.controller.step(target, self.measured)?;
        let sample = self.motor.step(command, 0.0, exp.control_period_s)?;
        let measured_now = self.measured;
        // The window closes: read the counter for the next period.
        let count: EncoderTicks = self.counter.update(self.register());
        self.measured = exp.resolution.speed_from_count(count, exp.control_period_s)?;
        self.tick += 1;
        Ok(StepSample {
            time_s: self.tick as f64 * exp.control_period_s,
            target,
            speed: self.motor.speed().to_rpm(),
            measured: measured_now,
            command,
            current_a: sample.current_a,
        })
    }
}

impl Iterator for StepResponse {
    type Item = StepSample;

    fn next(&mut self) -> Option<StepSample> {
        if self.tick >= self.end {
            return None;
        }
        // Inputs were validated in `run`, so a step cannot fail; stop rather than panic.
        self.advance().ok()
    }
}

/// Settling time after the step: the time from zero until the true speed enters the band
/// `|speed − target| ≤ band · |target|` for good, s. `None` if it is outside the band at the
/// last sample (not settled within the run). Samples up to time zero are ignored.
pub fn settling_time_s(samples: impl IntoIterator<Item = StepSample>, band: f64) -> Option<f64> {
    let mut settled_at = Some(0.0);
    for s in samples.into_iter().filter(|s| s.time_s > 0.0) {
        let inside = libm::fabs(s.speed.0 - s.target.0) <= band * libm::fabs(s.target.0);
        match (inside, settled_at) {
            (false, _) => settled_at = None,
            (true, None) => settled_at = Some(s.time_s),
            (true, Some(_)) => {}
        }
    }
    settled_at
}

/// The samples as CSV with a header line, for plotting: time (s), target, true and
/// measured speed (rpm), PWM counts (−1 while braking, −2 while coasting with the bridge
/// off), current (A).
#[cfg(feature = "std")]
pub fn to_csv(samples: impl IntoIterator<Item = StepSample>) -> std::string::String {
    use core::fmt::Write;
    let mut out = std::string::String::from(
        "time_s,target_rpm,speed_rpm,measured_rpm,pwm,braking,current_a\n",
    );
    for s in samples {
        let (pwm, braking) = match s.command {
            BridgeCommand::Drive { pwm, .. } => (pwm.counts() as i32, 0),
            BridgeCommand::Brake => (-1, 1),
            BridgeCommand::Coast => (-2, 0),
        };
        // Writing to a String cannot fail.
        let _ = writeln!(
            out,
            "{:.4},{:.1},{:.3},{:.3},{},{},{:.4}",
            s.time_s, s.target.0, s.speed.0, s.measured.0, pwm, braking, s.current_a
        );
    }
    out
}
