//! The field as the AI needs it, derived from one source: the vision geometry packet's SI
//! view ([`smallsize_protocol::VisionGeometry`]). The built-in simulator publishes its
//! field through the same packet, so the AI sees the simulated field the way it sees a
//! real one.

use smallsize_planning::Obstacle;
use smallsize_protocol::VisionGeometry;
use smallsize_types::{DefenseAreaShape, FieldFacts, FieldGeometry, GoalSide};

use crate::AiError;

/// Centre circle radius the rules give when a geometry packet omits it, m.
const DEFAULT_CENTER_CIRCLE_RADIUS_M: f64 = 0.5;
/// Farthest the planner lets a robot centre go beyond the field lines, m (robots may
/// drive a little beyond the lines but not up to the walls).
const MAX_DRIVABLE_MARGIN_M: f64 = 0.2;

/// The field the AI plays on: the validated geometry and what the planner derives from it.
#[derive(Debug, Clone)]
pub struct PlayingField {
    /// The field (sizes, defense areas; team-frame queries through [`FieldGeometry`]).
    pub geometry: FieldGeometry,
    /// How far beyond the field lines the planner lets a robot centre go, m.
    pub drivable_margin: f64,
    /// Both defense areas as planner obstacles, field frame: the one at negative `x`
    /// first.
    pub defense_areas: [Obstacle; 2],
}

impl PlayingField {
    /// The AI's view of a validated field.
    pub fn new(geometry: FieldGeometry) -> Self {
        let defense_areas = [GoalSide::NegativeX, GoalSide::PositiveX]
            .map(|side| Obstacle::defense_area(&geometry, side));
        let drivable_margin = (0.5 * geometry.boundary_width()).min(MAX_DRIVABLE_MARGIN_M);
        Self { geometry, drivable_margin, defense_areas }
    }

    /// From the geometry packet.
    ///
    /// # Errors
    /// [`AiError::Geometry`] for a packet without defense-area sizes (older SSL-Vision):
    /// the AI cannot keep the rules without them; [`AiError::Field`] for sizes that are
    /// not a playable field.
    pub fn from_wire(g: &VisionGeometry) -> Result<Self, AiError> {
        let (Some(depth), Some(width)) = (g.defense_area_depth, g.defense_area_width) else {
            return Err(AiError::Geometry {
                reason: "the geometry packet gives no defense area size".into(),
            });
        };
        let facts = FieldFacts {
            length_m: g.field_length,
            width_m: g.field_width,
            goal_width_m: g.goal_width,
            goal_depth_m: g.goal_depth,
            boundary_width_m: g.boundary_width,
            center_circle_radius_m: g
                .center_circle_radius
                .unwrap_or(DEFAULT_CENTER_CIRCLE_RADIUS_M),
            defense_area: DefenseAreaShape::Rectangle { depth_m: depth, width_m: width },
        };
        Ok(Self::new(FieldGeometry::new(facts)?))
    }
}
