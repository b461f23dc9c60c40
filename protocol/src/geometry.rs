//! Field geometry in metres from the SSL-Vision geometry packet, and back.

use nalgebra::Point2;
use smallsize_types::{
    BALL_RADIUS_M, BallModel, DefenseAreaShape, Division, FieldFacts, FieldGeometry, ROBOT_RADIUS_M,
};

use crate::error::ProtocolError;
use crate::frame::{m_to_mm, mm_to_m};
use crate::wire::{
    SslBallModelChipFixedLoss, SslBallModelStraightTwoPhase, SslFieldCircularArc,
    SslFieldLineSegment, SslFieldShapeType, SslGeometryData, SslGeometryFieldSize,
    SslGeometryModels, Vector2f,
};

/// A straight field marking, m, field frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldLine {
    /// Name given by SSL-Vision.
    pub name: String,
    /// Start of the line's centre, m.
    pub p1: Point2<f64>,
    /// End of the line's centre, m.
    pub p2: Point2<f64>,
    /// Line thickness, m.
    pub thickness: f64,
    /// Which marking this is, if the source says (raw `SSL_FieldShapeType`).
    pub shape: Option<SslFieldShapeType>,
}

/// A circular field marking, m and rad, field frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldArc {
    /// Name given by SSL-Vision.
    pub name: String,
    /// Centre, m.
    pub center: Point2<f64>,
    /// Radius, m.
    pub radius: f64,
    /// Start angle, rad, counter-clockwise from `+x`.
    pub a1: f64,
    /// End angle, rad, counter-clockwise from `+x`.
    pub a2: f64,
    /// Line thickness, m.
    pub thickness: f64,
    /// Which marking this is, if the source says.
    pub shape: Option<SslFieldShapeType>,
}

/// The fixed-loss chip-kick model (dimensionless damping factors per hop).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChipModel {
    /// Horizontal damping of the first hop.
    pub damping_xy_first_hop: f64,
    /// Horizontal damping of the later hops.
    pub damping_xy_other_hops: f64,
    /// Vertical damping of every hop.
    pub damping_z: f64,
}

/// A validated field from a geometry packet and the sizes that had to be filled in.
#[derive(Debug, Clone, PartialEq)]
pub struct DerivedField {
    /// The field.
    pub field: FieldGeometry,
    /// One sentence per size the packet did not carry and where it came from (empty when
    /// the packet carried every size).
    pub derived: Vec<String>,
}

/// The field as the vision geometry packet describes it, in metres: every size the wire
/// carries, the markings and the ball models. [`VisionGeometry::field_facts`] gives the
/// facts a validated [`FieldGeometry`] is built from.
///
/// The field frame has its origin at the centre spot, `x` towards the goal lines. The
/// defense area is the rectangle of `defense_area_depth × defense_area_width` in front
/// of each goal (the wire calls it the penalty area), measured between line centres.
#[derive(Debug, Clone, PartialEq)]
pub struct VisionGeometry {
    /// Distance between the goal lines, m (> 0).
    pub field_length: f64,
    /// Distance between the touch lines, m (> 0).
    pub field_width: f64,
    /// Inner distance between the goal posts, m (≥ 0).
    pub goal_width: f64,
    /// Goal depth, m (≥ 0).
    pub goal_depth: f64,
    /// Run-off from the touch lines to the boundary walls, m (≥ 0).
    pub boundary_width: f64,
    /// Run-off behind the goal lines, m, if the source gives it separately.
    pub boundary_width_goal_line: Option<f64>,
    /// Defense area depth (along `x`), m.
    pub defense_area_depth: Option<f64>,
    /// Defense area width (along `y`), m.
    pub defense_area_width: Option<f64>,
    /// Centre circle radius, m.
    pub center_circle_radius: Option<f64>,
    /// Line thickness, m.
    pub line_thickness: Option<f64>,
    /// Distance from the goal centre to the penalty mark, m.
    pub goal_center_to_penalty_mark: Option<f64>,
    /// Goal height, m.
    pub goal_height: Option<f64>,
    /// Ball radius, m.
    pub ball_radius: Option<f64>,
    /// Largest allowed robot radius, m.
    pub max_robot_radius: Option<f64>,
    /// Straight field markings.
    pub lines: Vec<FieldLine>,
    /// Circular field markings.
    pub arcs: Vec<FieldArc>,
    /// Straight-kick (two-phase) ball model, if sent. The wire's negative accelerations
    /// `acc_slide`, `acc_roll` are its decelerations, `k_switch` its switch ratio.
    pub ball_model: Option<BallModel>,
    /// Chip-kick ball model, if sent.
    pub chip_model: Option<ChipModel>,
}

impl VisionGeometry {
    /// What a simulator sends for `field`: its sizes, 10 mm lines, a 155 mm goal height,
    /// the rules' ball and robot radii, no markings and no ball models. A 2013 defense
    /// area of quarter circles is sent as its bounding rectangle.
    pub fn from_field(field: &FieldGeometry) -> Self {
        Self {
            field_length: field.length(),
            field_width: field.width(),
            goal_width: field.goal_width(),
            goal_depth: field.goal_depth(),
            boundary_width: field.boundary_width(),
            boundary_width_goal_line: None,
            defense_area_depth: Some(field.defense_depth()),
            defense_area_width: Some(2.0 * field.defense_half_width()),
            center_circle_radius: Some(field.center_circle_radius()),
            line_thickness: Some(0.01),
            goal_center_to_penalty_mark: None,
            goal_height: Some(0.155),
            ball_radius: Some(BALL_RADIUS_M),
            max_robot_radius: Some(ROBOT_RADIUS_M),
            lines: Vec::new(),
            arcs: Vec::new(),
            ball_model: None,
            chip_model: None,
        }
    }

    /// Division A of the current rules ([`FieldGeometry::division_a`]): 12 × 9 m, goal
    /// 1.8 m, defense area 3.6 × 1.8 m.
    pub fn division_a() -> Self {
        Self::from_field(&FieldGeometry::division_a())
    }

    /// Division B of the current rules ([`FieldGeometry::division_b`]): 9 × 6 m, goal
    /// 1.0 m, defense area 2 × 1 m.
    pub fn division_b() -> Self {
        Self::from_field(&FieldGeometry::division_b())
    }

    /// The plain facts for [`FieldGeometry::new`] (which validates them): the sizes and a
    /// rectangular defense area. `None` when the packet lacks the defense area or the
    /// centre circle.
    pub fn field_facts(&self) -> Option<FieldFacts> {
        Some(FieldFacts {
            length_m: self.field_length,
            width_m: self.field_width,
            goal_width_m: self.goal_width,
            goal_depth_m: self.goal_depth,
            boundary_width_m: self.boundary_width,
            center_circle_radius_m: self.center_circle_radius?,
            defense_area: DefenseAreaShape::Rectangle {
                depth_m: self.defense_area_depth?,
                width_m: self.defense_area_width?,
            },
        })
    }

    /// The validated field this packet describes, filling in what it leaves out.
    ///
    /// Packets differ: SSL-Vision sends the defense-area size, grSim leaves
    /// `penalty_area_depth` and `penalty_area_width` unset and draws the defense areas as
    /// named field lines, older sources omit the centre-circle radius. In that order each
    /// size comes from the packet's own number, then from its field lines and arcs (by
    /// shape type or SSL-Vision's names: `LeftPenaltyStretch` … for the defense areas,
    /// `CenterCircle`), then from the rules of the division whose field size matches
    /// ([`Division::from_field_size`]). [`DerivedField::derived`] says what was filled in.
    ///
    /// # Errors
    /// [`ProtocolError::MissingField`] when a size is neither sent, drawn nor implied by a
    /// division's field size; [`ProtocolError::Field`] when the sizes do not make a
    /// playable field (a defense area wider than the field, a goal wider than the field …).
    pub fn derive_field(&self) -> Result<DerivedField, ProtocolError> {
        let division = Division::from_field_size(self.field_length, self.field_width);
        let rules = division.map(Division::field);
        let mut derived = Vec::new();
        let (depth, width) = match (self.defense_area_depth, self.defense_area_width) {
            (Some(d), Some(w)) if d > 0.0 && w > 0.0 => (d, w),
            _ => {
                if let Some((d, w)) = self.defense_area_from_lines() {
                    derived.push(format!(
                        "defense area {d:.3} × {w:.3} m from the field lines (no penalty area size sent)"
                    ));
                    (d, w)
                } else if let (Some(f), Some(div)) = (rules, division) {
                    let (d, w) = (f.defense_depth(), 2.0 * f.defense_half_width());
                    derived.push(format!(
                        "defense area {d:.3} × {w:.3} m from the division {div:?} rules (neither sent nor drawn)"
                    ));
                    (d, w)
                } else {
                    return Err(ProtocolError::MissingField {
                        field: "SSL_GeometryFieldSize.penalty_area_depth/width (nor drawn, nor a division's field size)",
                    });
                }
            }
        };
        let center_circle = match self.center_circle_radius {
            Some(r) if r > 0.0 => r,
            _ => {
                let drawn = self
                    .arcs
                    .iter()
                    .find(|a| {
                        a.shape == Some(SslFieldShapeType::CenterCircle) || a.name == "CenterCircle"
                    })
                    .map(|a| a.radius)
                    .filter(|r| *r > 0.0);
                match (drawn, rules) {
                    (Some(r), _) => {
                        derived.push(format!("centre circle radius {r:.3} m from the field arcs"));
                        r
                    }
                    (None, Some(f)) => {
                        let r = f.center_circle_radius();
                        derived.push(format!("centre circle radius {r:.3} m from the rules"));
                        r
                    }
                    (None, None) => {
                        return Err(ProtocolError::MissingField {
                            field: "SSL_GeometryFieldSize.center_circle_radius (nor drawn)",
                        });
                    }
                }
            }
        };
        let goal_width = if self.goal_width > 0.0 {
            self.goal_width
        } else if let Some(f) = rules {
            derived.push(format!("goal width {:.3} m from the rules (0 sent)", f.goal_width()));
            f.goal_width()
        } else {
            return Err(ProtocolError::InvalidGeometry {
                field: "SSL_GeometryFieldSize.goal_width",
                value: 0.0,
            });
        };
        let facts = FieldFacts {
            length_m: self.field_length,
            width_m: self.field_width,
            goal_width_m: goal_width,
            goal_depth_m: self.goal_depth,
            boundary_width_m: self.boundary_width,
            center_circle_radius_m: center_circle,
            defense_area: DefenseAreaShape::Rectangle { depth_m: depth, width_m: width },
        };
        Ok(DerivedField { field: FieldGeometry::new(facts)?, derived })
    }

    /// Depth and width of the defense area (m) from the drawn lines: a front line
    /// (`…PenaltyStretch`) gives both, else a side line (`…Field…PenaltyStretch`, from the
    /// goal line to the front corner) gives the depth and, with its `y`, the width.
    fn defense_area_from_lines(&self) -> Option<(f64, f64)> {
        use SslFieldShapeType as S;
        let named = |shape: S, name: &str| {
            self.lines.iter().find(|l| l.shape == Some(shape) || l.name == name)
        };
        let half = self.half_length();
        let front = named(S::LeftPenaltyStretch, "LeftPenaltyStretch")
            .or_else(|| named(S::RightPenaltyStretch, "RightPenaltyStretch"));
        if let Some(l) = front {
            let depth = half - 0.5 * (l.p1.x.abs() + l.p2.x.abs());
            let width = (l.p2.y - l.p1.y).abs();
            if depth > 0.0 && width > 0.0 {
                return Some((depth, width));
            }
        }
        let side = [
            (S::LeftFieldLeftPenaltyStretch, "LeftFieldLeftPenaltyStretch"),
            (S::LeftFieldRightPenaltyStretch, "LeftFieldRightPenaltyStretch"),
            (S::RightFieldLeftPenaltyStretch, "RightFieldLeftPenaltyStretch"),
            (S::RightFieldRightPenaltyStretch, "RightFieldRightPenaltyStretch"),
        ]
        .into_iter()
        .find_map(|(shape, name)| named(shape, name))?;
        let depth = (side.p2.x - side.p1.x).abs();
        let width = 2.0 * 0.5 * (side.p1.y.abs() + side.p2.y.abs());
        (depth > 0.0 && width > 0.0).then_some((depth, width))
    }

    /// Half the field length, m: the `x` of the opponent goal line when own goal is at `−x`.
    pub fn half_length(&self) -> f64 {
        self.field_length / 2.0
    }

    /// Half the field width, m.
    pub fn half_width(&self) -> f64 {
        self.field_width / 2.0
    }
}

fn point(v: &Vector2f, field: &'static str) -> Result<Point2<f64>, ProtocolError> {
    let (x, y) = (f64::from(v.x), f64::from(v.y));
    if !(x.is_finite() && y.is_finite()) {
        return Err(ProtocolError::NonFinite { field });
    }
    Ok(Point2::new(mm_to_m(x), mm_to_m(y)))
}

fn float_mm(v: f32, field: &'static str) -> Result<f64, ProtocolError> {
    let v = f64::from(v);
    if v.is_finite() { Ok(mm_to_m(v)) } else { Err(ProtocolError::NonFinite { field }) }
}

fn positive_mm(v: i32, field: &'static str) -> Result<f64, ProtocolError> {
    if v > 0 {
        Ok(mm_to_m(f64::from(v)))
    } else {
        Err(ProtocolError::InvalidGeometry { field, value: v.into() })
    }
}

fn non_negative_mm(v: i32, field: &'static str) -> Result<f64, ProtocolError> {
    if v >= 0 {
        Ok(mm_to_m(f64::from(v)))
    } else {
        Err(ProtocolError::InvalidGeometry { field, value: v.into() })
    }
}

fn shape(raw: Option<i32>) -> Option<SslFieldShapeType> {
    raw.and_then(|v| SslFieldShapeType::try_from(v).ok())
}

fn finite_f64(v: f64, field: &'static str) -> Result<f64, ProtocolError> {
    if v.is_finite() { Ok(v) } else { Err(ProtocolError::NonFinite { field }) }
}

/// The wire's straight-kick model (accelerations, negative) as a [`BallModel`]
/// (decelerations, positive).
///
/// Errors on a non-finite value ([`ProtocolError::NonFinite`]), and on an acceleration
/// that is not negative or a `k_switch` outside `(0, 1]` ([`ProtocolError::InvalidGeometry`]):
/// such a ball would never stop or never roll.
fn ball_model_from_wire(m: &SslBallModelStraightTwoPhase) -> Result<BallModel, ProtocolError> {
    const SLIDE: &str = "SSL_BallModelStraightTwoPhase.acc_slide";
    const ROLL: &str = "SSL_BallModelStraightTwoPhase.acc_roll";
    const SWITCH: &str = "SSL_BallModelStraightTwoPhase.k_switch";
    let acc_slide = finite_f64(m.acc_slide, SLIDE)?;
    let acc_roll = finite_f64(m.acc_roll, ROLL)?;
    let k_switch = finite_f64(m.k_switch, SWITCH)?;
    for (field, value) in [(SLIDE, acc_slide), (ROLL, acc_roll)] {
        if value >= 0.0 {
            return Err(ProtocolError::InvalidGeometry { field, value });
        }
    }
    if !(k_switch > 0.0 && k_switch <= 1.0) {
        return Err(ProtocolError::InvalidGeometry { field: SWITCH, value: k_switch });
    }
    Ok(BallModel {
        sliding_deceleration: -acc_slide,
        rolling_deceleration: -acc_roll,
        switch_ratio: k_switch,
    })
}

/// Converts the geometry packet (mm) to a [`VisionGeometry`] (m).
///
/// Errors if the field length or width is not positive, a goal or boundary size is
/// negative, a marking holds a non-finite value, or the straight-kick ball model is not
/// a ball that slows down (accelerations `< 0`, `0 < k_switch ≤ 1`). Camera calibrations
/// stay on the wire type (`SSL_GeometryData.calib`).
pub fn field_geometry_from_wire(data: &SslGeometryData) -> Result<VisionGeometry, ProtocolError> {
    let f = &data.field;
    let optional =
        |v: Option<i32>, field: &'static str| v.map(|v| non_negative_mm(v, field)).transpose();
    let mut lines = Vec::with_capacity(f.field_lines.len());
    for line in &f.field_lines {
        lines.push(FieldLine {
            name: line.name.clone(),
            p1: point(&line.p1, "SSL_FieldLineSegment.p1")?,
            p2: point(&line.p2, "SSL_FieldLineSegment.p2")?,
            thickness: float_mm(line.thickness, "SSL_FieldLineSegment.thickness")?,
            shape: shape(line.r#type),
        });
    }
    let mut arcs = Vec::with_capacity(f.field_arcs.len());
    for arc in &f.field_arcs {
        let a1 = f64::from(arc.a1);
        let a2 = f64::from(arc.a2);
        arcs.push(FieldArc {
            name: arc.name.clone(),
            center: point(&arc.center, "SSL_FieldCircularArc.center")?,
            radius: float_mm(arc.radius, "SSL_FieldCircularArc.radius")?,
            a1: finite_f64(a1, "SSL_FieldCircularArc.a1")?,
            a2: finite_f64(a2, "SSL_FieldCircularArc.a2")?,
            thickness: float_mm(arc.thickness, "SSL_FieldCircularArc.thickness")?,
            shape: shape(arc.r#type),
        });
    }
    let models = data.models.as_ref();
    let ball_model =
        models.and_then(|m| m.straight_two_phase.as_ref()).map(ball_model_from_wire).transpose()?;
    let chip_model = models
        .and_then(|m| m.chip_fixed_loss.as_ref())
        .map(|m| -> Result<ChipModel, ProtocolError> {
            Ok(ChipModel {
                damping_xy_first_hop: finite_f64(
                    m.damping_xy_first_hop,
                    "SSL_BallModelChipFixedLoss.damping_xy_first_hop",
                )?,
                damping_xy_other_hops: finite_f64(
                    m.damping_xy_other_hops,
                    "SSL_BallModelChipFixedLoss.damping_xy_other_hops",
                )?,
                damping_z: finite_f64(m.damping_z, "SSL_BallModelChipFixedLoss.damping_z")?,
            })
        })
        .transpose()?;
    Ok(VisionGeometry {
        field_length: positive_mm(f.field_length, "field_length")?,
        field_width: positive_mm(f.field_width, "field_width")?,
        goal_width: non_negative_mm(f.goal_width, "goal_width")?,
        goal_depth: non_negative_mm(f.goal_depth, "goal_depth")?,
        boundary_width: non_negative_mm(f.boundary_width, "boundary_width")?,
        boundary_width_goal_line: optional(f.boundary_width_goal_line, "boundary_width_goal_line")?,
        defense_area_depth: optional(f.penalty_area_depth, "penalty_area_depth")?,
        defense_area_width: optional(f.penalty_area_width, "penalty_area_width")?,
        center_circle_radius: optional(f.center_circle_radius, "center_circle_radius")?,
        line_thickness: optional(f.line_thickness, "line_thickness")?,
        goal_center_to_penalty_mark: optional(
            f.goal_center_to_penalty_mark,
            "goal_center_to_penalty_mark",
        )?,
        goal_height: optional(f.goal_height, "goal_height")?,
        ball_radius: f.ball_radius.map(|v| float_mm(v, "ball_radius")).transpose()?,
        max_robot_radius: f
            .max_robot_radius
            .map(|v| float_mm(v, "max_robot_radius"))
            .transpose()?,
        lines,
        arcs,
        ball_model,
        chip_model,
    })
}

fn int_mm(m: f64, field: &'static str) -> Result<i32, ProtocolError> {
    let mm = m_to_mm(m).round();
    if !mm.is_finite() || mm.abs() > f64::from(i32::MAX) {
        return Err(ProtocolError::OutOfWireRange { field, value: mm });
    }
    Ok(mm as i32)
}

fn f32_mm(m: f64, field: &'static str) -> Result<f32, ProtocolError> {
    let mm = m_to_mm(m);
    if !mm.is_finite() || mm.abs() > f64::from(f32::MAX) {
        return Err(ProtocolError::OutOfWireRange { field, value: mm });
    }
    Ok(mm as f32)
}

fn vec_mm(p: &Point2<f64>, field: &'static str) -> Result<Vector2f, ProtocolError> {
    Ok(Vector2f { x: f32_mm(p.x, field)?, y: f32_mm(p.y, field)? })
}

/// Converts a [`VisionGeometry`] (m) to the geometry packet (mm), as a simulator sends it.
/// Integer fields are rounded to the nearest millimetre; no camera calibration is added;
/// the ball model's decelerations are sent as negative accelerations.
pub fn field_geometry_to_wire(geometry: &VisionGeometry) -> Result<SslGeometryData, ProtocolError> {
    let g = geometry;
    let optional = |v: Option<f64>, field: &'static str| v.map(|v| int_mm(v, field)).transpose();
    let mut field = SslGeometryFieldSize {
        field_length: int_mm(g.field_length, "field_length")?,
        field_width: int_mm(g.field_width, "field_width")?,
        goal_width: int_mm(g.goal_width, "goal_width")?,
        goal_depth: int_mm(g.goal_depth, "goal_depth")?,
        boundary_width: int_mm(g.boundary_width, "boundary_width")?,
        boundary_width_goal_line: optional(g.boundary_width_goal_line, "boundary_width_goal_line")?,
        penalty_area_depth: optional(g.defense_area_depth, "penalty_area_depth")?,
        penalty_area_width: optional(g.defense_area_width, "penalty_area_width")?,
        center_circle_radius: optional(g.center_circle_radius, "center_circle_radius")?,
        line_thickness: optional(g.line_thickness, "line_thickness")?,
        goal_center_to_penalty_mark: optional(
            g.goal_center_to_penalty_mark,
            "goal_center_to_penalty_mark",
        )?,
        goal_height: optional(g.goal_height, "goal_height")?,
        ball_radius: g.ball_radius.map(|v| f32_mm(v, "ball_radius")).transpose()?,
        max_robot_radius: g.max_robot_radius.map(|v| f32_mm(v, "max_robot_radius")).transpose()?,
        ..Default::default()
    };
    for line in &g.lines {
        field.field_lines.push(SslFieldLineSegment {
            name: line.name.clone(),
            p1: vec_mm(&line.p1, "FieldLine.p1")?,
            p2: vec_mm(&line.p2, "FieldLine.p2")?,
            thickness: f32_mm(line.thickness, "FieldLine.thickness")?,
            r#type: line.shape.map(|s| s as i32),
        });
    }
    for arc in &g.arcs {
        field.field_arcs.push(SslFieldCircularArc {
            name: arc.name.clone(),
            center: vec_mm(&arc.center, "FieldArc.center")?,
            radius: f32_mm(arc.radius, "FieldArc.radius")?,
            a1: arc.a1 as f32,
            a2: arc.a2 as f32,
            thickness: f32_mm(arc.thickness, "FieldArc.thickness")?,
            r#type: arc.shape.map(|s| s as i32),
        });
    }
    let models = (g.ball_model.is_some() || g.chip_model.is_some()).then(|| SslGeometryModels {
        straight_two_phase: g.ball_model.map(|m| SslBallModelStraightTwoPhase {
            acc_slide: -m.sliding_deceleration,
            acc_roll: -m.rolling_deceleration,
            k_switch: m.switch_ratio,
        }),
        chip_fixed_loss: g.chip_model.map(|m| SslBallModelChipFixedLoss {
            damping_xy_first_hop: m.damping_xy_first_hop,
            damping_xy_other_hops: m.damping_xy_other_hops,
            damping_z: m.damping_z,
        }),
    });
    Ok(SslGeometryData { field, calib: Vec::new(), models })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(
        name: &str,
        shape: Option<SslFieldShapeType>,
        p1: (f64, f64),
        p2: (f64, f64),
    ) -> FieldLine {
        FieldLine {
            name: name.into(),
            p1: Point2::new(p1.0, p1.1),
            p2: Point2::new(p2.0, p2.1),
            thickness: 0.01,
            shape,
        }
    }

    /// A packet as grSim sends it: sizes but no penalty-area size, the defense areas drawn
    /// as named lines (division B of the rules: 9 × 6 m, defense area 1 × 2 m).
    fn grsim_like() -> VisionGeometry {
        VisionGeometry {
            defense_area_depth: None,
            defense_area_width: None,
            center_circle_radius: None,
            ..VisionGeometry::division_b()
        }
    }

    #[test]
    fn the_defense_area_comes_from_the_penalty_stretch_lines() {
        let mut g = grsim_like();
        g.lines = vec![
            line("LeftPenaltyStretch", None, (-3.5, -1.0), (-3.5, 1.0)),
            line("LeftFieldLeftPenaltyStretch", None, (-4.5, -1.0), (-3.5, -1.0)),
        ];
        let d = g.derive_field().unwrap();
        assert!((d.field.defense_depth() - 1.0).abs() < 1e-12);
        assert!((d.field.defense_half_width() - 1.0).abs() < 1e-12);
        assert!(d.derived.iter().any(|s| s.contains("field lines")), "{:?}", d.derived);
        // Only the side lines, by shape type and with other names.
        g.lines = vec![line(
            "x",
            Some(SslFieldShapeType::RightFieldRightPenaltyStretch),
            (4.5, 1.0),
            (3.5, 1.0),
        )];
        let d = g.derive_field().unwrap();
        assert!((d.field.defense_depth() - 1.0).abs() < 1e-12);
        assert!((d.field.defense_half_width() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn without_sizes_or_lines_the_divisions_rules_fill_in() {
        let d = grsim_like().derive_field().unwrap();
        assert_eq!(d.field, FieldGeometry::division_b());
        assert_eq!(d.derived.len(), 2, "{:?}", d.derived);
        let mut a = VisionGeometry { defense_area_depth: None, ..VisionGeometry::division_a() };
        a.arcs = vec![FieldArc {
            name: "CenterCircle".into(),
            center: Point2::origin(),
            radius: 0.5,
            a1: 0.0,
            a2: std::f64::consts::TAU,
            thickness: 0.01,
            shape: None,
        }];
        a.center_circle_radius = None;
        let d = a.derive_field().unwrap();
        assert_eq!(d.field, FieldGeometry::division_a());
        assert!(d.derived.iter().any(|s| s.contains("field arcs")), "{:?}", d.derived);
        // A packet that carries everything derives nothing.
        assert!(VisionGeometry::division_a().derive_field().unwrap().derived.is_empty());
    }

    #[test]
    fn an_unknown_field_without_sizes_and_an_unplayable_one_are_refused() {
        let odd = VisionGeometry { field_length: 20.0, field_width: 3.0, ..grsim_like() };
        assert!(matches!(odd.derive_field(), Err(ProtocolError::MissingField { .. })));
        let wide = VisionGeometry { defense_area_width: Some(7.0), ..VisionGeometry::division_b() };
        assert!(matches!(wide.derive_field(), Err(ProtocolError::Field(_))));
        let deep = VisionGeometry { defense_area_depth: Some(5.0), ..VisionGeometry::division_b() };
        assert!(matches!(deep.derive_field(), Err(ProtocolError::Field(_))));
    }

    #[test]
    fn presets_have_the_rule_dimensions() {
        let a = VisionGeometry::division_a();
        assert_eq!(
            (a.field_length, a.field_width, a.defense_area_width, a.defense_area_depth),
            (12.0, 9.0, Some(3.6), Some(1.8))
        );
        let b = VisionGeometry::division_b();
        assert_eq!(
            (b.field_length, b.field_width, b.defense_area_width, b.defense_area_depth),
            (9.0, 6.0, Some(2.0), Some(1.0))
        );
        let wire = field_geometry_to_wire(&a).unwrap();
        assert_eq!((wire.field.field_length, wire.field.penalty_area_width), (12_000, Some(3600)));
        assert_eq!(field_geometry_from_wire(&wire).unwrap(), a);
    }

    #[test]
    fn impossible_fields_are_rejected() {
        let mut wire = field_geometry_to_wire(&VisionGeometry::division_b()).unwrap();
        wire.field.field_width = 0;
        assert!(matches!(
            field_geometry_from_wire(&wire),
            Err(ProtocolError::InvalidGeometry { field: "field_width", .. })
        ));
        wire.field.field_width = 6000;
        wire.field.goal_depth = -1;
        assert!(matches!(
            field_geometry_from_wire(&wire),
            Err(ProtocolError::InvalidGeometry { field: "goal_depth", .. })
        ));
    }

    #[test]
    fn markings_convert_to_metres() {
        let mut g = VisionGeometry::division_b();
        g.lines.push(FieldLine {
            name: "TopTouchLine".into(),
            p1: Point2::new(-4.5, 3.0),
            p2: Point2::new(4.5, 3.0),
            thickness: 0.01,
            shape: Some(SslFieldShapeType::TopTouchLine),
        });
        g.arcs.push(FieldArc {
            name: "CenterCircle".into(),
            center: Point2::origin(),
            radius: 0.5,
            a1: 0.0,
            a2: std::f64::consts::TAU,
            thickness: 0.01,
            shape: Some(SslFieldShapeType::CenterCircle),
        });
        g.ball_model = Some(BallModel {
            sliding_deceleration: 3.0,
            rolling_deceleration: 0.26,
            switch_ratio: 0.64,
        });
        let wire = field_geometry_to_wire(&g).unwrap();
        assert_eq!(wire.field.field_lines[0].p1.x, -4500.0);
        assert_eq!(wire.field.field_arcs[0].radius, 500.0);
        let back = field_geometry_from_wire(&wire).unwrap();
        assert!((back.lines[0].p2.y - 3.0).abs() < 1e-9);
        assert_eq!(back.ball_model, g.ball_model);
    }

    #[test]
    fn ball_model_is_sent_as_negative_accelerations_and_a_rising_ball_is_refused() {
        let mut g = VisionGeometry::division_b();
        g.ball_model = Some(BallModel::SSL);
        let mut wire = field_geometry_to_wire(&g).unwrap();
        let m = wire.models.as_ref().unwrap().straight_two_phase.as_ref().unwrap();
        assert_eq!((m.acc_slide, m.acc_roll, m.k_switch), (-3.0, -0.3, 0.6));
        assert_eq!(field_geometry_from_wire(&wire).unwrap().ball_model, Some(BallModel::SSL));
        for (slide, roll, switch, field) in [
            (3.0, -0.3, 0.6, "SSL_BallModelStraightTwoPhase.acc_slide"),
            (-3.0, 0.0, 0.6, "SSL_BallModelStraightTwoPhase.acc_roll"),
            (-3.0, -0.3, 1.5, "SSL_BallModelStraightTwoPhase.k_switch"),
        ] {
            let models = wire.models.as_mut().unwrap();
            models.straight_two_phase = Some(SslBallModelStraightTwoPhase {
                acc_slide: slide,
                acc_roll: roll,
                k_switch: switch,
            });
            let err = field_geometry_from_wire(&wire).unwrap_err();
            assert!(
                matches!(err, ProtocolError::InvalidGeometry { field: f, .. } if f == field),
                "{err}"
            );
        }
    }

    #[test]
    fn facts_of_a_preset_rebuild_its_field() {
        for field in [FieldGeometry::division_a(), FieldGeometry::division_b()] {
            let facts = VisionGeometry::from_field(&field).field_facts().unwrap();
            assert_eq!(FieldGeometry::new(facts).unwrap(), field);
        }
        let mut g = VisionGeometry::division_b();
        g.center_circle_radius = None;
        assert_eq!(g.field_facts(), None);
    }
}
