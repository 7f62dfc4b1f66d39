//! The model's parameters: the paper's figures derived from them, the closed choices' names,
//! revision 1's model and what a recording leaves out.

use super::*;

#[test]
fn motor_limit_matches_spec() {
    let p = RobotParams::default();
    assert!(
        (p.motor_accel_limit() - 0.0748).abs() < 5e-5,
        "{}",
        p.motor_accel_limit()
    );
    assert!((p.radius_m - 0.0501).abs() < 1e-4);
    let m = ModelParams::default();
    assert!((m.extended_radius(&p) - 3.2).abs() < 1e-12);
}

#[test]
fn the_robots_limits_and_speeds_follow_its_parameters() {
    let p = RobotParams::default();
    // mu_f g: 0.5 x 9.81.
    assert!((p.sliding_limit() - 4.905).abs() < 1e-12);
    // v = a dT / 4: 0.05 x 16 / 4 = 0.2 m/s, 0.02 x 16 / 4 = 0.08 m/s.
    assert!((p.cruise_speed(0.05) - 0.2).abs() < 1e-12);
    assert!((p.cruise_speed(0.02) - 0.08).abs() < 1e-12);
    // Eq. 6 by its factors: doubling the power doubles the bound, doubling the mass halves it.
    let strong = RobotParams {
        motor_power_w: 2.0 * p.motor_power_w,
        ..p.clone()
    };
    let heavy = RobotParams {
        mass_kg: 2.0 * p.mass_kg,
        ..p.clone()
    };
    assert!((strong.motor_accel_limit() - 2.0 * p.motor_accel_limit()).abs() < 1e-12);
    assert!((heavy.motor_accel_limit() - p.motor_accel_limit() / 2.0).abs() < 1e-12);
    // 60 x 4.55 / (2 pi x 0.0215 x 7.5 x 0.5 x 7200).
    let want = 273.0 / (std::f64::consts::TAU * 0.0215 * 7.5 * 0.5 * 7200.0);
    assert!((p.motor_accel_limit() - want).abs() < 1e-15);
}

#[test]
fn the_time_limit_the_sensing_range_and_the_largest_correction() {
    let p = RobotParams::default();
    let m = ModelParams::default();
    // The alignment (dT / 4) and 20 steps of 16 s.
    assert_eq!(m.time_limit(&p), 324.0);
    let short = ModelParams {
        max_steps: 10,
        ..m.clone()
    };
    assert_eq!(short.time_limit(&p), 164.0);
    // Approach 7 senses R_ext unless told otherwise.
    assert!((m.vo_range(&p) - 3.2).abs() < 1e-12);
    let told = ModelParams {
        velocity_obstacle: VoParams {
            range_m: Some(1.5),
            ..VoParams::default()
        },
        ..m.clone()
    };
    assert_eq!(told.vo_range(&p), 1.5);
    // Every scheme tries up to avoidance_max_deg, `none` tries nothing.
    for mode in AvoidanceMode::ALL {
        let with = ModelParams {
            avoidance: mode,
            avoidance_max_deg: 45.0,
            ..m.clone()
        };
        let want = if mode == AvoidanceMode::NoCorrection {
            0.0
        } else {
            45.0
        };
        assert_eq!(with.largest_correction_deg(), want, "{mode}");
    }
}

/// `v` as its JSON string, its `Display` and (when it has one) its `name`.
fn names<T: Serialize + std::fmt::Display>(v: T, name: Option<&str>) -> (String, String) {
    let json = serde_json::to_string(&v).unwrap();
    let shown = v.to_string();
    assert_eq!(json, format!("\"{shown}\""), "JSON and Display differ");
    if let Some(n) = name {
        assert_eq!(n, shown, "name and Display differ");
    }
    (shown, json)
}

#[test]
fn every_closed_choice_is_named_as_its_option_value() {
    let avoidance: Vec<String> = AvoidanceMode::ALL
        .iter()
        .map(|&m| names(m, Some(m.name())).0)
        .collect();
    assert_eq!(avoidance, ["single", "critical", "all", "tangent", "none"]);
    let verifies: Vec<bool> = AvoidanceMode::ALL
        .iter()
        .map(|m| m.verifies_everyone())
        .collect();
    assert_eq!(verifies, [true, false, false, true, true]);
    let prediction: Vec<String> = [Prediction::Walls, Prediction::Straight]
        .into_iter()
        .map(|p| names(p, Some(p.name())).0)
        .collect();
    assert_eq!(prediction, ["walls", "straight"]);
    let anchor: Vec<String> = [AccelAnchor::Top, AccelAnchor::Bottom]
        .into_iter()
        .map(|a| names(a, None).0)
        .collect();
    assert_eq!(anchor, ["top", "bottom"]);
    let contacts: Vec<String> = [ContactPolicy::Paper, ContactPolicy::All]
        .into_iter()
        .map(|c| names(c, None).0)
        .collect();
    assert_eq!(contacts, ["paper", "all"]);
    let conflict: Vec<String> = [ConflictTest::Clearance, ConflictTest::SamePoint]
        .into_iter()
        .map(|c| names(c, Some(c.name())).0)
        .collect();
    assert_eq!(conflict, ["clearance", "same-point"]);
    let distance: Vec<String> = [DistanceInput::Gap, DistanceInput::Centre]
        .into_iter()
        .map(|d| names(d, Some(d.name())).0)
        .collect();
    assert_eq!(distance, ["gap", "centre"]);
    assert!(RunMode::Recorded.is_recorded());
    assert!(!RunMode::Unrecorded.is_recorded());
}

#[test]
fn revision_1s_model_and_a_recording_that_lacks_the_later_fields() {
    let r1 = ModelParams::revision1();
    assert_eq!(
        (r1.avoidance, r1.prediction, r1.accel_anchor, r1.contacts),
        (
            AvoidanceMode::All,
            Prediction::Straight,
            AccelAnchor::Bottom,
            ContactPolicy::All
        )
    );
    // Everything else is the default.
    let back = ModelParams {
        avoidance: AvoidanceMode::Single,
        prediction: Prediction::Walls,
        accel_anchor: AccelAnchor::Top,
        contacts: ContactPolicy::Paper,
        ..r1.clone()
    };
    assert_eq!(back, ModelParams::default());
    // A format 1 model has no prediction or anchoring: it ran revision 1's.
    let mut json = serde_json::to_value(ModelParams::default()).unwrap();
    let o = json.as_object_mut().unwrap();
    for key in ["prediction", "accel_anchor", "velocity_obstacle", "world"] {
        o.remove(key).expect(key);
    }
    let m: ModelParams = serde_json::from_value(json).unwrap();
    assert_eq!(m.prediction, Prediction::revision1());
    assert_eq!(m.accel_anchor, AccelAnchor::revision1());
    assert_eq!(
        (m.prediction, m.accel_anchor),
        (Prediction::Straight, AccelAnchor::Bottom)
    );
    assert_eq!(m.velocity_obstacle, VoParams::default());
    assert_eq!(m.world, WorldParams::default());
}

#[test]
fn a_recorded_model_leaves_out_the_later_choices_only_at_their_defaults() {
    let keys = |m: &ModelParams| -> Vec<String> {
        let v = serde_json::to_value(m).unwrap();
        v.as_object().unwrap().keys().cloned().collect()
    };
    let optional = [
        "accel_rules",
        "conflict",
        "same_point_tolerance_s",
        "distance_input",
    ];
    let d = ModelParams::default();
    for k in optional {
        assert!(
            !keys(&d).iter().any(|x| x == k),
            "{k} written at its default"
        );
    }
    let changed = ModelParams {
        accel_rules: AccelRules::preset("max").expect("the max preset"),
        conflict: ConflictTest::SamePoint,
        same_point_tolerance_s: 2.0,
        distance_input: DistanceInput::Centre,
        ..d.clone()
    };
    for k in optional {
        assert!(keys(&changed).iter().any(|x| x == k), "{k} left out");
    }
    // Each reads back as written, and a model without them reads their defaults.
    let json = serde_json::to_string(&changed).unwrap();
    assert_eq!(serde_json::from_str::<ModelParams>(&json).unwrap(), changed);
    let json = serde_json::to_string(&d).unwrap();
    let read: ModelParams = serde_json::from_str(&json).unwrap();
    assert_eq!(read, d);
    assert_eq!(read.same_point_tolerance_s, SAME_POINT_TOLERANCE_S);
    // A tolerance a bit off the default is written (the test compares bits).
    let near = ModelParams {
        same_point_tolerance_s: 1.0 + f64::EPSILON,
        ..d.clone()
    };
    assert!(keys(&near).iter().any(|x| x == "same_point_tolerance_s"));
}
