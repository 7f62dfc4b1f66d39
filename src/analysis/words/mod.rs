//! The words of the analyses, in one place: here the shared ones (distances and angles as
//! the manual FLC's terms, turns, step ranges, rule firings, event kinds); in `diff` and
//! `explain` the sentences of each report. The analyses compute; these modules phrase.

pub(crate) mod diff;
pub(crate) mod explain;

use crate::frame::{DecisionMsg, FiredRuleMsg, MembershipsMsg, StepKind, TermValue, VoTraceMsg};

/// A distance in the words of the manual FLC's terms (boundaries halfway between the term
/// peaks 0.1, 0.8, 1.5, 2.2 m).
pub fn distance_words(d_m: f64) -> &'static str {
    if d_m < 0.45 {
        "very near"
    } else if d_m < 1.15 {
        "near"
    } else if d_m < 1.85 {
        "far"
    } else {
        "very far"
    }
}

/// An angle (negative = left) in the words of the angle terms (boundaries halfway between
/// the peaks -70, -35, 0, 35, 70 deg).
pub fn angle_words(angle_deg: f64) -> &'static str {
    if angle_deg < -52.5 {
        "left"
    } else if angle_deg < -17.5 {
        "ahead-left"
    } else if angle_deg <= 17.5 {
        "ahead"
    } else if angle_deg <= 52.5 {
        "ahead-right"
    } else {
        "right"
    }
}

/// The obstacles that blocked the candidates cheaper than the chosen one, with how many each
/// blocked and its earliest time to conflict, in order of obstacle id.
pub fn vo_blockers(v: &VoTraceMsg) -> Vec<(u32, usize, f64)> {
    let mut out: Vec<(u32, usize, f64)> = Vec::new();
    for c in v.candidates.iter().take(v.chosen) {
        if let Some(k) = c.conflict {
            match out.iter_mut().find(|e| e.0 == k.obstacle) {
                Some(e) => {
                    e.1 += 1;
                    e.2 = e.2.min(k.time_to_conflict_s);
                }
                None => out.push((k.obstacle, 1, k.time_to_conflict_s)),
            }
        }
    }
    out.sort_by_key(|e| e.0);
    out
}

/// Approach 7's choice in words: `took 30 deg right at 0.200 m/s (cost 0.104 m/s) after 6
/// cheaper candidates were blocked (obstacle 3: 6, first conflict in 4.1 s)`.
pub fn vo_words(v: &VoTraceMsg) -> String {
    let Some(c) = v.candidates.get(v.chosen) else {
        return "weighed no candidate".into();
    };
    let mut s = format!(
        "took {} at {:.3} m/s (cost {:.3} m/s)",
        turn_words(c.deviation_deg),
        c.speed_mps,
        c.cost
    );
    if v.no_free_candidate {
        s.push_str(&format!(
            ", with no free candidate among {}: the latest conflict{}",
            v.candidate_count,
            c.conflict
                .map(|k| format!(
                    " (obstacle {} in {:.1} s)",
                    k.obstacle, k.time_to_conflict_s
                ))
                .unwrap_or_default()
        ));
        return s;
    }
    let rejected = v.chosen;
    if rejected > 0 {
        let blockers = vo_blockers(v);
        let other = rejected - blockers.iter().map(|e| e.1).sum::<usize>();
        let mut why: Vec<String> = blockers
            .iter()
            .map(|(o, n, t)| format!("obstacle {o}: {n}, first conflict in {t:.1} s"))
            .collect();
        if other > 0 {
            why.push(format!("{other} infeasible or leaving the field"));
        }
        s.push_str(&format!(
            " after {rejected} cheaper candidate{} {} blocked ({})",
            if rejected == 1 { "" } else { "s" },
            if rejected == 1 { "was" } else { "were" },
            why.join("; ")
        ));
    }
    s
}

/// `31 deg left`, `12 deg right`, `straight`.
pub fn turn_words(deg: f64) -> String {
    if deg.abs() < 0.5 {
        "straight".into()
    } else if deg < 0.0 {
        format!("{:.0} deg left", -deg)
    } else {
        format!("{:.0} deg right", deg)
    }
}

/// What the executed direction did to the heading: `kept its heading`, `turned 12 deg left
/// toward G` (deviation from the goal line about zero), or `turned 31 deg left` (the
/// deviation from the goal line).
pub fn heading_words(d: &DecisionMsg) -> String {
    // A deviation is taken clockwise (negative = left), so the turn is heading - final.
    let turn_deg = crate::math::wrap_pi(d.heading - d.final_heading).to_degrees();
    match (
        turn_words(turn_deg).as_str(),
        turn_words(d.final_deviation_deg),
    ) {
        ("straight", _) => "kept its heading".into(),
        (turn, dev) if dev == "straight" => format!("turned {turn} toward G"),
        (_, dev) => format!("turned {dev}"),
    }
}

/// The term with the largest membership, if any.
fn strongest(terms: &[TermValue]) -> Option<&str> {
    terms
        .iter()
        .filter(|t| t.value > 0.0)
        .max_by(|a, b| a.value.total_cmp(&b.value))
        .map(|t| t.term.as_str())
}

/// How the planner saw the critical obstacle: `very near and ahead` (from the recorded
/// memberships when there are some, else from the inputs).
pub fn situation_words(d: &DecisionMsg) -> Option<String> {
    let inputs = d.inputs?;
    let from_terms = d.memberships.as_ref().and_then(|m: &MembershipsMsg| {
        Some((
            term_words(strongest(&m.distance)?)?,
            term_words(strongest(&m.angle)?)?,
        ))
    });
    let (dw, aw) = from_terms.unwrap_or((
        distance_words(inputs.distance_m),
        angle_words(inputs.angle_deg),
    ));
    Some(format!("{dw} and {aw}"))
}

/// Words of a standard term label.
fn term_words(term: &str) -> Option<&'static str> {
    Some(match term {
        "VN" => "very near",
        "NR" => "near",
        "FR" => "far",
        "VF" => "very far",
        "LT" => "left",
        "AL" => "ahead-left",
        "AH" => "ahead",
        "AR" => "ahead-right",
        "RT" => "right",
        _ => return None,
    })
}

/// The strongest fired rule as `VN&AH->LT,H at 0.83`.
pub fn strongest_rule(rules: &[FiredRuleMsg]) -> Option<String> {
    rules
        .iter()
        .max_by(|a, b| a.strength.total_cmp(&b.strength))
        .map(|r| format!("{} at {:.2}", r.label, r.strength))
}

/// Every fired rule as `VN&LT->AH,H 0.14, VN&AL->AR,H 0.86`.
pub fn rules_list(rules: &[FiredRuleMsg]) -> String {
    rules
        .iter()
        .map(|r| format!("{} {:.3}", r.label, r.strength))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Whether the robot stood still for the step.
pub fn is_stall(k: StepKind) -> bool {
    matches!(
        k,
        StepKind::StallNoFreeDirection | StepKind::StallInfeasible
    )
}

/// `step 4` or `steps 2-6`.
pub fn step_range(first: u32, last: u32) -> String {
    if first == last {
        format!("step {first}")
    } else {
        format!("steps {first}-{last}")
    }
}

/// Consecutive runs of numbers, e.g. [2,3,4,7] -> [(2,4),(7,7)].
pub fn runs(values: &[u32]) -> Vec<(u32, u32)> {
    let mut out: Vec<(u32, u32)> = Vec::new();
    for &v in values {
        match out.last_mut() {
            Some((_, last)) if *last + 1 == v => *last = v,
            _ => out.push((v, v)),
        }
    }
    out
}

/// Ranges of corrections, e.g. [-90,-85,-80,0,5] with step 5 -> `-90..-80, 0..+5 deg`.
pub fn correction_ranges(mut degs: Vec<f64>, step_deg: f64) -> String {
    degs.sort_by(f64::total_cmp);
    degs.dedup();
    let mut out: Vec<(f64, f64)> = Vec::new();
    for d in degs {
        match out.last_mut() {
            Some((_, hi)) if (d - *hi - step_deg).abs() < 1e-6 => *hi = d,
            _ => out.push((d, d)),
        }
    }
    let parts: Vec<String> = out
        .iter()
        .map(|&(lo, hi)| {
            if lo == hi {
                format!("{lo:+.0}")
            } else {
                format!("{lo:+.0}..{hi:+.0}")
            }
        })
        .collect();
    format!("{} deg", parts.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_of_terms_and_ranges() {
        assert_eq!(distance_words(0.2), "very near");
        assert_eq!(distance_words(2.0), "very far");
        assert_eq!(angle_words(-40.0), "ahead-left");
        assert_eq!(angle_words(60.0), "right");
        assert_eq!(turn_words(-31.4), "31 deg left");
        assert_eq!(runs(&[2, 3, 4, 7]), vec![(2, 4), (7, 7)]);
        assert_eq!(
            correction_ranges(vec![5.0, -90.0, -85.0, -80.0, 0.0], 5.0),
            "-90..-80, +0..+5 deg"
        );
        assert_eq!(step_range(3, 3), "step 3");
    }
}
