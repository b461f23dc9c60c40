//! Vision emulation statistics measured against the configuration: noise σ, drop rate,
//! latency, frame rate, and the capture time matching the true state.

use nalgebra::{Point2, Vector2};
use smallsize_protocol::VisionFrame;
use smallsize_sim::{SimCommand, SimConfig, Simulator};
use smallsize_types::{Team, wrap_angle};

fn config(fps: f64, latency: u32, drop: f64, sigma: f64) -> SimConfig {
    let mut c = SimConfig::division_b();
    c.vision.frame_rate_hz = fps;
    c.vision.latency_frames = latency;
    c.vision.drop_probability = drop;
    c.vision.position_noise_sigma = sigma;
    c.vision.orientation_noise_sigma = 0.01;
    c
}

/// Static robots: the observed errors have the configured σ (position per axis and
/// orientation) and zero mean.
#[test]
fn noise_matches_the_configured_sigma() {
    for sigma in [0.001, 0.002] {
        let mut sim = Simulator::with_teams(config(60.0, 8, 0.0, sigma), 5, 6).unwrap();
        let truth: Vec<_> = sim.world().robots().copied().collect();
        let (mut ex, mut ey, mut eth) = (Vec::new(), Vec::new(), Vec::new());
        while sim.time() < 10.0 {
            for f in sim.step() {
                for o in &f.robots {
                    let t = truth.iter().find(|r| r.team == o.team && r.id == o.id).unwrap();
                    ex.push(o.position.x - t.position.x);
                    ey.push(o.position.y - t.position.y);
                    eth.push(wrap_angle(o.orientation - t.orientation));
                }
            }
        }
        // the robots never received a command, so they stand still
        let now: Vec<_> = sim.world().robots().copied().collect();
        assert_eq!(now, truth);
        for (errors, s) in [(&ex, sigma), (&ey, sigma), (&eth, 0.01)] {
            let n = errors.len() as f64;
            assert!(n > 5000.0);
            let mean = errors.iter().sum::<f64>() / n;
            let sd = (errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
            // standard errors: σ/√n for the mean, σ/√(2n) for σ; allow four of each
            assert!(mean.abs() < 4.0 * s / n.sqrt(), "mean {mean}");
            assert!((sd - s).abs() < 4.0 * s / (2.0 * n).sqrt(), "σ {sd} vs {s}");
        }
    }
}

/// Frame numbers count every capture; the fraction missing matches the drop probability.
#[test]
fn drop_rate_matches_the_configuration() {
    for p in [0.05, 0.2] {
        let mut sim = Simulator::new(config(75.0, 0, p, 0.0015), 11).unwrap();
        let mut seen = [0u32; 2];
        let mut last = [0u32; 2];
        while sim.time() < 40.0 {
            for f in sim.step() {
                seen[f.camera_id as usize] += 1;
                last[f.camera_id as usize] = f.frame_number;
            }
        }
        for cam in 0..2 {
            let captured = (last[cam] + 1) as f64;
            let rate = 1.0 - seen[cam] as f64 / captured;
            let se = (p * (1.0 - p) / captured).sqrt();
            assert!((rate - p).abs() < 4.0 * se, "camera {cam}: {rate} vs {p}");
            // 75 Hz over 40 s
            assert!((captured - 75.0 * 40.0).abs() <= 2.0, "{captured}");
        }
    }
}

/// Each frame arrives `latency / fps` after its capture (to within one physics step) and
/// shows the world as it was at `t_capture`, not at `t_sent`.
#[test]
fn latency_matches_the_configuration() {
    for (fps, latency) in [(60.0, 8), (75.0, 3), (60.0, 0)] {
        let mut sim = Simulator::new(config(fps, latency, 0.0, 0.0005), 2).unwrap();
        sim.teleport(smallsize_sim::Teleport::Robot {
            team: Team::Yellow,
            id: 4,
            position: Point2::new(-2.0, 0.5),
            orientation: 0.0,
        })
        .unwrap();
        let mut history: Vec<(f64, Point2<f64>)> = Vec::new();
        let mut frames: Vec<VisionFrame> = Vec::new();
        let mut k = 0u32;
        while sim.time() < 3.0 {
            if k.is_multiple_of(16) {
                let cmd = SimCommand::velocity(Vector2::new(1.5, 0.0), 0.0);
                sim.set_command(Team::Yellow, 4, &cmd).unwrap();
            }
            k += 1;
            frames.extend(sim.step());
            history.push((sim.time(), sim.world().robot(Team::Yellow, 4).unwrap().position));
        }
        let expected = latency as f64 / fps;
        let mut checked = 0;
        for f in frames.iter().filter(|f| f.t_capture > 1.0 && !f.robots.is_empty()) {
            let delay = f.t_sent - f.t_capture;
            assert!((delay - expected).abs() <= sim.dt() + 1e-9, "{delay} vs {expected}");
            let at = |t: f64| history.iter().find(|(h, _)| (h - t).abs() < 1e-9).unwrap().1;
            let seen = f.robots[0].position;
            // 0.5 mm noise: the capture-time truth is within 3 mm, the send-time one
            // is 1.5 m/s × delay away
            assert!((seen - at(f.t_capture)).norm() < 0.003);
            if latency > 0 {
                assert!((seen - at(f.t_sent)).norm() > 0.9 * 1.5 * expected);
            }
            checked += 1;
        }
        assert!(checked as f64 > 1.5 * fps, "{checked}");
        // frames come at the frame rate
        let cam0: Vec<_> = frames.iter().filter(|f| f.camera_id == 0).collect();
        let span = cam0.last().unwrap().t_capture - cam0[0].t_capture;
        let rate = (cam0.len() - 1) as f64 / span;
        assert!((rate - fps).abs() < 0.01 * fps, "{rate}");
    }
}
