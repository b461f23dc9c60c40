//! Obstacle shapes and the distance routines behind every collision test.
//!
//! All shapes are in the field frame, metres. Distances are Euclidean, m, and zero when the
//! query touches or enters the shape.

use nalgebra::{Point2, Vector2};
use smallsize_types::{DefenseAreaShape, FieldGeometry, GoalSide};

use crate::PlanningError;

/// A circular obstacle (a robot, the ball), m, field frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    /// Centre, m.
    pub center: Point2<f64>,
    /// Radius, m, ≥ 0.
    pub radius: f64,
}

impl Circle {
    /// Whether `p` lies inside or on the circle.
    pub fn contains(&self, p: Point2<f64>) -> bool {
        (p - self.center).norm_squared() <= self.radius * self.radius
    }
}

/// An axis-aligned rectangle (the rectangular defense area of current rules), m, field frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Corner with the smallest x and y, m.
    pub min: Point2<f64>,
    /// Corner with the largest x and y, m; `max ≥ min` componentwise.
    pub max: Point2<f64>,
}

impl Rect {
    /// The rectangular defense area of current rules in front of the goal on `side` of
    /// `field` (field frame): `depth` into the field (1.8 m in division A) and `width` along
    /// the goal line (3.6 m), m.
    pub fn defense_area(field: &FieldGeometry, side: GoalSide, depth: f64, width: f64) -> Rect {
        let x = 0.5 * field.length();
        let (x0, x1) = match side {
            GoalSide::NegativeX => (-x, -x + depth),
            GoalSide::PositiveX => (x - depth, x),
        };
        Rect { min: Point2::new(x0, -0.5 * width), max: Point2::new(x1, 0.5 * width) }
    }

    /// Whether `p` lies inside or on the rectangle.
    pub fn contains(&self, p: Point2<f64>) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }
}

/// The quarter-circle-plus-rectangle defense area of the 2013 rules: two quarter discs of
/// `radius` centred on the goal line `stretch` apart, joined by a `radius × stretch` rectangle.
///
/// Equivalently, the half of the stadium (all points within `radius` of the straight part)
/// that lies on the field side of the goal line. Metres, field frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuarterCircleArea {
    /// Middle of the straight part, on the goal line, m.
    pub goal_center: Point2<f64>,
    /// Unit direction from the goal line into the field (e.g. `+x` for the goal at `x < 0`).
    pub inward: Vector2<f64>,
    /// Radius of the quarter circles, m, > 0.
    pub radius: f64,
    /// Length of the straight part between the two quarter-circle centres, m, ≥ 0.
    pub stretch: f64,
}

impl QuarterCircleArea {
    /// The quarter-circle defense area of the 2013 rules in front of the goal on `side` of
    /// `field` (field frame), with quarter circles of `radius` centred `stretch` apart, m.
    pub fn defense_area(
        field: &FieldGeometry,
        side: GoalSide,
        radius: f64,
        stretch: f64,
    ) -> QuarterCircleArea {
        let x = 0.5 * field.length();
        let (cx, inward) = match side {
            GoalSide::NegativeX => (-x, Vector2::new(1.0, 0.0)),
            GoalSide::PositiveX => (x, Vector2::new(-1.0, 0.0)),
        };
        QuarterCircleArea { goal_center: Point2::new(cx, 0.0), inward, radius, stretch }
    }

    /// The two quarter-circle centres, ends of the straight part on the goal line, m.
    pub fn centers(&self) -> (Point2<f64>, Point2<f64>) {
        let t = Vector2::new(self.inward.y, -self.inward.x) * (0.5 * self.stretch);
        (self.goal_center - t, self.goal_center + t)
    }

    /// Whether `p` lies inside or on the area.
    pub fn contains(&self, p: Point2<f64>) -> bool {
        self.distance_to_point(p) == 0.0
    }

    fn distance_to_point(&self, p: Point2<f64>) -> f64 {
        let (a, b) = self.centers();
        if self.inward.dot(&(p - a)) >= 0.0 {
            (point_segment_distance_sq(p, a, b).sqrt() - self.radius).max(0.0)
        } else {
            let (fa, fb) = self.flat_edge();
            point_segment_distance_sq(p, fa, fb).sqrt()
        }
    }

    /// The flat edge on the goal line, from one outer corner to the other.
    fn flat_edge(&self) -> (Point2<f64>, Point2<f64>) {
        let t = Vector2::new(self.inward.y, -self.inward.x) * (0.5 * self.stretch + self.radius);
        (self.goal_center - t, self.goal_center + t)
    }

    fn distance_to_segment(&self, p: Point2<f64>, q: Point2<f64>) -> f64 {
        let (a, b) = self.centers();
        let sp = self.inward.dot(&(p - a));
        let sq = self.inward.dot(&(q - a));
        let front = |u: Point2<f64>, v: Point2<f64>| {
            (segment_segment_distance(u, v, a, b) - self.radius).max(0.0)
        };
        let back = |u: Point2<f64>, v: Point2<f64>| {
            let (fa, fb) = self.flat_edge();
            segment_segment_distance(u, v, fa, fb)
        };
        match (sp >= 0.0, sq >= 0.0) {
            (true, true) => front(p, q),
            (false, false) => back(p, q),
            _ => {
                // Split at the goal line: the part in front sees the stadium, the part behind
                // sees only the flat edge.
                let lambda = sp / (sp - sq);
                let m = p + (q - p) * lambda;
                let (f0, b0) = if sp >= 0.0 { (p, q) } else { (q, p) };
                front(f0, m).min(back(m, b0))
            }
        }
    }
}

/// One obstacle of the world, in its physical size (the planner inflates it by the robot
/// radius).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Obstacle {
    /// A disc: a robot or the ball.
    Circle(Circle),
    /// An axis-aligned rectangle: the current rectangular defense area.
    Rect(Rect),
    /// The 2013 quarter-circle defense area.
    QuarterCircleArea(QuarterCircleArea),
}

impl Obstacle {
    /// The defense area in front of the goal on `side` of `field` (field frame), in the
    /// field's own shape and size: a [`Rect`] for the current rules, a
    /// [`QuarterCircleArea`] for the 2013 rules.
    pub fn defense_area(field: &FieldGeometry, side: GoalSide) -> Obstacle {
        match field.defense_area() {
            DefenseAreaShape::Rectangle { depth_m, width_m } => {
                Obstacle::Rect(Rect::defense_area(field, side, depth_m, width_m))
            }
            DefenseAreaShape::QuarterCircles { radius_m, stretch_m } => {
                Obstacle::QuarterCircleArea(QuarterCircleArea::defense_area(
                    field, side, radius_m, stretch_m,
                ))
            }
        }
    }

    /// Checks that every value is finite and every size non-negative.
    pub(crate) fn validate(&self) -> Result<(), PlanningError> {
        let finite = |v: f64, field: &'static str| {
            if v.is_finite() { Ok(()) } else { Err(PlanningError::NonFinite { field }) }
        };
        match *self {
            Obstacle::Circle(c) => {
                finite(c.center.x, "circle.center")?;
                finite(c.center.y, "circle.center")?;
                finite(c.radius, "circle.radius")?;
                if c.radius < 0.0 {
                    return Err(PlanningError::Negative {
                        field: "circle.radius",
                        value: c.radius,
                    });
                }
            }
            Obstacle::Rect(r) => {
                for v in [r.min.x, r.min.y, r.max.x, r.max.y] {
                    finite(v, "rect corner")?;
                }
                if r.max.x < r.min.x || r.max.y < r.min.y {
                    return Err(PlanningError::InvertedRect {
                        min: [r.min.x, r.min.y],
                        max: [r.max.x, r.max.y],
                    });
                }
            }
            Obstacle::QuarterCircleArea(q) => {
                for v in [q.goal_center.x, q.goal_center.y, q.inward.x, q.inward.y] {
                    finite(v, "quarter_circle_area")?;
                }
                finite(q.radius, "quarter_circle_area.radius")?;
                finite(q.stretch, "quarter_circle_area.stretch")?;
                if (q.inward.norm() - 1.0).abs() > 1e-9 {
                    return Err(PlanningError::NotUnit { field: "quarter_circle_area.inward" });
                }
                if q.radius <= 0.0 {
                    return Err(PlanningError::Negative {
                        field: "quarter_circle_area.radius",
                        value: q.radius,
                    });
                }
                if q.stretch < 0.0 {
                    return Err(PlanningError::Negative {
                        field: "quarter_circle_area.stretch",
                        value: q.stretch,
                    });
                }
            }
        }
        Ok(())
    }

    /// Distance from `p` to the obstacle, m; 0 inside.
    pub fn distance_to_point(&self, p: Point2<f64>) -> f64 {
        match self {
            Obstacle::Circle(c) => ((p - c.center).norm() - c.radius).max(0.0),
            Obstacle::Rect(r) => point_rect_distance(p, r),
            Obstacle::QuarterCircleArea(q) => q.distance_to_point(p),
        }
    }

    /// Distance from the segment `a`–`b` to the obstacle, m; 0 when they touch or overlap.
    pub fn distance_to_segment(&self, a: Point2<f64>, b: Point2<f64>) -> f64 {
        match self {
            Obstacle::Circle(c) => {
                (point_segment_distance_sq(c.center, a, b).sqrt() - c.radius).max(0.0)
            }
            Obstacle::Rect(r) => segment_rect_distance(a, b, r),
            Obstacle::QuarterCircleArea(q) => q.distance_to_segment(a, b),
        }
    }
}

/// Squared distance from `p` to the segment `a`–`b`, m².
pub(crate) fn point_segment_distance_sq(p: Point2<f64>, a: Point2<f64>, b: Point2<f64>) -> f64 {
    let ab = b - a;
    let len_sq = ab.norm_squared();
    let t = if len_sq > 0.0 { ((p - a).dot(&ab) / len_sq).clamp(0.0, 1.0) } else { 0.0 };
    (a + ab * t - p).norm_squared()
}

fn cross(u: Vector2<f64>, v: Vector2<f64>) -> f64 {
    u.x * v.y - u.y * v.x
}

/// Whether the closed segments `a`–`b` and `c`–`d` share a point.
pub(crate) fn segments_intersect(
    a: Point2<f64>,
    b: Point2<f64>,
    c: Point2<f64>,
    d: Point2<f64>,
) -> bool {
    let d1 = cross(b - a, c - a);
    let d2 = cross(b - a, d - a);
    let d3 = cross(d - c, a - c);
    let d4 = cross(d - c, b - c);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    // Collinear or touching cases fall back to exact distance zero.
    let on = |p: Point2<f64>, q: Point2<f64>, r: Point2<f64>, dd: f64| {
        dd == 0.0 && point_segment_distance_sq(r, p, q) == 0.0
    };
    on(a, b, c, d1) || on(a, b, d, d2) || on(c, d, a, d3) || on(c, d, b, d4)
}

/// Distance between the segments `a`–`b` and `c`–`d`, m.
pub(crate) fn segment_segment_distance(
    a: Point2<f64>,
    b: Point2<f64>,
    c: Point2<f64>,
    d: Point2<f64>,
) -> f64 {
    if segments_intersect(a, b, c, d) {
        return 0.0;
    }
    // Two disjoint segments in the plane are closest at an endpoint of one of them.
    point_segment_distance_sq(a, c, d)
        .min(point_segment_distance_sq(b, c, d))
        .min(point_segment_distance_sq(c, a, b))
        .min(point_segment_distance_sq(d, a, b))
        .sqrt()
}

fn point_rect_distance(p: Point2<f64>, r: &Rect) -> f64 {
    let dx = (r.min.x - p.x).max(0.0).max(p.x - r.max.x);
    let dy = (r.min.y - p.y).max(0.0).max(p.y - r.max.y);
    dx.hypot(dy)
}

/// Whether the segment `a`–`b` meets the closed rectangle (Liang–Barsky clipping).
fn segment_meets_rect(a: Point2<f64>, b: Point2<f64>, r: &Rect) -> bool {
    let d = b - a;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in
        [(-d.x, a.x - r.min.x), (d.x, r.max.x - a.x), (-d.y, a.y - r.min.y), (d.y, r.max.y - a.y)]
    {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

fn segment_rect_distance(a: Point2<f64>, b: Point2<f64>, r: &Rect) -> f64 {
    if segment_meets_rect(a, b, r) {
        return 0.0;
    }
    let corners = [r.min, Point2::new(r.max.x, r.min.y), r.max, Point2::new(r.min.x, r.max.y)];
    let mut best = point_rect_distance(a, r).min(point_rect_distance(b, r));
    for c in corners {
        best = best.min(point_segment_distance_sq(c, a, b).sqrt());
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use smallsize_types::FieldEnd;

    #[test]
    fn defense_areas_in_the_fields_own_shape() {
        let a = FieldGeometry::division_a();
        assert_eq!(
            Obstacle::defense_area(&a, GoalSide::PositiveX),
            Obstacle::Rect(Rect { min: Point2::new(4.2, -1.8), max: Point2::new(6.0, 1.8) })
        );
        let old = FieldGeometry::robocup_2013();
        let Obstacle::QuarterCircleArea(q) = Obstacle::defense_area(&old, GoalSide::NegativeX)
        else {
            panic!("the 2013 field has quarter circles");
        };
        assert_eq!((q.goal_center, q.radius, q.stretch), (Point2::new(-3.025, 0.0), 0.8, 0.35));
    }

    proptest! {
        /// With our goal at −x the team frame is the field frame, so the obstacles agree with
        /// the field's own distance to its defense areas.
        #[test]
        fn defense_area_obstacles_match_the_field(
            which in 0usize..3, x in -7.0f64..7.0, y in -5.0f64..5.0
        ) {
            let f = [
                FieldGeometry::robocup_2013(),
                FieldGeometry::division_a(),
                FieldGeometry::division_b(),
            ][which];
            let p = Point2::new(x, y);
            for (side, end) in [(GoalSide::NegativeX, FieldEnd::Ours), (GoalSide::PositiveX, FieldEnd::Theirs)] {
                let d = Obstacle::defense_area(&f, side).distance_to_point(p);
                prop_assert!((d - f.defense_area_distance(p, end)).abs() < 1e-9, "{side:?} {p}");
            }
        }
    }

    /// Brute-force reference: minimum of the point distance over a fine sampling of the segment.
    fn sampled_segment_distance(o: &Obstacle, a: Point2<f64>, b: Point2<f64>) -> f64 {
        (0..=2000)
            .map(|i| o.distance_to_point(a + (b - a) * (f64::from(i) / 2000.0)))
            .fold(f64::INFINITY, f64::min)
    }

    /// Brute-force membership of the quarter-circle area from its definition as two quarter
    /// discs and a rectangle, in the local frame (u along the goal line, w into the field).
    fn quarter_area_contains_by_parts(q: &QuarterCircleArea, p: Point2<f64>) -> bool {
        let t = Vector2::new(q.inward.y, -q.inward.x);
        let d = p - q.goal_center;
        let (u, w) = (d.dot(&t), d.dot(&q.inward));
        let half = 0.5 * q.stretch;
        if w < 0.0 {
            return false;
        }
        let in_rect = u.abs() <= half && w <= q.radius;
        let in_upper = u >= half && (u - half).hypot(w) <= q.radius;
        let in_lower = u <= -half && (u + half).hypot(w) <= q.radius;
        in_rect || in_upper || in_lower
    }

    fn obstacle() -> impl Strategy<Value = Obstacle> {
        prop_oneof![
            (-2.0f64..2.0, -2.0f64..2.0, 0.0f64..1.0).prop_map(|(x, y, r)| Obstacle::Circle(
                Circle { center: Point2::new(x, y), radius: r }
            )),
            (-2.0f64..2.0, -2.0f64..2.0, 0.0f64..1.5, 0.0f64..1.5).prop_map(|(x, y, w, h)| {
                Obstacle::Rect(Rect { min: Point2::new(x, y), max: Point2::new(x + w, y + h) })
            }),
            (-2.0f64..2.0, -2.0f64..2.0, 0.0f64..6.3, 0.1f64..1.2, 0.0f64..1.0).prop_map(
                |(x, y, th, r, s)| Obstacle::QuarterCircleArea(QuarterCircleArea {
                    goal_center: Point2::new(x, y),
                    inward: Vector2::new(th.cos(), th.sin()),
                    radius: r,
                    stretch: s,
                })
            ),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]

        #[test]
        fn segment_distance_matches_sampling(
            o in obstacle(),
            ax in -3.0f64..3.0, ay in -3.0f64..3.0, bx in -3.0f64..3.0, by in -3.0f64..3.0,
        ) {
            let (a, b) = (Point2::new(ax, ay), Point2::new(bx, by));
            let exact = o.distance_to_segment(a, b);
            let sampled = sampled_segment_distance(&o, a, b);
            // Sampling can only overestimate, by at most half a sample spacing.
            let spacing = (b - a).norm() / 2000.0;
            prop_assert!(exact <= sampled + 1e-9, "exact {exact} sampled {sampled}");
            prop_assert!(sampled - exact <= spacing + 1e-9, "exact {exact} sampled {sampled}");
        }

        #[test]
        fn quarter_area_matches_its_definition(
            x in -1.0f64..1.0, y in -1.0f64..1.0, th in 0.0f64..6.3, r in 0.1f64..1.2,
            s in 0.0f64..1.0, px in -2.5f64..2.5, py in -2.5f64..2.5,
        ) {
            let q = QuarterCircleArea {
                goal_center: Point2::new(x, y), inward: Vector2::new(th.cos(), th.sin()),
                radius: r, stretch: s,
            };
            let p = Point2::new(px, py);
            let by_parts = quarter_area_contains_by_parts(&q, p);
            prop_assert_eq!(q.contains(p), by_parts);
        }
    }

    #[test]
    fn rect_distance_of_a_crossing_segment_is_zero() {
        let r = Rect { min: Point2::new(-1.0, -1.0), max: Point2::new(1.0, 1.0) };
        let o = Obstacle::Rect(r);
        assert_eq!(o.distance_to_segment(Point2::new(-3.0, 0.0), Point2::new(3.0, 0.0)), 0.0);
        let d = o.distance_to_segment(Point2::new(-3.0, 2.0), Point2::new(3.0, 2.0));
        assert!((d - 1.0).abs() < 1e-12);
    }
}
