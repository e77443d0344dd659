//! `verify certify` and `verify merge`: arguments and output.

use crate::check::{BoundArgs, ScenarioArgs};
use fxt_verify::certify::{self, CertifyError, SweepOptions};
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
    #[arg(long, conflicts_with = "epsilon")]
    pub samples: Option<usize>,
    /// Confidence 1 - beta of the guarantee (Clopper-Pearson upper bound on the
    /// probability that a sampled run violates).
    #[arg(long, default_value_t = certify::CONFIDENCE, allow_negative_numbers = true)]
    pub confidence: f64,
    /// Run as many samples as zero violations need to certify a violation probability of
    /// at most this, at `--confidence` (ceil(ln beta / ln(1 - epsilon))).
    #[arg(long, allow_negative_numbers = true)]
    pub epsilon: Option<f64>,
    /// Seed of the sample generator.
    #[arg(long, default_value_t = 1)]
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

/// `--samples` without `--epsilon`.
pub const DEFAULT_SAMPLES: usize = 64;

/// The shipped Table 2 gain file.
pub fn table2_gains() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("gains/paper_table2.toml")
}

fn parse_shard(s: &str) -> Result<(usize, usize), CertifyError> {
    let bad = || CertifyError::Option(format!("--shard {s:?}: expected i/N with 0 <= i < N"));
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

impl CertifyArgs {
    /// The sweep settings.
    pub fn sweep(&self) -> Result<SweepOptions, CertifyError> {
        if !(self.settled_dt.is_finite() && self.settled_dt >= 0.0) {
            return Err(CertifyError::Option(format!(
                "--settled-dt {} must be finite and >= 0",
                self.settled_dt
            )));
        }
        certify::guarantee::validate(self.confidence, self.epsilon)
            .map_err(CertifyError::Option)?;
        let samples = match (self.samples, self.epsilon) {
            (Some(n), _) => n,
            (None, Some(e)) => certify::samples_for(e, self.confidence),
            (None, None) => DEFAULT_SAMPLES,
        };
        Ok(SweepOptions {
            samples,
            confidence: self.confidence,
            epsilon: self.epsilon,
            seed: self.seed,
            shard: self
                .shard
                .as_deref()
                .map(parse_shard)
                .transpose()?
                .unwrap_or((0, 1)),
            horizon: match self.horizon {
                HorizonArg::Bound => certify::Horizon::Bound,
                HorizonArg::Scenario => certify::Horizon::Scenario,
            },
            settled_dt: (self.settled_dt > 0.0).then_some(self.settled_dt),
        })
    }

    /// The scenario flags with `--duration` and `--dt` added as overrides.
    pub fn scenario_args(&self) -> ScenarioArgs {
        let mut s = self.scenario.clone();
        if let Some(d) = self.duration {
            s.set.push(format!("duration={}", toml::Value::Float(d)));
        }
        if let Some(dt) = self.dt {
            s.set
                .push(format!("simulation.dt={}", toml::Value::Float(dt)));
        }
        s
    }
}

/// `verify certify`: `Ok(false)` when the certificate fails.
pub fn certify_command(a: &CertifyArgs) -> Result<bool, Box<dyn std::error::Error>> {
    let o = a.sweep()?;
    let co = a.bounds.options()?;
    let (sc, label) = a.scenario_args().scenario()?;
    let gains = a.gains.clone().unwrap_or_else(table2_gains);
    let c = certify::certify(
        &sc,
        &label,
        &gains,
        &o,
        &co,
        &fxt_verify::render::ProgressBar::default(),
    )?;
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
