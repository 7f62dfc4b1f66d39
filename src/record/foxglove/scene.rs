//! The entities of `/foxglove/scene`, one function each: the field's boundary, S and G (at
//! t = 0), the robot (in the `robot` frame, following `/foxglove/tf`), and per decision the
//! obstacles coloured by their role, the sensing circle R_ext, the planned step's path and
//! the direction the avoidance rejected. Ids are stable (`obstacle/3`), so each update
//! replaces the entities of the last.

use super::msg::*;
use crate::frame::{ObstacleRole, ObstacleState, RunConfig};
use crate::math::bearing;
use crate::math::Vec2;

/// The fixed frame everything but the robot is drawn in, and the robot's frame.
pub const WORLD: &str = "world";
pub const ROBOT: &str = "robot";

/// Entity ids that are not obstacles.
pub mod ids {
    pub const FIELD: &str = "field";
    pub const START: &str = "start";
    pub const GOAL: &str = "goal";
    pub const ROBOT: &str = "robot";
    pub const SENSING: &str = "sensing";
    pub const PLAN: &str = "plan";
    pub const REJECTED: &str = "rejected";
}

/// The id of obstacle `id`'s entity.
pub fn obstacle_id(id: u32) -> String {
    format!("obstacle/{id}")
}

const fn rgba(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

const FIELD: Color = rgba(0.71, 0.71, 0.71, 1.0);
const START: Color = rgba(0.17, 0.63, 0.17, 1.0);
const GOAL: Color = rgba(1.0, 0.78, 0.0, 1.0);
const ROBOT_COLOR: Color = rgba(0.24, 0.47, 0.85, 1.0);
const OTHER: Color = rgba(0.62, 0.62, 0.62, 1.0);
const CRITICAL: Color = rgba(0.88, 0.13, 0.11, 1.0);
const CONFLICTING: Color = rgba(1.0, 0.62, 0.11, 1.0);
const SENSING_COLOR: Color = rgba(0.44, 0.66, 0.86, 0.6);
const PLAN_COLOR: Color = rgba(0.0, 0.69, 0.31, 1.0);
const REJECTED_COLOR: Color = rgba(0.88, 0.13, 0.11, 0.8);

/// Heights: cylinders stand on z = 0, lines lie just above it, arrows on the cylinders.
const CYLINDER_HEIGHT_M: f64 = 0.3;
const LINE_Z_M: f64 = 0.02;
const ARROW_Z_M: f64 = 0.32;
/// Length of the robot's heading arrow and of the rejected direction, m (as the Rerun
/// replay draws them).
const HEADING_ARROW_M: f64 = 0.8;
const DIRECTION_ARROW_M: f64 = 1.6;
/// Points on the sensing circle.
const CIRCLE_POINTS: usize = 32;

/// An arrow of total length `length_m` at `pose`.
fn arrow(pose: Pose, length_m: f64, shaft_diameter: f64, color: Color) -> ArrowPrimitive {
    let head = (0.3 * length_m).min(0.3);
    ArrowPrimitive {
        pose,
        shaft_length: metres(length_m - head),
        shaft_diameter,
        head_length: metres(head),
        head_diameter: 2.5 * shaft_diameter,
        color,
    }
}

/// A flat-topped cylinder of radius `r` standing at `(x, y)`.
fn cylinder(x: f64, y: f64, r: f64, height: f64, color: Color) -> CylinderPrimitive {
    CylinderPrimitive {
        pose: Pose::at(x, y, 0.5 * height),
        size: Vector3 {
            x: metres(2.0 * r),
            y: metres(2.0 * r),
            z: height,
        },
        bottom_scale: 1.0,
        top_scale: 1.0,
        color,
    }
}

fn line(
    line_type: LineType,
    pose: Pose,
    points: Vec<Vector3>,
    thickness: f64,
    color: Color,
) -> LinePrimitive {
    LinePrimitive {
        line_type,
        pose,
        thickness,
        scale_invariant: false,
        points,
        color,
        colors: Vec::new(),
        indices: Vec::new(),
    }
}

fn label(x: f64, y: f64, text: String, color: Color) -> TextPrimitive {
    TextPrimitive {
        pose: Pose::at(x, y, 2.0 * ARROW_Z_M),
        billboard: true,
        font_size: 14.0,
        scale_invariant: true,
        color,
        text,
    }
}

/// The field's boundary, S and G, stamped t = 0: drawn once and for good.
pub fn static_entities(c: &RunConfig) -> Vec<SceneEntity> {
    let t0 = Time::from_ns(0);
    let f = c.model.field_m;
    let corners = [(0.0, 0.0), (f, 0.0), (f, f), (0.0, f)]
        .map(|(x, y)| Vector3::at(x, y, LINE_Z_M))
        .to_vec();
    let mut field = SceneEntity::new(ids::FIELD, WORLD, t0);
    field.lines.push(line(
        LineType::Loop,
        Pose::at(0.0, 0.0, 0.0),
        corners,
        0.05,
        FIELD,
    ));
    let mut out = vec![field];
    for (id, at, text, color) in [
        (ids::START, c.model.start, "S", START),
        (ids::GOAL, c.model.goal, "G", GOAL),
    ] {
        let mut e = SceneEntity::new(id, WORLD, t0);
        e.cylinders.push(cylinder(at[0], at[1], 0.2, 0.02, color));
        e.texts.push(label(at[0], at[1], text.to_string(), color));
        out.push(e);
    }
    out
}

/// The robot, a cylinder of radius r_R with its heading arrow, at the origin of the `robot`
/// frame and locked to it: `/foxglove/tf` moves it.
pub fn robot(c: &RunConfig, t: Time) -> SceneEntity {
    let mut e = SceneEntity::new(ids::ROBOT, ROBOT, t);
    e.frame_locked = true;
    e.cylinders.push(cylinder(
        0.0,
        0.0,
        c.robot.radius_m,
        CYLINDER_HEIGHT_M,
        ROBOT_COLOR,
    ));
    e.arrows.push(arrow(
        Pose::at(0.0, 0.0, ARROW_Z_M),
        HEADING_ARROW_M,
        0.05,
        ROBOT_COLOR,
    ));
    e
}

/// Every obstacle as a decision saw it: a cylinder of its radius, coloured by its role, and
/// an arrow of its displacement over one step `dt_secs` at its velocity; its id and role
/// show when it is selected (no label: a text costs as much as the rest of the entity).
pub fn obstacles(
    obstacles: &[ObstacleState],
    role: impl Fn(u32) -> ObstacleRole,
    dt_secs: f64,
    t: Time,
) -> Vec<SceneEntity> {
    obstacles
        .iter()
        .map(|o| {
            let r = role(o.id);
            let color = match r {
                ObstacleRole::Critical => CRITICAL,
                ObstacleRole::Conflicting => CONFLICTING,
                ObstacleRole::Other => OTHER,
            };
            let mut e = SceneEntity::new(obstacle_id(o.id), WORLD, t);
            e.cylinders
                .push(cylinder(o.x, o.y, o.radius, CYLINDER_HEIGHT_M, color));
            let v = Vec2::new(o.vx, o.vy);
            let length = v.norm() * dt_secs;
            if length > 0.0 {
                let pose = Pose::planar(o.x, o.y, ARROW_Z_M, bearing(v));
                e.arrows.push(arrow(pose, length, 0.06, color));
            }
            e.with("role", r.name())
        })
        .collect()
}

/// The sensing circle of radius `r_ext` about the robot at a decision point.
pub fn sensing(at: Vec2, r_ext: f64, t: Time) -> SceneEntity {
    let points = (0..CIRCLE_POINTS)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / CIRCLE_POINTS as f64;
            Vector3::at(r_ext * a.cos(), r_ext * a.sin(), 0.0)
        })
        .collect();
    let mut e = SceneEntity::new(ids::SENSING, WORLD, t);
    let pose = Pose::at(at.x, at.y, LINE_Z_M);
    e.lines
        .push(line(LineType::Loop, pose, points, 0.03, SENSING_COLOR));
    e.with("r_ext_m", r_ext.to_string())
}

/// The planned step's path: a line strip through its segments.
pub fn plan(points: &[Vec2], t: Time) -> SceneEntity {
    let points = points
        .iter()
        .map(|p| Vector3::at(p.x, p.y, LINE_Z_M))
        .collect();
    let mut e = SceneEntity::new(ids::PLAN, WORLD, t);
    e.lines.push(line(
        LineType::Strip,
        Pose::at(0.0, 0.0, 0.0),
        points,
        0.05,
        PLAN_COLOR,
    ));
    e
}

/// The direction the avoidance rejected (the planner's), from the decision point, and the
/// correction it applied instead.
pub fn rejected(at: Vec2, heading_rad: f64, correction_deg: f64, t: Time) -> SceneEntity {
    let mut e = SceneEntity::new(ids::REJECTED, WORLD, t);
    let pose = Pose::planar(at.x, at.y, ARROW_Z_M, heading_rad);
    e.arrows
        .push(arrow(pose, DIRECTION_ARROW_M, 0.05, REJECTED_COLOR));
    e.with("correction_deg", format!("{correction_deg:+.1}"))
}
