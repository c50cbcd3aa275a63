//! The time-series plots: task error, ‖e‖, camera velocity, conditioning,
//! joint space.

use plotters::coord::Shift;
use plotters::prelude::*;

#[allow(unused_imports)]
use super::DrawResult;
#[allow(unused_imports)]
use super::*;

pub(crate) fn error_plot<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    runs: &[(&str, &RunData)],
    cmp: bool,
) -> DrawResult<DB> {
    let mut curves = Vec::new();
    let mut legend = Vec::new();
    for (k, (label, r)) in runs.iter().enumerate() {
        for i in 0..r.error_dim() {
            let pts: Vec<_> =
                r.iterations.iter().map(|it| (it.iter as f64, it.e.get(i).copied().unwrap_or(f64::NAN))).collect();
            let c = if cmp { colour(k) } else { colour(i) };
            curves.push(Curve::new(c, pts));
            if !cmp {
                legend.push(entry(r.error_name(i), Swatch::Line(c)));
            }
        }
        if cmp {
            legend.push(entry(*label, Swatch::Line(colour(k))));
        }
    }
    let area = with_legend(area, &legend)?;
    series_panel(&area, &Panel { title: "", x_desc: "iterations number", y_desc: "e", log_y: false }, &curves)
}

pub(crate) fn error_norm_plot<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    runs: &[(&str, &RunData)],
    cmp: bool,
) -> DrawResult<DB> {
    let mut curves = Vec::new();
    let mut legend = Vec::new();
    for (k, (label, r)) in runs.iter().enumerate() {
        let c = colour(k);
        curves.push(Curve::new(c, iter_x(r).zip(r.iterations.iter().map(|it| it.e_norm)).collect()));
        if cmp {
            legend.push(entry(*label, Swatch::Line(c)));
        } else if r.level_count() > 1 {
            // A priority stack: each level's ‖e_i‖ beside the whole ‖e‖.
            legend.push(entry("‖e‖", Swatch::Line(c)));
            for level in 0..r.level_count() {
                let norms = r.iterations.iter().map(|it| r.level_error_norm(it, level).unwrap_or(f64::NAN));
                curves.push(Curve { colour: colour(level + 1), points: iter_x(r).zip(norms).collect(), dashed: true });
                legend.push(entry(format!("‖e{level}‖ (level {level})"), Swatch::Dashed(colour(level + 1))));
            }
        }
    }
    let area = with_legend(area, &legend)?;
    series_panel(&area, &Panel { title: "", x_desc: "iterations number", y_desc: "‖e‖", log_y: true }, &curves)
}

pub(crate) fn screw_series(r: &RunData, comp: usize, applied: bool) -> Vec<(f64, f64)> {
    r.iterations.iter().map(|it| (it.iter as f64, if applied { it.a[comp] } else { it.v[comp] })).collect()
}

pub(crate) fn velocity_plot<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    runs: &[(&str, &RunData)],
    cmp: bool,
    applied: bool,
) -> DrawResult<DB> {
    const UNITS: [&str; 6] = ["m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s"];
    if cmp {
        let mut legend: Vec<_> =
            runs.iter().enumerate().map(|(k, (l, _))| entry(*l, Swatch::Line(colour(k)))).collect();
        if applied {
            legend.push(entry("commanded", Swatch::Dashed(DARK)));
        }
        let area = with_legend(area, &legend)?;
        let panels = area.split_evenly((2, 3));
        for (comp, panel) in panels.iter().enumerate() {
            let mut curves = Vec::new();
            for (k, (_, r)) in runs.iter().enumerate() {
                if applied {
                    curves.push(Curve { colour: colour(k), points: screw_series(r, comp, false), dashed: true });
                }
                curves.push(Curve::new(colour(k), screw_series(r, comp, applied)));
            }
            let title = format!("{} ({})", VELOCITY_NAMES[comp], UNITS[comp]);
            series_panel(
                panel,
                &Panel { title: &title, x_desc: "iterations number", y_desc: UNITS[comp], log_y: false },
                &curves,
            )?;
        }
        return Ok(());
    }
    let halves = area.split_evenly((2, 1));
    for (h, half) in halves.iter().enumerate() {
        let mut curves = Vec::new();
        let mut legend = Vec::new();
        for (j, comp) in (3 * h..3 * h + 3).enumerate() {
            let c = colour(j);
            for (_, r) in runs {
                if applied {
                    curves.push(Curve { colour: c, points: screw_series(r, comp, false), dashed: true });
                }
                curves.push(Curve::new(c, screw_series(r, comp, applied)));
            }
            legend.push(entry(VELOCITY_NAMES[comp], Swatch::Line(c)));
        }
        if applied {
            legend.push(entry("commanded", Swatch::Dashed(DARK)));
        }
        let inner = with_legend(half, &legend)?;
        let (title, unit) = if h == 0 { ("translation v", "v (m/s)") } else { ("rotation ω", "ω (rad/s)") };
        series_panel(&inner, &Panel { title, x_desc: "iterations number", y_desc: unit, log_y: false }, &curves)?;
    }
    Ok(())
}

pub(crate) fn conditioning_plot<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    runs: &[(&str, &RunData)],
    cmp: bool,
) -> DrawResult<DB> {
    let legend: Vec<_> = if cmp {
        runs.iter().enumerate().map(|(k, (l, _))| entry(*l, Swatch::Line(colour(k)))).collect()
    } else {
        vec![]
    };
    let area = with_legend(area, &legend)?;
    let halves = area.split_evenly((2, 1));
    let cond: Vec<_> = runs
        .iter()
        .enumerate()
        .map(|(k, (_, r))| {
            let c = if cmp { colour(k) } else { colour(0) };
            Curve::new(c, iter_x(r).zip(r.iterations.iter().map(|it| it.cond_l_hat.unwrap_or(f64::NAN))).collect())
        })
        .collect();
    let eig: Vec<_> = runs
        .iter()
        .enumerate()
        .map(|(k, (_, r))| {
            let c = if cmp { colour(k) } else { colour(1) };
            Curve::new(
                c,
                iter_x(r).zip(r.iterations.iter().map(|it| it.min_eig_l_hat_pinv_l.unwrap_or(f64::NAN))).collect(),
            )
        })
        .collect();
    series_panel(
        &halves[0],
        &Panel {
            title: "condition number of L_est (the L used by the control law)",
            x_desc: "iterations number",
            y_desc: "cond(L_est)",
            log_y: true,
        },
        &cond,
    )?;
    series_panel(
        &halves[1],
        &Panel {
            title: "smallest eigenvalue of L_est⁺ L (> 0 for local stability)",
            x_desc: "iterations number",
            y_desc: "λmin(L_est⁺ L)",
            log_y: false,
        },
        &eig,
    )
}

pub(crate) fn joints_plot<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    runs: &[(&str, &RunData)],
    cmp: bool,
) -> DrawResult<DB> {
    let halves = area.split_evenly((2, 1));
    for (h, half) in halves.iter().enumerate() {
        let mut curves = Vec::new();
        let mut legend = Vec::new();
        for (k, (label, r)) in runs.iter().enumerate() {
            let Some(j) = &r.joints else { continue };
            let (values, names) = if h == 0 { (&j.q, &j.q_names) } else { (&j.q_dot, &j.q_dot_names) };
            for (i, name) in names.iter().enumerate() {
                let pts: Vec<_> = r
                    .iterations
                    .iter()
                    .zip(values)
                    .map(|(it, q)| (it.iter as f64, q.get(i).copied().unwrap_or(f64::NAN)))
                    .collect();
                let c = if cmp { colour(k) } else { colour(i) };
                curves.push(Curve::new(c, pts));
                if !cmp {
                    legend.push(entry(name.as_str(), Swatch::Line(c)));
                }
            }
            if cmp && h == 0 {
                legend.push(entry(*label, Swatch::Line(colour(k))));
            }
        }
        let inner = with_legend(half, &legend)?;
        let (title, unit) =
            if h == 0 { ("joint positions q", "q (rad, m)") } else { ("joint velocities q̇", "q̇ (rad/s, m/s)") };
        series_panel(&inner, &Panel { title, x_desc: "iterations number", y_desc: unit, log_y: false }, &curves)?;
    }
    Ok(())
}
