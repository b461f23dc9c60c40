//! One robot driven to a target pose through the crate's public API only: the pose
//! controller (6.6), rotation-first saturation, wheel speeds, odometry of those wheel
//! speeds, and the thesis plant (6.2) `s(t+1) = s(t) + T u(t)` in the field frame.

use nalgebra::{Isometry2, Vector2};
use smallsize_kinematics::{
    PoseController, RobotGeometry, Saturated, field_to_robot, robot_to_field,
};
use smallsize_types::{BodyVelocity, wrap_angle};

const T: f64 = 1.0 / 60.0;

type Sat = fn(&RobotGeometry, &BodyVelocity) -> Saturated;

fn drive(saturate: Sat, target: Isometry2<f64>) -> (usize, f64) {
    let robot = RobotGeometry::thesis();
    let controller = PoseController::thesis(T, 1.0).unwrap();
    let mut pose = Isometry2::new(Vector2::new(-2.0, 1.0), 2.5);
    let mut peak_rim = 0.0_f64;
    for frame in 0..600 {
        let command = controller.command(&pose, &target).unwrap();
        let sent = saturate(&robot, &command);
        peak_rim = peak_rim.max(sent.wheels.rim.amax());
        // The wheels' speeds explain the command exactly (no slip in this plant).
        let odo = robot.odometry(&sent.wheels.rim);
        assert!((odo.velocity.to_vector() - sent.velocity.to_vector()).norm() < 1e-9);
        assert!(odo.slip_norm() < 1e-12);
        // Plant (6.2), field frame.
        let u = robot_to_field(&sent.velocity, &pose);
        assert!((field_to_robot(&u, &pose).linear - sent.velocity.linear).norm() < 1e-12);
        pose = Isometry2::new(
            pose.translation.vector + u.linear * T,
            pose.rotation.angle() + u.angular * T,
        );
        let position_error = (target.translation.vector - pose.translation.vector).norm();
        let heading_error = wrap_angle(target.rotation.angle() - pose.rotation.angle()).abs();
        if position_error < 1e-9 && heading_error < 1e-9 {
            assert!(peak_rim <= robot.rim_speed_limit() * (1.0 + 1e-12));
            return (frame + 1, peak_rim);
        }
    }
    panic!("did not reach the target in 600 frames");
}

#[test]
fn both_saturation_variants_bring_the_robot_to_its_target_within_the_wheel_limits() {
    let target = Isometry2::new(Vector2::new(1.5, -0.5), -1.0);
    let robot = RobotGeometry::thesis();
    let rotation_first: Sat = |g, v| g.saturate_rotation_first(v).unwrap();
    let preserving: Sat = |g, v| g.saturate_preserving_direction(v).unwrap();
    let (frames_r, peak_r) = drive(rotation_first, target);
    let (frames_p, peak_p) = drive(preserving, target);
    // Far from the target the deadbeat controller asks for far more than the wheels
    // give, so both variants must have saturated (wheels at the limit) and still arrive.
    assert!(frames_r > 10 && frames_p > 10, "{frames_r} {frames_p}");
    // The saturated phase runs wheels at the limit.
    assert!(peak_r > 0.99 * robot.rim_speed_limit() && peak_p > 0.99 * robot.rim_speed_limit());
}
