//! Angles.

use std::f64::consts::{PI, TAU};

/// Wraps an angle (rad) into `(−π, π]`. Non-finite input is returned unchanged.
pub fn wrap_angle(angle: f64) -> f64 {
    if !angle.is_finite() {
        return angle;
    }
    // rem_euclid lands in [0, 2π); the upper half maps to (−π, 0).
    let r = angle.rem_euclid(TAU);
    if r > PI { r - TAU } else { r }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn lands_in_the_half_open_interval_and_keeps_the_direction(a in -100.0..100.0f64) {
            let w = wrap_angle(a);
            prop_assert!(w > -PI && w <= PI, "{a} -> {w}");
            // Same direction: the difference is a whole number of turns.
            let turns = (a - w) / TAU;
            prop_assert!((turns - turns.round()).abs() < 1e-9);
            prop_assert!((w.sin() - a.sin()).abs() < 1e-9 && (w.cos() - a.cos()).abs() < 1e-9);
        }

        #[test]
        fn is_idempotent(a in -100.0..100.0f64) {
            prop_assert_eq!(wrap_angle(wrap_angle(a)), wrap_angle(a));
        }
    }

    #[test]
    fn edges() {
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert_eq!(wrap_angle(0.0), 0.0);
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!(wrap_angle(f64::NAN).is_nan());
        assert_eq!(wrap_angle(f64::INFINITY), f64::INFINITY);
    }
}
