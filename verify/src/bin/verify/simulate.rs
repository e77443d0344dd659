//! `verify simulate`: run a scenario, write CSV and figures, print the metrics.

use fxt_verify::plot;
use fxt_verify::request::{RequestError, ScenarioPatch, SimulateRequest};
use fxt_verify::scenario::{self, ModeKind, RunError, Scenario};
use fxt_verify::sim::Metrics;
use fxt_verify::source::Source;
use std::path::PathBuf;

/// Arguments of `verify simulate`.
#[derive(Clone, Debug, clap::Args)]
pub struct SimulateArgs {
    /// Scenario file (TOML); without it, the paper's Case 1 defaults.
    pub scenario: Option<PathBuf>,
    /// Override any scenario field: `--set simulation.dt=5e-5` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Scenario name (output file stem).
    #[arg(long)]
    pub name: Option<String>,
    /// Gain file (observer, surface, reaching law), e.g. from `verify synthesize`.
    #[arg(long, value_name = "FILE")]
    pub gains: Option<PathBuf>,
    /// Model.
    #[arg(long)]
    pub model: Option<String>,
    /// Tracking law: nftsmc | ftc | fxtntsmc.
    #[arg(long)]
    pub law: Option<String>,
    /// Observer: fasmdob | fasmdob-fixed-gain | ftdob | none.
    #[arg(long)]
    pub observer: Option<String>,
    /// Simulated time (s).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Integrator: rk4 | dopri5.
    #[arg(long)]
    pub integrator: Option<String>,
    /// RK4 step (s).
    #[arg(long)]
    pub dt: Option<f64>,
    /// continuous | sampled.
    #[arg(long)]
    pub mode: Option<String>,
    /// Control rate of the sampled mode (Hz).
    #[arg(long)]
    pub rate_hz: Option<f64>,
    /// Initial positions, comma-separated.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub q0: Option<Vec<f64>>,
    /// Initial tracking errors, comma-separated.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub e0: Option<Vec<f64>>,
    /// Initial velocities, comma-separated.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub qd0: Option<Vec<f64>>,
    /// Disturbance: paper | none.
    #[arg(long)]
    pub disturbance: Option<String>,
    /// Nominal model factor (H0 = k H).
    #[arg(long)]
    pub nominal_factor: Option<f64>,
    /// Output directory (default `out/<name>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Skip the PNG/SVG figures.
    #[arg(long)]
    pub no_plots: bool,
    /// Skip the CSV.
    #[arg(long)]
    pub no_csv: bool,
    /// Print the metrics as JSON.
    #[arg(long)]
    pub json: bool,
    /// The loop that flies: actuators, control rate, sensors, initial set.
    #[command(flatten)]
    pub flown: crate::check::LoopArgs,
}

impl SimulateArgs {
    /// The simulate request these arguments describe (flags win over `--set`, which wins
    /// over the file).
    pub fn request(&self, record: bool) -> Result<SimulateRequest, RequestError> {
        let mut patch = ScenarioPatch {
            sets: self.set.clone(),
            name: self.name.clone(),
            model: self.model.clone(),
            gains_file: self.gains.clone(),
            law: self.law.clone(),
            observer: self.observer.clone(),
            duration: self.duration,
            integrator: self.integrator.clone(),
            dt: self.dt,
            mode: self.mode.clone(),
            rate_hz: self.rate_hz,
            q0: self.q0.clone(),
            e0: self.e0.clone(),
            qd0: self.qd0.clone(),
            disturbance: self.disturbance.clone(),
            nominal_factor: self.nominal_factor,
            ..ScenarioPatch::default()
        };
        self.flown.fill(&mut patch)?;
        let source = self.scenario.clone().map(Source::File);
        Ok(SimulateRequest {
            record,
            ..SimulateRequest::new(source, patch, SimulateRequest::FLAGS_LABEL)
        })
    }
}

fn fmt_vec(v: &[f64], prec: usize) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x:>11.prec$e}")).collect();
    parts.join(" ")
}

/// Human-readable metrics table.
pub fn format_metrics(m: &Metrics) -> String {
    let mut s = String::new();
    let mut row = |name: &str, v: Option<&Vec<f64>>, unit: &str| {
        let cells = v.map(|v| fmt_vec(v, 3)).unwrap_or_else(|| "—".into());
        s.push_str(&format!("  {name:<34} {cells}  {unit}\n"));
    };
    row(
        "convergence time (|e| <= thr)",
        Some(&m.convergence_time),
        "s",
    );
    row("mean |e| (error window)", m.mean_abs_error.as_ref(), "rad");
    row("max |e| (error window)", m.max_abs_error.as_ref(), "rad");
    row("peak torque (signed)", Some(&m.peak_torque), "N m");
    row(
        "saturated fraction of time",
        Some(&m.saturated_fraction),
        "",
    );
    row("last saturation", Some(&m.last_saturation), "s");
    row(
        "mean |tau| (torque window)",
        m.mean_abs_torque.as_ref(),
        "N m",
    );
    row(
        "observer convergence time",
        m.observer_convergence_time.as_ref(),
        "s",
    );
    row(
        "mean |T - T_hat| (est. window)",
        m.mean_abs_estimation_error.as_ref(),
        "rad/s^2",
    );
    if m.converged.iter().any(|c| !c) {
        s.push_str("  (some coordinates had |e| above the threshold at the end of the run)\n");
    }
    s
}

/// `verify simulate`: runs the scenario, writes CSV and figures, prints the metrics.
pub fn simulate_command(args: &SimulateArgs) -> Result<(), RunError> {
    // Whether anything is recorded depends on the scenario's `output`: resolve it first.
    let resolved = args.request(false)?.scenario.resolve()?;
    let sc = resolved.scenario;
    let want_csv = sc.output.csv && !args.no_csv;
    let want_plots = sc.output.plots && !args.no_plots;
    let run = scenario::run(&sc, &resolved.label, want_csv || want_plots)?;
    let dir = args
        .out
        .clone()
        .or_else(|| sc.output.dir.clone())
        .unwrap_or_else(|| PathBuf::from("out").join(sc.name()));
    let mut written: Vec<PathBuf> = Vec::new();
    if want_csv || want_plots {
        std::fs::create_dir_all(&dir).map_err(|e| RunError::Output {
            path: dir.display().to_string(),
            message: e.to_string(),
        })?;
        let toml_path = dir.join(format!("{}.scenario.toml", sc.name()));
        std::fs::write(&toml_path, sc.to_toml()).map_err(|e| RunError::Output {
            path: toml_path.display().to_string(),
            message: e.to_string(),
        })?;
        written.push(toml_path);
    }
    if let Some(series) = &run.series {
        if want_csv {
            let p = dir.join(format!("{}.csv", sc.name()));
            let f = std::fs::File::create(&p).map_err(|e| RunError::Output {
                path: p.display().to_string(),
                message: e.to_string(),
            })?;
            series
                .write_csv(std::io::BufWriter::new(f))
                .map_err(|e| RunError::Output {
                    path: p.display().to_string(),
                    message: e.to_string(),
                })?;
            written.push(p);
        }
        if want_plots {
            let title = format!("{} ({})", sc.name(), run.controller);
            let limit = scenario::requirement::scenario_torque_limit(&sc, &resolved.label)?;
            let files =
                plot::figures(series, &dir, sc.name(), &title, limit.as_deref()).map_err(|e| {
                    RunError::Output {
                        path: dir.display().to_string(),
                        message: e.to_string(),
                    }
                })?;
            written.extend(files);
        }
    }
    if args.json {
        let files: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
        let v = run.summary(&files);
        println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
    } else {
        println!(
            "{}: {} on {}, {} s, {:?} / {:?}",
            sc.name(),
            run.controller,
            sc.model,
            sc.duration,
            run_mode_label(&sc),
            sc.simulation.integrator_kind()
        );
        println!("  coordinates: {}", run.coordinates.join(", "));
        print!("{}", format_metrics(&run.metrics));
        println!(
            "  {} steps ({} rejected, {} forced), {} rhs evaluations, wall time {:.3} s",
            run.stats.steps,
            run.stats.rejected,
            run.stats.forced,
            run.stats.rhs_evaluations,
            run.stats.wall_time.as_secs_f64()
        );
        for p in &written {
            println!("  wrote {}", p.display());
        }
    }
    Ok(())
}

fn run_mode_label(sc: &Scenario) -> String {
    match sc.simulation.mode {
        ModeKind::Continuous => "continuous".into(),
        ModeKind::Sampled => format!("sampled at {} Hz", sc.simulation.rate_hz),
    }
}
