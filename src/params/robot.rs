//! The robot's physical parameters and limits (paper section 4; docs/MODEL.md, Robot and
//! constraints).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Physical robot parameters and limits (paper section 4; docs/MODEL.md, Robot and constraints).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RobotParams {
    /// Mass in kg (default: 0.5).
    pub mass_kg: f64,
    /// Power of each motor in W (default: 4.55).
    pub motor_power_w: f64,
    /// Maximum motor speed in rpm (default: 7200).
    pub motor_max_rpm: f64,
    /// Wheel radius in m (default: 0.0215, a 43 mm wheel).
    pub wheel_radius_m: f64,
    /// Gear ratio (default: 7.5).
    pub gear_ratio: f64,
    /// Time step dT in s (default: 16).
    pub dt_secs: f64,
    /// Minimum radius of curvature in m (default: 0.063).
    pub rho_min_m: f64,
    /// Acceleration range in m/s^2 (default: 0.005..0.05).
    pub accel_min_mps2: f64,
    /// Maximum planned acceleration in m/s^2 (default: 0.05).
    pub accel_max_mps2: f64,
    /// Speed range in m/s (default: 0.007..1).
    pub speed_min_mps: f64,
    /// Maximum speed in m/s (default: 1).
    pub speed_max_mps: f64,
    /// Steering-rate limit in deg/s (default: 30).
    pub steer_rate_max_dps: f64,
    /// Gravity in m/s^2 (default: 9.81).
    pub gravity_mps2: f64,
    /// Sliding friction coefficient (default: 0.5, our choice).
    pub friction: f64,
    /// Bounding-circle radius in m (default: 0.0501, half the 63 x 78 mm diagonal).
    pub radius_m: f64,
}

impl Default for RobotParams {
    fn default() -> Self {
        Self {
            mass_kg: 0.5,
            motor_power_w: 4.55,
            motor_max_rpm: 7200.0,
            wheel_radius_m: 0.0215,
            gear_ratio: 7.5,
            dt_secs: 16.0,
            rho_min_m: 0.063,
            accel_min_mps2: 0.005,
            accel_max_mps2: 0.05,
            speed_min_mps: 0.007,
            speed_max_mps: 1.0,
            steer_rate_max_dps: 30.0,
            gravity_mps2: 9.81,
            friction: 0.5,
            radius_m: (0.063f64.hypot(0.078)) / 2.0,
        }
    }
}

impl RobotParams {
    /// Motor acceleration bound of Eq. 6, 60 P / (2 pi r GR M N_max) (0.0748 m/s^2).
    pub fn motor_accel_limit(&self) -> f64 {
        60.0 * self.motor_power_w
            / (std::f64::consts::TAU
                * self.wheel_radius_m
                * self.gear_ratio
                * self.mass_kg
                * self.motor_max_rpm)
    }

    /// Sliding bound mu_f g of Eq. 3.
    pub fn sliding_limit(&self) -> f64 {
        self.friction * self.gravity_mps2
    }

    /// Cruise speed of a step planned with acceleration `a`: v = a dT / 4.
    pub fn cruise_speed(&self, accel_mps2: f64) -> f64 {
        accel_mps2 * self.dt_secs / 4.0
    }
}
