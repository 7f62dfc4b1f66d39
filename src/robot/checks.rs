//! The kinematic and dynamic constraint checks of a planned step (docs/MODEL.md, Robot and
//! constraints): value, limit, whether it holds.

use std::borrow::Cow;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// One constraint check: its value against its limit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ConstraintCheck {
    /// Name, e.g. `steering_rate_dps`.
    // Borrowed for the simulator's own checks, so that planning a step allocates no names
    // (the doc line above is the schema's description: the recorded schema stays the same);
    // owned when read back.
    pub name: Cow<'static, str>,
    /// Value the plan reaches.
    pub value: f64,
    /// The limit (upper bound unless the name ends in `_min`).
    pub limit: f64,
    pub ok: bool,
}

impl ConstraintCheck {
    pub(crate) fn upper(name: &'static str, value: f64, limit: f64) -> Self {
        Self {
            name: Cow::Borrowed(name),
            value,
            limit,
            ok: value <= limit + 1e-9,
        }
    }
    pub(crate) fn lower(name: &'static str, value: f64, limit: f64) -> Self {
        Self {
            name: Cow::Borrowed(name),
            value,
            limit,
            ok: value >= limit - 1e-9,
        }
    }
}

/// Names of the kinematic/dynamic checks (all but the field check).
pub const FIELD_CHECK: &str = "field_clearance_m";
