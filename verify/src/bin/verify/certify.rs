//! `verify certify` and `verify merge`: arguments and output.

use crate::check::{BoundArgs, ScenarioArgs};
use fxt_verify::certify::{self, CertifyRequest, Horizon, Shard, SweepRequest};
use fxt_verify::render::ProgressBar;
use fxt_verify::source::Source;
use std::path::PathBuf;

/// Arguments of `verify certify`.
#[derive(Clone, Debug, clap::Args)]
pub struct CertifyArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    #[command(flatten)]
    pub bounds: BoundArgs,
    /// Gain file (default: the paper's Table 2).
    #[arg(long)]
    pub gains: Option<PathBuf>,
    /// Number of runs in the whole sweep (default 64, or the count `--epsilon` needs).
    #[arg(long)]
    pub samples: Option<usize>,
    /// Confidence 1 - beta of the guarantee (Clopper-Pearson upper bound on the
    /// probability that a sampled run violates).
    #[arg(long, default_value_t = certify::CONFIDENCE, allow_negative_numbers = true)]
    pub confidence: f64,
    /// Run as many samples as zero violations need to certify a violation probability of
    /// at most this, at `--confidence`: ceil(ln beta / ln(1 - epsilon)) random draws plus
    /// the 3 fixed samples, which the bound does not count.
    #[arg(long, allow_negative_numbers = true)]
    pub epsilon: Option<f64>,
    /// For a set-up outside the proof (an observer other than FASMDOB, the as-printed
    /// observer surface), run the sweep as a report of kind `simulation_only` (no proof
    /// claims, `ok: false`, exit 1) instead of refusing it.
    #[arg(long)]
    pub allow_simulation_only: bool,
    /// Seed of the sample generator.
    #[arg(long, default_value_t = SweepRequest::default().seed)]
    pub seed: u64,
    /// Run only shard i of N (`--shard i/N`, 0-based); combine shards with `verify merge`.
    #[arg(long)]
    pub shard: Option<String>,
    /// Simulated time per run (s; the scenario's `duration`).
    #[arg(long)]
    pub duration: Option<f64>,
    /// RK4 step (s; the scenario's `simulation.dt`).
    #[arg(long)]
    pub dt: Option<f64>,
    /// Run length: `bound` (the largest settling bound plus max(1 s, a quarter of it)) or
    /// `scenario` (its `duration`).
    #[arg(long, value_enum, default_value_t = HorizonArg::Bound)]
    pub horizon: HorizonArg,
    /// RK4 step once every coordinate is in its observer and reaching regions (s; 0: the
    /// scenario's step throughout).
    #[arg(long, default_value_t = certify::SETTLED_DT)]
    pub settled_dt: f64,
    /// Certificate file (written atomically).
    #[arg(long, default_value = "certificate.json")]
    pub out: PathBuf,
    /// Print the certificate as JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
}

/// `--horizon`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum HorizonArg {
    /// The settling bound plus a checked window.
    Bound,
    /// The scenario's duration.
    Scenario,
}

/// The shipped Table 2 gain file (`--gains` by default).
pub fn table2_gains() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("gains/paper_table2.toml")
}

impl CertifyArgs {
    /// The certify request these flags describe.
    pub fn request(&self) -> Result<CertifyRequest, Box<dyn std::error::Error>> {
        let mut scenario = self.scenario.request()?;
        scenario.patch.duration = self.duration;
        scenario.patch.dt = self.dt;
        let sweep = SweepRequest {
            samples: self.samples,
            confidence: self.confidence,
            epsilon: self.epsilon,
            seed: self.seed,
            shard: match &self.shard {
                Some(s) => s.parse()?,
                None => Shard::WHOLE,
            },
            horizon: match self.horizon {
                HorizonArg::Bound => Horizon::Bound,
                HorizonArg::Scenario => Horizon::Scenario,
            },
            settled_dt: self.settled_dt,
            allow_simulation_only: self.allow_simulation_only,
        };
        Ok(CertifyRequest {
            scenario,
            gains: Source::File(self.gains.clone().unwrap_or_else(table2_gains)),
            check: self.bounds.options()?,
            sweep,
        })
    }
}

/// `verify certify`: `Ok(false)` when the certificate fails or is a simulation-only
/// report (its `ok` is false).
pub fn certify_command(a: &CertifyArgs) -> Result<bool, Box<dyn std::error::Error>> {
    let c = a.request()?.run(&ProgressBar::default())?;
    certify::write_atomic(&a.out, &c)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&c)?);
    } else {
        print!("{}", fxt_verify::render::certificate(&c));
        println!("  certificate written to {}", a.out.display());
    }
    Ok(c.ok)
}

/// Arguments of `verify merge`.
#[derive(Clone, Debug, clap::Args)]
pub struct MergeArgs {
    /// Shard certificates written by `verify certify --shard i/N`.
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
    /// Merged certificate file.
    #[arg(long, default_value = "certificate.json")]
    pub out: PathBuf,
    /// Print the certificate as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `verify merge`: `Ok(false)` when the merged certificate fails.
pub fn merge_command(a: &MergeArgs) -> Result<bool, Box<dyn std::error::Error>> {
    let c = certify::merge(&a.shards)?;
    certify::write_atomic(&a.out, &c)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&c)?);
    } else {
        print!("{}", fxt_verify::render::certificate(&c));
        println!("  merged certificate written to {}", a.out.display());
    }
    Ok(c.ok)
}
