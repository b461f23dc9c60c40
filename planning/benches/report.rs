//! The planning benchmark report: success, length against the visibility-graph oracle, time
//! percentiles and node counts per planner on seeded division-A scenes; the 11-robot frame;
//! and ERRT against goal-biased RRT over moving-obstacle sequences (thesis §4.2.3).
//!
//! Run: `cargo bench -p smallsize-planning --bench report` (release build). Times are wall
//! clock per call, measured here in the bench, never in the library; every timed call is
//! deterministic and timed as the minimum of 3 identical runs.
#![allow(clippy::disallowed_methods)] // a benchmark reads the clock by design

use std::hint::black_box;
use std::time::Instant;

use nalgebra::{Point2, Vector2};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use smallsize_planning::reference::{DefenseShape, division_a_scene, shortest_path};
use smallsize_planning::{
    Algorithm, Obstacle, Outcome, Planner, PlannerConfig, QpSmoothing, Rect, WaypointCache, World,
    cut_corners, path_length, reroute, shortcut, smooth_qp,
};
use smallsize_types::{FieldGeometry, GoalSide, ROBOT_RADIUS_M};

const SCENES_PER_SHAPE: u64 = 500;
const FRAMES_11: u64 = 300;
const SEQUENCES: u64 = 40;
const SEQUENCE_FRAMES: usize = 60;
/// Identical repetitions per timed call; the minimum is reported.
const REPS: usize = 3;

/// Runs `f` REPS times and returns its last result and the least wall time, µs.
fn timed<T>(mut f: impl FnMut() -> T) -> (T, f64) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..REPS {
        let t = Instant::now();
        let r = black_box(f());
        best = best.min(t.elapsed().as_secs_f64() * 1e6);
        out = Some(r);
    }
    (out.expect("REPS ≥ 1"), best)
}

fn pct(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let i = ((v.len() - 1) as f64 * q).round() as usize;
    v[i]
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

#[derive(Clone, Copy, Debug)]
struct Variant {
    name: &'static str,
    algorithm: Algorithm,
    p_goal: f64,
    /// Extension step (and goal tolerance), m; `None` = the algorithm's default.
    step: Option<f64>,
    /// ERRT with the cache filled by a previous query of the same scene ("the last frame").
    warm: bool,
}

const VARIANTS: [Variant; 6] = [
    Variant {
        name: "rrt (default, step 0.8)",
        algorithm: Algorithm::Rrt,
        p_goal: 0.2,
        step: None,
        warm: false,
    },
    Variant {
        name: "rrt step 0.4",
        algorithm: Algorithm::Rrt,
        p_goal: 0.2,
        step: Some(0.4),
        warm: false,
    },
    Variant {
        name: "goal-rrt p=0.2",
        algorithm: Algorithm::GoalRrt,
        p_goal: 0.2,
        step: None,
        warm: false,
    },
    Variant {
        name: "goal-rrt p=0.5",
        algorithm: Algorithm::GoalRrt,
        p_goal: 0.5,
        step: None,
        warm: false,
    },
    Variant {
        name: "errt cold cache",
        algorithm: Algorithm::Errt,
        p_goal: 0.2,
        step: None,
        warm: false,
    },
    Variant {
        name: "errt warm cache",
        algorithm: Algorithm::Errt,
        p_goal: 0.2,
        step: None,
        warm: true,
    },
];
/// The variant the team frame uses (ERRT, caches carried across frames).
const TEAM: usize = 5;

fn planner(v: &Variant, seed: u64) -> Planner {
    let mut c = PlannerConfig::new(v.algorithm);
    c.p_goal = v.p_goal;
    c.seed = seed;
    if let Some(step) = v.step {
        c.step = step;
        c.goal_tolerance = step;
    }
    Planner::new(c).expect("valid config")
}

struct SceneCase {
    world: World,
    start: Point2<f64>,
    goal: Point2<f64>,
    lower: f64,
    upper: Option<f64>,
}

fn static_benchmark() {
    println!("## Static scenes: 12 × 9 m, 21 robots, both defense areas\n");
    let t0 = Instant::now();
    let mut cases = Vec::new();
    let mut no_path = 0;
    let mut ambiguous = 0;
    for shape in [DefenseShape::Rectangle, DefenseShape::QuarterCircle] {
        for seed in 0..SCENES_PER_SHAPE {
            let (world, start, goal) = division_a_scene(seed, shape);
            match shortest_path(&world, start, goal, 64) {
                None => no_path += 1,
                Some(sp) => {
                    if sp.upper.is_none() {
                        ambiguous += 1;
                    }
                    let upper = sp.upper.map(|u| u.0);
                    cases.push(SceneCase { world, start, goal, lower: sp.lower, upper });
                }
            }
        }
    }
    let gaps: Vec<f64> = cases.iter().filter_map(|c| c.upper.map(|u| u / c.lower - 1.0)).collect();
    println!(
        "{} scenes ({} per shape); oracle: {} proven without path, {} undecided, {} with a path; \
         oracle upper/lower gap max {:.2e}; oracle time {:.1} s\n",
        2 * SCENES_PER_SHAPE,
        SCENES_PER_SHAPE,
        no_path,
        ambiguous,
        cases.iter().filter(|c| c.upper.is_some()).count(),
        gaps.iter().copied().fold(0.0, f64::max),
        t0.elapsed().as_secs_f64()
    );
    let direct = cases.iter().filter(|c| c.world.is_segment_free(c.start, c.goal)).count();
    println!("{direct} of {} solvable scenes have a free straight segment.\n", cases.len());
    println!(
        "Success over all scenes with a path; every other column over the scenes that need a tree (`opt` = oracle lower bound).\n"
    );
    println!(
        "| planner | success (all) | success (tree) | direct µs p99 | raw/opt p50 | shortcut/opt p50 / p99 / max | +cut/opt p50 / p99 / max | +QP/opt p50 / p99 / max | reroute+cut/opt p50 / p99 / max | ≤1.10 cut / QP / reroute | plan µs p50 / p99 | +shortcut µs p99 | +cut µs p99 | +QP µs p50 / p99 | +reroute+cut µs p50 / p99 | nodes p50 / p99 / max |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for v in &VARIANTS {
        let mut ok = 0usize;
        let mut solvable = 0usize;
        let (mut raw_r, mut sc_r, mut qp_r) = (Vec::new(), Vec::new(), Vec::new());
        let (mut cut_r, mut t_cut) = (Vec::new(), Vec::new());
        let (mut rr_r, mut t_rr) = (Vec::new(), Vec::new());
        let (mut t_plan, mut t_sc, mut t_qp) = (Vec::new(), Vec::new(), Vec::new());
        let mut nodes = Vec::new();
        let (mut tree_scenes, mut tree_ok) = (0usize, 0usize);
        let mut t_direct = Vec::new();
        for (i, c) in cases.iter().enumerate() {
            let mut p = planner(v, 1000 + i as u64);
            let mut cache = WaypointCache::default();
            if v.warm {
                // The previous frame: same scene, its path fills the cache.
                p.plan(&c.world, c.start, c.goal, &mut cache).expect("valid");
            }
            // Each stage is deterministic, so it is timed as the minimum of REPS identical
            // runs: that filters preemption by other processes on the shared machine.
            let (plan, dt_plan) = timed(|| {
                let (mut p, mut cache) = (p.clone(), cache.clone());
                p.plan(&c.world, c.start, c.goal, &mut cache).expect("valid")
            });
            let (short, dt_sc) = timed(|| shortcut(&c.world, &plan.path));
            let (cut, dt_cut) = timed(|| cut_corners(&c.world, &short, 3));
            let (rr, dt_rr) = timed(|| cut_corners(&c.world, &reroute(&c.world, &short), 3));
            let (smooth, dt_qp) =
                timed(|| smooth_qp(&c.world, &cut, &QpSmoothing::default()).expect("free").path);
            if c.upper.is_none() {
                continue; // existence of a path not certain: success not scored
            }
            solvable += 1;
            if plan.outcome == Outcome::Direct {
                t_direct.push(dt_plan);
                ok += 1;
                continue;
            }
            tree_scenes += 1;
            t_plan.push(dt_plan);
            t_sc.push(dt_plan + dt_sc);
            t_cut.push(dt_plan + dt_sc + dt_cut);
            t_rr.push(dt_plan + dt_sc + dt_rr);
            t_qp.push(dt_plan + dt_sc + dt_cut + dt_qp);
            nodes.push(plan.nodes as f64);
            if !plan.reached() {
                eprintln!(
                    "  {} failed: start ({:.2}, {:.2}) goal ({:.2}, {:.2}) optimum {:.2} m",
                    v.name, c.start.x, c.start.y, c.goal.x, c.goal.y, c.lower
                );
            }
            if plan.reached() {
                ok += 1;
                tree_ok += 1;
                assert!(c.world.is_path_free(&smooth));
                assert!(c.world.is_path_free(&rr));
                assert_eq!((rr[0], rr[rr.len() - 1]), (c.start, c.goal));
                raw_r.push(path_length(&plan.path) / c.lower);
                sc_r.push(path_length(&short) / c.lower);
                cut_r.push(path_length(&cut) / c.lower);
                rr_r.push(path_length(&rr) / c.lower);
                qp_r.push(path_length(&smooth) / c.lower);
            }
        }
        let frac = |v: &[f64]| v.iter().filter(|&&r| r <= 1.10).count() as f64 / v.len() as f64;
        let (within_cut, within_qp, within_rr) = (frac(&cut_r), frac(&qp_r), frac(&rr_r));
        println!(
            "| {} | {:.2} % ({ok}/{solvable}) | {:.2} % ({tree_ok}/{tree_scenes}) | {:.1} | {:.3} | {:.3} / {:.3} / {:.3} | {:.3} / {:.3} / {:.3} | {:.3} / {:.3} / {:.3} | {:.3} / {:.3} / {:.3} | {:.1} % / {:.1} % / {:.1} % | {:.1} / {:.1} | {:.1} | {:.1} | {:.0} / {:.0} | {:.1} / {:.1} | {:.0} / {:.0} / {:.0} |",
            v.name,
            100.0 * ok as f64 / solvable as f64,
            100.0 * tree_ok as f64 / tree_scenes as f64,
            pct(&mut t_direct, 0.99),
            pct(&mut raw_r, 0.5),
            pct(&mut sc_r, 0.5),
            pct(&mut sc_r, 0.99),
            pct(&mut sc_r, 1.0),
            pct(&mut cut_r, 0.5),
            pct(&mut cut_r, 0.99),
            pct(&mut cut_r, 1.0),
            pct(&mut qp_r, 0.5),
            pct(&mut qp_r, 0.99),
            pct(&mut qp_r, 1.0),
            pct(&mut rr_r, 0.5),
            pct(&mut rr_r, 0.99),
            pct(&mut rr_r, 1.0),
            100.0 * within_cut,
            100.0 * within_qp,
            100.0 * within_rr,
            pct(&mut t_plan, 0.5),
            pct(&mut t_plan, 0.99),
            pct(&mut t_sc, 0.99),
            pct(&mut t_cut, 0.99),
            pct(&mut t_qp, 0.5),
            pct(&mut t_qp, 0.99),
            pct(&mut t_rr, 0.5),
            pct(&mut t_rr, 0.99),
            pct(&mut nodes, 0.5),
            pct(&mut nodes, 0.99),
            pct(&mut nodes, 1.0),
        );
    }
    println!();
}

/// Non-overlapping robot positions inside the field lines, outside the defense areas.
fn robots(rng: &mut Pcg64Mcg, n: usize) -> Vec<Point2<f64>> {
    let f = FieldGeometry::division_a();
    let mut areas_only = World::new(&f, ROBOT_RADIUS_M).expect("valid");
    areas(&mut areas_only);
    let mut out: Vec<Point2<f64>> = Vec::with_capacity(n);
    while out.len() < n {
        let p = Point2::new(
            rng.random_range(-0.5 * f.length()..0.5 * f.length()),
            rng.random_range(-0.5 * f.width()..0.5 * f.width()),
        );
        if areas_only.is_free(p) && out.iter().all(|q| (p - q).norm() >= 2.0 * ROBOT_RADIUS_M) {
            out.push(p);
        }
    }
    out
}

fn areas(world: &mut World) {
    let f = *world.field();
    for side in [GoalSide::NegativeX, GoalSide::PositiveX] {
        world.push(Obstacle::Rect(Rect::defense_area(&f, side, 1.8, 3.6))).expect("valid");
    }
}

fn world_without(all: &[Point2<f64>], me: usize) -> World {
    let mut w = World::new(&FieldGeometry::division_a(), ROBOT_RADIUS_M).expect("valid");
    areas(&mut w);
    for (j, p) in all.iter().enumerate() {
        if j != me {
            w.push_circle(*p, ROBOT_RADIUS_M).expect("valid");
        }
    }
    w
}

/// A free point inside the field lines.
fn free_point(rng: &mut Pcg64Mcg, w: &World) -> Point2<f64> {
    let f = w.field();
    let (hx, hy) = (0.5 * f.length(), 0.5 * f.width());
    loop {
        let p = Point2::new(rng.random_range(-hx..hx), rng.random_range(-hy..hy));
        if w.is_free(p) {
            return p;
        }
    }
}

fn team_frame_benchmark() {
    println!(
        "## One frame for a whole team: 11 robots, each around the other 21 (ERRT, warm caches)\n"
    );
    let mut rng = Pcg64Mcg::seed_from_u64(11);
    // Fixed goals per robot; caches carried from frame to frame as a team would.
    let mut planners: Vec<Planner> =
        (0..11).map(|i| planner(&VARIANTS[TEAM], 77 + i as u64)).collect();
    let mut caches: Vec<WaypointCache> = (0..11).map(|_| WaypointCache::default()).collect();
    let (mut t_plan, mut t_sc, mut t_qp) = (Vec::new(), Vec::new(), Vec::new());
    let mut t_rr = Vec::new();
    let mut reached = 0usize;
    let mut total = 0usize;
    for _ in 0..FRAMES_11 {
        let all = robots(&mut rng, 22);
        let worlds: Vec<World> = (0..11).map(|i| world_without(&all, i)).collect();
        let goals: Vec<Point2<f64>> = worlds.iter().map(|w| free_point(&mut rng, w)).collect();
        // Deterministic given the planner and cache states: time REPS identical runs from
        // cloned states and keep the minimum, then carry the states on.
        // Stages timed separately, each the minimum of REPS runs: plan; shortcut + cut;
        // shortcut + reroute + cut (the default pipeline); the SOCP after the default.
        let mut best = [f64::INFINITY; 4];
        let mut plans = Vec::new();
        let mut next = (Vec::new(), Vec::new());
        for _ in 0..REPS {
            let (mut ps, mut cs) = (planners.clone(), caches.clone());
            let t = Instant::now();
            let mut these = Vec::with_capacity(11);
            for i in 0..11 {
                these.push(ps[i].plan(&worlds[i], all[i], goals[i], &mut cs[i]).expect("valid"));
            }
            let a = t.elapsed().as_secs_f64() * 1e6;
            let t = Instant::now();
            let cuts: Vec<_> = (0..11)
                .map(|i| cut_corners(&worlds[i], &shortcut(&worlds[i], &these[i].path), 3))
                .collect();
            let b = t.elapsed().as_secs_f64() * 1e6;
            black_box(cuts);
            let t = Instant::now();
            let defaults: Vec<_> = (0..11)
                .map(|i| {
                    let short = shortcut(&worlds[i], &these[i].path);
                    cut_corners(&worlds[i], &reroute(&worlds[i], &short), 3)
                })
                .collect();
            let d = t.elapsed().as_secs_f64() * 1e6;
            let t = Instant::now();
            for i in 0..11 {
                black_box(
                    smooth_qp(&worlds[i], &defaults[i], &QpSmoothing::default()).expect("free"),
                );
            }
            let c = t.elapsed().as_secs_f64() * 1e6;
            for (slot, v) in best.iter_mut().zip([a, b, d, c]) {
                *slot = slot.min(v);
            }
            plans = these;
            next = (ps, cs);
        }
        (planners, caches) = next;
        let [a, b, d, c] = best;
        t_plan.push(a);
        t_sc.push(a + b);
        t_rr.push(a + d);
        t_qp.push(a + d + c);
        reached += plans.iter().filter(|p| p.reached()).count();
        total += 11;
    }
    println!(
        "{FRAMES_11} frames, {reached}/{total} queries reached. Per frame, µs: plan p50 {:.0} / p99 {:.0}; plan + shortcut + cut p50 {:.0} / p99 {:.0}; default (plan + shortcut + reroute + cut) p50 {:.0} / p99 {:.0} / max {:.0}; default + QP p50 {:.0} / p99 {:.0}\n",
        pct(&mut t_plan.clone(), 0.5),
        pct(&mut t_plan, 0.99),
        pct(&mut t_sc.clone(), 0.5),
        pct(&mut t_sc, 0.99),
        pct(&mut t_rr.clone(), 0.5),
        pct(&mut t_rr.clone(), 0.99),
        pct(&mut t_rr, 1.0),
        pct(&mut t_qp.clone(), 0.5),
        pct(&mut t_qp, 0.99),
    );
}

/// Resampled mean distance between two polylines (symmetric), m, and the Hausdorff distance.
fn deviation(a: &[Point2<f64>], b: &[Point2<f64>]) -> (f64, f64) {
    fn resample(p: &[Point2<f64>], n: usize) -> Vec<Point2<f64>> {
        let total = path_length(p);
        let mut out = Vec::with_capacity(n);
        for k in 0..n {
            let mut s = total * k as f64 / (n - 1) as f64;
            let mut q = *p.last().expect("non-empty");
            for w in p.windows(2) {
                let l = (w[1] - w[0]).norm();
                if s <= l && l > 0.0 {
                    q = w[0] + (w[1] - w[0]) * (s / l);
                    break;
                }
                s -= l;
            }
            out.push(q);
        }
        out
    }
    fn dist_to(p: Point2<f64>, poly: &[Point2<f64>]) -> f64 {
        poly.windows(2)
            .map(|w| {
                let ab = w[1] - w[0];
                let t = if ab.norm_squared() > 0.0 {
                    ((p - w[0]).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (w[0] + ab * t - p).norm()
            })
            .fold(f64::INFINITY, f64::min)
    }
    let (ra, rb) = (resample(a, 50), resample(b, 50));
    let da: Vec<f64> = ra.iter().map(|p| dist_to(*p, b)).collect();
    let db: Vec<f64> = rb.iter().map(|p| dist_to(*p, a)).collect();
    let m = 0.5 * (mean(&da) + mean(&db));
    let h = da.iter().chain(db.iter()).copied().fold(0.0, f64::max);
    (m, h)
}

type Polyline = Vec<Point2<f64>>;

fn stability_benchmark() {
    println!(
        "## Path stability over moving obstacles: {SEQUENCES} sequences × {SEQUENCE_FRAMES} frames at 60 Hz\n"
    );
    println!(
        "Obstacles move at up to 1.5 m/s and bounce at the field lines; the robot follows its own last shortcut path at 2 m/s towards a fixed goal. Deviation = mean distance between consecutive paths (resampled, symmetric); Hausdorff = maximum.\n"
    );
    println!(
        "| planner | raw dev. mean, m | raw Hausdorff mean, m | shortcut dev. mean, m | nodes mean (all frames) | nodes mean (tree frames) | tree frames | reached |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let dt = 1.0 / 60.0;
    for v in [&VARIANTS[2], &VARIANTS[3], &VARIANTS[5]] {
        let (mut dev, mut haus, mut dev_sc) = (Vec::new(), Vec::new(), Vec::new());
        let (mut nodes_all, mut nodes_tree) = (Vec::new(), Vec::new());
        let mut reached = 0usize;
        let mut frames = 0usize;
        for s in 0..SEQUENCES {
            // Same obstacle motion for every planner: the generator depends on the sequence only.
            let mut rng = Pcg64Mcg::seed_from_u64(5000 + s);
            let (base, start, goal) = division_a_scene(9000 + s, DefenseShape::Rectangle);
            let mut obstacles: Vec<(Point2<f64>, Vector2<f64>)> = base
                .obstacles()
                .iter()
                .filter_map(|o| match o {
                    Obstacle::Circle(c) => Some(c.center),
                    _ => None,
                })
                .map(|c| {
                    let th = rng.random_range(0.0..std::f64::consts::TAU);
                    let sp = rng.random_range(0.0..1.5);
                    (c, Vector2::new(th.cos(), th.sin()) * sp)
                })
                .collect();
            let mut p = planner(v, 42 + s);
            let mut cache = WaypointCache::default();
            let mut pos = start;
            let mut prev: Option<(Polyline, Polyline)> = None;
            for _ in 0..SEQUENCE_FRAMES {
                let mut w =
                    World::new(&FieldGeometry::division_a(), ROBOT_RADIUS_M).expect("valid");
                areas(&mut w);
                for (c, _) in &obstacles {
                    w.push_circle(*c, ROBOT_RADIUS_M).expect("valid");
                }
                let plan = p.plan(&w, pos, goal, &mut cache).expect("valid");
                frames += 1;
                nodes_all.push(plan.nodes as f64);
                if plan.outcome != Outcome::Direct {
                    nodes_tree.push(plan.nodes as f64);
                }
                if plan.reached() {
                    reached += 1;
                }
                let short = shortcut(&w, &plan.path);
                if let Some((pr, ps)) = &prev {
                    let (m, h) = deviation(pr, &plan.path);
                    dev.push(m);
                    haus.push(h);
                    dev_sc.push(deviation(ps, &short).0);
                }
                // Advance the robot 2 m/s along its path; move the obstacles.
                let mut left = 2.0 * dt;
                let mut q = pos;
                for seg in short.windows(2) {
                    let l = (seg[1] - seg[0]).norm();
                    if l >= left {
                        q = seg[0] + (seg[1] - seg[0]) * (left / l.max(1e-12));
                        break;
                    }
                    left -= l;
                    q = seg[1];
                }
                pos = q;
                let f = FieldGeometry::division_a();
                for (c, vel) in obstacles.iter_mut() {
                    *c += *vel * dt;
                    if c.x.abs() > 0.5 * f.length() {
                        vel.x = -vel.x;
                    }
                    if c.y.abs() > 0.5 * f.width() {
                        vel.y = -vel.y;
                    }
                }
                prev = Some((plan.path, short));
            }
        }
        println!(
            "| {} | {:.3} | {:.3} | {:.3} | {:.1} | {:.1} | {} | {:.1} % |",
            v.name,
            mean(&dev),
            mean(&haus),
            mean(&dev_sc),
            mean(&nodes_all),
            mean(&nodes_tree),
            nodes_tree.len(),
            100.0 * reached as f64 / frames as f64,
        );
    }
    println!();
}

fn main() {
    // `cargo bench` passes criterion-style flags; this report takes none.
    static_benchmark();
    team_frame_benchmark();
    stability_benchmark();
}
