//! # vservo-report
//!
//! Plots and the HTML report of a visual servoing run, "the way the seeds'
//! result slides do" (seed 000, "Results": task error and camera velocity
//! against the iteration number, image trajectories in pixels), plus ‖e‖ on
//! a log scale, the camera's 3D path and the conditioning of the control.
//!
//! The runner fills a [`RunData`] (or several, labelled, for a comparison)
//! and calls [`write_report`], which writes every plot as SVG and PNG and a
//! self-contained `report.html` into a folder, all or nothing.
//!
//! Text in the plots is drawn with the DejaVu Sans font bundled in the binary
//! (`assets/DejaVuSans.ttf`, Bitstream Vera licence in
//! `assets/DejaVuSans-LICENSE.txt`): no fontconfig, nothing read from the
//! system or downloaded at run time.

//!
//! The crate is layered model → plots → pages: [`model`] holds the typed
//! data, [`plots`] draws it, [`pages`] lays the figures out in HTML, and
//! [`output`] writes a folder all or nothing.

pub mod error;
pub mod model;
pub mod output;
pub mod pages;
pub mod plots;
pub mod synthetic;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

pub use error::{ReportError, Result};
pub use model::{CameraFrames, IterationRecord, JointSeries, PoseRecord, RunData, SweepData, SweepSample};
pub use output::Staging;
pub use pages::render_sweep_into;
pub use plots::{Plot, plot_size, plots_for, render_png, render_svg};

/// The bundled font (DejaVu Sans 2.37, Bitstream Vera licence).
const FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Registers the bundled font as plotters' `"sans-serif"` family (once).
pub(crate) fn ensure_font() -> Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, FONT_BYTES).is_ok()
    });
    if ok { Ok(()) } else { Err(ReportError::Font) }
}

/// What a report shows: one run, or several labelled runs overlaid in the
/// same plots (one colour per label).
#[derive(Debug, Clone, Copy)]
pub enum ReportInput<'a> {
    /// One run.
    Single(&'a RunData),
    /// Several runs with their labels, overlaid.
    Comparison(&'a [(String, RunData)]),
}

impl<'a> From<&'a RunData> for ReportInput<'a> {
    fn from(r: &'a RunData) -> Self {
        ReportInput::Single(r)
    }
}

impl<'a> From<&'a [(String, RunData)]> for ReportInput<'a> {
    fn from(r: &'a [(String, RunData)]) -> Self {
        ReportInput::Comparison(r)
    }
}

impl<'a> From<&'a Vec<(String, RunData)>> for ReportInput<'a> {
    fn from(r: &'a Vec<(String, RunData)>) -> Self {
        ReportInput::Comparison(r)
    }
}

impl<'a> ReportInput<'a> {
    /// The runs with their labels (a single run is labelled by its name, or
    /// `run` when it has none).
    pub fn runs(&self) -> Vec<(&'a str, &'a RunData)> {
        match *self {
            ReportInput::Single(r) => vec![(if r.name.is_empty() { "run" } else { r.name.as_str() }, r)],
            ReportInput::Comparison(rs) => rs.iter().map(|(l, r)| (l.as_str(), r)).collect(),
        }
    }

    /// `true` for a comparison (colours by run rather than by component).
    pub fn is_comparison(&self) -> bool {
        matches!(self, ReportInput::Comparison(_))
    }

    /// Page title.
    pub fn title(&self) -> String {
        match *self {
            ReportInput::Single(r) if !r.name.is_empty() => format!("vservo report: {}", r.name),
            ReportInput::Single(_) => "vservo report".to_string(),
            ReportInput::Comparison(rs) => {
                let labels: Vec<&str> = rs.iter().map(|(l, _)| l.as_str()).collect();
                format!("vservo comparison: {}", labels.join(", "))
            }
        }
    }
}

/// Name of the HTML page inside the report folder.
pub const REPORT_HTML: &str = "report.html";

/// Writes the report of `input` (a `&RunData`, or a `&[(label, RunData)]`
/// comparison) into the folder `out_dir`: for each plot of
/// [`plots_for`], `<stem>.svg` and `<stem>.png`, then `report.html`.
/// Returns the paths written (inside `out_dir`).
///
/// All or nothing: everything is rendered into a fresh temporary folder next
/// to `out_dir` (in its parent, which is created if needed), then moved into
/// place by renames; on any error the temporary folder is removed and
/// `out_dir` is left as it was. An existing `out_dir` is kept: only the
/// report's own files in it are replaced. Errors name the path involved.
///
/// The commands stage their CSV files with the report, through [`Staging`]
/// and [`render_report_into`]; this is the one-call form.
pub fn write_report<'a>(out_dir: &Path, input: impl Into<ReportInput<'a>>) -> Result<Vec<PathBuf>> {
    let input = input.into();
    let staging = output::Staging::new(out_dir)?;
    let names = render_report_into(staging.path(), &input)?;
    staging.commit(&names)
}

/// The camera-in-the-loop frames and animation of every run, as files.
fn write_camera_frames(dir: &Path, input: &ReportInput<'_>) -> Result<Vec<String>> {
    let mut names = Vec::new();
    for (k, (_, r)) in input.runs().iter().enumerate() {
        let Some(c) = &r.camera else { continue };
        for (what, bytes) in [("first", &c.first_png), ("last", &c.last_png), ("animation", &c.animation_png)] {
            let name = pages::run::camera_file_name(what, input.is_comparison().then_some(k));
            let path = dir.join(&name);
            std::fs::write(&path, bytes).map_err(ReportError::io("write", &path))?;
            names.push(name);
        }
    }
    Ok(names)
}

/// Renders the report of `input` (every plot as SVG and PNG, then
/// `report.html`) into the folder `dir` (a [`Staging`] folder, typically)
/// and returns the names of the files written.
pub fn render_report_into(dir: &Path, input: &ReportInput<'_>) -> Result<Vec<String>> {
    ensure_font()?;
    let mut names = Vec::new();
    let mut figures = Vec::new();
    for plot in plots_for(input) {
        let svg_name = format!("{}.svg", plot.stem());
        let svg = render_svg(plot, input)?;
        std::fs::write(dir.join(&svg_name), svg).map_err(ReportError::io("write", dir.join(&svg_name)))?;
        names.push(svg_name);
        let png_name = format!("{}.png", plot.stem());
        let png_path = dir.join(&png_name);
        let png = render_png(plot, input)?;
        std::fs::write(&png_path, &png).map_err(ReportError::io("write", &png_path))?;
        figures.push((plot, png, plot_size(plot, input)));
        names.push(png_name);
    }
    names.extend(write_camera_frames(dir, input)?);
    let page = pages::render_html(input, &figures);
    let html_path = dir.join(REPORT_HTML);
    std::fs::write(&html_path, page).map_err(ReportError::io("write", &html_path))?;
    names.push(REPORT_HTML.to_string());
    Ok(names)
}
