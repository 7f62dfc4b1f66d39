use super::*;
use crate::control::Approach;
use crate::math::apply_deviation;
use crate::params::ModelParams;
use crate::record::McapSink;
use crate::world::Scenario;

fn record(dir: &Path, approach: Approach, n: usize, seed: u64, name: &str) -> Recording {
    let model = ModelParams::default();
    let scenario = Scenario::generate(n, seed, &model).expect("scenario");
    let mut setup = crate::setup::builtin_setup(approach, scenario, model).expect("setup");
    setup.cpu_timing = false;
    let path = dir.join(name);
    let mut sink = McapSink::create(&path).expect("sink");
    crate::sim::run(&setup, None, &mut sink, true).expect("run");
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
fn roots_are_approaches_or_stems() {
    let dir = tempfile::tempdir().expect("tempdir");
    let a = record(dir.path(), Approach::Flc, 4, 1_000_000, "a.mcap");
    let b = record(dir.path(), Approach::Default, 4, 1_000_000, "b.mcap");
    let c = record(dir.path(), Approach::Flc, 4, 1_000_001, "c-1.mcap");
    assert_eq!(roots(&[a.clone(), b.clone()]), ["/flc", "/default"]);
    assert_eq!(roots(&[a.clone(), c.clone()]), ["/a", "/c-1"]);
    assert_eq!(roots(&[a.clone(), a.clone()]), ["/a_1", "/a_2"]);
    assert_eq!(roots(&[]), Vec::<String>::new());
}

#[test]
fn every_decision_becomes_one_row_per_step_entity() {
    let dir = tempfile::tempdir().expect("tempdir");
    let r = record(dir.path(), Approach::Flc, 16, 1_000_001, "flc.mcap");
    let n = r.decisions.len();
    assert!(n >= 3, "only {n} decisions");
    let (stats, chunks) = memory_replay(std::slice::from_ref(&r));
    assert_eq!(stats.messages, r.frames.len());
    let rows = rrd::entity_rows(&chunks);
    for e in [
        "/flc/scene/obstacles",
        "/flc/scene/obstacles/velocity",
        "/flc/scene/critical",
        "/flc/scene/search/extended",
        "/flc/scene/search/cone",
        "/flc/scene/decision/planned",
        "/flc/scene/decision/corrected",
        "/flc/plots/outputs/deviation_deg",
        "/flc/plots/outputs/accel_mps2",
        "/flc/decision",
    ] {
        let got = rows.get(e).map(|r| r.timelines.get(STEP).copied());
        assert_eq!(got, Some(Some(n)), "{e}: rows on step");
        let got = rows.get(e).and_then(|r| r.timelines.get(SIM_TIME).copied());
        assert_eq!(got, Some(n), "{e}: rows on sim_time");
    }
    // The robot: every decision plus the end on `step`; dense samples on `sim_time`.
    let robot = &rows["/flc/scene/robot"];
    assert_eq!(robot.timelines.get(STEP), Some(&(n + 1)));
    assert!(robot.timelines[SIM_TIME] > 5 * n, "{robot:?}");
    for e in ["/flc/scene/field", "/flc/scene/start", "/flc/scene/goal"] {
        assert_eq!(rows[e].static_rows, 1, "{e}");
    }
    // No wall-clock timelines.
    assert!(rows
        .values()
        .all(|r| r.timelines.keys().all(|t| t == STEP || t == SIM_TIME)));
    let checks: usize = r.constraints.iter().map(|c| c.checks.len()).sum();
    let logged: usize = rows
        .iter()
        .filter(|(k, _)| k.starts_with("/flc/plots/constraints/"))
        .map(|(_, v)| v.timelines.get(STEP).copied().unwrap_or(0))
        .sum();
    assert_eq!(logged, checks);
}

#[test]
fn path_follows_the_recorded_states() {
    let dir = tempfile::tempdir().expect("tempdir");
    let r = record(dir.path(), Approach::Flc, 16, 1_000_001, "flc.mcap");
    let run = Run::new(&r, "/flc".into(), 0);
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
        let p = path::pose_at(&run.segments, d.t).expect("pose");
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
fn decision_text_lists_fired_rules_with_strengths() {
    let dir = tempfile::tempdir().expect("tempdir");
    let r = record(dir.path(), Approach::Flc, 16, 1_000_001, "flc.mcap");
    let run = Run::new(&r, "/flc".into(), 0);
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
