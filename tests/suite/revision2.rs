//! Model revision 2 (docs/MODEL.md, Revision 2): the `single` avoidance scheme, the contact
//! policies and the `all` view the report derives from `paper` recordings, and recordings of
//! format 1 still reading with the options they ran under.

use crate::common;
use common::*;

use navrec::control::Approach;
use navrec::experiment::report::all_contacts_view;
use navrec::frame::{EventKind, Frame, Outcome, StepKind};
use navrec::params::{AvoidanceMode, ContactPolicy, Prediction};
use navrec::record::Recording;
use navrec::world::{Obstacle, Scenario};

fn custom(obstacles: Vec<Obstacle>) -> Scenario {
    Scenario {
        case: obstacles.len(),
        seed: None,
        obstacles,
    }
}

fn ob(id: u32, x: f64, y: f64, vx: f64, vy: f64, radius: f64) -> Obstacle {
    Obstacle {
        id,
        x,
        y,
        vx,
        vy,
        radius,
    }
}

/// Two obstacles parked side by side across the diagonal ahead of the robot: the critical
/// one is cleared by a correction that runs into the other.
fn two_wall_scenario() -> Scenario {
    // The diagonal S-G passes (4, 4); the robot's first step covers about 3 m of it.
    custom(vec![
        ob(0, 3.1, 3.1, 0.0, 0.0, 0.45),
        ob(1, 3.9, 2.1, 0.0, 0.0, 0.6),
        ob(2, 2.1, 3.9, 0.0, 0.0, 0.6),
    ])
}

fn run_with(s: Scenario, avoidance: AvoidanceMode) -> Vec<Frame> {
    let mut setup = common::setup(Approach::Default, 0, 1);
    setup.scenario = s;
    setup.model.avoidance = avoidance;
    frames_of(&setup)
}

fn decisions(frames: &[Frame]) -> Vec<&navrec::frame::DecisionMsg> {
    frames
        .iter()
        .filter_map(|f| match f {
            Frame::Decision(d) => Some(d.as_ref()),
            _ => None,
        })
        .collect()
}

#[test]
fn single_stalls_where_the_correction_runs_into_a_second_obstacle_and_all_finds_a_path() {
    let single = run_with(two_wall_scenario(), AvoidanceMode::Single);
    let d0 = decisions(&single)[0];
    assert_eq!(d0.kind, StepKind::StallNoFreeDirection, "{d0:?}");
    assert!(
        !d0.avoidance.verify_conflicts.is_empty(),
        "the stall comes from the check against every obstacle: {:?}",
        d0.avoidance
    );
    let all = run_with(two_wall_scenario(), AvoidanceMode::All);
    let a0 = decisions(&all)[0];
    assert!(
        matches!(a0.kind, StepKind::Move | StepKind::FinalApproach),
        "all finds a free direction: {a0:?}"
    );
    assert!(a0.avoidance.correction_applied);
}

#[test]
fn a_hit_from_behind_is_ignored_under_paper_and_ends_the_run_under_all() {
    // An obstacle overtakes the robot from behind along the diagonal.
    let s = custom(vec![ob(
        0,
        0.45,
        0.45,
        0.2 / 2f64.sqrt() * 1.9,
        0.2 / 2f64.sqrt() * 1.9,
        0.3,
    )]);
    let run = |contacts| {
        let mut setup = common::setup(Approach::Default, 0, 1);
        setup.scenario = s.clone();
        setup.model.contacts = contacts;
        frames_of(&setup)
    };
    let summary = |f: &[Frame]| {
        f.iter()
            .find_map(|f| match f {
                Frame::Summary(s) => Some(s.clone()),
                _ => None,
            })
            .unwrap()
    };
    let paper = run(ContactPolicy::Paper);
    let ignored: Vec<_> = paper
        .iter()
        .filter_map(|f| match f {
            Frame::Event(e) if e.kind == EventKind::IgnoredContact => Some(e.clone()),
            _ => None,
        })
        .collect();
    assert!(
        !ignored.is_empty(),
        "the overtaking obstacle touches the robot"
    );
    assert_ne!(summary(&paper).outcome, Outcome::Collision);
    let all = run(ContactPolicy::All);
    let sa = summary(&all);
    assert_eq!(sa.outcome, Outcome::Collision);
    let c = sa.collision.unwrap();
    assert!(c.from_behind || !c.robot_moving, "{c:?}");
    assert_eq!(
        c.t, ignored[0].t,
        "the all run ends at the paper run's first contact"
    );
}

#[test]
fn the_derived_all_view_equals_real_all_runs() {
    let d = tmpdir();
    let mut derived_collisions = 0;
    for seed in 1_000_000..1_000_012u64 {
        for approach in [Approach::Default, Approach::Flc] {
            let mut s = common::setup(approach, 16, seed);
            s.model.contacts = ContactPolicy::Paper;
            let paper_path = d.path().join(format!("paper-{approach}-{seed}.mcap"));
            record(&s, &paper_path);
            s.model.contacts = ContactPolicy::All;
            let all_path = d.path().join(format!("all-{approach}-{seed}.mcap"));
            record(&s, &all_path);
            let paper = Recording::read(&paper_path).unwrap();
            let all = Recording::read(&all_path).unwrap();
            let (outcome, _) = all_contacts_view(&paper, None);
            assert_eq!(outcome, all.summary.outcome, "{approach} seed {seed}");
            if outcome == Outcome::Reached {
                assert_eq!(
                    paper.summary.travel_time_s, all.summary.travel_time_s,
                    "{approach} seed {seed}"
                );
            }
            if paper.summary.outcome != outcome {
                derived_collisions += 1;
            }
        }
    }
    assert!(
        derived_collisions > 0,
        "no run in the sample was changed by the contact policy; the test checks nothing"
    );
}

#[test]
fn wall_prediction_is_recorded_and_changes_decisions() {
    // Same scenarios under both predictions: at least one decision differs, and the
    // configuration says which ran.
    let mut changed = 0;
    for seed in 1_000_000..1_000_010u64 {
        let mut s = common::setup(Approach::Default, 16, seed);
        s.model.prediction = Prediction::Walls;
        let a = frames_of(&s);
        s.model.prediction = Prediction::Straight;
        let b = frames_of(&s);
        if decisions(&a) != decisions(&b) {
            changed += 1;
        }
        let config = |f: &[Frame]| match &f[0] {
            Frame::Config(c) => c.prediction,
            _ => panic!("config first"),
        };
        assert_eq!(config(&a), Prediction::Walls);
        assert_eq!(config(&b), Prediction::Straight);
    }
    assert!(changed > 0, "prediction never mattered in 10 scenarios");
}

#[test]
fn format_1_recordings_still_read_with_the_options_they_ran_under() {
    let dir = root().join("tests/fixtures/format1");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "mcap") {
            continue;
        }
        n += 1;
        let r = Recording::read(&p).unwrap();
        assert_eq!(r.config.format_version, 1);
        assert_eq!(r.config.model.prediction, Prediction::Straight);
        assert_eq!(r.config.model.avoidance, AvoidanceMode::All);
        let path = p.to_string_lossy().to_string();
        for args in [
            vec!["inspect", &path],
            vec!["explain", &path],
            vec!["diff", &path, &path],
        ] {
            let o = navrec(&args);
            assert_eq!(code(&o), 0, "{args:?}: {}", stderr(&o));
        }
        let o = navrec(&["inspect", &path, "--json"]);
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let text = v.to_string();
        assert!(
            text.contains("\"straight\""),
            "inspect shows the prediction: {text}"
        );
    }
    assert!(n >= 5, "format-1 fixtures missing");
    // Replay to a file and report over a directory of them.
    let d = tmpdir();
    let rrd = d.path().join("f1.rrd");
    let files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
        .map(|p| p.to_string_lossy().to_string())
        .collect();
    let mut args = vec!["replay"];
    args.extend(files.iter().map(|s| s.as_str()));
    let rrd_s = rrd.to_string_lossy().to_string();
    args.extend(["--save", &rrd_s]);
    let o = navrec(&args);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let rep = d.path().join("rep");
    std::fs::create_dir_all(&rep).unwrap();
    for f in &files {
        let p = std::path::Path::new(f);
        std::fs::copy(p, rep.join(p.file_name().unwrap())).unwrap();
    }
    let o = navrec(&["report", &rep.to_string_lossy()]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
}

#[test]
fn a_format_1_knowledge_base_loads_with_its_bottom_anchoring() {
    let kb = root().join("tests/fixtures/format1/ga-flc-n8.kb-v1.json");
    let d = tmpdir();
    let o = navrec(&[
        "record",
        "-a",
        "ga-flc",
        "-n",
        "8",
        "-s",
        "1000000",
        "--kb",
        &kb.to_string_lossy(),
        "-o",
        &d.path().join("x.mcap").to_string_lossy(),
    ]);
    // The run itself may go anywhere; it must load and warn about the options.
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("trained under other options"),
        "{}",
        stderr(&o)
    ); // And the controller it loads keeps revision 1's bottom anchoring.
    let loaded = navrec::train::kb::load(&kb, Approach::GaFlc).unwrap();
    match loaded.controller {
        navrec::control::Controller::Flc(flc) => {
            assert_eq!(
                flc.params.accel_anchor,
                navrec::control::AccelAnchor::Bottom
            )
        }
        other => panic!("a ga-flc knowledge base loads an FLC, not {other:?}"),
    }
}
