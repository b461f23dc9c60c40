//! Vision emulation: cameras over the field that see the world at a fixed rate, with
//! Gaussian noise, a latency of whole frames, dropped frames and occlusion of the ball.

use std::collections::VecDeque;

use nalgebra::{Point2, Vector2};
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_pcg::Pcg64Mcg;
use smallsize_protocol::{BallObservation, RobotObservation, VisionFrame};
use smallsize_types::{FieldGeometry, wrap_angle};

use crate::SimError;
use crate::field::check_field;
use crate::physics::PhysicsWorld;

/// One overhead camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// The camera id reported in its frames.
    pub id: u32,
    /// Lower-left corner of the area this camera reports, m, field frame.
    pub area_min: Point2<f64>,
    /// Upper-right corner of the area this camera reports, m, field frame.
    pub area_max: Point2<f64>,
    /// Ground point under the camera, m, field frame.
    pub position: Point2<f64>,
    /// Height of the camera above the ground, m.
    pub height: f64,
}

impl Camera {
    /// Whether `p` (m, field frame) is in the area the camera reports.
    pub fn sees(&self, p: Point2<f64>) -> bool {
        p.x >= self.area_min.x
            && p.x <= self.area_max.x
            && p.y >= self.area_min.y
            && p.y <= self.area_max.y
    }
}

/// Whether the ball can be hidden behind robots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Occlusion {
    /// A camera does not see the ball when the ray to it passes through a robot.
    #[default]
    Modelled,
    /// Every camera sees the ball wherever it is in its area.
    Off,
}

/// Settings of the vision emulation.
#[derive(Debug, Clone, PartialEq)]
pub struct VisionConfig {
    /// The cameras; every object inside a camera's area is reported by that camera.
    pub cameras: Vec<Camera>,
    /// Frames per second of every camera, Hz (SSL: 60–75).
    pub frame_rate_hz: f64,
    /// Standard deviation of the position noise on each axis, m (≈ 0.001–0.002).
    pub position_noise_sigma: f64,
    /// Standard deviation of the orientation noise, rad (≈ 0.01).
    pub orientation_noise_sigma: f64,
    /// Delay from capture to delivery, in camera frames (the thesis measured 8).
    pub latency_frames: u32,
    /// Probability that a camera frame is lost, `0 ≤ p < 1`.
    pub drop_probability: f64,
    /// Ball occlusion by robots.
    pub occlusion: Occlusion,
}

impl VisionConfig {
    /// `columns × rows` cameras 4 m above the field, each reporting its tile of the field
    /// and boundary grown by 0.2 m of overlap; 60 Hz, σ = 1.5 mm and 0.01 rad, 8 frames
    /// of latency, no drops, occlusion modelled.
    pub fn grid(field: &FieldGeometry, columns: u32, rows: u32) -> Result<Self, SimError> {
        check_field(field)?;
        if columns == 0 || rows == 0 {
            return Err(SimError::NoCamera);
        }
        let (hx, hy) = (
            field.length() / 2.0 + field.boundary_width(),
            field.width() / 2.0 + field.boundary_width(),
        );
        let (w, h) = (2.0 * hx / columns as f64, 2.0 * hy / rows as f64);
        let overlap = 0.2;
        let mut cameras = Vec::new();
        for r in 0..rows {
            for c in 0..columns {
                let x0 = -hx + w * c as f64;
                let y0 = -hy + h * r as f64;
                cameras.push(Camera {
                    id: r * columns + c,
                    area_min: Point2::new(x0 - overlap, y0 - overlap),
                    area_max: Point2::new(x0 + w + overlap, y0 + h + overlap),
                    position: Point2::new(x0 + w / 2.0, y0 + h / 2.0),
                    height: 4.0,
                });
            }
        }
        Ok(VisionConfig {
            cameras,
            frame_rate_hz: 60.0,
            position_noise_sigma: 0.0015,
            orientation_noise_sigma: 0.01,
            latency_frames: 8,
            drop_probability: 0.0,
            occlusion: Occlusion::Modelled,
        })
    }

    /// Checks every setting.
    pub fn validate(&self) -> Result<(), SimError> {
        if self.cameras.is_empty() {
            return Err(SimError::NoCamera);
        }
        for c in &self.cameras {
            let v = [c.area_min.x, c.area_min.y, c.area_max.x, c.area_max.y, c.position.x];
            if !v.iter().chain([c.position.y, c.height].iter()).all(|v| v.is_finite())
                || c.height <= 0.5
            {
                return Err(SimError::OutOfRange {
                    name: "cameras.height",
                    value: c.height,
                    expected: "finite camera, height > 0.5 m",
                });
            }
        }
        if !(self.frame_rate_hz.is_finite()
            && self.frame_rate_hz > 0.0
            && self.frame_rate_hz <= 500.0)
        {
            return Err(SimError::OutOfRange {
                name: "frame_rate_hz",
                value: self.frame_rate_hz,
                expected: "0 < f ≤ 500 Hz",
            });
        }
        for (name, value) in [
            ("position_noise_sigma", self.position_noise_sigma),
            ("orientation_noise_sigma", self.orientation_noise_sigma),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(SimError::OutOfRange { name, value, expected: "finite and >= 0" });
            }
        }
        if !(0.0..1.0).contains(&self.drop_probability) {
            return Err(SimError::OutOfRange {
                name: "drop_probability",
                value: self.drop_probability,
                expected: "0 ≤ p < 1",
            });
        }
        Ok(())
    }

    /// Time between two frames of one camera, s.
    pub fn frame_period(&self) -> f64 {
        1.0 / self.frame_rate_hz
    }
}

/// Produces camera frames from a [`PhysicsWorld`]: call [`VisionEmulator::update`] after every
/// physics step.
///
/// Every camera captures at `t = k / f` (on the first physics step at or after it; the
/// frame's `t_capture` is that step's time), and the frame is delivered `latency_frames`
/// frame periods later (`t_sent` is the delivery step's time). Positions get independent
/// Gaussian noise per axis, orientations their own; a dropped frame still uses up its
/// frame number, so the receiver can count the losses.
#[derive(Debug, Clone)]
pub struct VisionEmulator {
    config: VisionConfig,
    next_capture: u64,
    frame_numbers: Vec<u32>,
    pending: VecDeque<(f64, VisionFrame)>,
    rng: Pcg64Mcg,
}

impl VisionEmulator {
    /// An emulator drawing its noise from a generator seeded with `seed`.
    pub fn new(config: VisionConfig, seed: u64) -> Result<Self, SimError> {
        config.validate()?;
        let n = config.cameras.len();
        Ok(VisionEmulator {
            config,
            next_capture: 0,
            frame_numbers: vec![0; n],
            pending: VecDeque::new(),
            rng: Pcg64Mcg::seed_from_u64(seed),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &VisionConfig {
        &self.config
    }

    /// Captures if a frame is due at the world's present time and appends every frame
    /// whose delivery time has come to `out`, in capture order, cameras by index.
    pub fn update(&mut self, world: &PhysicsWorld, out: &mut Vec<VisionFrame>) {
        let t = world.time();
        let period = self.config.frame_period();
        // A frame k is due at k·period; half a microsecond of slack absorbs rounding of t.
        if t + 5e-7 >= self.next_capture as f64 * period {
            while (self.next_capture as f64) * period <= t + 5e-7 {
                self.next_capture += 1;
            }
            self.capture(world, t);
        }
        while let Some((release, _)) = self.pending.front() {
            if *release > t + 5e-7 {
                break;
            }
            let (_, mut frame) = self.pending.pop_front().expect("front exists");
            frame.t_sent = t;
            out.push(frame);
        }
    }

    fn capture(&mut self, world: &PhysicsWorld, t: f64) {
        let release = t + self.config.latency_frames as f64 * self.config.frame_period();
        let bp = world.params().ball;
        let ball = world.ball();
        for k in 0..self.config.cameras.len() {
            let cam = self.config.cameras[k];
            let frame_number = self.frame_numbers[k];
            self.frame_numbers[k] = frame_number.wrapping_add(1);
            if self.config.drop_probability > 0.0
                && self.rng.random_bool(self.config.drop_probability)
            {
                continue;
            }
            let sigma = self.config.position_noise_sigma;
            let mut robots = Vec::new();
            for r in world.robots().filter(|r| cam.sees(r.position)) {
                let n = self.noise2();
                let nth: f64 = self.rng.sample(StandardNormal);
                robots.push(RobotObservation {
                    team: r.team,
                    id: r.id,
                    position: r.position + n * sigma,
                    orientation: wrap_angle(
                        r.orientation + nth * self.config.orientation_noise_sigma,
                    ),
                    confidence: 1.0,
                });
            }
            let mut balls = Vec::new();
            if cam.sees(ball.position) && !self.hidden(world, &cam) {
                // The camera reports the ray through the ball's centre cut at z = radius.
                let z = bp.radius + ball.height;
                let seen = cam.position
                    + (ball.position - cam.position)
                        * ((cam.height - bp.radius) / (cam.height - z));
                let n = self.noise2();
                balls.push(BallObservation { position: seen + n * sigma, confidence: 1.0 });
            }
            self.pending.push_back((
                release,
                VisionFrame {
                    camera_id: cam.id,
                    frame_number,
                    t_capture: t,
                    t_sent: t,
                    robots,
                    balls,
                },
            ));
        }
    }

    fn noise2(&mut self) -> Vector2<f64> {
        let x: f64 = self.rng.sample(StandardNormal);
        let y: f64 = self.rng.sample(StandardNormal);
        Vector2::new(x, y)
    }

    /// Whether a robot blocks the camera's ray to the ball centre.
    fn hidden(&self, world: &PhysicsWorld, cam: &Camera) -> bool {
        if self.config.occlusion == Occlusion::Off {
            return false;
        }
        let rp = world.params().robot;
        let b = world.ball();
        let z = world.params().ball.radius + b.height;
        if z >= rp.height || z >= cam.height {
            return false;
        }
        // The ray is below the robots' tops over this stretch from the ball toward the camera.
        let reach = (rp.height - z) / (cam.height - z);
        let seg = crate::field::Segment {
            a: b.position,
            b: b.position + (cam.position - b.position) * reach,
        };
        world.robots().any(|r| (seg.closest_point(r.position) - r.position).norm() < rp.radius)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::{BallTruth, PhysicsParams};
    use smallsize_types::Team;

    #[test]
    fn a_robot_between_ball_and_camera_hides_the_ball() {
        let field = FieldGeometry::division_b();
        let mut cfg = VisionConfig::grid(&field, 1, 1).unwrap();
        cfg.latency_frames = 0;
        let mut w = PhysicsWorld::for_field(PhysicsParams::default(), &field, 0).unwrap();
        // Camera over the origin at 4 m; ball at 2 m, a robot 0.12 m toward the camera.
        w.place_ball(BallTruth::at_rest(Point2::new(2.0, 0.0))).unwrap();
        w.place_robot(Team::Blue, 1, Point2::new(1.88, 0.0), 0.0).unwrap();
        let mut v = VisionEmulator::new(cfg.clone(), 0).unwrap();
        let mut out = Vec::new();
        v.update(&w, &mut out);
        assert_eq!(out.len(), 1);
        assert!(out[0].balls.is_empty());
        assert_eq!(out[0].robots.len(), 1);
        // The same robot behind the ball (away from the camera) hides nothing.
        w.place_robot(Team::Blue, 1, Point2::new(2.12, 0.0), 0.0).unwrap();
        let mut v = VisionEmulator::new(cfg, 0).unwrap();
        out.clear();
        v.update(&w, &mut out);
        assert_eq!(out[0].balls.len(), 1);
    }

    #[test]
    fn bad_configs_are_rejected() {
        let field = FieldGeometry::division_a();
        let mut cfg = VisionConfig::grid(&field, 2, 2).unwrap();
        cfg.drop_probability = 1.0;
        assert!(VisionEmulator::new(cfg.clone(), 0).is_err());
        cfg.drop_probability = 0.0;
        cfg.frame_rate_hz = 0.0;
        assert!(VisionEmulator::new(cfg.clone(), 0).is_err());
        cfg.cameras.clear();
        assert_eq!(VisionEmulator::new(cfg, 0).unwrap_err(), SimError::NoCamera);
        assert_eq!(VisionConfig::grid(&field, 0, 2).unwrap_err(), SimError::NoCamera);
    }
}
