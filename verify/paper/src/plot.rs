//! Figures of a run in the manner of the paper's Figs. 3–18, as PNG and SVG (plotters).
//!
//! One figure per quantity, one panel per coordinate:
//!
//! | file | paper | content |
//! |---|---|---|
//! | `<name>_tracking` | Figs. 3, 9, 12, 14, 16 | `qᵢ` and `q_dᵢ` |
//! | `<name>_errors` | Figs. 4, 10, 13, 15, 17 | `eᵢ = qᵢ − q_dᵢ` |
//! | `<name>_errors_steady` | insets of Fig. 4 | `eᵢ` from 5 s on (the steady state) |
//! | `<name>_torques` | Figs. 5, 11 | `τᵢ`, and beside it `τᵢ` over the first second |
//! | `<name>_estimation_errors` | Figs. 6, 7, 18 | `Tᵢ − T̂ᵢ` (if the controller has an observer) |
//! | `<name>_estimation_errors_steady` | insets of Fig. 6 | `Tᵢ − T̂ᵢ` from 5 s on |
//! | `<name>_adaptive_gains` | Fig. 8 | `χ̂ᵢ` (FASMDOB) |
//!
//! **Torques.** The transient is where the torque peaks, so each coordinate's torque panel has
//! a zoom on `0 ≤ t ≤ 1 s` beside it. When the scenario states a torque limit
//! (`requirement.torque_limit`, [`fxt_sim::scenario::requirement::scenario_torque_limit`]),
//! `±τ̄ᵢ` is drawn as dashed horizontal lines: the zoom's y range always includes `±τ̄ᵢ` (the
//! margin between the peak and the limit is what the zoom is for); the full-run panel keeps
//! the range of the data, so the steady torque stays readable, and draws `±τ̄ᵢ` only where it
//! falls inside it. Without a limit no line is drawn.
//!
//! **Tick labels** print a tick value with the decimals of the shortest exact decimal
//! representation of the tick step ([`TickFormat`]): with ticks 2000 apart, `6000`, not
//! `6000.000`; ticks 0.05 apart read `0.25`. Steps below 1e-4 or ticks from 1e6 on are
//! written `m e x`, one exponent per axis, with the mantissa digits the step needs (`0.5e-4`,
//! `1.0e-4`, `1.5e-4`). The right margin leaves room for the last time label.
//!
//! **Text.** plotters is built without its system-font backend (`ttf`, which links
//! fontconfig/FreeType) and with `ab_glyph`, which renders text from font bytes registered
//! at run time. [`ensure_font`] loads a TrueType font from `$FXT_PLOT_FONT` or the usual
//! Debian/Fedora/Arch locations of DejaVu Sans / Liberation Sans. If none is found
//! (or `FXT_PLOT_FONT=none`), figures are drawn without any text (no titles, tick labels
//! or legends) rather than failing; [`font_status`] tells which.

use fxt_sim::sim::TimeSeries;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Candidate font files, in order.
pub const FONT_CANDIDATES: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu-sans-fonts/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/liberation-sans/LiberationSans-Regular.ttf",
    "/usr/share/fonts/TTF/LiberationSans-Regular.ttf",
];

static FONT: OnceLock<Option<PathBuf>> = OnceLock::new();

/// Registers a font for plot text once; returns the file used, or `None` (text-free plots).
pub fn ensure_font() -> Option<&'static Path> {
    FONT.get_or_init(|| {
        let env = std::env::var("FXT_PLOT_FONT").ok();
        let candidates: Vec<PathBuf> = match env.as_deref() {
            Some("none") => Vec::new(),
            Some(p) if !p.is_empty() => vec![PathBuf::from(p)],
            _ => FONT_CANDIDATES.iter().map(PathBuf::from).collect(),
        };
        for p in candidates {
            if let Ok(bytes) = std::fs::read(&p) {
                // plotters keeps `&'static` font data: leak the one font we load.
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                    return Some(p);
                }
            }
        }
        None
    })
    .as_deref()
}

/// `"text rendered with <font>"` or `"no font found: figures without text"`.
pub fn font_status() -> String {
    match ensure_font() {
        Some(p) => format!("text rendered with {}", p.display()),
        None => "no font found (set FXT_PLOT_FONT): figures drawn without text".into(),
    }
}

/// Errors while drawing.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {message}")]
pub struct PlotError {
    /// File being written.
    pub file: String,
    /// What failed.
    pub message: String,
}

/// One figure: a signal, one panel per coordinate.
struct Figure<'a> {
    stem: &'static str,
    title: String,
    y_label: &'static str,
    /// `(signal, legend)`; all drawn in each panel.
    lines: Vec<(&'a str, &'static str)>,
    t_from: f64,
    /// A zoom panel beside each coordinate's, on `0 ≤ t ≤ zoom` (s).
    zoom: Option<f64>,
    /// `±limitᵢ` drawn as dashed lines (the torque limit), one per coordinate.
    limit: Option<Vec<f64>>,
}

const COLORS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        lo.abs().max(1e-12) * 0.1
    };
    (lo - pad, hi + pad)
}

/// Decimal places of the shortest exact decimal representation of `step` (`0` for whole
/// numbers, at most 15): `1000 → 0`, `0.25 → 2`, `0.1 + 0.2 − 0.2 → 1`. Rounding noise of
/// the tick arithmetic (relative 1e-9) is ignored.
pub fn decimals_for(step: f64) -> usize {
    let step = step.abs();
    if !step.is_finite() || step == 0.0 {
        return 0;
    }
    (0..15)
        .find(|&d| {
            let x = step * 10f64.powi(d as i32);
            (x - x.round()).abs() <= 1e-9 * x.max(1.0)
        })
        .unwrap_or(15)
}

/// How an axis labels its ticks: with the decimals of the shortest exact decimal
/// representation of the tick step and no more (`6000` with step 1000, `0.25` with step
/// 0.05), `0` for zero (and for tick arithmetic's `±1e-17`); for steps below 1e-4 or ticks
/// from 1e6 on, `m e x` with one exponent for the whole axis (that of its largest tick) and
/// the mantissa digits the step needs (`-2.0e-4`, `-1.5e-4`, … `-0.5e-4`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TickFormat {
    /// Distance between ticks.
    pub step: f64,
    /// The exponent of scientific labels; `None`: fixed notation.
    pub exponent: Option<i32>,
}

impl TickFormat {
    /// Ticks `step` apart, the largest `|tick|` being `largest`.
    pub fn new(step: f64, largest: f64) -> Self {
        let (step, largest) = (step.abs(), largest.abs());
        let sci = step.is_finite() && step > 0.0 && (step < 1e-4 || largest >= 1e6);
        // Ticks are multiples of the step: 9.9999…e-5 is the tick 1e-4.
        let exponent = sci.then(|| (largest.max(step) * (1.0 + 1e-9)).log10().floor() as i32);
        Self { step, exponent }
    }

    /// The format of the labels plotters draws for at most `n` labels on `[lo, hi]`.
    pub fn for_axis(lo: f64, hi: f64, n: usize) -> Self {
        let k = plotters::coord::types::RangedCoordf64::from(lo..hi).key_points(n);
        let largest = k.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        Self::new(tick_step(lo, hi, n), largest)
    }

    /// The label of tick value `v`.
    pub fn label(&self, v: f64) -> String {
        if !v.is_finite() {
            return format!("{v}");
        }
        if v.abs() <= 1e-9 * self.step.max(f64::MIN_POSITIVE) {
            return "0".into();
        }
        match self.exponent {
            None => format!("{v:.*}", decimals_for(self.step)),
            Some(e) => {
                let scale = 10f64.powi(e);
                let d = decimals_for(self.step / scale);
                format!("{:.d$}e{e}", v / scale)
            }
        }
    }
}

/// The distance between the labelled ticks plotters draws for at most `n` labels on
/// `[lo, hi]` (its key points); `hi − lo` when there is at most one.
pub fn tick_step(lo: f64, hi: f64, n: usize) -> f64 {
    let k = plotters::coord::types::RangedCoordf64::from(lo..hi).key_points(n);
    match k.as_slice() {
        [a, b, ..] => b - a,
        _ => hi - lo,
    }
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    ts: &TimeSeries,
    fig: &Figure<'_>,
    text: bool,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = if text {
        root.titled(&fig.title, ("sans-serif", 20))
            .map_err(|e| e.to_string())?
    } else {
        root
    };
    let panels = root.split_evenly((ts.n, 1));
    let axis = TimeAxis::of(ts, fig.t_from, None);
    let zoom = fig.zoom.map(|z| TimeAxis::of(ts, 0.0, Some(z)));
    for (i, panel) in panels.iter().enumerate() {
        match &zoom {
            None => draw_panel(panel, ts, fig, text, &axis, i)?,
            Some(z) => {
                let w = (f64::from(panel.dim_in_pixel().0) * 0.62) as i32;
                let (full, right) = panel.split_horizontally(w);
                draw_panel(&full, ts, fig, text, &axis, i)?;
                draw_panel(&right, ts, fig, text, z, i)?;
            }
        }
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// The shared time axis of a figure's panels.
struct TimeAxis<'a> {
    /// First recorded row at or after the window's start time.
    k0: usize,
    /// The times drawn (rows `k0..`).
    t: &'a [f64],
    /// Axis start (s).
    t0: f64,
    /// Axis end (s), after `t0`.
    t1: f64,
    /// Rows per drawn point.
    stride: usize,
    /// A zoom window (its panel includes `±limit` in its y range).
    zoom: bool,
}

impl<'a> TimeAxis<'a> {
    /// The axis of recording `ts` from `t_from` to `t_to` (the end of the recording if
    /// `None`, or if it ends sooner).
    fn of(ts: &'a TimeSeries, t_from: f64, t_to: Option<f64>) -> Self {
        let k0 = ts.t.iter().position(|&t| t >= t_from).unwrap_or(0);
        let k1 = t_to.map_or(ts.t.len(), |to| {
            ts.t.iter().position(|&t| t > to).unwrap_or(ts.t.len())
        });
        let t = &ts.t[k0..k1.max(k0)];
        let t0 = t.first().copied().unwrap_or(0.0);
        let t1 = t_to.unwrap_or_else(|| t.last().copied().unwrap_or(1.0));
        let t1 = t1.min(t.last().copied().unwrap_or(t1));
        let t1 = if t1 > t0 { t1 } else { t0 + 1.0 };
        // Decimate to at most ~4000 points per line (the recording is typically 30 000 rows).
        let stride = (t.len() / 4000).max(1);
        Self {
            k0,
            t,
            t0,
            t1,
            stride,
            zoom: t_to.is_some(),
        }
    }
}

/// Coordinate `i`'s column of each of figure `fig`'s signals over rows `k0..k0 + len`, with
/// its legend.
fn panel_columns(
    ts: &TimeSeries,
    fig: &Figure<'_>,
    i: usize,
    k0: usize,
    len: usize,
) -> Vec<(Vec<f64>, &'static str)> {
    fig.lines
        .iter()
        .filter_map(|(sig, legend)| {
            ts.column(sig, i)
                .map(|c| (c[k0..(k0 + len).min(c.len())].to_vec(), *legend))
        })
        .collect()
}

/// The y range of a panel: its data's, widened to `±limit` on a zoom panel.
fn panel_range(cols: &[(Vec<f64>, &str)], limit: Option<f64>, zoom: bool) -> (f64, f64) {
    let data = cols.iter().flat_map(|(c, _)| c.iter().copied());
    match limit {
        Some(l) if zoom => range(data.chain([-l, l])),
        _ => range(data),
    }
}

/// Draws coordinate `i`'s panel of figure `fig` over `axis`: its lines, limit, axes and
/// legend.
fn draw_panel<DB: DrawingBackend>(
    panel: &DrawingArea<DB, Shift>,
    ts: &TimeSeries,
    fig: &Figure<'_>,
    text: bool,
    axis: &TimeAxis<'_>,
    i: usize,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let cols = panel_columns(ts, fig, i, axis.k0, axis.t.len());
    let limit = fig.limit.as_ref().and_then(|l| l.get(i).copied());
    let (y0, y1) = panel_range(&cols, limit, axis.zoom);
    let mut builder = ChartBuilder::on(panel);
    // The right margin holds half of the last time label, which is centred on the edge.
    builder.margin(8).margin_right(24);
    if text {
        builder
            .x_label_area_size(32)
            .y_label_area_size(78)
            .caption(panel_caption(ts, fig, axis, i), ("sans-serif", 15));
    }
    let mut chart = builder
        .build_cartesian_2d(axis.t0..axis.t1, y0..y1)
        .map_err(|e| e.to_string())?;
    let (nx, ny) = (if axis.zoom { 5 } else { 8 }, 6);
    let (fx, fy) = (
        TickFormat::for_axis(axis.t0, axis.t1, nx),
        TickFormat::for_axis(y0, y1, ny),
    );
    let fmt_x = move |v: &f64| fx.label(*v);
    let fmt_y = move |v: &f64| fy.label(*v);
    let mut mesh = chart.configure_mesh();
    if text {
        mesh.x_desc("t (s)")
            .x_label_formatter(&fmt_x)
            .y_label_formatter(&fmt_y)
            .x_labels(nx)
            .y_labels(ny);
    } else {
        mesh.x_labels(0).y_labels(0);
    }
    mesh.draw().map_err(|e| e.to_string())?;
    let limited = match limit {
        Some(l) => draw_limit(&mut chart, axis, l, (y0, y1), text)?,
        None => false,
    };
    draw_lines(&mut chart, axis, &cols, text && (cols.len() > 1 || limited))
}

/// The caption of coordinate `i`'s panel (`… over the first 1 s` on a zoom).
fn panel_caption(ts: &TimeSeries, fig: &Figure<'_>, axis: &TimeAxis<'_>, i: usize) -> String {
    let coord = ts
        .coordinates
        .get(i)
        .cloned()
        .unwrap_or_else(|| format!("{}", i + 1));
    let base = format!("{} {} ({coord})", fig.y_label, i + 1);
    if axis.zoom {
        // Rust prints the shortest representation: `1`, not `1.00`.
        let w = ((axis.t1 - axis.t0) * 1e3).round() / 1e3;
        format!("{base}, first {w} s")
    } else {
        base
    }
}

type Chart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// `±l` as dashed horizontal lines, each where it lies inside `[y0, y1]`, labelled `torque
/// limit` in the legend; `true` if one was drawn with its label.
fn draw_limit<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    axis: &TimeAxis<'_>,
    l: f64,
    (y0, y1): (f64, f64),
    text: bool,
) -> Result<bool, String>
where
    DB::ErrorType: 'static,
{
    let style = BLACK.mix(0.7).stroke_width(1);
    let mut labelled = false;
    for y in [l, -l].into_iter().filter(|y| (y0..=y1).contains(y)) {
        let dash = DashedLineSeries::new([(axis.t0, y), (axis.t1, y)], 8, 5, style);
        let series = chart.draw_series(dash).map_err(|e| e.to_string())?;
        if text && !labelled {
            series.label("torque limit").legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (7, 0)], style)
                    + PathElement::new(vec![(11, 0), (18, 0)], style)
            });
            labelled = true;
        }
    }
    Ok(labelled)
}

/// The signal lines of a panel, and its legend if `legend`.
fn draw_lines<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    axis: &TimeAxis<'_>,
    cols: &[(Vec<f64>, &'static str)],
    legend: bool,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    for (j, (c, name)) in cols.iter().enumerate() {
        let color = COLORS[j % COLORS.len()];
        let pts = axis
            .t
            .iter()
            .zip(c.iter())
            .step_by(axis.stride)
            .filter(|(_, v)| v.is_finite())
            .map(|(a, b)| (*a, *b));
        let series = chart
            .draw_series(LineSeries::new(
                pts,
                color.stroke_width(if j == 0 { 2 } else { 1 }),
            ))
            .map_err(|e| e.to_string())?;
        if legend {
            series.label(*name).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
            });
        }
    }
    if legend {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Writes every applicable figure as `<dir>/<name>_<figure>.png` and `.svg`; returns the
/// files written. `torque_limit` (`τ̄ᵢ`, one per coordinate; the scenario's
/// `requirement.torque_limit`) is drawn on the torques as dashed lines `±τ̄ᵢ`.
pub fn figures(
    ts: &TimeSeries,
    dir: &Path,
    name: &str,
    title: &str,
    torque_limit: Option<&[f64]>,
) -> Result<Vec<PathBuf>, PlotError> {
    let text = ensure_font().is_some();
    let figs = figure_list(ts, title, torque_limit);
    let mut out = Vec::new();
    for fig in &figs {
        // A zoom panel beside each panel: a wider figure.
        let width = if fig.zoom.is_some() { 1400 } else { 1000 };
        let size = (width, 300 * ts.n.max(1) as u32 + 40);
        let png = dir.join(format!("{name}_{}.png", fig.stem));
        let svg = dir.join(format!("{name}_{}.svg", fig.stem));
        let err = |p: &Path, m: String| PlotError {
            file: p.display().to_string(),
            message: m,
        };
        draw(
            BitMapBackend::new(&png, size).into_drawing_area(),
            ts,
            fig,
            text,
        )
        .map_err(|m| err(&png, m))?;
        out.push(png);
        draw(
            SVGBackend::new(&svg, size).into_drawing_area(),
            ts,
            fig,
            text,
        )
        .map_err(|m| err(&svg, m))?;
        out.push(svg);
    }
    Ok(out)
}

/// The zoom window of the torque figure (s): the first second, where the torque peaks.
pub const TORQUE_ZOOM: f64 = 1.0;

/// The figures that apply to recording `ts`: tracking, errors and torques (with the zoom on
/// the first second and `torque_limit`) always, the steady-state views on runs over 10 s,
/// estimation errors and adaptive gains when recorded.
fn figure_list(ts: &TimeSeries, title: &str, torque_limit: Option<&[f64]>) -> Vec<Figure<'static>> {
    let t_end = ts.t.last().copied().unwrap_or(0.0);
    let fig = |stem, what: &str, y_label, lines, t_from| Figure {
        stem,
        title: format!("{title}: {what}"),
        y_label,
        lines,
        t_from,
        zoom: None,
        limit: None,
    };
    let steady = t_end > 10.0;
    let observer = ts.signal("T_err").is_some();
    let mut figs = vec![
        fig(
            "tracking",
            "tracking",
            "q",
            vec![("q", "q"), ("q_ref", "q_d (44)")],
            0.0,
        ),
        fig("errors", "tracking errors", "e", vec![("e", "e")], 0.0),
    ];
    if steady {
        let e = vec![("e", "e")];
        figs.push(fig(
            "errors_steady",
            "tracking errors from 5 s",
            "e",
            e,
            5.0,
        ));
    }
    figs.push(Figure {
        zoom: Some(TORQUE_ZOOM),
        limit: torque_limit.map(<[f64]>::to_vec),
        ..fig(
            "torques",
            "control torques",
            "tau (N m)",
            vec![("tau", "tau")],
            0.0,
        )
    });
    let t_err = || vec![("T_err", "T - T_hat")];
    if observer {
        let what = "estimation errors T - T_hat";
        figs.push(fig("estimation_errors", what, "T - T_hat", t_err(), 0.0));
    }
    if observer && steady {
        let what = "estimation errors from 5 s";
        figs.push(fig(
            "estimation_errors_steady",
            what,
            "T - T_hat",
            t_err(),
            5.0,
        ));
    }
    if ts.signal("chi_hat").is_some() {
        let what = "adaptive gains chi_hat";
        let lines = vec![("chi_hat", "chi_hat")];
        figs.push(fig("adaptive_gains", what, "chi_hat", lines, 0.0));
    }
    figs
}

#[cfg(test)]
mod tests {
    use super::*;
    use fxt_sim::sim::series::Signal;

    #[test]
    fn tick_labels_have_the_decimals_of_the_step() {
        let fixed = |v: f64, step: f64| TickFormat::new(step, v).label(v);
        // The spurious decimals of the old labels ("6000.000") are gone.
        assert_eq!(fixed(6000.0, 1000.0), "6000");
        assert_eq!(fixed(-150.0, 50.0), "-150");
        assert_eq!(fixed(30.0, 5.0), "30");
        assert_eq!(fixed(0.25, 0.05), "0.25");
        assert_eq!(fixed(0.2, 0.05), "0.20");
        assert_eq!(fixed(2.5, 0.5), "2.5");
        // Tick arithmetic's rounding noise does not add digits, nor a sign to zero.
        assert_eq!(fixed(0.1 + 0.2, 0.1), "0.3");
        assert_eq!(fixed(0.30000000000000004 - 0.3, 0.1), "0");
        assert_eq!(fixed(-0.0, 0.5), "0");
        assert_eq!(fixed(0.6, 0.7 - 0.6), "0.6");
        assert_eq!(TickFormat::new(1000.0, 6000.0).exponent, None);
    }

    #[test]
    fn small_steps_and_large_ticks_share_one_exponent_per_axis() {
        // Ticks 5e-5 apart up to 2e-4: one exponent, the mantissa digits the step needs.
        let f = TickFormat::new(5e-5, 2e-4);
        assert_eq!(f.exponent, Some(-4));
        let labels: Vec<String> = [-2e-4, -1.5e-4, -1e-4, -5e-5, 0.0]
            .map(|v| f.label(v))
            .into();
        assert_eq!(labels, ["-2.0e-4", "-1.5e-4", "-1.0e-4", "-0.5e-4", "0"]);
        let f = TickFormat::new(2e-5, 8e-5);
        assert_eq!(
            (f.label(4e-5), f.label(8e-5)),
            ("4e-5".into(), "8e-5".into())
        );
        // The largest tick rounded just below a power of ten is that power's tick.
        let f = TickFormat::new(1e-5, 1e-4 * (1.0 - 1e-15));
        assert_eq!(f.label(1e-4), "1.0e-4");
        let f = TickFormat::new(5e5, 2.5e6);
        assert_eq!(
            (f.label(2.5e6), f.label(5e5)),
            ("2.5e6".into(), "0.5e6".into())
        );
        // From plotters' own key points.
        let f = TickFormat::for_axis(-2.1e-4, -4.2e-5, 6);
        assert_eq!(f.exponent, Some(-4));
        assert_eq!(TickFormat::for_axis(-31.2, 28.4, 6).label(20.0), "20");
    }

    #[test]
    fn decimals_of_steps() {
        assert_eq!(decimals_for(1000.0), 0);
        assert_eq!(decimals_for(1.0), 0);
        assert_eq!(decimals_for(0.5), 1);
        assert_eq!(decimals_for(0.25), 2);
        assert_eq!(decimals_for(0.1 + 0.2 - 0.2), 1);
        assert_eq!(decimals_for(2e-4), 4);
        assert_eq!(decimals_for(0.0), 0);
        assert_eq!(decimals_for(f64::NAN), 0);
    }

    #[test]
    fn tick_step_is_the_spacing_of_plotters_labels() {
        // The labels the formatter sees are these key points, so their spacing is the step.
        for (lo, hi, n) in [
            (0.0, 30.0, 8),
            (-31.2, 28.4, 6),
            (0.0, 1.0, 5),
            (3e-5, 9e-5, 6),
        ] {
            let k = plotters::coord::types::RangedCoordf64::from(lo..hi).key_points(n);
            let step = tick_step(lo, hi, n);
            assert!(k.len() >= 2, "{lo}..{hi}: {k:?}");
            for w in k.windows(2) {
                assert!((w[1] - w[0] - step).abs() <= 1e-9 * step, "{k:?} vs {step}");
            }
        }
        assert_eq!(TickFormat::for_axis(0.0, 30.0, 8).label(30.0), "30");
    }

    fn torque_series() -> TimeSeries {
        let t: Vec<f64> = (0..=3000).map(|k| k as f64 * 1e-3).collect();
        let data = t
            .iter()
            .flat_map(|&t| [40.0 * (-5.0 * t).exp(), 8.0])
            .collect();
        TimeSeries {
            n: 2,
            coordinates: vec!["a".into(), "b".into()],
            t,
            signals: vec![Signal {
                name: "tau",
                description: "torque (N m)",
                data,
            }],
        }
    }

    #[test]
    fn torque_figure_zooms_on_the_first_second_and_carries_the_limit() {
        let ts = torque_series();
        let figs = figure_list(&ts, "x", Some(&[500.0, 20.0]));
        let tau = figs.iter().find(|f| f.stem == "torques").unwrap();
        assert_eq!(tau.zoom, Some(TORQUE_ZOOM));
        assert_eq!(tau.limit.as_deref(), Some(&[500.0, 20.0][..]));
        assert!(figs
            .iter()
            .filter(|f| f.stem != "torques")
            .all(|f| f.zoom.is_none() && f.limit.is_none()));
        assert!(figure_list(&ts, "x", None)
            .iter()
            .all(|f| f.limit.is_none()));
        // The zoom window is 0..1 s of the 3 s run.
        let z = TimeAxis::of(&ts, 0.0, Some(TORQUE_ZOOM));
        assert_eq!((z.t0, z.t1, z.t.len()), (0.0, 1.0, 1001));
        let full = TimeAxis::of(&ts, 0.0, None);
        assert_eq!((full.t1, full.zoom), (3.0, false));
    }

    #[test]
    fn zoom_range_includes_the_limit_and_the_full_range_does_not() {
        let cols = vec![(vec![-10.0, 40.0], "tau")];
        let (lo, hi) = panel_range(&cols, Some(500.0), true);
        assert!(lo <= -500.0 && hi >= 500.0, "{lo}..{hi}");
        let (lo, hi) = panel_range(&cols, Some(500.0), false);
        assert!(lo > -20.0 && hi < 50.0, "{lo}..{hi}");
        assert_eq!(
            panel_range(&cols, None, true),
            panel_range(&cols, None, false)
        );
    }

    #[test]
    fn torque_figure_is_written_with_a_limit() {
        let ts = torque_series();
        let dir = std::env::temp_dir().join(format!("fxt-plot-limit-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let files = figures(&ts, &dir, "run", "run", Some(&[30.0, 20.0])).unwrap();
        let png = dir.join("run_torques.png");
        assert!(files.contains(&png), "{files:?}");
        let (w, _) = image_size(&png);
        assert_eq!(w, 1400, "the torque figure is widened for its zoom panels");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Width and height from a PNG's IHDR chunk.
    fn image_size(p: &Path) -> (u32, u32) {
        let b = std::fs::read(p).unwrap();
        let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
        (be(16), be(20))
    }
}
