//! Path smoothing: greedy shortcutting, and a convex second-order-cone program (Clarabel)
//! that shortens and straightens the path inside collision-free corridors.
//!
//! # The convex smoother
//!
//! Waypoints `w₀ … w_m` (ends fixed), segment lengths `t_k`:
//!
//! ```text
//! minimise   Σ_k t_k  +  λ Σ_i ‖w_{i−1} − 2 w_i + w_{i+1}‖²
//! subject to ‖w_{k+1} − w_k‖ ≤ t_k                       (second-order cones)
//!            n_j · w_k ≤ c_j,  n_j · w_{k+1} ≤ c_j        (corridor of segment k)
//!            bounds of the robot centre, ‖w_i − w_i⁰‖_∞ ≤ D (trust region)
//! ```
//!
//! The corridor of segment `k` is an intersection of half-planes, one per nearby obstacle,
//! each the supporting line of the inflated obstacle at its point closest to the current
//! segment. Both ends of a segment in the same convex corridor keep the whole new segment
//! collision-free, so every iterate is a free path. The corridors are rebuilt around each
//! solution (a few outer iterations).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{Point2, Vector2};

use crate::PlanningError;
use crate::geometry::Obstacle;
#[cfg(test)]
use crate::geometry::point_segment_distance_sq;
use crate::world::World;

/// Greedy shortcut smoothing: from each kept waypoint, jump to the farthest later waypoint
/// that is visible along a free segment. Keeps the endpoints; a segment that is not free
/// (an escape move out of an obstacle) is kept as it is.
pub fn shortcut(world: &World, path: &[Point2<f64>]) -> Vec<Point2<f64>> {
    if path.len() <= 2 {
        return path.to_vec();
    }
    let mut out = vec![path[0]];
    let mut i = 0;
    while i + 1 < path.len() {
        let mut j = path.len() - 1;
        while j > i + 1 && !world.is_segment_free(path[i], path[j]) {
            j -= 1;
        }
        out.push(path[j]);
        i = j;
    }
    out
}

/// Corner cutting: each interior corner `v` between `a` and `b` is replaced by the two points
/// `v + t (a − v)` and `v + t (b − v)` with the largest `t ∈ [0, 1]` (bisection, 1/256
/// resolution) whose connecting segment is free; `t = 1` drops the corner. The new points
/// lie on the old free segments, so the path stays free and never grows longer (triangle
/// inequality). `passes` rounds pull the path towards the obstacles' arcs; a final
/// [`shortcut`] removes the points that became redundant. Segments that are not free (an
/// escape move) are left alone.
pub fn cut_corners(world: &World, path: &[Point2<f64>], passes: usize) -> Vec<Point2<f64>> {
    let mut current = path.to_vec();
    for _ in 0..passes {
        if current.len() <= 2 {
            break;
        }
        let mut out = vec![current[0]];
        for i in 1..current.len() - 1 {
            let a = *out.last().expect("non-empty");
            let (v, b) = (current[i], current[i + 1]);
            if !(world.is_segment_free(a, v) && world.is_segment_free(v, b)) {
                out.push(v);
                continue;
            }
            if world.is_segment_free(a, b) {
                continue; // the corner is not needed at all
            }
            let (mut lo, mut hi) = (0.0f64, 1.0f64);
            for _ in 0..8 {
                let t = 0.5 * (lo + hi);
                if world.is_segment_free(v + (a - v) * t, v + (b - v) * t) {
                    lo = t;
                } else {
                    hi = t;
                }
            }
            if lo > 0.0 {
                out.push(v + (a - v) * lo);
                out.push(v + (b - v) * lo);
            } else {
                out.push(v);
            }
        }
        out.push(current[current.len() - 1]);
        current = out;
    }
    shortcut(world, &current)
}

/// Vertices per full turn of the circumscribed polygons [`reroute`] bends at.
const REROUTE_SIDES: usize = 8;

/// Candidate bend points of [`reroute`]: the vertices of polygons circumscribed about every
/// inflated obstacle (octagons about discs and rounded corners), pushed 1 mm further out,
/// keeping only the free ones.
fn bend_points(world: &World) -> Vec<Point2<f64>> {
    let r = world.robot_radius();
    let half = std::f64::consts::PI / REROUTE_SIDES as f64;
    let dirs = (0..REROUTE_SIDES).map(move |j| {
        let th = half * (2 * j + 1) as f64;
        Vector2::new(th.cos(), th.sin())
    });
    let scale = 1.0 / half.cos();
    let mut out = Vec::new();
    for o in world.obstacles() {
        match o {
            Obstacle::Circle(c) => {
                let rr = (c.radius + r) * scale + 1e-3;
                out.extend(dirs.clone().map(|d| c.center + d * rr));
            }
            Obstacle::Rect(rect) => {
                // Each corner contributes the octagon vertices of its rounding that face out.
                let rr = r * scale + 1e-3;
                for d in dirs.clone() {
                    let x = if d.x >= 0.0 { rect.max.x } else { rect.min.x };
                    let y = if d.y >= 0.0 { rect.max.y } else { rect.min.y };
                    out.push(Point2::new(x, y) + d * rr);
                }
            }
            Obstacle::QuarterCircleArea(q) => {
                // Octagon vertices about both arc centres on the field side.
                let rr = (q.radius + r) * scale + 1e-3;
                let (c0, c1) = q.centers();
                let along = c1 - c0;
                for d in dirs.clone() {
                    if d.dot(&q.inward) < 0.0 {
                        continue;
                    }
                    let c = if d.dot(&along) >= 0.0 { c1 } else { c0 };
                    out.push(c + d * rr);
                }
            }
        }
    }
    out.retain(|&p| world.is_free(p));
    out
}

/// Global re-routing: the shortest path over the visibility graph of `path`'s ends and the
/// bend points (vertices of octagons circumscribed about the inflated obstacles), searched
/// with A* and lazily checked edges, only among points that can lie on a path shorter than
/// `path`. Returns that path when it is shorter, else `path` unchanged.
///
/// Local smoothing ([`shortcut`], [`cut_corners`], [`smooth_qp`]) keeps the side on which
/// the input passes each obstacle; this step can switch sides, which is what a tree path
/// that went round the long way needs. Follow it with [`cut_corners`] to pull the octagon
/// corners onto the obstacles' arcs. A path that is not free (an escape move) is returned
/// unchanged. The result is free and connects the same endpoints.
pub fn reroute(world: &World, path: &[Point2<f64>]) -> Vec<Point2<f64>> {
    if path.len() <= 2 || !world.is_path_free(path) {
        return path.to_vec();
    }
    let (start, goal) = (path[0], path[path.len() - 1]);
    let incumbent = path_length(path);
    // Node 0 = start, 1 = goal, then the bend points inside the ellipse of shorter paths.
    let mut pts = vec![start, goal];
    pts.extend(
        bend_points(world)
            .into_iter()
            .filter(|p| (p - start).norm() + (goal - p).norm() < incumbent),
    );
    let n = pts.len();
    let mut g = vec![f64::INFINITY; n];
    let mut prev = vec![usize::MAX; n];
    let mut closed = vec![false; n];
    let h: Vec<f64> = pts.iter().map(|p| (goal - p).norm()).collect();
    g[0] = 0.0;
    // Dense A* (n is a few dozen to a few hundred): pick the open node of least f by a scan.
    loop {
        let mut u = usize::MAX;
        let mut best_f = incumbent;
        for v in 0..n {
            if !closed[v] && g[v] + h[v] < best_f {
                best_f = g[v] + h[v];
                u = v;
            }
        }
        if u == usize::MAX {
            return path.to_vec(); // nothing shorter than the incumbent
        }
        if u == 1 {
            break;
        }
        closed[u] = true;
        for v in 1..n {
            if closed[v] {
                continue;
            }
            let nd = g[u] + (pts[v] - pts[u]).norm();
            if nd < g[v] && nd + h[v] < incumbent && world.is_segment_free(pts[u], pts[v]) {
                g[v] = nd;
                prev[v] = u;
            }
        }
    }
    let mut out = vec![goal];
    let mut i = 1;
    while prev[i] != usize::MAX {
        i = prev[i];
        out.push(pts[i]);
    }
    out.reverse();
    out
}

/// Length of a polyline, m.
pub fn path_length(path: &[Point2<f64>]) -> f64 {
    path.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// Settings of [`smooth_qp`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QpSmoothing {
    /// Segments passing within the trust region of an obstacle and longer than this are
    /// subdivided before smoothing, m (default 1.0), so the path can bend around obstacles.
    pub max_segment: f64,
    /// Curvature weight `λ`, 1/m (default 0.5).
    pub curvature_weight: f64,
    /// Trust region `D`: how far a waypoint may move per outer iteration, m (default 0.5).
    pub trust_region: f64,
    /// Outer iterations (corridor rebuilds), ≥ 1 (default 3).
    pub iterations: usize,
    /// Clearance kept from every corridor line, m (default 1e-4), against rounding.
    pub clearance: f64,
}

impl Default for QpSmoothing {
    fn default() -> Self {
        QpSmoothing {
            max_segment: 1.0,
            curvature_weight: 0.5,
            trust_region: 0.5,
            iterations: 3,
            clearance: 1e-4,
        }
    }
}

/// Result of [`smooth_qp`].
#[derive(Debug, Clone, PartialEq)]
pub struct QpSmoothed {
    /// The smoothed path, m; same endpoints as the input, every segment free.
    pub path: Vec<Point2<f64>>,
    /// Outer iterations run.
    pub iterations: usize,
    /// Interior-point iterations summed over all solves.
    pub solver_iterations: u32,
}

/// Smooths a free path as a sequence of convex SOCPs (see the module docs).
///
/// Fails when the input has fewer than two points or is not free, or a setting is invalid.
/// An outer iteration whose solve fails or whose result is not free (rounding) ends the
/// smoothing with the last free path.
pub fn smooth_qp(
    world: &World,
    path: &[Point2<f64>],
    settings: &QpSmoothing,
) -> Result<QpSmoothed, PlanningError> {
    if path.len() < 2 {
        return Err(PlanningError::ShortPath(path.len()));
    }
    for (v, field) in [
        (settings.max_segment, "max_segment"),
        (settings.curvature_weight, "curvature_weight"),
        (settings.trust_region, "trust_region"),
        (settings.clearance, "clearance"),
    ] {
        if !v.is_finite() {
            return Err(PlanningError::NonFinite { field });
        }
        if v < 0.0 || (field == "max_segment" && v == 0.0) {
            return Err(PlanningError::Negative { field, value: v });
        }
    }
    if !world.is_path_free(path) {
        return Err(PlanningError::QpFailed { status: "input path is not free".into() });
    }
    if path.len() == 2 {
        // A free straight segment is already the shortest path.
        return Ok(QpSmoothed { path: path.to_vec(), iterations: 0, solver_iterations: 0 });
    }
    let mut current = subdivide(world, path, settings.max_segment, settings.trust_region);
    let mut done = 0;
    let mut solver_iterations = 0;
    for _ in 0..settings.iterations.max(1) {
        let Some((next, its)) = solve_once(world, &current, settings) else { break };
        solver_iterations += its;
        if !world.is_path_free(&next) {
            break;
        }
        done += 1;
        let gain = path_length(&current) - path_length(&next);
        current = next;
        if gain < 1e-4 {
            break;
        }
    }
    Ok(QpSmoothed { path: current, iterations: done, solver_iterations })
}

/// Subdivides the segments that pass within `near` of an inflated obstacle into pieces of at
/// most `max_segment`; segments in open space cannot bend usefully and stay whole.
fn subdivide(world: &World, path: &[Point2<f64>], max_segment: f64, near: f64) -> Vec<Point2<f64>> {
    let r = world.robot_radius();
    let mut out = vec![path[0]];
    for w in path.windows(2) {
        let close = world.obstacles().iter().any(|o| o.distance_to_segment(w[0], w[1]) - r < near);
        let pieces =
            if close { ((w[1] - w[0]).norm() / max_segment).ceil().max(1.0) as usize } else { 1 };
        for k in 1..pieces {
            out.push(w[0] + (w[1] - w[0]) * (k as f64 / pieces as f64));
        }
        out.push(w[1]);
    }
    out
}

/// A half-plane `n · x ≤ c`.
#[derive(Debug, Clone, Copy)]
struct HalfPlane {
    n: Vector2<f64>,
    c: f64,
}

/// Supporting half-plane separating segment `a`–`b` from the obstacle inflated by `r`, or
/// `None` when it cannot be built (segment touching; the caller then freezes the segment).
fn separating_plane(o: &Obstacle, r: f64, a: Point2<f64>, b: Point2<f64>) -> Option<HalfPlane> {
    // Closest points: s on the segment, q on the (uninflated) convex core.
    let (s, q, core_radius) = match o {
        Obstacle::Circle(c) => (closest_on_segment(c.center, a, b), c.center, c.radius),
        Obstacle::Rect(rect) => {
            let clamp = |p: Point2<f64>| {
                Point2::new(p.x.clamp(rect.min.x, rect.max.x), p.y.clamp(rect.min.y, rect.max.y))
            };
            let corners = [
                rect.min,
                Point2::new(rect.max.x, rect.min.y),
                rect.max,
                Point2::new(rect.min.x, rect.max.y),
            ];
            let mut best = (a, clamp(a));
            let mut best_d = (best.1 - best.0).norm_squared();
            let mut consider = |s: Point2<f64>, q: Point2<f64>| {
                let d = (q - s).norm_squared();
                if d < best_d {
                    best_d = d;
                    best = (s, q);
                }
            };
            consider(b, clamp(b));
            for c in corners {
                consider(closest_on_segment(c, a, b), c);
            }
            (best.0, best.1, 0.0)
        }
        Obstacle::QuarterCircleArea(qa) => {
            // Conservative: the full stadium around the straight part contains the area.
            let (c0, c1) = qa.centers();
            let (s, q) = closest_between_segments(a, b, c0, c1)?;
            (s, q, qa.radius)
        }
    };
    let d = q - s;
    let dist = d.norm();
    if dist <= core_radius + r + 1e-9 || dist < 1e-12 {
        return None;
    }
    let n = d / dist;
    Some(HalfPlane { n, c: n.dot(&q.coords) - core_radius - r })
}

fn closest_on_segment(p: Point2<f64>, a: Point2<f64>, b: Point2<f64>) -> Point2<f64> {
    let ab = b - a;
    let len_sq = ab.norm_squared();
    let t = if len_sq > 0.0 { ((p - a).dot(&ab) / len_sq).clamp(0.0, 1.0) } else { 0.0 };
    a + ab * t
}

/// Closest pair between two non-intersecting segments (`None` when they intersect).
fn closest_between_segments(
    a: Point2<f64>,
    b: Point2<f64>,
    c: Point2<f64>,
    d: Point2<f64>,
) -> Option<(Point2<f64>, Point2<f64>)> {
    if crate::geometry::segments_intersect(a, b, c, d) {
        return None;
    }
    let candidates = [
        (a, closest_on_segment(a, c, d)),
        (b, closest_on_segment(b, c, d)),
        (closest_on_segment(c, a, b), c),
        (closest_on_segment(d, a, b), d),
    ];
    candidates
        .into_iter()
        .min_by(|x, y| (x.1 - x.0).norm_squared().total_cmp(&(y.1 - y.0).norm_squared()))
}

/// One SOCP solve around `path`; returns the new path and the solver's iteration count.
#[allow(non_snake_case)]
fn solve_once(
    world: &World,
    path: &[Point2<f64>],
    s: &QpSmoothing,
) -> Option<(Vec<Point2<f64>>, u32)> {
    let m = path.len() - 1; // segments
    let nw = m - 1; // free waypoints w_1 … w_{m−1}
    let n = 2 * nw + m; // [x_1, y_1, …, x_{m−1}, y_{m−1}, t_0, …, t_{m−1}]
    let wx = |i: usize| 2 * (i - 1); // column of x of waypoint i (1 ≤ i ≤ m−1)
    let tcol = |k: usize| 2 * nw + k;
    let free = |i: usize| i >= 1 && i < m;
    let r = world.robot_radius();
    let reach = s.trust_region * std::f64::consts::SQRT_2;

    // Objective: q = Σ t_k, P = 2λ DᵀD over the second differences (upper triangle only).
    let mut q = vec![0.0; n];
    for k in 0..m {
        q[tcol(k)] = 1.0;
    }
    let mut p_trip: Vec<(usize, usize, f64)> = Vec::new();
    // Constant part of the second differences involving fixed ends goes into q.
    let lam = s.curvature_weight;
    for i in 1..m {
        // d_i = w_{i−1} − 2 w_i + w_{i+1}, coefficients (1, −2, 1).
        let terms = [(i - 1, 1.0), (i, -2.0), (i + 1, 1.0)];
        for axis in 0..2 {
            let mut constant = 0.0;
            let mut vars: Vec<(usize, f64)> = Vec::new();
            for &(j, coef) in &terms {
                if free(j) {
                    vars.push((wx(j) + axis, coef));
                } else {
                    constant += coef * path[j][axis];
                }
            }
            // λ (a·x + c)² = λ (xᵀ a aᵀ x + 2 c aᵀ x + c²); Clarabel minimises ½xᵀPx + qᵀx.
            for &(ca, va) in &vars {
                for &(cb, vb) in &vars {
                    if ca <= cb {
                        p_trip.push((ca, cb, 2.0 * lam * va * vb));
                    }
                }
                q[ca] += 2.0 * lam * constant * va;
            }
        }
    }
    let P = triplets(n, n, &p_trip);

    // Constraints A x + s = b.
    let mut a_trip: Vec<(usize, usize, f64)> = Vec::new();
    let mut b: Vec<f64> = Vec::new();
    let mut row = 0;
    // Non-negative cone rows first.
    let mut push_le = |coefs: &[(usize, f64)], rhs: f64, a: &mut Vec<_>, b: &mut Vec<f64>| {
        for &(c, v) in coefs {
            a.push((row, c, v));
        }
        b.push(rhs);
        row += 1;
    };
    let bounds = world.bounds();
    for i in 1..m {
        let w0 = path[i];
        for axis in 0..2 {
            let c = wx(i) + axis;
            let lo = (w0[axis] - s.trust_region).max(bounds.min[axis]);
            let hi = (w0[axis] + s.trust_region).min(bounds.max[axis]);
            push_le(&[(c, 1.0)], hi, &mut a_trip, &mut b);
            push_le(&[(c, -1.0)], -lo, &mut a_trip, &mut b);
        }
    }
    for k in 0..m {
        let (pa, pb) = (path[k], path[k + 1]);
        for o in world.obstacles() {
            // Obstacles farther than the trust region can reach cannot be hit.
            let gap = o.distance_to_segment(pa, pb) - r;
            if gap > reach + s.clearance {
                continue;
            }
            let plane = separating_plane(o, r, pa, pb);
            for i in [k, k + 1] {
                if !free(i) {
                    continue;
                }
                match plane {
                    Some(h) => push_le(
                        &[(wx(i), h.n.x), (wx(i) + 1, h.n.y)],
                        h.c - s.clearance,
                        &mut a_trip,
                        &mut b,
                    ),
                    None => {
                        // No separating line: freeze this waypoint.
                        push_le(&[(wx(i), 1.0)], path[i].x, &mut a_trip, &mut b);
                        push_le(&[(wx(i), -1.0)], -path[i].x, &mut a_trip, &mut b);
                        push_le(&[(wx(i) + 1, 1.0)], path[i].y, &mut a_trip, &mut b);
                        push_le(&[(wx(i) + 1, -1.0)], -path[i].y, &mut a_trip, &mut b);
                    }
                }
            }
        }
    }
    let nonneg = row;
    // Second-order cones: (t_k, w_{k+1} − w_k) with s = b − A x.
    for k in 0..m {
        a_trip.push((row, tcol(k), -1.0));
        b.push(0.0);
        row += 1;
        for axis in 0..2 {
            let mut rhs = 0.0;
            // s = w_{k+1} − w_k  ⇒  A = −(e_{k+1} − e_k), fixed ends go to b.
            if free(k + 1) {
                a_trip.push((row, wx(k + 1) + axis, -1.0));
            } else {
                rhs += path[k + 1][axis];
            }
            if free(k) {
                a_trip.push((row, wx(k) + axis, 1.0));
            } else {
                rhs -= path[k][axis];
            }
            b.push(rhs);
            row += 1;
        }
    }
    let A = triplets(row, n, &a_trip);
    let mut cones = vec![SupportedConeT::NonnegativeConeT(nonneg)];
    cones.extend((0..m).map(|_| SupportedConeT::SecondOrderConeT(3)));
    // Millimetre-level answers are plenty; the corridor clearance absorbs the tolerance.
    let settings = DefaultSettings {
        verbose: false,
        max_iter: 40,
        tol_gap_abs: 1e-6,
        tol_gap_rel: 1e-6,
        tol_feas: 1e-7,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(&P, &q, &A, &b, &cones, settings).ok()?;
    solver.solve();
    let sol = &solver.solution;
    if !matches!(sol.status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
        return None;
    }
    let mut out = Vec::with_capacity(m + 1);
    out.push(path[0]);
    for i in 1..m {
        out.push(Point2::new(sol.x[wx(i)], sol.x[wx(i) + 1]));
    }
    out.push(path[m]);
    if out.iter().any(|p| !p.x.is_finite() || !p.y.is_finite()) {
        return None;
    }
    Some((out, sol.iterations))
}

fn triplets(rows: usize, cols: usize, t: &[(usize, usize, f64)]) -> CscMatrix<f64> {
    let (i, rest): (Vec<usize>, Vec<(usize, f64)>) = t.iter().map(|&(r, c, v)| (r, (c, v))).unzip();
    let (j, v): (Vec<usize>, Vec<f64>) = rest.into_iter().unzip();
    CscMatrix::new_from_triplets(rows, cols, i, j, v)
}

/// Squared distance helper re-exported for tests in this module.
#[cfg(test)]
fn seg_dist(p: Point2<f64>, a: Point2<f64>, b: Point2<f64>) -> f64 {
    point_segment_distance_sq(p, a, b).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use smallsize_types::FieldGeometry;

    #[test]
    fn qp_pulls_a_detour_tight_around_a_disc() {
        let mut w = World::new(&FieldGeometry::division_a(), 0.09).unwrap();
        w.push_circle(Point2::new(0.0, 0.0), 0.5).unwrap();
        // A loose detour above the disc.
        let path = [Point2::new(-3.0, 0.0), Point2::new(0.0, 1.5), Point2::new(3.0, 0.0)];
        assert!(w.is_path_free(&path));
        let out = smooth_qp(&w, &path, &QpSmoothing::default()).unwrap();
        assert!(w.is_path_free(&out.path));
        // True shortest length: two tangents and the arc between them, R = 0.59, d = 3.
        let (rr, d) = (0.59f64, 3.0f64);
        let tangent = (d * d - rr * rr).sqrt();
        let arc = rr * (std::f64::consts::PI - 2.0 * (rr / d).acos());
        let shortest = 2.0 * tangent + arc;
        let got = path_length(&out.path);
        assert!(got >= shortest - 1e-6, "got {got}, shortest {shortest}");
        assert!(got <= 1.01 * shortest, "got {got}, shortest {shortest}");
        assert!(got < path_length(&path));
        // The path keeps clear of the disc.
        for s in out.path.windows(2) {
            assert!(seg_dist(Point2::origin(), s[0], s[1]) >= 0.59 - 1e-9);
        }
    }

    #[test]
    fn shortcut_keeps_endpoints_and_never_lengthens() {
        let mut w = World::new(&FieldGeometry::division_a(), 0.09).unwrap();
        w.push_circle(Point2::new(0.0, 0.0), 0.5).unwrap();
        let path: Vec<_> = (0..=20)
            .map(|i| {
                let th = std::f64::consts::PI * (1.0 - f64::from(i) / 20.0);
                Point2::new(2.0 * th.cos(), 2.0 * th.sin())
            })
            .collect();
        let s = shortcut(&w, &path);
        assert_eq!(s.first(), path.first());
        assert_eq!(s.last(), path.last());
        assert!(path_length(&s) <= path_length(&path));
        assert!(w.is_path_free(&s));
        assert!(s.len() < path.len());
    }

    #[test]
    fn corner_cutting_approaches_the_closed_form_and_stays_free() {
        let mut w = World::new(&FieldGeometry::division_a(), 0.09).unwrap();
        w.push_circle(Point2::new(0.0, 0.0), 0.5).unwrap();
        let path = [Point2::new(-3.0, 0.0), Point2::new(0.0, 1.5), Point2::new(3.0, 0.0)];
        let cut = cut_corners(&w, &path, 4);
        assert!(w.is_path_free(&cut));
        assert_eq!((cut[0], *cut.last().unwrap()), (path[0], path[2]));
        let (rr, d) = (0.59f64, 3.0f64);
        let shortest =
            2.0 * (d * d - rr * rr).sqrt() + rr * (std::f64::consts::PI - 2.0 * (rr / d).acos());
        let got = path_length(&cut);
        assert!(got >= shortest - 1e-9 && got <= 1.01 * shortest, "{got} vs {shortest}");
    }

    #[test]
    fn reroute_switches_to_the_short_side_of_a_wall() {
        // A wall of touching discs along x = 0 from y = −1 to y = 3; the input path goes
        // round its far (top) end, the shortest path round the near (bottom) end.
        let mut w = World::new(&FieldGeometry::division_a(), 0.09).unwrap();
        for k in 0..=20 {
            w.push_circle(Point2::new(0.0, -1.0 + 0.2 * f64::from(k)), 0.1).unwrap();
        }
        let (a, b) = (Point2::new(-1.0, 0.0), Point2::new(1.0, 0.0));
        let long = [a, Point2::new(-0.5, 3.5), Point2::new(0.5, 3.5), b];
        assert!(w.is_path_free(&long));
        let kept = cut_corners(&w, &shortcut(&w, &long), 3);
        let rr = cut_corners(&w, &reroute(&w, &long), 3);
        assert!(w.is_path_free(&rr));
        assert_eq!((rr[0], *rr.last().unwrap()), (a, b));
        let oracle = crate::reference::shortest_path(&w, a, b, 64).unwrap();
        let (upper, lower) = (oracle.upper.unwrap().0, oracle.lower);
        assert!(path_length(&kept) > 1.5 * upper, "local smoothing keeps the long side");
        let got = path_length(&rr);
        assert!(got >= lower - 1e-9 && got <= 1.02 * upper, "{got} vs [{lower}, {upper}]");
        // Every point of the re-routed path passes below the wall's lower end.
        assert!(rr[1..rr.len() - 1].iter().all(|p| p.y < -1.0));
        // An already shortest input comes back unchanged.
        let straight = [a, Point2::new(-1.0, -2.0)];
        assert_eq!(reroute(&w, &straight), straight.to_vec());
    }

    #[test]
    fn invalid_input_is_typed() {
        let w = World::new(&FieldGeometry::division_a(), 0.09).unwrap();
        assert!(matches!(
            smooth_qp(&w, &[Point2::origin()], &QpSmoothing::default()),
            Err(PlanningError::ShortPath(1))
        ));
        let bad = QpSmoothing { trust_region: f64::NAN, ..QpSmoothing::default() };
        let p = [Point2::new(0.0, 0.0), Point2::new(1.0, 0.0)];
        assert!(smooth_qp(&w, &p, &bad).is_err());
    }
}
