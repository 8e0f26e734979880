//! Figures in the layout of the paper's Figs. 6–9, drawn from finished [`Trace`]s (the
//! plots are pure consumers of recorded data; nothing here touches physics or control):
//!
//! * a) the tangent tracking error `e_T = y_d − y` (mm);
//! * b) the desired and actual tangent position `y_d`, `y` (m);
//! * c) the force error `f_Nd − f_N` (N);
//! * d) the desired and actual normal force `f_Nd`, `f_N` (N).
//!
//! One figure per run, and overlays of several runs (PD vs fuzzy) on the same panels.
//! Written as PNG (plotters' bitmap backend) and SVG, with the bundled DejaVu Sans font
//! (no system fonts or libraries). Force panels are clipped to `±4 F` (marked in the
//! panel caption) so that a diverging run does not flatten the others.

use std::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use thiserror::Error;

use crate::sim::{Trace, TraceRow};

/// The bundled font (DejaVu Sans, see `assets/fonts/`).
static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// Plotting errors.
#[derive(Debug, Error)]
pub enum PlotError {
    /// The bundled font could not be parsed.
    #[error("bundled font could not be loaded")]
    Font,
    /// The backend failed (e.g. the file could not be written).
    #[error("drawing {path}: {message}")]
    Draw {
        /// Output file.
        path: String,
        /// Backend message.
        message: String,
    },
    /// Nothing to plot.
    #[error("no data to plot")]
    Empty,
}

/// Registers the bundled font as "sans-serif" (once per process).
pub fn register_bundled_font() -> Result<(), PlotError> {
    static RESULT: OnceLock<bool> = OnceLock::new();
    let ok = *RESULT.get_or_init(|| register_font("sans-serif", FontStyle::Normal, FONT).is_ok());
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

/// One curve set on a figure: a labelled trace.
#[derive(Debug, Clone, Copy)]
pub struct Curve<'a> {
    /// Legend label (e.g. "PD", "fuzzy").
    pub label: &'a str,
    /// The recorded run.
    pub trace: &'a Trace,
}

/// Figure size in pixels (PNG and SVG).
pub const FIGURE_SIZE: (u32, u32) = (1400, 1000);

pub(crate) const COLORS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];
const DESIRED: RGBColor = RGBColor(0, 0, 0);

/// Writes the four-panel figure as PNG and SVG. `f_final` is the desired force level `F`
/// (sets the clipping of the force panels). SVGs are decimated to at most
/// `SVG_MAX_POINTS` points per line to keep them small.
pub fn write_figure(title: &str, curves: &[Curve<'_>], f_final: f64, png: &Path, svg: &Path) -> Result<(), PlotError> {
    register_bundled_font()?;
    if curves.iter().all(|c| c.trace.rows.is_empty()) {
        return Err(PlotError::Empty);
    }
    let err = |path: &Path| {
        let p = path.display().to_string();
        move |e: String| PlotError::Draw { path: p, message: e }
    };
    {
        let root = BitMapBackend::new(png, FIGURE_SIZE).into_drawing_area();
        draw(&root, title, curves, f_final, 1).map_err(err(png))?;
        root.present().map_err(|e| e.to_string()).map_err(err(png))?;
    }
    {
        let n = curves.iter().map(|c| c.trace.rows.len()).max().unwrap_or(0);
        let stride = n.div_ceil(SVG_MAX_POINTS).max(1);
        let root = SVGBackend::new(svg, FIGURE_SIZE).into_drawing_area();
        draw(&root, title, curves, f_final, stride).map_err(err(svg))?;
        root.present().map_err(|e| e.to_string()).map_err(err(svg))?;
    }
    Ok(())
}

/// Largest number of points per line in SVG output.
pub const SVG_MAX_POINTS: usize = 2000;

type Getter = fn(&TraceRow) -> f64;

struct Panel {
    caption: &'static str,
    y_desc: &'static str,
    /// Actual quantity per curve.
    actual: Getter,
    /// Desired quantity (drawn once, from the first curve), if any.
    desired: Option<Getter>,
    /// Clip the y-range to `±clip` (None: no clipping).
    clip: Option<f64>,
    /// Where the legend goes.
    legend: SeriesLabelPosition,
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    curves: &[Curve<'_>],
    f_final: f64,
    stride: usize,
) -> Result<(), String> {
    let s = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(s)?;
    let (top, body) = root.split_vertically(56);
    top.draw(&Text::new(
        title.to_string(),
        (20, 16),
        ("sans-serif", 26).into_font().color(&BLACK),
    ))
    .map_err(s)?;
    let clip = 4.0 * f_final.abs().max(1e-9);
    let panels = [
        Panel {
            caption: "a) tracking position error e_T = y_d − y",
            y_desc: "e_T (mm)",
            actual: |r| 1e3 * r.e_t,
            desired: None,
            clip: None,
            legend: SeriesLabelPosition::UpperRight,
        },
        Panel {
            caption: "b) desired and actual tangent position",
            y_desc: "y (m)",
            actual: |r| r.y,
            desired: Some(|r| r.y_d),
            clip: None,
            legend: SeriesLabelPosition::LowerRight,
        },
        Panel {
            caption: "c) force tracking error f_d − f",
            y_desc: "f_d − f (N)",
            actual: |r| r.e_f,
            desired: None,
            clip: Some(clip),
            legend: SeriesLabelPosition::LowerRight,
        },
        Panel {
            caption: "d) desired and actual normal force",
            y_desc: "f (N)",
            actual: |r| r.f,
            desired: Some(|r| r.f_d),
            clip: Some(clip),
            legend: SeriesLabelPosition::UpperLeft,
        },
    ];
    let areas = body.split_evenly((2, 2));
    let t_end = curves
        .iter()
        .filter_map(|c| c.trace.rows.last().map(|r| r.t))
        .fold(0.0, f64::max)
        .max(1e-3);
    for (area, panel) in areas.iter().zip(panels.iter()) {
        draw_panel(area, panel, curves, t_end, stride)?;
    }
    Ok(())
}

fn y_range(panel: &Panel, curves: &[Curve<'_>]) -> (Range<f64>, bool) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let mut take = |v: f64| {
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    };
    for c in curves {
        for r in &c.trace.rows {
            take((panel.actual)(r));
            if let Some(d) = panel.desired {
                take(d(r));
            }
        }
    }
    if !lo.is_finite() {
        return (-1.0..1.0, false);
    }
    let mut clipped = false;
    if let Some(l) = panel.clip {
        if hi > l {
            hi = l;
            clipped = true;
        }
        if lo < -l {
            lo = -l;
            clipped = true;
        }
    }
    let span = hi - lo;
    let pad = if span > 0.0 {
        0.06 * span
    } else {
        lo.abs().max(1e-6) * 0.1
    };
    ((lo - pad)..(hi + pad), clipped)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    curves: &[Curve<'_>],
    t_end: f64,
    stride: usize,
) -> Result<(), String> {
    let s = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let (yr, clipped) = y_range(panel, curves);
    let caption = if clipped {
        format!("{} (y clipped)", panel.caption)
    } else {
        panel.caption.to_string()
    };
    let (ylo, yhi) = (yr.start, yr.end);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(78)
        .build_cartesian_2d(0.0..t_end, yr)
        .map_err(s)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(panel.y_desc)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(s)?;
    let clamp = |v: f64| v.clamp(ylo, yhi);
    let pts = |trace: &Trace, g: Getter| -> Vec<(f64, f64)> {
        let rows = &trace.rows;
        let mut v: Vec<(f64, f64)> = rows.iter().step_by(stride).map(|r| (r.t, clamp(g(r)))).collect();
        if let Some(last) = rows.last() {
            if v.last().map(|p| p.0) != Some(last.t) {
                v.push((last.t, clamp(g(last))));
            }
        }
        v
    };
    if let Some(d) = panel.desired {
        // One black dashed reference if every run has the same one; otherwise (e.g. the
        // force reference starts at each run's own t_sw) one dashed line per run, in the
        // run's colour.
        // (compared over the common time span: a diverged run stops early)
        let same = curves
            .windows(2)
            .all(|w| w[0].trace.rows.iter().zip(&w[1].trace.rows).all(|(a, b)| d(a) == d(b)));
        // draw the reference of the longest run when they agree
        let longest = curves.iter().max_by_key(|c| c.trace.rows.len());
        let refs: Vec<(usize, &Curve<'_>)> = if same {
            longest.into_iter().map(|c| (0, c)).collect()
        } else {
            curves.iter().enumerate().collect()
        };
        for (i, c) in refs {
            let (color, label) = if same {
                (DESIRED, "desired".to_string())
            } else {
                (COLORS[i % COLORS.len()], format!("{} (desired)", c.label))
            };
            chart
                .draw_series(DashedLineSeries::new(pts(c.trace, d), 10, 6, color.stroke_width(2)))
                .map_err(s)?
                .label(label)
                // dashed in the plot; drawn lighter in the legend to tell it from "actual"
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], color.mix(0.45).stroke_width(2)));
        }
    }
    for (i, c) in curves.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        let label = if panel.desired.is_some() {
            format!("{} (actual)", c.label)
        } else {
            c.label.to_string()
        };
        chart
            .draw_series(LineSeries::new(pts(c.trace, panel.actual), color.stroke_width(2)))
            .map_err(s)?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(3)));
    }
    chart
        .configure_series_labels()
        .position(panel.legend.clone())
        .label_font(("sans-serif", 15))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .draw()
        .map_err(s)?;
    Ok(())
}
