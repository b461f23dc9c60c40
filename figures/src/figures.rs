//! The thesis's figures regenerated as SVG from the crates' code (`smallsize figures`).
//!
//! | file | thesis | data |
//! |---|---|---|
//! | `fig6_3_delay_trajectories.svg` | 6.3 | `sim` closed loop, pose control (6.6) on the raw delayed vision pose, 0/4/8/15 frames |
//! | `fig6_5_compensated_trajectories.svg` | 6.5 | the same with 8 frames, raw vs `estimation::DelayCompensator` |
//! | `fig6_6_position_error.svg` | 6.6 | error of the pose the controller used vs the simulator's truth, 8 frames |
//! | `fig3_5_step_coast.svg`, `fig3_6_step_brake.svg` | 3.5, 3.6 | `motor::StepExperiment::thesis_figs_3_5_3_6` |
//! | `fig4_6_rrt.svg`, `fig4_10_goal_rrt.svg`, `fig4_12…13_goal_rrt_k(1).svg`, `fig4_15…16_errt_k(1).svg` | 4.6, 4.10, 4.12–4.13, 4.15–4.16 | `planning::Planner` trees (`tree_edges`) and paths on one scene; two consecutive frames for 4.12/4.13 and 4.15/4.16 |
//! | `fig5_5_blockers.svg` … `fig5_16_defense_avoidance.svg` | 5.5, 5.9, 5.12, 5.13, 5.16 | `strategy` formation functions |
//!
//! `figures.json` in the same directory holds the numbers the figures show (deviations,
//! settling times, tree sizes, formation checks).

use std::f64::consts::{PI, TAU};

use nalgebra::{Isometry2, Point2, Vector2};
use serde_json::{Value, json};
use smallsize_estimation::{
    BallSample, DelayCompensator, DelaySystem, GainSchedule, PoseNoise, thesis_line_fit,
};
use smallsize_kinematics::{PoseController, RobotGeometry, field_to_robot, robot_to_field};
use smallsize_motor::{Deceleration, Rpm, StepExperiment, settling_time_s};
use smallsize_planning::{Algorithm, Planner, PlannerConfig, WaypointCache, World};
use smallsize_protocol::CameraMerger;
use smallsize_sim::{SimCommand, SimConfig, Simulator, Teleport};
use smallsize_strategy::{
    DefenderParams, FormationCircle, Interval, ball_blockers, behind_ball_pose,
    circle_tangent_points, defenders, defense_area_sub_destination, goalie_position, shot_analysis,
};
use smallsize_types::{BodyVelocity, FieldEnd, FieldGeometry, FieldVelocity, Pose, Team};

use crate::svg::{Canvas, Plot, Series};

/// Why a figure could not be drawn (a crate refused its inputs, or a run went wrong).
pub type FigureError = Box<dyn std::error::Error + Send + Sync>;
type Result<T, E = FigureError> = std::result::Result<T, E>;

/// Every figure as `(file name, SVG text)`, and the numbers they show (`figures.json`).
#[derive(Debug, Clone)]
pub struct Figures {
    /// `(file name, SVG document)` per figure, in drawing order.
    pub files: Vec<(String, String)>,
    /// The numbers the figures show, keyed by chapter.
    pub numbers: Value,
}

/// A `FigureError` with a message.
fn fail(message: &str) -> FigureError {
    message.into()
}

/// Delays of fig. 6.3, frames.
pub const DELAYS: [u32; 4] = [0, 4, 8, 15];
/// The reference path: a circle of this radius, m …
const REF_RADIUS_M: f64 = 1.0;
/// … centred here, m, field frame …
const REF_CENTRE: (f64, f64) = (-1.5, 0.0);
/// … travelled at this speed, m/s.
const REF_SPEED_MPS: f64 = 1.2;
/// Length of each closed-loop run, s (a little over one and a half laps).
const RUN_S: f64 = 8.0;
/// Tracking error is measured after this settling time, s.
const SETTLE_S: f64 = 1.0;
/// Heading gain of (6.6), as the AI uses it.
const HEADING_GAIN: f64 = 0.15;
/// Position gain `K_p` of (6.6) per frame: the thesis's deadbeat `K_p = 1` oscillates
/// on the simulator's lagging robots even without vision delay, so the tracking loop uses
/// a lower gain plus the reference velocity as feed-forward.
/// (0.05 per frame = 3 s⁻¹: 2 cm RMS tracking without delay, measured.)
const POSITION_GAIN: f64 = 0.05;
/// The AI's limits (`AiConfig::new`): m/s², rad/s; and a top speed, m/s.
const MAX_ACCEL_MPS2: f64 = 3.0;
const MAX_OMEGA_RADPS: f64 = 6.0;
const MAX_SPEED_MPS: f64 = 2.5;
/// The actuator lag the estimator models, s (the simulator's robots: 0.04 s).
const ACTUATOR_LAG_S: f64 = 0.04;
const ROBOT_R: f64 = 0.09;
const BALL_R: f64 = 0.0215;
const COLORS: [&str; 4] = ["#1b5e20", "#1565c0", "#ef6c00", "#c62828"];

/// Draws every figure (pure: nothing is written; the binary writes the files and
/// `figures.json`).
///
/// # Errors
/// A crate that refuses the figure's inputs, or a simulated run that loses its robot.
pub fn figures() -> Result<Figures> {
    let files = std::cell::RefCell::new(Vec::new());
    let write = |name: &str, svg: String| -> Result<()> {
        files.borrow_mut().push((name.to_string(), svg));
        Ok(())
    };
    let mut numbers = serde_json::Map::new();
    numbers.insert("delay".into(), delay_figures(&write)?);
    numbers.insert("motor".into(), motor_figures(&write)?);
    numbers.insert("planner".into(), planner_figures(&write)?);
    numbers.insert("formations".into(), formation_figures(&write)?);
    Ok(Figures { files: files.into_inner(), numbers: Value::Object(numbers) })
}

// ---------------------------------------------------------------------------------------
// Chapter 6: vision delay.

/// The reference point at time `t`, m.
fn reference(t: f64) -> (f64, f64) {
    let a = -PI / 2.0 + REF_SPEED_MPS / REF_RADIUS_M * t;
    (REF_CENTRE.0 + REF_RADIUS_M * a.cos(), REF_CENTRE.1 + REF_RADIUS_M * a.sin())
}

/// One closed-loop run, sampled once per AI frame.
#[derive(Debug, Default)]
struct Run {
    t: Vec<f64>,
    /// The simulator's true position, m.
    truth: Vec<(f64, f64)>,
    /// The position the controller used, m.
    used: Vec<(f64, f64)>,
}

impl Run {
    /// RMS distance of the truth to the reference after the settling time, m.
    fn tracking_rms(&self) -> f64 {
        rms(self.t.iter().zip(&self.truth).filter(|(t, _)| **t >= SETTLE_S).map(|(t, p)| {
            let r = reference(*t);
            (p.0 - r.0).hypot(p.1 - r.1)
        }))
    }

    /// RMS distance of the used pose to the truth after the settling time, m.
    fn control_error_rms(&self) -> f64 {
        rms(self.errors().filter(|(t, _)| *t >= SETTLE_S).map(|(_, e)| e))
    }

    fn errors(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.t
            .iter()
            .zip(self.truth.iter().zip(&self.used))
            .map(|(t, (a, b))| (*t, (a.0 - b.0).hypot(a.1 - b.1)))
    }
}

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v * v, n + 1));
    if n == 0 { f64::NAN } else { (sum / n as f64).sqrt() }
}

/// Drives the simulated robot along the reference with pose control (6.6) and the AI's
/// saturation, on the raw delayed vision pose or the delay compensator's estimate.
fn closed_loop(delay: u32, compensate: bool) -> Result<Run> {
    let mut config = SimConfig::division_b();
    config.vision.latency_frames = delay;
    let period = config.vision.frame_period();
    let mut sim = Simulator::new(config, 3)?;
    let start = reference(0.0);
    sim.teleport(Teleport::Robot {
        team: Team::Blue,
        id: 0,
        position: Point2::new(start.0, start.1),
        orientation: 0.0,
    })?;
    let controller = PoseController::new(period, POSITION_GAIN, HEADING_GAIN)?;
    let geometry = RobotGeometry::thesis();
    let system = DelaySystem::new(delay as usize, period)?;
    let mut estimator: Option<DelayCompensator> = None;
    let mut merger = CameraMerger::default();
    let mut latest: Option<Pose> = None;
    let mut last_capture = f64::NEG_INFINITY;
    let mut run = Run::default();
    let mut next_tick = 0.0;
    let zero = FieldVelocity { linear: Vector2::zeros(), angular: 0.0 };
    let (mut command, mut executed) = (zero, zero);
    while sim.time() < RUN_S {
        let frames = sim.step();
        let mut fresh = None;
        for frame in frames {
            let merged = merger.push(frame);
            if merged.t_capture > last_capture
                && let Some(r) = merged.robots.iter().find(|r| r.team == Team::Blue && r.id == 0)
            {
                last_capture = merged.t_capture;
                fresh = Some(Pose::new(r.position.x, r.position.y, r.orientation));
            }
        }
        if let Some(z) = fresh {
            latest = Some(z);
            if compensate {
                match &mut estimator {
                    Some(e) => {
                        e.correct(z)?;
                    }
                    None => {
                        estimator = Some(DelayCompensator::new(
                            system,
                            &PoseNoise::TYPICAL,
                            GainSchedule::TimeVarying,
                            z,
                        )?)
                    }
                }
            }
        }
        if sim.time() + 1e-9 < next_tick {
            continue;
        }
        next_tick += period;
        let now = sim.time();
        let Some(raw) = latest else { continue };
        let pose = match &estimator {
            Some(e) => e.estimate(),
            None => raw,
        };
        let current = Isometry2::new(Vector2::new(pose.x, pose.y), pose.theta);
        let r = reference(now);
        let target = Isometry2::new(Vector2::new(r.0, r.1), 0.0);
        // The AI's drive chain (ai.rs): (6.6), speed cap, acceleration limit relative to
        // the last command, angular clamp, direction-preserving wheel saturation.
        let mut v = controller.field_velocity(&current, &target);
        // Feed-forward of the reference's own velocity.
        let ahead = reference(now + period);
        v.linear += Vector2::new(ahead.0 - r.0, ahead.1 - r.1) / period;
        let n = v.linear.norm();
        if n > MAX_SPEED_MPS {
            v.linear *= MAX_SPEED_MPS / n;
        }
        let dv_max = MAX_ACCEL_MPS2 * period;
        let dv = v.linear - command.linear;
        if dv.norm() > dv_max {
            v.linear = command.linear + dv * (dv_max / dv.norm());
        }
        v.angular = v.angular.clamp(-MAX_OMEGA_RADPS, MAX_OMEGA_RADPS);
        let body = field_to_robot(&v, &current);
        let body = geometry
            .saturate_preserving_direction(&body)
            .map(|s| s.velocity)
            .unwrap_or(BodyVelocity { linear: Vector2::zeros(), angular: 0.0 });
        sim.set_command(Team::Blue, 0, &SimCommand::velocity(body.linear, body.angular))?;
        command = robot_to_field(&body, &current);
        // The estimator replays what the robot is expected to execute over the frame: the
        // command through the first-order actuator lag, averaged over the frame (ai.rs).
        let e = (-period / ACTUATOR_LAG_S).exp();
        let mean_factor = ACTUATOR_LAG_S / period * (1.0 - e);
        let mean = command.linear + (executed.linear - command.linear) * mean_factor;
        let mean_w = command.angular + (executed.angular - command.angular) * mean_factor;
        executed.linear = command.linear + (executed.linear - command.linear) * e;
        executed.angular = command.angular + (executed.angular - command.angular) * e;
        if let Some(est) = &mut estimator {
            est.predict(FieldVelocity::new(mean.x, mean.y, mean_w), period)?;
        }
        let truth = sim
            .world()
            .robot(Team::Blue, 0)
            .ok_or_else(|| fail("the robot left the simulation"))?;
        run.t.push(now);
        run.truth.push((truth.position.x, truth.position.y));
        run.used.push((pose.x, pose.y));
    }
    Ok(run)
}

fn reference_series() -> Series {
    let pts = (0..=360)
        .map(|k| reference(k as f64 / 360.0 * TAU * REF_RADIUS_M / REF_SPEED_MPS))
        .collect();
    Series::new("reference", "#000000", pts).dashed()
}

fn delay_figures(write: &dyn Fn(&str, String) -> Result<()>) -> Result<Value> {
    let source = "Source: smallsize-sim closed loop (division B, 60 Hz vision), kinematics::PoseController (6.6, K_p 0.05/frame + feed-forward), the AI’s limits and saturation";
    let mut plot = Plot::new(
        "Fig. 6.3: trajectories with 0/4/8/15 frames of vision delay, no compensation",
        source,
        "x, m (field frame)",
        "y, m (field frame)",
    );
    plot.equal_axes = true;
    plot.series.push(reference_series());
    let mut tracking = serde_json::Map::new();
    for (delay, color) in DELAYS.into_iter().zip(COLORS) {
        let run = closed_loop(delay, false)?;
        tracking.insert(delay.to_string(), json!(run.tracking_rms()));
        plot.series.push(Series::new(&format!("delay {delay} frames"), color, run.truth));
    }
    write("fig6_3_delay_trajectories.svg", plot.to_svg())?;

    let raw = closed_loop(8, false)?;
    let compensated = closed_loop(8, true)?;
    let mut plot = Plot::new(
        "Fig. 6.5: 8 frames of delay, raw vision pose vs the delay-compensating estimator",
        &format!("{source}; estimator: estimation::DelayCompensator (D = 8, time-varying gain)"),
        "x, m (field frame)",
        "y, m (field frame)",
    );
    plot.equal_axes = true;
    plot.series.push(reference_series());
    plot.series.push(Series::new("raw delayed pose", COLORS[3], raw.truth.clone()));
    plot.series.push(Series::new("compensated", COLORS[1], compensated.truth.clone()));
    write("fig6_5_compensated_trajectories.svg", plot.to_svg())?;

    let mut plot = Plot::new(
        "Fig. 6.6: position error of the pose used for control, 8 frames of delay",
        &format!("{source}; error = |pose used by the controller − simulator truth|"),
        "time, s",
        "position error, m",
    );
    plot.series.push(Series::new("raw delayed pose", COLORS[3], raw.errors().collect()));
    plot.series.push(Series::new("compensated", COLORS[1], compensated.errors().collect()));
    write("fig6_6_position_error.svg", plot.to_svg())?;
    Ok(json!({
        "tracking_rms_m": tracking,
        "delay8_raw": {"tracking_rms_m": raw.tracking_rms(), "control_error_rms_m": raw.control_error_rms()},
        "delay8_compensated": {"tracking_rms_m": compensated.tracking_rms(), "control_error_rms_m": compensated.control_error_rms()},
    }))
}

// ---------------------------------------------------------------------------------------
// Chapter 3: motor step responses.

fn motor_figures(write: &dyn Fn(&str, String) -> Result<()>) -> Result<Value> {
    let base = StepExperiment::thesis_figs_3_5_3_6(Deceleration::Coast);
    // Brake above 1.5 quanta of the speed measurement (one pulse per control period).
    let quantum_rpm = base.resolution.angle_per_pulse_rad() / base.control_period_s * 60.0 / TAU;
    let mut out = serde_json::Map::new();
    for (name, verb, file, fig, deceleration) in [
        ("coast", "coasting", "fig3_5_step_coast.svg", "3.5", Deceleration::Coast),
        (
            "brake",
            "braking",
            "fig3_6_step_brake.svg",
            "3.6",
            Deceleration::Brake { margin: Rpm(1.5 * quantum_rpm) },
        ),
    ] {
        let experiment = StepExperiment::thesis_figs_3_5_3_6(deceleration);
        let samples: Vec<_> = experiment.run()?.collect();
        let settle = settling_time_s(samples.iter().copied(), 0.02);
        let mut plot = Plot::new(
            &format!("Fig. {fig}: speed step 2000 → 1000 rpm, {verb}"),
            &format!(
                "Source: smallsize-motor StepExperiment::thesis_figs_3_5_3_6 ({name}), EC45 flat model, PD speed loop at 1 kHz; settles within 2 % in {}",
                settle.map_or("—".into(), |t| format!("{t:.3} s"))
            ),
            "time, s",
            "speed, rpm",
        );
        plot.series.push(
            Series::new(
                "target",
                "#000000",
                samples.iter().map(|s| (s.time_s, s.target.0)).collect(),
            )
            .dashed(),
        );
        plot.series.push(Series::new(
            "measured (encoder, 1 ms)",
            "#9e9e9e",
            samples.iter().map(|s| (s.time_s, s.measured.0)).collect(),
        ));
        plot.series.push(Series::new(
            "shaft speed",
            COLORS[1],
            samples.iter().map(|s| (s.time_s, s.speed.0)).collect(),
        ));
        write(file, plot.to_svg())?;
        out.insert(name.into(), json!({"settling_time_s": settle, "samples": samples.len()}));
    }
    Ok(Value::Object(out))
}

// ---------------------------------------------------------------------------------------
// Chapter 4: planner trees.

fn scene() -> Result<World> {
    let mut world = World::new(&FieldGeometry::division_b(), ROBOT_R)?;
    // A staggered wall of robots between start and goal.
    for k in 0..7 {
        let y = -1.5 + 0.45 * k as f64;
        world.push_circle(Point2::new(-0.4 + 0.15 * (k % 2) as f64, y), ROBOT_R)?;
    }
    for k in 0..5 {
        world.push_circle(Point2::new(1.3, 0.6 - 0.4 * k as f64), ROBOT_R)?;
    }
    world.push_circle(Point2::new(-2.0, 0.8), ROBOT_R)?;
    world.push_circle(Point2::new(2.3, 1.5), ROBOT_R)?;
    Ok(world)
}

const START: (f64, f64) = (-3.2, -0.3);
const GOAL: (f64, f64) = (3.2, 0.4);

fn field_canvas(length: f64, width: f64) -> Canvas {
    let b = 0.3;
    let mut c =
        Canvas::new(-length / 2.0 - b, length / 2.0 + b, -width / 2.0 - b, width / 2.0 + b, 900.0);
    c.rect(
        (-length / 2.0 - b, -width / 2.0 - b),
        (length / 2.0 + b, width / 2.0 + b),
        "fill:#2e7d32",
    );
    c.rect(
        (-length / 2.0, -width / 2.0),
        (length / 2.0, width / 2.0),
        "fill:none;stroke:white;stroke-width:1.5",
    );
    c.line((0.0, -width / 2.0), (0.0, width / 2.0), "stroke:white;stroke-width:1.5");
    c
}

fn planner_figures(write: &dyn Fn(&str, String) -> Result<()>) -> Result<Value> {
    let world = scene()?;
    let (start, goal) = (Point2::new(START.0, START.1), Point2::new(GOAL.0, GOAL.1));
    let draw = |planner: &Planner,
                path: &[Point2<f64>],
                file: &str,
                title: &str,
                nodes: usize|
     -> Result<()> {
        let mut c =
            field_canvas(FieldGeometry::division_b().length(), FieldGeometry::division_b().width());
        for (a, b) in planner.tree_edges() {
            c.line((a.x, a.y), (b.x, b.y), "stroke:#e0e0e0;stroke-width:0.8");
        }
        for k in 0..7 {
            c.circle(
                (-0.4 + 0.15 * (k % 2) as f64, -1.5 + 0.45 * k as f64),
                ROBOT_R,
                "fill:#fdd835;stroke:black",
            );
        }
        for k in 0..5 {
            c.circle((1.3, 0.6 - 0.4 * k as f64), ROBOT_R, "fill:#fdd835;stroke:black");
        }
        c.circle((-2.0, 0.8), ROBOT_R, "fill:#fdd835;stroke:black");
        c.circle((2.3, 1.5), ROBOT_R, "fill:#fdd835;stroke:black");
        let pts: Vec<(f64, f64)> = path.iter().map(|p| (p.x, p.y)).collect();
        c.polyline(Some("path"), &pts, false, "fill:none;stroke:#d50000;stroke-width:2.5");
        c.circle(START, 0.06, "fill:#1e88e5;stroke:white");
        c.circle(GOAL, 0.06, "fill:white;stroke:#1e88e5;stroke-width:2");
        write(
            file,
            c.to_svg(
                title,
                &format!("Source: smallsize-planning Planner (step 0.4 m, seed 1, tree_edges) on a 14-robot scene, division B; {nodes} tree nodes (grey), path red"),
            ),
        )
    };
    let mut out = serde_json::Map::new();
    let config = |algorithm: Algorithm, p_goal: f64| {
        // Every planner grows with the same Δt (0.4 m) so the trees compare.
        let mut c = PlannerConfig::new(algorithm);
        c.p_goal = p_goal;
        c.step = 0.4;
        c.goal_tolerance = 0.4;
        c
    };
    // Fig. 4.6: random targets only; fig. 4.10: goal and random equally likely.
    for (cfg, name, file, title) in [
        (
            config(Algorithm::Rrt, 0.0),
            "rrt",
            "fig4_6_rrt.svg",
            "Fig. 4.6: basic RRT (random target points) with obstacles",
        ),
        (
            config(Algorithm::GoalRrt, 0.5),
            "goal_rrt",
            "fig4_10_goal_rrt.svg",
            "Fig. 4.10: goal-biased RRT, goal and random target equally likely, with obstacles",
        ),
    ] {
        let mut planner = Planner::new(cfg)?;
        let plan = planner.plan(&world, start, goal, &mut WaypointCache::default())?;
        draw(&planner, &plan.path, file, title, plan.nodes)?;
        out.insert(name.into(), plan_json(&world, &plan));
    }
    // Figs. 4.12/4.13 and 4.15/4.16: two consecutive frames of goal-RRT (0.5) and ERRT
    // (goal 0.2, waypoint 0.7, random 0.1) with the waypoint cache carried over.
    for (cfg, name, files, label) in [
        (
            config(Algorithm::GoalRrt, 0.5),
            "goal_rrt_frames",
            ["fig4_12_goal_rrt_k.svg", "fig4_13_goal_rrt_k1.svg"],
            ["Fig. 4.12", "Fig. 4.13", "goal-biased RRT (goal / random 0.5 / 0.5)"],
        ),
        (
            PlannerConfig::new(Algorithm::Errt),
            "errt_frames",
            ["fig4_15_errt_k.svg", "fig4_16_errt_k1.svg"],
            ["Fig. 4.15", "Fig. 4.16", "ERRT (goal / random / waypoint 0.2 / 0.1 / 0.7)"],
        ),
    ] {
        let mut planner = Planner::new(cfg)?;
        let mut cache = WaypointCache::default();
        let first = planner.plan(&world, start, goal, &mut cache)?;
        draw(
            &planner,
            &first.path,
            files[0],
            &format!("{}: {}, frame k", label[0], label[2]),
            first.nodes,
        )?;
        let second = planner.plan(&world, start, goal, &mut cache)?;
        draw(
            &planner,
            &second.path,
            files[1],
            &format!("{}: {}, frame k + 1", label[1], label[2]),
            second.nodes,
        )?;
        out.insert(
            name.into(),
            json!({"k": plan_json(&world, &first), "k1": plan_json(&world, &second),
                "deviation_m": path_deviation(&first.path, &second.path)}),
        );
    }
    // The thesis's claims over 20 seeds: the goal bias grows smaller trees, and ERRT's
    // consecutive paths deviate less than goal-RRT's.
    let mut seeds = serde_json::Map::new();
    for (cfg, name) in [
        (config(Algorithm::Rrt, 0.0), "rrt"),
        (config(Algorithm::GoalRrt, 0.5), "goal_rrt"),
        (PlannerConfig::new(Algorithm::Errt), "errt"),
    ] {
        let (mut nodes, mut deviation) = (0.0, 0.0);
        for seed in 1..=SEEDS {
            let mut planner = Planner::new(PlannerConfig { seed, ..cfg })?;
            let mut cache = WaypointCache::default();
            let a = planner.plan(&world, start, goal, &mut cache)?;
            let b = planner.plan(&world, start, goal, &mut cache)?;
            nodes += (a.nodes + b.nodes) as f64 / 2.0;
            deviation += path_deviation(&a.path, &b.path);
        }
        let n = SEEDS as f64;
        seeds.insert(
            name.into(),
            json!({"mean_nodes": nodes / n, "mean_frame_deviation_m": deviation / n}),
        );
    }
    out.insert("over_seeds".into(), Value::Object(seeds));
    Ok(Value::Object(out))
}

/// Seeds the planner statistics average over.
const SEEDS: u64 = 20;

/// Symmetric mean distance between two paths, m: points every 5 cm along each, to the
/// other path's polyline.
fn path_deviation(a: &[Point2<f64>], b: &[Point2<f64>]) -> f64 {
    0.5 * (one_way(a, b) + one_way(b, a))
}

fn one_way(a: &[Point2<f64>], b: &[Point2<f64>]) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for w in a.windows(2) {
        let len = (w[1] - w[0]).norm();
        let steps = (len / 0.05).ceil().max(1.0) as usize;
        for k in 0..steps {
            let p = w[0] + (w[1] - w[0]) * (k as f64 / steps as f64);
            sum += distance_to_polyline(p, b);
            n += 1;
        }
    }
    if n == 0 { 0.0 } else { sum / n as f64 }
}

fn distance_to_polyline(p: Point2<f64>, line: &[Point2<f64>]) -> f64 {
    if line.len() == 1 {
        return (p - line[0]).norm();
    }
    line.windows(2)
        .map(|w| {
            let d = w[1] - w[0];
            let t = if d.norm_squared() > 0.0 {
                ((p - w[0]).dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (p - (w[0] + d * t)).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

fn plan_json(world: &World, plan: &smallsize_planning::Plan) -> Value {
    json!({
        "nodes": plan.nodes,
        "reached": plan.reached(),
        "path_free": world.is_path_free(&plan.path),
        "waypoints": plan.path.len(),
        "length_m": smallsize_planning::path_length(&plan.path),
    })
}

// ---------------------------------------------------------------------------------------
// Chapter 5: formations.

fn strategy_canvas(f: &FieldGeometry) -> Canvas {
    let mut c = field_canvas(f.length(), f.width());
    c.circle((0.0, 0.0), f.center_circle_radius(), "fill:none;stroke:white;stroke-width:1.5");
    for end in [FieldEnd::Ours, FieldEnd::Theirs] {
        let poly: Vec<(f64, f64)> =
            f.defense_area_polygon(end, 0.0).iter().map(|p| (p.x, p.y)).collect();
        c.polyline(None, &poly, true, "fill:rgba(255,255,255,0.15);stroke:white;stroke-width:1.5");
        let gx = f.goal_line_x(end);
        let gw = f.goal_width() / 2.0;
        c.line((gx, -gw), (gx, gw), "stroke:#eeeeee;stroke-width:4");
    }
    c
}

fn robot(c: &mut Canvas, p: Point2<f64>, color: &str, label: &str) {
    c.circle((p.x, p.y), ROBOT_R, &format!("fill:{color};stroke:black"));
    if !label.is_empty() {
        c.text((p.x + ROBOT_R, p.y + ROBOT_R), label);
    }
}

fn ball(c: &mut Canvas, p: Point2<f64>) {
    c.circle((p.x, p.y), 1.5 * BALL_R, "fill:orange;stroke:black");
}

/// Whether `p` lies inside the closed polygon `poly` (even-odd rule).
fn inside(poly: &[Point2<f64>], p: Point2<f64>) -> bool {
    let mut odd = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + n - 1) % n]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y) {
            odd = !odd;
        }
    }
    odd
}

fn formation_figures(write: &dyn Fn(&str, String) -> Result<()>) -> Result<Value> {
    let f = FieldGeometry::division_b();
    let source = "Source: smallsize-strategy formation functions on the division B field (our goal at −x); generated by `smallsize figures`";
    let mut out = serde_json::Map::new();

    // Fig. 5.5: three blockers on a circle around the ball, the middle on the ball–goal line.
    let mut c = strategy_canvas(&f);
    let g = f.goal_center(FieldEnd::Ours);
    let r = 0.5 + ROBOT_R + 0.06;
    let mut radius_error: f64 = 0.0;
    for b in [Point2::new(-1.2, 1.2), Point2::new(0.8, -1.0)] {
        c.circle((b.x, b.y), r, "fill:none;stroke:#ffeb3b;stroke-dasharray:4 3");
        c.line((b.x, b.y), (g.x, g.y), "stroke:red;stroke-width:1.2");
        for (p, l) in ball_blockers(b, g, r, 2.4 * ROBOT_R, 3).into_iter().zip(["L", "M", "R"]) {
            radius_error = radius_error.max(((p - b).norm() - r).abs());
            robot(&mut c, p, "#1e88e5", l);
        }
        ball(&mut c, b);
    }
    write(
        "fig5_5_blockers.svg",
        c.to_svg("Fig. 5.5: ball blocking with three robots", &format!("{source}: ball_blockers")),
    )?;
    out.insert("blockers_radius_error_m".into(), json!(radius_error));

    // Fig. 5.9: defenders on the grown defense area, for three ball positions.
    let mut c = strategy_canvas(&f);
    let params = DefenderParams {
        clearance_m: ROBOT_R + 0.05,
        spacing_m: 2.4 * ROBOT_R,
        split_angle_rad: None,
    };
    let area = f.defense_area_polygon(FieldEnd::Ours, 0.0);
    let mut defenders_inside = 0;
    for (b, color) in [
        (Point2::new(-1.5, -1.8), "#1e88e5"),
        (Point2::new(-0.3, 0.2), "#8e24aa"),
        (Point2::new(-2.8, 2.2), "#00897b"),
    ] {
        let form = defenders(&f, b, &params, 3);
        c.line((g.x, g.y), (b.x, b.y), &format!("stroke:{color};stroke-width:1.2"));
        c.circle((form.centre_point.x, form.centre_point.y), 0.03, &format!("fill:{color}"));
        for (p, l) in form.positions.iter().zip(["L", "M", "R"]) {
            defenders_inside += usize::from(inside(&area, *p));
            robot(&mut c, *p, color, l);
        }
        ball(&mut c, b);
    }
    write(
        "fig5_9_defenders.svg",
        c.to_svg(
            "Fig. 5.9: defenders around the defense area",
            &format!("{source}: defenders (centre points marked)"),
        ),
    )?;
    out.insert("defenders_inside_defense_area".into(), json!(defenders_inside));

    // Fig. 5.12: tangents, blind and free zones on the goal line, the shot.
    let mut c = strategy_canvas(&f);
    let gx = f.goal_line_x(FieldEnd::Theirs);
    let b = Point2::new(gx - 2.2, -0.5);
    let opponents =
        [Point2::new(gx - 0.3, 0.1), Point2::new(gx - 1.0, -0.3), Point2::new(gx - 1.4, 0.3)];
    let obstacles: Vec<FormationCircle> = opponents
        .iter()
        .map(|&o| FormationCircle { centre: o, radius: ROBOT_R + BALL_R })
        .collect();
    let half = f.goal_width() / 2.0 - BALL_R;
    let analysis = shot_analysis(b, gx, Interval { lo: -half, hi: half }, &obstacles);
    for o in &obstacles {
        if let Some(ts) = circle_tangent_points(b, o) {
            for t in ts {
                let d = t - b;
                if d.x > 0.0 {
                    let end = b + d * ((gx - b.x) / d.x);
                    c.line((b.x, b.y), (end.x, end.y), "stroke:black;stroke-width:0.8");
                }
            }
        }
    }
    for z in &analysis.blind {
        c.line((gx, z.lo), (gx, z.hi), "stroke:red;stroke-width:6");
    }
    for z in &analysis.free {
        c.line((gx, z.lo), (gx, z.hi), "stroke:#ffeb3b;stroke-width:6");
    }
    for o in opponents {
        robot(&mut c, o, "#fdd835", "");
    }
    if let Some(t) = analysis.target {
        c.line((b.x, b.y), (t.x, t.y), "stroke:red;stroke-width:2");
        let kicker = behind_ball_pose(b, t, ROBOT_R + BALL_R);
        robot(&mut c, Point2::from(kicker.translation.vector), "#1e88e5", "kicker");
    }
    ball(&mut c, b);
    write(
        "fig5_12_shot_zones.svg",
        c.to_svg(
            "Fig. 5.12: blind (red) and free (yellow) zones and the shot",
            &format!("{source}: shot_analysis, circle_tangent_points, behind_ball_pose"),
        ),
    )?;
    let target_free =
        analysis.target.is_some_and(|t| analysis.free.iter().any(|z| z.lo <= t.y && t.y <= z.hi));
    out.insert("shot_target_in_free_zone".into(), json!(target_free));

    // Fig. 5.13: the goalie on the crossing of the ball's fitted line (estimation crate).
    let mut c = strategy_canvas(&f);
    let gx_ours = f.goal_line_x(FieldEnd::Ours);
    let noise = [0.012, -0.01, 0.008, -0.006];
    let samples: Vec<BallSample> = (0..4)
        .map(|k| BallSample {
            t: k as f64 / 60.0,
            x: -0.6 - 0.2 * k as f64,
            y: 0.45 - 0.036 * k as f64 + noise[k],
        })
        .collect();
    let line = thesis_line_fit(&samples).ok_or_else(|| fail("the ball samples define a line"))?;
    let crossing = line.y_at(gx_ours);
    c.line((samples[0].x, samples[0].y), (gx_ours, crossing), "stroke:red;stroke-width:1.5");
    for s in &samples {
        ball(&mut c, Point2::new(s.x, s.y));
    }
    let last = samples[3];
    let keeper = goalie_position(&f, Point2::new(last.x, last.y), Some(crossing), ROBOT_R, 0.3);
    robot(&mut c, keeper, "#1e88e5", "goalie");
    write(
        "fig5_13_goalie.svg",
        c.to_svg(
            "Fig. 5.13: goalie on the predicted goal-line crossing",
            &format!("{source}: goalie_position; line fit: smallsize-estimation thesis_line_fit"),
        ),
    )?;
    out.insert("goalie".into(), json!({"crossing_y_m": crossing, "goalie": [keeper.x, keeper.y]}));

    // Fig. 5.16: driving round the defense area by tangent sub-destinations.
    let mut c = strategy_canvas(&f);
    let grown = f.defense_area_polygon(FieldEnd::Ours, ROBOT_R);
    let grown_pts: Vec<(f64, f64)> = grown.iter().map(|p| (p.x, p.y)).collect();
    c.polyline(None, &grown_pts, true, "fill:none;stroke:#ffeb3b;stroke-dasharray:4 3");
    let hw = f.defense_half_width();
    let mut entered = 0usize;
    let mut reached = 0usize;
    for (k, (start, goal)) in [
        (Point2::new(gx_ours + 0.15, -hw - 0.3), Point2::new(gx_ours + 0.2, hw + 0.3)),
        (
            Point2::new(gx_ours + f.defense_depth() + 0.6, 0.2),
            Point2::new(gx_ours + 0.12, -hw - 0.25),
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let mut p = start;
        let mut path = vec![(p.x, p.y)];
        for _ in 0..2000 {
            if (goal - p).norm() < 0.01 {
                reached += 1;
                break;
            }
            let aim =
                defense_area_sub_destination(&f, FieldEnd::Ours, p, goal, ROBOT_R).unwrap_or(goal);
            let d = aim - p;
            // 2 m/s for one 1/60 s frame.
            p += d * (2.0 / 60.0 / d.norm()).min(1.0);
            entered += usize::from(inside(&area, p));
            path.push((p.x, p.y));
        }
        c.polyline(
            Some(&format!("avoid-{k}")),
            &path,
            false,
            "fill:none;stroke:black;stroke-width:2",
        );
        c.circle((start.x, start.y), 0.04, "fill:red");
        robot(&mut c, goal, "#1e88e5", "D");
    }
    write(
        "fig5_16_defense_avoidance.svg",
        c.to_svg(
            "Fig. 5.16: avoiding the defense area by tangent sub-destinations",
            &format!("{source}: defense_area_sub_destination, 2 m/s, 60 Hz"),
        ),
    )?;
    out.insert(
        "avoidance".into(),
        json!({"steps_inside_defense_area": entered, "reached": reached}),
    );
    Ok(Value::Object(out))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn path_deviation_is_zero_for_equal_paths_and_the_offset_for_parallel_ones() {
        let a = [Point2::new(0.0, 0.0), Point2::new(1.0, 0.0), Point2::new(2.0, 0.0)];
        let b = [Point2::new(0.0, 0.3), Point2::new(2.0, 0.3)];
        assert!(path_deviation(&a, &a) < 1e-12);
        assert!((path_deviation(&a, &b) - 0.3).abs() < 1e-12);
        assert!((path_deviation(&a, &b) - path_deviation(&b, &a)).abs() < 1e-12);
    }

    #[test]
    fn the_polygon_test_agrees_with_a_square() {
        let sq = [
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 0.0),
            Point2::new(1.0, 1.0),
            Point2::new(0.0, 1.0),
        ];
        assert!(inside(&sq, Point2::new(0.5, 0.5)));
        assert!(!inside(&sq, Point2::new(1.5, 0.5)));
        assert!(!inside(&sq, Point2::new(0.5, -0.1)));
    }

    #[test]
    fn the_reference_runs_on_its_circle_at_its_speed() {
        let dt = 1e-3;
        for k in 0..100 {
            let t = k as f64 * 0.1;
            let (a, b) = (reference(t), reference(t + dt));
            let r = (a.0 - REF_CENTRE.0).hypot(a.1 - REF_CENTRE.1);
            assert!((r - REF_RADIUS_M).abs() < 1e-12);
            let v = (b.0 - a.0).hypot(b.1 - a.1) / dt;
            assert!((v - REF_SPEED_MPS).abs() < 1e-3);
        }
    }
}
