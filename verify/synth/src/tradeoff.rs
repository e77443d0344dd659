//! `verify tradeoff`: what settling time the actuators buy.
//!
//! For each point of a grid — a torque limit applied to every coordinate, optionally times a
//! control rate — [`TradeoffRequest::run`] searches the **least budget** `B` for which
//! [`SynthRequest::run`] finds gains *and* their certificate passes, and reports what that
//! certificate measured (a [`TradeoffRow`]).
//!
//! **The search** ([`least_budget`]) first tries the upper end `budget_max`: if no gain set
//! certifies there, the point is reported as not certified with the synthesis's own reason.
//! Otherwise it bisects geometrically on `[floor, budget_max]` until the least certified
//! budget is within the relative `tolerance` of a budget that failed (`failed_below`), or
//! of the floor. The floor is the requirement's `minimum_time` (the least time the actuators
//! allow to move through the initial set, a lower estimate) where the scenario states a
//! torque limit, and never below `budget_max / 64` ([`FLOOR_RATIO`]). The bisection assumes
//! that a budget that certifies stays certifiable when it grows; the synthesis is not
//! guaranteed monotone, so every trial is listed in the row (`trials`) and `failed_below`
//! names the failing budget the result is bracketed by.
//!
//! **The columns.** `settling_bound` is the proven settling bound of the certified gains
//! (the largest over coordinates of the accuracy chain's bound). With saturation the
//! certificate applies that chain from each run's last saturation instant (`proof =
//! after_saturation`), so `certified_settle_by = saturation_end + settling_bound`, with
//! `saturation_end` the latest end of saturation over the runs (0 when no run saturated).
//! `measured_settling` is the latest time `|e| > ε` over the runs, from `t = 0`.

use crate::{SynthError, SynthRequest};
use fxt_certify::{self as certify, Certificate};
use fxt_control::GeneratedModel;
use fxt_proof::check::CheckError;
use fxt_sim::model::ModelVisitor;
use fxt_sim::request::{ResolvedScenario, TorqueLimit};
use fxt_sim::scenario::{Experiment, ModeKind};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The default relative tolerance of the budget search.
pub const DEFAULT_TOLERANCE: f64 = 0.1;

/// The search never goes below `budget_max / FLOOR_RATIO`.
pub const FLOOR_RATIO: f64 = 64.0;

/// `verify tradeoff`: the least certified budget per torque limit (and control rate).
#[derive(Clone, Debug, PartialEq)]
pub struct TradeoffRequest {
    /// The base request: scenario (model, accuracy, loop, initial set) and synthesis
    /// options. Its budget, torque limit and control rate are replaced per trial.
    pub synth: SynthRequest,
    /// Torque limits (N·m or N), each applied to every coordinate.
    pub torque_limits: Vec<f64>,
    /// Control rates (Hz), a second axis; empty: the scenario's own loop.
    pub control_rates: Vec<f64>,
    /// The upper end of the budget search (s).
    pub budget_max: f64,
    /// Relative tolerance of the search: it stops when the least certified budget is within
    /// `1 + tolerance` of a failed budget (or of the floor).
    pub tolerance: f64,
    /// Where each point's gain file and certificate are written.
    pub out_dir: PathBuf,
}

/// Why a trade-off could not run.
#[derive(Debug, thiserror::Error)]
pub enum TradeoffError {
    /// A bad value of a setting, named by its flag.
    #[error("--{flag} {value}: {reason}")]
    Option {
        /// The flag (without `--`).
        flag: &'static str,
        /// The value given.
        value: String,
        /// What is allowed.
        reason: String,
    },
    /// A synthesis could not start (bad scenario, model, options).
    #[error(transparent)]
    Synth(#[from] SynthError),
    /// A file could not be written or read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        source: std::io::Error,
    },
    /// A point's certificate file does not parse.
    #[error("{path}: not a certificate: {source}")]
    Certificate {
        /// The file.
        path: String,
        /// The error.
        source: serde_json::Error,
    },
}

fn bad(flag: &'static str, value: impl std::fmt::Display, reason: &str) -> TradeoffError {
    TradeoffError::Option {
        flag,
        value: value.to_string(),
        reason: reason.into(),
    }
}

fn check_positive(flag: &'static str, values: &[f64], empty_ok: bool) -> Result<(), TradeoffError> {
    if values.is_empty() && !empty_ok {
        return Err(bad(flag, "(empty)", "give at least one value"));
    }
    match values.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        Some(v) => Err(bad(flag, v, "every value must be finite and > 0")),
        None => Ok(()),
    }
}

impl TradeoffRequest {
    /// Checks the settings: limits and rates finite and positive, at least one limit, a
    /// finite positive upper budget, a tolerance in `(0, 1]`, certificates on.
    pub fn validate(&self) -> Result<(), TradeoffError> {
        check_positive("torque-limits", &self.torque_limits, false)?;
        check_positive("control-rates", &self.control_rates, true)?;
        check_positive("budget", &[self.budget_max], false)?;
        if !(self.tolerance > 0.0 && self.tolerance <= 1.0) {
            return Err(bad("tolerance", self.tolerance, "must be in (0, 1]"));
        }
        if self.synth.options.samples == 0 {
            return Err(bad(
                "samples",
                0,
                "the trade-off needs certificates (at least one run)",
            ));
        }
        Ok(())
    }

    /// The grid: every torque limit with every control rate (`None`: the scenario's own).
    pub fn points(&self) -> Vec<Point> {
        let rates: Vec<Option<f64>> = if self.control_rates.is_empty() {
            vec![None]
        } else {
            self.control_rates.iter().map(|r| Some(*r)).collect()
        };
        rates
            .iter()
            .flat_map(|rate| {
                self.torque_limits.iter().map(move |&torque_limit| Point {
                    torque_limit,
                    control_rate: *rate,
                })
            })
            .collect()
    }

    /// Runs every point; `log` receives one line per synthesis tried.
    pub fn run(
        &self,
        observer: &dyn certify::SweepObserver,
        log: &dyn Fn(&str),
    ) -> Result<TradeoffReport, TradeoffError> {
        self.validate()?;
        let started = std::time::Instant::now();
        let model = resolve(&self.synth)?.model.name().to_string();
        std::fs::create_dir_all(&self.out_dir).map_err(|source| TradeoffError::Io {
            path: self.out_dir.display().to_string(),
            source,
        })?;
        let rows = self
            .points()
            .iter()
            .map(|p| self.run_point(p, observer, log))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(TradeoffReport {
            model,
            budget_max: self.budget_max,
            tolerance: self.tolerance,
            samples: self.synth.options.samples,
            grid_search: self.synth.options.search_exponents,
            rows,
            seconds: started.elapsed().as_secs_f64(),
        })
    }

    /// The base request for point `p` at budget `budget`, writing to `out`.
    fn request_at(&self, p: &Point, budget: f64, out: &Path) -> SynthRequest {
        let mut q = self.synth.clone();
        q.scenario.patch.budget = Some(budget);
        q.scenario.patch.torque_limit = Some(TorqueLimit::Values(vec![p.torque_limit]));
        if p.control_rate.is_some() {
            q.scenario.patch.control_rate = p.control_rate;
        }
        q.out = Some(out.to_path_buf());
        q
    }

    /// The point's row: the budget search, then its certificate read back.
    fn run_point(
        &self,
        p: &Point,
        observer: &dyn certify::SweepObserver,
        log: &dyn Fn(&str),
    ) -> Result<TradeoffRow, TradeoffError> {
        let started = std::time::Instant::now();
        let out = self.out_dir.join(format!("{}.toml", p.stem()));
        let resolved = resolve(&self.request_at(p, self.budget_max, &out))?;
        let control_rate = control_rate_of(&resolved);
        let minimum_time = resolved.model.dispatch(MinimumTime { r: &resolved })?;
        let floor = (self.budget_max / FLOOR_RATIO).max(minimum_time.unwrap_or(0.0));
        let mut row = TradeoffRow::new(p, control_rate, minimum_time, floor);
        if floor >= self.budget_max {
            row.reason = Some(format!(
                "--budget {}: below the least time the actuators allow, {floor:.4} s \
                 (requirement.minimum_time)",
                self.budget_max
            ));
            row.seconds = started.elapsed().as_secs_f64();
            return Ok(row);
        }
        let mut synthesis_seconds = 0.0;
        let search = least_budget(floor, self.budget_max, self.tolerance, |b| {
            let v = self.request_at(p, b, &out).run(observer)?;
            synthesis_seconds += v["synthesis"]["seconds"].as_f64().unwrap_or(0.0);
            let trial = outcome(v);
            log(&format!(
                "  limit {} at budget {b:.4} s: {}",
                p.label(),
                match &trial {
                    Outcome::Certified(_) => "certified".to_string(),
                    Outcome::Failed(r) => format!("not certified ({r})"),
                }
            ));
            Ok::<_, TradeoffError>(trial)
        })?;
        let _ = std::fs::remove_file(out.with_extension("candidate.toml"));
        row.trials = search.trials.clone();
        row.syntheses = search.trials.len();
        row.synthesis_seconds = synthesis_seconds;
        row.failed_below = search.failed_below;
        match search.least {
            Some((budget, v)) => row.fill_certified(budget, &v, &out)?,
            None => row.reason = search.reason,
        }
        row.seconds = started.elapsed().as_secs_f64();
        Ok(row)
    }
}

/// The control rate of a sampled loop (Hz), `None` for the continuous-time ideal.
fn control_rate_of(r: &ResolvedScenario) -> Option<f64> {
    let s = &r.scenario.simulation;
    (s.mode == ModeKind::Sampled).then_some(s.rate_hz)
}

fn resolve(q: &SynthRequest) -> Result<ResolvedScenario, TradeoffError> {
    let r = q.scenario.resolve().map_err(CheckError::from);
    Ok(r.map_err(SynthError::from)?)
}

/// `requirement.minimum_time` of a resolved scenario, the largest over coordinates.
struct MinimumTime<'a> {
    r: &'a ResolvedScenario,
}

impl ModelVisitor for MinimumTime<'_> {
    type Output = Result<Option<f64>, SynthError>;
    fn visit<G: GeneratedModel<N>, const N: usize>(self) -> Self::Output {
        let x =
            Experiment::<N>::new::<G>(&self.r.scenario, &self.r.label).map_err(CheckError::from)?;
        Ok(x.requirement
            .minimum_time
            .map(|t| t.into_iter().fold(0.0, f64::max)))
    }
}

/// One point of the grid.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Point {
    /// The torque limit of every coordinate (N·m or N).
    pub torque_limit: f64,
    /// The control rate (Hz), `None`: the scenario's own loop.
    pub control_rate: Option<f64>,
}

impl Point {
    /// The file stem of the point's gain file: `limit_500`, `limit_0p5_rate_1000hz`.
    pub fn stem(&self) -> String {
        let clean = |v: f64| format!("{v}").replace('.', "p").replace('-', "m");
        match self.control_rate {
            Some(r) => format!("limit_{}_rate_{}hz", clean(self.torque_limit), clean(r)),
            None => format!("limit_{}", clean(self.torque_limit)),
        }
    }

    fn label(&self) -> String {
        match self.control_rate {
            Some(r) => format!("{} at {r} Hz", self.torque_limit),
            None => format!("{}", self.torque_limit),
        }
    }
}

/// The outcome of one trial of the budget search.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome<T> {
    /// A gain set certified; the synthesis's report.
    Certified(T),
    /// None did; why.
    Failed(String),
}

/// One budget tried, and whether it certified.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrialRecord {
    /// The budget (s).
    pub budget: f64,
    /// Whether gains certified at it.
    pub certified: bool,
}

/// The result of [`least_budget`].
#[derive(Clone, Debug, PartialEq)]
pub struct Search<T> {
    /// The least budget that certified, and its trial's result.
    pub least: Option<(f64, T)>,
    /// The largest failing budget below it (`None`: the search reached its floor).
    pub failed_below: Option<f64>,
    /// Why the upper end failed, when it did.
    pub reason: Option<String>,
    /// Every trial, in order.
    pub trials: Vec<TrialRecord>,
}

/// The least budget in `[floor, hi]` for which `trial` certifies (module docs): `hi` is
/// tried first; then geometric bisection until the least certified budget is within
/// `1 + tolerance` of a failed budget or of `floor`.
pub fn least_budget<T, E>(
    floor: f64,
    hi: f64,
    tolerance: f64,
    mut trial: impl FnMut(f64) -> Result<Outcome<T>, E>,
) -> Result<Search<T>, E> {
    let mut trials = vec![];
    fn record<T>(b: f64, o: Outcome<T>, trials: &mut Vec<TrialRecord>) -> Outcome<T> {
        let certified = matches!(o, Outcome::Certified(_));
        trials.push(TrialRecord {
            budget: b,
            certified,
        });
        o
    }
    let first = trial(hi)?;
    let mut best = match record(hi, first, &mut trials) {
        Outcome::Certified(t) => (hi, t),
        Outcome::Failed(reason) => {
            return Ok(Search {
                least: None,
                failed_below: None,
                reason: Some(reason),
                trials,
            })
        }
    };
    let (mut lo, mut failed_below) = (floor, None);
    while best.0 > lo * (1.0 + tolerance) {
        let mid = (lo * best.0).sqrt();
        let o = trial(mid)?;
        match record(mid, o, &mut trials) {
            Outcome::Certified(t) => best = (mid, t),
            Outcome::Failed(_) => (lo, failed_below) = (mid, Some(mid)),
        }
    }
    Ok(Search {
        least: Some(best),
        failed_below,
        reason: None,
        trials,
    })
}

/// A synthesis report as a trial outcome: certified when `ok`, else the failure it states.
fn outcome(v: serde_json::Value) -> Outcome<serde_json::Value> {
    if v["ok"] == true {
        return Outcome::Certified(v);
    }
    let s = &v["synthesis"];
    if let Some(b) = s["closest_budget"].as_f64() {
        return Outcome::Failed(format!(
            "the program cannot meet the budget at this accuracy; closest budget met {b:.4} s"
        ));
    }
    let last = s["rounds"].as_array().and_then(|r| r.last());
    let failures: Vec<&str> = last
        .and_then(|r| r["certificate_failures"].as_array())
        .map(|f| f.iter().filter_map(|x| x.as_str()).take(2).collect())
        .unwrap_or_default();
    match failures.is_empty() {
        true => Outcome::Failed("no round's certificate passed".into()),
        false => Outcome::Failed(format!("certificate: {}", failures.join("; "))),
    }
}

/// One point's result.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TradeoffRow {
    /// The torque limit of every coordinate (N·m or N).
    pub torque_limit: f64,
    /// The control rate that ran (Hz); `None`: the continuous-time ideal loop.
    pub control_rate: Option<f64>,
    /// Whether some budget up to the upper end certified.
    pub certified: bool,
    /// Why not, when not certified.
    pub reason: Option<String>,
    /// The least certified budget found (s).
    pub least_budget: Option<f64>,
    /// The largest failing budget below it (s); `None`: the search reached `search_floor`.
    pub failed_below: Option<f64>,
    /// The lower end of the search (s).
    pub search_floor: f64,
    /// The requirement's least time the actuators allow (s), if a limit applies.
    pub minimum_time: Option<f64>,
    /// The proven settling bound of the certified gains, largest over coordinates (s).
    pub settling_bound: Option<f64>,
    /// The latest end of saturation over the runs (s; 0: no run saturated).
    pub saturation_end: Option<f64>,
    /// `saturation_end + settling_bound` (s): the certified time to the accuracy target.
    pub certified_settle_by: Option<f64>,
    /// The latest time `|e| > ε` over the runs and coordinates, from `t = 0` (s).
    pub measured_settling: Option<f64>,
    /// The peak commanded `|τᵢ|` over the runs, per coordinate.
    pub peak_torque: Option<Vec<f64>>,
    /// The fraction of runs in which some coordinate saturated.
    pub saturated_fraction: Option<f64>,
    /// The certificate's proof: `unsaturated` or `after_saturation`.
    pub proof: Option<String>,
    /// The certificate's runs.
    pub runs: Option<usize>,
    /// Its random draws (the `N` of its guarantee).
    pub random_draws: Option<usize>,
    /// Its Clopper–Pearson bound on the violation probability.
    pub violation_probability_bound: Option<f64>,
    /// The certified gain file.
    pub gains_file: Option<String>,
    /// Every budget tried.
    pub trials: Vec<TrialRecord>,
    /// Syntheses run.
    pub syntheses: usize,
    /// Their total time (s).
    pub synthesis_seconds: f64,
    /// Wall time of the point (s).
    pub seconds: f64,
}

impl TradeoffRow {
    fn new(p: &Point, control_rate: Option<f64>, minimum_time: Option<f64>, floor: f64) -> Self {
        Self {
            torque_limit: p.torque_limit,
            control_rate,
            minimum_time,
            search_floor: floor,
            ..Self::default()
        }
    }

    /// The certified point's columns from its synthesis report `v` and the certificate
    /// written next to gain file `out`.
    fn fill_certified(
        &mut self,
        budget: f64,
        v: &serde_json::Value,
        out: &Path,
    ) -> Result<(), TradeoffError> {
        let cert = read_certificate(&out.with_extension("certificate.json"))?;
        let bound = v["synthesis"]["coordinates"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|c| c["solved"]["settling"].as_f64())
            .fold(0.0, f64::max);
        let max = |x: &[f64]| x.iter().cloned().fold(0.0, f64::max);
        let sat_end = max(&cert.saturation.latest_last_saturation);
        self.certified = true;
        self.least_budget = Some(budget);
        self.settling_bound = Some(bound);
        self.saturation_end = Some(sat_end);
        self.certified_settle_by = Some(sat_end + bound);
        self.measured_settling = Some(max(&cert.measured.settled_by));
        self.peak_torque = Some(cert.measured.max_abs_torque.clone());
        self.saturated_fraction =
            Some(cert.saturation.saturated_runs as f64 / cert.runs.len().max(1) as f64);
        self.proof = serde_json::to_value(cert.proof)
            .ok()
            .and_then(|p| p.as_str().map(String::from));
        self.runs = Some(cert.guarantee.samples);
        self.random_draws = Some(cert.guarantee.random_draws);
        self.violation_probability_bound = Some(cert.guarantee.violation_probability_bound);
        self.gains_file = Some(out.display().to_string());
        Ok(())
    }
}

fn read_certificate(path: &Path) -> Result<Certificate, TradeoffError> {
    let text = std::fs::read_to_string(path).map_err(|source| TradeoffError::Io {
        path: path.display().to_string(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|source| TradeoffError::Certificate {
        path: path.display().to_string(),
        source,
    })
}

/// The outcome of `verify tradeoff`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TradeoffReport {
    /// The model.
    pub model: String,
    /// The upper end of the budget search (s).
    pub budget_max: f64,
    /// The search's relative tolerance.
    pub tolerance: f64,
    /// Certificate runs per synthesis.
    pub samples: usize,
    /// Whether the syntheses searched exponents and proof constants.
    pub grid_search: bool,
    /// One row per point.
    pub rows: Vec<TradeoffRow>,
    /// Wall time (s).
    pub seconds: f64,
}

impl TradeoffReport {
    /// Whether some point certified.
    pub fn any_certified(&self) -> bool {
        self.rows.iter().any(|r| r.certified)
    }

    /// The rows as CSV, one line per point (empty cells where a value does not apply;
    /// the peak torque one column per coordinate).
    pub fn to_csv(&self) -> String {
        let n = self
            .rows
            .iter()
            .filter_map(|r| r.peak_torque.as_ref().map(Vec::len))
            .max()
            .unwrap_or(0);
        let mut head: Vec<String> = CSV_COLUMNS.iter().map(|c| c.to_string()).collect();
        head.extend((0..n).map(|i| format!("peak_torque_{i}")));
        let mut s = head.join(",") + "\n";
        for r in &self.rows {
            let mut cells = csv_cells(r);
            let peaks = r.peak_torque.clone().unwrap_or_default();
            cells.extend((0..n).map(|i| opt(peaks.get(i).copied())));
            s += &(cells.join(",") + "\n");
        }
        s
    }
}

/// The CSV columns before the per-coordinate peak torques.
pub const CSV_COLUMNS: [&str; 16] = [
    "torque_limit",
    "control_rate",
    "certified",
    "least_budget",
    "failed_below",
    "search_floor",
    "minimum_time",
    "settling_bound",
    "saturation_end",
    "certified_settle_by",
    "measured_settling",
    "saturated_fraction",
    "proof",
    "runs",
    "random_draws",
    "syntheses",
];

fn opt(v: Option<f64>) -> String {
    v.map(|v| format!("{v}")).unwrap_or_default()
}

fn csv_cells(r: &TradeoffRow) -> Vec<String> {
    let count = |v: Option<usize>| v.map(|v| v.to_string()).unwrap_or_default();
    vec![
        format!("{}", r.torque_limit),
        opt(r.control_rate),
        r.certified.to_string(),
        opt(r.least_budget),
        opt(r.failed_below),
        format!("{}", r.search_floor),
        opt(r.minimum_time),
        opt(r.settling_bound),
        opt(r.saturation_end),
        opt(r.certified_settle_by),
        opt(r.measured_settling),
        opt(r.saturated_fraction),
        r.proof.clone().unwrap_or_default(),
        count(r.runs),
        count(r.random_draws),
        r.syntheses.to_string(),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fake synthesis that certifies from `threshold` on.
    fn from(threshold: f64) -> impl FnMut(f64) -> Result<Outcome<f64>, ()> {
        move |b| {
            Ok(if b >= threshold {
                Outcome::Certified(b)
            } else {
                Outcome::Failed(format!("{b} < {threshold}"))
            })
        }
    }

    #[test]
    fn bisection_brackets_the_threshold_within_the_tolerance() {
        for threshold in [0.2, 1.0, 3.7, 9.99] {
            let s = least_budget(10.0 / 64.0, 10.0, 0.1, from(threshold)).unwrap();
            let (b, t) = s.least.unwrap();
            assert_eq!(b, t);
            assert!(b >= threshold, "{b} {threshold}");
            let below = s.failed_below.unwrap();
            assert!(below < threshold && b <= below * 1.1, "{below} {b}");
            assert_eq!(s.trials[0].budget, 10.0);
            assert!(s.trials.len() <= 8, "{:?}", s.trials);
        }
    }

    #[test]
    fn bisection_stops_at_its_floor_when_everything_certifies() {
        let s = least_budget(1.0, 10.0, 0.1, from(0.0)).unwrap();
        let b = s.least.unwrap().0;
        assert!((1.0..=1.1).contains(&b), "{b}");
        assert_eq!(s.failed_below, None);
    }

    #[test]
    fn a_failing_upper_end_is_reported_with_its_reason() {
        let s = least_budget(1.0, 10.0, 0.1, from(20.0)).unwrap();
        assert!(s.least.is_none());
        assert_eq!(s.reason.as_deref(), Some("10 < 20"));
        assert_eq!(s.trials.len(), 1);
    }

    #[test]
    fn trial_errors_propagate() {
        let s = least_budget(1.0, 10.0, 0.1, |_| Err::<Outcome<()>, _>("boom"));
        assert_eq!(s.unwrap_err(), "boom");
    }

    fn request(limits: Vec<f64>) -> TradeoffRequest {
        TradeoffRequest {
            synth: SynthRequest {
                scenario: Default::default(),
                template: None,
                options: Default::default(),
                out: None,
            },
            torque_limits: limits,
            control_rates: vec![],
            budget_max: 10.0,
            tolerance: DEFAULT_TOLERANCE,
            out_dir: std::env::temp_dir(),
        }
    }

    #[test]
    fn validation_names_the_flag_and_the_value() {
        let msg = |r: TradeoffRequest| r.validate().unwrap_err().to_string();
        assert!(msg(request(vec![])).contains("--torque-limits"));
        assert!(msg(request(vec![0.0])).contains("--torque-limits 0:"));
        assert!(msg(request(vec![100.0, f64::NAN])).contains("NaN"));
        assert!(msg(request(vec![-5.0])).contains("> 0"));
        let mut r = request(vec![100.0]);
        r.control_rates = vec![f64::INFINITY];
        assert!(msg(r).contains("--control-rates inf"));
        let mut r = request(vec![100.0]);
        r.tolerance = 0.0;
        assert!(msg(r).contains("--tolerance"));
        let mut r = request(vec![100.0]);
        r.budget_max = f64::NAN;
        assert!(msg(r).contains("--budget"));
        let mut r = request(vec![100.0]);
        r.synth.options.samples = 0;
        assert!(msg(r).contains("--samples"));
        assert!(request(vec![100.0, 200.0]).validate().is_ok());
    }

    #[test]
    fn the_grid_is_limits_times_rates() {
        let mut r = request(vec![100.0, 0.5]);
        assert_eq!(r.points().len(), 2);
        assert_eq!(r.points()[1].stem(), "limit_0p5");
        r.control_rates = vec![500.0, 1000.0];
        let p = r.points();
        assert_eq!(p.len(), 4);
        assert_eq!(p[3].stem(), "limit_0p5_rate_1000hz");
    }

    #[test]
    fn csv_has_one_line_per_row_and_empty_cells_for_missing_values() {
        let certified = TradeoffRow {
            torque_limit: 500.0,
            control_rate: Some(1000.0),
            certified: true,
            least_budget: Some(2.5),
            peak_torque: Some(vec![400.0, 300.0, 100.0]),
            proof: Some("after_saturation".into()),
            runs: Some(64),
            ..TradeoffRow::default()
        };
        let failed = TradeoffRow {
            torque_limit: 100.0,
            reason: Some("no".into()),
            ..TradeoffRow::default()
        };
        let report = TradeoffReport {
            model: "m".into(),
            budget_max: 10.0,
            tolerance: 0.1,
            samples: 64,
            grid_search: true,
            rows: vec![certified, failed],
            seconds: 1.0,
        };
        let csv = report.to_csv();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 3);
        let head: Vec<&str> = lines[0].split(',').collect();
        assert_eq!(head.len(), CSV_COLUMNS.len() + 3);
        assert_eq!(head.last(), Some(&"peak_torque_2"));
        for l in &lines[1..] {
            assert_eq!(l.split(',').count(), head.len(), "{l}");
        }
        assert!(lines[1].starts_with("500,1000,true,2.5,"), "{}", lines[1]);
        assert!(lines[1].ends_with(",400,300,100"), "{}", lines[1]);
        assert!(lines[2].starts_with("100,,false,,"), "{}", lines[2]);
        let back: TradeoffReport =
            serde_json::from_str(&serde_json::to_string(&report).unwrap()).unwrap();
        assert_eq!(back, report);
    }
}
