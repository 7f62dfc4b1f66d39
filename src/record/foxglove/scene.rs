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

#[cfg(test)]
mod tests {
    use super::*;

    fn config() -> RunConfig {
        crate::analysis::fixtures::config(4, 1)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    /// An arrow's shaft and head add up to its length, its head is 30 % of it up to 0.3 m,
    /// and the head is 2.5 times the shaft's width.
    fn assert_arrow(a: &ArrowPrimitive, length: f64, shaft: f64) {
        let head = (0.3 * length).min(0.3);
        assert!(close(
            a.shaft_length + a.head_length,
            metres(length - head) + metres(head)
        ));
        assert!(close(a.head_length, metres(head)), "{a:?}");
        assert!(close(a.shaft_diameter, shaft) && close(a.head_diameter, 2.5 * shaft));
    }

    /// A cylinder of radius `r` and height `h` standing on z = 0 at `(x, y)`.
    fn assert_cylinder(c: &CylinderPrimitive, x: f64, y: f64, r: f64, h: f64) {
        let p = c.pose.position;
        assert!(close(p.x, metres(x)) && close(p.y, metres(y)), "{c:?}");
        assert!(close(p.z, metres(0.5 * h)), "stands on the ground: {c:?}");
        assert!(close(c.size.x, metres(2.0 * r)) && close(c.size.y, metres(2.0 * r)));
        assert!(close(c.size.z, h), "{c:?}");
    }

    #[test]
    fn arrows_are_their_length_long_with_a_head_of_30_percent_up_to_0_3_m() {
        let pose = Pose::at(0.0, 0.0, 0.0);
        for length in [0.2, 0.8, 1.6, 3.0] {
            let a = arrow(pose, length, 0.05, OTHER);
            assert_arrow(&a, length, 0.05);
        }
        // Long arrows keep a 0.3 m head: the shaft takes the rest.
        let a = arrow(pose, 3.0, 0.05, OTHER);
        assert!(close(a.shaft_length, 2.7) && close(a.head_length, 0.3));
        let a = arrow(pose, 0.5, 0.1, OTHER);
        assert!(close(a.shaft_length, 0.35) && close(a.head_length, 0.15));
        assert!(close(a.head_diameter, 0.25));
    }

    #[test]
    fn the_field_start_and_goal_are_drawn_where_the_model_puts_them() {
        let c = config();
        let e = static_entities(&c);
        let ids: Vec<&str> = e.iter().map(|e| e.id.as_str()).collect();
        assert_eq!(ids, [ids::FIELD, ids::START, ids::GOAL]);
        let f = c.model.field_m;
        let corners: Vec<(f64, f64)> = e[0].lines[0].points.iter().map(|p| (p.x, p.y)).collect();
        assert_eq!(corners, [(0.0, 0.0), (f, 0.0), (f, f), (0.0, f)]);
        assert_eq!(e[0].lines[0].line_type, LineType::Loop);
        for (e, at, text, color) in [
            (&e[1], c.model.start, "S", START),
            (&e[2], c.model.goal, "G", GOAL),
        ] {
            assert_eq!(e.timestamp, Time::from_ns(0));
            assert_cylinder(&e.cylinders[0], at[0], at[1], 0.2, 0.02);
            assert_eq!(e.cylinders[0].color, color);
            let t = &e.texts[0];
            assert_eq!((t.text.as_str(), t.color), (text, color));
            let p = t.pose.position;
            assert!(close(p.x, metres(at[0])) && close(p.y, metres(at[1])));
            assert!(
                close(p.z, 2.0 * ARROW_Z_M),
                "the label floats above the arrows"
            );
        }
    }

    #[test]
    fn the_robot_is_a_cylinder_of_its_radius_with_its_heading_arrow() {
        let c = config();
        let e = robot(&c, Time::from_ns(7));
        assert_eq!(
            (e.id.as_str(), e.frame_id, e.frame_locked),
            (ids::ROBOT, ROBOT, true)
        );
        assert_eq!(e.timestamp, Time::from_ns(7));
        assert_cylinder(
            &e.cylinders[0],
            0.0,
            0.0,
            c.robot.radius_m,
            CYLINDER_HEIGHT_M,
        );
        assert_arrow(&e.arrows[0], HEADING_ARROW_M, 0.05);
        assert_eq!(e.arrows[0].pose, Pose::at(0.0, 0.0, ARROW_Z_M));
        assert_eq!(e.arrows[0].color, ROBOT_COLOR);
    }

    #[test]
    fn each_obstacle_is_coloured_by_its_role_with_an_arrow_of_one_steps_travel() {
        let o = |id, vx, vy| ObstacleState {
            id,
            x: 3.0 + id as f64,
            y: 4.0,
            vx,
            vy,
            radius: 0.25 + 0.1 * id as f64,
        };
        let obs = [o(1, 0.3, 0.4), o(2, 0.0, -0.2), o(3, 0.0, 0.0)];
        let role = |id| match id {
            1 => ObstacleRole::Critical,
            2 => ObstacleRole::Conflicting,
            _ => ObstacleRole::Other,
        };
        let dt = 2.0;
        let e = obstacles(&obs, role, dt, Time::from_ns(5));
        assert_eq!(e.len(), 3);
        for ((e, o), (role, color)) in e.iter().zip(&obs).zip([
            ("critical", CRITICAL),
            ("conflicting", CONFLICTING),
            ("other", OTHER),
        ]) {
            assert_eq!(e.id, obstacle_id(o.id));
            assert_eq!(e.id, format!("obstacle/{}", o.id));
            assert_eq!(e.metadata[0].key, "role");
            assert_eq!(e.metadata[0].value, role);
            assert_eq!(e.cylinders[0].color, color, "{role}");
            assert_cylinder(&e.cylinders[0], o.x, o.y, o.radius, CYLINDER_HEIGHT_M);
            let length = o.vx.hypot(o.vy) * dt;
            if length == 0.0 {
                assert!(e.arrows.is_empty(), "a standing obstacle has no arrow");
                continue;
            }
            let a = &e.arrows[0];
            assert_eq!(a.color, color, "{role}");
            assert_arrow(a, length, 0.06);
            let want = Pose::planar(o.x, o.y, ARROW_Z_M, o.vy.atan2(o.vx));
            assert_eq!(a.pose, want);
        }
        // Obstacle 1 travels 0.5 m/s for 2 s: a 1 m arrow.
        let a = &e[0].arrows[0];
        assert!(close(a.shaft_length + a.head_length, 1.0));
    }

    #[test]
    fn the_sensing_circle_has_its_radius_about_the_decision_point() {
        let at = Vec2::new(5.0, 6.0);
        let e = sensing(at, 2.5, Time::from_ns(3));
        assert_eq!(e.metadata[0].value, "2.5");
        let l = &e.lines[0];
        assert_eq!(l.line_type, LineType::Loop);
        assert_eq!(l.pose.position, Vector3::at(5.0, 6.0, LINE_Z_M));
        assert_eq!(l.points.len(), CIRCLE_POINTS);
        for (k, p) in l.points.iter().enumerate() {
            let a = std::f64::consts::TAU * k as f64 / CIRCLE_POINTS as f64;
            assert!(close(p.x, metres(2.5 * a.cos())), "{k}: {p:?}");
            assert!(close(p.y, metres(2.5 * a.sin())), "{k}: {p:?}");
        }
        // A quarter of the way round is straight up.
        assert!(close(l.points[CIRCLE_POINTS / 4].y, 2.5));
    }

    #[test]
    fn the_plan_and_the_rejected_direction_are_drawn_from_their_points() {
        let pts = [Vec2::new(1.0, 2.0), Vec2::new(3.0, 2.5)];
        let p = plan(&pts, Time::from_ns(1));
        let l = &p.lines[0];
        assert_eq!(l.line_type, LineType::Strip);
        let xy: Vec<(f64, f64)> = l.points.iter().map(|p| (p.x, p.y)).collect();
        assert_eq!(xy, [(1.0, 2.0), (3.0, 2.5)]);
        assert_eq!(l.color, PLAN_COLOR);
        let r = rejected(Vec2::new(1.0, 2.0), 0.5, -12.34, Time::from_ns(1));
        assert_eq!(r.id, ids::REJECTED);
        assert_eq!(r.metadata[0].value, "-12.3");
        assert_eq!(r.arrows[0].pose, Pose::planar(1.0, 2.0, ARROW_Z_M, 0.5));
        assert_arrow(&r.arrows[0], DIRECTION_ARROW_M, 0.05);
        assert_eq!(r.arrows[0].color, REJECTED_COLOR);
    }
}
