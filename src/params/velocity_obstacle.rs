//! The parameters of Approach 7, the velocity-obstacle planner.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Parameters of Approach 7, the velocity-obstacle planner (docs/MODEL.md, "Approach 7").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VoParams {
    /// Sensing range, m: an obstacle whose circle reaches inside it is considered (default:
    /// null, the extended circle R_ext).
    pub range_m: Option<f64>,
    /// Spacing of the candidate deviations, deg; the candidates run from
    /// -`avoidance_max_deg` to +`avoidance_max_deg` (default: 10, 19 directions).
    pub deviation_step_deg: f64,
    /// Number of candidate accelerations, evenly spaced over the robot's range (default: 5).
    pub accel_levels: u32,
}

impl Default for VoParams {
    fn default() -> Self {
        Self {
            range_m: None,
            deviation_step_deg: 10.0,
            accel_levels: 5,
        }
    }
}
