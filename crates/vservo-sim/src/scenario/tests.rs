//! Parsing and validation tests: every malformed input is a located,
//! explained error.

use super::*;

const EXAMPLE: &str = include_str!("../../scenarios/ibvs-4-points.toml");

fn err(text: &str) -> ScenarioError {
    Scenario::from_toml(text, "bad.toml").expect_err("must be rejected")
}

#[test]
fn the_example_parses_and_round_trips() {
    let s = Scenario::from_toml(EXAMPLE, "example.toml").expect("valid");
    assert_eq!(s.name, "ibvs-4-points");
    assert_eq!(s.control.gain, GainSpec::Constant(0.5));
    let back = Scenario::from_toml(&s.to_toml(), "round-trip.toml").expect("valid");
    assert_eq!(back, s);
}

#[test]
fn adaptive_gain_parses() {
    let text = EXAMPLE.replace("gain = 0.5", "gain = { adaptive = [4.0, 0.4, 30.0] }");
    let s = Scenario::from_toml(&text, "x.toml").expect("valid");
    assert_eq!(s.control.gain, GainSpec::Adaptive([4.0, 0.4, 30.0]));
    let back = Scenario::from_toml(&s.to_toml(), "x.toml").expect("valid");
    assert_eq!(back.control.gain, s.control.gain);
}

#[test]
fn wrong_type_names_file_line_and_key() {
    let e = err(&EXAMPLE.replace("px = 800.0", "px = \"eight hundred\""));
    assert_eq!(e.origin, "bad.toml");
    assert_eq!(e.line, Some(8));
    assert_eq!(e.key.as_deref(), Some("camera.px"));
    let shown = e.to_string();
    assert!(shown.starts_with("bad.toml:8:"), "{shown}");
}

#[test]
fn unknown_key_lists_accepted_keys() {
    let e = err(&EXAMPLE.replace("width = 640", "widht = 640"));
    assert_eq!(e.line, Some(12));
    assert!(e.message.contains("widht") && e.message.contains("width"), "{e}");
}

#[test]
fn unknown_feature_kind_lists_accepted_kinds() {
    let e = err(&EXAMPLE.replace("kind = \"point\" ", "kind = \"corner\" "));
    assert_eq!(e.key.as_deref(), Some("feature[0].kind"), "{e}");
    assert_eq!(e.line, Some(33));
    for accepted in ["point", "segment", "line", "ellipse", "moments", "theta-u"] {
        assert!(e.message.contains(accepted), "{e}");
    }
}

#[test]
fn unknown_robot_kind_lists_accepted_kinds() {
    let e = err(&EXAMPLE.replace("kind = \"free-camera\"", "kind = \"drone\""));
    assert!(e.message.contains("free-camera") && e.message.contains("pan-tilt"), "{e}");
    assert!(e.line.is_some(), "{e}");
}

#[test]
fn missing_pose_is_named() {
    let text = EXAMPLE.replace("[initial]", "[initial_pose]");
    let e = err(&text);
    assert!(e.message.contains("initial"), "{e}");
    let no_desired = EXAMPLE.replace("t = [0.0, 0.0, 0.75]\ntu_deg = [0.0, 0.0, 0.0]", "");
    let e = err(&no_desired);
    assert_eq!(e.key.as_deref(), Some("desired"), "{e}");
    assert_eq!(e.line, Some(24), "{e}");
    assert!(e.message.contains("values"), "{e}");
}

#[test]
fn point_behind_the_camera_is_named() {
    let e = err(&EXAMPLE.replace("t = [0.15, -0.1, 1.0]", "t = [0.15, -0.1, -1.0]"));
    assert_eq!(e.key.as_deref(), Some("initial"), "{e}");
    assert_eq!(e.line, Some(20));
    assert!(e.message.contains("behind the camera"), "{e}");
}

#[test]
fn semantic_errors_are_located() {
    let e = err(&EXAMPLE.replace("dt = 0.04", "dt = -0.04"));
    assert_eq!((e.key.as_deref(), e.line), (Some("dt"), Some(2)), "{e}");
    let e = err(&EXAMPLE.replace("target = 0", "target = 3"));
    assert_eq!((e.key.as_deref(), e.line), (Some("feature[0].target"), Some(34)), "{e}");
    let e = err(&EXAMPLE.replace("gain = 0.5 ", "gain = { adaptive = [0.4, 4.0, 30.0] } "));
    assert_eq!(e.key.as_deref(), Some("control.gain"), "{e}");
    let e = err(&EXAMPLE.replace("target = 0", "target = 0\nselect = [\"z\"]"));
    assert!(e.message.contains("accepted: x, y"), "{e}");
}

#[test]
fn not_toml_at_all() {
    let e = err("this is = = not toml");
    assert_eq!(e.line, Some(1));
    let e = err("");
    assert!(e.message.contains("name"), "{e}");
}

#[test]
fn missing_table_is_named() {
    let start = EXAMPLE.find("[initial]").expect("present");
    let end = EXAMPLE.find("[desired]").expect("present");
    let text = format!("{}{}", &EXAMPLE[..start], &EXAMPLE[end..]);
    let e = err(&text);
    println!("{e}");
    assert!(e.message.contains("missing field `initial`"), "{e}");
    assert!(e.message.contains("tu_deg"), "{e}");
    assert_eq!(e.key.as_deref(), Some("initial"), "{e}");
    assert_eq!(e.line, Some(1), "{e}");
    let e = err(&EXAMPLE.replace("px = 800.0\n", ""));
    println!("{e}");
    assert_eq!(e.key.as_deref(), Some("camera.px"), "{e}");
    assert_eq!(e.line, Some(6), "{e}");
}

/// Asserts `e` names the file, the key path `key`, and a line whose text
/// contains `needle`.
fn located(text: &str, e: &ScenarioError, key: &str, needle: &str) {
    assert_eq!(e.origin, "bad.toml");
    assert_eq!(e.key.as_deref(), Some(key), "{e}");
    let line = e.line.unwrap_or_else(|| panic!("no line: {e}"));
    let shown = text.lines().nth(line - 1).unwrap_or("");
    assert!(shown.contains(needle), "line {line} `{shown}` should contain `{needle}`: {e}");
    assert!(e.to_string().starts_with(&format!("bad.toml:{line}:")), "{e}");
}

fn with_robot(robot: &str) -> String {
    EXAMPLE.replace(
        "[robot]\nkind = \"free-camera\"\nmax_linear_speed = 1.0        # m/s\nmax_angular_speed_deg = 90.0  # deg/s\n",
        robot,
    )
}

#[test]
fn every_builtin_parses() {
    for b in builtin::ALL {
        Scenario::from_toml(b.text, b.name).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[test]
fn orbit_motion_keys() {
    let ok = EXAMPLE.replace(
        "[[feature]]",
        "motion = { kind = \"orbit\", center = [0.0, 0.0, 0.0], axis = [0.0, 1.0, 0.0], rate_deg = 3.0 }\n\n[[feature]]",
    );
    let s = Scenario::from_toml(&ok, "ok.toml").expect("valid");
    assert_eq!(s.targets[0].motion, Some(MotionSpec::Orbit { center: [0.0; 3], axis: [0.0, 1.0, 0.0], rate_deg: 3.0 }));
    assert_eq!(Scenario::from_toml(&s.to_toml(), "x").expect("round trip"), s);
    let e = err(&ok.replace("axis = [0.0, 1.0, 0.0]", "axis = [0.0, 0.0, 0.0]"));
    located(&ok, &e, "target[0].motion.axis", "motion");
    let e = err(&ok.replace("rate_deg = 3.0", "rate = 3.0"));
    assert!(e.message.contains("rate") && e.line.is_some(), "{e}");
    let e = err(&ok.replace("kind = \"orbit\"", "kind = \"spiral\""));
    for accepted in ["constant-velocity", "orbit", "sinusoidal"] {
        assert!(e.message.contains(accepted), "{e}");
    }
    let e = err(&ok.replace("rate_deg = 3.0", "rate_deg = \"fast\""));
    assert!(e.line.is_some(), "{e}");
}

#[test]
fn point_key_selects_one_point() {
    let ok = EXAMPLE.replace("target = 0\n", "target = 0\npoint = 3\n");
    let s = Scenario::from_toml(&ok, "ok.toml").expect("valid");
    assert_eq!(s.features[0].family.point(), Some(3));
    let e = err(&EXAMPLE.replace("target = 0\n", "target = 0\npoint = 4\n"));
    located(&ok, &e, "feature[0].point", "point = 3");
    assert!(e.message.contains("4 point(s)"), "{e}");
    let text = EXAMPLE
        .replace("target = 0\n", "target = 0\n\n[[feature]]\nkind = \"theta-u\"\nrotation = \"cd_R_c\"\npoint = 1\n");
    let e = err(&text);
    located(&text, &e, "feature[1].point", "point = 1");
    assert!(e.message.contains("depth") && e.message.contains("point3d"), "{e}");
}

#[test]
fn desired_values_are_checked() {
    let values = |v: &str| EXAMPLE.replace("t = [0.0, 0.0, 0.75]\ntu_deg = [0.0, 0.0, 0.0]", &format!("values = {v}"));
    let ok = values("[0.1, 0.1, 0.2, 0.1, 0.2, 0.2, 0.1, 0.2]");
    let s = Scenario::from_toml(&ok, "ok.toml").expect("valid");
    assert_eq!(s.desired.values.as_ref().map(Vec::len), Some(8));
    assert_eq!(s.desired_pose(), None);
    let short = values("[0.1, 0.1]");
    let e = err(&short);
    located(&short, &e, "desired.values", "values");
    assert!(e.message.contains("(8") && e.message.contains("got 2"), "{e}");
    let e = err(&ok.replace("interaction = \"current\"", "interaction = \"mean\""));
    assert_eq!(e.key.as_deref(), Some("control.interaction"), "{e}");
    assert!(e.message.contains("current"), "{e}");
    let text = ok.replace("target = 0\n", "target = 0\ndepth = \"desired\"\n");
    let e = err(&text);
    located(&text, &e, "feature[0].depth", "depth");
    let both = EXAMPLE.replace("tu_deg = [0.0, 0.0, 0.0]", "tu_deg = [0.0, 0.0, 0.0]\nvalues = [0.0]");
    let e = err(&both);
    located(&both, &e, "desired.values", "values");
    let e = err(&values("[0.1, \"x\"]"));
    assert!(e.line.is_some() && e.key.as_deref().is_some_and(|k| k.starts_with("desired")), "{e}");
}

#[test]
fn unified_camera_takes_point_features_only() {
    let unified = EXAMPLE.replace("model = \"pinhole\"", "model = \"unified\"\nxi = 0.8");
    Scenario::from_toml(&unified, "ok.toml").expect("valid");
    let text = unified.replace("kind = \"point\" ", "kind = \"polar\" ");
    let e = err(&text);
    located(&text, &e, "feature[0].kind", "polar");
    assert!(e.message.contains("unified") && e.message.contains("point3d"), "{e}");
    let e = err(&EXAMPLE.replace("model = \"pinhole\"", "model = \"pinhole\"\nxi = 0.8"));
    assert_eq!(e.key.as_deref(), Some("camera.xi"), "{e}");
    let e = err(&EXAMPLE.replace("model = \"pinhole\"", "model = \"fisheye\""));
    assert!(e.message.contains("pinhole") && e.message.contains("unified"), "{e}");
    let e = err(&unified.replace("xi = 0.8", "xi = -0.8"));
    assert_eq!(e.key.as_deref(), Some("camera.xi"), "{e}");
}

#[test]
fn secondary_tasks_are_checked() {
    let axis = format!("{EXAMPLE}\n[[secondary]]\nkind = \"optical-axis\"\nspeed = 0.05\n");
    let s = Scenario::from_toml(&axis, "ok.toml").expect("valid");
    assert_eq!(s.secondary, vec![SecondarySpec::OpticalAxis { speed: 0.05, weight: 1.0 }]);
    let e = err(&axis.replace("kind = \"optical-axis\"", "kind = \"joint-limits\"").replace("speed = 0.05", ""));
    assert_eq!(e.key.as_deref(), Some("secondary[0].kind"), "{e}");
    assert!(e.message.contains("min and max"), "{e}");
    let on_arm = format!(
        "{}\n[[secondary]]\nkind = \"optical-axis\"\nspeed = 0.05\n",
        with_robot("[robot]\nkind = \"arm\"\nmodel = \"ur5e\"\nq0_deg = [0.0, -100.0, 100.0, -90.0, -90.0, 0.0]\n")
    );
    let e = err(&on_arm);
    located(&on_arm, &e, "secondary[0].kind", "optical-axis");
    assert!(e.message.contains("free-camera"), "{e}");
    let e = err(&axis.replace("kind = \"optical-axis\"", "kind = \"avoid-obstacles\""));
    assert!(e.message.contains("optical-axis") && e.message.contains("joint-limits"), "{e}");
    let e = err(&axis.replace("speed = 0.05", "speed = 0.05\nweight = 0.0"));
    assert_eq!(e.key.as_deref(), Some("secondary[0].weight"), "{e}");
    let jl = format!(
        "{}\n[[secondary]]\nkind = \"joint-limits\"\nactivation = 0.7\n",
        with_robot("[robot]\nkind = \"arm\"\nmodel = \"puma560\"\nq0_deg = [0.0, 45.0, -180.0, 0.0, 45.0, 0.0]\n")
    );
    let e = err(&jl);
    located(&jl, &e, "secondary[0].activation", "activation");
}

#[test]
fn arm_and_eye_to_hand_specifics() {
    let arm =
        with_robot("[robot]\nkind = \"arm\"\nmodel = \"ur5e\"\nq0_deg = [0.0, -100.0, 100.0, -90.0, -90.0, 0.0]\n");
    Scenario::from_toml(&arm, "ok.toml").expect("valid");
    let e = err(&arm.replace("q0_deg = [0.0, -100.0, 100.0, -90.0, -90.0, 0.0]", "q0_deg = [0.0, 1.0]"));
    located(&arm, &e, "robot.q0_deg", "q0_deg");
    assert!(e.message.contains("6 joint values"), "{e}");
    let e = err(&arm.replace("model = \"ur5e\"", "model = \"kuka\""));
    assert!(e.message.contains("ur5e") && e.message.contains("puma560"), "{e}");
    assert!(e.line.is_some(), "{e}");
    let e = err(&arm.replace("model = \"ur5e\"\n", ""));
    assert!(e.message.contains("missing field `model`"), "{e}");
    let puma = arm.replace("model = \"ur5e\"", "model = \"puma560\"");
    let e = err(&puma);
    located(&puma, &e, "robot.q0_deg", "q0_deg");
    assert!(e.message.contains("joint 1") && e.message.contains("Puma 560"), "{e}");
    let e = err(&arm.replace("q0_deg", "e_m_o = { t = [0.0, 0.0, 0.1], tu_deg = [0.0, 0.0, 0.0] }\nq0_deg"));
    assert!(e.message.contains("e_m_o") && e.message.contains("e_m_c"), "{e}");
    let e = err(&arm.replace("q0_deg", "max_joint_speed_deg = [90.0]\nq0_deg"));
    assert_eq!(e.key.as_deref(), Some("robot.max_joint_speed_deg"), "{e}");
    let eth = with_robot(
        "[robot]\nkind = \"eye-to-hand\"\nmodel = \"puma560\"\nq0_deg = [0.0, 45.0, -180.0, 0.0, 45.0, 0.0]\ne_m_o = { t = [0.0, 0.0, 0.05], tu_deg = [0.0, 0.0, 0.0] }\n",
    );
    Scenario::from_toml(&eth, "ok.toml").expect("valid");
    let e = err(&eth.replace("t = [0.0, 0.0, 0.05], tu_deg", "t = [0.0, 0.0, \"far\"], tu_deg"));
    assert!(e.line.is_some() && e.key.as_deref().is_some_and(|k| k.starts_with("robot")), "{e}");
    let moving = eth.replace(
        "[[feature]]",
        "motion = { kind = \"sinusoidal\", axis = [1.0, 0.0, 0.0], amplitude = 0.05, frequency = 0.1 }\n\n[[feature]]",
    );
    let e = err(&moving);
    located(&moving, &e, "target[0].motion", "motion");
    let e = err(&eth.replace("e_m_o = {", "e_m_c = {"));
    assert!(e.message.contains("e_m_c") && e.message.contains("e_m_o"), "{e}");
}

#[test]
fn pan_tilt_and_unicycle_specifics() {
    let head = with_robot("[robot]\nkind = \"pan-tilt\"\nq0_deg = [10.0, -5.0]\n");
    Scenario::from_toml(&head, "ok.toml").expect("valid");
    let e = err(&head.replace("q0_deg = [10.0, -5.0]", "q0_deg = [10.0, 95.0]"));
    located(&head, &e, "robot.q0_deg", "q0_deg");
    assert!(e.message.contains("tilt in [-90, 90]"), "{e}");
    let e = err(&head.replace("q0_deg = [10.0, -5.0]", "q0_deg = [10.0]"));
    assert!(e.line.is_some(), "{e}");
    let e = err(&head.replace("q0_deg = [10.0, -5.0]", "q0_deg = [10.0, -5.0]\nmax_joint_speed_deg = [30.0, -1.0]"));
    assert_eq!(e.key.as_deref(), Some("robot.max_joint_speed_deg"), "{e}");
    let e = err(&head.replace("q0_deg", "model = \"ur5e\"\nq0_deg"));
    assert!(e.message.contains("model") && e.message.contains("q0_deg"), "{e}");
    let uni = with_robot("[robot]\nkind = \"unicycle\"\npan0_deg = 20.0\nmax_speed = [0.5, 60.0, 60.0]\n");
    Scenario::from_toml(&uni, "ok.toml").expect("valid");
    let e = err(&uni.replace("pan0_deg = 20.0", "pan0_deg = 200.0"));
    located(&uni, &e, "robot.pan0_deg", "pan0_deg");
    let e = err(&uni.replace("max_speed = [0.5, 60.0, 60.0]", "max_speed = [0.5, 0.0, 60.0]"));
    located(&uni, &e, "robot.max_speed", "max_speed");
    let e = err(&uni.replace("pan0_deg", "pan_deg"));
    assert!(e.message.contains("pan_deg") && e.message.contains("pan0_deg"), "{e}");
}

#[test]
fn target_geometry_is_checked() {
    let poly = EXAMPLE
        .replace("kind = \"points\"", "kind = \"polygon\"")
        .replace("kind = \"point\"     # one", "kind = \"moments\"     # one");
    let e = err(&poly);
    located(&poly, &e, "feature[0].kind", "moments");
    assert!(e.message.contains("principal axis"), "{e}");
    let skew = EXAMPLE.replace("[-0.1, 0.1, 0.0]]", "[-0.1, 0.1, 0.3]]");
    let skew_poly =
        skew.replace("kind = \"points\"", "kind = \"polygon\"").replace("kind = \"point\" ", "kind = \"moments\" ");
    let e = err(&skew_poly);
    located(&skew_poly, &e, "target[0].points", "points");
    assert!(e.message.contains("coplanar"), "{e}");
    let skew_moments = skew.replace("kind = \"point\" ", "kind = \"moments\" ");
    let e = err(&skew_moments);
    assert_eq!(e.key.as_deref(), Some("feature[0].target"), "{e}");
    assert!(e.message.contains("coplanar"), "{e}");
    let seg = EXAMPLE
        .replace("kind = \"points\"", "kind = \"segments\"")
        .replace(
            "points = [[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]]",
            "segments = [[[-0.1, -0.1, 0.0], [-0.1, -0.1, 0.0]]]",
        )
        .replace("kind = \"point\" ", "kind = \"segment\" ");
    let e = err(&seg);
    located(&seg, &e, "target[0].segments", "segments");
    assert!(e.message.contains("zero length"), "{e}");
}

/// The schema is a choice by `kind`: a key that belongs to another kind is
/// refused at its own line, and the message says which kinds take it.
#[test]
fn a_key_of_another_kind_is_refused_where_it_stands() {
    let text = EXAMPLE.replace("kind = \"points\"\n", "kind = \"points\"\nradius = 0.1\n");
    let e = err(&text);
    located(&text, &e, "target[0].radius", "radius = 0.1");
    assert!(e.message.contains("circle") && e.message.contains("sphere"), "{e}");

    let text = EXAMPLE.replace("target = 0\n", "target = 0\ninvariants = \"symmetric\"\n");
    let e = err(&text);
    located(&text, &e, "feature[0].invariants", "invariants");
    assert!(e.message.contains("`moments`"), "{e}");

    // `depth` only where it is used (it was silently ignored elsewhere).
    let lines = include_str!("../../scenarios/lines.toml");
    let text = lines.replacen("kind = \"line\"", "kind = \"line\"\ndepth = \"desired\"", 1);
    let e = err(&text);
    located(&text, &e, "feature[0].depth", "depth = \"desired\"");

    // A missing key of the kind is named.
    let text = EXAMPLE.replace("points = [[-0.1", "pointz = [[-0.1");
    let e = err(&text);
    assert!(e.message.contains("points") || e.message.contains("pointz"), "{e}");
    assert!(e.line.is_some(), "{e}");
}

/// Inverse options that the chosen inverse does not use are refused.
#[test]
fn inverse_options_must_match_the_inverse() {
    let text = EXAMPLE.replace("gain = 0.5 ", "gain = 0.5\ndamping = 0.1 ");
    let e = err(&text);
    assert_eq!(e.key.as_deref(), Some("control.damping"), "{e}");
    let dls = text.replace("damping = 0.1", "damping = 0.1\ninverse = \"damped-least-squares\"");
    assert!(Scenario::from_toml(&dls, "ok.toml").is_ok());
    let e = err(&dls.replace("damping = 0.1", "rank_threshold = 1e-3"));
    assert_eq!(e.key.as_deref(), Some("control.rank_threshold"), "{e}");
}

/// `interaction` is core's `InteractionChoice`; `supplied` has no matrix in
/// a file and is refused.
#[test]
fn interaction_is_cores_choice_and_supplied_is_refused() {
    let s = Scenario::from_toml(&EXAMPLE.replace("\"current\"", "\"mean\""), "ok.toml").expect("valid");
    assert_eq!(s.control.interaction, vservo_core::control::InteractionChoice::Mean);
    let e = err(&EXAMPLE.replace("interaction = \"current\"", "interaction = \"supplied\""));
    assert_eq!(e.key.as_deref(), Some("control.interaction"), "{e}");
}

/// `[pose]` keys without an effect are refused, each with its key.
#[test]
fn pose_table_is_checked() {
    const PBVS: &str = include_str!("../../scenarios/pbvs-estimated.toml");
    let s = Scenario::from_toml(PBVS, "ok.toml").expect("valid");
    assert_eq!(s.pose, PoseSourceSpec::Estimated { method: PoseMethodSpec::Vvs, ransac_threshold_px: None });
    // The default, written out, is the true pose; it takes no other key.
    let truth = PBVS.replace("source = \"estimated\"\nmethod = \"vvs\"", "source = \"true\"");
    // ... and pixel noise then reaches no feature: refused.
    let e = err(&truth);
    assert_eq!(e.key.as_deref(), Some("noise.pixel_sigma"), "{e}");
    let exact = truth.replace("seed = 11\npixel_sigma = 0.5\n", "");
    assert!(Scenario::from_toml(&exact, "ok.toml").expect("valid").pose.is_true());
    let e = err(&PBVS.replace("source = \"estimated\"", "source = \"true\""));
    assert!(e.message.contains("method"), "{e}");
    // A RANSAC threshold with another method.
    let e = err(&PBVS.replace("method = \"vvs\"", "method = \"vvs\"\nransac_threshold_px = 2.0"));
    assert_eq!(e.key.as_deref(), Some("pose.ransac_threshold_px"), "{e}");
    let ok = PBVS.replace("method = \"vvs\"", "method = \"p3p-ransac\"\nransac_threshold_px = 2.0");
    Scenario::from_toml(&ok, "ok.toml").expect("valid");
    // No 3D feature: nothing uses the estimate.
    let points_only = EXAMPLE.to_string() + "\n[pose]\nsource = \"estimated\"\n";
    let e = err(&points_only);
    assert_eq!(e.key.as_deref(), Some("pose.source"), "{e}");
    // DLT on a planar target, homography for a translation.
    let e = err(&PBVS.replace("method = \"vvs\"", "method = \"dlt\""));
    assert_eq!(e.key.as_deref(), Some("feature[0].target"), "{e}");
    let e = err(&PBVS.replace("method = \"vvs\"", "method = \"homography\""));
    assert_eq!(e.key.as_deref(), Some("feature[0].kind"), "{e}");
    // A non-`points` target.
    let sphere = PBVS.replace(
        "kind = \"points\"\npoints = [[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]]",
        "kind = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\nradius = 0.1",
    );
    let e = err(&sphere);
    assert_eq!(e.key.as_deref(), Some("feature[0].target"), "{e}");
}

/// `invariants` takes the two words or two names among `c1 … c10`; a bad
/// name, a wrong count and a bad word are refused with what is accepted.
#[test]
fn moment_invariants_by_name() {
    let base = include_str!("../../scenarios/moments-c-invariants.toml");
    let s = Scenario::from_toml(base, "ok.toml").expect("valid");
    let names = |s: &Scenario| component_names(&s.features[0]).to_vec();
    assert_eq!(names(&s), ["xn", "yn", "an", "c6", "c9", "alpha"]);
    let words = Scenario::from_toml(&base.replace("[\"c6\", \"c9\"]", "\"non-symmetric\""), "ok.toml").expect("valid");
    assert_eq!(names(&words), ["xn", "yn", "an", "px", "py", "alpha"]);
    let e = err(&base.replace("[\"c6\", \"c9\"]", "[\"c6\", \"c11\"]"));
    assert!(e.message.contains("unknown invariant `c11`"), "{e}");
    let e = err(&base.replace("[\"c6\", \"c9\"]", "[\"c6\"]"));
    assert!(e.message.contains("c1 … c10"), "{e}");
    let e = err(&base.replace("[\"c6\", \"c9\"]", "\"bogus\""));
    assert!(e.message.contains("non-symmetric") && e.message.contains("symmetric"), "{e}");
}

/// `[control] saturation` reads its two words, defaults to `scale-norms`,
/// and is refused for a robot without a screw speed limit.
#[test]
fn saturation_rule_key() {
    let s = Scenario::from_toml(EXAMPLE, "ok.toml").expect("valid");
    assert_eq!(s.control.saturation, SaturationSpec::ScaleNorms);
    assert!(!s.to_toml().contains("saturation"));
    let text = format!("{EXAMPLE}saturation = \"scale-components\"\n");
    let s = Scenario::from_toml(&text, "ok.toml").expect("valid");
    assert_eq!(s.control.saturation.rule(), vservo_core::control::SaturationRule::ScaleComponents);
    let e = err(&format!("{EXAMPLE}saturation = \"clip\"\n"));
    assert!(e.message.contains("scale-components"), "{e}");
    let arm = include_str!("../../scenarios/arm-eye-in-hand.toml")
        .replace("[control]\n", "[control]\nsaturation = \"scale-components\"\n");
    let e = err(&arm);
    assert_eq!(e.key.as_deref(), Some("control.saturation"), "{e}");
}
