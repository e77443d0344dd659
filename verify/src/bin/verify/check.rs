//! `verify check`: arguments and output.

use fxt_verify::bounds::ProofConstants;
use fxt_verify::check::{self, CheckOptions};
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

/// One value as a TOML number (it applies to every coordinate), several as an array.
fn toml_list(v: &[f64]) -> String {
    let parts: Vec<String> = v
        .iter()
        .map(|x| toml::Value::Float(*x).to_string())
        .collect();
    match parts.len() {
        1 => parts[0].clone(),
        _ => format!("[{}]", parts.join(", ")),
    }
}

impl ScenarioArgs {
    /// The scenario with the flags applied (flags win over `--set`, which wins over the file).
    pub fn scenario(&self) -> Result<(fxt_verify::scenario::Scenario, String), check::CheckError> {
        let mut sets = self.set.clone();
        if let Some(b) = self.budget {
            sets.push(format!("requirement.budget={}", toml::Value::Float(b)));
        }
        if let Some(a) = &self.accuracy {
            sets.push(format!("requirement.accuracy={}", toml_list(a)));
        }
        if let Some(t) = &self.torque_limit {
            if t.len() == 1 && t[0].trim() == "urdf" {
                sets.push("requirement.torque_limit=\"urdf\"".into());
            } else {
                let v: Result<Vec<f64>, _> = t.iter().map(|x| x.trim().parse::<f64>()).collect();
                let v = v.map_err(|_| {
                    check::CheckError::Option(format!(
                        "--torque-limit {}: expected numbers or `urdf`",
                        t.join(",")
                    ))
                })?;
                sets.push(format!("requirement.torque_limit={}", toml_list(&v)));
            }
        }
        check::scenario_for(self.model.as_deref(), self.scenario.as_deref(), &sets)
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
        let constants =
            ProofConstants::overridden(self.gamma0, self.rho_v, self.eta_s).map_err(|c| {
                check::CheckError::Option(format!(
                    "--{} {}: {}",
                    c.name.replace('_', "-"),
                    c.value,
                    c.requirement
                ))
            })?;
        Ok(CheckOptions {
            constants,
            t_bound: self.t_bound.clone(),
            t_rate_bound: self.t_rate_bound.clone(),
            t_jump_bound: self.t_jump_bound.clone(),
        })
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
    let o = a.bounds.options()?;
    let (sc, label) = a.scenario.scenario()?;
    let r = check::check_file(&sc, &label, &a.gains, &o)?;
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
