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
    /// The loop that flies: actuators, control rate, sensors, initial set.
    #[command(flatten)]
    pub flown: LoopArgs,
}

/// The flown loop's flags (shared by `simulate`, `check`, `certify` and `synthesize`).
#[derive(clap::Args, Clone, Debug, Default)]
pub struct LoopArgs {
    /// Actuator limit (N m or N) the plant applies as sat(tau): one value, one per
    /// coordinate, `urdf` for the model's <limit effort>, or `none`
    /// (`requirement.torque_limit`; default: the model's limits where all are stated).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub torque_limit: Option<Vec<String>>,
    /// Actuator rate limit (N m/s), sampled loop only (`requirement.torque_rate_limit`).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub torque_rate_limit: Option<Vec<f64>>,
    /// Control rate (Hz): zero-order hold at this rate (`simulation.mode = "sampled"`,
    /// `simulation.rate_hz`).
    #[arg(long, value_name = "HZ")]
    pub control_rate: Option<f64>,
    /// Encoder quantization step of q (rad or m): one value or one per coordinate
    /// (`sensors.quantization`).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "STEP"
    )]
    pub quantization: Option<Vec<f64>>,
    /// Standard deviation of the white noise on q (`sensors.noise_q`).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "SIGMA"
    )]
    pub noise_q: Option<Vec<f64>>,
    /// Standard deviation of the white noise on qd (`sensors.noise_qd`).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "SIGMA"
    )]
    pub noise_qd: Option<Vec<f64>>,
    /// Half-widths of the initial box on e(0): one value or one per coordinate
    /// (`initial_set.e_box`, replacing the joint ranges).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "E"
    )]
    pub initial_error: Option<Vec<f64>>,
    /// Half-widths of the initial box on qd(0) (`initial_set.qd_box`).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "R"
    )]
    pub initial_rate: Option<Vec<f64>>,
}

impl LoopArgs {
    /// These flags onto `patch`.
    pub fn fill(&self, patch: &mut ScenarioPatch) -> Result<(), RequestError> {
        patch.torque_limit = self
            .torque_limit
            .as_deref()
            .map(TorqueLimit::from_items)
            .transpose()
            .map_err(RequestError::Option)?;
        patch.torque_rate_limit = self.torque_rate_limit.clone();
        patch.control_rate = self.control_rate;
        patch.quantization = self.quantization.clone();
        patch.noise_q = self.noise_q.clone();
        patch.noise_qd = self.noise_qd.clone();
        patch.initial_error = self.initial_error.clone();
        patch.initial_rate = self.initial_rate.clone();
        Ok(())
    }
}

impl ScenarioArgs {
    /// The scenario request these flags describe (flags win over `--set`, which wins over
    /// the file).
    pub fn request(&self) -> Result<ScenarioRequest, RequestError> {
        let mut patch = ScenarioPatch {
            sets: self.set.clone(),
            budget: self.budget,
            accuracy: self.accuracy.clone(),
            ..ScenarioPatch::default()
        };
        self.flown.fill(&mut patch)?;
        Ok(ScenarioRequest {
            source: self.scenario.clone().map(Source::File),
            model: self.model.clone(),
            patch,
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
    pub t_max: Option<Vec<f64>>,
    /// Bound on the rate of T at the premise time scale (the gain file's
    /// [premise] time_scale, default 0.01 s) on t >= T_v + T_m (Assumption 2), likewise.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub t_rate_max: Option<Vec<f64>>,
    /// Bound on the jump of T within one cell of that time scale, likewise.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub t_jump: Option<Vec<f64>>,
}

impl BoundArgs {
    /// The [`CheckOptions`] these flags describe.
    pub fn options(&self) -> Result<CheckOptions, check::CheckError> {
        let premise = PremiseBounds {
            t_max: self.t_max.clone(),
            t_rate_max: self.t_rate_max.clone(),
            t_jump: self.t_jump.clone(),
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
