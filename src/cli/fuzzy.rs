//! `navrec fuzzy`: one evaluation of the manual FLC with its full trace.

use anyhow::bail;

use super::{out, Exit};
use crate::control::{ManualFlc, Observation, PlannerOutput};
use crate::math::Vec2;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Distance input: surface gap to the critical obstacle, m.
    #[arg(long, short = 'd', allow_hyphen_values = true)]
    pub distance: f64,
    /// Angle input, deg (negative = left of the robot-goal line).
    #[arg(long, short = 'a', allow_hyphen_values = true)]
    pub angle: f64,
    /// Print as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> anyhow::Result<Exit> {
    check_inputs(&a)?;
    let obs = Observation {
        distance_m: a.distance,
        angle_deg: a.angle,
        robot: Vec2::zeros(),
        goal: Vec2::zeros(),
        obstacle: Vec2::zeros(),
        obstacle_radius: 0.0,
        robot_radius: 0.0,
    };
    let p = ManualFlc::manual().plan(&obs);
    if a.json {
        let v = serde_json::json!({
            "distance_m": a.distance,
            "angle_deg": a.angle,
            "memberships": p.memberships,
            "fired_rules": p.fired_rules,
            "deviation_deg": p.outputs.map(|o| o.0),
            "accel_mps2": p.outputs.map(|o| o.1),
            "no_rule_fired": p.outputs.is_none(),
        });
        out(&(serde_json::to_string_pretty(&v)? + "\n"))?;
    } else {
        out(&trace_text(&a, &p))?;
    }
    Ok(Exit::Ok)
}

/// Finite inputs, a distance that is not negative, an angle within -180..180 deg.
fn check_inputs(a: &Args) -> anyhow::Result<()> {
    if !a.distance.is_finite() || !a.angle.is_finite() {
        bail!("distance and angle must be finite numbers");
    }
    if a.distance < 0.0 {
        bail!(
            "distance {} m is negative; it is the surface gap to the obstacle",
            a.distance
        );
    }
    if a.angle.abs() > 180.0 {
        bail!("angle {} deg is outside -180..180", a.angle);
    }
    Ok(())
}

/// The trace as text: memberships, fired rules with their consequents, outputs.
fn trace_text(a: &Args, p: &PlannerOutput) -> String {
    let mut s = format!(
        "manual FLC at distance {} m, angle {} deg\n",
        a.distance, a.angle
    );
    if let Some(m) = &p.memberships {
        let fmt = |v: &[crate::frame::TermValue]| {
            v.iter()
                .map(|t| format!("{}={:.4}", t.term, t.value))
                .collect::<Vec<_>>()
                .join(" ")
        };
        s += &format!(
            "  distance memberships: {}\n  angle memberships:    {}\n",
            fmt(&m.distance),
            fmt(&m.angle)
        );
    }
    s += &format!("  fired rules: {}\n", p.fired_rules.len());
    for r in &p.fired_rules {
        let (da, dc) = r.deviation.map(|x| (x.area, x.centre)).unwrap_or_default();
        let (aa, ac) = r.accel.map(|x| (x.area, x.centre)).unwrap_or_default();
        s += &format!(
            "    {:<14} strength {:.4}  deviation area {:.4} centre {:+.1}  accel area {:.6} centre {:.3}\n",
            r.label, r.strength, da, dc, aa, ac
        );
    }
    match p.outputs {
        Some((d, acc)) => {
            s += &format!(
                "  deviation {d:.3} deg ({})\n  acceleration {acc:.5} m/s^2\n",
                if d < 0.0 {
                    "left"
                } else if d > 0.0 {
                    "right"
                } else {
                    "straight"
                }
            )
        }
        None => {
            s += "  no rule fired: the robot falls back to deviation 0 and maximum acceleration\n"
        }
    }
    s
}
