//! Electrical models and circuit checks of the thesis's SSL robot board (ch. 2), and the
//! radio packet codec.
//!
//! A [`BoardDescription`] (serde; the thesis board is its `Default`) lists every
//! component value. [`run_checks`] evaluates 24 checks on it (LM2575 buck, LM1117, MC33035
//! current sensing, battery C-rate, the 200 V boost kicker, radio and UART bandwidth,
//! encoder edge rate, ID display and microcontroller budget), each a [`Check`] with a
//! [`Verdict`] (pass / warn / fail) and the numbers behind it.
//!
//! # Models (SI units: V, A, Ω, F, H, Hz, s, W)
//! - Buck (LM2575): CCM duty `D = (V_o + V_f + I·R_L)/(V_in − V_sat + V_f)`, volt-µs
//!   `E·T = (V_in − V_sat − V_o − I·R_L)·D/f`, ripple `ΔI = E·T/L`, boundary load `ΔI/2`,
//!   output ripple `ΔI·ESR + ΔI/(8fC)`, dissipation `V_in·I_Q + D·I·V_sat`.
//! - Current sense (MC33035): `I_trip = V_th·(R57 + R58)/(R56·R58)`, filter
//!   `τ = (R57 ∥ R58)·C`.
//! - Kicker boost in discontinuous mode: per period the bank receives
//!   `½·L·I_p²·v/(v + V_d − V_in)` (stored energy plus the input term), so from the
//!   precharge level `V₀ = V_in − V_d` the charge time is `t = C·(V − V₀)²/(L·I_p²·f)`.
//!   With the thesis's PWM boost (assumed 22 µH, 4 A, 50 kHz, 2.2 mF) that is 4.2 s; with
//!   the old NCP1054 (0.53 A limit, 44 kHz, assumed 100 µH) 60 s, as the thesis reports.
//!
//! # What is from the thesis, datasheets, or assumed
//! The thesis text gives the parts and a few values (16.8 V 4S 1750 mAh 20C, `R56 =
//! 0.05 Ω`, the ~100 mV current-sense shutdown, 200 V, ~1 min vs 4 s, 31-byte frames at
//! 60 Hz, 250 kbit/s, 1 Hz telemetry, 1440 encoder edges/rev, 12 TPM channels …). Its
//! schematics are images, so values such as `R57/R58` (assumed 1 kΩ/10 kΩ), the LM2575's
//! 330 µH / 330 µF, the kicker's 22 µH, 4 A, 50 kHz and 2.2 mF, and the old charger's
//! 100 µH are assumptions, each marked in its field's doc. Datasheet figures (LM2575,
//! LM1117, MC33035 thresholds 85/101/115 mV, XBee, Maxon EC 45 flat) are the defaults of
//! the parameter structs. `thesis-board.toml` in the crate folder is the default board as
//! a configuration file.
//!
//! # Radio
//! [`RadioFrame`] encodes and decodes the 31-byte command frame (start byte, 6 × [4 wheel
//! speeds, kick/dribble byte]); [`Telemetry`] the 1 Hz battery/capacitor report. Decoding
//! arbitrary bytes never panics. The models, checks and codec build without `std`
//! (`default-features = false`); `std` adds TOML loading and report formatting.
//!
//! ```
//! use smallsize_board::{BoardDescription, CheckId, RadioFrame, Verdict, run_checks};
//!
//! let report = run_checks(&BoardDescription::default()).unwrap();
//! let kick = report.get(CheckId::KickerChargeTime).unwrap();
//! let t = kick.quantities.get("charge_time_full_battery").unwrap();
//! assert!((3.5..4.5).contains(&t)); // thesis: about 4 s
//! assert_ne!(report.get(CheckId::RadioBandwidth).unwrap().verdict, Verdict::Fail);
//!
//! let bytes = RadioFrame::default().encode();
//! assert_eq!(bytes.len(), 31);
//! assert_eq!(RadioFrame::decode(&bytes).unwrap(), RadioFrame::default());
//! assert!(RadioFrame::decode(&bytes[..30]).is_err());
//! ```
#![cfg_attr(not(feature = "std"), no_std)]
#![warn(missing_docs)]

mod checks;
mod description;
mod drive;
mod error;
mod kicker;
mod power;
mod radio;
#[cfg(feature = "std")]
mod report;
#[cfg(feature = "std")]
mod spice;

pub use checks::{
    CHECK_COUNT, Check, CheckId, MAX_QUANTITIES, Quantities, Quantity, Report, Verdict, run_checks,
};
pub use description::{
    Battery, BoardDescription, BuckOutput, BuckStage, Capacitor, CurrentSense, Diode, Encoder,
    FiveVoltLoads, Inductor, Kicker, LM1117_DROPOUT_CURRENTS_A, LdoStage, Lm1117, Lm2575, Mcu,
    MotorDrive, Radio, RobotId, WheelMotor,
};
pub use drive::{
    TripCurrents, divider_ratio, filter_time_constant_s, spike_pass_fraction, stall_current_a,
    trip_current_a, trip_currents,
};
pub use error::BoardError;
pub use kicker::{
    BoostCharge, ball_speed_m_per_s, boost_charge_time_s, boost_inductor_power_w, boost_on_time_s,
    boost_voltage_after_v, capacitor_energy_j, kicker_charge, precharge_voltage_v,
};
pub use power::{
    BuckOperatingPoint, ConductionMode, LdoOperatingPoint, buck_operating_point,
    junction_temperature_c, ldo_operating_point, lm1117_dropout_v,
};
pub use radio::{
    BATTERY_LSB_V, BYTES_PER_ROBOT, CAPACITOR_LSB_V, FRAME_LEN, FrameReceiver, KickCommand,
    KickKind, MAX_ROBOT_ID, ROBOTS_PER_FRAME, RadioCommand, RadioFrame, START_BYTE, TELEMETRY_LEN,
    TELEMETRY_START_BYTE, Telemetry, WheelCommand, command_bit_rate_bps, crc8, packet_air_time_s,
    radio_frame_len, rf_utilisation, uart_utilisation,
};
#[cfg(feature = "std")]
pub use report::{
    ReportFormat, board_check, board_to_toml, format_report_json, format_report_text,
    parse_board_toml,
};
#[cfg(feature = "std")]
pub use spice::{
    BOOST_MEASURE, BUCK_MEASURES, FILTER_MEASURE, SENSE_MEASURES, boost_charge_netlist,
    buck_ripple_netlist, current_sense_netlist, parse_measurement, sense_filter_netlist,
};
