//! Issue 10, "Joint space is visible": runs of robots with joints plot `q`
//! and `q̇`; an eye-to-hand report draws no camera velocity or camera path
//! for its fixed camera.

#![allow(clippy::unwrap_used)] // tests may unwrap

mod common;

use common::{fresh_dir, vservo};

fn files(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

#[test]
fn joint_space_is_plotted_and_a_fixed_camera_has_no_camera_plots() {
    let dir = fresh_dir("joint-space");
    vservo(&dir, &["run", "arm-eye-to-hand", "--out", "eth"]).ok();
    let eth = files(&dir.join("eth"));
    assert!(eth.contains(&"joints.svg".to_string()), "{eth:?}");
    for absent in ["velocity.svg", "velocity_applied.svg", "camera_trajectory.svg"] {
        assert!(!eth.contains(&absent.to_string()), "{absent} drawn for a fixed camera: {eth:?}");
    }
    let html = std::fs::read_to_string(dir.join("eth/report.html")).unwrap();
    assert!(html.contains("id=\"plot-joints\"") && !html.contains("id=\"plot-velocity\""));
    let svg = std::fs::read_to_string(dir.join("eth/joints.svg")).unwrap();
    assert!(svg.contains("q1") && svg.contains("q̇6"), "joint names in the legend");

    vservo(&dir, &["run", "mobile-robot", "--out", "mobile"]).ok();
    let mobile = files(&dir.join("mobile"));
    assert!(mobile.contains(&"joints.svg".to_string()) && mobile.contains(&"velocity.svg".to_string()));
    let svg = std::fs::read_to_string(dir.join("mobile/joints.svg")).unwrap();
    assert!(svg.contains("pan rate"), "the unicycle's own names");

    // a free camera has no joints
    vservo(&dir, &["run", "--out", "free"]).ok();
    assert!(!files(&dir.join("free")).contains(&"joints.svg".to_string()));
    std::fs::remove_dir_all(&dir).unwrap();
}
