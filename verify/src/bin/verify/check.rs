//! `verify check`: arguments and output.

use fxt_verify::check::{self, CheckOptions, CheckRequest, PremiseBounds};
use fxt_verify::request::{RequestError, ScenarioPatch, ScenarioRequest, TorqueLimit};
use fxt_verify::source::Source;
use std::path::PathBuf;

/// Where a command's scenario comes from, and its requirement flags (shared by `check`,
/// `certify` and `synthesize`).
#[derive(clap::Args, Clone, Debug, Default)]
pub struct ScenarioArgs {
    /// Model name (see `verify models`; default: the scenario file's `model`, else
    /// paper_robot).
    #[arg(long)]
    pub model: Option<String>,
    /// Scenario file (TOML, as for `verify simulate`); default: the model's default scenario.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Override a scenario field: `--set requirement.budget=3` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Settling budget T (s): |e| <= accuracy from T on (`requirement.budget`).
    #[arg(long)]
    pub budget: Option<f64>,
    /// Accuracy target (rad or m): one value or one per coordinate (`requirement.accuracy`).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub accuracy: Option<Vec<f64>>,
    /// Torque limit (N m or N): one value, one per coordinate, or `urdf` for the URDF's
    /// <limit effort> (`requirement.torque_limit`).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub torque_limit: Option<Vec<String>>,
}

impl ScenarioArgs {
    /// The scenario request these flags describe (flags win over `--set`, which wins over
    /// the file).
    pub fn request(&self) -> Result<ScenarioRequest, RequestError> {
        let torque_limit = self
            .torque_limit
            .as_deref()
            .map(TorqueLimit::from_items)
            .transpose()
            .map_err(RequestError::Option)?;
        Ok(ScenarioRequest {
            source: self.scenario.clone().map(Source::File),
            model: self.model.clone(),
            patch: ScenarioPatch {
                sets: self.set.clone(),
                budget: self.budget,
                accuracy: self.accuracy.clone(),
                torque_limit,
                ..ScenarioPatch::default()
            },
            ..ScenarioRequest::default()
        })
    }
}

/// Proof constants and premise flags (shared by `check` and `certify`).
#[derive(clap::Args, Clone, Debug, Default)]
pub struct BoundArgs {
    /// gamma0 of (27)-(29), in (0, 1) (default: the gain file's [constants], else 0.5).
    #[arg(long)]
    pub gamma0: Option<f64>,
    /// rho_v of (A12)-(A14), in (0, 1).
    #[arg(long)]
    pub rho_v: Option<f64>,
    /// eta_s of (42)-(43), in (0, 1).
    #[arg(long)]
    pub eta_s: Option<f64>,
    /// Bound on |T| (Assumption 1): one value or one per coordinate (default: the gain
    /// file's [premise], else estimated).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub t_bound: Option<Vec<f64>>,
    /// Bound on the rate of T at the 10 ms time scale on t >= T_v + T_m (Assumption 2),
    /// likewise.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub t_rate_bound: Option<Vec<f64>>,
    /// Bound on the jump of T within one 10 ms cell, likewise.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub t_jump_bound: Option<Vec<f64>>,
}

impl BoundArgs {
    /// The [`CheckOptions`] these flags describe.
    pub fn options(&self) -> Result<CheckOptions, check::CheckError> {
        let premise = PremiseBounds {
            t_bound: self.t_bound.clone(),
            t_rate_bound: self.t_rate_bound.clone(),
            t_jump_bound: self.t_jump_bound.clone(),
        };
        CheckOptions::new(self.gamma0, self.rho_v, self.eta_s, premise)
    }
}

/// Arguments of `verify check`.
#[derive(clap::Args, Clone, Debug)]
pub struct CheckArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    #[command(flatten)]
    pub bounds: BoundArgs,
    /// Gain file (TOML, e.g. verify/gains/paper_table2.toml).
    #[arg(long)]
    pub gains: PathBuf,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `verify check`: prints the report (text or JSON); an error if it is not ok.
pub fn check_command(a: &CheckArgs) -> Result<(), Box<dyn std::error::Error>> {
    let request = CheckRequest {
        scenario: a.scenario.request()?,
        gains: Source::File(a.gains.clone()),
        options: a.bounds.options()?,
    };
    let r = request.run()?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        print!("{}", fxt_verify::render::check_report(&r));
    }
    if r.ok {
        Ok(())
    } else {
        Err(crate::verdict(format!(
            "not ok: {} failure(s) (listed above)",
            r.failures.len()
        )))
    }
}
