//! Small hand-built messages for the unit tests of the analyses (and of other views of a
//! recording).

use crate::frame::*;
use crate::robot::ConstraintCheck;

/// A moving step at `step` straight toward G (heading = goal bearing = 0), no obstacle.
pub fn decision(step: u32) -> DecisionMsg {
    DecisionMsg {
        step,
        t: 4.0 + 16.0 * f64::from(step),
        x: 1.0,
        y: 1.0,
        heading: 0.0,
        goal_bearing: 0.0,
        distance_to_goal_m: 10.0,
        candidates: Vec::new(),
        critical: None,
        inputs: None,
        memberships: None,
        fired_rules: Vec::new(),
        no_rule_fired: false,
        potential: None,
        velocity_obstacle: None,
        outputs: OutputsMsg {
            deviation_deg: 0.0,
            accel: 0.05,
        },
        source: DecisionSource::NoCriticalObstacle,
        avoidance: AvoidanceMsg {
            checked: Vec::new(),
            conflicts: Vec::new(),
            conflict_found: false,
            correction_deg: 0.0,
            correction_applied: false,
            no_free_direction: false,
            blocked: Vec::new(),
            min_clearance_m: None,
            scheme: None,
            verified: Vec::new(),
            verify_conflicts: Vec::new(),
            planned: None,
        },
        final_heading: 0.0,
        final_deviation_deg: 0.0,
        final_accel: 0.05,
        kind: StepKind::Move,
        cpu_time_ns: 0,
    }
}

/// A check (`ok` as an upper bound).
pub fn check(name: &str, value: f64, limit: f64) -> ConstraintCheck {
    ConstraintCheck {
        name: name.to_string().into(),
        value,
        limit,
        ok: value <= limit,
    }
}

/// The checks of one step.
pub fn constraints(step: u32, checks: Vec<ConstraintCheck>) -> ConstraintsMsg {
    ConstraintsMsg {
        step,
        t: 4.0 + 16.0 * f64::from(step),
        plan_rejected: false,
        checks,
    }
}

/// A run's summary: `outcome` after `travel_time_s`, `distance_to_goal_m` from G.
pub fn summary(outcome: Outcome, travel_time_s: f64, distance_to_goal_m: f64) -> SummaryMsg {
    SummaryMsg {
        outcome,
        travel_time_s,
        steps: 7,
        stalls: 2,
        deadlocks: 1,
        collisions: u32::from(outcome == Outcome::Collision),
        ignored_contacts: 0,
        collision: None,
        path_length_m: 13.5,
        final_x: 19.0,
        final_y: 18.0,
        distance_to_goal_m,
        cpu_time_ns_mean: 0.0,
        cpu_time_ns_max: 0,
    }
}

/// The default-behaviour run among `n` obstacles of scenario `seed`, on the default model.
pub fn setup(n: usize, seed: u64) -> crate::sim::RunSetup {
    let m = crate::params::ModelParams::default();
    let scenario = crate::world::Scenario::generate(n, seed, &m).expect("a scenario");
    crate::sim::RunSetup::builtin(
        crate::control::Approach::Default,
        scenario,
        crate::params::RobotParams::default(),
        m,
    )
    .expect("a setup")
}

/// The `/run/config` of [`setup`]'s run.
pub fn config(n: usize, seed: u64) -> RunConfig {
    setup(n, seed).config()
}

/// A recording of `decisions` of the default run among 4 obstacles of seed 1, timing out
/// 9.95 m from G, with `events` and `checks`.
pub fn recording(
    decisions: Vec<DecisionMsg>,
    events: Vec<EventMsg>,
    checks: Vec<ConstraintsMsg>,
) -> crate::record::Recording {
    crate::record::Recording {
        path: "run.mcap".into(),
        approach: crate::control::Approach::Default,
        config: config(4, 1),
        obstacles: Vec::new(),
        states: Vec::new(),
        decisions,
        constraints: checks,
        events,
        summary: summary(Outcome::Timeout, 324.0, 9.95),
        frames: Vec::new(),
        log_times: Vec::new(),
        attachments: Vec::new(),
        warnings: Vec::new(),
    }
}

/// An event of `kind` at `step`, its detail `KIND at STEP`.
pub fn event(kind: EventKind, step: u32, obstacle: Option<u32>) -> EventMsg {
    EventMsg {
        kind,
        step,
        t: 4.0 + 16.0 * f64::from(step),
        x: 1.0,
        y: 1.0,
        obstacle,
        detail: format!("{} at {step}", kind.name()),
    }
}
