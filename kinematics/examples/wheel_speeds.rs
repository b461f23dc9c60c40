//! Prints the thesis robot's four wheel speeds for 1 m/s forward, 1 m/s sideways and
//! 1 rad/s (the crate-level doc example, runnable with visible output):
//! `cargo run -p smallsize-kinematics --example wheel_speeds`.

use smallsize_kinematics::RobotGeometry;
use smallsize_types::BodyVelocity;

fn main() {
    let robot = RobotGeometry::thesis();
    println!("rim speed limit {:.4} m/s", robot.rim_speed_limit());
    for (name, v) in [
        ("1 m/s forward ", BodyVelocity::new(1.0, 0.0, 0.0)),
        ("1 m/s sideways", BodyVelocity::new(0.0, 1.0, 0.0)),
        ("1 rad/s       ", BodyVelocity::new(0.0, 0.0, 1.0)),
    ] {
        let w = robot.wheel_speeds(&v);
        let fmt = |x: &[f64], p: usize| {
            x.iter().map(|s| format!("{s:+.p$}")).collect::<Vec<_>>().join(", ")
        };
        println!(
            "{name}: rim m/s [{}]  wheel rad/s [{}]  motor rpm [{}]",
            fmt(w.rim.as_slice(), 4),
            fmt(w.wheel.as_slice(), 2),
            fmt(w.motor_rpm.as_slice(), 0)
        );
    }
}
