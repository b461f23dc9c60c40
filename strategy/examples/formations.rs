//! Draws every formation of thesis ch. 5 (like figs. 5.5, 5.9, 5.12, 5.13, 5.16) and a
//! whole-team snapshot per game state as SVG files.
//!
//! `cargo run -p smallsize-strategy --example formations -- OUT_DIR`

use std::fmt::Write as _;
use std::path::PathBuf;

use nalgebra::{Isometry2, Point2, Vector2};
use smallsize_strategy::*;
use smallsize_types::{
    BALL_RADIUS_M, FieldEnd, FieldGeometry, GoalSide, ROBOT_RADIUS_M, RefereeCommand,
    STOP_BALL_DISTANCE_M, Stage, Team,
};

const ROBOT_R: f64 = ROBOT_RADIUS_M;
const BALL_R: f64 = BALL_RADIUS_M;

/// A small SVG canvas in field metres (team frame, y up).
struct Svg {
    scale: f64,
    hx: f64,
    hy: f64,
    body: String,
}

impl Svg {
    fn new(field: &FieldGeometry) -> Self {
        let b = field.facts().boundary_width_m;
        let mut s = Self {
            scale: 900.0 / (field.length() + 2.0 * b),
            hx: field.length() / 2.0 + b,
            hy: field.width() / 2.0 + b,
            body: String::new(),
        };
        s.field(field);
        s
    }

    fn px(&self, p: Point2<f64>) -> (f64, f64) {
        ((p.x + self.hx) * self.scale, (self.hy - p.y) * self.scale)
    }

    fn rect(&mut self, a: Point2<f64>, b: Point2<f64>, style: &str) {
        let (x0, y0) = self.px(Point2::new(a.x.min(b.x), a.y.max(b.y)));
        let (w, h) = ((a.x - b.x).abs() * self.scale, (a.y - b.y).abs() * self.scale);
        let _ = writeln!(
            self.body,
            r#"<rect x="{x0:.2}" y="{y0:.2}" width="{w:.2}" height="{h:.2}" style="{style}"/>"#
        );
    }

    fn circle(&mut self, c: Point2<f64>, r: f64, style: &str) {
        let (x, y) = self.px(c);
        let _ = writeln!(
            self.body,
            r#"<circle cx="{x:.2}" cy="{y:.2}" r="{:.2}" style="{style}"/>"#,
            r * self.scale
        );
    }

    fn line(&mut self, a: Point2<f64>, b: Point2<f64>, style: &str) {
        let (x1, y1) = self.px(a);
        let (x2, y2) = self.px(b);
        let _ = writeln!(
            self.body,
            r#"<line x1="{x1:.2}" y1="{y1:.2}" x2="{x2:.2}" y2="{y2:.2}" style="{style}"/>"#
        );
    }

    fn polyline(&mut self, pts: &[Point2<f64>], closed: bool, style: &str) {
        let list: Vec<String> = pts
            .iter()
            .map(|p| {
                let (x, y) = self.px(*p);
                format!("{x:.2},{y:.2}")
            })
            .collect();
        let tag = if closed { "polygon" } else { "polyline" };
        let _ = writeln!(self.body, r#"<{tag} points="{}" style="{style}"/>"#, list.join(" "));
    }

    fn text(&mut self, p: Point2<f64>, s: &str) {
        let (x, y) = self.px(p);
        let _ = writeln!(
            self.body,
            r#"<text x="{x:.2}" y="{y:.2}" font-size="11" font-family="sans-serif">{s}</text>"#
        );
    }

    fn field(&mut self, f: &FieldGeometry) {
        let (l, w) = (f.length() / 2.0, f.width() / 2.0);
        self.rect(Point2::new(-self.hx, -self.hy), Point2::new(self.hx, self.hy), "fill:#2e7d32");
        let white = "fill:none;stroke:white;stroke-width:1.5";
        self.rect(Point2::new(-l, -w), Point2::new(l, w), white);
        self.line(Point2::new(0.0, -w), Point2::new(0.0, w), white);
        self.circle(Point2::origin(), f.center_circle_radius(), white);
        for end in [FieldEnd::Ours, FieldEnd::Theirs] {
            let poly = f.defense_area_polygon(end, 0.0);
            self.polyline(&poly, true, "fill:rgba(255,255,255,0.12);stroke:white;stroke-width:1.5");
            let gx = f.goal_line_x(end);
            let depth = f.facts().goal_depth_m * if end == FieldEnd::Ours { -1.0 } else { 1.0 };
            let gw = f.goal_width() / 2.0;
            self.polyline(
                &[
                    Point2::new(gx, -gw),
                    Point2::new(gx + depth, -gw),
                    Point2::new(gx + depth, gw),
                    Point2::new(gx, gw),
                ],
                false,
                "fill:none;stroke:#eeeeee;stroke-width:3",
            );
        }
    }

    fn robot(&mut self, p: Point2<f64>, color: &str, label: &str) {
        self.circle(p, ROBOT_R, &format!("fill:{color};stroke:black;stroke-width:1"));
        if !label.is_empty() {
            self.text(p + Vector2::new(ROBOT_R * 1.2, ROBOT_R * 1.2), label);
        }
    }

    fn ball(&mut self, p: Point2<f64>) {
        self.circle(p, BALL_R * 1.5, "fill:orange;stroke:black;stroke-width:0.8");
    }

    fn save(&self, dir: &std::path::Path, name: &str, title: &str) -> std::io::Result<PathBuf> {
        let w = 2.0 * self.hx * self.scale;
        let h = 2.0 * self.hy * self.scale + 24.0;
        let svg = format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 -24 {w:.0} {h:.0}\">\n\
             <text x=\"6\" y=\"-7\" font-size=\"14\" font-family=\"sans-serif\">{title}</text>\n{}</svg>\n",
            self.body
        );
        let path = dir.join(name);
        std::fs::write(&path, svg)?;
        Ok(path)
    }
}

fn fields() -> [(&'static str, FieldGeometry); 3] {
    [
        ("2013", FieldGeometry::robocup_2013()),
        ("div_a", FieldGeometry::division_a()),
        ("div_b", FieldGeometry::division_b()),
    ]
}

/// Fig. 5.5: three ball blockers on the 0.5 m circle, the middle one on the ball–goal line.
fn blockers(dir: &std::path::Path, name: &str, f: &FieldGeometry) -> std::io::Result<PathBuf> {
    let mut s = Svg::new(f);
    let g = f.goal_center(FieldEnd::Ours);
    for b in [
        Point2::new(0.2 * f.length(), 0.25 * f.width()),
        Point2::new(-0.15 * f.length(), -0.3 * f.width()),
    ] {
        let r = STOP_BALL_DISTANCE_M + ROBOT_R + 0.06;
        s.circle(b, r, "fill:none;stroke:#ffeb3b;stroke-dasharray:4 3");
        s.line(b, g, "stroke:red;stroke-width:1.5");
        for (p, l) in ball_blockers(b, g, r, 0.22, 3).into_iter().zip(["L", "M", "R"]) {
            s.robot(p, "#1e88e5", l);
        }
        s.ball(b);
    }
    s.save(
        dir,
        &format!("blockers_{name}.svg"),
        &format!("Ball blocking with three robots (thesis fig. 5.5), {name}"),
    )
}

/// Fig. 5.9: defenders around the defense area with the three centres.
fn defenders_fig(dir: &std::path::Path, name: &str, f: &FieldGeometry) -> std::io::Result<PathBuf> {
    let mut s = Svg::new(f);
    let g = f.goal_center(FieldEnd::Ours);
    let params =
        DefenderParams { clearance_m: ROBOT_R + 0.05, spacing_m: 0.22, split_angle_rad: None };
    let grown = f.defense_area_polygon(FieldEnd::Ours, params.clearance_m);
    s.polyline(&grown, true, "fill:none;stroke:#ffeb3b;stroke-dasharray:4 3");
    let colours = ["#1e88e5", "#8e24aa", "#00897b"];
    let balls = [
        Point2::new(-0.2 * f.length(), -0.35 * f.width()),
        Point2::new(-0.05 * f.length(), 0.05 * f.width()),
        Point2::new(-0.3 * f.length(), 0.4 * f.width()),
    ];
    for (b, c) in balls.into_iter().zip(colours) {
        let form = defenders(f, b, &params, 3);
        s.line(g, b, &format!("stroke:{c};stroke-width:1.2"));
        s.circle(form.centre_point, 0.03, &format!("fill:{c}"));
        s.circle(form.boundary_point, 0.02, "fill:white");
        for (p, l) in form.positions.iter().zip(["L", "M", "R"]) {
            s.robot(*p, c, l);
        }
        s.text(b + Vector2::new(0.05, -0.12), &format!("{:?}", form.centre));
        s.ball(b);
    }
    s.save(
        dir,
        &format!("defenders_{name}.svg"),
        &format!("Defenders on the defense area, three centres (thesis fig. 5.9), {name}"),
    )
}

/// Fig. 5.12: tangents from the ball, blind zones (red) and free zones (yellow), the shot.
fn scoring(dir: &std::path::Path, name: &str, f: &FieldGeometry) -> std::io::Result<PathBuf> {
    let mut s = Svg::new(f);
    let gx = f.goal_line_x(FieldEnd::Theirs);
    let b = Point2::new(gx - 0.45 * f.length(), -0.12 * f.width());
    let opponents = [
        Point2::new(gx - 0.25, 0.12),
        Point2::new(gx - 0.2 * f.length(), -0.05 * f.width()),
        Point2::new(gx - 0.3 * f.length(), 0.08 * f.width()),
        Point2::new(gx - 0.1 * f.length(), 0.25 * f.width()),
    ];
    let obstacles: Vec<FormationCircle> = opponents
        .iter()
        .map(|&c| FormationCircle { centre: c, radius: ROBOT_R + BALL_R })
        .collect();
    let half = f.goal_width() / 2.0 - BALL_R;
    let a = shot_analysis(b, gx, Interval { lo: -half, hi: half }, &obstacles);
    for o in &obstacles {
        if let Some([t1, t2]) = circle_tangent_points(b, o) {
            for t in [t1, t2] {
                let d = t - b;
                if d.x > 0.0 {
                    let end = b + d * ((gx - b.x) / d.x);
                    s.line(b, end, "stroke:black;stroke-width:0.8");
                }
            }
        }
    }
    for z in &a.blind {
        s.line(Point2::new(gx, z.lo), Point2::new(gx, z.hi), "stroke:red;stroke-width:6");
    }
    for z in &a.free {
        s.line(Point2::new(gx, z.lo), Point2::new(gx, z.hi), "stroke:#ffeb3b;stroke-width:6");
    }
    for o in &opponents {
        s.robot(*o, "#fdd835", "");
    }
    if let Some(t) = a.target {
        s.line(b, t, "stroke:red;stroke-width:2");
        let kicker = behind_ball_pose(b, t, ROBOT_R + BALL_R);
        s.robot(Point2::from(kicker.translation.vector), "#1e88e5", "kicker");
        s.text(t + Vector2::new(-0.6, 0.15), "S");
    }
    s.ball(b);
    s.save(
        dir,
        &format!("scoring_{name}.svg"),
        &format!("Blind (red) and free (yellow) zones, shot at S (thesis fig. 5.12), {name}"),
    )
}

/// Fig. 5.13: the last four ball positions, their least-squares line and the goalie on
/// its goal-line crossing. (The estimation crate computes the crossing in the binary.)
fn goalie(dir: &std::path::Path, name: &str, f: &FieldGeometry) -> std::io::Result<PathBuf> {
    let mut s = Svg::new(f);
    let gx = f.goal_line_x(FieldEnd::Ours);
    // A noisy ball path towards the goal.
    let noise = [0.012, -0.01, 0.008, -0.006];
    let pts: Vec<Point2<f64>> = (0..4)
        .map(|k| Point2::new(-0.05 * f.length() - 0.2 * k as f64, 0.3 - 0.09 * k as f64 + noise[k]))
        .collect();
    // Least squares y = c1 + c2·x (thesis 5.27–5.28), closed form for a line.
    let n = pts.len() as f64;
    let (sx, sy) = (pts.iter().map(|p| p.x).sum::<f64>(), pts.iter().map(|p| p.y).sum::<f64>());
    let sxx = pts.iter().map(|p| p.x * p.x).sum::<f64>();
    let sxy = pts.iter().map(|p| p.x * p.y).sum::<f64>();
    let c2 = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    let c1 = (sy - c2 * sx) / n;
    let crossing = c1 + c2 * gx;
    s.line(pts[0], Point2::new(gx, crossing), "stroke:red;stroke-width:1.5");
    for (k, p) in pts.iter().enumerate() {
        s.ball(*p);
        s.text(*p + Vector2::new(0.0, 0.08), &format!("ball[{}]", k + 1));
    }
    let g = goalie_position(f, pts[3], Some(crossing), ROBOT_R, 0.3);
    s.robot(g, "#1e88e5", "goalie");
    s.save(
        dir,
        &format!("goalie_{name}.svg"),
        &format!("Goalie on the predicted crossing (thesis fig. 5.13), {name}"),
    )
}

/// Fig. 5.16: a robot drives to a point beyond the defense area, following the tangent
/// sub-destinations each frame.
fn avoid(dir: &std::path::Path, name: &str, f: &FieldGeometry) -> std::io::Result<PathBuf> {
    let mut s = Svg::new(f);
    let gx = f.goal_line_x(FieldEnd::Ours);
    let grown = f.defense_area_polygon(FieldEnd::Ours, ROBOT_R);
    s.polyline(&grown, true, "fill:none;stroke:#ffeb3b;stroke-dasharray:4 3");
    let hw = f.defense_half_width();
    let cases = [
        (Point2::new(gx + 0.15, -hw - 0.3), Point2::new(gx + 0.2, hw + 0.3)),
        (Point2::new(gx + f.defense_depth() + 0.6, 0.2), Point2::new(gx + 0.12, -hw - 0.25)),
    ];
    for (start, goal) in cases {
        let mut p = start;
        let mut path = vec![p];
        for _ in 0..2000 {
            let aim =
                defense_area_sub_destination(f, FieldEnd::Ours, p, goal, ROBOT_R).unwrap_or(goal);
            let d = aim - p;
            if (goal - p).norm() < 0.01 {
                break;
            }
            // 2 m/s for one 1/60 s frame.
            p += d * (0.033 / d.norm()).min(1.0);
            path.push(p);
        }
        s.polyline(&path, false, "fill:none;stroke:black;stroke-width:2");
        s.circle(start, 0.04, "fill:red");
        s.robot(goal, "#1e88e5", "D");
    }
    s.save(
        dir,
        &format!("avoid_{name}.svg"),
        &format!("Defense-area avoidance by tangent sub-destinations (thesis fig. 5.16), {name}"),
    )
}

fn referee(command: RefereeCommand, counter: u32) -> RefereeInput {
    RefereeInput {
        command,
        command_counter: counter,
        next_command: None,
        stage: Stage::NormalFirstHalf,
        designated_position: None,
        our_color: Team::Blue,
        our_goal_side: GoalSide::NegativeX,
        our_goalkeeper_id: Some(0),
        our_score: 0,
        their_score: 0,
    }
}

/// A whole team in one game state after a few frames with ideal tracking.
fn snapshot(
    dir: &std::path::Path,
    name: &str,
    f: &FieldGeometry,
    n: u32,
    commands: &[RefereeCommand],
    ball: Point2<f64>,
    placement: Option<Point2<f64>>,
) -> std::io::Result<PathBuf> {
    let mut strategy = Strategy::new(StrategyConfig::new(*f)).expect("valid default config");
    let (l, w) = (f.length(), f.width());
    let mut world = WorldView {
        ours: (0..n)
            .map(|id| RobotView {
                id,
                pose: Isometry2::new(
                    Vector2::new(
                        -0.4 * l + 0.3 * (id % 4) as f64,
                        -0.3 * w + 0.4 * (id / 4) as f64,
                    ),
                    0.0,
                ),
                velocity: Vector2::zeros(),
            })
            .collect(),
        theirs: (0..n)
            .map(|id| RobotView {
                id,
                pose: Isometry2::new(
                    Vector2::new(
                        0.05 * l + 0.06 * l * (id % 4) as f64,
                        -0.35 * w + 0.7 * w * (id as f64 + 0.5) / n as f64,
                    ),
                    std::f64::consts::PI,
                ),
                velocity: Vector2::zeros(),
            })
            .collect(),
        ball: Some(BallView { position: ball, velocity: Vector2::zeros() }),
        our_goal_line_crossing: None,
    };
    // Keep the opponents off the ball and the placement path, as a referee would.
    for o in &mut world.theirs {
        let p = Point2::from(o.pose.translation.vector);
        let end = placement.unwrap_or(ball);
        if distance_to_segment(p, ball, end) < 0.7 {
            o.pose.translation.vector.y += if p.y > ball.y { 0.8 } else { -0.8 };
        }
    }
    let mut out = Vec::new();
    for (k, c) in commands.iter().enumerate() {
        let mut r = referee(*c, k as u32 + 1);
        r.designated_position = placement;
        for _ in 0..3 {
            out = strategy.update(&world, Some(&r));
            for i in &out {
                if let Some(rb) = world.ours.iter_mut().find(|rb| rb.id == i.robot_id) {
                    rb.pose = i.target;
                }
            }
        }
    }
    let mut s = Svg::new(f);
    s.circle(ball, STOP_BALL_DISTANCE_M, "fill:none;stroke:white;stroke-dasharray:2 3");
    if let Some(t) = placement {
        s.line(ball, t, "stroke:white;stroke-width:1;stroke-dasharray:6 3");
        s.circle(t, 0.05, "fill:none;stroke:white");
    }
    for o in &world.theirs {
        s.robot(Point2::from(o.pose.translation.vector), "#fdd835", "");
    }
    for i in &out {
        let p = Point2::from(i.target.translation.vector);
        let h = p + Vector2::new(i.target.rotation.angle().cos(), i.target.rotation.angle().sin())
            * ROBOT_R;
        s.robot(p, "#1e88e5", &role_label(i.role));
        s.line(p, h, "stroke:white;stroke-width:1.5");
    }
    s.ball(ball);
    s.save(
        dir,
        &format!("state_{name}.svg"),
        &format!("{:?} — {n} robots", strategy.situation().state),
    )
}

/// Name, field, robots per team, commands, ball and placement target of a snapshot.
type Snapshot<'a> =
    (&'a str, &'a FieldGeometry, u32, &'a [RefereeCommand], Point2<f64>, Option<Point2<f64>>);

fn role_label(r: Role) -> String {
    match r {
        Role::Goalkeeper => "GK".into(),
        Role::Defender(s) => format!("D{}", slot(s)),
        Role::BallBlocker(s) => format!("B{}", slot(s)),
        Role::BallFollower => "F".into(),
        Role::BallWaiter(i) => format!("W{i}"),
        Role::DangerousRobotBlocker(i) => format!("X{i}"),
        Role::BallPlacer => "P".into(),
        Role::Halted => "H".into(),
    }
}

fn slot(s: Slot) -> &'static str {
    match s {
        Slot::Left => "L",
        Slot::Middle => "M",
        Slot::Right => "R",
    }
}

fn main() -> std::io::Result<()> {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "formations".into()));
    std::fs::create_dir_all(&dir)?;
    let mut written = Vec::new();
    for (name, f) in fields() {
        written.push(blockers(&dir, name, &f)?);
        written.push(defenders_fig(&dir, name, &f)?);
        written.push(scoring(&dir, name, &f)?);
        written.push(goalie(&dir, name, &f)?);
        written.push(avoid(&dir, name, &f)?);
    }
    use RefereeCommand as C;
    let a = FieldGeometry::division_a();
    let b = FieldGeometry::division_b();
    let t = FieldGeometry::robocup_2013();
    let snaps: [Snapshot; 9] = [
        ("stop_div_a", &a, 11, &[C::Stop], Point2::new(-1.5, 1.0), None),
        ("stop_div_b", &b, 6, &[C::Stop], Point2::new(1.0, -1.0), None),
        ("stop_2013", &t, 6, &[C::Stop], Point2::new(-0.8, 0.6), None),
        ("running_div_b", &b, 6, &[C::ForceStart], Point2::new(1.2, 0.8), None),
        (
            "kickoff_theirs_div_a",
            &a,
            11,
            &[C::Stop, C::PrepareKickoff(Team::Yellow)],
            Point2::origin(),
            None,
        ),
        (
            "kickoff_ours_div_b",
            &b,
            6,
            &[C::Stop, C::PrepareKickoff(Team::Blue)],
            Point2::origin(),
            None,
        ),
        (
            "penalty_theirs_div_b",
            &b,
            6,
            &[C::Stop, C::PreparePenalty(Team::Yellow)],
            Point2::new(-1.5, 0.0),
            None,
        ),
        (
            "free_kick_theirs_div_a",
            &a,
            11,
            &[C::Stop, C::DirectFree(Team::Yellow)],
            Point2::new(-2.5, -4.3),
            None,
        ),
        (
            "ball_placement_theirs_div_b",
            &b,
            6,
            &[C::Stop, C::BallPlacement(Team::Yellow)],
            Point2::new(0.5, -2.0),
            Some(Point2::new(-2.0, 0.5)),
        ),
    ];
    for (name, f, n, cmds, ball, placement) in snaps {
        written.push(snapshot(&dir, name, f, n, cmds, ball, placement)?);
    }
    for p in written {
        println!("{}", p.display());
    }
    Ok(())
}
