//! The page of a Monte Carlo sweep (`vservo sweep`): the success rate of
//! each scheme, the share of every outcome, and the sweep plots.

use std::fmt::Write as _;
use std::path::Path;

use super::run::{SCRIPT, escape_html, page_head, write_figure};
use crate::error::{ReportError, Result};
use crate::model::{SweepData, rate_colour_hex};
use crate::plots::sweep::{SweepPlot, render_sweep_png, render_sweep_svg, sweep_plot_size};

fn pct(n: usize, total: usize) -> String {
    if total == 0 { "—".into() } else { format!("{:.1} %", 100.0 * n as f64 / total as f64) }
}

fn table(data: &SweepData) -> String {
    let mut html =
        String::from("<table class=\"summary\" id=\"success-rates\">\n<tr><th>scheme</th><th>valid starts</th>");
    html.push_str("<th>success</th><th>median iterations</th>");
    for o in &data.outcomes {
        let _ = write!(html, "<th>{}</th>", escape_html(o.name()));
    }
    html.push_str("<th>invalid starts</th></tr>\n");
    for (k, label) in data.schemes.iter().enumerate() {
        let st = data.stats(k);
        let _ = write!(
            html,
            "<tr><th>{}</th><td>{}</td><td class=\"rate\" style=\"background:{};color:#ffffff\">{}</td><td>{}</td>",
            escape_html(label),
            st.valid(),
            rate_colour_hex(st.success_rate()),
            pct(st.converged, st.valid()),
            st.median_iterations.map_or("—".to_string(), |m| m.to_string())
        );
        for (o, &c) in data.outcomes.iter().zip(&st.counts) {
            // The share of the valid starts; invalid starts of all samples.
            let of = if *o == crate::model::SampleOutcome::InvalidStart { st.total } else { st.valid() };
            let _ = write!(html, "<td title=\"{}\">{c}</td>", pct(c, of));
        }
        let _ = writeln!(
            html,
            "<td title=\"{} of all samples\">{}</td></tr>",
            pct(st.invalid_starts, st.total),
            st.invalid_starts
        );
    }
    html.push_str("</table>\n");
    html
}

/// The whole sweep page, with `figures` = each plot, its PNG bytes and its
/// size in pixels.
pub fn render_sweep_html(data: &SweepData, figures: &[(SweepPlot, Vec<u8>, (u32, u32))]) -> String {
    let mut html =
        page_head(&data.title, "Monte Carlo study of the convergence domain", figures.iter().map(|f| f.1.len()));
    html.push_str(
        "<nav><a href=\"#summary\">Summary</a><a href=\"#plots\">Plots</a><a href=\"#scenario\">Scenario</a></nav>\n",
    );
    html.push_str("<section id=\"summary\">\n<h2>Summary</h2>\n<table class=\"summary\">\n");
    for (k, v) in &data.settings {
        let _ = writeln!(html, "<tr><th>{}</th><td>{}</td></tr>", escape_html(k), escape_html(v));
    }
    html.push_str("</table>\n<h3>Outcomes per scheme</h3>\n<p>Valid starts: samples whose tracked points were all in front of the camera and inside the image at the initial pose, from a start the robot can reach. Success: share of the valid starts that converged (coloured from red, 0 %, through amber, 50 %, to green, 100 %); median iterations of the converged runs; then the number of samples per outcome (hover for the share), and the invalid starts (a point outside the image or behind the camera at the start, or a start the robot cannot reach: no run, not in the success rate).</p>\n");
    html.push_str(&table(data));
    html.push_str("</section>\n<section id=\"plots\">\n<h2>Plots</h2>\n");
    for (plot, png, (w, h)) in figures {
        write_figure(&mut html, plot.stem(), plot.title(), plot.caption(), png, (*w, *h));
    }
    html.push_str("</section>\n<section id=\"scenario\">\n<h2>Scenario</h2>\n");
    for (label, text) in &data.scenarios {
        if data.scenarios.len() > 1 {
            let _ = writeln!(html, "<h3>{}</h3>", escape_html(label));
        }
        let _ = writeln!(html, "<pre class=\"scenario\">{}</pre>", escape_html(text));
    }
    let _ = write!(html, "</section>\n<script>{}</script>\n</body>\n</html>\n", SCRIPT);
    html
}

/// Renders the sweep plots (SVG and PNG) and `report.html` into `dir` and
/// returns the names of the files written.
pub fn render_sweep_into(dir: &Path, data: &SweepData) -> Result<Vec<String>> {
    crate::ensure_font()?;
    let mut names = Vec::new();
    let mut figures = Vec::new();
    for plot in SweepPlot::ALL {
        let svg_name = format!("{}.svg", plot.stem());
        let svg = render_sweep_svg(plot, data)?;
        std::fs::write(dir.join(&svg_name), svg).map_err(ReportError::io("write", dir.join(&svg_name)))?;
        names.push(svg_name);
        let png_name = format!("{}.png", plot.stem());
        let png = render_sweep_png(plot, data)?;
        std::fs::write(dir.join(&png_name), &png).map_err(ReportError::io("write", dir.join(&png_name)))?;
        figures.push((plot, png, sweep_plot_size(plot, data)));
        names.push(png_name);
    }
    let page = render_sweep_html(data, &figures);
    let html_path = dir.join(crate::REPORT_HTML);
    std::fs::write(&html_path, page).map_err(ReportError::io("write", &html_path))?;
    names.push(crate::REPORT_HTML.to_string());
    Ok(names)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::model::{SampleOutcome, SweepSample};
    use vservo_sim::runner::Outcome;

    fn data() -> SweepData {
        let outcomes: Vec<SampleOutcome> =
            [Outcome::Converged, Outcome::LocalMinimum, Outcome::FeatureLeftImage].map(SampleOutcome::Run).to_vec();
        let mut samples = Vec::new();
        for k in 0..2 {
            for i in 0..50 {
                let rot = i as f64 * 1.2;
                let o = if rot < 30.0 + 10.0 * k as f64 {
                    0
                } else if i % 2 == 0 {
                    1
                } else {
                    2
                };
                samples.push(SweepSample {
                    scheme: k,
                    sample: i,
                    rotation_deg: rot,
                    distance: 0.01 * (i % 7) as f64,
                    outcome: outcomes[o],
                    iterations: 100 + i,
                    final_error: 1e-7,
                });
            }
        }
        SweepData {
            title: "sweep".into(),
            schemes: vec!["a<b".into(), "b".into()],
            outcomes,
            samples,
            rotation_max_deg: 60.0,
            settings: vec![("samples".into(), "50".into())],
            scenarios: vec![("a".into(), "name = \"a\"".into())],
        }
    }

    #[test]
    fn stats_and_table() {
        let d = data();
        let s = d.stats(0);
        assert_eq!(s.total, 50);
        assert_eq!(s.counts.iter().sum::<usize>(), 50);
        assert_eq!(s.counts[0], 25);
        assert!((s.success_rate() - 0.5).abs() < 1e-12);
        let html = render_sweep_html(&d, &[]);
        assert!(html.contains("a&lt;b") && html.contains("50.0 %"));
        assert!(!html.contains("http://") && !html.contains("https://"));
    }

    #[test]
    fn invalid_starts_are_counted_apart_and_not_in_the_rate() {
        let mut d = data();
        d.outcomes.push(SampleOutcome::InvalidStart);
        // Scheme 0: 25 converged of 50; 10 of the failures become invalid
        // starts, so 25 of 40 valid starts converged.
        let mut n = 0;
        for s in d.samples.iter_mut().filter(|s| s.scheme == 0 && !s.outcome.is_success()) {
            if n < 10 {
                s.outcome = SampleOutcome::InvalidStart;
                n += 1;
            }
        }
        let st = d.stats(0);
        assert_eq!((st.total, st.valid(), st.invalid_starts, st.converged), (50, 40, 10, 25));
        assert!((st.success_rate() - 25.0 / 40.0).abs() < 1e-12);
        let html = render_sweep_html(&d, &[]);
        assert!(html.contains("62.5 %") && html.contains("<th>invalid starts</th>"), "{html}");
        assert!(html.contains("<td>40</td>"));
        let all_invalid = SweepData {
            samples: d
                .samples
                .iter()
                .map(|s| SweepSample { outcome: SampleOutcome::InvalidStart, ..s.clone() })
                .collect(),
            ..d.clone()
        };
        assert!(all_invalid.stats(0).success_rate().is_nan());
        // The scatter's legend names the invalid starts.
        assert!(render_sweep_svg(SweepPlot::Scatter, &d).unwrap().contains("invalid-start"));
        for p in SweepPlot::ALL {
            render_sweep_svg(p, &all_invalid).unwrap();
        }
    }

    #[test]
    fn success_rates_are_coloured_by_value() {
        use crate::model::{rate_colour, rate_colour_hex};
        assert_eq!(rate_colour(0.0), (214, 39, 40));
        assert_eq!(rate_colour(0.5), (240, 180, 0));
        assert_eq!(rate_colour(1.0), (44, 160, 44));
        assert_eq!(rate_colour(f64::NAN), (153, 153, 153));
        assert_eq!(rate_colour_hex(0.25), "#e36e14");
        // Scheme 0 converges in 25 of 50 (amber), scheme 1 in 34 of 50.
        let d = data();
        let html = render_sweep_html(&d, &[]);
        assert!(html.contains("style=\"background:#f0b400;color:#ffffff\">50.0 %"), "{html}");
        let r1 = d.stats(1).success_rate();
        assert!((r1 - 34.0 / 50.0).abs() < 1e-12);
        let expected = format!("style=\"background:{};color:#ffffff\">68.0 %", rate_colour_hex(r1));
        assert!(html.contains(&expected), "{expected}");
        assert_ne!(rate_colour_hex(r1), rate_colour_hex(0.5));
        // The scatter panel titles carry the same colours.
        let svg = render_sweep_svg(SweepPlot::Scatter, &d).unwrap();
        let (r, g, b) = rate_colour(0.5);
        assert!(
            svg.contains(&format!("#{r:02X}{g:02X}{b:02X}")) || svg.contains(&format!("rgb({r},{g},{b})")),
            "scatter title colour"
        );
    }

    #[test]
    fn plots_render_even_without_samples() {
        let d = data();
        for p in SweepPlot::ALL {
            assert!(render_sweep_svg(p, &d).unwrap().contains("<svg"));
        }
        let empty = SweepData { schemes: vec!["x".into()], ..Default::default() };
        for p in SweepPlot::ALL {
            render_sweep_svg(p, &empty).unwrap();
            render_sweep_png(p, &empty).unwrap();
        }
    }
}
