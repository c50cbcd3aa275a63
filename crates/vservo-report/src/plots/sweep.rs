//! The plots of a sweep report: the outcome against the initial rotation
//! angle and against the initial distance to the desired pose (binned
//! shares), and a scatter of every sample in the (rotation, distance)
//! plane coloured by outcome, one panel per scheme.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{
    DrawResult, FONT, LABEL_SIZE, PANEL_TITLE_SIZE, Swatch, TITLE_SIZE, cartesian, colour, encode_png, entry, fmt_tick,
    no_data, segments, usable, with_legend,
};
use crate::error::{ReportError, Result};
use crate::model::{SampleOutcome, SweepData};
use vservo_sim::runner::Outcome;

/// One figure of the sweep report, written as `<stem>.svg` and `<stem>.png`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SweepPlot {
    /// Share of each outcome (one scheme) or success rate of each scheme
    /// (comparison) against the initial rotation angle, binned.
    Rotation,
    /// The same against the distance between the initial and desired
    /// camera centres.
    Distance,
    /// Every sample at (rotation angle, distance), coloured by outcome.
    Scatter,
}

/// Number of bins of the binned plots.
const BINS: usize = 12;

impl SweepPlot {
    /// Every sweep plot, in report order.
    pub const ALL: [SweepPlot; 3] = [SweepPlot::Rotation, SweepPlot::Distance, SweepPlot::Scatter];

    /// File name without extension.
    pub fn stem(self) -> &'static str {
        match self {
            SweepPlot::Rotation => "sweep_rotation",
            SweepPlot::Distance => "sweep_distance",
            SweepPlot::Scatter => "sweep_scatter",
        }
    }

    /// Title of the figure.
    pub fn title(self) -> &'static str {
        match self {
            SweepPlot::Rotation => "Outcome against the initial rotation",
            SweepPlot::Distance => "Outcome against the initial distance",
            SweepPlot::Scatter => "Every sample",
        }
    }

    /// One-sentence caption.
    pub fn caption(self) -> &'static str {
        match self {
            SweepPlot::Rotation => {
                "Samples binned by the angle of the rotation between the initial and desired camera orientations: share of each outcome (one scheme) or success rate of each scheme (comparison), in % of the samples of the bin."
            }
            SweepPlot::Distance => {
                "Samples binned by the distance between the initial and desired camera centres: share of each outcome (one scheme) or success rate of each scheme (comparison)."
            }
            SweepPlot::Scatter => {
                "Each sample at its initial rotation angle and distance, coloured by outcome; one panel per scheme."
            }
        }
    }
}

/// Figure size in pixels.
pub fn sweep_plot_size(plot: SweepPlot, data: &SweepData) -> (u32, u32) {
    match plot {
        SweepPlot::Rotation | SweepPlot::Distance => (900, 560),
        SweepPlot::Scatter => {
            let (rows, cols) = grid(data.schemes.len());
            (if cols == 1 { 900 } else { 1100 }, 90 + 420 * rows as u32)
        }
    }
}

fn grid(n: usize) -> (usize, usize) {
    match n {
        0 | 1 => (1, 1),
        2 => (1, 2),
        3 | 4 => (2, 2),
        5 | 6 => (2, 3),
        n => (n.div_ceil(3), 3),
    }
}

/// Draws `plot` as an SVG document.
pub fn render_sweep_svg(plot: SweepPlot, data: &SweepData) -> Result<String> {
    crate::ensure_font()?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, sweep_plot_size(plot, data)).into_drawing_area();
        let file = || format!("{}.svg", plot.stem());
        draw(&root, plot, data).map_err(|e| ReportError::Draw { file: file(), message: e.to_string() })?;
        root.present().map_err(|e| ReportError::Draw { file: file(), message: e.to_string() })?;
    }
    Ok(svg)
}

/// Draws `plot` as an encoded PNG image.
pub fn render_sweep_png(plot: SweepPlot, data: &SweepData) -> Result<Vec<u8>> {
    crate::ensure_font()?;
    let (w, h) = sweep_plot_size(plot, data);
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        let file = || format!("{}.png", plot.stem());
        draw(&root, plot, data).map_err(|e| ReportError::Draw { file: file(), message: e.to_string() })?;
        root.present().map_err(|e| ReportError::Draw { file: file(), message: e.to_string() })?;
    }
    encode_png(&rgb, w, h).map_err(|source| ReportError::Png { file: format!("{}.png", plot.stem()), source })
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, plot: SweepPlot, data: &SweepData) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let title =
        if data.title.is_empty() { plot.title().to_string() } else { format!("{} — {}", plot.title(), data.title) };
    let area = root.titled(&title, (FONT, TITLE_SIZE))?;
    match plot {
        SweepPlot::Rotation => binned(&area, data, Axis::Rotation),
        SweepPlot::Distance => binned(&area, data, Axis::Distance),
        SweepPlot::Scatter => scatter(&area, data),
    }
}

/// The colour of an outcome (one per outcome, so that every plot agrees).
fn outcome_colour(outcome: SampleOutcome) -> RGBColor {
    match outcome {
        SampleOutcome::Run(Outcome::Converged) => RGBColor(44, 160, 44),
        SampleOutcome::Run(Outcome::LocalMinimum) => RGBColor(255, 127, 14),
        SampleOutcome::Run(Outcome::FeatureLeftImage) => RGBColor(214, 39, 40),
        SampleOutcome::Run(Outcome::Diverged) => RGBColor(148, 103, 189),
        SampleOutcome::Run(Outcome::JointLimit) => RGBColor(140, 86, 75),
        SampleOutcome::Run(Outcome::IterationLimit) => RGBColor(127, 127, 127),
        SampleOutcome::Run(Outcome::PoseLost) => RGBColor(23, 190, 207),
        SampleOutcome::Run(Outcome::TrackLost) => RGBColor(188, 189, 34),
        SampleOutcome::Run(Outcome::Oscillation) => RGBColor(227, 119, 194),
        SampleOutcome::InvalidStart => RGBColor(247, 182, 210),
        SampleOutcome::Error => RGBColor(40, 40, 40),
    }
}

#[derive(Clone, Copy)]
enum Axis {
    Rotation,
    Distance,
}

impl Axis {
    fn of(self, s: &crate::model::SweepSample) -> f64 {
        match self {
            Axis::Rotation => s.rotation_deg,
            Axis::Distance => s.distance,
        }
    }
}

/// Upper end of the x range: the configured rotation range, else the largest
/// value (never zero).
fn x_max(data: &SweepData, axis: Axis) -> Option<f64> {
    let observed = data
        .samples
        .iter()
        .map(|s| axis.of(s))
        .filter(|v| usable(*v))
        .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))))?;
    let max = match axis {
        Axis::Rotation if data.rotation_max_deg > 0.0 && data.rotation_max_deg.is_finite() => {
            data.rotation_max_deg.max(observed)
        }
        _ => observed,
    };
    Some(if max > 0.0 { max } else { 1.0 })
}

fn binned<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, data: &SweepData, axis: Axis) -> DrawResult<DB> {
    let Some(xmax) = x_max(data, axis) else { return no_data(area, "") };
    let width = xmax / BINS as f64;
    let bin_of = |v: f64| ((v / width).floor().max(0.0) as usize).min(BINS - 1);
    let centres: Vec<f64> = (0..BINS).map(|b| (b as f64 + 0.5) * width).collect();
    // (label, colour, share per bin in %)
    let mut lines: Vec<(String, RGBColor, Vec<f64>)> = Vec::new();
    let share = |scheme: usize, outcome: SampleOutcome| -> Vec<f64> {
        let mut total = [0usize; BINS];
        let mut hit = [0usize; BINS];
        // A success rate counts the valid starts only.
        let counted = |s: &&crate::model::SweepSample| {
            !(outcome.is_success() && data.schemes.len() > 1 && s.outcome == SampleOutcome::InvalidStart)
        };
        for s in data.samples.iter().filter(|s| s.scheme == scheme && usable(axis.of(s))).filter(counted) {
            let b = bin_of(axis.of(s));
            total[b] += 1;
            if s.outcome == outcome {
                hit[b] += 1;
            }
        }
        (0..BINS).map(|b| if total[b] == 0 { f64::NAN } else { 100.0 * hit[b] as f64 / total[b] as f64 }).collect()
    };
    if data.schemes.len() > 1 {
        for (k, label) in data.schemes.iter().enumerate() {
            lines.push((label.clone(), colour(k), share(k, SampleOutcome::Run(Outcome::Converged))));
        }
    } else {
        for i in data.occurring_outcomes() {
            let o = data.outcomes[i];
            lines.push((o.name().to_string(), outcome_colour(o), share(0, o)));
        }
    }
    let legend: Vec<_> = lines.iter().map(|(l, c, _)| entry(l.clone(), Swatch::Line(*c))).collect();
    let area = with_legend(area, &legend)?;
    let mut chart = cartesian(&area, (0.0, xmax), (-3.0, 103.0))?;
    let (x_desc, y_desc) = match (axis, data.schemes.len() > 1) {
        (Axis::Rotation, true) => ("initial rotation angle (°)", "success rate (%)"),
        (Axis::Rotation, false) => ("initial rotation angle (°)", "share of the samples (%)"),
        (Axis::Distance, true) => ("initial distance to the desired camera centre (m)", "success rate (%)"),
        (Axis::Distance, false) => ("initial distance to the desired camera centre (m)", "share of the samples (%)"),
    };
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style((FONT, LABEL_SIZE))
        .axis_desc_style((FONT, LABEL_SIZE + 1.0))
        .bold_line_style(BLACK.mix(0.15))
        .light_line_style(BLACK.mix(0.05))
        .max_light_lines(4)
        .x_label_formatter(&|v| fmt_tick(*v, xmax))
        .y_label_formatter(&|v| fmt_tick(*v, 100.0))
        .draw()?;
    // Earlier lines are drawn wider, so that equal curves stay visible.
    let n = lines.len() as u32;
    for (k, (_, c, values)) in lines.iter().enumerate() {
        let wide = 2 * (n - 1 - k as u32).min(3);
        let pts: Vec<(f64, f64)> = centres.iter().copied().zip(values.iter().copied()).collect();
        for seg in segments(&pts, false) {
            chart.draw_series(LineSeries::new(seg.clone(), c.stroke_width(2 + wide)))?;
            chart.draw_series(seg.into_iter().map(|p| Circle::new(p, 4 + wide, c.filled())))?;
        }
    }
    Ok(())
}

fn scatter<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, data: &SweepData) -> DrawResult<DB> {
    let occurring = data.occurring_outcomes();
    let legend: Vec<_> = occurring
        .iter()
        .map(|&i| entry(data.outcomes[i].name(), Swatch::Dot(outcome_colour(data.outcomes[i]))))
        .collect();
    let area = with_legend(area, &legend)?;
    let (Some(xmax), Some(ymax)) = (x_max(data, Axis::Rotation), x_max(data, Axis::Distance)) else {
        return no_data(&area, "");
    };
    let (rows, cols) = grid(data.schemes.len());
    let panels = area.split_evenly((rows, cols));
    for (k, (label, panel)) in data.schemes.iter().zip(panels.iter()).enumerate() {
        let st = data.stats(k);
        let rate = st.success_rate();
        let title = if rate.is_finite() {
            format!("{label}: {:.1} % of {} valid starts converged", 100.0 * rate, st.valid())
        } else {
            format!("{label}: no valid start")
        };
        let (r, g, b) = crate::model::rate_colour(rate);
        let title_colour = RGBColor(r, g, b);
        let style = TextStyle::from((FONT, PANEL_TITLE_SIZE).into_font()).color(&title_colour);
        let panel = panel.titled(&title, style)?;
        let mut chart = cartesian(&panel, (0.0, xmax * 1.02), (0.0, ymax * 1.04))?;
        chart
            .configure_mesh()
            .x_desc("initial rotation angle (°)")
            .y_desc("initial distance (m)")
            .label_style((FONT, LABEL_SIZE - 1.0))
            .axis_desc_style((FONT, LABEL_SIZE))
            .bold_line_style(BLACK.mix(0.12))
            .light_line_style(BLACK.mix(0.04))
            .max_light_lines(4)
            .x_label_formatter(&|v| fmt_tick(*v, xmax))
            .y_label_formatter(&|v| fmt_tick(*v, ymax))
            .draw()?;
        // Failures on top of successes, so that they stay visible.
        for pass in [true, false] {
            chart.draw_series(
                data.samples
                    .iter()
                    .filter(|s| s.scheme == k && s.outcome.is_success() == pass)
                    .filter(|s| usable(s.rotation_deg) && usable(s.distance))
                    .map(|s| Circle::new((s.rotation_deg, s.distance), 3, outcome_colour(s.outcome).mix(0.8).filled())),
            )?;
        }
    }
    Ok(())
}
