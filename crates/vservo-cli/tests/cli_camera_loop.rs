//! `vservo run` with the camera in the loop: `--frames every=N` writes the
//! rendered frames, and the report shows the first and last frames and an
//! animated PNG of the run.

#![allow(clippy::unwrap_used)] // tests may unwrap

mod common;

use common::{fresh_dir, vservo};
use vservo::image::GrayImage;

/// Number of frames of an APNG (its `acTL` chunk), `None` for a still PNG.
fn apng_frames(bytes: &[u8]) -> Option<u32> {
    let at = bytes.windows(4).position(|w| w == b"acTL")?;
    Some(u32::from_be_bytes(bytes[at + 4..at + 8].try_into().unwrap()))
}

#[test]
fn frames_are_written_and_the_report_shows_them() {
    let dir = fresh_dir("camera-loop");
    let r = vservo(&dir, &["run", "ibvs-4-points-images", "--out", "run", "--frames", "every=100"]).ok();
    assert!(r.stdout.contains("converged"), "{}", r.stdout);
    let out = dir.join("run");
    let mut frames: Vec<String> = std::fs::read_dir(out.join("frames"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    frames.sort();
    // iterations 0, 100, ..., 600 and the last one (679)
    let expected: Vec<String> = (0..=600).step_by(100).chain([679]).map(|k| format!("frame_{k:06}.png")).collect();
    assert_eq!(frames, expected);
    let img = GrayImage::load(out.join("frames/frame_000000.png")).unwrap();
    assert_eq!((img.width(), img.height()), (640, 480));
    // dark dots on the light background
    assert!(img.as_slice().iter().any(|&g| g < 60) && img.as_slice().iter().filter(|&&g| g == 230).count() > 300_000);

    for name in ["camera-first.png", "camera-last.png"] {
        let bytes = std::fs::read(out.join(name)).unwrap();
        assert_eq!(apng_frames(&bytes), None, "{name} is a still image");
    }
    let animation = std::fs::read(out.join("camera-animation.png")).unwrap();
    // the report's animation: 8 frames kept, all in it
    assert_eq!(apng_frames(&animation), Some(8));
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("<h2>Camera</h2>"));
    for id in ["camera-first", "camera-last", "camera-animation"] {
        assert!(html.contains(&format!("id=\"{id}\"")), "figure {id}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn without_frames_the_report_still_animates_the_run() {
    let dir = fresh_dir("camera-loop-default");
    vservo(&dir, &["run", "ibvs-4-points-images", "--out", "run"]).ok();
    let out = dir.join("run");
    assert!(!out.join("frames").exists());
    let animation = std::fs::read(out.join("camera-animation.png")).unwrap();
    // max_iterations 1000 → a frame every 17 iterations up to 679, and the last
    let n = apng_frames(&animation).unwrap();
    assert_eq!(n, 41, "{n} frames");
    // an exact run has no camera section
    vservo(&dir, &["run", "--out", "exact"]).ok();
    let html = std::fs::read_to_string(dir.join("exact/report.html")).unwrap();
    assert!(!html.contains("<h2>Camera</h2>"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_frames_arguments_are_refused() {
    let dir = fresh_dir("camera-loop-errors");
    let e = vservo(&dir, &["run", "ibvs-4-points-images", "--frames", "every=0"]).failed();
    assert!(e.contains("N ≥ 1"), "{e}");
    let e = vservo(&dir, &["run", "ibvs-4-points-images", "--frames", "10"]).failed();
    assert!(e.contains("every=N"), "{e}");
    let e = vservo(&dir, &["run", "ibvs-4-points", "--frames", "every=10"]).failed();
    assert!(e.contains("does not render frames"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
