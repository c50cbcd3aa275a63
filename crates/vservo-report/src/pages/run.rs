//! `report.html`: one self-contained page (inline CSS, plots embedded as
//! base64 PNG data URIs, no network, no external font or script) with the
//! summary table, every plot and the scenario text.

use std::fmt::Write as _;

use crate::ReportInput;
use crate::model::RunData;
use crate::plots::Plot;
use vservo_sim::runner::Outcome;

/// Escapes `&`, `<`, `>`, `"` and `'` for HTML text and attribute values.
pub fn escape_html(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + s.len() / 8);
    for ch in s.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// Standard base64 (RFC 4648, with `=` padding) of `bytes`.
pub fn base64_encode(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], chunk.get(1).copied().unwrap_or(0), chunk.get(2).copied().unwrap_or(0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        let sextet = |k: u32| char::from(ALPHABET[((n >> (18 - 6 * k)) & 63) as usize]);
        out.push(sextet(0));
        out.push(sextet(1));
        out.push(if chunk.len() > 1 { sextet(2) } else { '=' });
        out.push(if chunk.len() > 2 { sextet(3) } else { '=' });
    }
    out
}

fn fmt_opt(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map(f).unwrap_or_else(|| "—".to_string())
}

fn summary_rows(r: &RunData) -> Vec<(String, String)> {
    let mut rows = vec![
        ("outcome".to_string(), r.outcome.map_or("—".to_string(), |o| o.name().to_string())),
        ("iterations".to_string(), r.iterations.len().to_string()),
        ("final ‖e‖".to_string(), fmt_opt(r.final_error_norm(), |e| format!("{e:.3e}"))),
    ];
    if let Some(last) = r.iterations.last().filter(|_| r.level_count() > 1) {
        let per_level: Vec<String> = (0..r.level_count())
            .filter_map(|l| r.level_error_norm(last, l).map(|e| format!("level {l}: {e:.3e}")))
            .collect();
        rows.push(("final ‖e‖ per level".to_string(), per_level.join(", ")));
    }
    rows.extend([
        ("time (s)".to_string(), fmt_opt(r.final_time(), |t| format!("{t:.3}"))),
        ("dt (s)".to_string(), if r.dt.is_finite() { format!("{}", r.dt) } else { "—".to_string() }),
    ]);
    rows.extend(r.summary.iter().cloned());
    rows
}

/// The CSS class of an outcome cell.
fn outcome_class(outcome: Option<Outcome>) -> &'static str {
    match outcome {
        Some(Outcome::Converged) => "good",
        Some(
            Outcome::LocalMinimum
            | Outcome::FeatureLeftImage
            | Outcome::Diverged
            | Outcome::JointLimit
            | Outcome::IterationLimit
            | Outcome::PoseLost
            | Outcome::TrackLost
            | Outcome::Oscillation,
        ) => "bad",
        None => "",
    }
}

fn summary_table(input: &ReportInput<'_>) -> String {
    let runs = input.runs();
    let mut html = String::from("<table class=\"summary\">\n");
    if runs.is_empty() {
        html.push_str("<tr><td>no run</td></tr>\n</table>\n");
        return html;
    }
    let per_run: Vec<Vec<(String, String)>> = runs.iter().map(|(_, r)| summary_rows(r)).collect();
    // Keys in order of first appearance over the runs.
    let mut keys: Vec<&str> = Vec::new();
    for rows in &per_run {
        for (k, _) in rows {
            if !keys.contains(&k.as_str()) {
                keys.push(k);
            }
        }
    }
    if input.is_comparison() {
        html.push_str("<tr><th></th>");
        for (label, _) in &runs {
            let _ = write!(html, "<th>{}</th>", escape_html(label));
        }
        html.push_str("</tr>\n");
    }
    for key in keys {
        let _ = write!(html, "<tr><th>{}</th>", escape_html(key));
        for (rows, (_, run)) in per_run.iter().zip(&runs) {
            let value = rows.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str()).unwrap_or("—");
            let class = if key == "outcome" { outcome_class(run.outcome) } else { "" };
            if class.is_empty() {
                let _ = write!(html, "<td>{}</td>", escape_html(value));
            } else {
                let _ = write!(html, "<td class=\"{class}\">{}</td>", escape_html(value));
            }
        }
        html.push_str("</tr>\n");
    }
    html.push_str("</table>\n");
    html
}

/// The page style (shared by the run and sweep reports).
pub const CSS: &str = "
body{font-family:'DejaVu Sans',Verdana,Arial,sans-serif;margin:0 auto;max-width:1180px;padding:16px 24px;color:#222;background:#fff}
h1{font-size:1.6em;margin:.2em 0}
h2{font-size:1.25em;border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.6em}
p.meta{color:#666;margin:.2em 0 1em}
table.summary{border-collapse:collapse;font-size:.95em}
table.summary th,table.summary td{border:1px solid #ccc;padding:4px 10px;text-align:left;vertical-align:top}
table.summary th{background:#f3f3f3;font-weight:600}
td.good{color:#1a7f1a;font-weight:600}
td.bad{color:#b00020;font-weight:600}
figure{margin:1.2em 0;padding:0}
figure img{max-width:100%;height:auto;border:1px solid #ddd}
figcaption{font-size:.92em;color:#444;margin-top:.3em}
figcaption code{font-size:.95em}
pre{background:#f7f7f7;border:1px solid #ddd;padding:10px;overflow-x:auto;font-size:.9em}
nav a{margin-right:1em}
";

/// Sets `data-loaded="true"` on `<body>` once every image has decoded
/// (used by the headless-browser test; harmless otherwise).
/// The script shared by the report pages (marks the page loaded once every image is decoded).
pub const SCRIPT: &str = "
(function(){
  function check(){
    var imgs=document.images, ok=0;
    for(var i=0;i<imgs.length;i++){ if(imgs[i].complete && imgs[i].naturalWidth>0){ ok++; } }
    document.body.setAttribute('data-images-total', String(imgs.length));
    document.body.setAttribute('data-images-loaded', String(ok));
    document.body.setAttribute('data-loaded', ok===imgs.length ? 'true' : 'false');
  }
  if(document.readyState==='complete'){ check(); } else { window.addEventListener('load', check); }
})();
";

/// One embedded plot: the PNG as a data URI, its caption and the names of
/// its SVG and PNG files.
pub fn write_figure(html: &mut String, stem: &str, title: &str, caption: &str, png: &[u8], (w, h): (u32, u32)) {
    let _ = write!(
        html,
        "<figure id=\"plot-{stem}\">\n<img alt=\"{alt}\" width=\"{w}\" height=\"{h}\" src=\"data:image/png;base64,{data}\">\n\
         <figcaption><b>{alt}.</b> {cap} <span class=\"files\">(<code>{stem}.svg</code>, <code>{stem}.png</code>)</span></figcaption>\n</figure>\n",
        alt = escape_html(title),
        cap = escape_html(caption),
        data = base64_encode(png),
    );
}

/// A page's beginning up to its `<h1>` and subtitle, in a string sized for
/// the PNG figures of byte lengths `figures` (embedded as base64).
pub fn page_head(title: &str, subtitle: &str, figures: impl Iterator<Item = usize>) -> String {
    let mut html = String::with_capacity(figures.map(|n| n * 4 / 3 + 512).sum::<usize>() + 16_384);
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{t}</title>\n<style>{CSS}</style>\n</head>\n<body data-loaded=\"false\">\n\
         <h1>{t}</h1>\n<p class=\"meta\">vservo {v}: {subtitle}</p>\n",
        t = escape_html(title),
        v = env!("CARGO_PKG_VERSION"),
        subtitle = escape_html(subtitle),
    );
    html
}

/// The file name of a camera-in-the-loop image of the report (`what`:
/// `first`, `last` or `animation`; `run`: the run's index in a comparison).
pub fn camera_file_name(what: &str, run: Option<usize>) -> String {
    match run {
        None => format!("camera-{what}.png"),
        Some(k) => format!("camera-{what}-{k}.png"),
    }
}

/// The "Camera" section: first and last frames and the animation of every
/// camera-in-the-loop run (nothing without one).
fn camera_section(input: &ReportInput<'_>) -> String {
    let runs = input.runs();
    let mut html = String::new();
    if runs.iter().all(|(_, r)| r.camera.is_none()) {
        return html;
    }
    html.push_str("<section id=\"camera\">\n<h2>Camera</h2>\n");
    for (k, (label, r)) in runs.iter().enumerate() {
        let Some(c) = &r.camera else { continue };
        if input.is_comparison() {
            let _ = writeln!(html, "<h3>{}</h3>", escape_html(label));
        }
        let run = input.is_comparison().then_some(k);
        let (w, h) = c.frame_size;
        let (aw, ah) = c.animation_size;
        for (what, title, png, (w, h)) in [
            ("first", format!("First frame (iteration {})", c.first_iteration), &c.first_png, (w, h)),
            ("last", format!("Last frame (iteration {})", c.last_iteration), &c.last_png, (w, h)),
            ("animation", format!("The run, {} frames", c.animation_frames), &c.animation_png, (aw, ah)),
        ] {
            let _ = write!(
                html,
                "<figure id=\"camera-{what}{suffix}\">\n<img alt=\"{alt}\" width=\"{w}\" height=\"{h}\" src=\"data:image/png;base64,{data}\">\n\
                 <figcaption><b>{alt}.</b> {legend} <span class=\"files\">(<code>{file}</code>)</span></figcaption>\n</figure>\n",
                suffix = run.map(|k| format!("-{k}")).unwrap_or_default(),
                alt = escape_html(&title),
                legend = escape_html(&c.legend),
                data = base64_encode(png),
                file = camera_file_name(what, run),
            );
        }
    }
    html.push_str("</section>\n");
    html
}

/// The whole page for `input`, with `figures` = each plot and its PNG bytes
/// (embedded as data URIs) and its size in pixels.
pub fn render_html(input: &ReportInput<'_>, figures: &[(Plot, Vec<u8>, (u32, u32))]) -> String {
    let title = input.title();
    let mut html = page_head(&title, "visual servoing simulation report", figures.iter().map(|f| f.1.len()));
    html.push_str(
        "<nav><a href=\"#summary\">Summary</a><a href=\"#plots\">Plots</a><a href=\"#scenario\">Scenario</a></nav>\n",
    );
    html.push_str("<section id=\"summary\">\n<h2>Summary</h2>\n");
    html.push_str(&summary_table(input));
    html.push_str("</section>\n");
    html.push_str(&camera_section(input));
    html.push_str("<section id=\"plots\">\n<h2>Plots</h2>\n");
    for (plot, png, (w, h)) in figures {
        write_figure(&mut html, plot.stem(), plot.title(), plot.caption(), png, (*w, *h));
    }
    html.push_str("</section>\n<section id=\"scenario\">\n<h2>Scenario</h2>\n");
    let runs = input.runs();
    if runs.is_empty() {
        html.push_str("<p>no run</p>\n");
    }
    for (label, r) in &runs {
        if input.is_comparison() {
            let _ = writeln!(html, "<h3>{}</h3>", escape_html(label));
        }
        if r.scenario_toml.is_empty() {
            html.push_str("<p>(no scenario text)</p>\n");
        } else {
            let _ = writeln!(html, "<pre class=\"scenario\">{}</pre>", escape_html(&r.scenario_toml));
        }
    }
    let _ = write!(html, "</section>\n<script>{SCRIPT}</script>\n</body>\n</html>\n");
    html
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648_vectors() {
        let cases = [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ];
        for (i, o) in cases {
            assert_eq!(base64_encode(i.as_bytes()), o);
        }
        assert_eq!(base64_encode(&[0xff, 0xfe, 0xfd]), "//79");
    }

    #[test]
    fn escaping() {
        assert_eq!(escape_html("<a href=\"x\">&'</a>"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;&lt;/a&gt;");
    }

    #[test]
    fn page_escapes_scenario_and_has_summary() {
        let run = RunData {
            name: "a<b".into(),
            scenario_toml: "name = \"</pre><script>alert(1)</script>\"\n".into(),
            outcome: Some(Outcome::Converged),
            summary: vec![("gain λ".into(), "0.5".into())],
            ..Default::default()
        };
        let html = render_html(&ReportInput::Single(&run), &[]);
        assert!(!html.contains("<script>alert"), "scenario text must be escaped");
        assert!(html.contains("&lt;/pre&gt;&lt;script&gt;"));
        assert!(html.contains("a&lt;b"));
        assert!(html.contains("<td class=\"good\">converged</td>"));
        assert!(html.contains("gain λ") && html.contains("0.5"));
        assert!(!html.contains("http://") && !html.contains("https://"), "no network reference");
        let runs = vec![("A".to_string(), run.clone()), ("B".to_string(), RunData::default())];
        let html = render_html(&ReportInput::Comparison(&runs), &[]);
        assert!(html.contains("<th>A</th><th>B</th>"));
    }
}
