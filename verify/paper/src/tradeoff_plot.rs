//! The trade-off figure of `verify tradeoff`: settling time against the torque limit.
//!
//! On a logarithmic torque-limit axis, per control rate (one colour each):
//! - the **least certified budget** `B` (line and filled circles): the least budget for which
//!   synthesised gains certified;
//! - the **certified settle-by** `saturation end + proven settling bound` (dashed line and
//!   triangles), drawn only where it differs from `B` (the `after_saturation` proof);
//! - the **measured settling time**, the latest `|e| > ε` over the certificate's runs
//!   (crosses);
//! - points that did not certify up to the search's upper end: hollow squares at that end.
//!
//! Tick labels: torque limits with at most three significant digits (`100`, `2000`), times
//! with the decimals of their step ([`TickFormat`]).

use crate::plot::{ensure_font, PlotError, TickFormat};
use plotters::prelude::*;
use std::path::Path;

/// One point of a trade-off series.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TradeoffPoint {
    /// The torque limit of every coordinate (N·m or N).
    pub torque_limit: f64,
    /// The least certified budget (s); `None`: not certified.
    pub least_budget: Option<f64>,
    /// Saturation end plus the proven settling bound (s).
    pub certified_settle_by: Option<f64>,
    /// The latest time `|e| > ε` over the runs (s).
    pub measured_settling: Option<f64>,
}

/// The points of one control rate.
#[derive(Clone, Debug, PartialEq)]
pub struct TradeoffSeries {
    /// Legend text of the series (`1000 Hz`, `continuous`).
    pub label: String,
    /// Its points, in any order.
    pub points: Vec<TradeoffPoint>,
}

const COLORS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

/// The label of a log-axis tick `v`: only ticks with leading digit 1, 2 or 5 are labelled
/// (the others are left blank so that the labels of a decade do not crowd).
fn log_tick_label(v: f64) -> String {
    let lead = (v / 10f64.powi(v.log10().floor() as i32)).round();
    match lead as i64 {
        1 | 2 | 5 | 10 => limit_label(v),
        _ => String::new(),
    }
}

/// `v` rounded to three significant digits, printed without trailing zeros.
pub fn limit_label(v: f64) -> String {
    if !(v.is_finite() && v > 0.0) {
        return format!("{v}");
    }
    let scale = 10f64.powi(v.log10().floor() as i32 - 2);
    format!("{}", (v / scale).round() * scale)
}

/// The x range `[lo, hi]` of `series`' torque limits, widened by a factor 1.25 each side.
fn x_range(series: &[TradeoffSeries]) -> (f64, f64) {
    let xs = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.torque_limit));
    let (lo, hi) = xs.fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(x), b.max(x)));
    if !(lo.is_finite() && lo > 0.0) {
        return (1.0, 10.0);
    }
    (lo / 1.25, hi * 1.25)
}

fn y_max(series: &[TradeoffSeries], budget_max: f64) -> f64 {
    let ys = series.iter().flat_map(|s| {
        s.points.iter().flat_map(|p| {
            [p.least_budget, p.certified_settle_by, p.measured_settling]
                .into_iter()
                .flatten()
        })
    });
    ys.fold(budget_max, f64::max) * 1.08
}

/// Writes the trade-off figure of `series` to `path` (PNG); `budget_max` is the search's
/// upper end, where points that did not certify are drawn.
pub fn tradeoff_figure(
    path: &Path,
    title: &str,
    series: &[TradeoffSeries],
    budget_max: f64,
) -> Result<(), PlotError> {
    let root = BitMapBackend::new(path, (1000, 620)).into_drawing_area();
    draw(root, title, series, budget_max).map_err(|message| PlotError {
        file: path.display().to_string(),
        message,
    })
}

type LogChart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<
        plotters::coord::combinators::LogCoord<f64>,
        plotters::coord::types::RangedCoordf64,
    >,
>;

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    series: &[TradeoffSeries],
    budget_max: f64,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let text = ensure_font().is_some();
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (x0, x1) = x_range(series);
    let y1 = y_max(series, budget_max);
    let mut b = ChartBuilder::on(&root);
    b.margin(12).margin_right(30);
    if text {
        b.caption(title, ("sans-serif", 20))
            .x_label_area_size(44)
            .y_label_area_size(64);
    }
    let mut chart = b
        .build_cartesian_2d((x0..x1).log_scale(), 0.0..y1)
        .map_err(e)?;
    let fy = TickFormat::for_axis(0.0, y1, 8);
    let (fmt_x, fmt_y) = (|v: &f64| log_tick_label(*v), move |v: &f64| fy.label(*v));
    let mut mesh = chart.configure_mesh();
    if text {
        mesh.x_desc("torque limit, every coordinate (N m, log scale)")
            .y_desc("time (s)")
            .x_label_formatter(&fmt_x)
            .y_label_formatter(&fmt_y)
            .y_labels(8)
            .light_line_style(BLACK.mix(0.04));
    } else {
        mesh.x_labels(0).y_labels(0);
    }
    mesh.draw().map_err(e)?;
    for (k, s) in series.iter().enumerate() {
        draw_series(&mut chart, s, COLORS[k % COLORS.len()], budget_max, text)?;
    }
    if text {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(e)?;
    }
    root.present().map_err(e)?;
    Ok(())
}

/// The sorted `(x, y)` of `s`' points where `f` gives a value.
fn pts(s: &TradeoffSeries, f: impl Fn(&TradeoffPoint) -> Option<f64>) -> Vec<(f64, f64)> {
    let mut v: Vec<(f64, f64)> = s
        .points
        .iter()
        .filter_map(|p| f(p).map(|y| (p.torque_limit, y)))
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v
}

fn draw_series<'a, DB: DrawingBackend + 'a>(
    chart: &mut LogChart<'a, DB>,
    s: &TradeoffSeries,
    c: RGBColor,
    budget_max: f64,
    text: bool,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let suffix = if s.label.is_empty() {
        String::new()
    } else {
        format!(" ({})", s.label)
    };
    let budget = pts(s, |p| p.least_budget);
    chart
        .draw_series(LineSeries::new(budget.clone(), c.stroke_width(2)))
        .map_err(e)?;
    let drawn = chart
        .draw_series(budget.iter().map(|&p| Circle::new(p, 5, c.filled())))
        .map_err(e)?;
    if text {
        drawn
            .label(format!("least certified budget{suffix}"))
            .legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(-9, 0), (9, 0)], c.stroke_width(2))
                    + Circle::new((0, 0), 5, c.filled())
            });
    }
    let differs = |p: &TradeoffPoint| match (p.certified_settle_by, p.least_budget) {
        (Some(a), Some(b)) if (a - b).abs() > 0.01 * b => Some(a),
        _ => None,
    };
    let settle = pts(s, differs);
    if !settle.is_empty() {
        let all = pts(s, |p| p.certified_settle_by);
        chart
            .draw_series(DashedLineSeries::new(all.clone(), 7, 5, c.stroke_width(1)))
            .map_err(e)?;
        let drawn = chart
            .draw_series(all.iter().map(|&p| TriangleMarker::new(p, 6, c)))
            .map_err(e)?;
        if text {
            drawn
                .label(format!("saturation end + proven bound{suffix}"))
                .legend(move |(x, y)| TriangleMarker::new((x, y), 6, c));
        }
    }
    let measured = pts(s, |p| p.measured_settling);
    let drawn = chart
        .draw_series(
            measured
                .iter()
                .map(|&p| Cross::new(p, 6, c.stroke_width(2))),
        )
        .map_err(e)?;
    if text {
        drawn
            .label(format!("measured settling, latest over runs{suffix}"))
            .legend(move |(x, y)| Cross::new((x, y), 6, c.stroke_width(2)));
    }
    let failed = pts(s, |p| p.least_budget.is_none().then_some(budget_max));
    if !failed.is_empty() {
        let sq = |p: (f64, f64)| {
            EmptyElement::at(p) + Rectangle::new([(-6, -6), (6, 6)], c.stroke_width(2))
        };
        let drawn = chart
            .draw_series(failed.iter().map(|&p| sq(p)))
            .map_err(e)?;
        if text {
            drawn
                .label(format!("not certified up to {budget_max} s{suffix}"))
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y)) + Rectangle::new([(-6, -6), (6, 6)], c.stroke_width(2))
                });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limit_labels_have_no_spurious_decimals() {
        assert_eq!(limit_label(100.0), "100");
        assert_eq!(limit_label(2000.0000001), "2000");
        assert_eq!(limit_label(0.5), "0.5");
        assert_eq!(limit_label(1234.5), "1230");
        assert_eq!(log_tick_label(500.0000001), "500");
        assert_eq!(log_tick_label(700.0), "");
    }

    #[test]
    fn the_figure_is_written() {
        let dir = std::env::temp_dir().join(format!("fxt-tradeoff-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = |x: f64, b: Option<f64>| TradeoffPoint {
            torque_limit: x,
            least_budget: b,
            certified_settle_by: b.map(|b| b * 1.2),
            measured_settling: b.map(|b| b / 4.0),
        };
        let s = TradeoffSeries {
            label: "1000 Hz".into(),
            points: vec![p(100.0, None), p(500.0, Some(3.0)), p(2000.0, Some(1.5))],
        };
        let f = dir.join("tradeoff.png");
        tradeoff_figure(&f, "trade-off", &[s], 10.0).unwrap();
        assert!(std::fs::metadata(&f).unwrap().len() > 1000);
    }
}
