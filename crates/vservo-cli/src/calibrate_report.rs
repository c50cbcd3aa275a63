//! The report of `vservo calibrate camera`: per view, a PNG with the
//! measured points, the reprojected points and the residual vectors
//! magnified by [`MAGNIFY`]; `views.csv` with each view's RMS; and
//! `report.html` listing them with the images.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use vservo::image::{GrayImage, RgbImage};
use vservo::vision::calibration::{Calibration, PlanarView};

/// Residual vectors are drawn this many times longer than they are.
pub const MAGNIFY: f64 = 50.0;

/// One view to report: its name (the image or CSV file name), its points
/// and, for image input, the image.
pub struct ReportView<'a> {
    /// File name of the view's source.
    pub name: String,
    /// The grid points and their measured pixels.
    pub view: &'a PlanarView,
    /// The grey image, when the view comes from one.
    pub image: Option<GrayImage>,
}

const MEASURED: [u8; 3] = [0, 200, 0];
const REPROJECTED: [u8; 3] = [230, 0, 0];
const RESIDUAL: [u8; 3] = [255, 200, 0];

/// Writes `residuals-K.png` per view, `views.csv` and `report.html` into
/// `out`. Views without an image are drawn on a white `width × height`
/// canvas.
pub fn write_report(out: &Path, views: &[ReportView<'_>], c: &Calibration, width: u32, height: u32) -> Result<()> {
    let mut csv = String::from("view,source,points,rms_px,outlier\n");
    let mut rows = String::new();
    let mut figures = String::new();
    for (k, v) in views.iter().enumerate() {
        let mut rgb = match &v.image {
            Some(img) => RgbImage::from_gray(img),
            None => RgbImage::from_gray(&GrayImage::filled(width, height, 255)?),
        };
        for (o, p) in v.view.object.iter().zip(&v.view.pixels) {
            rgb.draw_cross(p.x, p.y, 5, MEASURED);
            if let Some(r) = c.reproject(k, o) {
                let (u, w) = (r.x, r.y);
                rgb.draw_cross(u, w, 3, REPROJECTED);
                // on top, so that short residuals stay visible
                rgb.draw_line(u, w, u + MAGNIFY * (p.x - u), w + MAGNIFY * (p.y - w), RESIDUAL);
            }
        }
        let file = format!("residuals-{k}.png");
        rgb.save(out.join(&file)).with_context(|| format!("cannot write {}", out.join(&file).display()))?;
        let outlier = c.outliers.contains(&k);
        let _ = writeln!(csv, "{k},{},{},{:?},{outlier}", v.name, v.view.object.len(), c.view_rms[k]);
        let _ = writeln!(
            rows,
            "<tr><td>{k}</td><td>{}</td><td>{}</td><td>{:.4}</td><td>{}</td></tr>",
            html(&v.name),
            v.view.object.len(),
            c.view_rms[k],
            if outlier { "outlier" } else { "" }
        );
        let _ = writeln!(
            figures,
            "<figure><img src=\"{file}\" alt=\"view {k}\"><figcaption>view {k}: {} — RMS {:.4} px</figcaption></figure>",
            html(&v.name),
            c.view_rms[k]
        );
    }
    let cam = c.camera;
    let s = c.std_dev;
    let page = format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>Camera calibration</title>\n\
         <style>body{{font-family:sans-serif;margin:2em}}td,th{{padding:2px 10px;text-align:right}}\
         figure{{display:inline-block;margin:8px}}img{{max-width:640px}}</style></head><body>\n\
         <h1>Camera calibration</h1>\n\
         <p>{} views, RMS reprojection error {:.4} px, outlier views: {:?}.</p>\n\
         <table><tr><th></th><th>px</th><th>py</th><th>u0</th><th>v0</th><th>kud</th></tr>\n\
         <tr><th>value</th><td>{:.4}</td><td>{:.4}</td><td>{:.4}</td><td>{:.4}</td><td>{:.6}</td></tr>\n\
         <tr><th>σ</th><td>{:.2e}</td><td>{:.2e}</td><td>{:.2e}</td><td>{:.2e}</td><td>{:.2e}</td></tr></table>\n\
         <h2>Views</h2>\n<table><tr><th>view</th><th>source</th><th>points</th><th>RMS (px)</th><th></th></tr>\n{rows}</table>\n\
         <p>Green crosses: measured points; red crosses: reprojected points; \
         yellow lines: residual vectors (measured − reprojected) magnified {MAGNIFY}×.</p>\n{figures}</body></html>\n",
        views.len(),
        c.rms,
        c.outliers,
        cam.px,
        cam.py,
        cam.u0,
        cam.v0,
        cam.kud,
        s.px,
        s.py,
        s.u0,
        s.v0,
        s.kud,
    );
    let page = match (c.brown, c.std_dev.brown) {
        (Some(b), Some(sb)) => page.replace(
            "</table>\n<h2>Views</h2>",
            &format!(
                "</table>\n<p>Brown–Conrady distortion: k1 {:.6} (σ {:.2e}), k2 {:.6} (σ {:.2e}), p1 {:.3e} (σ {:.2e}), p2 {:.3e} (σ {:.2e}); \
                 the kud column is 0 (scenarios use the kud model only).</p>\n<h2>Views</h2>",
                b.k1, sb.k1, b.k2, sb.k2, b.p1, sb.p1, b.p2, sb.p2
            ),
        ),
        _ => page,
    };
    std::fs::write(out.join("views.csv"), csv).context("cannot write views.csv")?;
    std::fs::write(out.join("report.html"), page).context("cannot write report.html")?;
    Ok(())
}

/// Escapes `&`, `<`, `>` and `"` for HTML text.
fn html(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}
