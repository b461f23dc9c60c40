//! Property tests: codec round trips and robustness, and monotonicity of the models where
//! physics says so.

use proptest::prelude::*;
use smallsize_board::{
    BoardDescription, CheckId, FRAME_LEN, FrameReceiver, KickCommand, KickKind, Kicker,
    RadioCommand, RadioFrame, TELEMETRY_LEN, Telemetry, WheelCommand, boost_charge_time_s,
    buck_operating_point, kicker_charge, run_checks, trip_current_a, trip_currents,
};

fn wheel() -> impl Strategy<Value = WheelCommand> {
    (-127i8..=127).prop_map(|u| WheelCommand::new(u).unwrap())
}

fn kick() -> impl Strategy<Value = KickCommand> {
    prop_oneof![
        Just(KickCommand::NONE),
        (0u8..=15).prop_map(|p| KickCommand::new(KickKind::Flat, p).unwrap()),
        (0u8..=15).prop_map(|p| KickCommand::new(KickKind::Chip, p).unwrap()),
    ]
}

fn robot() -> impl Strategy<Value = RadioCommand> {
    (proptest::array::uniform4(wheel()), kick(), any::<bool>())
        .prop_map(|(wheels, kick, dribble)| RadioCommand { wheels, kick, dribble })
}

fn frame() -> impl Strategy<Value = RadioFrame> {
    proptest::array::uniform6(robot()).prop_map(|robots| RadioFrame { robots })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn frame_round_trips(f in frame()) {
        let bytes = f.encode();
        prop_assert_eq!(bytes.len(), FRAME_LEN);
        prop_assert_eq!(bytes[0], 0xFF);
        // The start byte never appears in the payload.
        prop_assert!(bytes[1..].iter().all(|&b| b != 0xFF));
        prop_assert_eq!(RadioFrame::decode(&bytes), Ok(f));
    }

    #[test]
    fn decoding_arbitrary_bytes_never_panics_and_accepts_only_canonical_frames(
        bytes in proptest::collection::vec(any::<u8>(), 0..64)
    ) {
        if let Ok(f) = RadioFrame::decode(&bytes) {
            prop_assert_eq!(&f.encode()[..], &bytes[..]);
        }
    }

    #[test]
    fn frame_like_bytes_decode_or_fail_typed(mut payload in proptest::collection::vec(any::<u8>(), FRAME_LEN)) {
        payload[0] = 0xFF;
        match RadioFrame::decode(&payload) {
            Ok(f) => prop_assert_eq!(&f.encode()[..], &payload[..]),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    #[test]
    fn receiver_finds_frames_in_noise(noise in proptest::collection::vec(0u8..0xFF, 0..80), f in frame()) {
        let mut rx = FrameReceiver::new();
        let mut last = None;
        for &b in noise.iter().chain(f.encode().iter()) {
            if let Some(r) = rx.push(b) {
                last = Some(r);
            }
        }
        prop_assert_eq!(last, Some(Ok(f)));
    }

    #[test]
    fn telemetry_round_trips_within_half_a_step(
        id in 0u8..=15, battery in 0.0f64..655.0, cap in 0.0f64..6553.0
    ) {
        let t = Telemetry { robot_id: id, battery_voltage_v: battery, capacitor_voltage_v: cap };
        let bytes = t.encode().unwrap();
        let back = Telemetry::decode(&bytes).unwrap();
        prop_assert_eq!(back.robot_id, id);
        prop_assert!((back.battery_voltage_v - battery).abs() <= 0.005 + 1e-9);
        prop_assert!((back.capacitor_voltage_v - cap).abs() <= 0.05 + 1e-9);
        // Any single-bit error is caught (by the CRC or a field check).
        for i in 0..TELEMETRY_LEN {
            for bit in 0..8 {
                let mut bad = bytes;
                bad[i] ^= 1 << bit;
                prop_assert!(Telemetry::decode(&bad).is_err());
            }
        }
    }

    #[test]
    fn telemetry_decoding_arbitrary_bytes_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..16)) {
        if let Ok(t) = Telemetry::decode(&bytes) {
            prop_assert_eq!(&t.encode().unwrap()[..], &bytes[..]);
        }
    }

    #[test]
    fn wheel_speed_quantisation_is_within_half_a_unit(w in -20.0f64..20.0) {
        let full = 20.0;
        let c = WheelCommand::from_rad_per_s(w, full).unwrap();
        prop_assert!((c.to_rad_per_s(full) - w).abs() <= 0.5 * full / 127.0 + 1e-12);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn more_capacitance_charges_longer(c in 1.0e-4f64..1.0e-2, extra in 1.0e-5f64..1.0e-2) {
        let mut b = BoardDescription::default();
        b.kicker.capacitor_capacitance_f = c;
        let t1 = run_checks(&b).unwrap().get(CheckId::KickerChargeTime).unwrap()
            .quantities.get("charge_time_full_battery").unwrap();
        b.kicker.capacitor_capacitance_f = c + extra;
        let t2 = run_checks(&b).unwrap().get(CheckId::KickerChargeTime).unwrap()
            .quantities.get("charge_time_full_battery").unwrap();
        prop_assert!(t2 > t1);
        // And exactly in proportion (t ∝ C).
        prop_assert!((t2 / t1 - (c + extra) / c).abs() < 1e-9 * (c + extra) / c);
    }

    #[test]
    fn charge_time_grows_with_target_and_shrinks_with_peak_current(
        v in 50.0f64..300.0, dv in 1.0f64..100.0, ip in 1.0f64..4.5, dip in 0.01f64..1.0
    ) {
        let k = Kicker::default();
        let t = |k: &Kicker, to: f64| boost_charge_time_s(k, 16.8, k.capacitance_f(), 15.8, to);
        prop_assert!(t(&k, v + dv) > t(&k, v));
        let a = Kicker { peak_current_a: ip, ..Kicker::default() };
        let b = Kicker { peak_current_a: ip + dip, ..Kicker::default() };
        prop_assert!(kicker_charge(&b, 16.8).unwrap().charge_time_s < kicker_charge(&a, 16.8).unwrap().charge_time_s);
    }

    #[test]
    fn buck_ripple_falls_with_inductance_and_capacitance_and_rises_with_esr(
        l in 100.0e-6f64..1.0e-3, c in 50.0e-6f64..1.0e-3, esr in 0.0f64..0.5, vin in 9.0f64..30.0
    ) {
        let mut st = BoardDescription::default().buck;
        st.inductor.inductance_h = l;
        st.output_capacitor.capacitance_f = c;
        st.output_capacitor.esr_ohm = esr;
        let r = |st: &smallsize_board::BuckStage| buck_operating_point(st, vin, 0.6).unwrap().output_ripple_v;
        let base = r(&st);
        let mut more_l = st.clone();
        more_l.inductor.inductance_h *= 1.5;
        let mut more_c = st.clone();
        more_c.output_capacitor.capacitance_f *= 1.5;
        let mut more_esr = st.clone();
        more_esr.output_capacitor.esr_ohm += 0.05;
        prop_assert!(r(&more_l) < base);
        prop_assert!(r(&more_c) < base);
        prop_assert!(r(&more_esr) > base);
    }

    #[test]
    fn trip_current_rises_with_series_resistor_and_falls_with_sense_resistor(
        rs in 0.01f64..0.5, r57 in 0.0f64..1.0e5, r58 in 100.0f64..1.0e5, th in 0.05f64..0.2
    ) {
        let base = trip_current_a(th, rs, r57, r58);
        prop_assert!(trip_current_a(th, rs, r57 * 1.1 + 1.0, r58) > base);
        prop_assert!(trip_current_a(th, rs * 1.1, r57, r58) < base);
        let mut s = BoardDescription::default().drive.sense;
        s.sense_resistor_ohm = rs;
        s.divider_series_ohm = r57;
        s.divider_shunt_ohm = r58;
        let t = trip_currents(&s);
        prop_assert!(t.min_a <= t.typ_a && t.typ_a <= t.max_a);
    }

    #[test]
    fn checks_never_panic_on_perturbed_boards(
        scale in proptest::collection::vec(prop_oneof![Just(0.0), Just(-1.0), Just(f64::NAN), 0.01f64..100.0], 6)
    ) {
        let mut b = BoardDescription::default();
        b.kicker.peak_current_a *= scale[0];
        b.kicker.switching_frequency_hz *= scale[1];
        b.buck.inductor.inductance_h *= scale[2];
        b.battery.cell_min_v *= scale[3];
        b.drive.sense.divider_shunt_ohm *= scale[4];
        b.radio.uart_baud *= scale[5];
        if let Ok(r) = run_checks(&b) {
            for c in &r.checks {
                prop_assert!(!c.quantities.as_slice().is_empty());
            }
        }
    }
}
