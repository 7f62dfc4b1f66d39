//! Recordings: MCAP round trip, schema validation, physics invariants on real runs.

use crate::common;
use common::*;

use navrec::control::Approach;
use navrec::frame::*;
use navrec::math::Vec2;
use navrec::params::ModelParams;
use navrec::record::{McapSink, Recording};
use navrec::world::Scenario;

fn run_frames(approach: Approach, n: usize, seed: u64) -> Vec<Frame> {
    let sc = Scenario::generate(n, seed, &ModelParams::default()).unwrap();
    let mut setup =
        navrec::sim::RunSetup::builtin(approach, sc, Default::default(), ModelParams::default())
            .unwrap();
    setup.cpu_timing = false;
    let mut frames = Vec::new();
    navrec::sim::run(&setup, None, &mut frames, navrec::sim::RunMode::Recorded).unwrap();
    frames
}

fn write(frames: &[Frame], path: &std::path::Path) {
    let mut sink = McapSink::create(path).unwrap();
    for f in frames {
        sink.emit(f.clone()).unwrap();
    }
    sink.finish().unwrap();
}

/// JSON values equal up to a relative float tolerance (JSON parsing may differ by 1 ulp).
fn close(a: &serde_json::Value, b: &serde_json::Value) -> bool {
    use serde_json::Value::*;
    match (a, b) {
        (Number(x), Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            (x - y).abs() <= 1e-12 * x.abs().max(y.abs()).max(1.0)
        }
        (Array(x), Array(y)) => x.len() == y.len() && x.iter().zip(y).all(|(a, b)| close(a, b)),
        (Object(x), Object(y)) => {
            x.len() == y.len() && x.iter().all(|(k, v)| y.get(k).is_some_and(|w| close(v, w)))
        }
        _ => a == b,
    }
}

#[test]
fn mcap_round_trip_gives_the_same_messages() {
    let d = tmpdir();
    for (a, n, seed) in [
        (Approach::Flc, 16, 3),
        (Approach::PotentialField, 8, 1),
        (Approach::Default, 12, 9),
        (Approach::VelocityObstacle, 16, 3),
    ] {
        let frames = run_frames(a, n, seed);
        let p = d.path().join("rt.mcap");
        write(&frames, &p);
        let rec = Recording::read(&p).unwrap();
        assert_eq!(rec.frames.len(), frames.len());
        for (x, y) in frames.iter().zip(&rec.frames) {
            assert_eq!(x.topic(), y.topic());
            let vx: serde_json::Value = serde_json::from_slice(&x.to_json().unwrap()).unwrap();
            let vy: serde_json::Value = serde_json::from_slice(&y.to_json().unwrap()).unwrap();
            assert!(close(&vx, &vy), "{} differs", x.topic());
        }
        // log_time is the simulated time in ns and never goes backwards.
        assert!(rec.log_times.windows(2).all(|w| w[0] <= w[1]));
        let last = rec.states.last().unwrap();
        assert_eq!(
            *rec.log_times.last().unwrap(),
            (rec.summary.travel_time_s * 1e9).round() as u64
        );
        assert!((last.t - rec.summary.travel_time_s).abs() < 1e-9);
        // Every topic of the contract is present, with exactly one config and summary.
        let count = |t: &str| rec.frames.iter().filter(|f| f.topic() == t).count();
        assert_eq!(count(topics::CONFIG), 1);
        assert_eq!(count(topics::SUMMARY), 1);
        assert_eq!(count(topics::DECISION), rec.summary.steps as usize);
        assert_eq!(count(topics::CONSTRAINTS), rec.summary.steps as usize);
        assert_eq!(count(topics::OBSTACLES), rec.summary.steps as usize);
    }
}

#[test]
fn committed_schemas_match_the_message_types() {
    for (name, schema) in navrec::cli::schema_files() {
        let p = root().join("schemas").join(&name);
        let text = std::fs::read_to_string(&p).unwrap_or_else(|_| {
            panic!(
                "missing {}: run `navrec schemas --out schemas`",
                p.display()
            )
        });
        let committed: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(
            committed, schema,
            "{name} is stale: run `navrec schemas --out schemas`"
        );
    }
}

#[test]
fn every_recorded_message_validates_against_its_schema() {
    let d = tmpdir();
    let p = record_cli(d.path(), "flc", 16, 1000003);
    let q = record_cli(d.path(), "potential-field", 16, 1000004);
    let v = record_cli(d.path(), "velocity-obstacle", 16, 1000001);
    for path in [p, q, v] {
        let raw = navrec::record::read_mcap_messages(&path, "run").unwrap();
        let mut validators = std::collections::BTreeMap::new();
        for (topic, _, schema) in navrec::frame::schemas() {
            validators.insert(
                topic.to_string(),
                jsonschema::validator_for(&schema).unwrap(),
            );
        }
        let mut seen = 0;
        // The Foxglove topics have Foxglove's schemas (tests/suite/foxglove.rs).
        let own = raw
            .messages
            .iter()
            .filter(|m| !navrec::record::foxglove::is_foxglove_topic(&m.topic));
        for m in own {
            let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            let val = validators
                .get(&m.topic)
                .unwrap_or_else(|| panic!("no schema for {}", m.topic));
            if let Err(e) = val.validate(&v) {
                panic!("{} message does not validate: {e}", m.topic);
            }
            seen += 1;
        }
        assert!(seen > 10);
        // A message with a wrong field is rejected by the schema (the check can fail).
        let bad = serde_json::json!({"step": 0, "t": 0.0, "x": "nope"});
        assert!(!validators[topics::ROBOT_STATE].is_valid(&bad));
    }
}

/// The schema files users read: `schemas/<topic with dots>.schema.json`, parsed from the
/// repository (the test above checks against schemas generated from the same types that
/// wrote the messages, which cannot disagree with them).
fn committed_schema(topic: &str) -> serde_json::Value {
    let name = format!(
        "{}.schema.json",
        topic.trim_start_matches('/').replace('/', ".")
    );
    json_file(&root().join("schemas").join(name))
}

#[test]
fn every_recorded_message_validates_against_the_committed_and_embedded_schemas() {
    let d = tmpdir();
    let mut topics_seen = std::collections::BTreeSet::new();
    for (a, n, s) in [
        ("flc", 16, 1000003),
        ("velocity-obstacle", 16, 1000001),
        ("ga-flc", 8, 5),
    ] {
        let path = record_cli(d.path(), a, n, s);
        let bytes = std::fs::read(&path).unwrap();
        let mut validators = std::collections::BTreeMap::new();
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            let m = m.unwrap();
            let topic = m.channel.topic.clone();
            if navrec::record::foxglove::is_foxglove_topic(&topic) {
                continue;
            }
            let (committed, embedded) = validators.entry(topic.clone()).or_insert_with(|| {
                let schema = m
                    .channel
                    .schema
                    .as_ref()
                    .expect("a schema on every channel");
                assert_eq!(schema.encoding, "jsonschema", "{topic}");
                let embedded: serde_json::Value = serde_json::from_slice(&schema.data).unwrap();
                (
                    jsonschema::validator_for(&committed_schema(&topic)).unwrap(),
                    jsonschema::validator_for(&embedded).unwrap(),
                )
            });
            let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            if let Err(e) = committed.validate(&v) {
                panic!("{a}: {topic} message fails schemas/: {e}\n{v}");
            }
            if let Err(e) = embedded.validate(&v) {
                panic!("{a}: {topic} message fails the file's own schema: {e}\n{v}");
            }
            topics_seen.insert(topic);
        }
    }
    // Every topic of the contract was seen and checked.
    let all: std::collections::BTreeSet<String> =
        topics::ALL.iter().map(|t| t.to_string()).collect();
    assert!(all.is_subset(&topics_seen), "{topics_seen:?}");
    // The committed files reject what they should: a state without its position.
    let state = jsonschema::validator_for(&committed_schema(topics::ROBOT_STATE)).unwrap();
    assert!(!state.is_valid(&serde_json::json!({"step": 0, "t": 0.0, "x": "nope"})));
}

#[test]
fn positions_are_the_integral_of_the_recorded_speed_profile() {
    for (a, seed) in [
        (Approach::Flc, 1000001),
        (Approach::Default, 1000002),
        (Approach::PotentialField, 1000005),
    ] {
        let frames = run_frames(a, 16, seed);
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
        assert!(states.len() > 5);
        for w in states.windows(2) {
            let (s, e) = (w[0], w[1]);
            let seg = s.segment(e.t - s.t);
            let (p, th, v) = seg.end();
            assert!(
                (p - Vec2::new(e.x, e.y)).norm() < 1e-9,
                "{a} seed {seed}: position jump at t = {}",
                e.t
            );
            use navrec::robot::Phase;
            if e.phase != Phase::Stopped {
                assert!(
                    navrec::math::wrap_pi(th - e.theta).abs() < 1e-9,
                    "heading jump at t = {}",
                    e.t
                );
            }
            // Speed is continuous except where a stall begins: the paper's idealised stop
            // ("the robot is stopped for that time step", docs/MODEL.md) and the run's end.
            if e.phase != Phase::Stopped && e.phase != Phase::Stationary {
                assert!(
                    (v - e.speed).abs() < 1e-9,
                    "speed jump at t = {}: {v} vs {}",
                    e.t,
                    e.speed
                );
            }
            assert!(e.t >= s.t);
        }
    }
}

#[test]
fn every_step_satisfies_its_constraints_or_is_flagged() {
    let mut flagged = 0;
    for seed in 0..15 {
        for a in [
            Approach::Default,
            Approach::Flc,
            Approach::PotentialField,
            Approach::VelocityObstacle,
        ] {
            let frames = run_frames(a, 16, seed);
            let events: Vec<&EventMsg> = frames
                .iter()
                .filter_map(|f| {
                    if let Frame::Event(e) = f {
                        Some(e)
                    } else {
                        None
                    }
                })
                .collect();
            for f in &frames {
                if let Frame::Constraints(c) = f {
                    let bad: Vec<_> = c.checks.iter().filter(|k| !k.ok).collect();
                    if bad.is_empty() {
                        continue;
                    }
                    // A violated plan must be rejected and flagged by an event.
                    assert!(
                        c.plan_rejected,
                        "{a} seed {seed} step {}: executed a plan violating {:?}",
                        c.step, bad
                    );
                    assert!(
                        events
                            .iter()
                            .any(|e| e.step == c.step && e.kind == EventKind::InfeasiblePlan),
                        "unflagged violation"
                    );
                    flagged += 1;
                }
            }
        }
    }
    // The check must have had something to check: these seeds do produce rejected plans.
    assert!(
        flagged > 0,
        "no rejected plan in 45 runs at N = 16: the test checks nothing"
    );
}

#[test]
fn recorded_obstacles_stay_in_the_field_and_never_overlap() {
    for seed in 0..10 {
        let frames = run_frames(Approach::Flc, 16, seed);
        for f in &frames {
            if let Frame::Obstacles(m) = f {
                for (i, a) in m.obstacles.iter().enumerate() {
                    assert!(a.x - a.radius >= -1e-9 && a.x + a.radius <= 20.0 + 1e-9);
                    assert!(a.y - a.radius >= -1e-9 && a.y + a.radius <= 20.0 + 1e-9);
                    for b in &m.obstacles[..i] {
                        assert!((a.x - b.x).hypot(a.y - b.y) >= a.radius + b.radius - 1e-7);
                    }
                }
            }
        }
    }
}

#[test]
fn the_official_python_reader_accepts_recordings() {
    let d = tmpdir();
    let p = record_cli(d.path(), "flc", 8, 1000000);
    let script = root().join("tests").join("official_reader.py");
    let text = python3(&[script.to_str().unwrap(), p.to_str().unwrap()], &root());
    let out: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    assert!(
        out["topics"]["/planner/decision"].as_u64() > Some(0),
        "{out}"
    );
    // Foxglove's topics under Foxglove's schema names, which is how Foxglove knows them.
    for (topic, name) in [
        ("/foxglove/scene", "foxglove.SceneUpdate"),
        ("/foxglove/tf", "foxglove.FrameTransforms"),
        ("/foxglove/path", "foxglove.PosesInFrame"),
        ("/foxglove/log", "foxglove.Log"),
    ] {
        assert_eq!(out["schemas"][topic], name, "{out}");
        assert!(out["topics"][topic].as_u64() > Some(0), "{out}");
    }
}
