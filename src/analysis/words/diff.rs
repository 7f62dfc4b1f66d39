//! The words of `diff`: each differing aspect of a step, the constraint checks matched by
//! name, what each run did at the first divergence, and the closing account of why one did
//! better.

use super::*;
use crate::analysis::compare::{brief, PathDiff};
use crate::analysis::diff::{Aspect, Consequences, DiffReport, RunFigures, StepDiff};
use crate::frame::*;
use crate::math::norm;
use crate::record::Recording;
use crate::robot::ConstraintCheck;

fn rules_words(d: &DecisionMsg) -> String {
    if d.fired_rules.is_empty() {
        if d.no_rule_fired {
            "no rule fired".into()
        } else {
            "no rules".into()
        }
    } else {
        rules_list(&d.fired_rules)
    }
}

fn opt_id(c: Option<u32>) -> String {
    c.map(|c| format!("obstacle {c}"))
        .unwrap_or_else(|| "none".into())
}

/// The difference of one aspect in words.
pub(crate) fn aspect_words(
    aspect: Aspect,
    a: &DecisionMsg,
    b: &DecisionMsg,
    path: &PathDiff,
) -> String {
    let vs = |f: fn(&DecisionMsg) -> String| format!("{} vs {}", f(a), f(b));
    match aspect {
        Aspect::Time => format!("t {:.3} s vs {:.3} s", a.t, b.t),
        Aspect::Position => format!(
            "robot at ({:.3}, {:.3}) heading {:.1} deg vs ({:.3}, {:.3}) heading {:.1} deg, {:.3} m apart",
            a.x,
            a.y,
            a.heading.to_degrees(),
            b.x,
            b.y,
            b.heading.to_degrees(),
            (a.x - b.x).hypot(a.y - b.y)
        ),
        Aspect::Critical => format!(
            "critical {} vs {}",
            opt_id(a.critical),
            opt_id(b.critical)
        ),
        Aspect::Inputs => vs(inputs_words),
        Aspect::FiredRules => vs(rules_words),
        Aspect::Outputs => format!(
            "deviation {:.2} deg, acceleration {:.4} ({}) vs deviation {:.2} deg, acceleration {:.4} ({})",
            a.outputs.deviation_deg, a.outputs.accel, a.source, b.outputs.deviation_deg, b.outputs.accel, b.source
        ),
        Aspect::Avoidance => vs(avoidance_words),
        Aspect::Final => format!(
            "{:?} at deviation {:.2} deg, acceleration {:.4} vs {:?} at deviation {:.2} deg, acceleration {:.4}",
            a.kind, a.final_deviation_deg, a.final_accel, b.kind, b.final_deviation_deg, b.final_accel
        ),
        Aspect::Memberships if a.memberships.is_none() || b.memberships.is_none() => format!(
            "memberships {} vs {}",
            if a.memberships.is_some() { "recorded" } else { "none" },
            if b.memberships.is_some() { "recorded" } else { "none" }
        ),
        Aspect::Potential => vs(forces_words),
        Aspect::VelocityObstacle => vs(|d| {
            d.velocity_obstacle
                .as_ref()
                .map(vo_words)
                .unwrap_or_else(|| "no velocity obstacles".into())
        }),
        Aspect::Candidates => candidates_words(a, b, path),
        // Both memberships recorded, and the aspects that have their own words elsewhere:
        // the first differing path and its two values.
        Aspect::Memberships | Aspect::Constraints | Aspect::Events | Aspect::Cpu => format!(
            "{}{} vs {}",
            match path.path.trim_start_matches('.') {
                "" => String::new(),
                p => format!("{p}: "),
            },
            brief(&path.a),
            brief(&path.b)
        ),
    }
}

/// A decision's planner inputs: `distance 1.234 m, angle -12.00 deg`.
fn inputs_words(d: &DecisionMsg) -> String {
    d.inputs
        .map(|i| {
            format!(
                "distance {:.3} m, angle {:.2} deg",
                i.distance_m, i.angle_deg
            )
        })
        .unwrap_or_else(|| "no inputs".into())
}

/// A decision's avoidance: `correction +15 deg, conflicts [3]`.
fn avoidance_words(d: &DecisionMsg) -> String {
    format!(
        "correction {:+.0} deg{}, conflicts {:?}",
        d.avoidance.correction_deg,
        if d.avoidance.no_free_direction {
            ", no free direction"
        } else {
            ""
        },
        d.avoidance.conflicts
    )
}

/// A decision's potential-field forces (their magnitudes).
fn forces_words(d: &DecisionMsg) -> String {
    d.potential
        .map(|p| {
            format!(
                "attractive {:.3}, repulsive {:.3}, total {:.3}",
                norm(p.attractive),
                norm(p.repulsive),
                norm(p.total)
            )
        })
        .unwrap_or_else(|| "no forces".into())
}

/// The first differing candidate (at `path`) of two decisions, named by its obstacle.
fn candidates_words(a: &DecisionMsg, b: &DecisionMsg, path: &PathDiff) -> String {
    let idx: Option<usize> = path
        .path
        .strip_prefix('[')
        .and_then(|r| r.split(']').next())
        .and_then(|i| i.parse().ok());
    match idx.and_then(|i| Some((a.candidates.get(i)?, b.candidates.get(i)?))) {
        Some((x, y)) => format!(
            "obstacle {}: {} (gap {:.3} m) vs {} (gap {:.3} m)",
            x.id,
            verdict(x),
            x.gap_m,
            verdict(y),
            y.gap_m
        ),
        None => format!(
            "{} candidates vs {}",
            a.candidates.len(),
            b.candidates.len()
        ),
    }
}

fn verdict(c: &CandidateMsg) -> String {
    match (c.accepted, c.reason) {
        (true, _) => "critical".into(),
        // A reason is a unit variant, written as its recorded name: this cannot fail.
        (false, Some(r)) => serde_json::to_value(r)
            .ok()
            .and_then(|v| v.as_str().map(String::from))
            .unwrap_or_default(),
        (false, None) => "candidate".into(),
    }
}

/// The checks of two steps matched by name: `name a vs b` for each that differs (a
/// violated one marked), then the checks only one run made, with their values.
pub(crate) fn constraint_changes(x: &ConstraintsMsg, y: &ConstraintsMsg, tol: f64) -> Vec<String> {
    let mark =
        |c: &ConstraintCheck| format!("{:.4}{}", c.value, if c.ok { "" } else { " (violated)" });
    fn find<'m>(m: &'m ConstraintsMsg, name: &str) -> Option<&'m ConstraintCheck> {
        m.checks.iter().find(|c| c.name == name)
    }
    let mut out: Vec<String> = x
        .checks
        .iter()
        .filter_map(|p| {
            let q = find(y, &p.name)?;
            (p.ok != q.ok || (p.value - q.value).abs() > tol)
                .then(|| format!("{} {} vs {}", p.name, mark(p), mark(q)))
        })
        .collect();
    let only = |m: &ConstraintsMsg, other: &ConstraintsMsg, side: &str| -> Option<String> {
        let names: Vec<String> = m
            .checks
            .iter()
            .filter(|c| find(other, &c.name).is_none())
            .map(|c| format!("{} {}", c.name, mark(c)))
            .collect();
        (!names.is_empty()).then(|| format!("only in {side}: {}", names.join(", ")))
    };
    out.extend(only(x, y, "A"));
    out.extend(only(y, x, "B"));
    out
}

/// The constraint checks of one step in A and B in words (`first`: the first differing
/// JSON path, named when no check differs by name).
pub(crate) fn constraints_words(
    ca: Option<&ConstraintsMsg>,
    cb: Option<&ConstraintsMsg>,
    first: &PathDiff,
    tol: f64,
) -> String {
    match (ca, cb) {
        (Some(x), Some(y)) => {
            let changed = constraint_changes(x, y, tol);
            if changed.is_empty() {
                format!(
                    "{}: {} vs {}",
                    first.path.trim_start_matches('.'),
                    brief(&first.a),
                    brief(&first.b)
                )
            } else {
                changed.join("; ")
            }
        }
        _ => "constraint checks recorded in only one".into(),
    }
}

/// The events of one step in A and B: `events ["stall"] vs []`.
pub(crate) fn events_words(ea: &[&EventMsg], eb: &[&EventMsg]) -> String {
    let kinds = |e: &[&EventMsg]| -> Vec<&str> { e.iter().map(|e| e.kind.name()).collect() };
    format!("events {:?} vs {:?}", kinds(ea), kinds(eb))
}

/// What a run did at a step, in words: `fired VN&AH->LT,H at 0.83, turned 31 deg left`.
pub(crate) fn action_words(r: &Recording, d: &DecisionMsg) -> String {
    let mut parts = Vec::new();
    if let Some(rule) = strongest_rule(&d.fired_rules) {
        parts.push(format!("fired {rule}"));
    } else if let Some(p) = &d.potential {
        parts.push(format!(
            "felt attraction {:.2} and repulsion {:.2} (total {:.2})",
            norm(p.attractive),
            norm(p.repulsive),
            norm(p.total)
        ));
    } else if let Some(v) = &d.velocity_obstacle {
        parts.push(format!("weighed {} candidates", v.candidates.len()));
    } else if d.source == crate::frame::DecisionSource::NoRuleFired {
        parts.push("fired no rule".into());
    }
    let a_max = r.config.robot.accel_max_mps2;
    let stall_run = |k: u32| -> u32 {
        let mut last = k;
        while r
            .decisions
            .iter()
            .any(|x| x.step == last + 1 && is_stall(x.kind))
        {
            last += 1;
        }
        last
    };
    if is_stall(d.kind) {
        if parts.is_empty() && (d.outputs.accel - a_max).abs() < 1e-9 {
            parts.push("kept maximum acceleration".into());
        }
        let what = if d.kind == StepKind::StallInfeasible {
            "had an infeasible plan"
        } else {
            "found no free direction"
        };
        parts.push(format!(
            "{what} and stalled for {}",
            step_range(d.step, stall_run(d.step))
        ));
    } else {
        if parts.is_empty() {
            if (d.outputs.accel - a_max).abs() < 1e-9 && d.outputs.deviation_deg.abs() < 1e-9 {
                parts.push("kept maximum acceleration and zero deviation".into());
            } else {
                parts.push(format!(
                    "planned deviation {:.1} deg at {:.4} m/s^2",
                    d.outputs.deviation_deg, d.outputs.accel
                ));
            }
        }
        if d.avoidance.correction_applied {
            parts.push(format!(
                "was corrected {} by the avoidance",
                turn_words(d.avoidance.correction_deg)
            ));
        }
        parts.push(format!(
            "{} at {:.3} m/s^2",
            heading_words(d),
            d.final_accel
        ));
    }
    parts.join(", ")
}

fn fate_words(f: &RunFigures, r: &Recording) -> String {
    match f.outcome {
        Outcome::Reached => format!("reached G in {:.1} s", f.travel_time_s),
        Outcome::Collision => format!(
            "collided with {} at {:.1} s",
            r.summary
                .collision
                .as_ref()
                .map(|c| format!("obstacle {}", c.obstacle))
                .unwrap_or_else(|| "an obstacle".into()),
            f.travel_time_s
        ),
        Outcome::Timeout => format!("timed out {:.2} m from G", f.distance_to_goal_m),
    }
}

/// A short account in words of where the runs parted and why one did better.
pub(crate) fn explanation(a: &Recording, b: &Recording, rep: &DiffReport) -> String {
    if rep.same {
        return format!(
            "the recordings are the same within {} (CPU times {})",
            rep.tolerance, "ignored"
        );
    }
    let (na, nb) = if a.config.approach != b.config.approach {
        (a.config.approach.clone(), b.config.approach.clone())
    } else {
        ("A".to_string(), "B".to_string())
    };
    let mut s = match &rep.first_divergence {
        Some(first) => divergence_words(a, b, first, (&na, &nb)),
        None if !rep.only_in_a.is_empty() || !rep.only_in_b.is_empty() => format!(
            "every common step agrees, but {} has more steps",
            if rep.only_in_a.is_empty() { &nb } else { &na }
        ),
        None => {
            let t: Vec<&str> = rep
                .topics
                .iter()
                .filter(|t| t.differing > 0)
                .map(|t| t.topic.as_str())
                .collect();
            format!("the decisions agree; messages differ on {}", t.join(", "))
        }
    };
    let c = &rep.consequences;
    s += &format!(
        ". In the end {na} {} and {nb} {}",
        fate_words(&c.a, a),
        fate_words(&c.b, b)
    );
    s + &better_words(c, (&na, &nb))
}

/// What each run (named `na`, `nb`) saw and did at the first divergence.
fn divergence_words(
    a: &Recording,
    b: &Recording,
    first: &StepDiff,
    (na, nb): (&str, &str),
) -> String {
    let k = first.step;
    let da = a.decisions.iter().find(|d| d.step == k);
    let db = b.decisions.iter().find(|d| d.step == k);
    let (Some(da), Some(db)) = (da, db) else {
        return String::new();
    };
    let seen = |d: &DecisionMsg| match d.critical {
        Some(c) => format!("obstacle {c} {}", situation_words(d).unwrap_or_default()),
        None => "no critical obstacle".into(),
    };
    let (sa, sb) = (seen(da), seen(db));
    let mut s = if sa == sb {
        format!("at step {k} both saw {sa}; ")
    } else {
        format!("at step {k} {na} saw {sa} and {nb} saw {sb}; ")
    };
    let what: Vec<&str> = first.fields.iter().map(|f| f.field.name()).collect();
    s += &format!(
        "{na} {}; {nb} {} (differing: {})",
        action_words(a, da),
        action_words(b, db),
        what.join(", ")
    );
    s
}

/// Which run (named `na`, `nb`) did better and by how much: `; A did better by ...`.
fn better_words(c: &Consequences, (na, nb): (&str, &str)) -> String {
    let Some(w) = c.better.as_deref() else {
        return "; neither did better".into();
    };
    let (win, lose, fw, fl) = if w == "a" {
        (na, nb, &c.a, &c.b)
    } else {
        (nb, na, &c.b, &c.a)
    };
    let mut s = format!("; {win} did better");
    if fw.outcome == Outcome::Reached && fl.outcome == Outcome::Reached {
        s += &format!(
            " by {:.1} s ({} stalls vs {}, path {:.2} m vs {:.2} m)",
            fl.travel_time_s - fw.travel_time_s,
            fw.stalls,
            fl.stalls,
            fw.path_length_m,
            fl.path_length_m
        );
    } else {
        s += &format!(" ({lose}: {})", fl.outcome);
    }
    s
}
