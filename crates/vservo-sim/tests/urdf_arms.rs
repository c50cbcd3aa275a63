//! Issue 10, "any arm": `[robot] model = { urdf, base, tip }` read from a
//! file beside the scenario, and its errors located at the key.

use vservo_sim::scenario::{Scenario, builtin};

fn folder(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("vservo-urdf-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temp folder");
    d
}

fn with_model(model: &str) -> String {
    builtin::get("arm-urdf").expect("built in").text.replace(
        "model = { urdf = \"builtin:ur5e\", base = \"base_link\", tip = \"tool0\" }",
        &format!("model = {model}"),
    )
}

#[test]
fn a_urdf_beside_the_scenario_file_is_read_relative_to_it() {
    let dir = folder("relative");
    std::fs::create_dir_all(dir.join("robots")).expect("sub-folder");
    std::fs::write(dir.join("robots/arm.urdf"), builtin::urdf("ur5e").expect("built in")).expect("write");
    let path = dir.join("scenario.toml");
    std::fs::write(&path, with_model("{ urdf = \"robots/arm.urdf\", base = \"base_link\", tip = \"tool0\" }"))
        .expect("write");
    let s = Scenario::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let from_builtin = Scenario::from_toml(builtin::get("arm-urdf").expect("built in").text, "arm-urdf").expect("ok");
    let (vservo_sim::scenario::RobotSpec::Arm { model: a, .. }, vservo_sim::scenario::RobotSpec::Arm { model: b, .. }) =
        (&s.robot, &from_builtin.robot)
    else {
        panic!("arms")
    };
    assert_eq!(a.build().expect("arm"), b.build().expect("arm"));
    // the same text read from elsewhere does not find the file
    let e = Scenario::from_toml(&std::fs::read_to_string(&path).expect("read"), "elsewhere.toml").expect_err("no file");
    assert_eq!(e.key.as_deref(), Some("robot.model.urdf"), "{e}");
    assert!(e.message.contains("cannot read"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn urdf_problems_are_reported_at_the_model_key() {
    for (model, key, what) in [
        ("{ urdf = \"builtin:ur6\", base = \"base_link\", tip = \"tool0\" }", "robot.model.urdf", "no built-in URDF"),
        ("{ urdf = \"builtin:ur5e\", base = \"base\", tip = \"tool0\" }", "robot.model", "no link `base`"),
        ("{ urdf = \"builtin:ur5e\", base = \"tool0\", tip = \"base_link\" }", "robot.model", "no chain"),
        ("{ urdf = \"builtin:ur5e\", base = \"base_link\", tip = \"forearm_link\" }", "robot.q0_deg", "needs 3 joint"),
        ("{ urdf = \"builtin:ur5e\", base = \"base_link\" }", "robot", "needs"),
        ("{ urdf = \"builtin:ur5e\", base = \"base_link\", tip = \"tool0\", dh = [] }", "robot", "takes no urdf"),
    ] {
        let e = Scenario::from_toml(&with_model(model), "t").expect_err(model);
        println!("{model}: {e}");
        assert!(e.key.as_deref().is_some_and(|k| k.starts_with(key)), "{model}: {e}");
        assert!(e.message.contains(what), "{model}: {e}");
    }
    // a malformed file is a typed error at the key too
    let dir = folder("malformed");
    std::fs::write(dir.join("bad.urdf"), "<robot name=\"r\"><link name=\"a\"/><joint").expect("write");
    let path = dir.join("s.toml");
    std::fs::write(&path, with_model("{ urdf = \"bad.urdf\", base = \"a\", tip = \"b\" }")).expect("write");
    let e = Scenario::from_file(&path).expect_err("malformed");
    assert_eq!(e.key.as_deref(), Some("robot.model"), "{e}");
    assert!(e.message.contains("URDF"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
