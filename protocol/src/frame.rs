//! The SI view of one vision frame, shared by the simulator and the binary.

use nalgebra::Point2;
use smallsize_types::Team;

/// Millimetres on the wire per metre inside the family.
const MM_PER_M: f64 = 1000.0;

/// Converts a wire length in millimetres to metres.
#[inline]
pub fn mm_to_m(mm: f64) -> f64 {
    mm / MM_PER_M
}

/// Converts a length in metres to the wire's millimetres.
#[inline]
pub fn m_to_mm(m: f64) -> f64 {
    m * MM_PER_M
}

/// One robot as a camera saw it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotObservation {
    /// The robot's team.
    pub team: Team,
    /// Robot id within its team (0…15).
    pub id: u8,
    /// Centre of the robot, m, field frame.
    pub position: Point2<f64>,
    /// Heading, rad, counter-clockwise from the field's `+x` axis, in `(−π, π]`.
    pub orientation: f64,
    /// Detection confidence, 0…1.
    pub confidence: f64,
}

/// One ball as a camera saw it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallObservation {
    /// Ball position projected on the field plane, m, field frame.
    pub position: Point2<f64>,
    /// Detection confidence, 0…1.
    pub confidence: f64,
}

/// One detection frame of one camera, in SI units.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VisionFrame {
    /// The camera that produced the frame.
    pub camera_id: u32,
    /// The camera's frame counter.
    pub frame_number: u32,
    /// Capture time, s, on the camera's clock (not necessarily Unix time).
    pub t_capture: f64,
    /// Send time, s, on the vision computer's clock.
    pub t_sent: f64,
    /// Robots of both teams.
    pub robots: Vec<RobotObservation>,
    /// Ball candidates.
    pub balls: Vec<BallObservation>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn millimetres_round_trip(mm in -1.0e7f64..1.0e7) {
            let back = m_to_mm(mm_to_m(mm));
            prop_assert!((back - mm).abs() <= 1e-9 * mm.abs().max(1.0));
        }

        #[test]
        fn metre_is_a_thousand_millimetres(m in -20.0f64..20.0) {
            prop_assert!((m_to_mm(m) - 1000.0 * m).abs() <= 1e-9);
        }
    }
}
