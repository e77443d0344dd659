//! `verify tradeoff`: arguments, files and the table.

use crate::check::ScenarioArgs;
use fxt_paper::tradeoff_plot::{self, TradeoffPoint, TradeoffSeries};
use fxt_verify::synth::tradeoff::{TradeoffReport, TradeoffRequest, TradeoffRow};
use fxt_verify::synth::{SynthOptions, SynthRequest};
use std::path::{Path, PathBuf};

/// Arguments of `verify tradeoff`.
#[derive(clap::Args, Clone, Debug)]
pub struct TradeoffArgs {
    /// The scenario and its requirement; `--budget` is the upper end of the budget search.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Torque limits (N m or N), each applied to every coordinate: one point each.
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        required_unless_present = "replot"
    )]
    pub torque_limits: Vec<f64>,
    /// Control rates (Hz), a second axis (default: the scenario's loop, or --control-rate).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub control_rates: Vec<f64>,
    /// Relative tolerance of the least-budget search, in (0, 1].
    #[arg(long, default_value_t = fxt_verify::synth::tradeoff::DEFAULT_TOLERANCE)]
    pub tolerance: f64,
    /// Certificate runs of each synthesis.
    #[arg(long, default_value_t = 64)]
    pub samples: usize,
    /// Certificate seed.
    #[arg(long, default_value_t = SynthOptions::default().seed)]
    pub seed: u64,
    /// Keep the template's exponents and the default proof constants (no grid search in
    /// each synthesis; the budget search still runs).
    #[arg(long)]
    pub no_search: bool,
    /// Write tradeoff.json, tradeoff.csv, tradeoff.png and each point's gain file and
    /// certificate into this folder (default: a temporary folder, gain files only).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
    /// Run nothing: redraw tradeoff.png and rewrite tradeoff.csv from the tradeoff.json
    /// in --out.
    #[arg(long, requires = "out")]
    pub replot: bool,
}

impl TradeoffArgs {
    /// The request these flags describe.
    pub fn request(&self) -> Result<TradeoffRequest, Box<dyn std::error::Error>> {
        if self.scenario.flown.torque_limit.is_some() {
            return Err(crate::err(
                "--torque-limit: verify tradeoff sets the limit per point; use --torque-limits",
            ));
        }
        let budget_max = self.scenario.budget.ok_or_else(|| {
            crate::err("--budget is required: the upper end of the budget search (s)")
        })?;
        let options = SynthOptions {
            search_exponents: !self.no_search,
            search_constants: !self.no_search,
            samples: self.samples,
            seed: self.seed,
            ..SynthOptions::default()
        };
        let out_dir = self.out.clone().unwrap_or_else(|| {
            std::env::temp_dir().join(format!("fxt-tradeoff-{}", std::process::id()))
        });
        Ok(TradeoffRequest {
            synth: SynthRequest {
                scenario: self.scenario.request()?,
                template: None,
                options,
                out: None,
            },
            torque_limits: self.torque_limits.clone(),
            control_rates: self.control_rates.clone(),
            budget_max,
            tolerance: self.tolerance,
            out_dir,
        })
    }
}

/// `verify tradeoff`: a negative verdict when no point certified.
pub fn tradeoff_command(a: &TradeoffArgs) -> Result<(), Box<dyn std::error::Error>> {
    if let (true, Some(dir)) = (a.replot, &a.out) {
        return replot(dir);
    }
    let q = a.request()?;
    let log = |s: &str| eprintln!("{s}");
    let report = q.run(&fxt_verify::certify::Silent, &log)?;
    let written = match &a.out {
        Some(dir) => write_outputs(dir, &report)?,
        None => vec![],
    };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", render(&report, &q.out_dir, &written));
    }
    if report.any_certified() {
        Ok(())
    } else {
        Err(crate::verdict(
            "no torque limit certified up to the budget (reasons above)",
        ))
    }
}

fn write(path: &Path, text: &str) -> Result<String, Box<dyn std::error::Error>> {
    std::fs::write(path, text).map_err(|e| crate::err(format!("{}: {e}", path.display())))?;
    Ok(path.display().to_string())
}

/// tradeoff.json (with the command line), tradeoff.csv and tradeoff.png in `dir`.
fn write_outputs(
    dir: &Path,
    report: &TradeoffReport,
) -> Result<Vec<String>, Box<dyn std::error::Error>> {
    let command: Vec<String> = std::env::args().collect();
    let mut json = serde_json::to_value(report)?;
    json["command"] = serde_json::json!(command.join(" "));
    let mut written = vec![
        write(
            &dir.join("tradeoff.json"),
            &serde_json::to_string_pretty(&json)?,
        )?,
        write(&dir.join("tradeoff.csv"), &report.to_csv())?,
    ];
    written.push(plot(dir, report)?);
    Ok(written)
}

/// `--replot`: the figure and the CSV again from `dir/tradeoff.json`.
fn replot(dir: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let path = dir.join("tradeoff.json");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| crate::err(format!("{}: {e}", path.display())))?;
    let report: TradeoffReport = serde_json::from_str(&text)
        .map_err(|e| crate::err(format!("{}: not a trade-off report: {e}", path.display())))?;
    println!(
        "wrote {}",
        write(&dir.join("tradeoff.csv"), &report.to_csv())?
    );
    println!("wrote {}", plot(dir, &report)?);
    Ok(())
}

fn plot(dir: &Path, report: &TradeoffReport) -> Result<String, Box<dyn std::error::Error>> {
    let png = dir.join("tradeoff.png");
    let title = format!(
        "{}: least certified settling budget vs torque limit",
        report.model
    );
    tradeoff_plot::tradeoff_figure(&png, &title, &series(&report.rows), report.budget_max)?;
    Ok(png.display().to_string())
}

/// The rows grouped by control rate, as the figure's series.
fn series(rows: &[TradeoffRow]) -> Vec<TradeoffSeries> {
    let mut out: Vec<(Option<f64>, TradeoffSeries)> = vec![];
    for r in rows {
        let point = TradeoffPoint {
            torque_limit: r.torque_limit,
            least_budget: r.least_budget,
            certified_settle_by: r.certified_settle_by,
            measured_settling: r.measured_settling,
        };
        match out.iter_mut().find(|(rate, _)| *rate == r.control_rate) {
            Some((_, s)) => s.points.push(point),
            None => {
                let label = match r.control_rate {
                    Some(hz) => format!("{hz} Hz"),
                    None => "continuous".into(),
                };
                out.push((
                    r.control_rate,
                    TradeoffSeries {
                        label,
                        points: vec![point],
                    },
                ));
            }
        }
    }
    out.into_iter().map(|(_, s)| s).collect()
}

fn cell(v: Option<f64>, prec: usize) -> String {
    v.map(|v| format!("{v:.prec$}"))
        .unwrap_or_else(|| "-".into())
}

fn render(r: &TradeoffReport, dir: &Path, written: &[String]) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "tradeoff {}: least certified budget up to {} s (tolerance {}), {} runs per certificate",
        r.model, r.budget_max, r.tolerance, r.samples
    );
    let _ = writeln!(
        s,
        "  {:>8} {:>7} {:>9} {:>9} {:>9} {:>8} {:>9} {:>9} {:>10} {:>6} {:>16} {:>9} {:>6}",
        "limit",
        "rate_hz",
        "least_B_s",
        "failed<",
        "bound_s",
        "sat_end",
        "settle_by",
        "measured",
        "peak_|tau|",
        "sat_%",
        "proof",
        "runs/drw",
        "synth"
    );
    for row in &r.rows {
        let peak = row
            .peak_torque
            .as_ref()
            .map(|p| p.iter().cloned().fold(0.0, f64::max));
        let runs = match (row.runs, row.random_draws) {
            (Some(n), Some(d)) => format!("{n}/{d}"),
            _ => "-".into(),
        };
        let _ = writeln!(
            s,
            "  {:>8} {:>7} {:>9} {:>9} {:>9} {:>8} {:>9} {:>9} {:>10} {:>6} {:>16} {:>9} {:>6}",
            row.torque_limit,
            cell(row.control_rate, 0),
            cell(row.least_budget, 3),
            cell(row.failed_below, 3),
            cell(row.settling_bound, 3),
            cell(row.saturation_end, 3),
            cell(row.certified_settle_by, 3),
            cell(row.measured_settling, 3),
            cell(peak, 0),
            cell(row.saturated_fraction.map(|f| 100.0 * f), 0),
            row.proof.as_deref().unwrap_or("-"),
            runs,
            row.syntheses
        );
        if let Some(why) = &row.reason {
            let _ = writeln!(s, "    not certified at {} s: {why}", r.budget_max);
        }
    }
    let _ = writeln!(s, "  gain files and certificates in {}", dir.display());
    for w in written {
        let _ = writeln!(s, "  wrote {w}");
    }
    let _ = writeln!(s, "  {:.1} s", r.seconds);
    s
}
