//! `verify`: the FXT front end. The logic is in the `fxt_verify` library; these modules
//! hold the arguments and the printing of each subcommand.
//!
//! - `verify` (no subcommand): the main job ([`main_job`]).
//! - `verify models`: the generated models.
//! - `verify dynamics --model <name> --q … --qd … [--json]`: H, C, g from the compiled
//!   generated code.
//! - `verify bench --model <name> [--json]`: ns per call of each generated function.
//! - `verify simulate [scenario.toml]`: a closed-loop run, CSV and figures ([`simulate`]).
//! - `verify reproduce [--case 1..4]`: the paper's cases next to its figures ([`reproduce`]).
//! - `verify check --gains g.toml`: conditions, bounds, regions, requirement ([`check`]).
//! - `verify synthesize --budget T --accuracy ε`: gains for a requirement ([`synthesize`]).
//! - `verify tradeoff --torque-limits 100,500 --budget T`: the least certified budget per
//!   torque limit, a table and a figure ([`tradeoff`]).
//! - `verify certify --gains g.toml`: the check confirmed by a sweep of runs ([`certify`]).
//! - `verify merge shard*.json`: shards of a sweep recombined ([`certify`]).
//!
//! Exit status: 0 when the command succeeded (and its certificate, check or synthesis
//! passed), 1 when it ran but the verdict is negative ([`Verdict`]: a failing certificate,
//! check or synthesis; the output says why), 2 for an error (bad input, unreadable file,
//! bad flag), as with `diff` and `grep`.

// The flags' doc comments are clap's help text, written for the terminal: their `[constants]`
// (a gain file's TOML tables) and `<limit effort>` are not rustdoc links or HTML.
#![allow(rustdoc::broken_intra_doc_links, rustdoc::invalid_html_tags)]

mod certify;
mod check;
mod export_gains;
mod main_job;
mod reproduce;
mod simulate;
mod synthesize;
mod tradeoff;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use fxt_control::{Dynamics, GeneratedModel};
use fxt_verify::model::{ModelHandle, ModelVisitor};
use std::process::ExitCode;
use std::time::Duration;

#[derive(Parser)]
#[command(
    name = "verify",
    version,
    about = "FXT: verify dynamics, gains and fixed-time bounds"
)]
struct Cli {
    /// Without a subcommand: the main job on the paper's robot — Table 2 certified against
    /// "settle within 3 s to 1e-3 rad", gains synthesised and certified for it, compared.
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate the compiled generated dynamics of a model.
    Dynamics {
        /// Model name (a file stem in model/).
        #[arg(long, default_value = "paper_robot")]
        model: String,
        /// Coordinates, comma-separated (default: zeros).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        q: Option<Vec<f64>>,
        /// Velocities, comma-separated (default: zeros).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        qd: Option<Vec<f64>>,
        /// Use the parametrised `Model` instead of `Specialized`.
        #[arg(long)]
        parametric: bool,
        #[arg(long)]
        json: bool,
    },
    /// Time each generated function (ns per call).
    Bench {
        #[arg(long, default_value = "paper_robot")]
        model: String,
        /// Seconds to spend on each function.
        #[arg(long, default_value_t = 0.3)]
        seconds: f64,
        #[arg(long)]
        json: bool,
    },
    /// List the generated models.
    Models,
    /// Check a gain set, compute its bounds and confirm them by a Monte Carlo sweep: a certificate.
    Certify(Box<certify::CertifyArgs>),
    /// Combine shard certificates from `verify certify --shard i/N`.
    Merge(certify::MergeArgs),
    /// Simulate a scenario (TOML and/or flags); write CSV and PNG/SVG figures.
    Simulate(Box<simulate::SimulateArgs>),
    /// Synthesize gains that meet a settling budget and an accuracy, confirmed by a certificate.
    Synthesize(Box<synthesize::SynthArgs>),
    /// The least certified settling budget per torque limit (and control rate): table and figure.
    Tradeoff(Box<tradeoff::TradeoffArgs>),
    /// Run the paper's Cases 1–4 and compare with its reported figures.
    Reproduce(reproduce::ReproduceArgs),
    /// Check a gain file: the paper's constraints, fixed-time bounds, convergence regions.
    Check(Box<check::CheckArgs>),
    /// A gain file as a C header with a `static const fxt_<model>_gains` (fxt_ffi.h).
    ExportGains(export_gains::ExportGainsArgs),
}

#[derive(Debug)]
struct CliError(String);

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for CliError {}

fn err(s: impl Into<String>) -> Box<dyn std::error::Error> {
    Box::new(CliError(s.into()))
}

/// A negative verdict: the command ran and its result fails (exit status 1).
#[derive(Debug)]
pub struct Verdict(pub String);

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Verdict {}

/// A [`Verdict`] as the binary's error type.
pub fn verdict(s: impl Into<String>) -> Box<dyn std::error::Error> {
    Box::new(Verdict(s.into()))
}

/// Restores the default `SIGPIPE` action, so that `verify … | head` ends quietly when
/// the reader closes the pipe, as other Unix tools do, instead of panicking in `println!`.
/// (The Rust runtime ignores `SIGPIPE`, turning a closed pipe into a write error.)
/// Certificates are renamed into place atomically, so being stopped this way never
/// leaves a partial certificate.
fn restore_sigpipe() {
    #[cfg(unix)]
    // SAFETY: `signal` with `SIG_DFL` only changes the disposition of SIGPIPE; it is
    // called before any other thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Lets every option that takes a value accept a negative number (`--dt -1`,
/// `--nominal-factor -0.5`), in every subcommand, so that the value reaches validation,
/// which names the field and says what is allowed. Without it clap reads `-1` as an
/// unknown flag and suggests `-- -1`, which would not work either.
fn allow_negative_numbers(cmd: clap::Command) -> clap::Command {
    cmd.mut_args(|a| {
        if a.get_action().takes_values() {
            a.allow_negative_numbers(true)
        } else {
            a
        }
    })
    .mut_subcommands(allow_negative_numbers)
}

fn parse_cli() -> Cli {
    let matches = allow_negative_numbers(Cli::command()).get_matches();
    Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
}

fn main() -> ExitCode {
    restore_sigpipe();
    match run(parse_cli()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.is::<Verdict>() => {
            eprintln!("FAILED: {e}");
            ExitCode::from(1)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

/// `verify bench` on one model's `Specialized` code.
struct TimeModel {
    budget: Duration,
}

impl ModelVisitor for TimeModel {
    type Output = fxt_verify::timing::Timings;
    fn visit<G: GeneratedModel<N>, const N: usize>(self) -> Self::Output {
        fxt_verify::timing::time_model::<_, N>(&G::specialized(), self.budget)
    }
}

/// `verify dynamics`: H, C and g of one model at one state, from its specialised code or
/// its parametrised code at the URDF's numbers.
struct DynamicsAt<'a> {
    name: &'a str,
    q: &'a Option<Vec<f64>>,
    qd: &'a Option<Vec<f64>>,
    parametric: bool,
}

impl ModelVisitor for DynamicsAt<'_> {
    type Output = Result<serde_json::Value, Box<dyn std::error::Error>>;
    fn visit<G: GeneratedModel<N>, const N: usize>(self) -> Self::Output {
        if self.parametric {
            let model = G::parametric(G::URDF_PARAMS, 1.0)?;
            dynamics_json::<_, N>(self.name, &model, self.q, self.qd)
        } else {
            dynamics_json::<_, N>(self.name, &G::specialized(), self.q, self.qd)
        }
    }
}

fn array<const N: usize>(
    name: &str,
    v: &Option<Vec<f64>>,
) -> Result<[f64; N], Box<dyn std::error::Error>> {
    let Some(v) = v else { return Ok([0.0; N]) };
    if v.len() != N {
        return Err(err(format!(
            "--{name} has {} values; the model has {N} coordinates",
            v.len()
        )));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(err(format!("--{name} contains a non-finite value {x}")));
    }
    let mut a = [0.0; N];
    a.copy_from_slice(v);
    Ok(a)
}

fn dynamics_json<M: Dynamics<N>, const N: usize>(
    name: &str,
    model: &M,
    q: &Option<Vec<f64>>,
    qd: &Option<Vec<f64>>,
) -> Result<serde_json::Value, Box<dyn std::error::Error>> {
    let q = array::<N>("q", q)?;
    let qd = array::<N>("qd", qd)?;
    let (h, c) = model.mass_and_coriolis(&q, &qd);
    let g = model.gravity_torque(&q);
    let entries = [
        ("H", h.as_flattened()),
        ("C", c.as_flattened()),
        ("g", &g[..]),
    ];
    for (matrix, values) in entries {
        if let Some((k, x)) = values.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(err(format!(
                "model {name}: {matrix} is not finite at q = {q:?}, qd = {qd:?} (entry {k} = {x}); the model's numbers overflow at this state"
            )));
        }
    }
    Ok(serde_json::json!({
        "model": name,
        "dof": N,
        "coordinates": model.coordinates().to_vec(),
        "q": q.to_vec(),
        "qd": qd.to_vec(),
        "H": h.iter().map(|r| r.to_vec()).collect::<Vec<_>>(),
        "C": c.iter().map(|r| r.to_vec()).collect::<Vec<_>>(),
        "g": g.to_vec(),
    }))
}

fn print_dynamics(v: &serde_json::Value) {
    println!(
        "model {} ({} coordinates: {})",
        v["model"].as_str().unwrap_or_default(),
        v["dof"],
        v["coordinates"]
            .as_array()
            .map(|a| a
                .iter()
                .filter_map(|s| s.as_str())
                .collect::<Vec<_>>()
                .join(", "))
            .unwrap_or_default()
    );
    for key in ["H", "C"] {
        println!("{key} =");
        if let Some(rows) = v[key].as_array() {
            for r in rows {
                let cells: Vec<String> = r
                    .as_array()
                    .map(|r| {
                        r.iter()
                            .map(|x| format!("{:>14.8}", x.as_f64().unwrap_or(f64::NAN)))
                            .collect()
                    })
                    .unwrap_or_default();
                println!("  [{}]", cells.join(" "));
            }
        }
    }
    println!("g = {}", v["g"]);
}

fn run(cli: Cli) -> Result<(), Box<dyn std::error::Error>> {
    let Some(command) = cli.command else {
        return main_job::main_job();
    };
    match command {
        Command::Certify(args) => {
            if !certify::certify_command(&args)? {
                return Err(verdict(
                    "the certificate does not pass, or the report is simulation-only (see the summary above)",
                ));
            }
        }
        Command::Merge(args) => {
            if !certify::merge_command(&args)? {
                return Err(verdict("the merged certificate does not pass"));
            }
        }
        Command::Simulate(args) => simulate::simulate_command(&args)?,
        Command::Reproduce(args) => reproduce::reproduce_command(&args)?,
        Command::Check(args) => check::check_command(&args)?,
        Command::ExportGains(args) => export_gains::export_gains_command(&args)?,
        Command::Synthesize(args) => synthesize::synthesize_command(&args)?,
        Command::Tradeoff(args) => tradeoff::tradeoff_command(&args)?,
        Command::Models => {
            for m in fxt_generated::MODELS {
                println!(
                    "{:<24} {:>3} DOF  {}",
                    m.name,
                    m.dof,
                    m.coordinates.join(", ")
                );
            }
        }
        Command::Dynamics {
            model,
            q,
            qd,
            parametric,
            json,
        } => {
            let v = ModelHandle::resolve(&model)?.dispatch(DynamicsAt {
                name: &model,
                q: &q,
                qd: &qd,
                parametric,
            })?;
            if json {
                println!("{}", serde_json::to_string_pretty(&v)?);
            } else {
                print_dynamics(&v);
            }
        }
        Command::Bench {
            model,
            seconds,
            json,
        } => {
            if !(seconds.is_finite() && seconds > 0.0 && seconds <= 60.0) {
                return Err(err(format!("--seconds {seconds} must be in (0, 60]")));
            }
            let budget = Duration::from_secs_f64(seconds);
            let t = ModelHandle::resolve(&model)?.dispatch(TimeModel { budget });
            if json {
                let out = serde_json::json!({
                    "model": model,
                    "variant": "Specialized",
                    "ns_per_call": t,
                });
                println!("{}", serde_json::to_string_pretty(&out)?);
            } else {
                println!("model {model} (Specialized), ns per call:");
                for (k, v) in [
                    ("mass_matrix", t.mass_matrix),
                    ("coriolis_matrix", t.coriolis_matrix),
                    ("mass_and_coriolis (fused H+C)", t.mass_and_coriolis),
                    ("mass_and_bias (fused H, Cq̇+g)", t.mass_and_bias),
                    ("gravity_torque", t.gravity_torque),
                    ("inverse_dynamics", t.inverse_dynamics),
                    ("forward_dynamics", t.forward_dynamics),
                ] {
                    println!("  {k:<32} {v:>10.1}");
                }
            }
        }
    }
    Ok(())
}
