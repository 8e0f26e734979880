//! Pictures of a fuzzy system, in the spirit of MATLAB's `plotmf`/`gensurf` and fuzzylite's
//! tools: membership functions, control surfaces and rule tables, as PNG and SVG.
//!
//! [`figures`] lists what a system yields; [`draw`] draws one figure on any plotters
//! drawing area; [`write_figures`] writes every figure of a system into a directory (this is
//! `fz plot`). For a system `S`:
//!
//! | file | content |
//! | --- | --- |
//! | `S_membership.{png,svg}` | one panel per variable (inputs, then outputs), every term drawn and labelled at its peak |
//! | `S_OUT_surface.{png,svg}` | per output: heat map of `OUT` over the two inputs with contour lines and a colour bar (other inputs at the middle of their universe); for a one-input system, the curve `OUT` against the input |
//! | `S_OUT_table.{png,svg}` | per rule table: the grid as written, cells coloured by the output term (a second table for the same output is `S_OUT_table2`, ...) |
//!
//! Text is drawn with the bundled DejaVu Sans (`assets/fonts`), registered once with
//! plotters' pure-Rust `ab_glyph` renderer, so no system font library is needed.

use crate::interpret::{membership, EvalError, Evaluator};
use crate::model::{Shape, System, Term, Variable};
use crate::show;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontStyle;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Why a figure could not be produced.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The output directory could not be created.
    #[error("cannot create the directory {path}: {source}")]
    CreateDir {
        /// The directory.
        path: String,
        /// What the file system said.
        source: std::io::Error,
    },
    /// Drawing or writing one file failed.
    #[error("cannot draw {path}: {message}")]
    Draw {
        /// The file being written.
        path: String,
        /// What plotters said.
        message: String,
    },
    /// The bundled font could not be loaded.
    #[error("the bundled font could not be registered with plotters")]
    Font,
    /// Evaluating the system for a surface failed.
    #[error("evaluating the system failed: {0}")]
    Eval(#[from] EvalError),
}

/// An image format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Bitmap, via plotters' bitmap backend.
    Png,
    /// Vector, via plotters' SVG backend.
    Svg,
}

impl Format {
    /// The file extension.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Png => "png",
            Format::Svg => "svg",
        }
    }
}

/// What a figure shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FigureKind {
    /// Every variable's membership functions, one panel each.
    Membership,
    /// The control surface (or, with one input, the curve) of an output.
    Surface {
        /// Output index.
        output: usize,
    },
    /// A rule table.
    Table {
        /// Index into [`System::tables`].
        table: usize,
    },
}

/// One figure of a system: what it shows, its file stem and its size in pixels.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Figure {
    /// What it shows.
    pub kind: FigureKind,
    /// The file name without extension, e.g. `self_tuning_u_surface`.
    pub stem: String,
    /// Width and height in pixels (PNG) or SVG user units.
    pub size: (u32, u32),
}

/// Grid resolution of the control surface (samples per input).
pub const SURFACE_GRID: usize = 101;
/// Samples per membership curve (plus every breakpoint of piecewise-linear terms).
pub const CURVE_SAMPLES: usize = 1001;

const PANEL: (u32, u32) = (640, 330);
const FIGURE_TITLE: u32 = 46;
const SURFACE_SIZE: (u32, u32) = (900, 720);
const CURVE_SIZE: (u32, u32) = (820, 520);
const FONT: &str = "sans-serif";

/// Every figure `system` yields, in the order [`write_figures`] writes them.
pub fn figures(system: &System) -> Vec<Figure> {
    let mut out = vec![Figure {
        kind: FigureKind::Membership,
        stem: format!("{}_membership", system.name),
        size: membership_size(system),
    }];
    if !system.inputs.is_empty() {
        for (o, output) in system.outputs.iter().enumerate() {
            out.push(Figure {
                kind: FigureKind::Surface { output: o },
                stem: format!("{}_{}_surface", system.name, output.var.name),
                size: if system.inputs.len() == 1 {
                    CURVE_SIZE
                } else {
                    SURFACE_SIZE
                },
            });
        }
    }
    for (t, table) in system.tables.iter().enumerate() {
        let nth = system.tables[..t].iter().filter(|u| u.output == table.output).count();
        let suffix = if nth == 0 { String::new() } else { (nth + 1).to_string() };
        out.push(Figure {
            kind: FigureKind::Table { table: t },
            stem: format!(
                "{}_{}_table{suffix}",
                system.name, system.outputs[table.output].var.name
            ),
            size: table_layout(system, t).size,
        });
    }
    out
}

/// Write every figure of `system` into `dir` (created if missing) in each of `formats`.
/// Returns the paths written, in order.
pub fn write_figures(system: &System, dir: &Path, formats: &[Format]) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|source| PlotError::CreateDir {
        path: dir.display().to_string(),
        source,
    })?;
    let mut written = Vec::new();
    for fig in figures(system) {
        for &format in formats {
            let path = dir.join(format!("{}.{}", fig.stem, format.extension()));
            write_figure(system, &fig, format, &path)?;
            written.push(path);
        }
    }
    Ok(written)
}

/// Write one figure to `path` in `format`.
pub fn write_figure(system: &System, fig: &Figure, format: Format, path: &Path) -> Result<(), PlotError> {
    register_font()?;
    let fail = |message: String| PlotError::Draw {
        path: path.display().to_string(),
        message,
    };
    match format {
        Format::Png => {
            let root = BitMapBackend::new(path, fig.size).into_drawing_area();
            draw(system, fig, &root)?;
            root.present().map_err(|e| fail(e.to_string()))
        }
        Format::Svg => {
            let root = SVGBackend::new(path, fig.size).into_drawing_area();
            draw(system, fig, &root)?;
            root.present().map_err(|e| fail(e.to_string()))
        }
    }
    .and_then(|()| {
        // plotters reports some write failures only by leaving no file behind.
        match std::fs::metadata(path) {
            Ok(m) if m.len() > 0 => Ok(()),
            _ => Err(fail("no file was written".into())),
        }
    })
}

/// Draw `fig` of `system` on `root` (which should have the figure's size).
pub fn draw<DB: DrawingBackend>(system: &System, fig: &Figure, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
    register_font()?;
    let result = match fig.kind {
        FigureKind::Membership => draw_membership(system, root),
        FigureKind::Surface { output } if system.inputs.len() == 1 => draw_curve(system, output, root),
        FigureKind::Surface { output } => draw_surface(system, output, root),
        FigureKind::Table { table } => draw_table(system, table, root),
    };
    result.map_err(|e| match e {
        Fail::Draw(message) => PlotError::Draw {
            path: fig.stem.clone(),
            message,
        },
        Fail::Eval(e) => PlotError::Eval(e),
    })
}

/// Register the bundled DejaVu Sans as plotters' `sans-serif` (once per process).
fn register_font() -> Result<(), PlotError> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
        plotters::style::register_font(FONT, FontStyle::Normal, bytes).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

/// An internal drawing failure, before it is tied to a file.
enum Fail {
    Draw(String),
    Eval(EvalError),
}

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for Fail {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        Fail::Draw(e.to_string())
    }
}

impl From<EvalError> for Fail {
    fn from(e: EvalError) -> Self {
        Fail::Eval(e)
    }
}

type Drawn = Result<(), Fail>;

fn text_style(size: u32, color: RGBColor) -> TextStyle<'static> {
    let mut style = TextStyle::from((FONT, size).into_font());
    style.color = color.to_backend_color();
    style
}

const INK: RGBColor = RGBColor(30, 30, 30);
const GRID: RGBColor = RGBColor(225, 225, 225);
const CONTOUR: RGBColor = RGBColor(40, 40, 40);

/// Distinct curve colours (matplotlib's tab10, slightly darkened for text on white).
const TERM_COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(230, 110, 0),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(110, 110, 110),
    RGBColor(160, 160, 20),
    RGBColor(23, 170, 190),
];

fn term_color(i: usize) -> RGBColor {
    TERM_COLORS[i % TERM_COLORS.len()]
}

// ---------------------------------------------------------------------------------------
// Membership functions

fn membership_grid(n: usize) -> (u32, u32) {
    let cols = if n <= 1 { 1 } else { 2 };
    let rows = n.div_ceil(cols).max(1);
    (cols as u32, rows as u32)
}

fn membership_size(system: &System) -> (u32, u32) {
    let (cols, rows) = membership_grid(system.inputs.len() + system.outputs.len());
    (cols * PANEL.0, rows * PANEL.1 + FIGURE_TITLE)
}

fn draw_membership<DB: DrawingBackend>(system: &System, root: &DrawingArea<DB, Shift>) -> Drawn {
    root.fill(&WHITE)?;
    let (title, body) = root.split_vertically(FIGURE_TITLE);
    title.draw(&Text::new(
        format!("{}: membership functions", system.name),
        (title.dim_in_pixel().0 as i32 / 2, FIGURE_TITLE as i32 / 2 + 4),
        text_style(24, INK).pos(Pos::new(HPos::Center, VPos::Center)),
    ))?;
    let vars: Vec<(&str, &Variable)> = system
        .inputs
        .iter()
        .map(|v| ("input", v))
        .chain(system.outputs.iter().map(|o| ("output", &o.var)))
        .collect();
    let (cols, rows) = membership_grid(vars.len());
    let panels = body.split_evenly((rows as usize, cols as usize));
    for ((role, var), panel) in vars.iter().zip(&panels) {
        draw_variable(system, role, var, panel)?;
    }
    Ok(())
}

/// Where a term's label goes: the middle of the points where it is largest on `[lo, hi]`.
fn peak(shape: &Shape, lo: f64, hi: f64) -> Option<(f64, f64)> {
    match *shape {
        Shape::Triangle { b, .. } => Some((b.clamp(lo, hi), membership(shape, b.clamp(lo, hi)))),
        Shape::Trapezoid { b, c, .. } => {
            let x = ((b.max(lo) + c.min(hi)) / 2.0).clamp(lo, hi);
            Some((x, membership(shape, x)))
        }
        Shape::Singleton { x } | Shape::Constant { c: x } => Some((x, 1.0)),
        Shape::Linear { .. } => None,
        _ => {
            let n = CURVE_SAMPLES;
            let xs = (0..n).map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64);
            let ys: Vec<(f64, f64)> = xs.map(|x| (x, membership(shape, x))).collect();
            let m = ys.iter().map(|p| p.1).fold(0.0, f64::max);
            let top: Vec<f64> = ys.iter().filter(|p| p.1 >= m - 1e-9).map(|p| p.0).collect();
            let x = (top[0] + top[top.len() - 1]) / 2.0;
            Some((x, m))
        }
    }
}

/// Sample points of `term` over `[lo, hi]`: an even grid plus the shape's special points
/// ([`fuzzy_kernel::Mf::special_points`]: every corner, the splines' ends and middles, the
/// centres of smooth shapes), so peaks and corners are exact.
fn curve(term: &Term, lo: f64, hi: f64) -> Vec<(f64, f64)> {
    let n = CURVE_SAMPLES;
    let mut xs: Vec<f64> = (0..n).map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64).collect();
    // The kernel's special points of the unclipped shape: corners, spline joints, centres.
    term.shape
        .to_mf()
        .special_points(fuzzy_kernel::Imp::Min, 1.0, &mut |p| {
            if (lo..=hi).contains(&p) {
                xs.push(p);
            }
        });
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    let mut pts = Vec::with_capacity(xs.len() + 4);
    for x in xs {
        // A vertical edge of a `points` term: every membership written at `x`, in order.
        if let Shape::Points { points } = &term.shape {
            if points.iter().filter(|p| p.0 == x).count() > 1 {
                pts.extend(points.iter().filter(|p| p.0 == x).copied());
                continue;
            }
        }
        // A shoulder's vertical edge: both values at the breakpoint.
        if let Shape::Triangle { a, b, c } = term.shape {
            if (a == b && x == a && x > lo) || (b == c && x == c && x < hi) {
                let outer = 0.0;
                if a == b && x == a {
                    pts.push((x, outer));
                    pts.push((x, 1.0));
                } else {
                    pts.push((x, 1.0));
                    pts.push((x, outer));
                }
                continue;
            }
        }
        pts.push((x, membership(&term.shape, x)));
    }
    // Drop the runs of zeros at either end (but keep the feet), so that the curves do not
    // paint over each other along the axis.
    // (Smooth shapes never reach zero; below 1e-4 they are drawn as zero.)
    let first = pts.iter().position(|p| p.1 > 1e-4).map_or(0, |i| i.saturating_sub(1));
    let last = pts
        .iter()
        .rposition(|p| p.1 > 1e-4)
        .map_or(pts.len() - 1, |i| (i + 1).min(pts.len() - 1));
    pts.truncate(last + 1);
    pts.drain(..first);
    pts
}

/// Tick labels with as many decimals as the tick spacing (about `span / 10`) needs, and no
/// `-0`.
fn tick_format(span: f64) -> impl Fn(&f64) -> String {
    let step = span / 10.0;
    let decimals = if step > 0.0 && step.is_finite() {
        (-step.log10().floor()).clamp(0.0, 6.0) as usize
    } else {
        2
    };
    move |v: &f64| {
        let s = format!("{v:.decimals$}");
        if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
            s.trim_start_matches('-').to_string()
        } else {
            s
        }
    }
}

fn linear_text(system: &System, coeffs: &[f64]) -> String {
    let mut s = String::new();
    for (c, input) in coeffs.iter().zip(&system.inputs) {
        if *c == 0.0 {
            continue;
        }
        if !s.is_empty() {
            s.push_str(if *c < 0.0 { " − " } else { " + " });
        } else if *c < 0.0 {
            s.push('−');
        }
        let a = c.abs();
        if a != 1.0 {
            s.push_str(&show::number(a));
            s.push('·');
        }
        s.push_str(&input.name);
    }
    let c0 = coeffs.get(system.inputs.len()).copied().unwrap_or(0.0);
    if s.is_empty() {
        s = show::number(c0);
    } else if c0 != 0.0 {
        s.push_str(if c0 < 0.0 { " − " } else { " + " });
        s.push_str(&show::number(c0.abs()));
    }
    s
}

fn draw_variable<DB: DrawingBackend>(
    system: &System,
    role: &str,
    var: &Variable,
    area: &DrawingArea<DB, Shift>,
) -> Drawn {
    let u = var.universe;
    // Sugeno constants may sit anywhere; widen the axis to show them.
    let (mut lo, mut hi) = (u.lo, u.hi);
    for t in &var.terms {
        if let Shape::Singleton { x } | Shape::Constant { c: x } = t.shape {
            lo = lo.min(x);
            hi = hi.max(x);
        }
    }
    let pad = (hi - lo) * 0.02;
    let xfmt = tick_format(hi - lo);
    // Room above the peak labels for one legend line per linear term.
    let n_linear = var
        .terms
        .iter()
        .filter(|t| matches!(t.shape, Shape::Linear { .. }))
        .count();
    let y_top = 1.2 + 0.11 * n_linear as f64;
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!(
                "{role} {}  ∈ [{}, {}]",
                var.name,
                show::number(u.lo),
                show::number(u.hi)
            ),
            text_style(19, INK),
        )
        .margin_left(12)
        .margin_right(22)
        .margin_top(6)
        .margin_bottom(6)
        .x_label_area_size(46)
        .y_label_area_size(48)
        .build_cartesian_2d((lo - pad)..(hi + pad), 0.0..y_top)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .bold_line_style(GRID)
        .x_labels(11)
        .y_labels(6)
        .x_desc(var.name.as_str())
        .y_desc("μ")
        .label_style(text_style(14, INK))
        .axis_desc_style(text_style(16, INK))
        .x_label_formatter(&xfmt)
        .y_label_formatter(&|y| {
            if *y > 1.0 + 1e-9 {
                String::new()
            } else {
                format!("{y:.1}")
            }
        })
        .draw()?;

    // Curves.
    let mut labels: Vec<(f64, f64, usize)> = Vec::new();
    let mut linear: Vec<(usize, String)> = Vec::new();
    for (i, t) in var.terms.iter().enumerate() {
        let color = term_color(i);
        match &t.shape {
            Shape::Singleton { x } | Shape::Constant { c: x } => {
                let x = *x;
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(x, 0.0), (x, 1.0)],
                    color.stroke_width(3),
                )))?;
                chart.draw_series(std::iter::once(Circle::new((x, 1.0), 4, color.filled())))?;
            }
            Shape::Linear { coeffs } => linear.push((i, linear_text(system, coeffs))),
            _ => {
                chart.draw_series(LineSeries::new(curve(t, u.lo, u.hi), color.stroke_width(2)))?;
            }
        }
        if let Some((x, y)) = peak(&t.shape, lo, hi) {
            labels.push((x, y, i));
        }
    }

    // Labels above the peaks; a label too close to the previous one on its level moves up.
    let (px0, px1) = {
        let r = chart.plotting_area().get_x_axis_pixel_range();
        (r.start, r.end)
    };
    let per_px = (hi - lo + 2.0 * pad) / f64::from((px1 - px0).max(1));
    labels.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut last_end = [f64::NEG_INFINITY; 2];
    let style = |i: usize| text_style(15, term_color(i)).pos(Pos::new(HPos::Center, VPos::Bottom));
    for (x, y, i) in labels {
        let name = &var.terms[i].name;
        let half = (name.chars().count() as f64 * 9.0 / 2.0 + 4.0) * per_px;
        // Keep labels inside the plot horizontally.
        let x = x.clamp(lo - pad + half, hi + pad - half);
        let level = (0..last_end.len())
            .find(|&l| last_end[l] <= x - half)
            .unwrap_or_else(|| usize::from(last_end[1] < last_end[0]));
        last_end[level] = x + half;
        let y = (y + 0.03 + 0.09 * level as f64).min(1.17);
        chart.draw_series(std::iter::once(Text::new(name.clone(), (x, y), style(i))))?;
    }

    // Linear (Sugeno) terms have no place on the output axis: list them.
    for (k, (i, text)) in linear.iter().enumerate() {
        chart.draw_series(std::iter::once(Text::new(
            format!("{} = {text}   (linear)", var.terms[*i].name),
            (lo - pad + 8.0 * per_px, y_top - 0.06 - 0.11 * k as f64),
            text_style(15, term_color(*i)).pos(Pos::new(HPos::Left, VPos::Center)),
        )))?;
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Control surfaces

/// Values at the middle of each input's universe, the base point of a surface.
fn midpoints(system: &System) -> Vec<f64> {
    system
        .inputs
        .iter()
        .map(|v| (v.universe.lo + v.universe.hi) / 2.0)
        .collect()
}

/// The inputs a surface of `output` spans: a table's (columns on x, rows on y) if one
/// concludes about it, else the first two.
fn surface_axes(system: &System, output: usize) -> (usize, usize) {
    match system.tables.iter().find(|t| t.output == output) {
        Some(t) if t.row_input != t.col_input => (t.col_input, t.row_input),
        _ => (0, 1),
    }
}

fn lerp_stops(stops: &[(u8, u8, u8)], t: f64) -> RGBColor {
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let n = stops.len() - 1;
    let k = ((t * n as f64).floor() as usize).min(n - 1);
    let f = t * n as f64 - k as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + (f64::from(b) - f64::from(a)) * f).round() as u8;
    let (a, b) = (stops[k], stops[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

/// Moreland's cool-warm diverging map: blue, grey-white in the middle, red.
const COOLWARM: [(u8, u8, u8); 7] = [
    (59, 76, 192),
    (103, 136, 238),
    (154, 186, 255),
    (221, 221, 221),
    (245, 176, 148),
    (229, 115, 85),
    (180, 4, 38),
];

/// A colour scale over `[lo, hi]`.
struct Scale {
    lo: f64,
    hi: f64,
    diverging: bool,
}

impl Scale {
    fn new(zmin: f64, zmax: f64) -> Self {
        if zmin < 0.0 && zmax > 0.0 {
            let m = zmin.abs().max(zmax);
            Scale {
                lo: -m,
                hi: m,
                diverging: true,
            }
        } else if zmax > zmin {
            Scale {
                lo: zmin,
                hi: zmax,
                diverging: false,
            }
        } else {
            let w = if zmin == 0.0 { 1.0 } else { zmin.abs() * 0.1 };
            Scale {
                lo: zmin - w,
                hi: zmin + w,
                diverging: false,
            }
        }
    }

    fn color(&self, z: f64) -> RGBColor {
        let t = (z - self.lo) / (self.hi - self.lo);
        if self.diverging {
            lerp_stops(&COOLWARM, t)
        } else {
            lerp_stops(&VIRIDIS, t)
        }
    }
}

/// About `n` round contour levels strictly inside `(lo, hi)`.
fn nice_levels(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let span = hi - lo;
    if span <= 0.0 || !span.is_finite() {
        return Vec::new();
    }
    let raw = span / n as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let mut levels = Vec::new();
    let mut k = (lo / step).floor() as i64;
    loop {
        let z = k as f64 * step;
        if z >= hi - span * 1e-9 {
            break;
        }
        if z > lo + span * 1e-9 {
            // Snap values like 0.30000000000000004 and -0.0.
            let z = (z / step).round() * step;
            levels.push(if z == 0.0 { 0.0 } else { z });
        }
        k += 1;
    }
    levels
}

/// Contour polylines of `values` (row-major, `n × n`, x fastest) at `level`, in data
/// coordinates, with the pieces running along the grid's border removed.
fn contour_lines(
    values: &[f64],
    n: usize,
    (x0, dx): (f64, f64),
    (y0, dy): (f64, f64),
    level: f64,
) -> Vec<Vec<(f64, f64)>> {
    // contour-rs (a port of d3-contour) puts sample i at i + 0.5.
    let builder = contour::ContourBuilder::new(n, n, true)
        .x_origin(x0 - dx / 2.0)
        .y_origin(y0 - dy / 2.0)
        .x_step(dx)
        .y_step(dy);
    let Ok(lines) = builder.lines(values, &[level]) else {
        return Vec::new();
    };
    let (x1, y1) = (x0 + dx * (n - 1) as f64, y0 + dy * (n - 1) as f64);
    let eps = dx.min(dy) * 1e-6;
    let on_border = |a: (f64, f64), b: (f64, f64)| {
        ((a.0 - x0).abs() < eps && (b.0 - x0).abs() < eps)
            || ((a.0 - x1).abs() < eps && (b.0 - x1).abs() < eps)
            || ((a.1 - y0).abs() < eps && (b.1 - y0).abs() < eps)
            || ((a.1 - y1).abs() < eps && (b.1 - y1).abs() < eps)
    };
    let mut out = Vec::new();
    for line in lines {
        for ls in line.geometry().0.iter() {
            let pts: Vec<(f64, f64)> = ls.0.iter().map(|c| (c.x.clamp(x0, x1), c.y.clamp(y0, y1))).collect();
            let mut cur: Vec<(f64, f64)> = Vec::new();
            for w in pts.windows(2) {
                if on_border(w[0], w[1]) {
                    if cur.len() > 1 {
                        out.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                    continue;
                }
                if cur.is_empty() {
                    cur.push(w[0]);
                }
                cur.push(w[1]);
            }
            if cur.len() > 1 {
                out.push(cur);
            }
        }
    }
    out
}

fn draw_surface<DB: DrawingBackend>(system: &System, output: usize, root: &DrawingArea<DB, Shift>) -> Drawn {
    let (xi, yi) = surface_axes(system, output);
    let (xv, yv) = (&system.inputs[xi], &system.inputs[yi]);
    let out_name = &system.outputs[output].var.name;
    let n = SURFACE_GRID;
    let (xu, yu) = (xv.universe, yv.universe);
    let (dx, dy) = (xu.width() / (n - 1) as f64, yu.width() / (n - 1) as f64);
    let at = |i: usize, lo: f64, hi: f64, d: f64| if i + 1 == n { hi } else { lo + i as f64 * d };

    let mut ev = Evaluator::new(system);
    let mut point = midpoints(system);
    let mut values = vec![0.0; n * n];
    for j in 0..n {
        for i in 0..n {
            point[xi] = at(i, xu.lo, xu.hi, dx);
            point[yi] = at(j, yu.lo, yu.hi, dy);
            values[j * n + i] = ev.evaluate_output(output, &point)?;
        }
    }
    let finite = values.iter().copied().filter(|z| z.is_finite());
    let zmin = finite.clone().fold(f64::INFINITY, f64::min);
    let zmax = finite.fold(f64::NEG_INFINITY, f64::max);
    let (zmin, zmax) = if zmin.is_finite() { (zmin, zmax) } else { (0.0, 0.0) };
    let scale = Scale::new(zmin, zmax);
    let levels = nice_levels(zmin, zmax, 10);

    root.fill(&WHITE)?;
    let (title, body) = root.split_vertically(FIGURE_TITLE + 8);
    let others: Vec<String> = system
        .inputs
        .iter()
        .enumerate()
        .filter(|(k, _)| *k != xi && *k != yi)
        .map(|(k, v)| format!("{} = {}", v.name, show::number(midpoints(system)[k])))
        .collect();
    let heading = format!("{}: control surface {out_name}({}, {})", system.name, xv.name, yv.name);
    let tw = title.dim_in_pixel().0 as i32;
    title.draw(&Text::new(
        heading,
        (tw / 2, 24),
        text_style(24, INK).pos(Pos::new(HPos::Center, VPos::Center)),
    ))?;
    if !others.is_empty() {
        title.draw(&Text::new(
            format!("at {}", others.join(", ")),
            (tw / 2, 46),
            text_style(15, INK).pos(Pos::new(HPos::Center, VPos::Center)),
        ))?;
    }
    let bar_w = 130;
    let (main, bar) = body.split_horizontally(body.dim_in_pixel().0 - bar_w);
    // The colour bar's caption sits in the title band, clear of the bar's top tick label.
    title.draw(&Text::new(
        out_name.clone(),
        (
            tw - bar_w as i32 + 6 + (bar_w as i32 - 6 - 8 - 64) / 2,
            FIGURE_TITLE as i32 - 2,
        ),
        text_style(18, INK).pos(Pos::new(HPos::Center, VPos::Center)),
    ))?;

    let mut chart = ChartBuilder::on(&main)
        .margin_left(14)
        .margin_right(14)
        .margin_top(8)
        .margin_bottom(10)
        .x_label_area_size(52)
        .y_label_area_size(62)
        .build_cartesian_2d(xu.lo..xu.hi, yu.lo..yu.hi)?;
    chart.draw_series((0..n * n).map(|k| {
        let (i, j) = (k % n, k / n);
        let (x, y) = (at(i, xu.lo, xu.hi, dx), at(j, yu.lo, yu.hi, dy));
        let cell = [
            ((x - dx / 2.0).max(xu.lo), (y - dy / 2.0).max(yu.lo)),
            ((x + dx / 2.0).min(xu.hi), (y + dy / 2.0).min(yu.hi)),
        ];
        Rectangle::new(cell, scale.color(values[k]).filled())
    }))?;
    for &level in &levels {
        let strong = scale.diverging && level == 0.0;
        // Opaque: with transparency the joints of a polyline show as dots.
        let style = CONTOUR.stroke_width(if strong { 2 } else { 1 });
        for line in contour_lines(&values, n, (xu.lo, dx), (yu.lo, dy), level) {
            chart.draw_series(std::iter::once(PathElement::new(line, style)))?;
        }
    }
    let (xfmt, yfmt) = (tick_format(xu.width()), tick_format(yu.width()));
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(11)
        .y_labels(11)
        .x_label_formatter(&xfmt)
        .y_label_formatter(&yfmt)
        .x_desc(format!(
            "{}  ∈ [{}, {}]",
            xv.name,
            show::number(xu.lo),
            show::number(xu.hi)
        ))
        .y_desc(format!(
            "{}  ∈ [{}, {}]",
            yv.name,
            show::number(yu.lo),
            show::number(yu.hi)
        ))
        .label_style(text_style(15, INK))
        .axis_desc_style(text_style(17, INK))
        .draw()?;

    // Colour bar with the contour levels marked.
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(8)
        .margin_bottom(62)
        .margin_left(6)
        .margin_right(8)
        .right_y_label_area_size(64)
        .build_cartesian_2d(0.0..1.0, scale.lo..scale.hi)?;
    let steps = 200;
    let h = (scale.hi - scale.lo) / steps as f64;
    cb.draw_series((0..steps).map(|k| {
        let z0 = scale.lo + k as f64 * h;
        Rectangle::new([(0.0, z0), (1.0, z0 + h)], scale.color(z0 + h / 2.0).filled())
    }))?;
    cb.draw_series(
        levels
            .iter()
            .map(|&z| PathElement::new(vec![(0.0, z), (1.0, z)], CONTOUR.stroke_width(1))),
    )?;
    let zfmt = tick_format(scale.hi - scale.lo);
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(11)
        .y_label_formatter(&zfmt)
        .label_style(text_style(14, INK))
        .draw()?;
    cb.plotting_area()
        .draw(&Rectangle::new([(0.0, scale.lo), (1.0, scale.hi)], INK.stroke_width(1)))?;
    Ok(())
}

fn draw_curve<DB: DrawingBackend>(system: &System, output: usize, root: &DrawingArea<DB, Shift>) -> Drawn {
    let v = &system.inputs[0];
    let out = &system.outputs[output].var;
    let u = v.universe;
    let n = CURVE_SAMPLES;
    let mut ev = Evaluator::new(system);
    let mut pts = Vec::with_capacity(n);
    for i in 0..n {
        let x = if i + 1 == n {
            u.hi
        } else {
            u.lo + u.width() * i as f64 / (n - 1) as f64
        };
        pts.push((x, ev.evaluate_output(output, &[x])?));
    }
    let finite = pts.iter().map(|p| p.1).filter(|z| z.is_finite());
    let lo = finite.clone().fold(out.universe.lo, f64::min);
    let hi = finite.fold(out.universe.hi, f64::max);
    let pad = (hi - lo) * 0.03;
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!("{}: {}({})", system.name, out.name, v.name),
            text_style(24, INK),
        )
        .margin(16)
        .x_label_area_size(52)
        .y_label_area_size(66)
        .build_cartesian_2d(u.lo..u.hi, (lo - pad)..(hi + pad))?;
    let (xfmt, yfmt) = (tick_format(u.width()), tick_format(hi - lo));
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .bold_line_style(GRID)
        .x_labels(11)
        .y_labels(11)
        .x_label_formatter(&xfmt)
        .y_label_formatter(&yfmt)
        .x_desc(format!(
            "{}  ∈ [{}, {}]",
            v.name,
            show::number(u.lo),
            show::number(u.hi)
        ))
        .y_desc(format!(
            "{}  ∈ [{}, {}]",
            out.name,
            show::number(out.universe.lo),
            show::number(out.universe.hi)
        ))
        .label_style(text_style(15, INK))
        .axis_desc_style(text_style(17, INK))
        .draw()?;
    chart.draw_series(LineSeries::new(pts, term_color(0).stroke_width(3)))?;
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Rule tables

/// Light to dark, for outputs whose terms are ordered but not signed.
const SEQUENTIAL: [(u8, u8, u8); 7] = [
    (255, 255, 217),
    (210, 237, 179),
    (127, 205, 187),
    (65, 182, 196),
    (29, 145, 192),
    (34, 94, 168),
    (12, 44, 132),
];

/// Diverging: blue for the first terms, white for the middle, red for the last.
const DIVERGING: [(u8, u8, u8); 7] = [
    (33, 102, 172),
    (103, 169, 207),
    (209, 229, 240),
    (247, 247, 247),
    (253, 219, 199),
    (239, 138, 98),
    (178, 24, 43),
];

/// Whether the output's terms are signed around a middle "zero" term (`Z`, `ZE`, `zero`).
fn has_zero_middle(var: &Variable) -> bool {
    let n = var.terms.len();
    n % 2 == 1
        && n >= 3
        && matches!(
            var.terms[n / 2].name.to_lowercase().as_str(),
            "z" | "ze" | "zo" | "zero"
        )
}

fn cell_color(var: &Variable, term: usize) -> RGBColor {
    let n = var.terms.len();
    let t = if n > 1 { term as f64 / (n - 1) as f64 } else { 0.5 };
    if has_zero_middle(var) {
        lerp_stops(&DIVERGING, t)
    } else {
        lerp_stops(&SEQUENTIAL, t)
    }
}

fn text_on(c: RGBColor) -> RGBColor {
    let lum = 0.299 * f64::from(c.0) + 0.587 * f64::from(c.1) + 0.114 * f64::from(c.2);
    if lum < 140.0 {
        WHITE
    } else {
        INK
    }
}

struct TableLayout {
    size: (u32, u32),
    head_w: u32,
    cell: (u32, u32),
    top: u32,
    margin: u32,
}

const CELL_FONT: u32 = 19;

/// Rough width of `s` at `size` px in DejaVu Sans (it averages about 0.62 em per glyph).
fn text_width(s: &str, size: u32) -> u32 {
    (s.chars().count() as f64 * f64::from(size) * 0.64).ceil() as u32
}

fn table_layout(system: &System, t: usize) -> TableLayout {
    let table = &system.tables[t];
    let rv = &system.inputs[table.row_input];
    let cv = &system.inputs[table.col_input];
    let ov = &system.outputs[table.output].var;
    let widest = cv
        .terms
        .iter()
        .chain(&ov.terms)
        .map(|t| text_width(&t.name, CELL_FONT))
        .max()
        .unwrap_or(0);
    let cell_w = (widest + 24).max(64);
    let corner = format!("{} \\ {}", rv.name, cv.name);
    let head_w = rv
        .terms
        .iter()
        .map(|t| text_width(&t.name, CELL_FONT) + 24)
        .chain([text_width(&corner, CELL_FONT) + 24, cell_w])
        .max()
        .unwrap_or(cell_w);
    let cell = (cell_w, 46);
    let margin = 24;
    let top = 64;
    let cols = table.col_terms.len() as u32;
    let rows = table.row_terms.len() as u32;
    let title_w = text_width(&table_title(system, t), 22) + 2 * margin;
    let w = (2 * margin + head_w + cols * cell.0).max(title_w);
    let h = top + (rows + 1) * cell.1 + margin;
    TableLayout {
        size: (w, h),
        head_w,
        cell,
        top,
        margin,
    }
}

fn table_title(system: &System, t: usize) -> String {
    let table = &system.tables[t];
    format!("{}: rules for {}", system.name, system.outputs[table.output].var.name)
}

fn draw_table<DB: DrawingBackend>(system: &System, t: usize, root: &DrawingArea<DB, Shift>) -> Drawn {
    let table = &system.tables[t];
    let rv = &system.inputs[table.row_input];
    let cv = &system.inputs[table.col_input];
    let ov = &system.outputs[table.output].var;
    let lay = table_layout(system, t);
    root.fill(&WHITE)?;
    let w = lay.size.0 as i32;
    root.draw(&Text::new(
        table_title(system, t),
        (w / 2, 22),
        text_style(22, INK).pos(Pos::new(HPos::Center, VPos::Center)),
    ))?;
    root.draw(&Text::new(
        format!("rows: {}, columns: {}, cells: {}", rv.name, cv.name, ov.name),
        (w / 2, 46),
        text_style(15, RGBColor(90, 90, 90)).pos(Pos::new(HPos::Center, VPos::Center)),
    ))?;
    let grid_w = lay.head_w + table.col_terms.len() as u32 * lay.cell.0;
    let x0 = ((lay.size.0 - grid_w) / 2) as i32;
    let y0 = lay.top as i32;
    let (cw, ch) = (lay.cell.0 as i32, lay.cell.1 as i32);
    let hw = lay.head_w as i32;
    let head_bg = RGBColor(236, 236, 236);
    let line = RGBColor(160, 160, 160);
    let centered = |c: RGBColor| text_style(CELL_FONT, c).pos(Pos::new(HPos::Center, VPos::Center));
    let boxed = |x: i32, y: i32, wd: i32, fill: RGBColor| -> Drawn {
        root.draw(&Rectangle::new([(x, y), (x + wd, y + ch)], fill.filled()))?;
        root.draw(&Rectangle::new([(x, y), (x + wd, y + ch)], line.stroke_width(1)))?;
        Ok(())
    };
    // Corner and column headers.
    boxed(x0, y0, hw, head_bg)?;
    root.draw(&Text::new(
        format!("{} \\ {}", rv.name, cv.name),
        (x0 + hw / 2, y0 + ch / 2),
        text_style(CELL_FONT - 2, INK).pos(Pos::new(HPos::Center, VPos::Center)),
    ))?;
    for (c, &term) in table.col_terms.iter().enumerate() {
        let x = x0 + hw + c as i32 * cw;
        boxed(x, y0, cw, head_bg)?;
        root.draw(&Text::new(
            cv.terms[term].name.clone(),
            (x + cw / 2, y0 + ch / 2),
            centered(INK),
        ))?;
    }
    for (r, &term) in table.row_terms.iter().enumerate() {
        let y = y0 + (r as i32 + 1) * ch;
        boxed(x0, y, hw, head_bg)?;
        root.draw(&Text::new(
            rv.terms[term].name.clone(),
            (x0 + hw / 2, y + ch / 2),
            centered(INK),
        ))?;
        for c in 0..table.col_terms.len() {
            let x = x0 + hw + c as i32 * cw;
            match table.cells.get(r).and_then(|row| row.get(c)).copied().flatten() {
                Some(o) => {
                    let fill = cell_color(ov, o);
                    boxed(x, y, cw, fill)?;
                    root.draw(&Text::new(
                        ov.terms[o].name.clone(),
                        (x + cw / 2, y + ch / 2),
                        centered(text_on(fill)),
                    ))?;
                }
                None => boxed(x, y, cw, WHITE)?,
            }
        }
    }
    // A heavier line between the headers and the body.
    let rows = table.row_terms.len() as i32;
    let bottom = y0 + (rows + 1) * ch;
    let right = x0 + hw + table.col_terms.len() as i32 * cw;
    root.draw(&PathElement::new(
        vec![(x0, y0 + ch), (right, y0 + ch)],
        INK.stroke_width(2),
    ))?;
    root.draw(&PathElement::new(
        vec![(x0 + hw, y0), (x0 + hw, bottom)],
        INK.stroke_width(2),
    ))?;
    root.draw(&Rectangle::new([(x0, y0), (right, bottom)], INK.stroke_width(2)))?;
    let _ = lay.margin;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_levels_are_round_and_inside() {
        let l = nice_levels(0.0, 1.0, 10);
        assert_eq!(l.len(), 9);
        assert!(l
            .iter()
            .enumerate()
            .all(|(k, z)| (z - 0.1 * (k + 1) as f64).abs() < 1e-12));
        let l = nice_levels(-0.93, 0.93, 10);
        assert!(l.contains(&0.0));
        assert!(l.iter().all(|z| z.abs() < 0.93));
        assert!(nice_levels(1.0, 1.0, 10).is_empty());
    }

    #[test]
    fn linear_terms_read_like_formulas() {
        let (model, _) = crate::load("t.fz", SUGENO).expect("valid");
        let s = &model.systems[0];
        assert_eq!(linear_text(s, &[2.0, -1.0, 0.5]), "2·x − y + 0.5");
        assert_eq!(linear_text(s, &[0.0, 0.0, -3.0]), "-3");
        assert_eq!(linear_text(s, &[-1.0, 0.0, 0.0]), "−x");
    }

    const SUGENO: &str = "system s {
        input x in [0, 1] = triangles(lo, hi)
        input y in [0, 1] = triangles(lo, hi)
        output z in [0, 1] { a = constant(0.2)  b = linear(1, 1, 0) }
        defuzzifier = weighted_average
        if x is lo then z is a
        if y is hi then z is b
    }";
}
