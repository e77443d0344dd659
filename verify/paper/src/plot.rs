//! Figures of a run in the manner of the paper's Figs. 3–18, as PNG and SVG (plotters).
//!
//! One figure per quantity, one panel per coordinate:
//!
//! | file | paper | content |
//! |---|---|---|
//! | `<name>_tracking` | Figs. 3, 9, 12, 14, 16 | `qᵢ` and `q_dᵢ` |
//! | `<name>_errors` | Figs. 4, 10, 13, 15, 17 | `eᵢ = qᵢ − q_dᵢ` |
//! | `<name>_errors_steady` | insets of Fig. 4 | `eᵢ` from 5 s on (the steady state) |
//! | `<name>_torques` | Figs. 5, 11 | `τᵢ` |
//! | `<name>_estimation_errors` | Figs. 6, 7, 18 | `Tᵢ − T̂ᵢ` (if the controller has an observer) |
//! | `<name>_estimation_errors_steady` | insets of Fig. 6 | `Tᵢ − T̂ᵢ` from 5 s on |
//! | `<name>_adaptive_gains` | Fig. 8 | `χ̂ᵢ` (FASMDOB) |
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
    let k0 = ts.t.iter().position(|&t| t >= fig.t_from).unwrap_or(0);
    let t = &ts.t[k0..];
    let (t0, t1) = (
        t.first().copied().unwrap_or(0.0),
        t.last().copied().unwrap_or(1.0),
    );
    let t1 = if t1 > t0 { t1 } else { t0 + 1.0 };
    // Decimate to at most ~4000 points per line (the recording is typically 30 000 rows).
    let stride = (t.len() / 4000).max(1);
    for (i, panel) in panels.iter().enumerate() {
        let cols: Vec<(Vec<f64>, &str)> = fig
            .lines
            .iter()
            .filter_map(|(sig, legend)| ts.column(sig, i).map(|c| (c[k0..].to_vec(), *legend)))
            .collect();
        let (y0, y1) = range(cols.iter().flat_map(|(c, _)| c.iter().copied()));
        let coord = ts
            .coordinates
            .get(i)
            .cloned()
            .unwrap_or_else(|| format!("{}", i + 1));
        let mut builder = ChartBuilder::on(panel);
        builder.margin(8);
        if text {
            builder.x_label_area_size(32).y_label_area_size(78).caption(
                format!("{} {} ({coord})", fig.y_label, i + 1),
                ("sans-serif", 15),
            );
        }
        let mut chart = builder
            .build_cartesian_2d(t0..t1, y0..y1)
            .map_err(|e| e.to_string())?;
        let mut mesh = chart.configure_mesh();
        let scale = y0.abs().max(y1.abs());
        let fmt_y = move |v: &f64| {
            if v.abs() < 1e-9 * scale {
                "0".to_string()
            } else if (1e-2..1e4).contains(&scale) {
                format!("{v:.3}")
            } else {
                format!("{v:.2e}")
            }
        };
        if text {
            mesh.x_desc("t (s)")
                .y_label_formatter(&fmt_y)
                .x_labels(8)
                .y_labels(6);
        } else {
            mesh.x_labels(0).y_labels(0);
        }
        mesh.draw().map_err(|e| e.to_string())?;
        for (j, (c, legend)) in cols.iter().enumerate() {
            let color = COLORS[j % COLORS.len()];
            let pts = t
                .iter()
                .zip(c.iter())
                .step_by(stride)
                .filter(|(_, v)| v.is_finite())
                .map(|(a, b)| (*a, *b));
            let series = chart
                .draw_series(LineSeries::new(
                    pts,
                    color.stroke_width(if j == 0 { 2 } else { 1 }),
                ))
                .map_err(|e| e.to_string())?;
            if text && cols.len() > 1 {
                series.label(*legend).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                });
            }
        }
        if text && cols.len() > 1 {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperRight)
                .label_font(("sans-serif", 13))
                .draw()
                .map_err(|e| e.to_string())?;
        }
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// Writes every applicable figure as `<dir>/<name>_<figure>.png` and `.svg`; returns the
/// files written.
pub fn figures(
    ts: &TimeSeries,
    dir: &Path,
    name: &str,
    title: &str,
) -> Result<Vec<PathBuf>, PlotError> {
    let text = ensure_font().is_some();
    let t_end = ts.t.last().copied().unwrap_or(0.0);
    let mut figs = vec![
        Figure {
            stem: "tracking",
            title: format!("{title}: tracking"),
            y_label: "q",
            lines: vec![("q", "q"), ("q_ref", "q_d (44)")],
            t_from: 0.0,
        },
        Figure {
            stem: "errors",
            title: format!("{title}: tracking errors"),
            y_label: "e",
            lines: vec![("e", "e")],
            t_from: 0.0,
        },
        Figure {
            stem: "torques",
            title: format!("{title}: control torques"),
            y_label: "tau (N m)",
            lines: vec![("tau", "tau")],
            t_from: 0.0,
        },
    ];
    if t_end > 10.0 {
        figs.insert(
            2,
            Figure {
                stem: "errors_steady",
                title: format!("{title}: tracking errors from 5 s"),
                y_label: "e",
                lines: vec![("e", "e")],
                t_from: 5.0,
            },
        );
    }
    if ts.signal("T_err").is_some() {
        figs.push(Figure {
            stem: "estimation_errors",
            title: format!("{title}: estimation errors T - T_hat"),
            y_label: "T - T_hat",
            lines: vec![("T_err", "T - T_hat")],
            t_from: 0.0,
        });
    }
    if ts.signal("T_err").is_some() && t_end > 10.0 {
        figs.push(Figure {
            stem: "estimation_errors_steady",
            title: format!("{title}: estimation errors from 5 s"),
            y_label: "T - T_hat",
            lines: vec![("T_err", "T - T_hat")],
            t_from: 5.0,
        });
    }
    if ts.signal("chi_hat").is_some() {
        figs.push(Figure {
            stem: "adaptive_gains",
            title: format!("{title}: adaptive gains chi_hat"),
            y_label: "chi_hat",
            lines: vec![("chi_hat", "chi_hat")],
            t_from: 0.0,
        });
    }
    let mut out = Vec::new();
    let size = (1000, 300 * ts.n.max(1) as u32 + 40);
    for fig in &figs {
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
