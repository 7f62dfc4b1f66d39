use super::*;
use crate::control::Approach;
use crate::math::apply_deviation;
use crate::params::ModelParams;
use crate::record::McapSink;
use crate::world::Scenario;

fn record(dir: &Path, approach: Approach, n: usize, seed: u64, name: &str) -> Recording {
    let model = ModelParams::default();
    let scenario = Scenario::generate(n, seed, &model).expect("scenario");
    let mut setup = crate::sim::RunSetup::builtin(
        approach,
        scenario,
        crate::params::RobotParams::default(),
        model,
    )
    .expect("setup");
    setup.cpu_timing = false;
    let path = dir.join(name);
    let mut sink = McapSink::create(&path).expect("sink");
    crate::sim::run(&setup, None, &mut sink, crate::sim::RunMode::Recorded).expect("run");
    sink.finish().expect("finish");
    Recording::read(&path).expect("read back")
}

fn memory_replay(recs: &[Recording]) -> (ReplayStats, Vec<rerun::log::Chunk>) {
    let (rec, storage) = rerun::RecordingStreamBuilder::new("test")
        .memory()
        .expect("memory stream");
    let stats = log_recordings(&rec, recs).expect("log");
    rec.flush_blocking().expect("flush");
    let msgs = storage.take();
    (stats, rrd::recording_chunks(&msgs).expect("chunks"))
}

#[test]
fn roots_group_runs_by_scenario_then_approach_or_stem() {
    let dir = tempfile::tempdir().expect("tempdir");
    let a = record(dir.path(), Approach::Flc, 4, 1_000_000, "a.mcap");
    let b = record(dir.path(), Approach::Default, 4, 1_000_000, "b.mcap");
    let c = record(dir.path(), Approach::Flc, 4, 1_000_001, "c-1.mcap");
    let d = record(dir.path(), Approach::Flc, 8, 1_000_000, "d.mcap");
    assert_eq!(
        roots(&[a.clone(), b.clone()]),
        ["/n4/s1000000/flc", "/n4/s1000000/default"]
    );
    // Different scenarios: one group each, the approach names the run.
    assert_eq!(
        roots(&[a.clone(), c.clone(), d.clone()]),
        ["/n4/s1000000/flc", "/n4/s1000001/flc", "/n8/s1000000/flc"]
    );
    // The same approach twice on one scenario: the file stems, numbered if they repeat.
    let mut a2 = a.clone();
    a2.path = dir.path().join("again.mcap");
    assert_eq!(
        roots(&[a.clone(), a2]),
        ["/n4/s1000000/a", "/n4/s1000000/again"]
    );
    assert_eq!(
        roots(&[a.clone(), a.clone()]),
        ["/n4/s1000000/a_1", "/n4/s1000000/a_2"]
    );
    assert_eq!(roots(&[]), Vec::<String>::new());
    let tree = Tree::of(&[a.clone(), c.clone(), b.clone()]);
    assert_eq!(
        tree.scenarios,
        [
            ScenarioGroup {
                path: "/n4/s1000000".into(),
                runs: vec![0, 2]
            },
            ScenarioGroup {
                path: "/n4/s1000001".into(),
                runs: vec![1]
            }
        ]
    );
    assert_eq!(Tree::approaches(&[a, b, c]), 2);
}

#[test]
fn every_decision_becomes_one_row_per_step_entity() {
    let dir = tempfile::tempdir().expect("tempdir");
    let r = record(dir.path(), Approach::Flc, 16, 1_000_001, "flc.mcap");
    let n = r.decisions.len();
    assert!(n >= 3, "only {n} decisions");
    let (stats, chunks) = memory_replay(std::slice::from_ref(&r));
    assert_eq!(stats.messages, r.frames.len());
    assert_eq!((stats.files, stats.scenarios, stats.approaches), (1, 1, 1));
    let rows = rrd::entity_rows(&chunks);
    let root = "/n16/s1000001/flc";
    // Once per decision.
    for e in [
        "/n16/s1000001/world/obstacles",
        "/n16/s1000001/world/obstacles/velocity",
        "/n16/s1000001/flc/plots/outputs/deviation_deg",
        "/n16/s1000001/flc/plots/outputs/accel_mps2",
        "/n16/s1000001/flc/decision",
    ] {
        let got = rows.get(e).map(|r| r.timelines.get(STEP).copied());
        assert_eq!(got, Some(Some(n)), "{e}: rows on step");
        let got = rows.get(e).and_then(|r| r.timelines.get(SIM_TIME).copied());
        assert_eq!(got, Some(n), "{e}: rows on sim_time");
    }
    // Once per decision and once at the end, where they are cleared.
    for e in [
        "scene/search",
        "scene/search/cone",
        "scene/arrows",
        "scene/robot/path",
    ] {
        let e = format!("{root}/{e}");
        let got = rows.get(&e).and_then(|r| r.timelines.get(STEP).copied());
        assert_eq!(got, Some(n + 1), "{e}: rows on step");
    }
    // The robot: every decision plus the end on `step`; dense samples on `sim_time`.
    let robot = &rows[&format!("{root}/scene/robot")];
    assert_eq!(robot.timelines.get(STEP), Some(&(n + 1)));
    assert!(robot.timelines[SIM_TIME] > 5 * n, "{robot:?}");
    for e in ["field", "start", "goal"] {
        assert_eq!(
            rows[&format!("/n16/s1000001/world/{e}")].static_rows,
            1,
            "{e}"
        );
    }
    // No wall-clock timelines.
    assert!(rows
        .values()
        .all(|r| r.timelines.keys().all(|t| t == STEP || t == SIM_TIME)));
    // Every check with a ratio in one entity: a row per step with checks.
    let e = format!("{root}/plots/constraints");
    assert_eq!(
        rows[&e].timelines.get(STEP),
        Some(&r.constraints.len()),
        "{e}"
    );
    assert!(!plotted_checks(&r).contains(&crate::robot::FIELD_CHECK.to_string()));
}

#[test]
fn lower_bound_checks_are_the_ones_violated_from_below() {
    // Every recorded violation of a LOWER_BOUNDS check lies below its limit, and of any
    // other check above it: the ratio's direction matches how `robot` checks.
    let mut seen = (0, 0);
    for f in std::fs::read_dir("recordings/golden").expect("goldens") {
        let p = f.expect("entry").path();
        if p.extension().is_none_or(|e| e != "mcap") {
            continue;
        }
        let r = Recording::read(&p).expect("golden");
        for k in r
            .constraints
            .iter()
            .flat_map(|c| &c.checks)
            .filter(|k| !k.ok)
        {
            if LOWER_BOUNDS.contains(&k.name.as_ref()) {
                assert!(k.value < k.limit, "{}: {k:?}", p.display());
                seen.0 += 1;
            } else {
                assert!(k.value > k.limit, "{}: {k:?}", p.display());
                seen.1 += 1;
            }
            assert!(limit_ratio(k).is_none_or(|x| x > 1.0), "{k:?}");
        }
    }
    assert!(
        seen.0 > 0,
        "no violated lower bound in the goldens: {seen:?}"
    );
}

#[test]
fn limit_ratio_is_one_at_the_limit_and_above_one_when_violated() {
    let check = |name: &str, value: f64, limit: f64| crate::robot::ConstraintCheck {
        name: name.to_string().into(),
        value,
        limit,
        ok: true,
    };
    assert_eq!(
        limit_ratio(&check("steering_rate_dps", 15.0, 30.0)),
        Some(0.5)
    );
    assert_eq!(limit_ratio(&check("sliding_mps2", 0.2, 0.1)), Some(2.0));
    assert_eq!(limit_ratio(&check("turn_speed_mps", 0.02, 0.01)), Some(0.5));
    assert_eq!(
        limit_ratio(&check("accel_min_mps2", 0.005, 0.01)),
        Some(2.0)
    );
    assert_eq!(limit_ratio(&check("field_clearance_m", 1.0, 0.0)), None);
    assert_eq!(limit_ratio(&check("turn_speed_mps", 0.0, 0.01)), None);
}

#[test]
fn path_follows_the_recorded_states() {
    let dir = tempfile::tempdir().expect("tempdir");
    let r = record(dir.path(), Approach::Flc, 16, 1_000_001, "flc.mcap");
    let run = Run::new(&r, "/n16/s1000001/flc".into(), 0);
    // Every recorded phase boundary before the end is a sample of the path, exactly.
    for s in r.states.iter().filter(|s| s.t < r.summary.travel_time_s) {
        let hit = run
            .samples
            .iter()
            .any(|p| (p.t - s.t).abs() < 1e-9 && (p.pos - Vec2::new(s.x, s.y)).norm() < 1e-9);
        assert!(hit, "state at t={} not on the sampled path", s.t);
    }
    let last = run.samples.last().expect("samples");
    assert!((last.pos - Vec2::new(r.summary.final_x, r.summary.final_y)).norm() < 1e-6);
    // Decision poses agree with the reconstructed motion.
    for d in &r.decisions {
        let p = motion::pose_at(&run.segments, d.t).expect("pose");
        assert!(
            (p.pos - Vec2::new(d.x, d.y)).norm() < 1e-6,
            "step {}",
            d.step
        );
    }
}

use crate::math::Vec2;

#[test]
fn planned_arrow_uses_the_controller_sign_convention() {
    // With no correction, a moving step ends on the planned direction: the arrow drawn from
    // the outputs must point where the robot went.
    let dir = tempfile::tempdir().expect("tempdir");
    let r = record(dir.path(), Approach::Flc, 16, 1_000_001, "flc.mcap");
    let mut checked = 0;
    for d in r
        .decisions
        .iter()
        .filter(|d| !d.avoidance.correction_applied && d.kind == crate::frame::StepKind::Move)
    {
        let planned = apply_deviation(d.goal_bearing, d.outputs.deviation_deg);
        let diff = crate::math::wrap_pi(planned - d.final_heading).abs();
        assert!(
            diff < 1e-6,
            "step {}: planned {planned} final {}",
            d.step,
            d.final_heading
        );
        checked += 1;
    }
    assert!(checked > 0);
}

#[test]
fn decision_text_lists_the_velocity_obstacle_candidates() {
    let dir = tempfile::tempdir().expect("tempdir");
    let r = record(
        dir.path(),
        Approach::VelocityObstacle,
        16,
        1_000_001,
        "vo.mcap",
    );
    let run = Run::new(&r, "/n16/s1000001/velocity-obstacle".into(), 0);
    let d = r
        .decisions
        .iter()
        .find(|d| d.velocity_obstacle.as_ref().is_some_and(|v| v.chosen > 0))
        .expect("a decision that rejected a cheaper candidate");
    let v = d.velocity_obstacle.as_ref().expect("trace");
    let text = decision_markdown(&run, d, None);
    let chosen = &v.candidates[v.chosen];
    assert!(
        text.contains(&format!(
            "| **chosen** | {:+.0} deg | {:.3} m/s |",
            chosen.deviation_deg, chosen.speed_mps
        )),
        "{text}"
    );
    let rejected = &v.candidates[0];
    let k = rejected
        .conflict
        .expect("the cheapest was blocked by an obstacle");
    assert!(
        text.contains(&format!(
            "obstacle #{} in {:.1} s",
            k.obstacle, k.time_to_conflict_s
        )),
        "{text}"
    );
}

#[test]
fn decision_text_lists_fired_rules_with_strengths() {
    let dir = tempfile::tempdir().expect("tempdir");
    let r = record(dir.path(), Approach::Flc, 16, 1_000_001, "flc.mcap");
    let run = Run::new(&r, "/n16/s1000001/flc".into(), 0);
    let d = r
        .decisions
        .iter()
        .find(|d| !d.fired_rules.is_empty())
        .expect("a decision with fired rules");
    let text = decision_markdown(&run, d, None);
    for rule in &d.fired_rules {
        assert!(
            text.contains(&format!("| {} | {:.4} |", rule.label, rule.strength)),
            "{text}"
        );
    }
}
