//! The Foxglove topics of a recording, checked on a recording of every approach
//! (the learned ones with the shipped knowledge bases), including a collision, a timeout,
//! stalls, deadlocks and avoidance corrections: every message validates against the vendored
//! official schemas, the schemas are written under their titles, entity ids are stable, the
//! log has one message per event with its sentence, and every log time is that of the state
//! shown. And navrec's own commands do not see the Foxglove topics.

use crate::common;
use common::*;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use navrec::frame::{DecisionMsg, EventKind, RobotStateMsg};
use navrec::math::wrap_pi;
use navrec::record::foxglove::{self, topics, SCHEMAS};
use navrec::record::motion::{pose_at, segments};
use navrec::record::{read_mcap_messages, Recording};
use serde_json::Value;

/// Runs with something to show: (approach, N, seed) and what happens in them.
const RUNS: [(&str, u32, u64); 9] = [
    ("default", 16, 1000018),         // a collision
    ("default", 16, 25),              // a stall and a deadlock
    ("flc", 16, 1000005),             // corrections, an infeasible plan, a stall
    ("flc", 12, 1000000),             // a collision in the first step
    ("nn-flc", 16, 1000001),          // stalls, an ignored contact
    ("ga-flc", 16, 1000000),          // a correction, stalls
    ("ga-anfis", 16, 1000010),        // a timeout
    ("potential-field", 16, 1000005), // stalls, a deadlock, infeasible plans
    ("velocity-obstacle", 16, 1000004),
];

/// Tolerance of the rounded display values (positions to 0.1 mm, quaternions to 1e-6).
const TOL: f64 = 1e-4;

/// The Foxglove side of a recording: its channels with their schemas, and its messages.
struct Fox {
    /// topic -> (message encoding, schema name, schema encoding, schema data).
    channels: BTreeMap<String, (String, String, String, Vec<u8>)>,
    /// (topic, log time, message) in file order.
    messages: Vec<(String, u64, Value)>,
}

impl Fox {
    fn read(path: &Path) -> Self {
        let bytes = std::fs::read(path).unwrap();
        let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
        let mut channels = BTreeMap::new();
        for c in summary.channels.values() {
            let s = c.schema.as_ref().expect("a schema");
            let entry = (
                c.message_encoding.clone(),
                s.name.clone(),
                s.encoding.clone(),
                s.data.to_vec(),
            );
            assert!(
                channels.insert(c.topic.clone(), entry).is_none(),
                "{}",
                c.topic
            );
        }
        let raw = read_mcap_messages(path, "run").unwrap();
        let messages = raw
            .messages
            .iter()
            .filter(|m| foxglove::is_foxglove_topic(&m.topic))
            .map(|m| {
                let v: Value = serde_json::from_slice(&m.data)
                    .unwrap_or_else(|e| panic!("{} is not JSON: {e}", m.topic));
                (m.topic.clone(), m.log_time, v)
            })
            .collect();
        Self { channels, messages }
    }

    fn on(&self, topic: &str) -> Vec<(u64, &Value)> {
        self.messages
            .iter()
            .filter(|m| m.0 == topic)
            .map(|m| (m.1, &m.2))
            .collect()
    }
}

fn ns(t: f64) -> u64 {
    navrec::record::log_time_ns(t)
}

/// A `{sec, nsec}` time in ns.
fn time_ns(v: &Value) -> u64 {
    v["sec"].as_u64().unwrap() * 1_000_000_000 + v["nsec"].as_u64().unwrap()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

/// The yaw of a `foxglove.Quaternion` about +z.
fn yaw(q: &Value) -> f64 {
    assert!(num(&q["x"]).abs() < TOL && num(&q["y"]).abs() < TOL, "{q}");
    2.0 * num(&q["z"]).atan2(num(&q["w"]))
}

fn recordings(dir: &Path) -> Vec<std::path::PathBuf> {
    RUNS.iter()
        .map(|&(a, n, s)| record_cli(dir, a, n, s))
        .collect()
}

#[test]
fn schemas_are_the_vendored_files_under_their_titles() {
    let d = tmpdir();
    let p = record_cli(d.path(), "flc", 8, 1000011);
    let fox = Fox::read(&p);
    for s in SCHEMAS {
        let text = std::fs::read_to_string(root().join("schemas/foxglove").join(s.file)).unwrap();
        let file: Value = serde_json::from_str(&text).unwrap();
        let (encoding, name, schema_encoding, data) = &fox.channels[s.topic];
        assert_eq!(encoding, "json", "{}", s.topic);
        assert_eq!(schema_encoding, "jsonschema", "{}", s.topic);
        assert_eq!(name, file["title"].as_str().unwrap(), "{}", s.topic);
        // The vendored file without its descriptions, minified (tests/suite/embedded_schemas.rs).
        let stripped = navrec::record::without_descriptions(&file);
        let text = serde_json::to_string(&stripped).unwrap();
        assert_eq!(*data, foxglove::minify(&text), "{}", s.topic);
        let parsed: Value = serde_json::from_slice(data).unwrap();
        assert_eq!(parsed, stripped, "{}", s.topic);
    }
    // navrec's own topics keep their channels.
    for t in navrec::frame::topics::ALL {
        assert!(fox.channels[t].1.starts_with("navrec."), "{t}");
    }
    assert_eq!(fox.channels.len(), 11);
    assert!(root().join("schemas/foxglove/LICENSE").is_file());
}

#[test]
fn every_foxglove_message_validates_against_the_official_schema() {
    let d = tmpdir();
    let validators: BTreeMap<&str, jsonschema::Validator> = SCHEMAS
        .iter()
        .map(|s| {
            let text = std::fs::read_to_string(root().join("schemas/foxglove").join(s.file));
            let schema: Value = serde_json::from_str(&text.unwrap()).unwrap();
            (s.topic, jsonschema::validator_for(&schema).unwrap())
        })
        .collect();
    let mut seen: BTreeMap<&str, usize> = BTreeMap::new();
    for p in recordings(d.path()) {
        for (topic, _, v) in &Fox::read(&p).messages {
            let val = &validators[topic.as_str()];
            if let Err(e) = val.validate(v) {
                panic!("{}: {topic} message does not validate: {e}", p.display());
            }
            *seen.entry(val_topic(topic)).or_default() += 1;
        }
    }
    for t in topics::ALL {
        assert!(seen.get(t).copied().unwrap_or(0) > 10, "{t}: {seen:?}");
    }
    // The validation can fail: a level outside the enum, a missing entity field, a string
    // time, a colour given as a string.
    let log = serde_json::json!({"timestamp": {"sec": 1, "nsec": 0}, "level": 7, "message": "m",
        "name": "n", "file": "", "line": 0});
    assert!(!validators[topics::LOG].is_valid(&log));
    let (_, _, scene) = Fox::read(&record_cli(d.path(), "flc", 4, 1000000))
        .messages
        .into_iter()
        .find(|m| m.0 == topics::SCENE)
        .unwrap();
    assert!(validators[topics::SCENE].is_valid(&scene));
    let edits: [fn(&mut Value); 4] = [
        |v: &mut Value| drop(v["entities"][0].as_object_mut().unwrap().remove("models")),
        |v: &mut Value| v["entities"][0]["timestamp"] = Value::from("0 s"),
        |v: &mut Value| v["entities"][0]["lines"][0]["color"]["r"] = Value::from("red"),
        |v: &mut Value| v["entities"][0]["lines"][0]["type"] = Value::from(3),
    ];
    for edit in edits {
        let mut bad = scene.clone();
        edit(&mut bad);
        assert!(!validators[topics::SCENE].is_valid(&bad), "{bad}");
    }
}

/// The topic as a `&'static str` (for counting).
fn val_topic(t: &str) -> &'static str {
    topics::ALL.into_iter().find(|x| *x == t).unwrap()
}

/// The decision a message at `log_time` shows: the latest at or before it.
fn decision_at(rec: &Recording, log_time: u64) -> Option<&DecisionMsg> {
    rec.decisions.iter().rev().find(|d| ns(d.t) <= log_time)
}

fn role(d: &DecisionMsg, id: u32) -> &'static str {
    let a = &d.avoidance;
    if d.critical == Some(id) {
        "critical"
    } else if a.conflicts.contains(&id) || a.verify_conflicts.contains(&id) {
        "conflicting"
    } else {
        "other"
    }
}

/// The colour a user sees, by name.
fn colour_name(c: &Value) -> &'static str {
    let (r, g, b) = (num(&c["r"]), num(&c["g"]), num(&c["b"]));
    if (r - g).abs() < 0.05 && (g - b).abs() < 0.05 {
        "grey"
    } else if r > 0.8 && g < 0.3 && b < 0.3 {
        "red"
    } else if r > 0.8 && (0.4..0.8).contains(&g) && b < 0.3 {
        "orange"
    } else {
        "another colour"
    }
}

/// An obstacle's cylinder and arrow are coloured by its role (docs/FOXGLOVE.md): red
/// critical, orange conflicting, grey other.
fn assert_role_colour(e: &Value, role: &str, at: &str) {
    let want = match role {
        "critical" => "red",
        "conflicting" => "orange",
        _ => "grey",
    };
    let cylinder = &e["cylinders"][0]["color"];
    assert_eq!(colour_name(cylinder), want, "{at}: {role} {cylinder}");
    for a in e["arrows"].as_array().unwrap() {
        assert_eq!(colour_name(&a["color"]), want, "{at}: {role} arrow");
    }
}

fn metadata<'a>(e: &'a Value, key: &str) -> Option<&'a str> {
    e["metadata"]
        .as_array()?
        .iter()
        .find(|kv| kv["key"] == key)
        .and_then(|kv| kv["value"].as_str())
}

fn state_at(rec: &Recording, log_time: u64) -> &RobotStateMsg {
    rec.states
        .iter()
        .rev()
        .find(|s| ns(s.t) == log_time)
        .unwrap_or_else(|| panic!("no /robot/state at {log_time} ns"))
}

#[test]
fn scene_entities_are_stable_and_show_the_state_of_their_log_time() {
    let d = tmpdir();
    let mut corrected = 0;
    let mut roles: BTreeMap<&str, usize> = BTreeMap::new();
    for p in recordings(d.path()) {
        let rec = Recording::read(&p).unwrap();
        let fox = Fox::read(&p);
        let scene = fox.on(topics::SCENE);
        let ids: BTreeSet<String> = rec
            .config
            .scenario
            .obstacles
            .iter()
            .map(|o| format!("obstacle/{}", o.id))
            .collect();
        // At the start, at every decision point and at the end; nowhere else.
        let mut expected: Vec<u64> = vec![ns(rec.states[0].t)];
        expected.extend(rec.decisions.iter().map(|d| ns(d.t)));
        expected.push(ns(rec.summary.travel_time_s));
        expected.dedup();
        let times: Vec<u64> = scene.iter().map(|m| m.0).collect();
        assert_eq!(times, expected, "{}", p.display());
        for (log_time, v) in &scene {
            let at = format!("{} at {log_time} ns", p.display());
            let entities: BTreeMap<&str, &Value> = v["entities"]
                .as_array()
                .unwrap()
                .iter()
                .map(|e| (e["id"].as_str().unwrap(), e))
                .collect();
            assert_eq!(
                entities.len(),
                v["entities"].as_array().unwrap().len(),
                "{at}"
            );
            for id in ["field", "start", "goal", "robot"] {
                assert!(entities.contains_key(id), "{at}: no {id}");
            }
            let shown: BTreeSet<String> = entities
                .keys()
                .filter(|k| k.starts_with("obstacle/"))
                .map(|k| k.to_string())
                .collect();
            assert_eq!(shown, ids, "{at}: obstacle entities");
            // The robot is drawn in its frame, stamped with the message's log time.
            let robot = entities["robot"];
            assert_eq!(robot["frame_id"], "robot", "{at}");
            assert_eq!(robot["frame_locked"], true, "{at}");
            assert_eq!(time_ns(&robot["timestamp"]), *log_time, "{at}");
            let r_r = rec.config.robot.radius_m;
            assert!((num(&robot["cylinders"][0]["size"]["x"]) - 2.0 * r_r).abs() < TOL);
            assert!(!robot["arrows"].as_array().unwrap().is_empty(), "{at}");
            // A message shows a recorded state (so no message without one).
            state_at(&rec, *log_time);
            for (id, e) in &entities {
                assert_eq!(
                    e["lifetime"],
                    serde_json::json!({"sec": 0, "nsec": 0}),
                    "{at}: {id}"
                );
            }
            let deleted: Vec<&str> = v["deletions"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x["id"].as_str().unwrap())
                .collect();
            let Some(dec) = decision_at(&rec, *log_time) else {
                // Before the first decision: the obstacles where the scenario puts them.
                for o in &rec.config.scenario.obstacles {
                    let e = entities[format!("obstacle/{}", o.id).as_str()];
                    let c = &e["cylinders"][0]["pose"]["position"];
                    assert!((num(&c["x"]) - o.x).abs() < TOL && (num(&c["y"]) - o.y).abs() < TOL);
                    assert_eq!(metadata(e, "role"), Some("other"));
                    assert_role_colour(e, "other", &at);
                }
                assert!(!entities.contains_key("sensing") && !entities.contains_key("plan"));
                continue;
            };
            // The decision's entities, stamped with its time.
            let t_dec = ns(dec.t);
            for id in ["sensing", "plan"] {
                assert_eq!(time_ns(&entities[id]["timestamp"]), t_dec, "{at}: {id}");
            }
            let sensing = &entities["sensing"]["lines"][0];
            assert!(
                (num(&sensing["pose"]["position"]["x"]) - dec.x).abs() < TOL,
                "{at}"
            );
            let r_ext = rec.config.model.extended_radius(&rec.config.robot);
            assert!(
                (num(&sensing["points"][0]["x"]) - r_ext).abs() < TOL,
                "{at}"
            );
            // The planned path starts at the decision point.
            let plan = &entities["plan"]["lines"][0]["points"];
            assert!((num(&plan[0]["x"]) - dec.x).abs() < TOL, "{at}");
            assert!((num(&plan[0]["y"]) - dec.y).abs() < TOL, "{at}");
            let obstacles = rec.obstacles.iter().find(|m| m.step == dec.step).unwrap();
            for o in &obstacles.obstacles {
                let e = entities[format!("obstacle/{}", o.id).as_str()];
                assert_eq!(time_ns(&e["timestamp"]), t_dec, "{at}");
                let c = &e["cylinders"][0];
                let pos = &c["pose"]["position"];
                assert!(
                    (num(&pos["x"]) - o.x).abs() < TOL,
                    "{at}: obstacle {}",
                    o.id
                );
                assert!(
                    (num(&pos["y"]) - o.y).abs() < TOL,
                    "{at}: obstacle {}",
                    o.id
                );
                assert!((num(&c["size"]["x"]) - 2.0 * o.radius).abs() < TOL, "{at}");
                let r = role(dec, o.id);
                assert_eq!(metadata(e, "role"), Some(r), "{at}: {}", o.id);
                assert_role_colour(e, r, &at);
                *roles.entry(r).or_insert(0) += 1;
                let arrow = &e["arrows"][0];
                assert!(
                    (wrap_pi(yaw(&arrow["pose"]["orientation"]) - o.vy.atan2(o.vx))).abs() < 1e-4
                );
            }
            // The rejected direction, exactly when the avoidance corrected the step.
            match entities.get("rejected") {
                Some(e) => {
                    assert!(dec.avoidance.correction_applied, "{at}");
                    let a = &e["arrows"][0]["pose"];
                    assert!((wrap_pi(yaw(&a["orientation"]) - dec.planned_heading())).abs() < 1e-4);
                    assert_eq!(time_ns(&e["timestamp"]), t_dec, "{at}");
                    corrected += 1;
                }
                None => {
                    assert!(!dec.avoidance.correction_applied, "{at}");
                    assert_eq!(deleted, ["rejected"], "{at}");
                }
            }
        }
    }
    assert!(corrected >= 5, "{corrected} corrected steps shown");
    // Every role is shown, so each colour was checked.
    assert_eq!(roles.len(), 3, "{roles:?}");
}

#[test]
fn transforms_and_the_path_follow_the_recorded_motion() {
    let d = tmpdir();
    for p in recordings(d.path()) {
        let rec = Recording::read(&p).unwrap();
        let fox = Fox::read(&p);
        let end = rec.summary.travel_time_s;
        let segs = segments(&rec.states, end);
        let tf = fox.on(topics::TF);
        assert!(tf.windows(2).all(|w| w[0].0 <= w[1].0), "{}", p.display());
        let tf_times: BTreeSet<u64> = tf.iter().map(|m| m.0).collect();
        for s in &rec.states {
            assert!(
                tf_times.contains(&ns(s.t)),
                "{}: no tf at {}",
                p.display(),
                s.t
            );
        }
        for (log_time, v) in &tf {
            let x = &v["transforms"][0];
            assert_eq!(time_ns(&x["timestamp"]), *log_time);
            assert_eq!(
                (x["parent_frame_id"].as_str(), x["child_frame_id"].as_str()),
                (Some("world"), Some("robot"))
            );
            let t = *log_time as f64 / 1e9;
            // At a recorded state, that state; between two, the exact motion.
            let (px, py, heading) = match rec.states.iter().rev().find(|s| ns(s.t) == *log_time) {
                Some(s) => (s.x, s.y, s.theta),
                None => {
                    let q = pose_at(&segs, t).unwrap();
                    (q.pos.x, q.pos.y, q.heading_rad)
                }
            };
            let at = format!("{} tf at {t} s", p.display());
            assert!((num(&x["translation"]["x"]) - px).abs() < TOL, "{at}");
            assert!((num(&x["translation"]["y"]) - py).abs() < TOL, "{at}");
            assert!(wrap_pi(yaw(&x["rotation"]) - heading).abs() < 1e-4, "{at}");
        }
        // The path so far: at the scene's times, ending at the state shown, each one the
        // last one extended.
        let scene_times: Vec<u64> = fox.on(topics::SCENE).iter().map(|m| m.0).collect();
        let path = fox.on(topics::PATH);
        assert_eq!(path.iter().map(|m| m.0).collect::<Vec<_>>(), scene_times);
        let mut before: Vec<Value> = Vec::new();
        for (log_time, v) in &path {
            assert_eq!(time_ns(&v["timestamp"]), *log_time);
            assert_eq!(v["frame_id"], "world");
            let poses = v["poses"].as_array().unwrap();
            assert!(poses.len() >= before.len() && poses[..before.len()] == before[..]);
            let s = state_at(&rec, *log_time);
            let last = &poses.last().unwrap()["position"];
            assert!((num(&last["x"]) - s.x).abs() < TOL && (num(&last["y"]) - s.y).abs() < TOL);
            before = poses.clone();
        }
        assert!(before.len() >= rec.states.len() - 1, "{}", p.display());
    }
}

#[test]
fn the_log_has_every_event_with_its_sentence_and_level() {
    let d = tmpdir();
    let mut kinds = BTreeSet::new();
    for p in recordings(d.path()) {
        let rec = Recording::read(&p).unwrap();
        let fox = Fox::read(&p);
        let log = fox.on(topics::LOG);
        assert_eq!(log.len(), rec.events.len(), "{}", p.display());
        for ((log_time, v), e) in log.iter().zip(&rec.events) {
            assert_eq!(*log_time, ns(e.t));
            assert_eq!(time_ns(&v["timestamp"]), ns(e.t));
            assert_eq!(v["message"], e.detail.as_str());
            assert_eq!(v["name"], e.kind.name());
            let level = match e.kind {
                EventKind::Collision | EventKind::Deadlock => 4,
                EventKind::Stall => 3,
                _ => 2,
            };
            assert_eq!(v["level"], level, "{:?}", e.kind);
            kinds.insert(e.kind);
        }
    }
    for k in [
        EventKind::Collision,
        EventKind::Deadlock,
        EventKind::Stall,
        EventKind::Timeout,
        EventKind::GoalReached,
        EventKind::AvoidanceCorrection,
    ] {
        assert!(kinds.contains(&k), "no {k:?} among {kinds:?}");
    }
}

/// The recording as it was before the Foxglove topics: navrec's channels and messages only.
fn without_foxglove(from: &Path, to: &Path) {
    let specs: Vec<navrec::record::TopicSpec> = navrec::frame::schemas()
        .into_iter()
        .map(|(topic, name, schema)| navrec::record::TopicSpec {
            topic: topic.to_string(),
            schema_name: name.to_string(),
            schema,
        })
        .collect();
    let mut w = navrec::record::McapWriter::create(to, &specs).unwrap();
    let raw = read_mcap_messages(from, "run").unwrap();
    for m in raw
        .messages
        .iter()
        .filter(|m| !foxglove::is_foxglove_topic(&m.topic))
    {
        w.write_at_ns(&m.topic, m.log_time, &m.data).unwrap();
    }
    w.finish().unwrap();
}

#[test]
fn navrec_reads_past_the_foxglove_topics() {
    let d = tmpdir();
    let new = record_cli(d.path(), "flc", 16, 1000005);
    let old = d.path().join("old.mcap");
    without_foxglove(&new, &old);
    assert!(Fox::read(&old).messages.is_empty());
    // Read back, the two are the same recording.
    let (a, b) = (
        Recording::read(&old).unwrap(),
        Recording::read(&new).unwrap(),
    );
    assert_eq!(a.frames, b.frames);
    assert_eq!(a.log_times, b.log_times);
    assert!(b.warnings.is_empty(), "{:?}", b.warnings);
    // diff sees no difference, on any topic, and names no Foxglove topic.
    let (exit, report, err) = diff_json(&old, &new, &["--fail-on-change"]);
    assert_eq!(exit, 0, "{err}");
    let report = report.unwrap();
    let topics: Vec<&str> = report["topics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["topic"].as_str().unwrap())
        .collect();
    assert!(!topics.is_empty() && topics.iter().all(|t| !t.starts_with("/foxglove")));
    assert!(report["topics"]
        .as_array()
        .unwrap()
        .iter()
        .all(|t| t["differing"] == 0));
    // inspect and explain say the same of both.
    for cmd in [&["inspect"][..], &["explain"][..]] {
        let run = |p: &Path| {
            let mut args = cmd.to_vec();
            let p = p.to_string_lossy().to_string();
            args.extend([p.as_str(), "--json"]);
            let o = navrec(&args);
            assert_eq!(code(&o), 0, "{}", stderr(&o));
            let mut v: Value = serde_json::from_slice(&o.stdout).unwrap();
            strip_paths(&mut v);
            v
        };
        assert_eq!(run(&old), run(&new), "{cmd:?}");
    }
}

/// Removes every string that names a file (the two recordings' paths differ).
fn strip_paths(v: &mut Value) {
    match v {
        Value::String(s) if s.ends_with(".mcap") || s.contains(".mcap ") => s.clear(),
        Value::Array(a) => a.iter_mut().for_each(strip_paths),
        Value::Object(m) => m.values_mut().for_each(strip_paths),
        _ => {}
    }
}

/// The value at `path` (`a.b.c`) in `v`, through arrays (any element).
fn has_field(v: &Value, path: &[&str]) -> bool {
    match path.split_first() {
        None => true,
        Some((k, rest)) => match v {
            Value::Array(a) => a.iter().any(|x| has_field(x, path)),
            Value::Object(m) => m.get(*k).is_some_and(|x| has_field(x, rest)),
            _ => false,
        },
    }
}

#[test]
fn the_layout_names_recorded_topics_and_fields() {
    let text = std::fs::read_to_string(root().join("docs/foxglove/navrec.json")).unwrap();
    let layout: Value = serde_json::from_str(&text).unwrap();
    let d = tmpdir();
    let p = record_cli(d.path(), "flc", 16, 1000005);
    let raw = read_mcap_messages(&p, "run").unwrap();
    let first = |topic: &str| -> Value {
        let m = raw.messages.iter().find(|m| m.topic == topic);
        serde_json::from_slice(&m.unwrap_or_else(|| panic!("no {topic}")).data).unwrap()
    };
    let panels = layout["configById"].as_object().unwrap();
    // Every panel of the configuration is placed, and every placed panel configured.
    fn placed(v: &Value, out: &mut BTreeSet<String>) {
        match v {
            Value::String(s) => drop(out.insert(s.clone())),
            Value::Object(m) => ["first", "second"].iter().for_each(|k| placed(&m[*k], out)),
            _ => panic!("layout node {v}"),
        }
    }
    let mut ids = BTreeSet::new();
    placed(&layout["layout"], &mut ids);
    assert_eq!(ids, panels.keys().cloned().collect::<BTreeSet<_>>());
    let scripts: Vec<&str> = layout["userNodes"]
        .as_object()
        .unwrap()
        .values()
        .map(|n| n["sourceCode"].as_str().unwrap())
        .collect();
    let mut plotted = 0;
    for (id, config) in panels {
        match id.split('!').next().unwrap() {
            "3D" => {
                assert_eq!(config["followTf"], "world");
                assert_eq!(config["cameraState"]["perspective"], false);
                for topic in config["topics"].as_object().unwrap().keys() {
                    first(topic);
                }
                assert!(config["topics"].get(topics::SCENE).is_some());
            }
            "RosOut" => assert_eq!(config["topicToRender"], topics::LOG),
            "RawMessages" => assert_eq!(config["topicPath"], "/planner/decision"),
            "Plot" => {
                for path in config["paths"].as_array().unwrap() {
                    let path = path["value"].as_str().unwrap();
                    if let Some(rest) = path.strip_prefix("/studio_script/") {
                        let out = rest.split('.').next().unwrap();
                        assert!(scripts
                            .iter()
                            .any(|s| s.contains(&format!("\"/studio_script/{out}\""))));
                        continue;
                    }
                    let (topic, fields) = path.split_once('.').unwrap();
                    let fields: Vec<&str> = fields.split('.').collect();
                    assert!(has_field(&first(topic), &fields), "{path}");
                    plotted += 1;
                }
            }
            other => panic!("unexpected panel {other}"),
        }
    }
    assert!(plotted >= 5, "{plotted}");
    // The constraint-ratio script reads /robot/constraints, whose checks carry what it uses.
    for s in &scripts {
        assert!(s.contains("export const inputs = [\"/robot/constraints\"]"));
        let c = first("/robot/constraints");
        for f in ["name", "value", "limit", "ok"] {
            assert!(has_field(&c, &["checks", f]), "{f}");
        }
    }
}
