//! Foxglove's message types that navrec writes, field for field as the official JSON Schemas
//! (`schemas/foxglove/`) list them: every field is required there, so every field is here,
//! empty arrays included. Times are `{sec, nsec}`, enums integers, colours 0-1. Numbers are
//! rounded for display (positions to 0.1 mm, rotations to 1e-6): the exact values are on
//! navrec's own topics.

use serde::Serialize;

/// Rounds a length or position, m (0.1 mm).
pub fn metres(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}

/// Rounds a quaternion component (1e-6).
fn unit_part(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

/// `time`: simulated time since the start of the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Time {
    pub sec: u32,
    pub nsec: u32,
}

impl Time {
    /// The time of an MCAP log time in ns.
    pub fn from_ns(ns: u64) -> Self {
        Self {
            sec: u32::try_from(ns / 1_000_000_000).unwrap_or(u32::MAX),
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// `duration`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Duration {
    pub sec: i32,
    pub nsec: u32,
}

/// Zero: an entity that stays until it is replaced or deleted.
pub const FOREVER: Duration = Duration { sec: 0, nsec: 0 };

/// `foxglove.Vector3` and `foxglove.Point3`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Vector3 {
    /// A point of the plane at height `z`, rounded.
    pub fn at(x: f64, y: f64, z: f64) -> Self {
        Self {
            x: metres(x),
            y: metres(y),
            z,
        }
    }
}

/// `foxglove.Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl Quaternion {
    pub const IDENTITY: Self = Self {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    };

    /// A rotation by `yaw_rad` about +z (counter-clockwise from +x, as navrec's headings).
    pub fn yaw(yaw_rad: f64) -> Self {
        let h = 0.5 * yaw_rad;
        Self {
            x: 0.0,
            y: 0.0,
            z: unit_part(h.sin()),
            w: unit_part(h.cos()),
        }
    }
}

/// `foxglove.Pose`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pose {
    pub position: Vector3,
    pub orientation: Quaternion,
}

impl Pose {
    /// At `(x, y, z)` facing `yaw_rad`.
    pub fn planar(x: f64, y: f64, z: f64, yaw_rad: f64) -> Self {
        Self {
            position: Vector3::at(x, y, z),
            orientation: Quaternion::yaw(yaw_rad),
        }
    }

    /// At `(x, y, z)`, not rotated.
    pub fn at(x: f64, y: f64, z: f64) -> Self {
        Self {
            position: Vector3::at(x, y, z),
            orientation: Quaternion::IDENTITY,
        }
    }
}

/// `foxglove.Color`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Color {
    pub r: f64,
    pub g: f64,
    pub b: f64,
    pub a: f64,
}

/// `foxglove.KeyValuePair`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KeyValuePair {
    pub key: String,
    pub value: String,
}

/// `foxglove.ArrowPrimitive`: an arrow along +x of its pose.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ArrowPrimitive {
    pub pose: Pose,
    pub shaft_length: f64,
    pub shaft_diameter: f64,
    pub head_length: f64,
    pub head_diameter: f64,
    pub color: Color,
}

/// `foxglove.CylinderPrimitive`: centred on its pose, `size` its bounding box.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CylinderPrimitive {
    pub pose: Pose,
    pub size: Vector3,
    pub bottom_scale: f64,
    pub top_scale: f64,
    pub color: Color,
}

/// `foxglove.LineType`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineType {
    Strip = 0,
    Loop = 1,
}

impl Serialize for LineType {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_u8(*self as u8)
    }
}

/// `foxglove.LinePrimitive`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinePrimitive {
    #[serde(rename = "type")]
    pub line_type: LineType,
    pub pose: Pose,
    pub thickness: f64,
    pub scale_invariant: bool,
    pub points: Vec<Vector3>,
    pub color: Color,
    pub colors: Vec<Color>,
    pub indices: Vec<u32>,
}

/// `foxglove.TextPrimitive`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TextPrimitive {
    pub pose: Pose,
    pub billboard: bool,
    pub font_size: f64,
    pub scale_invariant: bool,
    pub color: Color,
    pub text: String,
}

/// A kind of primitive navrec never draws (cubes, spheres, triangle lists, models): always
/// an empty array.
pub type Unused = [(); 0];

/// `foxglove.SceneEntity`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneEntity {
    pub timestamp: Time,
    pub frame_id: &'static str,
    pub id: String,
    pub lifetime: Duration,
    pub frame_locked: bool,
    pub metadata: Vec<KeyValuePair>,
    pub arrows: Vec<ArrowPrimitive>,
    pub cubes: Unused,
    pub spheres: Unused,
    pub cylinders: Vec<CylinderPrimitive>,
    pub lines: Vec<LinePrimitive>,
    pub triangles: Unused,
    pub texts: Vec<TextPrimitive>,
    pub models: Unused,
}

impl SceneEntity {
    /// An entity without primitives that stays until replaced.
    pub fn new(id: impl Into<String>, frame_id: &'static str, timestamp: Time) -> Self {
        Self {
            timestamp,
            frame_id,
            id: id.into(),
            lifetime: FOREVER,
            frame_locked: false,
            metadata: Vec::new(),
            arrows: Vec::new(),
            cubes: [],
            spheres: [],
            cylinders: Vec::new(),
            lines: Vec::new(),
            triangles: [],
            texts: Vec::new(),
            models: [],
        }
    }

    /// Adds a metadata entry.
    pub fn with(mut self, key: &str, value: impl Into<String>) -> Self {
        self.metadata.push(KeyValuePair {
            key: key.to_string(),
            value: value.into(),
        });
        self
    }
}

/// `foxglove.SceneEntityDeletion` of type `MATCHING_ID` (0): removes the entity `id` if it
/// is older than `timestamp`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneEntityDeletion {
    pub timestamp: Time,
    #[serde(rename = "type")]
    pub deletion_type: u8,
    pub id: &'static str,
}

/// `foxglove.FrameTransform`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameTransform {
    pub timestamp: Time,
    pub parent_frame_id: &'static str,
    pub child_frame_id: &'static str,
    pub translation: Vector3,
    pub rotation: Quaternion,
}

/// `foxglove.FrameTransforms`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameTransforms {
    pub transforms: [FrameTransform; 1],
}

/// `foxglove.LogLevel`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogLevel {
    Info = 2,
    Warning = 3,
    Error = 4,
}

impl Serialize for LogLevel {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_u8(*self as u8)
    }
}

/// `foxglove.Log`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Log<'a> {
    pub timestamp: Time,
    pub level: LogLevel,
    pub message: &'a str,
    pub name: &'a str,
    pub file: &'a str,
    pub line: u32,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_split_nanoseconds() {
        assert_eq!(
            Time::from_ns(12_345_000_001),
            Time {
                sec: 12,
                nsec: 345_000_001
            }
        );
        let t = serde_json::to_string(&Time::from_ns(4_000_000_000)).unwrap();
        assert_eq!(t, r#"{"sec":4,"nsec":0}"#);
    }

    #[test]
    fn enums_are_integers_and_unused_primitives_empty_arrays() {
        let e = SceneEntity::new("x", "world", Time::from_ns(0));
        let v = serde_json::to_value(&e).unwrap();
        assert_eq!(v["cubes"], serde_json::json!([]));
        assert_eq!(v["models"], serde_json::json!([]));
        assert_eq!(serde_json::to_string(&LogLevel::Error).unwrap(), "4");
        assert_eq!(serde_json::to_string(&LineType::Loop).unwrap(), "1");
    }

    #[test]
    fn a_yaw_quaternion_turns_x_toward_the_heading() {
        let q = Quaternion::yaw(std::f64::consts::FRAC_PI_2);
        // (0, 0, sin 45, cos 45): +x maps to +y.
        let half = std::f64::consts::FRAC_1_SQRT_2;
        assert!((q.z - half).abs() < 1e-6 && (q.w - half).abs() < 1e-6);
        assert_eq!(metres(1.234_56), 1.2346);
    }

    #[test]
    fn poses_entities_and_levels_as_foxglove_reads_them() {
        // A time past u32 seconds saturates; the rest of a second is kept.
        assert_eq!(Time::from_ns(u64::MAX).sec, u32::MAX);
        assert_eq!(
            Time::from_ns(999_999_999),
            Time {
                sec: 0,
                nsec: 999_999_999
            }
        );
        // Positions to 0.1 mm, rotations to 1e-6, both rounded to the nearest.
        assert_eq!(metres(-0.123_46), -0.1235);
        assert_eq!(metres(2.0), 2.0);
        let p = Pose::planar(1.000_04, -2.000_06, 0.5, 0.1);
        assert_eq!(
            p.position,
            Vector3 {
                x: 1.0,
                y: -2.0001,
                z: 0.5
            }
        );
        // sin 0.05 = 0.04997917..., cos 0.05 = 0.99875026...
        assert_eq!(
            p.orientation,
            Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.049979,
                w: 0.99875
            }
        );
        let q = Pose::at(3.0, 4.0, 0.0);
        assert_eq!(q.orientation, Quaternion::IDENTITY);
        assert_eq!(q.position, Vector3::at(3.0, 4.0, 0.0));
        // A new entity stays until replaced, unlocked, with the metadata added in order.
        let e = SceneEntity::new("robot", "world", Time::from_ns(16_000_000_000))
            .with("role", "critical")
            .with("step", "3");
        assert_eq!(
            (e.id.as_str(), e.frame_id, e.timestamp.sec),
            ("robot", "world", 16)
        );
        assert_eq!(e.lifetime, FOREVER);
        assert_eq!((FOREVER.sec, FOREVER.nsec), (0, 0));
        assert!(!e.frame_locked);
        let kv: Vec<(&str, &str)> = e
            .metadata
            .iter()
            .map(|k| (k.key.as_str(), k.value.as_str()))
            .collect();
        assert_eq!(kv, [("role", "critical"), ("step", "3")]);
        let levels = [LogLevel::Info, LogLevel::Warning, LogLevel::Error]
            .map(|l| serde_json::to_string(&l).unwrap());
        assert_eq!(levels, ["2", "3", "4"]);
        assert_eq!(serde_json::to_string(&LineType::Strip).unwrap(), "0");
    }
}
