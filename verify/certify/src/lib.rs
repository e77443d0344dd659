//! `verify certify`: a gain set checked against every condition and its requirement
//! ([`fxt_proof::check`]), then confirmed by a sweep of closed-loop runs of the scenario
//! under sampled perturbations ([`sweep`]), ending in a certificate (JSON, written
//! atomically; [`certificate`]).
//!
//! A certificate is a scenario plus sampled perturbations, run through the same code as
//! `verify simulate` ([`fxt_sim::scenario::Experiment`]): initial states from the
//! requirement's initial set, the disturbance's amplitude and frequency factors and the
//! nominal factor from their ranges. Each run's probe measures the times the bounds are
//! about — the last entry of `|σ|` into the observer region, of `|s|` into the reaching
//! region, the last time `|e| > ε` — and the premise along the run (`sup|T|`, and
//! `sup|Ṫ|` on the window `t ≥ T_v + T_m`). The certificate passes when every constraint
//! and the requirement hold, no run stopped, the premise held on every run
//! (`assumptions_hold`), every measured time is within its bound, the steady mean `|e|` is
//! within the accuracy, and the torque within its limit.
//!
//! **What a certificate claims** ([`coverage`]): a set-up outside the paper's proof (an
//! observer other than FASMDOB, the as-printed observer surface) is refused
//! ([`CertifyError::OutsideProof`]) unless the request allows a `simulation_only` report
//! (`--allow-simulation-only`), which carries the measurements and no proof claim and whose
//! `ok` is false; the baseline laws are refused. The guarantee counts only the random
//! draws, not the fixed samples 0–2 ([`guarantee`]).
//!
//! Sample `k` comes from its own generator seeded by `(seed, k)`, so a sweep splits into
//! shards (`--shard i/N`, samples `k ≡ i mod N`) that [`merge`] recombines into the same
//! certificate as one run.

pub mod certificate;
pub mod coverage;
pub mod guarantee;
pub mod recheck;
pub mod request;
pub mod sweep;

pub use certificate::{
    assemble, saturation_end, Certificate, Identity, Judge, LoopRecord, Saturation,
};
pub use coverage::{select_proof, Coverage, Kind, Proof};
pub use guarantee::{clopper_pearson_upper, samples_for, Guarantee};
pub use recheck::IntegratorCheck;
pub use request::{Shard, SweepRequest, DEFAULT_SAMPLES};
pub use sweep::{
    horizon, is_random_draw, probe_config, run_sample, sample, Horizon, RunResult, Sample,
    SweepOptions, CONFIDENCE, DETERMINISTIC_SAMPLES, SETTLED_DT,
};

use fxt_control::GeneratedModel;
use fxt_proof::check::{self, CheckError, CheckOptions};
use fxt_sim::gains_file;
use fxt_sim::gains_file::GainFile;
use fxt_sim::model::{ModelHandle, ModelVisitor};
use fxt_sim::request::ScenarioRequest;
use fxt_sim::scenario::{Experiment, Scenario};
use fxt_sim::source::{Loaded, Source};
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Why certification could not run (a failing certificate is not an error).
#[derive(Debug, thiserror::Error)]
pub enum CertifyError {
    /// The check could not run.
    #[error(transparent)]
    Check(#[from] CheckError),
    /// A bad option.
    #[error("{0}")]
    Option(String),
    /// The set-up is outside the paper's proof and the request does not allow a
    /// simulation-only report ([`coverage`]).
    #[error("{scenario}: {reason}; the proof does not cover this set-up, so certify issues no certificate for it (--allow-simulation-only runs the sweep as a report of kind \"simulation_only\", without proof claims)")]
    OutsideProof {
        /// The scenario.
        scenario: String,
        /// Why the proof does not cover it.
        reason: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A shard file is not a certificate of the same sweep.
    #[error("{path}: not a certificate shard of this sweep: {message}")]
    Shard {
        /// The file.
        path: String,
        /// Why.
        message: String,
    },
}

impl From<fxt_sim::scenario::ScenarioError> for CertifyError {
    fn from(e: fxt_sim::scenario::ScenarioError) -> Self {
        Self::Check(e.into())
    }
}

/// SHA-256 (hex) of a file's bytes.
pub fn sha256_file(path: &Path) -> Result<String, CertifyError> {
    let bytes = std::fs::read(path).map_err(|source| CertifyError::Io {
        path: path.display().to_string(),
        source,
    })?;
    Ok(fxt_sim::source::sha256_hex(&bytes))
}

fn validate(o: &SweepOptions) -> Result<(), CertifyError> {
    if o.samples == 0 {
        return Err(CertifyError::Option("--samples must be at least 1".into()));
    }
    if o.shard.1 == 0 || o.shard.0 >= o.shard.1 {
        return Err(CertifyError::Option(format!(
            "--shard {}/{}: need 0 <= i < N",
            o.shard.0, o.shard.1
        )));
    }
    guarantee::validate(o.confidence, o.epsilon).map_err(CertifyError::Option)?;
    if let Some(e) = o.epsilon {
        let need = SweepRequest::samples_for_epsilon(e, o.confidence);
        if o.samples < need {
            return Err(CertifyError::Option(format!(
                "{} samples cannot certify epsilon {e} at confidence {}: zero violations need {} random draws, {need} samples with the {DETERMINISTIC_SAMPLES} fixed ones",
                o.samples,
                o.confidence,
                samples_for(e, o.confidence)
            )));
        }
    }
    Ok(())
}

/// What the proof covers of scenario `sc` (`label`), refusing what no report may be about:
/// the baseline laws (neither the bounds nor the gain file are about them), `[gains.*]`
/// overrides (a certificate is about one gain file), and a set-up outside the proof unless
/// `o` allows a simulation-only report.
fn coverage_of(sc: &Scenario, label: &str, o: &SweepOptions) -> Result<Coverage, CertifyError> {
    let bad = |field: &str, value: String, message: &str| {
        CertifyError::from(fxt_sim::scenario::ScenarioError::Invalid {
            file: label.into(),
            field: field.into(),
            value,
            message: message.into(),
        })
    };
    let c = &sc.controller;
    if coverage::is_baseline(sc) {
        return Err(bad(
            "controller.law",
            format!("{:?}", c.law),
            "certificates are about the paper's NFTSMC (law = \"nftsmc\"): neither its bounds nor the gain file describe the baselines (run them with verify simulate)",
        ));
    }
    let g = &sc.gains;
    if !(g.observer.is_empty() && g.surface.is_empty() && g.reaching.is_empty()) {
        return Err(bad(
            "gains",
            "[gains.*] overrides".into(),
            "a certificate is about one gain file: put every gain in it",
        ));
    }
    let cov = Coverage::of(sc);
    match &cov.outside_proof {
        Some(reason) if !o.allow_simulation_only => Err(CertifyError::OutsideProof {
            scenario: label.into(),
            reason: reason.clone(),
        }),
        _ => Ok(cov),
    }
}

/// A sweep set up: the experiment with the run length and settled step, the check report,
/// the probe and the judge.
struct Prepared<const N: usize> {
    experiment: Experiment<N>,
    report: check::CheckReport,
    probe: fxt_sim::sim::ProbeConfig,
    judge: Judge,
    duration: f64,
    coverage: Coverage,
}

/// Checks gain file `gains` (read once) on certificate scenario `sc` and sets the sweep
/// up: runs last [`sweep::horizon`], the steady window starts at the budget or the
/// settling bound, whichever is first.
fn prepare<G: GeneratedModel<N>, const N: usize>(
    sc: &Scenario,
    label: &str,
    gains: &Loaded<GainFile<N>>,
    o: &SweepOptions,
    co: &CheckOptions,
) -> Result<Prepared<N>, CertifyError> {
    let f = &gains.value;
    let mut sc = sc.clone();
    check::merge_requirement(&mut sc, f);
    let coverage = coverage_of(&sc, label, o)?;
    let mut experiment = Experiment::<N>::with_gains::<G>(&sc, label, &f.gains)?;
    let report = check::check_experiment::<G, N>(&experiment, &gains.label, f, co)?;
    let bound = report
        .chain
        .settling_bounds()
        .into_iter()
        .fold(0.0, f64::max);
    let steady_from = experiment.requirement.budget.unwrap_or(bound).min(bound);
    let duration = sweep::horizon(o.horizon, bound, sc.duration);
    experiment.config.duration = duration;
    experiment.config.settled_dt = o.settled_dt;
    let probe = probe_config(
        &experiment.requirement,
        &report.chain,
        &report.premise.bounds,
        steady_from,
        duration,
    );
    let judge = Judge::new(&report, coverage.kind);
    Ok(Prepared {
        experiment,
        report,
        probe,
        judge,
        duration,
        coverage,
    })
}

/// Checks gain file `gains` (read once) on scenario `sc` (`label`) for model `G` and
/// runs this shard's samples (in parallel, reporting to `observer`); a whole sweep (not a
/// shard) ends with the integrator check ([`recheck`]). The certificate hashes the bytes
/// that were parsed and run.
pub fn certify_model<G: GeneratedModel<N>, const N: usize>(
    sc: &Scenario,
    label: &str,
    gains: &Loaded<GainFile<N>>,
    o: &SweepOptions,
    co: &CheckOptions,
    observer: &dyn SweepObserver,
) -> Result<Certificate, CertifyError> {
    validate(o)?;
    let p = prepare::<G, N>(sc, label, gains, o, co)?;
    let indices: Vec<usize> = (0..o.samples)
        .filter(|k| k % o.shard.1 == o.shard.0)
        .collect();
    observer.started(indices.len(), G::NAME);
    let mut runs: Vec<RunResult> = indices
        .par_iter()
        .map(|&k| {
            let r = run_sample::<G, N>(&p.experiment, &sample(&p.experiment, o.seed, k), &p.probe);
            observer.run_done(p.judge.violates(&r));
            r
        })
        .collect();
    observer.finished();
    let integrator_check = (o.shard.1 == 1)
        .then(|| recheck::recheck::<G, N>(&p.experiment, &p.probe, o, &p.judge, &mut runs));
    // The scenario as stored: its gain file is the certificate's own `gains_file`.
    let mut stored = p.experiment.scenario.clone();
    stored.gains.file = None;
    let id = Identity {
        model: G::NAME,
        model_sha256: G::SOURCE_SHA256.into(),
        gains: &gains.label,
        gains_sha256: gains.sha256.clone(),
        scenario: label,
        scenario_toml: stored.to_toml(),
        check_options: co.clone(),
        flown_loop: LoopRecord::of(&p.experiment),
        coverage: p.coverage.clone(),
    };
    Ok(assemble(
        id,
        o,
        &p.report,
        p.duration,
        runs,
        integrator_check,
    ))
}

/// What a sweep reports while it runs. The library prints nothing; the `verify` binary
/// draws a progress bar from these calls. Runs finish in parallel, so the methods take
/// `&self` and must be thread-safe.
pub trait SweepObserver: Sync {
    /// The sweep of `runs` runs on `model` starts.
    fn started(&self, runs: usize, model: &str) {
        let _ = (runs, model);
    }
    /// One run finished; `violates`: the judge found it violating.
    fn run_done(&self, violates: bool) {
        let _ = violates;
    }
    /// The sweep's runs are done (the integrator check may follow).
    fn finished(&self) {}
}

/// A [`SweepObserver`] that ignores everything.
pub struct Silent;

impl SweepObserver for Silent {}

/// `verify certify`: a gain set checked on a scenario, then confirmed by a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct CertifyRequest {
    /// The scenario and its model.
    pub scenario: ScenarioRequest,
    /// The gain file.
    pub gains: Source,
    /// Proof constants and premise bounds.
    pub check: CheckOptions,
    /// The sweep.
    pub sweep: SweepRequest,
}

impl CertifyRequest {
    /// Resolves the request, reads the gain file once and runs the sweep, reporting to
    /// `observer`.
    pub fn run(&self, observer: &dyn SweepObserver) -> Result<Certificate, CertifyError> {
        let o = self.sweep.options()?;
        let r = self.scenario.resolve().map_err(CheckError::from)?;
        certify(
            &r.scenario,
            &r.label,
            &self.gains,
            &o,
            &self.check,
            observer,
        )
    }
}

/// Certifies gain file `gains` on scenario `sc` (`label`) for the model it names:
/// [`certify_model`] for that model, the gain file read once.
pub fn certify(
    sc: &Scenario,
    label: &str,
    gains: &Source,
    o: &SweepOptions,
    co: &CheckOptions,
    observer: &dyn SweepObserver,
) -> Result<Certificate, CertifyError> {
    let model = ModelHandle::resolve(&sc.model).map_err(CheckError::from)?;
    model.dispatch(CertifyOn {
        sc,
        label,
        gains,
        o,
        co,
        observer,
    })
}

struct CertifyOn<'a> {
    sc: &'a Scenario,
    label: &'a str,
    gains: &'a Source,
    o: &'a SweepOptions,
    co: &'a CheckOptions,
    observer: &'a dyn SweepObserver,
}

impl ModelVisitor for CertifyOn<'_> {
    type Output = Result<Certificate, CertifyError>;
    fn visit<G: GeneratedModel<N>, const N: usize>(self) -> Self::Output {
        let f = gains_file::load_source::<N>(self.gains, G::NAME).map_err(CheckError::from)?;
        certify_model::<G, N>(self.sc, self.label, &f, self.o, self.co, self.observer)
    }
}

/// Writes `value` as pretty JSON to `path` atomically (temporary file, then rename).
pub fn write_atomic(path: &Path, value: &impl Serialize) -> Result<(), CertifyError> {
    let io = |source| CertifyError::Io {
        path: path.display().to_string(),
        source,
    };
    let text = serde_json::to_string_pretty(value).expect("serialisable");
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(io)?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        path.file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default(),
        std::process::id()
    ));
    std::fs::write(&tmp, text + "\n").map_err(io)?;
    replace_with(&tmp, path).map_err(io)
}

/// Moves the finished file `tmp` to `dest`: by rename (atomic) onto a regular file or a
/// new path; into anything else (`/dev/null`, a FIFO) by writing its contents, because a
/// rename would replace that node with a regular file (as root, `--out /dev/null` turned
/// the null device into a file of JSON that later readers of `/dev/null` received).
pub fn replace_with(tmp: &Path, dest: &Path) -> std::io::Result<()> {
    match std::fs::metadata(dest) {
        Ok(m) if !m.is_file() => {
            let written = std::fs::read(tmp).and_then(|bytes| std::fs::write(dest, bytes));
            let _ = std::fs::remove_file(tmp);
            written
        }
        _ => std::fs::rename(tmp, dest),
    }
}

/// Recombines shard certificates (same model, gains, scenario and sweep apart from the
/// shard) into the certificate of the whole sweep; the check is re-run from the
/// scenario stored in the shards.
pub fn merge(paths: &[PathBuf]) -> Result<Certificate, CertifyError> {
    let mut shards = Vec::new();
    for p in paths {
        let text = std::fs::read_to_string(p).map_err(|source| CertifyError::Io {
            path: p.display().to_string(),
            source,
        })?;
        let c: Certificate = serde_json::from_str(&text).map_err(|e| CertifyError::Shard {
            path: p.display().to_string(),
            message: e.to_string(),
        })?;
        shards.push((p, c));
    }
    let Some((_, first)) = shards.first() else {
        return Err(CertifyError::Option(
            "merge needs at least one shard".into(),
        ));
    };
    let whole = |c: &Certificate| SweepOptions {
        shard: (0, 1),
        ..c.sweep.clone()
    };
    let sweep = whole(first);
    for (p, c) in &shards {
        if c.model_sha256 != first.model_sha256
            || c.gains_sha256 != first.gains_sha256
            || c.scenario_toml != first.scenario_toml
            || whole(c) != sweep
            || c.check_options != first.check_options
        {
            return Err(CertifyError::Shard {
                path: p.display().to_string(),
                message:
                    "model, gains, scenario, sweep or check settings differ from the first shard"
                        .into(),
            });
        }
    }
    let mut seen = std::collections::BTreeSet::new();
    let mut runs = Vec::new();
    for (_, c) in &shards {
        for r in &c.runs {
            if seen.insert(r.sample.index) {
                runs.push(r.clone());
            }
        }
    }
    if runs.len() != sweep.samples {
        return Err(CertifyError::Option(format!(
            "the shards hold {} of the sweep's {} samples",
            runs.len(),
            sweep.samples
        )));
    }
    let gains = Source::File(PathBuf::from(&first.gains_file));
    let sc = Scenario::from_toml_str(&first.scenario_toml, &first.scenario)?;
    let model = ModelHandle::resolve(&sc.model).map_err(CheckError::from)?;
    runs.sort_by_key(|r| r.sample.index);
    model.dispatch(MergeOn {
        first,
        sc: &sc,
        gains: &gains,
        sweep: &sweep,
        runs,
    })
}

struct MergeOn<'a> {
    first: &'a Certificate,
    sc: &'a Scenario,
    gains: &'a Source,
    sweep: &'a SweepOptions,
    runs: Vec<RunResult>,
}

impl ModelVisitor for MergeOn<'_> {
    type Output = Result<Certificate, CertifyError>;
    fn visit<G: GeneratedModel<N>, const N: usize>(mut self) -> Self::Output {
        let first = self.first;
        let f = gains_file::load_source::<N>(self.gains, G::NAME).map_err(CheckError::from)?;
        if f.sha256 != first.gains_sha256 {
            return Err(CertifyError::Shard {
                path: first.gains_file.clone(),
                message: "the gain file changed since the shards were computed".into(),
            });
        }
        let p = prepare::<G, N>(
            self.sc,
            &first.scenario,
            &f,
            self.sweep,
            &first.check_options,
        )?;
        let check = recheck::recheck::<G, N>(
            &p.experiment,
            &p.probe,
            self.sweep,
            &p.judge,
            &mut self.runs,
        );
        let id = Identity {
            model: &first.model,
            model_sha256: first.model_sha256.clone(),
            gains: &first.gains_file,
            gains_sha256: f.sha256.clone(),
            scenario: &first.scenario,
            scenario_toml: first.scenario_toml.clone(),
            check_options: first.check_options.clone(),
            flown_loop: LoopRecord::of(&p.experiment),
            coverage: p.coverage.clone(),
        };
        Ok(assemble(
            id,
            self.sweep,
            &p.report,
            p.duration,
            self.runs,
            Some(check),
        ))
    }
}
