//! Figures in the layout of the paper's Figs. 6–9, drawn from finished [`Trace`]s (the
//! plots are pure consumers of recorded data; nothing here touches physics or control):
//!
//! * a) the tangent tracking error `e_T = y_d − y` (in m, mm or µm, whichever suits the
//!   figure's largest error: [`LengthUnit::for_magnitude`]);
//! * b) the desired and actual tangent position `y_d`, `y` (m);
//! * c) the force error `f_Nd − f_N` (N);
//! * d) the desired and actual normal force `f_Nd`, `f_N` (N).
//!
//! One figure per run, and overlays of several runs (PD vs fuzzy) on the same panels.
//! Written as PNG (plotters' bitmap backend) and SVG, with the bundled DejaVu Sans font
//! (no system fonts or libraries). Force panels are clipped to `±4 F` (the caption says
//! so, with the limit: [`clip_note`]) so that a diverging run does not flatten the others.
//! The legend is the figure's, under the title (the four panels show the same runs in the
//! same colours), so it never covers a curve; dashed references have a dashed mark.

use std::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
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
        draw(&root, title, curves, f_final, 1, true).map_err(err(png))?;
        root.present().map_err(|e| e.to_string()).map_err(err(png))?;
    }
    {
        let n = curves.iter().map(|c| c.trace.rows.len()).max().unwrap_or(0);
        let stride = n.div_ceil(SVG_MAX_POINTS).max(1);
        let root = SVGBackend::new(svg, FIGURE_SIZE).into_drawing_area();
        draw(&root, title, curves, f_final, stride, false).map_err(err(svg))?;
        root.present().map_err(|e| e.to_string()).map_err(err(svg))?;
    }
    Ok(())
}

/// Largest number of points per line in SVG output.
pub const SVG_MAX_POINTS: usize = 2000;

type Getter = fn(&TraceRow) -> f64;

struct Panel {
    caption: &'static str,
    y_desc: String,
    /// Actual quantity per curve (in the panel's unit).
    actual: Getter,
    /// Desired quantity (drawn once, from the first curve), if any.
    desired: Option<Getter>,
    /// Multiplies the getters' values (SI) into the panel's unit.
    scale: f64,
    /// Clip the y-range to `±clip` (None: no clipping), in the panel's unit `unit`.
    clip: Option<f64>,
    /// Unit of the y axis, for the clip note.
    unit: &'static str,
}

/// A length unit for an axis: how many of it make a metre, and its symbol.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LengthUnit {
    /// Units per metre (1, 1e3, 1e6).
    pub per_metre: f64,
    /// Symbol ("m", "mm", "µm").
    pub symbol: &'static str,
}

impl LengthUnit {
    /// The largest of m, mm and µm in which `max_abs_m` (the largest magnitude to show, in
    /// metres) is at least 1, so that tick labels need few decimals; µm below 1 µm, m for
    /// zero or non-finite magnitudes.
    pub fn for_magnitude(max_abs_m: f64) -> Self {
        const UNITS: [LengthUnit; 3] = [
            LengthUnit {
                per_metre: 1.0,
                symbol: "m",
            },
            LengthUnit {
                per_metre: 1e3,
                symbol: "mm",
            },
            LengthUnit {
                per_metre: 1e6,
                symbol: "µm",
            },
        ];
        if !(max_abs_m.is_finite() && max_abs_m > 0.0) {
            return UNITS[0];
        }
        UNITS
            .into_iter()
            .find(|u| max_abs_m * u.per_metre >= 1.0)
            .unwrap_or(UNITS[2])
    }
}

/// The caption note of a panel whose y range is clipped to `±limit` `unit`:
/// `"y clipped to ±40 N"` (at most 3 significant digits).
pub fn clip_note(limit: f64, unit: &str) -> String {
    format!("y clipped to ±{} {unit}", short_number(limit))
}

/// `v` with at most 3 significant digits and no trailing zeros (`40`, `42.5`, `0.05`).
fn short_number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let decimals = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    curves: &[Curve<'_>],
    f_final: f64,
    stride: usize,
    bitmap: bool,
) -> Result<(), String> {
    let s = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(s)?;
    let clip = 4.0 * f_final.abs().max(1e-9);
    let max_e_t = curves
        .iter()
        .flat_map(|c| c.trace.rows.iter().map(|r| r.e_t.abs()))
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    let len_unit = LengthUnit::for_magnitude(max_e_t);
    let panels = [
        Panel {
            caption: "a) tracking position error e_T = y_d − y",
            y_desc: format!("e_T ({})", len_unit.symbol),
            actual: |r| r.e_t,
            desired: None,
            scale: len_unit.per_metre,
            clip: None,
            unit: len_unit.symbol,
        },
        Panel {
            caption: "b) desired and actual tangent position",
            y_desc: "y (m)".to_string(),
            actual: |r| r.y,
            desired: Some(|r| r.y_d),
            scale: 1.0,
            clip: None,
            unit: "m",
        },
        Panel {
            caption: "c) force tracking error f_d − f",
            y_desc: "f_d − f (N)".to_string(),
            actual: |r| r.e_f,
            desired: None,
            scale: 1.0,
            clip: Some(clip),
            unit: "N",
        },
        Panel {
            caption: "d) desired and actual normal force",
            y_desc: "f (N)".to_string(),
            actual: |r| r.f,
            desired: Some(|r| r.f_d),
            scale: 1.0,
            clip: Some(clip),
            unit: "N",
        },
    ];
    let shared = panels
        .iter()
        .filter_map(|p| p.desired)
        .all(|d| shared_reference(curves, d));
    let has_desired = panels.iter().any(|p| p.desired.is_some());
    let entries = legend_entries(curves, has_desired, shared);
    let body = draw_header(root, title, &entries)?;
    let areas = body.split_evenly((2, 2));
    let t_end = curves
        .iter()
        .filter_map(|c| c.trace.rows.last().map(|r| r.t))
        .fold(0.0, f64::max)
        .max(1e-3);
    for (area, panel) in areas.iter().zip(panels.iter()) {
        draw_panel(area, panel, curves, t_end, stride, bitmap)?;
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
            take(panel.scale * (panel.actual)(r));
            if let Some(d) = panel.desired {
                take(panel.scale * d(r));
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

/// One drawn line of a panel.
struct Series {
    color: RGBColor,
    dashed: bool,
    points: Vec<(f64, f64)>,
}

/// The points of `g` over `trace` in the panel's unit, every `stride`-th row and the
/// last, clamped to `y`.
fn series_points(trace: &Trace, g: Getter, scale: f64, y: &Range<f64>, stride: usize) -> Vec<(f64, f64)> {
    let clamp = |v: f64| v.clamp(y.start, y.end);
    let rows = &trace.rows;
    let mut v: Vec<(f64, f64)> = rows
        .iter()
        .step_by(stride)
        .map(|r| (r.t, clamp(scale * g(r))))
        .collect();
    if let Some(last) = rows.last() {
        if v.last().map(|p| p.0) != Some(last.t) {
            v.push((last.t, clamp(scale * g(last))));
        }
    }
    v
}

/// The lines of a panel: the desired references (dashed) and the actual curves.
fn panel_series(panel: &Panel, curves: &[Curve<'_>], y: &Range<f64>, stride: usize) -> Vec<Series> {
    let mut out = Vec::new();
    if let Some(d) = panel.desired {
        // One black dashed reference if every run has the same one; otherwise (e.g. the
        // force reference starts at each run's own t_sw) one dashed line per run, in the
        // run's colour.
        // (compared over the common time span: a diverged run stops early)
        if shared_reference(curves, d) {
            // the reference of the longest run
            if let Some(c) = curves.iter().max_by_key(|c| c.trace.rows.len()) {
                out.push(Series {
                    color: DESIRED,
                    dashed: true,
                    points: series_points(c.trace, d, panel.scale, y, stride),
                });
            }
        } else {
            for (i, c) in curves.iter().enumerate() {
                out.push(Series {
                    color: COLORS[i % COLORS.len()],
                    dashed: true,
                    points: series_points(c.trace, d, panel.scale, y, stride),
                });
            }
        }
    }
    for (i, c) in curves.iter().enumerate() {
        out.push(Series {
            color: COLORS[i % COLORS.len()],
            dashed: false,
            points: series_points(c.trace, panel.actual, panel.scale, y, stride),
        });
    }
    out
}

/// Splits a polyline into pieces along which `y` only rises or only falls, each piece
/// starting where the previous one ended. Plotters fills a thick line as one polygon, in
/// which a segment that doubles back on the previous one (a spike one sample wide, such as
/// a diverging run's last samples or a force step) cancels out and is left as stray dots;
/// a piece that is monotone in both `t` and `y` cannot overlap itself.
pub fn monotone_pieces(points: &[(f64, f64)]) -> Vec<&[(f64, f64)]> {
    let mut pieces = Vec::new();
    let mut start = 0;
    let mut dir = 0.0f64;
    for i in 1..points.len() {
        let step = points[i].1 - points[i - 1].1;
        if step == 0.0 || step.is_nan() {
            continue;
        }
        if dir != 0.0 && step.signum() != dir {
            pieces.push(&points[start..i]);
            start = i - 1;
        }
        dir = step.signum();
    }
    if points.len() - start >= 2 || (pieces.is_empty() && !points.is_empty()) {
        pieces.push(&points[start..]);
    }
    pieces
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    curves: &[Curve<'_>],
    t_end: f64,
    stride: usize,
    bitmap: bool,
) -> Result<(), String> {
    let s = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let (yr, clipped) = y_range(panel, curves);
    let caption = match panel.clip {
        Some(limit) if clipped => format!("{} ({})", panel.caption, clip_note(limit, panel.unit)),
        _ => panel.caption.to_string(),
    };
    let series = panel_series(panel, curves, &yr, stride);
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
        .y_desc(panel.y_desc.as_str())
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(s)?;
    for line in &series {
        let style = line.color.stroke_width(2);
        if line.dashed {
            chart
                .draw_series(DashedLineSeries::new(line.points.iter().copied(), 10, 6, style))
                .map_err(s)?;
        } else if bitmap {
            chart
                .draw_series(
                    monotone_pieces(&line.points)
                        .into_iter()
                        .map(|piece| PathElement::new(piece.to_vec(), style)),
                )
                .map_err(s)?;
        } else {
            chart
                .draw_series(LineSeries::new(line.points.iter().copied(), style))
                .map_err(s)?;
        }
    }
    Ok(())
}

/// True when every run has the same reference `d` (over the span they share: a diverged
/// run stops early); a figure of one run always does.
fn shared_reference(curves: &[Curve<'_>], d: Getter) -> bool {
    curves
        .windows(2)
        .all(|w| w[0].trace.rows.iter().zip(&w[1].trace.rows).all(|(a, b)| d(a) == d(b)))
}

/// One entry of a figure's legend.
#[derive(Debug, Clone, PartialEq)]
pub struct LegendEntry {
    /// The text.
    pub label: String,
    /// Colours of the mark (a dashed mark cycles through them, one per dash).
    pub colors: Vec<RGBColor>,
    /// Dashed (a reference) or solid (a run) mark.
    pub dashed: bool,
}

/// The figure's legend: one solid entry per run, in its colour, and, if a panel draws
/// references (`has_desired`), one dashed entry for them: black when every run shares
/// every reference (`shared`), else dashed in black and the runs' colours, since each
/// run's differing reference is drawn in its colour.
pub fn legend_entries(curves: &[Curve<'_>], has_desired: bool, shared: bool) -> Vec<LegendEntry> {
    let mut out: Vec<LegendEntry> = curves
        .iter()
        .enumerate()
        .map(|(i, c)| LegendEntry {
            label: c.label.to_string(),
            colors: vec![COLORS[i % COLORS.len()]],
            dashed: false,
        })
        .collect();
    if has_desired {
        out.push(if shared {
            LegendEntry {
                label: "desired".to_string(),
                colors: vec![DESIRED],
                dashed: true,
            }
        } else {
            let mut colors = vec![DESIRED];
            colors.extend((0..curves.len()).map(|i| COLORS[i % COLORS.len()]));
            LegendEntry {
                label: "desired (black where the runs share it, else in each run's colour)".to_string(),
                colors,
                dashed: true,
            }
        });
    }
    out
}

/// Lays out items of the given widths left to right in rows at most `avail` wide, `gap`
/// apart: the index ranges of the rows (an item wider than `avail` gets a row of its own).
pub fn wrap_rows(widths: &[i32], avail: i32, gap: i32) -> Vec<Range<usize>> {
    let mut rows = Vec::new();
    let (mut start, mut used) = (0, 0);
    for (i, w) in widths.iter().enumerate() {
        if i > start && used + gap + w > avail {
            rows.push(start..i);
            (start, used) = (i, 0);
        }
        used += if i > start { gap + w } else { *w };
    }
    if start < widths.len() {
        rows.push(start..widths.len());
    }
    rows
}

/// Legend text size (pixels) and layout.
const LEGEND_FONT: u32 = 17;
const LEGEND_ROW: i32 = 26;
const LEGEND_GAP: i32 = 36;
const DASH: i32 = 8;
const DASH_GAP: i32 = 4;

/// Width (pixels) of an entry's mark: at least three dashes, one per colour.
fn mark_width(e: &LegendEntry) -> i32 {
    if e.dashed {
        let n = e.colors.len().max(3) as i32;
        n * (DASH + DASH_GAP) - DASH_GAP
    } else {
        32
    }
}

/// Draws the title and the legend rows at the top of `root`; returns the area below.
fn draw_header<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    entries: &[LegendEntry],
) -> Result<DrawingArea<DB, Shift>, String> {
    let s = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let font = ("sans-serif", LEGEND_FONT).into_font();
    let widths = entries
        .iter()
        .map(|e| {
            let (w, _) = font.box_size(&e.label).map_err(|e| e.to_string())?;
            Ok(mark_width(e) + 8 + w as i32)
        })
        .collect::<Result<Vec<i32>, String>>()?;
    let (width, _) = root.dim_in_pixel();
    let rows = wrap_rows(&widths, width as i32 - 40, LEGEND_GAP);
    let height = 52 + LEGEND_ROW * rows.len() as i32 + 6;
    let (top, body) = root.split_vertically(height);
    top.draw(&Text::new(
        title.to_string(),
        (20, 12),
        ("sans-serif", 26).into_font().color(&BLACK),
    ))
    .map_err(s)?;
    for (r, row) in rows.iter().enumerate() {
        let y = 52 + LEGEND_ROW * r as i32 + LEGEND_ROW / 2;
        let mut x = 20;
        for i in row.clone() {
            let e = &entries[i];
            if e.dashed {
                let n = e.colors.len().max(3);
                for k in 0..n {
                    let x0 = x + k as i32 * (DASH + DASH_GAP);
                    let color = e.colors[k % e.colors.len()];
                    top.draw(&PathElement::new(vec![(x0, y), (x0 + DASH, y)], color.stroke_width(3)))
                        .map_err(s)?;
                }
            } else {
                top.draw(&PathElement::new(
                    vec![(x, y), (x + 32, y)],
                    e.colors[0].stroke_width(3),
                ))
                .map_err(s)?;
            }
            let text_x = x + mark_width(e) + 8;
            top.draw(&Text::new(
                e.label.clone(),
                (text_x, y),
                font.color(&BLACK).pos(Pos::new(HPos::Left, VPos::Center)),
            ))
            .map_err(s)?;
            x += widths[i] + LEGEND_GAP;
        }
    }
    Ok(body)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::Mode;

    #[test]
    fn length_unit_per_figure() {
        let unit = |m: f64| LengthUnit::for_magnitude(m).symbol;
        // the uncertain scenario's PD lag, the nominal PD and fuzzy errors (README table)
        assert_eq!(unit(0.02073), "mm");
        assert_eq!(unit(9.534e-6), "µm");
        assert_eq!(unit(1.045e-6), "µm");
        assert_eq!(unit(2.783), "m");
        assert_eq!(unit(1e-3), "mm");
        assert_eq!(unit(9.99e-4), "µm");
        assert_eq!(unit(3e-9), "µm");
        assert_eq!(unit(0.0), "m");
        assert_eq!(unit(f64::NAN), "m");
        assert_eq!(LengthUnit::for_magnitude(0.5).per_metre, 1e3);
    }

    #[test]
    fn clip_note_says_where() {
        assert_eq!(clip_note(40.0, "N"), "y clipped to ±40 N");
        assert_eq!(clip_note(42.5, "N"), "y clipped to ±42.5 N");
        assert_eq!(clip_note(0.05, "N"), "y clipped to ±0.05 N");
        assert_eq!(clip_note(1234.0, "N"), "y clipped to ±1234 N");
        assert_eq!(clip_note(13.3333, "N"), "y clipped to ±13.3 N");
    }

    #[test]
    fn monotone_pieces_split_where_y_turns() {
        let p = |v: &[(f64, f64)]| monotone_pieces(v).into_iter().map(<[_]>::to_vec).collect::<Vec<_>>();
        // a one-sample spike (a diverging run's last samples, a force step)
        let spike = [(0.0, 0.0), (1.0, 0.0), (2.0, 5.0), (3.0, 0.0), (4.0, 0.0)];
        assert_eq!(p(&spike), vec![spike[..3].to_vec(), spike[2..].to_vec()]);
        // chatter: one piece per segment
        let zig = [(0.0, 0.0), (1.0, 1.0), (2.0, 0.0), (3.0, 1.0)];
        assert_eq!(p(&zig), vec![zig[..2].to_vec(), zig[1..3].to_vec(), zig[2..].to_vec()]);
        // flat stretches do not split a rise
        let rise = [(0.0, 0.0), (1.0, 1.0), (2.0, 1.0), (3.0, 2.0)];
        assert_eq!(p(&rise), vec![rise.to_vec()]);
        assert!(p(&[]).is_empty());
        assert_eq!(p(&[(0.0, 1.0)]), vec![vec![(0.0, 1.0)]]);
        // in general: consecutive pieces share their end points, cover every point in
        // order, and each rises or falls only
        let wave: Vec<(f64, f64)> = (0..200).map(|i| (i as f64, (i as f64 * 0.37).sin().round())).collect();
        let pieces = monotone_pieces(&wave);
        let mut joined = pieces[0].to_vec();
        for w in pieces.windows(2) {
            assert_eq!(w[0].last(), w[1].first());
            joined.extend_from_slice(&w[1][1..]);
        }
        assert_eq!(joined, wave);
        for piece in pieces {
            let steps: Vec<f64> = piece
                .windows(2)
                .map(|w| w[1].1 - w[0].1)
                .filter(|d| *d != 0.0)
                .collect();
            assert!(
                steps.iter().all(|d| *d > 0.0) || steps.iter().all(|d| *d < 0.0),
                "{piece:?}"
            );
        }
    }

    #[test]
    fn legend_rows_wrap() {
        assert_eq!(wrap_rows(&[100, 200, 300], 400, 20), vec![0..2, 2..3]);
        assert_eq!(wrap_rows(&[100, 200, 300], 1000, 20), vec![0..3]);
        // wider than the row: a row of its own
        assert_eq!(wrap_rows(&[500, 100], 400, 20), vec![0..1, 1..2]);
        assert!(wrap_rows(&[], 400, 20).is_empty());
    }

    fn row(t: f64, e_t: f64, f: f64, f_d: f64) -> TraceRow {
        TraceRow {
            t,
            q1: 0.0,
            q2: 0.0,
            qd1: 0.0,
            qd2: 0.0,
            x: 1.2,
            y: 0.5,
            x_d: 1.2,
            y_d: 0.5 + e_t,
            f,
            f_meas: f,
            f_d,
            e_t,
            e_f: f_d - f,
            alpha_n: None,
            alpha_t: None,
            mode: Mode::Contact,
            tau1: 0.0,
            tau2: 0.0,
            a_n: 0.0,
            a_t: 0.0,
        }
    }

    #[test]
    fn legend_entries_mark_references() {
        let a = Trace {
            rows: vec![row(0.0, 0.0, 0.0, 1.0)],
        };
        let curves = [
            Curve { label: "PD", trace: &a },
            Curve {
                label: "fuzzy",
                trace: &a,
            },
        ];
        let labels = |e: Vec<LegendEntry>| {
            e.into_iter()
                .map(|e| (e.label, e.dashed, e.colors.len()))
                .collect::<Vec<_>>()
        };
        assert_eq!(
            labels(legend_entries(&curves, true, true)),
            [
                ("PD".into(), false, 1),
                ("fuzzy".into(), false, 1),
                ("desired".into(), true, 1)
            ]
        );
        let unshared = legend_entries(&curves, true, false);
        assert_eq!(unshared[2].colors, vec![DESIRED, COLORS[0], COLORS[1]]);
        assert!(unshared[2].label.starts_with("desired (black where"));
        assert_eq!(legend_entries(&curves, false, true).len(), 2);
    }

    /// The SVG says which unit panel a uses and where the force panels clip.
    #[test]
    fn figure_names_its_unit_and_clip() {
        let dir = std::env::temp_dir().join(format!("hybrid-sim-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // micrometre errors, and a force running away to 1000 N with F = 10 N
        let trace = Trace {
            rows: (0..100)
                .map(|i| {
                    let t = i as f64 * 1e-3;
                    row(t, 3e-6 * (t * 50.0).sin(), 10.0 * i as f64, 10.0)
                })
                .collect(),
        };
        let (png, svg) = (dir.join("f.png"), dir.join("f.svg"));
        write_figure(
            "test",
            &[Curve {
                label: "run",
                trace: &trace,
            }],
            10.0,
            &png,
            &svg,
        )
        .unwrap();
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.contains("e_T (µm)"), "unit");
        assert!(
            text.contains("c) force tracking error f_d − f (y clipped to ±40 N)"),
            "clip note"
        );
        assert!(
            text.contains("d) desired and actual normal force (y clipped to ±40 N)"),
            "clip note"
        );
        assert!(!text.contains("b) desired and actual tangent position (y clipped"));
        // the legend under the title: the run, and its reference
        assert!(text.contains("\ndesired\n") && text.contains("\nrun\n"), "legend");
        std::fs::remove_dir_all(&dir).ok();
    }
}
