//! The simulator's geometry packet carries the field markings as SSL-Vision draws them,
//! with their names and shape types, and a reader that gets only the lines and arcs (as
//! from grSim, which leaves the defense-area size out) derives the same field.

use prost::Message;
use smallsize_protocol::wire::{SslFieldShapeType as S, SslWrapperPacket};
use smallsize_protocol::{decode_wrapper, field_geometry_from_wire, field_geometry_to_wire};
use smallsize_sim::{SimConfig, Simulator, field_markings, geometry_message};
use smallsize_types::{DefenseAreaShape, FieldFacts, FieldGeometry};

/// The packet's bytes, through the wire and back as a team decodes it.
fn round_trip(field: &FieldGeometry) -> smallsize_protocol::VisionGeometry {
    let data = field_geometry_to_wire(&geometry_message(field)).unwrap();
    let bytes =
        SslWrapperPacket { detection: None, geometry: Some(data), source: None }.encode_to_vec();
    let packet = decode_wrapper(&bytes).expect("the geometry packet decodes");
    field_geometry_from_wire(&packet.geometry.unwrap()).unwrap()
}

/// Whether two fields agree to a micrometre (the wire carries millimetres; the lines'
/// differences round in the last bits).
fn same(a: &FieldGeometry, b: &FieldGeometry) -> bool {
    let (a, b) = (a.facts(), b.facts());
    let close = |x: f64, y: f64| (x - y).abs() < 1e-6;
    let area = |f: &FieldFacts| match f.defense_area {
        DefenseAreaShape::Rectangle { depth_m, width_m } => (depth_m, width_m),
        other => panic!("not a rectangle: {other:?}"),
    };
    let ((da, wa), (db, wb)) = (area(a), area(b));
    close(a.length_m, b.length_m)
        && close(a.width_m, b.width_m)
        && close(a.goal_width_m, b.goal_width_m)
        && close(a.goal_depth_m, b.goal_depth_m)
        && close(a.boundary_width_m, b.boundary_width_m)
        && close(a.center_circle_radius_m, b.center_circle_radius_m)
        && close(da, db)
        && close(wa, wb)
}

#[test]
fn division_b_markings_have_ssl_visions_names_types_and_rule_numbers() {
    let sim = Simulator::with_teams(SimConfig::division_b(), 1, 6).unwrap();
    let data = field_geometry_to_wire(&sim.geometry_message()).unwrap();
    let f = &data.field;
    // The rulebook's division B field, in the wire's millimetres.
    assert_eq!((f.field_length, f.field_width, f.goal_width), (9000, 6000, 1000));
    assert_eq!((f.penalty_area_depth, f.penalty_area_width), (Some(1000), Some(2000)));
    assert_eq!(f.center_circle_radius, Some(500));
    let line = |shape: S| {
        let l = f.field_lines.iter().find(|l| l.r#type == Some(shape as i32)).unwrap();
        assert_eq!(l.name, shape.as_str_name(), "SSL-Vision's name");
        assert_eq!(l.thickness, 10.0);
        ((l.p1.x, l.p1.y), (l.p2.x, l.p2.y))
    };
    // SSL-Vision's RoboCupField::updateFieldLinesAndArcs, division B sizes.
    let expected = [
        (S::TopTouchLine, ((-4500.0, 3000.0), (4500.0, 3000.0))),
        (S::BottomTouchLine, ((-4500.0, -3000.0), (4500.0, -3000.0))),
        (S::LeftGoalLine, ((-4500.0, -3000.0), (-4500.0, 3000.0))),
        (S::RightGoalLine, ((4500.0, -3000.0), (4500.0, 3000.0))),
        (S::HalfwayLine, ((0.0, -3000.0), (0.0, 3000.0))),
        (S::CenterLine, ((-4500.0, 0.0), (4500.0, 0.0))),
        (S::LeftPenaltyStretch, ((-3500.0, -1000.0), (-3500.0, 1000.0))),
        (S::RightPenaltyStretch, ((3500.0, -1000.0), (3500.0, 1000.0))),
        (S::LeftFieldLeftPenaltyStretch, ((-4500.0, -1000.0), (-3500.0, -1000.0))),
        (S::LeftFieldRightPenaltyStretch, ((-4500.0, 1000.0), (-3500.0, 1000.0))),
        (S::RightFieldRightPenaltyStretch, ((4500.0, -1000.0), (3500.0, -1000.0))),
        (S::RightFieldLeftPenaltyStretch, ((4500.0, 1000.0), (3500.0, 1000.0))),
    ];
    assert_eq!(f.field_lines.len(), expected.len());
    for (shape, points) in expected {
        assert_eq!(line(shape), points, "{shape:?}");
    }
    assert_eq!(f.field_arcs.len(), 1);
    let arc = &f.field_arcs[0];
    assert_eq!((arc.name.as_str(), arc.r#type), ("CenterCircle", Some(S::CenterCircle as i32)));
    assert_eq!((arc.center.x, arc.center.y, arc.radius), (0.0, 0.0, 500.0));
    assert_eq!((arc.a1, arc.a2), (0.0, std::f32::consts::TAU));
}

#[test]
fn the_field_follows_from_the_markings_alone() {
    // The two divisions, and a lab field that matches no division's rules (so nothing
    // can come from the rulebook).
    let lab = FieldGeometry::new(FieldFacts {
        length_m: 7.0,
        width_m: 5.0,
        goal_width_m: 0.8,
        goal_depth_m: 0.18,
        boundary_width_m: 0.3,
        center_circle_radius_m: 0.6,
        defense_area: DefenseAreaShape::Rectangle { depth_m: 0.9, width_m: 1.6 },
    })
    .unwrap();
    for field in [FieldGeometry::division_a(), FieldGeometry::division_b(), lab] {
        let mut g = round_trip(&field);
        assert_eq!(g.derive_field().unwrap().field, field, "with the sizes");
        assert!(g.derive_field().unwrap().derived.is_empty());
        g.defense_area_depth = None;
        g.defense_area_width = None;
        g.center_circle_radius = None;
        let derived = g.derive_field().unwrap();
        assert!(same(&derived.field, &field), "from the lines and arcs: {derived:?}");
        assert!(derived.derived.iter().any(|s| s.contains("field lines")), "{:?}", derived.derived);
        assert!(derived.derived.iter().any(|s| s.contains("field arcs")), "{:?}", derived.derived);
        // Only the side lines of one defense area, as some sources draw it.
        g.lines.retain(|l| l.shape == Some(S::RightFieldLeftPenaltyStretch));
        let derived = g.derive_field().unwrap();
        assert!(same(&derived.field, &field), "from one side line: {derived:?}");
    }
}

#[test]
fn markings_take_the_given_thickness_and_stay_on_the_field() {
    let field = FieldGeometry::division_a();
    let (lines, arcs) = field_markings(&field, 0.02);
    assert_eq!((lines.len(), arcs.len()), (12, 1));
    for l in &lines {
        assert_eq!(l.thickness, 0.02);
        for p in [l.p1, l.p2] {
            assert!(p.x.abs() <= 6.0 && p.y.abs() <= 4.5, "{l:?}");
        }
    }
    assert_eq!(arcs[0].radius, field.center_circle_radius());
}
