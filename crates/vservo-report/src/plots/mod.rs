//! The report's plots, drawn with `plotters` into SVG and PNG: the figures of
//! the seeds' result slides (seed 000, "Results": error and camera velocity
//! against the iteration number, image trajectories in pixels), plus ‖e‖ on a
//! log scale, the camera's 3D path in three orthogonal views, and the
//! conditioning of `L̂` and of `L̂⁺L` along the run.
//!
//! Every plot accepts any data: non-finite values (and values beyond ±1e150,
//! whose differences would overflow) are skipped, lines are broken where a
//! value is missing, a plot with nothing to draw says "no finite data", a
//! constant series gets a small range around its value, and log axes use the
//! positive values only.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::ReportInput;
use crate::error::{ReportError, Result};
#[allow(unused_imports)]
pub(crate) use crate::model::{RunData, VELOCITY_NAMES};

mod axes;
mod data;
mod image_plane;
mod legend;
mod path3d;
mod series;
mod style;
pub mod sweep;

pub(crate) use axes::*;
pub(crate) use data::*;
pub(crate) use image_plane::*;
pub(crate) use legend::*;
pub(crate) use path3d::*;
pub(crate) use series::*;
pub(crate) use style::*;

/// One figure of the report. Each is written as `<stem>.svg` and
/// `<stem>.png`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Plot {
    /// Components of the task error `e` against the iteration number.
    Error,
    /// `‖e‖` against the iteration number, log scale.
    ErrorNorm,
    /// The commanded camera screw: `v` (m/s) and `ω` (rad/s).
    Velocity,
    /// The applied camera screw (drawn only when it differs from the
    /// commanded one; the commanded screw is dashed behind it).
    AppliedVelocity,
    /// Image-plane trajectories of the points, in pixels, `v` axis down.
    ImageTrajectories,
    /// Camera centre in the object frame: x-y, x-z and y-z views with the
    /// camera axes drawn along the path, and the distance to the goal.
    CameraTrajectory,
    /// Condition number of `L̂` (log scale) and smallest eigenvalue of `L̂⁺L`.
    Conditioning,
    /// Joint positions `q` and velocities `q̇` (robots with joints).
    Joints,
}

impl Plot {
    /// Every plot, in report order.
    pub const ALL: [Plot; 8] = [
        Plot::Error,
        Plot::ErrorNorm,
        Plot::Velocity,
        Plot::AppliedVelocity,
        Plot::ImageTrajectories,
        Plot::CameraTrajectory,
        Plot::Conditioning,
        Plot::Joints,
    ];

    /// File name without extension.
    pub fn stem(self) -> &'static str {
        match self {
            Plot::Error => "error",
            Plot::ErrorNorm => "error_norm",
            Plot::Velocity => "velocity",
            Plot::AppliedVelocity => "velocity_applied",
            Plot::ImageTrajectories => "image_trajectories",
            Plot::CameraTrajectory => "camera_trajectory",
            Plot::Conditioning => "conditioning",
            Plot::Joints => "joints",
        }
    }

    /// Title drawn above the plot and used as the report heading.
    pub fn title(self) -> &'static str {
        match self {
            Plot::Error => "Task error e = C (s − s*)",
            Plot::ErrorNorm => "Error norm ‖e‖",
            Plot::Velocity => "Commanded camera velocity",
            Plot::AppliedVelocity => "Applied camera velocity",
            Plot::ImageTrajectories => "Image-plane trajectories",
            Plot::CameraTrajectory => "Camera trajectory (object frame)",
            Plot::Conditioning => "Conditioning",
            Plot::Joints => "Joint space",
        }
    }

    /// One-sentence caption for the report.
    pub fn caption(self) -> &'static str {
        match self {
            Plot::Error => "Each component of the task error against the iteration number.",
            Plot::ErrorNorm => "Norm of the task error, log scale (zero and non-finite values are not drawn).",
            Plot::Velocity => {
                "Camera velocity screw sent by the control law, camera frame: translation v (m/s), rotation ω (rad/s)."
            }
            Plot::AppliedVelocity => {
                "Camera velocity screw actually applied (solid), with the commanded one dashed behind it."
            }
            Plot::ImageTrajectories => {
                "Image points in pixels (v axis down as in an image): ○ start, • end, ✕ desired; the rectangle is the image border (the view extends at most one image size beyond it; paths are clipped there)."
            }
            Plot::CameraTrajectory => {
                "Camera centre o_t_c = −c_R_oᵀ c_t_o in the object frame, three orthogonal views, with the camera x (red), y (green), z (blue) axes drawn along the path; □ object origin, ✕ desired camera centre."
            }
            Plot::Conditioning => {
                "Condition number of the interaction matrix estimate L̂ = L_est used by the control law (log scale) and smallest eigenvalue of L̂⁺L (local stability needs it > 0)."
            }
            Plot::Joints => {
                "The robot's configuration q before each motion (rad, or m for prismatic and planar coordinates) and the joint velocities q̇ applied (rad/s or m/s)."
            }
        }
    }
}

/// The plots worth drawing for `input`: all of them, except
/// [`Plot::AppliedVelocity`] when no run applied a screw different from the
/// commanded one, the camera velocity and path when every camera is fixed
/// (eye-to-hand), and [`Plot::Joints`] when no run has joints.
pub fn plots_for(input: &ReportInput<'_>) -> Vec<Plot> {
    let runs = input.runs();
    let applied = runs.iter().any(|(_, r)| r.applied_differs());
    let moving_camera = runs.iter().any(|(_, r)| !r.fixed_camera);
    let joints = runs.iter().any(|(_, r)| r.joints.as_ref().is_some_and(|j| !j.q.is_empty()));
    Plot::ALL
        .into_iter()
        .filter(|p| match p {
            Plot::AppliedVelocity => applied && moving_camera,
            Plot::Velocity | Plot::CameraTrajectory => moving_camera,
            Plot::Joints => joints,
            _ => true,
        })
        .collect()
}

/// Figure size in pixels `(width, height)` of `plot` for `input` (the same
/// for the SVG and the PNG).
pub fn plot_size(plot: Plot, input: &ReportInput<'_>) -> (u32, u32) {
    let cmp = input.is_comparison();
    match plot {
        Plot::Error | Plot::ErrorNorm => (800, 600),
        Plot::Velocity | Plot::AppliedVelocity => {
            if cmp {
                (1100, 700)
            } else {
                (800, 700)
            }
        }
        Plot::ImageTrajectories => image_plot_size(&input.runs()),
        Plot::CameraTrajectory => (1100, 900),
        Plot::Conditioning => (800, 700),
        Plot::Joints => (800, 700),
    }
}

/// Draws `plot` as an SVG document.
pub fn render_svg(plot: Plot, input: &ReportInput<'_>) -> Result<String> {
    crate::ensure_font()?;
    let size = plot_size(plot, input);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        let file = || format!("{}.svg", plot.stem());
        draw(&root, plot, input).map_err(|e| ReportError::Draw { file: file(), message: e.to_string() })?;
        root.present().map_err(|e| ReportError::Draw { file: file(), message: e.to_string() })?;
    }
    Ok(svg)
}

/// Draws `plot` as a PNG image (8-bit RGB) and returns the encoded file.
///
/// The pixels are drawn by plotters' bitmap backend and encoded here with
/// the `png` crate at the default zlib level (about five times smaller than
/// the fastest level, for a few milliseconds per plot).
pub fn render_png(plot: Plot, input: &ReportInput<'_>) -> Result<Vec<u8>> {
    crate::ensure_font()?;
    let (w, h) = plot_size(plot, input);
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        let file = || format!("{}.png", plot.stem());
        draw(&root, plot, input).map_err(|e| ReportError::Draw { file: file(), message: e.to_string() })?;
        root.present().map_err(|e| ReportError::Draw { file: file(), message: e.to_string() })?;
    }
    encode_png(&rgb, w, h).map_err(|source| ReportError::Png { file: format!("{}.png", plot.stem()), source })
}

pub(crate) fn encode_png(rgb: &[u8], w: u32, h: u32) -> core::result::Result<Vec<u8>, png::EncodingError> {
    let mut out = Vec::with_capacity(rgb.len() / 8);
    let mut enc = png::Encoder::new(&mut out, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Default);
    enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    let mut writer = enc.write_header()?;
    writer.write_image_data(rgb)?;
    writer.finish()?;
    Ok(out)
}

pub(crate) type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

pub(crate) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    plot: Plot,
    input: &ReportInput<'_>,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let runs = input.runs();
    let cmp = input.is_comparison();
    let title = match (plot, input) {
        (_, ReportInput::Single(r)) if !r.name.is_empty() => format!("{} — {}", plot.title(), r.name),
        _ => plot.title().to_string(),
    };
    let area = root.titled(&title, (FONT, TITLE_SIZE))?;
    match plot {
        Plot::Error => error_plot(&area, &runs, cmp),
        Plot::ErrorNorm => error_norm_plot(&area, &runs, cmp),
        Plot::Velocity => velocity_plot(&area, &runs, cmp, false),
        Plot::AppliedVelocity => velocity_plot(&area, &runs, cmp, true),
        Plot::ImageTrajectories => image_plot(&area, &runs, cmp),
        Plot::CameraTrajectory => camera_plot(&area, &runs, cmp),
        Plot::Conditioning => conditioning_plot(&area, &runs, cmp),
        Plot::Joints => joints_plot(&area, &runs, cmp),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn ranges_survive_degenerate_values() {
        assert_eq!(finite_range([f64::NAN, f64::INFINITY, 1e200]), None);
        assert_eq!(finite_range([2.0, f64::NAN, -1.0]), Some((-1.0, 2.0)));
        let (a, b) = pad_range((3.0, 3.0), 0.05);
        assert!(a < 3.0 && b > 3.0);
        let (a, b) = pad_range((0.0, 0.0), 0.05);
        assert!(a < 0.0 && b > 0.0);
        let (a, b) = pad_range((1e-310, 1e-310), 0.05);
        assert!(a < b && a.is_finite());
        let (a, b) = pad_range((-1e149, 1e149), 0.05);
        assert!(a < b && a.is_finite() && b.is_finite());
        let (a, b) = log_range((1e-320, 1e-320));
        assert!(a > 0.0 && b > a);
        let (a, b) = log_range((0.5, 0.5));
        assert!(a <= 0.5 && b >= 0.5 && b > a);
    }

    #[test]
    fn segments_break_at_missing_values_and_thin_long_lines() {
        let pts = [(0.0, 1.0), (1.0, f64::NAN), (2.0, 2.0), (3.0, 3.0), (4.0, 0.0)];
        assert_eq!(segments(&pts, false).len(), 2);
        // On a log axis the zero is missing too.
        assert_eq!(segments(&pts, true).iter().map(Vec::len).collect::<Vec<_>>(), vec![1, 2]);
        let long: Vec<_> =
            (0..100_000).map(|i| (i as f64, if i == 77_777 { 50.0 } else { (i as f64).sin() })).collect();
        let s = segments(&long, false);
        assert_eq!(s.len(), 1);
        assert!(s[0].len() <= MAX_LINE_POINTS + 1);
        assert!(s[0].iter().any(|p| p.1 == 50.0), "the spike survives thinning");
        assert_eq!(s[0].last(), long.last());
    }

    #[test]
    fn paths_are_clipped_to_the_view() {
        let view = View { x: (0.0, 10.0), y: (0.0, 10.0) };
        // In, far out, back in: two pieces, both ending on the border.
        let pts = [(1.0, 1.0), (5.0, 5.0), (1e6, 5.0), (5.0, 6.0), (2.0, 2.0)];
        let pieces = path_segments(&pts, Some(view));
        assert_eq!(pieces.len(), 2, "{pieces:?}");
        assert_eq!(pieces[0].first(), Some(&(1.0, 1.0)));
        assert!((pieces[0].last().unwrap().0 - 10.0).abs() < 1e-9);
        assert!((pieces[1][0].0 - 10.0).abs() < 1e-9);
        assert_eq!(pieces[1].last(), Some(&(2.0, 2.0)));
        assert!(pieces.iter().flatten().all(|p| p.0 <= 10.0 + 1e-9));
        // Entirely outside: nothing; missing values split.
        assert!(path_segments(&[(20.0, 20.0), (30.0, 30.0)], Some(view)).is_empty());
        assert_eq!(path_segments(&[(1.0, 1.0), (f64::NAN, 0.0), (2.0, 2.0), (3.0, 3.0)], None).len(), 2);
        let long: Vec<_> = (0..50_000).map(|i| (i as f64, 0.0)).collect();
        let p = path_segments(&long, None);
        assert!(p[0].len() <= MAX_LINE_POINTS + 1 && p[0].last() == long.last());
    }

    #[test]
    fn equal_aspect() {
        let (x, y) = equalize((0.0, 10.0), (0.0, 1.0), 100.0, 100.0);
        assert_eq!(x, (0.0, 10.0));
        assert!(((y.1 - y.0) - 10.0).abs() < 1e-12);
    }

    #[test]
    fn log_ticks() {
        assert_eq!(format_log_tick(1.0), "1");
        assert_eq!(format_log_tick(0.01), "0.01");
        assert_eq!(format_log_tick(200.0), "2e2");
        assert_eq!(format_log_tick(700.0), "");
        assert_eq!(format_log_tick(1e-3), "1e-3");
        assert_eq!(format_log_tick(1e4), "1e4");
        assert_eq!(format_log_tick(0.0), "");
        assert_eq!(fmt_tick(20.0, 200.0), "20");
        assert_eq!(fmt_tick(-0.05, 0.3), "-0.05");
        assert_eq!(fmt_tick(0.1, 0.3), "0.1");
        assert_eq!(fmt_tick(-1e-17, 0.3), "0");
        assert_eq!(fmt_tick(2.5e-5, 1e-4), "2.5e-5");
        assert_eq!(fmt_tick(3e7, 1e8), "3e7");
        assert_eq!(fmt_tick(f64::NAN, 1.0), "");
    }
}
