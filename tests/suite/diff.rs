//! `navrec diff` on hand-built recording pairs with a known first divergence, on two
//! approaches of one scenario, and on bad input (exit 2, never a panic).

use crate::common;

use common::*;
use navrec::control::Approach;
use navrec::frame::{Frame, StepKind};
use serde_json::Value;

fn decision_mut(frames: &mut [Frame], step: u32) -> &mut navrec::frame::DecisionMsg {
    frames
        .iter_mut()
        .find_map(|f| match f {
            Frame::Decision(d) if d.step == step => Some(d.as_mut()),
            _ => None,
        })
        .expect("decision of the step")
}

/// First step whose decision fired rules (an FLC run), and the frames.
fn flc_frames() -> (Vec<Frame>, u32) {
    let frames = frames_of(&setup(Approach::Flc, 8, 3));
    let k = frames
        .iter()
        .find_map(|f| match f {
            Frame::Decision(d) if d.fired_rules.len() >= 2 => Some(d.step),
            _ => None,
        })
        .expect("a step with two or more fired rules");
    (frames, k)
}

fn fields(v: &Value) -> Vec<String> {
    v["first_divergence"]["fields"]
        .as_array()
        .expect("fields")
        .iter()
        .map(|f| f["field"].as_str().unwrap_or_default().to_string())
        .collect()
}

fn divergent_steps(v: &Value) -> Vec<u64> {
    v["divergences"]
        .as_array()
        .expect("divergences")
        .iter()
        .map(|d| d["step"].as_u64().expect("step"))
        .collect()
}

#[test]
fn identical_recordings_are_the_same_and_exit_0_with_fail_on_change() {
    let dir = tempfile::tempdir().unwrap();
    let frames = frames_of(&setup(Approach::Default, 8, 1));
    let (a, b) = (p(dir.path(), "a.mcap"), p(dir.path(), "b.mcap"));
    write(&a, &frames);
    write(&b, &frames);
    let (c, v, err) = diff_json(&a, &b, &["--fail-on-change"]);
    assert_eq!(c, 0, "{err}");
    let v = v.unwrap();
    assert_eq!(v["same"], true);
    assert!(v["first_divergence"].is_null());
    let decisions = frames
        .iter()
        .filter(|f| matches!(f, Frame::Decision(_)))
        .count();
    assert_eq!(v["aligned_steps"].as_u64(), Some(decisions as u64));
    // Text form as well.
    let o = navrec(&["diff", &a.to_string_lossy(), &b.to_string_lossy()]);
    assert_eq!(code(&o), 0);
    assert!(stdout(&o).contains("same:"), "{}", stdout(&o));
}

#[test]
fn a_changed_rule_strength_is_the_first_and_only_divergence() {
    let dir = tempfile::tempdir().unwrap();
    let (frames, k) = flc_frames();
    let mut edited = frames.clone();
    decision_mut(&mut edited, k).fired_rules[1].strength += 0.01;
    let (a, b) = (p(dir.path(), "a.mcap"), p(dir.path(), "b.mcap"));
    write(&a, &frames);
    write(&b, &edited);
    let (c, v, err) = diff_json(&a, &b, &["--fail-on-change"]);
    assert_eq!(c, 1, "{err}");
    let v = v.unwrap();
    assert_eq!(v["same"], false);
    assert_eq!(v["first_divergence"]["step"], k);
    assert_eq!(fields(&v), vec!["fired_rules"]);
    assert_eq!(
        v["first_divergence"]["fields"][0]["path"],
        ".fired_rules[1].strength"
    );
    assert_eq!(divergent_steps(&v), vec![k as u64]);
    // Without --fail-on-change a difference still exits 0.
    let (c, _, _) = diff_json(&a, &b, &[]);
    assert_eq!(c, 0);
}

#[test]
fn edits_at_two_steps_report_the_earlier_first_and_both() {
    let dir = tempfile::tempdir().unwrap();
    let (frames, k) = flc_frames();
    let mut edited = frames.clone();
    let steps = frames
        .iter()
        .filter(|f| matches!(f, Frame::Decision(_)))
        .count() as u32;
    assert!(steps > k + 2, "run too short");
    let late = k + 2;
    // Later edit: the critical obstacle; earlier edit: the acceleration output.
    decision_mut(&mut edited, late).critical = Some(99);
    decision_mut(&mut edited, k).outputs.accel += 0.001;
    let (a, b) = (p(dir.path(), "a.mcap"), p(dir.path(), "b.mcap"));
    write(&a, &frames);
    write(&b, &edited);
    let (c, v, err) = diff_json(&a, &b, &["--fail-on-change"]);
    assert_eq!(c, 1, "{err}");
    let v = v.unwrap();
    assert_eq!(v["first_divergence"]["step"], k);
    assert_eq!(fields(&v), vec!["outputs"]);
    assert_eq!(divergent_steps(&v), vec![k as u64, late as u64]);
    let later = &v["divergences"][1]["fields"];
    assert_eq!(later[0]["field"], "critical");
    assert!(later[0]["text"].as_str().unwrap().contains("obstacle 99"));
}

#[test]
fn a_changed_constraint_check_and_stall_kind_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let frames = frames_of(&setup(Approach::Default, 8, 1));
    let mut edited = frames.clone();
    let k = 2;
    for f in edited.iter_mut() {
        match f {
            Frame::Constraints(c) if c.step == k => c.checks[0].value += 1.0,
            Frame::Decision(d) if d.step == k + 1 => d.kind = StepKind::StallNoFreeDirection,
            _ => {}
        }
    }
    let (a, b) = (p(dir.path(), "a.mcap"), p(dir.path(), "b.mcap"));
    write(&a, &frames);
    write(&b, &edited);
    let (c, v, err) = diff_json(&a, &b, &["--fail-on-change"]);
    assert_eq!(c, 1, "{err}");
    let v = v.unwrap();
    assert_eq!(v["first_divergence"]["step"], k);
    assert_eq!(fields(&v), vec!["constraints"]);
    assert_eq!(v["divergences"][1]["step"], k + 1);
    assert_eq!(v["divergences"][1]["fields"][0]["field"], "final");
}

#[test]
fn tolerance_and_cpu_times() {
    let dir = tempfile::tempdir().unwrap();
    let (frames, k) = flc_frames();
    let mut nudged = frames.clone();
    decision_mut(&mut nudged, k).outputs.deviation_deg += 1e-6;
    let mut timed = frames.clone();
    for f in timed.iter_mut() {
        if let Frame::Decision(d) = f {
            d.cpu_time_ns = 12345 + d.step as u64;
        }
        if let Frame::Summary(s) = f {
            s.cpu_time_ns_mean = 12345.0;
            s.cpu_time_ns_max = 12399;
        }
    }
    let (a, b, t) = (
        p(dir.path(), "a.mcap"),
        p(dir.path(), "b.mcap"),
        p(dir.path(), "t.mcap"),
    );
    write(&a, &frames);
    write(&b, &nudged);
    write(&t, &timed);
    assert_eq!(diff_json(&a, &b, &["--fail-on-change"]).0, 1);
    let (c, v, _) = diff_json(&a, &b, &["--fail-on-change", "--tolerance", "1e-3"]);
    assert_eq!(c, 0);
    assert_eq!(v.unwrap()["same"], true);
    // CPU times are ignored by default, compared on request.
    assert_eq!(diff_json(&a, &t, &["--fail-on-change"]).0, 0);
    let (c, v, _) = diff_json(&a, &t, &["--fail-on-change", "--include-cpu"]);
    assert_eq!(c, 1);
    assert_eq!(fields(&v.unwrap()), vec!["cpu"]);
}

#[test]
fn two_approaches_first_diverge_at_the_first_critical_obstacle() {
    let dir = tempfile::tempdir().unwrap();
    let sa = setup(Approach::Default, 8, 3);
    let sb = setup(Approach::Flc, 8, 3);
    let fa = frames_of(&sa);
    // Expected: both follow the no-obstacle default (deviation 0, maximum acceleration)
    // until the first critical obstacle, where the FLC fires rules and the default does not.
    let expected = fa
        .iter()
        .find_map(|f| match f {
            Frame::Decision(d) if d.critical.is_some() => Some(d.step),
            _ => None,
        })
        .expect("a critical obstacle in the default run");
    let (a, b) = (p(dir.path(), "default.mcap"), p(dir.path(), "flc.mcap"));
    write(&a, &fa);
    record(&sb, &b);
    let (c, v, err) = diff_json(&a, &b, &["--fail-on-change"]);
    assert_eq!(c, 1, "{err}");
    let v = v.unwrap();
    assert_eq!(v["first_divergence"]["step"], expected);
    let f = fields(&v);
    assert!(f.contains(&"fired_rules".to_string()), "{f:?}");
    assert!(!f.contains(&"critical".to_string()), "{f:?}");
    assert!(!f.contains(&"position".to_string()), "{f:?}");
    assert!(v["config_differences"]
        .as_array()
        .unwrap()
        .iter()
        .any(|d| d.as_str().unwrap().starts_with("approach: ")));
    let text = v["explanation"].as_str().unwrap();
    assert!(
        text.starts_with(&format!("at step {expected} both saw obstacle")),
        "{text}"
    );
    assert!(text.contains("flc fired "), "{text}");
    assert!(text.contains("default kept maximum acceleration"), "{text}");
    // Steps are aligned by number: those in both, and those in one run only.
    let steps = |r: &std::path::Path| -> Vec<u64> {
        navrec::record::Recording::read(r)
            .unwrap()
            .decisions
            .iter()
            .map(|d| u64::from(d.step))
            .collect()
    };
    let (ka, kb) = (steps(&a), steps(&b));
    let both = ka.iter().filter(|k| kb.contains(k)).count();
    assert_eq!(v["aligned_steps"].as_u64(), Some(both as u64));
    let only = |v: &Value| -> Vec<u64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|k| k.as_u64().unwrap())
            .collect()
    };
    let only_a: Vec<u64> = ka.iter().copied().filter(|k| !kb.contains(k)).collect();
    let only_b: Vec<u64> = kb.iter().copied().filter(|k| !ka.contains(k)).collect();
    assert_eq!(only(&v["only_in_a"]), only_a);
    assert_eq!(only(&v["only_in_b"]), only_b);
}

#[test]
fn different_scenarios_are_refused_unless_forced() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (p(dir.path(), "s1.mcap"), p(dir.path(), "s2.mcap"));
    record(&setup(Approach::Default, 8, 1), &a);
    record(&setup(Approach::Default, 8, 2), &b);
    let (c, v, err) = diff_json(&a, &b, &["--fail-on-change"]);
    assert_eq!(c, 2);
    assert!(v.is_none());
    assert!(err.contains("different scenarios"), "{err}");
    assert!(err.contains("scenario.seed: 1 vs 2"), "{err}");
    assert!(err.contains("--force"), "{err}");
    let (c, v, err) = diff_json(&a, &b, &["--fail-on-change", "--force"]);
    assert_eq!(c, 1, "{err}");
    assert!(!v.unwrap()["scenario_differences"]
        .as_array()
        .unwrap()
        .is_empty());
}

#[test]
fn different_model_parameters_are_refused_naming_the_parameter() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (p(dir.path(), "a.mcap"), p(dir.path(), "b.mcap"));
    let sa = setup(Approach::Default, 8, 1);
    let mut sb = sa.clone();
    sb.model.avoidance_max_deg = 60.0;
    record(&sa, &a);
    record(&sb, &b);
    let (c, _, err) = diff_json(&a, &b, &[]);
    assert_eq!(c, 2);
    assert!(err.contains("model.avoidance_max_deg: 90 vs 60"), "{err}");
}

#[test]
fn bad_input_exits_2_with_a_clear_message() {
    let dir = tempfile::tempdir().unwrap();
    let frames = frames_of(&setup(Approach::Default, 4, 1));
    let good = p(dir.path(), "good.mcap");
    write(&good, &frames);
    let bytes = std::fs::read(&good).unwrap();
    let truncated = p(dir.path(), "truncated.mcap");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    let foreign = p(dir.path(), "foreign.mcap");
    std::fs::write(&foreign, b"this is not a recording\n").unwrap();
    let mut newer = frames.clone();
    let mut older = frames.clone();
    for (fs, v) in [(&mut newer, 99), (&mut older, 0)] {
        for f in fs.iter_mut() {
            if let Frame::Config(c) = f {
                c.format_version = v;
            }
        }
    }
    let (newer_p, older_p) = (p(dir.path(), "newer.mcap"), p(dir.path(), "older.mcap"));
    write(&newer_p, &newer);
    write(&older_p, &older);
    let missing = p(dir.path(), "missing.mcap");
    let versions = format!(
        "different format versions ({} and 0)",
        navrec::frame::FORMAT_VERSION
    );
    let cases = [
        (&truncated, "truncated"),
        (&foreign, "not an MCAP file"),
        (&newer_p, "newer than this navrec supports"),
        (&older_p, versions.as_str()),
        (&missing, "missing.mcap"),
    ];
    for (bad, msg) in cases {
        let (c, v, err) = diff_json(&good, bad, &["--fail-on-change"]);
        assert_eq!(c, 2, "{}: {err}", bad.display());
        assert!(v.is_none());
        assert!(err.contains(msg), "{}: {err}", bad.display());
        assert!(!err.contains("panicked"), "{err}");
    }
    let o = navrec(&[
        "diff",
        &good.to_string_lossy(),
        &good.to_string_lossy(),
        "--tolerance=-1",
    ]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("--tolerance"), "{}", stderr(&o));
}

#[test]
fn diff_json_matches_its_schema() {
    let dir = tempfile::tempdir().unwrap();
    let (frames, k) = flc_frames();
    let mut edited = frames.clone();
    decision_mut(&mut edited, k).critical = None;
    let (a, b) = (p(dir.path(), "a.mcap"), p(dir.path(), "b.mcap"));
    write(&a, &frames);
    write(&b, &edited);
    let (_, v, _) = diff_json(&a, &b, &[]);
    let v = v.unwrap();
    let schemas = dir.path().join("schemas");
    let o = navrec(&["schemas", "--out", &schemas.to_string_lossy()]);
    assert_eq!(code(&o), 0);
    let schema: Value =
        serde_json::from_str(&std::fs::read_to_string(schemas.join("diff.schema.json")).unwrap())
            .unwrap();
    let validator = jsonschema::validator_for(&schema).expect("valid schema");
    let errors: Vec<String> = validator.iter_errors(&v).map(|e| e.to_string()).collect();
    assert!(errors.is_empty(), "{errors:?}");
}

/// `diff --json` names each topic's first differing message by its index on the topic and
/// its time: one message of every topic but the config and the summary altered at
/// a known index, every other message the same.
#[test]
fn diff_json_gives_each_topics_first_differing_message_at_its_index() {
    let dir = tempfile::tempdir().unwrap();
    // A run with eight events.
    let frames = frames_of(&setup(Approach::Flc, 16, 3));
    let mut edited = frames.clone();
    let count = |topic: &str| frames.iter().filter(|f| f.topic() == topic).count();
    let events = count(navrec::frame::topics::EVENTS);
    assert!(events >= 4, "{events} events");
    // (topic, index of the altered message, its time)
    let mut altered: Vec<(&str, usize, f64)> = Vec::new();
    let mut seen: std::collections::BTreeMap<&str, usize> = Default::default();
    for f in edited.iter_mut() {
        let topic = f.topic();
        let i = *seen.entry(topic).and_modify(|n| *n += 1).or_insert(0);
        let t = match f {
            Frame::Obstacles(m) if i == 3 => {
                m.obstacles[0].x += 0.001;
                m.t
            }
            Frame::RobotState(m) if i == 5 => {
                m.x += 0.001;
                m.t
            }
            Frame::Decision(m) if i == 2 => {
                m.outputs.accel += 0.001;
                m.t
            }
            Frame::Constraints(m) if i == 4 => {
                m.checks[0].value += 0.001;
                m.t
            }
            Frame::Event(m) if i == 2 => {
                m.detail.push_str(" (edited)");
                m.t
            }
            _ => continue,
        };
        altered.push((topic, i, t));
    }
    assert_eq!(altered.len(), 5, "{altered:?}");
    let (a, b) = (p(dir.path(), "a.mcap"), p(dir.path(), "b.mcap"));
    write(&a, &frames);
    write(&b, &edited);
    let (_, v, err) = diff_json(&a, &b, &[]);
    let v = v.unwrap_or_else(|| panic!("{err}"));
    let topics = v["topics"].as_array().unwrap();
    assert_eq!(topics.len(), 7);
    for t in topics {
        let name = t["topic"].as_str().unwrap();
        assert_eq!(t["count_a"], count(name), "{name}");
        match altered.iter().find(|x| x.0 == name) {
            Some(&(_, index, time)) => {
                assert_eq!(t["differing"], 1, "{name}: {t}");
                assert_eq!(t["first"]["index"], index, "{name}: {t}");
                assert_eq!(t["first"]["t"].as_f64(), Some(time), "{name}: {t}");
            }
            None => {
                assert_eq!(t["differing"], 0, "{name}: {t}");
                assert!(t["first"].is_null(), "{name}: {t}");
            }
        }
    }
}

#[test]
fn a_pair_that_differs_only_outside_the_decisions_is_not_the_same() {
    let dir = tempfile::tempdir().unwrap();
    let frames = frames_of(&setup(Approach::Default, 8, 1));
    let a = p(dir.path(), "a.mcap");
    write(&a, &frames);
    // One robot state moved by 1 mm, and (in another pair) one obstacle: every decision,
    // constraint and event as it was.
    type Edit = fn(&mut Frame) -> bool;
    let edits: [(&str, Edit); 2] = [
        (navrec::frame::topics::ROBOT_STATE, |f| match f {
            Frame::RobotState(m) if m.t > 0.0 => {
                m.x += 0.001;
                true
            }
            _ => false,
        }),
        (navrec::frame::topics::OBSTACLES, |f| match f {
            Frame::Obstacles(m) => {
                m.obstacles[0].y += 0.001;
                true
            }
            _ => false,
        }),
    ];
    for (topic, edit) in edits {
        let mut edited = frames.clone();
        assert!(edited.iter_mut().any(edit), "{topic}");
        let b = p(dir.path(), "b.mcap");
        write(&b, &edited);
        let (c, v, err) = diff_json(&a, &b, &["--fail-on-change"]);
        let v = v.unwrap_or_else(|| panic!("{err}"));
        assert_eq!(v["same"], false, "{topic}: {v}");
        assert_eq!(
            c, 1,
            "{topic}: --fail-on-change exits 1 on any difference: {err}"
        );
        assert!(v["first_divergence"].is_null(), "{topic}: no step differs");
        assert!(v["divergences"].as_array().unwrap().is_empty(), "{topic}");
        for t in v["topics"].as_array().unwrap() {
            let want = u64::from(t["topic"] == topic);
            assert_eq!(t["differing"].as_u64(), Some(want), "{topic}: {t}");
        }
    }
}

/// The checks of a turning step and of a straight one (a turn adds the curvature and turn
/// speed checks), from one run of the default behaviour.
fn turning_and_straight_checks() -> (Vec<Frame>, u32, Vec<navrec::robot::ConstraintCheck>) {
    let frames = frames_of(&setup(Approach::Default, 16, 1_000_000));
    let checks = |turning: bool| {
        frames
            .iter()
            .find_map(|f| match f {
                Frame::Constraints(c)
                    if !c.plan_rejected
                        && c.checks.iter().any(|k| k.name == "curvature_speed_mps") == turning =>
                {
                    Some((c.step, c.checks.clone()))
                }
                _ => None,
            })
            .expect("a turning and a straight step")
    };
    let (k, _) = checks(true);
    let (_, straight) = checks(false);
    (frames, k, straight)
}

#[test]
fn issue_14_constraint_checks_are_matched_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let (frames, k, straight) = turning_and_straight_checks();
    let mut edited = frames.clone();
    let mut turning = Vec::new();
    for f in edited.iter_mut() {
        if let Frame::Constraints(c) = f {
            if c.step == k {
                turning = c.checks.clone();
                c.checks = straight.clone();
            }
        }
    }
    let (a, b) = (p(dir.path(), "a.mcap"), p(dir.path(), "b.mcap"));
    write(&a, &frames);
    write(&b, &edited);
    let (c, v, err) = diff_json(&a, &b, &["--fail-on-change"]);
    assert_eq!(c, 1, "{err}");
    let v = v.unwrap();
    let step = v["divergences"]
        .as_array()
        .unwrap()
        .iter()
        .find(|d| d["step"] == k)
        .expect("the edited step diverges");
    let text = step["fields"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["field"] == "constraints")
        .expect("constraints differ")["text"]
        .as_str()
        .unwrap()
        .to_string();
    let fmt = |c: &navrec::robot::ConstraintCheck| {
        format!("{:.4}{}", c.value, if c.ok { "" } else { " (violated)" })
    };
    let mut only_a = Vec::new();
    for ca in &turning {
        match straight.iter().find(|cb| cb.name == ca.name) {
            Some(cb) if (ca.value - cb.value).abs() > 1e-9 || ca.ok != cb.ok => {
                let want = format!("{} {} vs {}", ca.name, fmt(ca), fmt(cb));
                assert!(text.contains(&want), "{want:?} not in {text:?}");
            }
            Some(_) => assert!(!text.contains(&format!("{} ", ca.name)), "{text}"),
            None => only_a.push(format!("{} {}", ca.name, fmt(ca))),
        }
    }
    assert!(
        !only_a.is_empty(),
        "the turning step has no checks of its own"
    );
    let want = format!("only in A: {}", only_a.join(", "));
    assert!(text.contains(&want), "{want:?} not in {text:?}");
    assert!(!text.contains("only in B"), "{text}");
}

#[test]
fn issue_14_a_robot_that_kept_its_heading_is_not_said_to_turn_straight() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (p(dir.path(), "default.mcap"), p(dir.path(), "flc.mcap"));
    record(&setup(Approach::Default, 8, 3), &a);
    record(&setup(Approach::Flc, 8, 3), &b);
    let (_, v, err) = diff_json(&a, &b, &[]);
    let text = v.expect(&err)["explanation"].as_str().unwrap().to_string();
    assert!(!text.contains("turned straight"), "{text}");
    assert!(
        text.contains("kept its heading") || text.contains("toward G"),
        "{text}"
    );
}
