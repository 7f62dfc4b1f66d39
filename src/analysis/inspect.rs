//! `inspect`: what a recording holds, as text or JSON: its configuration (approach, scenario,
//! world, model, knowledge base), its outcome and its events.

use std::path::Path;

use crate::record::Recording;

/// The recording `r` read from `path` as JSON.
pub fn json(path: &Path, r: &Recording) -> serde_json::Value {
    let c = &r.config;
    let s = &r.summary;
    serde_json::json!({
        "file": path,
        "format_version": c.format_version,
        "navrec_version": c.navrec_version,
        "approach": c.approach,
        "approach_number": c.approach_number,
        "kb_id": c.kb_id,
        "kb_digest": c.kb_digest,
        "seed": c.seed,
        "obstacles": c.obstacles,
        "avoidance": c.avoidance,
        "prediction": c.model.prediction,
        "contacts": c.contacts,
        "accel_anchor": c.model.accel_anchor,
        "accel_rules": c.model.accel_rules,
        "conflict": c.model.conflict,
        "same_point_tolerance_s": c.model.same_point_tolerance_s,
        "distance_input": c.model.distance_input,
        "world": c.model.world,
        "kb_fitness": c.kb_fitness,
        "kb_mismatch": c.kb_mismatch,
        "messages": r.frames.len(),
        "summary": s,
        "events": r.events,
    })
}

/// The recording `r` read from `path` as text: its configuration, outcome and events.
pub fn render(path: &Path, r: &Recording) -> String {
    config_text(path, r) + &outcome_text(r)
}

/// The open rules (docs/MODEL.md, Open rules as options) that differ from their defaults,
/// or None.
fn open_rules_text(m: &crate::params::ModelParams) -> Option<String> {
    use crate::params::{ConflictTest, DistanceInput};
    let mut parts = Vec::new();
    if !m.accel_rules.is_ours() {
        let table = m.accel_rules.preset_name().map_or_else(
            || {
                let rows: Vec<String> = (0..4).map(|d| m.accel_rules.row_text(d)).collect();
                rows.join(" / ")
            },
            str::to_string,
        );
        parts.push(format!("acceleration rules {table}"));
    }
    if m.conflict != ConflictTest::Clearance {
        parts.push(format!(
            "conflict {} (tolerance {} s)",
            m.conflict, m.same_point_tolerance_s
        ));
    }
    if m.distance_input != DistanceInput::Gap {
        parts.push(format!("distance input {}", m.distance_input));
    }
    (!parts.is_empty()).then(|| parts.join(", "))
}

/// The file, the run's configuration, its world and knowledge base.
fn config_text(path: &Path, r: &Recording) -> String {
    let c = &r.config;
    let mut t = format!("{}\n", path.display());
    t += &format!(
        "  approach {} (A{}), N = {}, seed {}, avoidance {}, prediction {}, contacts {}, format v{}, navrec {}\n",
        c.approach,
        c.approach_number,
        c.obstacles,
        c.seed
            .map(|s| s.to_string())
            .unwrap_or_else(|| "custom".into()),
        c.avoidance,
        c.model.prediction,
        c.contacts,
        c.format_version,
        c.navrec_version
    );
    if let Some(open) = open_rules_text(&c.model) {
        t += &format!("  open rules: {open}\n");
    }
    let w = &c.model.world;
    t += &format!(
        "  world: obstacle radius {} m, speed {} m/s, gap {} m, endpoint clearance {} m{}\n",
        crate::params::WorldParams::range_text(w.obstacle_radius_m),
        crate::params::WorldParams::range_text(w.obstacle_speed_mps),
        w.obstacle_gap_m,
        w.endpoint_clearance_m,
        if c.format_version < 3 {
            " (not recorded before format v3: the default world, in which every such recording was made)"
        } else {
            ""
        }
    );
    if c.format_version < 2 {
        t += &format!(
            "  recorded by format v{}: revision 1's model (options not recorded then are shown at their revision-1 values)\n",
            c.format_version
        );
    }
    if !c.kb_mismatch.is_empty() {
        t += &format!(
            "  warning: run under other options than its knowledge base's training: {}\n",
            c.kb_mismatch.join("; ")
        );
    }
    if let Some(id) = &c.kb_id {
        t += &format!(
            "  knowledge base {id} ({}), fitness {}\n",
            c.kb_digest.as_deref().unwrap_or("?"),
            c.kb_fitness.as_deref().unwrap_or("eq20 (revision 1)")
        );
    }
    t
}

/// The outcome, the message count and CPU times, the events.
fn outcome_text(r: &Recording) -> String {
    let s = &r.summary;
    let mut t = String::new();
    t += &format!(
        "  outcome {} after {:.3} s, {} steps, {} stalls, {} deadlocks, {} collisions, path {:.3} m, {:.3} m from G\n",
        s.outcome, s.travel_time_s, s.steps, s.stalls, s.deadlocks, s.collisions, s.path_length_m, s.distance_to_goal_m
    );
    t += &format!(
        "  {} messages, CPU per decision mean {:.1} us, max {:.1} us\n",
        r.frames.len(),
        s.cpu_time_ns_mean / 1e3,
        s.cpu_time_ns_max as f64 / 1e3
    );
    t += &format!("  events ({}):\n", r.events.len());
    for e in &r.events {
        t += &format!(
            "    step {:>2} t={:>8.3}s {:<20} {}\n",
            e.step,
            e.t,
            format!("{:?}", e.kind),
            e.detail
        );
    }
    t
}
