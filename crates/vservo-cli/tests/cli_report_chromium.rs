//! The reports the `vservo` command writes, opened in headless Chromium
//! (Debian's `chromium`, flags `--headless --no-sandbox --disable-gpu`):
//! every plot image must decode (checked from the DOM). Screenshots are kept
//! in `<target>/report-artifacts/` (`cli_run_report.png`,
//! `cli_sweep_report.png`); with `VSERVO_UPDATE_DOCS=1` the run report's
//! screenshot also replaces `docs/images/report.png` (and the sweep's
//! `docs/images/sweep_report.png`).
//!
//! Without Chromium the test is skipped with a message, and fails when the
//! `CI` environment variable is set.

#![allow(clippy::unwrap_used)] // tests may unwrap

mod common;

use std::path::Path;

use common::{artifacts_dir, check_page, chromium_or_skip, fresh_dir, vservo};

fn images_in(html: &Path) -> usize {
    std::fs::read_to_string(html).unwrap().matches("<img ").count()
}

fn keep(shot: &Path, doc_name: &str) {
    if std::env::var_os("VSERVO_UPDATE_DOCS").is_some() {
        let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/images");
        std::fs::create_dir_all(&docs).unwrap();
        std::fs::copy(shot, docs.join(doc_name)).unwrap();
        eprintln!("updated docs/images/{doc_name}");
    }
}

#[test]
fn run_and_sweep_reports_open_in_headless_chromium() {
    let Some(exe) = chromium_or_skip("run_and_sweep_reports_open_in_headless_chromium") else { return };
    let dir = fresh_dir("chromium");

    vservo(&dir, &["run", "--out", "run"]).ok();
    let html = dir.join("run/report.html");
    let n = images_in(&html);
    assert!(n >= 6, "the run report has {n} plots");
    let shot = artifacts_dir().join("cli_run_report.png");
    check_page(&exe, &html, n, &shot, (1200, 2300));
    keep(&shot, "report.png");

    vservo(&dir, &["sweep", "--samples", "40", "--compare", "control.interaction=current,mean", "--out", "sweep"]).ok();
    let html = dir.join("sweep/report.html");
    let n = images_in(&html);
    assert_eq!(n, 3, "the sweep report's plots");
    let shot = artifacts_dir().join("cli_sweep_report.png");
    check_page(&exe, &html, n, &shot, (1200, 2000));
    keep(&shot, "sweep_report.png");

    // The camera-in-the-loop report: its frames and the APNG decode too.
    vservo(&dir, &["run", "ibvs-4-points-images", "--out", "camera"]).ok();
    let html = dir.join("camera/report.html");
    let n = images_in(&html);
    assert!(n >= 9, "the camera run report has {n} images (plots and 3 camera images)");
    let shot = artifacts_dir().join("cli_camera_report.png");
    check_page(&exe, &html, n, &shot, (1200, 3000));

    for (from, to) in [("run", "cli_run_report"), ("sweep", "cli_sweep_report"), ("camera", "cli_camera_report")] {
        let kept = artifacts_dir().join(to);
        let _ = std::fs::remove_dir_all(&kept);
        std::fs::rename(dir.join(from), &kept).unwrap();
    }
    eprintln!("screenshots and reports in {}", artifacts_dir().display());
    std::fs::remove_dir_all(&dir).unwrap();
}
