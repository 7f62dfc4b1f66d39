//! The world's message: `/world/obstacles`, every obstacle at a decision point.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// One obstacle in `/world/obstacles`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ObstacleState {
    pub id: u32,
    pub x: f64,
    pub y: f64,
    pub vx: f64,
    pub vy: f64,
    pub radius: f64,
}

/// `/world/obstacles`: every obstacle at a decision point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ObstaclesMsg {
    pub step: u32,
    pub t: f64,
    pub obstacles: Vec<ObstacleState>,
}
