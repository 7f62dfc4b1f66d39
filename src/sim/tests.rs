use super::*;
use crate::control::ManualFlc;
use crate::robot::Phase;
use crate::world::Obstacle;

fn setup(approach: Approach, scenario: Scenario) -> RunSetup {
    let controller = match approach {
        Approach::Flc => Controller::Flc(Box::new(ManualFlc::manual())),
        Approach::VelocityObstacle => {
            Controller::builtin(approach, &RobotParams::default(), &ModelParams::default()).unwrap()
        }
        _ => Controller::Default,
    };
    let mut s = RunSetup::new(approach, controller, scenario);
    s.cpu_timing = false;
    s
}

fn empty() -> Scenario {
    Scenario {
        case: 0,
        seed: None,
        obstacles: vec![],
    }
}

#[test]
fn straight_unobstructed_run_takes_135_28_s() {
    let mut frames = Vec::new();
    let r = run(
        &setup(Approach::Default, empty()),
        None,
        &mut frames,
        RunMode::Recorded,
    )
    .unwrap();
    assert_eq!(r.summary.outcome, Outcome::Reached);
    // Alignment 4 s + first step 16 s (2.8 m) + 22.656 m at 0.2 m/s + 2 s of braking.
    let expect = 4.0 + 16.0 + (25.4558441227 - 2.8) / 0.2 + 2.0;
    assert!(
        (r.summary.travel_time_s - expect).abs() < 1e-6,
        "{}",
        r.summary.travel_time_s
    );
    assert!(r.summary.distance_to_goal_m < 1e-6);
    assert!((r.summary.path_length_m - 25.4558441227).abs() < 1e-6);
}

#[test]
fn velocity_obstacle_without_obstacles_runs_the_straight_run() {
    let mut frames = Vec::new();
    let vo = run(
        &setup(Approach::VelocityObstacle, empty()),
        None,
        &mut frames,
        RunMode::Recorded,
    )
    .unwrap();
    let straight = run(
        &setup(Approach::Default, empty()),
        None,
        &mut Vec::new(),
        RunMode::Recorded,
    )
    .unwrap();
    assert_eq!(vo.summary.outcome, Outcome::Reached);
    assert_eq!(vo.summary.travel_time_s, straight.summary.travel_time_s);
    assert_eq!(vo.summary.path_length_m, straight.summary.path_length_m);
    // Consulted at every decision, it asks for the straight line at full speed.
    let decisions: Vec<&DecisionMsg> = frames
        .iter()
        .filter_map(|f| match f {
            Frame::Decision(d) => Some(d.as_ref()),
            _ => None,
        })
        .collect();
    assert!(!decisions.is_empty());
    for d in decisions {
        assert_eq!(d.source, DecisionSource::Planner);
        assert_eq!((d.outputs.deviation_deg, d.outputs.accel), (0.0, 0.05));
        assert!(d
            .velocity_obstacle
            .as_ref()
            .is_some_and(|t| t.chosen_cost == 0.0));
    }
}

#[test]
fn obstacle_parked_on_the_diagonal_forces_a_correction_or_stall() {
    // A slow obstacle drifting toward the robot on the S-G diagonal.
    let sc = Scenario {
        case: 1,
        seed: None,
        obstacles: vec![Obstacle {
            id: 0,
            x: 5.0,
            y: 5.0,
            vx: -0.05,
            vy: -0.05,
            radius: 0.6,
        }],
    };
    let mut frames = Vec::new();
    let r = run(
        &setup(Approach::Default, sc),
        None,
        &mut frames,
        RunMode::Recorded,
    )
    .unwrap();
    let decisions: Vec<&DecisionMsg> = frames
        .iter()
        .filter_map(|f| {
            if let Frame::Decision(d) = f {
                Some(d.as_ref())
            } else {
                None
            }
        })
        .collect();
    assert!(decisions.iter().any(|d| d.critical == Some(0)));
    assert!(decisions.iter().any(|d| d.avoidance.conflict_found));
    assert!(decisions
        .iter()
        .any(|d| d.avoidance.correction_applied || d.avoidance.no_free_direction));
    // Whatever happens next, a collision event is recorded exactly when the run ends in one
    // (it once asserted nothing when the run did not collide).
    let collision_events = frames
        .iter()
        .filter(|f| matches!(f, Frame::Event(e) if e.kind == EventKind::Collision))
        .count();
    assert_eq!(
        collision_events,
        usize::from(r.summary.outcome == Outcome::Collision),
        "{:?}",
        r.summary.outcome
    );
}

#[test]
fn runs_are_deterministic() {
    let m = ModelParams::default();
    let sc = Scenario::generate(12, 5, &m).unwrap();
    let mut a = Vec::new();
    let mut b = Vec::new();
    run(
        &setup(Approach::Flc, sc.clone()),
        None,
        &mut a,
        RunMode::Recorded,
    )
    .unwrap();
    run(&setup(Approach::Flc, sc), None, &mut b, RunMode::Recorded).unwrap();
    assert_eq!(a, b);
}

#[test]
fn recording_off_gives_the_same_outcome() {
    // Unrecorded runs skip traces, sentences and clearances nobody reads (training's fast
    // path); every decision and the summary must still be those of the recorded run.
    use crate::params::{AvoidanceMode, Prediction};
    for avoidance in AvoidanceMode::ALL {
        for prediction in [Prediction::Walls, Prediction::Straight] {
            for seed in 0..8 {
                let m = ModelParams::default();
                let sc = Scenario::generate(16, seed, &m).unwrap();
                for approach in [Approach::Default, Approach::Flc] {
                    let mut s = setup(approach, sc.clone());
                    s.model.avoidance = avoidance;
                    s.model.prediction = prediction;
                    let mut a = Vec::new();
                    let ra = run(&s, None, &mut a, RunMode::Recorded).unwrap();
                    let rb =
                        run(&s, None, &mut crate::frame::NullSink, RunMode::Unrecorded).unwrap();
                    assert_eq!(ra, rb, "{approach} {avoidance} {prediction} seed {seed}");
                }
            }
        }
    }
}

#[test]
fn recording_off_gives_the_same_outcome_under_every_open_rule() {
    use crate::params::{AccelRules, ConflictTest, DistanceInput, ACCEL_PRESETS};
    let rules: Vec<AccelRules> = ACCEL_PRESETS.iter().map(|p| p.1).collect();
    for seed in 0..4 {
        let sc = Scenario::generate(16, seed, &ModelParams::default()).unwrap();
        for conflict in [ConflictTest::Clearance, ConflictTest::SamePoint] {
            for distance_input in [DistanceInput::Gap, DistanceInput::Centre] {
                let accel_rules = rules[seed as usize % rules.len()];
                let model = ModelParams {
                    conflict,
                    distance_input,
                    accel_rules,
                    ..ModelParams::default()
                };
                let controller =
                    Controller::builtin(Approach::Flc, &RobotParams::default(), &model).unwrap();
                let mut s = RunSetup::new(Approach::Flc, controller, sc.clone());
                s.cpu_timing = false;
                s.model = model;
                let mut a = Vec::new();
                let ra = run(&s, None, &mut a, RunMode::Recorded).unwrap();
                let rb = run(&s, None, &mut crate::frame::NullSink, RunMode::Unrecorded).unwrap();
                assert_eq!(ra, rb, "{conflict} {distance_input} seed {seed}");
            }
        }
    }
}

#[test]
fn the_planned_step_is_recorded_with_every_conflict_of_the_uncorrected_direction() {
    // Under `single` the avoidance's own conflicts are the critical obstacle's only; the
    // recorded planned step lists every sensed obstacle's, so it holds those and more.
    let (mut more, mut decisions) = (0, 0);
    for seed in 0..6 {
        let sc = Scenario::generate(16, seed, &ModelParams::default()).unwrap();
        let mut frames = Vec::new();
        run(
            &setup(Approach::Default, sc),
            None,
            &mut frames,
            RunMode::Recorded,
        )
        .unwrap();
        for f in &frames {
            let Frame::Decision(d) = f else { continue };
            decisions += 1;
            let p = d.avoidance.planned.as_ref().expect("recorded");
            // At most a full step at a_max plus the braking distance of a final approach.
            assert!(
                p.length_m >= 0.0 && p.length_m <= 3.6 + 1e-9,
                "{}",
                p.length_m
            );
            for c in &d.avoidance.conflicts {
                assert!(
                    p.conflicts.contains(c),
                    "step {}: {c} not in {:?}",
                    d.step,
                    p.conflicts
                );
            }
            more += usize::from(p.conflicts.len() > d.avoidance.conflicts.len());
        }
    }
    assert!(decisions > 30 && more > 0, "{more} of {decisions}");
}

#[test]
fn no_correction_waits_where_single_corrects() {
    use crate::params::AvoidanceMode;
    // Find a recorded step where `single` applied a correction: under `none` the same
    // scenario's first such step is a wait instead.
    for seed in 0..20 {
        let sc = Scenario::generate(16, seed, &ModelParams::default()).unwrap();
        let mut frames = Vec::new();
        run(
            &setup(Approach::Default, sc.clone()),
            None,
            &mut frames,
            RunMode::Recorded,
        )
        .unwrap();
        let first = frames.iter().find_map(|f| match f {
            Frame::Decision(d) if d.avoidance.correction_applied => Some(d.step),
            _ => None,
        });
        let Some(step) = first else { continue };
        let mut s = setup(Approach::Default, sc);
        s.model.avoidance = AvoidanceMode::NoCorrection;
        let mut frames = Vec::new();
        run(&s, None, &mut frames, RunMode::Recorded).unwrap();
        let d = frames
            .iter()
            .find_map(|f| match f {
                Frame::Decision(d) if d.step == step => Some(d),
                _ => None,
            })
            .expect("the same step");
        assert!(!d.avoidance.correction_applied);
        assert_eq!(
            d.kind,
            crate::frame::StepKind::StallNoFreeDirection,
            "seed {seed}"
        );
        assert!(!d.avoidance.conflicts.is_empty());
        return;
    }
    panic!("no corrected step in 20 scenarios");
}

#[test]
fn no_undetected_collision_on_many_scenarios() {
    // Brute-force check at 10 ms of every recorded path against every obstacle.
    let m = ModelParams::default();
    for seed in 0..12 {
        let sc = Scenario::generate(16, seed, &m).unwrap();
        let mut s = setup(Approach::Default, sc);
        // Every contact ends the run, so that any contact before the end is undetected.
        s.model.contacts = crate::params::ContactPolicy::All;
        let traj = s.trajectory();
        let mut frames = Vec::new();
        let r = run(&s, Some(&traj), &mut frames, RunMode::Recorded).unwrap();
        let end = r
            .summary
            .collision
            .as_ref()
            .map(|c| c.t)
            .unwrap_or(r.summary.travel_time_s);
        let states: Vec<&RobotStateMsg> = frames
            .iter()
            .filter_map(|f| {
                if let Frame::RobotState(s) = f {
                    Some(s)
                } else {
                    None
                }
            })
            .collect();
        for w in states.windows(2) {
            let (a, b) = (w[0], w[1]);
            let seg = a.segment(b.t - a.t);
            let n = ((b.t - a.t) / 0.01).ceil() as usize;
            for k in 0..n {
                let t = a.t + (b.t - a.t) * k as f64 / n as f64;
                if t >= end - 1e-9 {
                    break;
                }
                let p = seg.at(t - a.t).0;
                for i in 0..traj.len() {
                    let gap = (p - traj.position(i, t)).norm() - traj.radius(i) - s.robot.radius_m;
                    assert!(
                        gap > -1e-3,
                        "seed {seed}: undetected contact with {i} at t = {t} (gap {gap})"
                    );
                }
            }
        }
    }
}

#[test]
fn paper_contact_policy_ignores_an_obstacle_hitting_a_stationary_robot() {
    // The head-on drifting obstacle of the test above: with every contact counted the
    // stalled robot is hit; under the paper's policy the contact is recorded and ignored.
    let sc = Scenario {
        case: 1,
        seed: None,
        obstacles: vec![Obstacle {
            id: 0,
            x: 5.0,
            y: 5.0,
            vx: -0.05,
            vy: -0.05,
            radius: 0.6,
        }],
    };
    let mut all = setup(Approach::Default, sc.clone());
    all.model.contacts = crate::params::ContactPolicy::All;
    let ra = run(&all, None, &mut crate::frame::NullSink, RunMode::Unrecorded).unwrap();
    let c = ra.summary.collision.expect("hit while stalled");
    assert!(!c.robot_moving);
    let mut paper = setup(Approach::Default, sc);
    paper.model.contacts = crate::params::ContactPolicy::Paper;
    let mut frames = Vec::new();
    let rp = run(&paper, None, &mut frames, RunMode::Recorded).unwrap();
    assert_ne!(rp.summary.outcome, Outcome::Collision);
    assert!(rp.summary.ignored_contacts >= 1);
    assert!(frames
        .iter()
        .any(|f| matches!(f, Frame::Event(e) if e.kind == EventKind::IgnoredContact)));
}

#[test]
fn the_robot_stops_at_g_within_a_millimetre() {
    // The final approach without a turn must stop at G, not a few cm beside it (the
    // heading residue below the turn threshold is absorbed).
    let m = ModelParams::default();
    let mut reached = 0;
    for seed in 0..24 {
        let sc = Scenario::generate(4, seed, &m).unwrap();
        for approach in [Approach::Default, Approach::Flc] {
            let r = run(
                &setup(approach, sc.clone()),
                None,
                &mut crate::frame::NullSink,
                RunMode::Unrecorded,
            )
            .unwrap();
            if r.summary.outcome == Outcome::Reached {
                reached += 1;
                assert!(
                    r.summary.distance_to_goal_m < 1e-3,
                    "{approach} seed {seed}: {} m from G",
                    r.summary.distance_to_goal_m
                );
            }
        }
    }
    assert!(reached > 20, "only {reached} runs reached G");
}

#[test]
fn after_a_collision_the_last_state_is_the_state_at_contact() {
    // The last /robot/state is the robot's state at the contact, not the step's start.
    let m = ModelParams::default();
    let mut checked = 0;
    for seed in 0..40 {
        let sc = Scenario::generate(16, seed, &m).unwrap();
        let mut s = setup(Approach::Default, sc);
        s.model.contacts = crate::params::ContactPolicy::All;
        let mut frames = Vec::new();
        let r = run(&s, None, &mut frames, RunMode::Recorded).unwrap();
        let Some(c) = r.summary.collision else {
            continue;
        };
        let states: Vec<&RobotStateMsg> = frames
            .iter()
            .filter_map(|f| match f {
                Frame::RobotState(s) => Some(s),
                _ => None,
            })
            .collect();
        let (last, before) = (states[states.len() - 1], states[states.len() - 2]);
        assert_eq!(last.phase, Phase::Stopped);
        assert_eq!((last.x, last.y, last.t), (c.x, c.y, c.t));
        // The segment that ran into the obstacle, evaluated at the contact.
        let seg = before.segment(c.t - before.t);
        let (_, heading, speed) = seg.at(c.t - before.t);
        assert!((last.theta - heading).abs() < 1e-9, "seed {seed}");
        assert!((last.speed - speed).abs() < 1e-9, "seed {seed}");
        checked += 1;
    }
    assert!(checked > 0, "no collision in 40 scenarios");
}

#[test]
fn a_no_free_direction_stall_records_its_plan_as_rejected() {
    // The checks of the plan a stall did not run are recorded with plan_rejected = true.
    let m = ModelParams::default();
    let mut stalls = 0;
    for seed in 0..30 {
        let sc = Scenario::generate(16, seed, &m).unwrap();
        let mut frames = Vec::new();
        run(
            &setup(Approach::Default, sc),
            None,
            &mut frames,
            RunMode::Recorded,
        )
        .unwrap();
        let mut kinds = std::collections::BTreeMap::new();
        for f in &frames {
            match f {
                Frame::Decision(d) => {
                    kinds.insert(d.step, d.kind);
                }
                Frame::Constraints(c)
                    if kinds.get(&c.step) == Some(&StepKind::StallNoFreeDirection) =>
                {
                    assert!(c.plan_rejected, "seed {seed} step {}", c.step);
                    stalls += 1;
                }
                _ => {}
            }
        }
    }
    assert!(stalls > 0, "no stall in 30 scenarios");
}

#[test]
fn tangent_corrects_a_constructed_crossing_once_and_passes_behind() {
    // One obstacle crossing the robot's first step (S = (1, 1) toward G = (19, 19) along the
    // diagonal) from its right to its left, perpendicular to it. Under `tangent` the first
    // step is corrected by one computed rotation (not a multiple of the search's 5 deg), the
    // robot passes behind the obstacle (on the side its motion leaves), clears it by the
    // margin, and never collides; under `single` the same crossing is searched.
    use crate::frame::Frame;
    use crate::params::AvoidanceMode;
    let dir = Vec2::new(-1.0, 1.0) / 2f64.sqrt();
    let v_o = dir * 0.12;
    let mut corrected = 0;
    let diag = Vec2::new(1.0, 1.0) / 2f64.sqrt();
    for k in 0..6 {
        let (along, off) = ([1.2, 1.6, 2.0][k % 3], [0.9, 1.2][k / 3]);
        let c = Vec2::new(1.0, 1.0) + diag * along - dir * off;
        let sc = fixtures::one_obstacle(c.x, c.y, v_o.x, v_o.y, 0.4);
        let mut s = setup(Approach::Default, sc.clone());
        s.model.avoidance = AvoidanceMode::Tangent;
        let mut frames = Vec::new();
        let summary = run(&s, None, &mut frames, RunMode::Recorded)
            .unwrap()
            .summary;
        assert_eq!(summary.collisions, 0, "k {k}: {summary:?}");
        let Some(d) = frames.iter().find_map(|f| match f {
            Frame::Decision(d) if d.avoidance.correction_applied => Some(d.clone()),
            _ => None,
        }) else {
            continue;
        };
        corrected += 1;
        let corr = d.avoidance.correction_deg;
        assert!(
            (corr / 5.0 - (corr / 5.0).round()).abs() > 1e-6,
            "k {k}: {corr} deg looks searched, not computed"
        );
        // The recorded blocked list: only the uncorrected direction (no other was tried).
        assert!(
            d.avoidance.blocked.iter().all(|b| b.correction_deg == 0.0),
            "k {k}: {:?}",
            d.avoidance.blocked
        );
        let clear = d.avoidance.min_clearance_m.expect("a clearance");
        assert!(
            clear >= s.model.avoidance_clearance_m - 1e-9,
            "k {k}: clearance {clear}"
        );
        // Behind: at the robot's closest approach over the step, it is on the side of the
        // obstacle that the obstacle's motion leaves.
        let traj = s.trajectory();
        let states: Vec<_> = frames
            .iter()
            .filter_map(|f| match f {
                Frame::RobotState(r) if r.t >= d.t => Some(r.clone()),
                _ => None,
            })
            .take(6)
            .collect();
        let (mut best, mut rel) = (f64::INFINITY, Vec2::zeros());
        for w in states.windows(2) {
            for i in 0..=400 {
                let t = w[0].t + (w[1].t - w[0].t) * i as f64 / 400.0;
                let f = i as f64 / 400.0;
                let p = Vec2::new(w[0].x, w[0].y) * (1.0 - f) + Vec2::new(w[1].x, w[1].y) * f;
                let o = traj.position(0, t);
                if (p - o).norm() < best {
                    best = (p - o).norm();
                    rel = p - o;
                }
            }
        }
        assert!(
            rel.dot(&v_o) < 0.0,
            "k {k}: the robot passed in front ({rel:?}, correction {corr})"
        );
        // The same crossing under `single` is corrected too (a searched multiple of 5 deg).
        let mut s1 = setup(Approach::Default, sc);
        s1.model.avoidance = AvoidanceMode::Single;
        let mut f1 = Vec::new();
        run(&s1, None, &mut f1, RunMode::Recorded).unwrap();
        let searched = f1.iter().find_map(|f| match f {
            Frame::Decision(d) if d.avoidance.correction_applied => {
                Some(d.avoidance.correction_deg)
            }
            _ => None,
        });
        if let Some(c1) = searched {
            assert!((c1 / 5.0 - (c1 / 5.0).round()).abs() < 1e-9, "{c1}");
        }
    }
    assert!(
        corrected >= 3,
        "only {corrected} of 6 crossings needed a correction"
    );
}
