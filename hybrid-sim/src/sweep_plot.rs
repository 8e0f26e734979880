//! Figures of `hybrid-sim sweep`, drawn from finished [`SweepRun`]s with the conventions
//! of [`crate::plot`] (plotters, PNG and SVG, bundled DejaVu Sans):
//!
//! * `sweep_errors`: empirical CDFs of the RMS tangent error (mm) and the RMS force error
//!   (N), one curve per controller, one column per force profile, log x axis. Each curve
//!   is normalised by the number of runs of its controller and profile, so runs without
//!   a value (no contact for the force error, failed runs) keep it below 1.
//! * `sweep_vs_stiffness`: the same two errors against the true wall stiffness `k_e`,
//!   log–log, one dot per run (dots for completed runs, crosses for runs that diverged or
//!   whose controller failed).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::plot::{register_bundled_font, PlotError, COLORS, FIGURE_SIZE};
use crate::sweep::{SweepController, SweepRun};
use crate::trajectory::ForceShape;

/// One error quantity of the sweep figures.
struct Quantity {
    caption: &'static str,
    axis: &'static str,
    get: fn(&SweepRun) -> Option<f64>,
}

const QUANTITIES: [Quantity; 2] = [
    Quantity {
        caption: "RMS tangent error",
        axis: "rms e_T (mm)",
        get: |r| r.metrics.map(|m| 1e3 * m.rms_tangent_error_m).filter(|v| !v.is_nan()),
    },
    Quantity {
        caption: "RMS force error",
        axis: "rms e_f (N)",
        get: |r| r.metrics.map(|m| m.rms_force_error_n).filter(|v| !v.is_nan()),
    },
];

/// Which controllers and profiles appear, in first-seen order.
fn present(runs: &[SweepRun]) -> (Vec<SweepController>, Vec<ForceShape>) {
    let mut cs = Vec::new();
    let mut fs = Vec::new();
    for r in runs {
        if !cs.contains(&r.controller) {
            cs.push(r.controller);
        }
        if !fs.contains(&r.force) {
            fs.push(r.force);
        }
    }
    (cs, fs)
}

/// Log-axis range covering every positive value (decade-padded a little).
fn log_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for v in values.filter(|v| v.is_finite() && *v > 0.0) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (1e-3, 1.0);
    }
    if hi <= lo {
        hi = lo * 10.0;
    }
    (lo / 1.5, hi * 1.5)
}

/// Tick labels of a log axis: plain for 1e-3 ≤ |v| < 1e4, else `1e-5` style.
fn log_label(v: &f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if (1e-3..1e4).contains(&a) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        let s = format!("{v:.0e}");
        s.replace("e-0", "e-").replace("e0", "e")
    }
}

/// 1-2-3-5 ticks per decade within `[lo, hi]`.
fn ticks_125(lo: f64, hi: f64) -> Vec<f64> {
    let mut v = Vec::new();
    let mut d = 10f64.powf(lo.log10().floor());
    while d <= hi {
        for m in [1.0, 2.0, 3.0, 5.0] {
            let t = m * d;
            if t >= lo && t <= hi {
                v.push(t);
            }
        }
        d *= 10.0;
    }
    v
}

fn write_both(
    png: &Path,
    svg: &Path,
    draw: impl Fn(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), String>,
    draw_svg: impl Fn(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), String>,
) -> Result<(), PlotError> {
    register_bundled_font()?;
    let err = |path: &Path| {
        let p = path.display().to_string();
        move |e: String| PlotError::Draw { path: p, message: e }
    };
    {
        let root = BitMapBackend::new(png, FIGURE_SIZE).into_drawing_area();
        draw(&root).map_err(err(png))?;
        root.present().map_err(|e| e.to_string()).map_err(err(png))?;
    }
    {
        let root = SVGBackend::new(svg, FIGURE_SIZE).into_drawing_area();
        draw_svg(&root).map_err(err(svg))?;
        root.present().map_err(|e| e.to_string()).map_err(err(svg))?;
    }
    Ok(())
}

/// How a legend entry is drawn.
#[derive(Clone, Copy)]
enum Mark {
    Line,
    Dot,
    Cross,
}

/// Fills the figure, writes the title and one shared legend row under it; returns the
/// area left for the panels.
fn header<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    legend: &[(String, RGBColor, Mark)],
) -> Result<DrawingArea<DB, Shift>, String> {
    let s = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(s)?;
    let (top, body) = root.split_vertically(92);
    top.draw(&Text::new(
        title.to_string(),
        (20, 14),
        ("sans-serif", 26).into_font().color(&BLACK),
    ))
    .map_err(s)?;
    let font = ("sans-serif", 18).into_font().color(&BLACK);
    let (mut x, y) = (28i32, 68i32);
    for (label, color, mark) in legend {
        match mark {
            Mark::Line => top
                .draw(&PathElement::new(vec![(x, y), (x + 28, y)], color.stroke_width(3)))
                .map_err(s)?,
            Mark::Dot => top.draw(&Circle::new((x + 14, y), 5, color.filled())).map_err(s)?,
            Mark::Cross => top
                .draw(&Cross::new((x + 14, y), 6, color.stroke_width(2)))
                .map_err(s)?,
        }
        x += 36;
        top.draw(&Text::new(label.clone(), (x, y - 10), font.clone()))
            .map_err(s)?;
        let (w, _) = top.estimate_text_size(label, &font).map_err(s)?;
        x += w as i32 + 30;
    }
    Ok(body)
}

fn color_of(cs: &[SweepController], c: SweepController) -> RGBColor {
    COLORS[cs.iter().position(|&x| x == c).unwrap_or(0) % COLORS.len()]
}

fn draw_ecdf<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, runs: &[SweepRun], title: &str) -> Result<(), String> {
    let s = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let (cs, fs) = present(runs);
    let legend: Vec<(String, RGBColor, Mark)> = cs
        .iter()
        .map(|&c| {
            let n = runs.iter().filter(|r| r.controller == c).count();
            let bad = runs.iter().filter(|r| r.controller == c && !r.completed()).count();
            let label = if bad > 0 {
                format!("{}: {bad} of {n} runs diverged", c.title())
            } else {
                c.title().to_string()
            };
            (label, color_of(&cs, c), Mark::Line)
        })
        .collect();
    let body = header(root, title, &legend)?;
    let areas = body.split_evenly((QUANTITIES.len(), fs.len().max(1)));
    for (qi, q) in QUANTITIES.iter().enumerate() {
        let (lo, hi) = log_range(runs.iter().filter_map(q.get));
        for (fi, &force) in fs.iter().enumerate() {
            let area = &areas[qi * fs.len() + fi];
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!("{}, {}: ECDF over draws", q.caption, force.title()),
                    ("sans-serif", 20),
                )
                .margin(12)
                .x_label_area_size(42)
                .y_label_area_size(64)
                .build_cartesian_2d((lo..hi).log_scale(), 0.0..1.02)
                .map_err(s)?;
            chart
                .configure_mesh()
                .x_desc(q.axis)
                .y_desc("fraction of runs ≤ x")
                .x_label_formatter(&log_label)
                .label_style(("sans-serif", 15))
                .axis_desc_style(("sans-serif", 17))
                .light_line_style(RGBColor(244, 244, 244))
                .draw()
                .map_err(s)?;
            for &c in &cs {
                let sel: Vec<&SweepRun> = runs.iter().filter(|r| r.force == force && r.controller == c).collect();
                let n = sel.len().max(1) as f64;
                let mut v: Vec<f64> = sel.iter().filter_map(|r| (q.get)(r)).map(|v| v.clamp(lo, hi)).collect();
                v.sort_by(f64::total_cmp);
                let mut pts = vec![(lo, 0.0)];
                for (k, &x) in v.iter().enumerate() {
                    pts.push((x, k as f64 / n));
                    pts.push((x, (k + 1) as f64 / n));
                }
                pts.push((hi, v.len() as f64 / n));
                let color = color_of(&cs, c);
                chart
                    .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                    .map_err(s)?;
            }
        }
    }
    Ok(())
}

fn draw_scatter<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    runs: &[SweepRun],
    title: &str,
) -> Result<(), String> {
    let s = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let (cs, fs) = present(runs);
    let mut legend: Vec<(String, RGBColor, Mark)> = cs
        .iter()
        .map(|&c| (c.title().to_string(), color_of(&cs, c), Mark::Dot))
        .collect();
    if runs.iter().any(|r| !r.completed()) {
        legend.push((
            "diverged (metrics until the stop)".into(),
            RGBColor(90, 90, 90),
            Mark::Cross,
        ));
    }
    let body = header(root, title, &legend)?;
    let (klo, khi) = log_range(runs.iter().map(|r| r.draw.k_e));
    let (klo, khi) = (klo * 1.4, khi / 1.4);
    let areas = body.split_evenly((QUANTITIES.len(), fs.len().max(1)));
    for (qi, q) in QUANTITIES.iter().enumerate() {
        let (lo, hi) = log_range(runs.iter().filter_map(q.get));
        for (fi, &force) in fs.iter().enumerate() {
            let area = &areas[qi * fs.len() + fi];
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!("{} against true wall stiffness, {}", q.caption, force.title()),
                    ("sans-serif", 20),
                )
                .margin(12)
                .x_label_area_size(42)
                .y_label_area_size(64)
                .build_cartesian_2d(
                    (klo..khi).log_scale().with_key_points(ticks_125(klo, khi)),
                    (lo..hi).log_scale(),
                )
                .map_err(s)?;
            chart
                .configure_mesh()
                .x_desc("true wall stiffness k_e (N/m)")
                .y_desc(q.axis)
                .x_label_formatter(&log_label)
                .y_label_formatter(&log_label)
                .label_style(("sans-serif", 15))
                .axis_desc_style(("sans-serif", 17))
                .light_line_style(RGBColor(244, 244, 244))
                .draw()
                .map_err(s)?;
            for &c in &cs {
                let color = color_of(&cs, c);
                let sel = || runs.iter().filter(move |r| r.force == force && r.controller == c);
                let pt = |r: &SweepRun| (q.get)(r).map(|v| (r.draw.k_e, v.clamp(lo, hi)));
                chart
                    .draw_series(
                        sel()
                            .filter(|r| r.completed())
                            .filter_map(pt)
                            .map(move |p| Circle::new(p, 2, color.mix(0.55).filled())),
                    )
                    .map_err(s)?;
                chart
                    .draw_series(
                        sel()
                            .filter(|r| !r.completed())
                            .filter_map(pt)
                            .map(move |p| Cross::new(p, 3, color.mix(0.7).stroke_width(1))),
                    )
                    .map_err(s)?;
            }
        }
    }
    Ok(())
}

/// Writes `sweep_errors.{png,svg}` and `sweep_vs_stiffness.{png,svg}` into `dir`;
/// returns the paths written.
pub fn write_sweep_figures(runs: &[SweepRun], dir: &Path) -> Result<Vec<std::path::PathBuf>, PlotError> {
    if runs.is_empty() {
        return Err(PlotError::Empty);
    }
    let draws = runs.iter().map(|r| r.draw.index).max().map_or(0, |m| m + 1);
    let (_, fs) = present(runs);
    let profiles: Vec<&str> = fs.iter().map(|&f| f.label()).collect();
    let mut written = Vec::new();
    let t1 = format!(
        "Sweep, {draws} draws ({} profiles): distribution of the RMS errors",
        profiles.join(", ")
    );
    let (png, svg) = (dir.join("sweep_errors.png"), dir.join("sweep_errors.svg"));
    write_both(&png, &svg, |a| draw_ecdf(a, runs, &t1), |a| draw_ecdf(a, runs, &t1))?;
    written.extend([png, svg]);
    let t2 = format!("Sweep, {draws} draws: RMS errors against the true wall stiffness (estimate fixed)");
    let (png, svg) = (dir.join("sweep_vs_stiffness.png"), dir.join("sweep_vs_stiffness.svg"));
    write_both(
        &png,
        &svg,
        |a| draw_scatter(a, runs, &t2),
        |a| draw_scatter(a, runs, &t2),
    )?;
    written.extend([png, svg]);
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_labels() {
        assert_eq!(log_label(&0.01), "0.01");
        assert_eq!(log_label(&100.0), "100");
        assert_eq!(log_label(&1e-5), "1e-5");
        assert_eq!(log_label(&1e5), "1e5");
    }
}
