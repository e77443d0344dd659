//! The certificate: a check report, the sweep's runs, and the verdict.

use super::coverage::{self, Coverage, Kind, Proof};
use super::guarantee::{self, Guarantee};
use super::recheck::IntegratorCheck;
use super::sweep::{RunResult, SweepOptions};
use fxt_proof::bounds::{Chain, DisturbanceBounds};
use fxt_proof::check::CheckReport;
use fxt_sim::scenario::Requirement;
use serde::{Deserialize, Serialize};

/// The loop the runs simulated (`loop`): what the proof does not cover (sampling,
/// quantization, noise, the `q̈` estimate) is measured in this loop.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LoopRecord {
    /// `"continuous-time ideal"` (the controller at every integrator stage) or
    /// `"sampled"` (zero-order hold at `control_rate_hz`).
    pub control: String,
    /// Control rate (Hz) of the sampled loop.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub control_rate_hz: Option<f64>,
    /// Encoder quantization step per coordinate (empty: exact).
    pub quantization: Vec<f64>,
    /// Noise standard deviation on `q` per coordinate (empty: none).
    pub noise_q: Vec<f64>,
    /// Noise standard deviation on `q̇` per coordinate (empty: none).
    pub noise_qd: Vec<f64>,
    /// The `q̈` fed to the observer: `"plant"` (the exact one) or `"estimated"`.
    pub acceleration: String,
    /// Cutoff of the estimate's low-pass filter (Hz).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceleration_cutoff_hz: Option<f64>,
    /// Actuator limit per coordinate (empty: none).
    pub torque_limit: Vec<f64>,
    /// Actuator rate limit per coordinate (empty: none).
    pub torque_rate_limit: Vec<f64>,
}

impl LoopRecord {
    /// The loop of experiment `x`.
    pub fn of<const N: usize>(experiment: &fxt_sim::scenario::Experiment<N>) -> Self {
        use fxt_sim::scenario::AccelKind;
        use fxt_sim::sim::ControlMode;
        let (control, rate) = match experiment.config.mode {
            ControlMode::Continuous => ("continuous-time ideal", None),
            ControlMode::Sampled { rate_hz } => ("sampled", Some(rate_hz)),
        };
        let c = &experiment.scenario.controller;
        let estimated = c.acceleration == AccelKind::Estimated;
        let s = &experiment.config.sensors;
        Self {
            control: control.into(),
            control_rate_hz: rate,
            quantization: s.quantization.clone(),
            noise_q: s.noise_q.clone(),
            noise_qd: s.noise_qd.clone(),
            acceleration: if estimated { "estimated" } else { "plant" }.into(),
            acceleration_cutoff_hz: estimated.then_some(c.acceleration_cutoff_hz),
            torque_limit: experiment.config.actuators.torque_limit.clone(),
            torque_rate_limit: experiment.config.actuators.rate_limit.clone(),
        }
    }
}

/// Saturation over the sweep (`saturation`), per coordinate.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Saturation {
    /// The largest fraction of a run's time the coordinate was saturated.
    pub max_fraction: Vec<f64>,
    /// The latest last-saturation instant over the runs (s; 0: never saturated).
    pub latest_last_saturation: Vec<f64>,
    /// Runs in which some coordinate saturated.
    pub saturated_runs: usize,
}

impl Saturation {
    fn of(runs: &[RunResult], n: usize) -> Self {
        Self {
            max_fraction: max_over(runs, |r| r.saturated_fraction.clone(), n),
            latest_last_saturation: max_over(runs, |r| r.last_saturation.clone(), n),
            saturated_runs: runs.iter().filter(|r| saturation_end(r) > 0.0).count(),
        }
    }
}

/// Maxima over the sweep, per coordinate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    /// Last entry of `|σ|` into its region (s).
    pub observer: Vec<f64>,
    /// Last entry of `|s|` into its region (s).
    pub reaching: Vec<f64>,
    /// Last time `|e| > ε` (s), counted from the run's last saturation instant
    /// ([`saturation_end`]; from `t = 0` for a run that never saturated).
    pub settling: Vec<f64>,
    /// Last time `|e| > ε` (s) from `t = 0`: what the budget is compared with.
    #[serde(default)]
    pub settled_by: Vec<f64>,
    /// `sup |T|`.
    pub sup_t: Vec<f64>,
    /// Rate of `T` at the premise time scale on the premise window.
    pub sup_t_rate: Vec<f64>,
    /// Jump of `T` at that scale.
    pub t_jump: Vec<f64>,
    /// `sup |Ṫ|` by differences of consecutive integrator samples (for comparison).
    pub sup_t_rate_pointwise: Vec<f64>,
    /// The rate and jump of `T` at each of the premise time scales
    /// (`fxt_sim::assumptions::PREMISE_SCALES`), for the synthesis to choose one from.
    #[serde(default)]
    pub premise_by_scale: Vec<fxt_sim::sim::ScaleMeasure>,
    /// Mean `|e|` over the steady window.
    pub steady_mean_abs_error: Vec<f64>,
    /// Max `|e|` over the steady window.
    pub steady_max_abs_error: Vec<f64>,
    /// `max |τ|`.
    pub max_abs_torque: Vec<f64>,
    /// Mean `|τ|` over the steady window (max over runs).
    pub steady_mean_abs_torque: Vec<f64>,
}

/// The bounds the certificate compares with, per coordinate (s): each is the time from
/// which the phase's region holds ([`fxt_proof::bounds::chain`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PhaseBounds {
    /// `t_w + T_v`.
    pub observer: Vec<f64>,
    /// `t_w + T_v + T_m`.
    pub reaching: Vec<f64>,
    /// The settling bound `t_w + T_v + T_m + T_e(ε)`.
    pub settling: Vec<f64>,
}

impl PhaseBounds {
    /// The chain's phase ends (tightest).
    pub fn of(c: &Chain) -> Self {
        let col = |f: &dyn Fn(&fxt_proof::bounds::ChainCoordinate) -> f64| -> Vec<f64> {
            c.coordinates.iter().map(f).collect()
        };
        Self {
            observer: col(&|x| x.window_start + x.observer_time[0]),
            reaching: col(&|x| x.window_start + x.observer_time[0] + x.reaching_time[0]),
            settling: col(&|x| x.settling_bound),
        }
    }
}

/// Whether the premise held along the runs: the rate and the jump of `T` at the premise
/// time scale on the premise window (what the regions use; `sup|T|` is reported only).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Assumptions {
    /// Every run stayed within the premise.
    pub hold: bool,
    /// The bounds assumed.
    pub bounds: DisturbanceBounds,
    /// Index of the run that exceeded them most (relative), if any did.
    pub worst_run: Option<usize>,
    /// Largest `measured / bound` over runs and coordinates (`> 1` means the premise failed).
    pub worst_ratio: f64,
}

/// The certificate.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Certificate {
    /// `certificate`, or `simulation_only` for a set-up outside the proof
    /// ([`super::coverage`]): then `ok` is false and nothing below is a proof claim.
    #[serde(default)]
    pub kind: Kind,
    /// Which proof the runs are checked against ([`coverage::select_proof`]; `none` for
    /// `simulation_only`).
    #[serde(default)]
    pub proof: Proof,
    /// Which proof applies and why (or why none does).
    #[serde(default)]
    pub proof_reason: String,
    /// The parts of the loop that ran which the proof does not cover (sampling, the `q̈`
    /// estimate): measured by the sweep only.
    #[serde(default)]
    pub not_covered: Vec<String>,
    /// A certificate (`kind = "certificate"`) whose every check passed (the list of what
    /// did not is `failures`); always false for `simulation_only`.
    pub ok: bool,
    /// Why `ok` is false.
    pub failures: Vec<String>,
    /// Model.
    pub model: String,
    /// SHA-256 of the model files.
    pub model_sha256: String,
    /// Gain file.
    pub gains_file: String,
    /// SHA-256 of the gain file.
    pub gains_sha256: String,
    /// The scenario (file, or the model's default).
    pub scenario: String,
    /// The scenario as run (TOML).
    pub scenario_toml: String,
    /// Sweep settings.
    pub sweep: SweepOptions,
    /// The check's options (proof constants and premise bounds given on the command
    /// line); `verify merge` re-runs the check with them.
    #[serde(default)]
    pub check_options: fxt_proof::check::CheckOptions,
    /// The requirement and sample classes.
    pub requirement: Requirement,
    /// Every constraint holds (`verify check`).
    pub constraints_ok: bool,
    /// The violated constraints.
    pub violated_constraints: Vec<String>,
    /// The paper's bounds per phase (`as_printed`, `corrected`, `tightest`, `exact`);
    /// `null` for `simulation_only`.
    pub bounds: serde_json::Value,
    /// The settling bound to the accuracy target and its regions (`null` for
    /// `simulation_only`).
    pub chain: Option<Chain>,
    /// The bounds compared with the measurements (`null` for `simulation_only`).
    pub phase_bounds: Option<PhaseBounds>,
    /// Maxima over the sweep.
    pub measured: Measured,
    /// Bound ÷ measured, per phase and coordinate (how conservative the certificate is;
    /// `null` for `simulation_only`).
    pub bound_to_measured: Option<PhaseBounds>,
    /// Each phase's measured maximum within its bound, every coordinate (`null` for
    /// `simulation_only`).
    pub within_bounds: serde_json::Value,
    /// The premise along the runs (measured against the check's premise bounds; a
    /// condition of `certificate` only).
    pub assumptions: Assumptions,
    /// Shorthand for `assumptions.hold`.
    pub assumptions_hold: bool,
    /// The statistical statement: with probability `confidence` over the sampling, a run
    /// drawn from the sweep's distribution violates a per-run condition ([`Judge`]) with
    /// probability at most `violation_probability_bound`, from the random draws only (for
    /// `simulation_only` the conditions are the requirement's measured ones).
    pub guarantee: Guarantee,
    /// The runs closest to each limit re-run at the fine step throughout, and how far the
    /// settled-phase step had moved them ([`super::recheck`]; `None` in a shard).
    pub integrator_check: Option<IntegratorCheck>,
    /// The run with the longest settling time relative to its bound (or the first failed run).
    pub worst_run: Option<RunResult>,
    /// Runs that stopped.
    pub failed_runs: usize,
    /// The loop the runs simulated.
    #[serde(rename = "loop", default)]
    pub flown_loop: LoopRecord,
    /// Saturation over the sweep.
    #[serde(default)]
    pub saturation: Saturation,
    /// Every run.
    pub runs: Vec<RunResult>,
}

fn max_over(runs: &[RunResult], f: impl Fn(&RunResult) -> Option<Vec<f64>>, n: usize) -> Vec<f64> {
    let mut m = vec![0.0f64; n];
    for r in runs {
        if let Some(v) = f(r) {
            for i in 0..n.min(v.len()) {
                m[i] = m[i].max(v[i]);
            }
        }
    }
    m
}

/// The end of run `r`'s last saturated step over all coordinates (s; 0 if it never
/// saturated): the instant from which the `after_saturation` proof applies the chain.
pub fn saturation_end(r: &RunResult) -> f64 {
    r.last_saturation
        .as_ref()
        .map_or(0.0, |v| v.iter().cloned().fold(0.0, f64::max))
}

/// Phase times of a run counted from its last saturation instant (never below 0).
fn after_saturation(r: &RunResult, v: &[f64]) -> Vec<f64> {
    let t0 = saturation_end(r);
    v.iter().map(|t| (t - t0).max(0.0)).collect()
}

fn measured(runs: &[RunResult], n: usize) -> Measured {
    let pr = |f: fn(&fxt_sim::sim::ProbeResult) -> Option<Vec<f64>>| {
        max_over(runs, move |r| r.probe.as_ref().and_then(f), n)
    };
    let shifted = |f: fn(&fxt_sim::sim::ProbeResult) -> Option<Vec<f64>>| {
        max_over(
            runs,
            move |r| {
                r.probe
                    .as_ref()
                    .and_then(f)
                    .map(|v| after_saturation(r, &v))
            },
            n,
        )
    };
    Measured {
        observer: shifted(|p| p.observer_time.clone()),
        reaching: shifted(|p| p.reaching_time.clone()),
        settling: shifted(|p| Some(p.settling_time.clone())),
        settled_by: pr(|p| Some(p.settling_time.clone())),
        sup_t: pr(|p| Some(p.sup_t.clone())),
        sup_t_rate: pr(|p| Some(p.sup_t_rate.clone())),
        t_jump: pr(|p| Some(p.t_jump.clone())),
        sup_t_rate_pointwise: pr(|p| Some(p.sup_t_rate_pointwise.clone())),
        premise_by_scale: fxt_sim::sim::ScaleMeasure::max_over(
            runs.iter()
                .filter_map(|r| r.probe.as_ref())
                .map(|p| p.premise_by_scale.as_slice()),
        ),
        steady_mean_abs_error: pr(|p| p.steady_mean_abs_error.clone()),
        steady_max_abs_error: pr(|p| p.steady_max_abs_error.clone()),
        max_abs_torque: max_over(runs, |r| r.max_abs_torque.clone(), n),
        steady_mean_abs_torque: pr(|p| p.steady_mean_abs_torque.clone()),
    }
}

/// The largest `measured / bound` of the rate and the jump of `T` on one run (`0` for a
/// stopped run, which is judged by its error).
fn premise_ratio(p: &fxt_sim::sim::ProbeResult, bounds: &DisturbanceBounds) -> f64 {
    let jumps: Vec<f64> = (0..p.t_jump.len()).map(|i| bounds.jump(i)).collect();
    let mut worst = 0.0f64;
    for (meas, bound) in [(&p.sup_t_rate, &bounds.t_rate_max), (&p.t_jump, &jumps)] {
        for (m, b) in meas.iter().zip(bound) {
            let ratio = if *b > 0.0 {
                m / b
            } else if *m > 0.0 {
                f64::INFINITY
            } else {
                0.0
            };
            worst = worst.max(ratio);
        }
    }
    worst
}

fn assumptions(runs: &[RunResult], bounds: &DisturbanceBounds) -> Assumptions {
    let mut worst = (0.0f64, None);
    for r in runs {
        let Some(p) = &r.probe else { continue };
        let ratio = premise_ratio(p, bounds);
        if ratio > worst.0 {
            worst = (ratio, Some(r.sample.index));
        }
    }
    Assumptions {
        hold: worst.0 <= 1.0,
        bounds: bounds.clone(),
        worst_run: worst.1.filter(|_| worst.0 > 1.0),
        worst_ratio: worst.0,
    }
}

fn ratio(b: &[f64], m: &[f64]) -> Vec<f64> {
    b.iter()
        .zip(m)
        .map(|(b, m)| if *m > 0.0 { b / m } else { f64::INFINITY })
        .collect()
}

/// The per-run conditions of a certificate, the events the guarantee counts: a run
/// *violates* when it stopped, left the premise (rate or jump of `T` above its bound), a
/// measured phase time exceeds its bound, `|e| > ε` after the budget, the steady mean `|e|`
/// exceeds the accuracy, or the torque its limit. The sweep's aggregate verdict adds the
/// conditions that are not about runs (constraints, the requirement, the horizon). For a
/// [`Kind::SimulationOnly`] sweep the proof's conditions (premise, phase bounds) are not
/// conditions: their margins are 0.
#[derive(Clone, Debug)]
pub struct Judge {
    bounds: PhaseBounds,
    premise: DisturbanceBounds,
    requirement: Requirement,
    kind: Kind,
}

impl Judge {
    /// The conditions of check report `report` for a sweep of kind `kind`.
    pub fn new(report: &CheckReport, kind: Kind) -> Self {
        Self {
            bounds: PhaseBounds::of(&report.chain),
            premise: report.premise.bounds.clone(),
            requirement: report.requirement.clone(),
            kind,
        }
    }

    /// Whether run `r` violates a per-run condition: it stopped, or one of its
    /// [`Self::margins`] exceeds 1.
    pub fn violates(&self, r: &RunResult) -> bool {
        r.error.is_some()
            || r.probe.is_none()
            || self
                .margins(r)
                .iter()
                .filter(|(name, _)| *name != "torque")
                .any(|(_, m)| m.is_nan() || *m > 1.0)
    }

    /// Run `r`'s measurements relative to their limits, the largest over coordinates for
    /// each of [`MARGINS`]. The phase times count from the run's last saturation instant;
    /// `torque` is the commanded peak over the actuator limit, which the plant enforces
    /// by `sat(τ)`: above 1 it means the run saturated, not that it failed, and
    /// [`Self::violates`] does not count it (`> 1` on the others: violated; `NaN` when a measurement is missing; `0` for
    /// a condition the requirement does not have, and every margin of a stopped run).
    pub fn margins(&self, r: &RunResult) -> [(&'static str, f64); 7] {
        let Some(p) = &r.probe else {
            return MARGINS.map(|m| (m, 0.0));
        };
        let worst = |meas: &[f64], limit: &[f64]| {
            meas.iter()
                .zip(limit)
                .map(|(m, l)| if m.is_nan() { f64::NAN } else { m / l })
                .fold(0.0, |a: f64, b| {
                    if a.is_nan() || b.is_nan() {
                        f64::NAN
                    } else {
                        a.max(b)
                    }
                })
        };
        let b = &self.bounds;
        let q = &self.requirement;
        let nan = |v: &Option<Vec<f64>>, n: usize| v.clone().unwrap_or_else(|| vec![f64::NAN; n]);
        let n = b.settling.len();
        let budget = q
            .budget
            .map_or(0.0, |t| worst(&p.settling_time, &vec![t; n]));
        // The chain applies from the last saturation instant (`after_saturation`).
        let from_sat = |v: &Option<Vec<f64>>| v.as_ref().map(|v| after_saturation(r, v));
        let torque = q
            .torque_limit
            .as_ref()
            .map_or(0.0, |lim| worst(&nan(&r.max_abs_torque, n), lim));
        let proof = |m: f64| {
            if self.kind == Kind::Certificate {
                m
            } else {
                0.0
            }
        };
        [
            ("premise", proof(premise_ratio(p, &self.premise))),
            (
                "observer",
                proof(worst(&nan(&from_sat(&p.observer_time), n), &b.observer)),
            ),
            (
                "reaching",
                proof(worst(&nan(&from_sat(&p.reaching_time), n), &b.reaching)),
            ),
            (
                "settling",
                proof(worst(&after_saturation(r, &p.settling_time), &b.settling)),
            ),
            ("budget", budget),
            (
                "steady_error",
                worst(&nan(&p.steady_mean_abs_error, n), &q.accuracy),
            ),
            ("torque", torque),
        ]
    }
}

/// The names of [`Judge::margins`]: the premise (rate and jump of `T` over their bounds),
/// the observer, reaching and settling times over their bounds, the settling time over
/// the budget, the steady mean `|e|` over the accuracy, the peak torque over its limit.
pub const MARGINS: [&str; 7] = [
    "premise",
    "observer",
    "reaching",
    "settling",
    "budget",
    "steady_error",
    "torque",
];

/// The identity of what was certified.
pub struct Identity<'a> {
    /// Model name.
    pub model: &'a str,
    /// Its SHA-256.
    pub model_sha256: String,
    /// Gain file (its path as given, or its label).
    pub gains: &'a str,
    /// Its SHA-256.
    pub gains_sha256: String,
    /// The scenario's label.
    pub scenario: &'a str,
    /// The scenario as run.
    pub scenario_toml: String,
    /// The check's options.
    pub check_options: fxt_proof::check::CheckOptions,
    /// The loop the runs simulated.
    pub flown_loop: LoopRecord,
    /// What the proof covers of the scenario.
    pub coverage: Coverage,
}

/// The certificate of check report `report` and runs `runs`. A `simulation_only` sweep
/// (`id.coverage`) gets the measurements and the requirement's conditions only: no bounds,
/// no premise or phase-bound conditions, `proof = none` and `ok = false`.
pub fn assemble(
    id: Identity<'_>,
    o: &SweepOptions,
    report: &CheckReport,
    duration: f64,
    mut runs: Vec<RunResult>,
    integrator_check: Option<IntegratorCheck>,
) -> Certificate {
    runs.sort_by_key(|r| r.sample.index);
    let n = report.dof;
    let req = &report.requirement;
    let kind = id.coverage.kind;
    let proven = kind == Kind::Certificate;
    let m = measured(&runs, n);
    let pb = PhaseBounds::of(&report.chain);
    let a = assumptions(&runs, &report.premise.bounds);
    let judge = Judge::new(report, kind);
    let indices: Vec<usize> = runs.iter().map(|r| r.sample.index).collect();
    let violating: Vec<usize> = runs
        .iter()
        .filter(|r| judge.violates(r))
        .map(|r| r.sample.index)
        .collect();
    let guarantee = guarantee::guarantee(&indices, &violating, o.confidence, o.epsilon);
    let failed: Vec<&RunResult> = runs.iter().filter(|r| r.error.is_some()).collect();
    let (proof, proof_reason) = match &id.coverage.outside_proof {
        Some(why) => (Proof::None, format!("none: {why}")),
        None => coverage::select_proof(
            runs.iter()
                .filter(|r| r.error.is_none())
                .map(saturation_end),
            req.torque_limit.as_deref(),
        ),
    };
    let mut failures: Vec<String> = match &id.coverage.outside_proof {
        Some(why) => vec![format!(
            "simulation only, not a certificate: {why}; the sweep's measurements make no proof claim"
        )],
        None => report.failures.clone(),
    };
    push_run_failures(&mut failures, duration, &pb, &failed, &a, proven);
    push_measured_failures(&mut failures, &m, &pb, req, proven);
    let worst_run = worst_run(&failed, &runs, &pb);
    Certificate {
        kind,
        proof,
        proof_reason,
        not_covered: id.coverage.not_covered,
        ok: proven && failures.is_empty(),
        failures,
        model: id.model.into(),
        model_sha256: id.model_sha256,
        gains_file: id.gains.to_string(),
        gains_sha256: id.gains_sha256,
        scenario: id.scenario.into(),
        scenario_toml: id.scenario_toml,
        sweep: o.clone(),
        check_options: id.check_options,
        requirement: req.clone(),
        constraints_ok: report.constraints.iter().all(|c| c.ok),
        violated_constraints: report
            .constraints
            .iter()
            .filter(|c| !c.ok)
            .map(|c| format!("{} (value {})", c.name, c.value))
            .collect(),
        bounds: if proven {
            bounds_json(report)
        } else {
            serde_json::Value::Null
        },
        chain: proven.then(|| report.chain.clone()),
        bound_to_measured: proven.then(|| PhaseBounds {
            observer: ratio(&pb.observer, &m.observer),
            reaching: ratio(&pb.reaching, &m.reaching),
            settling: ratio(&pb.settling, &m.settling),
        }),
        within_bounds: if proven {
            within_bounds(&m, &pb)
        } else {
            serde_json::Value::Null
        },
        phase_bounds: proven.then_some(pb),
        measured: m,
        assumptions_hold: a.hold,
        assumptions: a,
        failed_runs: failed.len(),
        guarantee,
        integrator_check,
        worst_run,
        flown_loop: id.flown_loop,
        saturation: Saturation::of(&runs, n),
        runs,
    }
}

/// Per phase, whether every measured time is within its (finite) bound.
fn within_bounds(m: &Measured, pb: &PhaseBounds) -> serde_json::Value {
    let within =
        |meas: &[f64], bound: &[f64]| meas.iter().zip(bound).all(|(m, b)| b.is_finite() && m <= b);
    serde_json::json!({
        "observer": within(&m.observer, &pb.observer),
        "reaching": within(&m.reaching, &pb.reaching),
        "settling": within(&m.settling, &pb.settling),
    })
}

/// The check's time bounds, as the certificate's `bounds` object.
fn bounds_json(report: &CheckReport) -> serde_json::Value {
    serde_json::json!({
        "observer": report.bounds.observer,
        "observer_paper_system": report.bounds.observer_paper_system,
        "reaching": report.bounds.reaching,
        "sliding_e1": report.bounds.sliding_e1,
        "sliding_e2": report.bounds.sliding_e2,
        "settling": report.settling,
    })
}

/// Appends the failures of the sweep as a whole: runs too short to see the settling
/// bound, runs that stopped, and runs outside the disturbance premise (the bound and the
/// premise only when `proven`).
fn push_run_failures(
    failures: &mut Vec<String>,
    duration: f64,
    pb: &PhaseBounds,
    failed: &[&RunResult],
    a: &Assumptions,
    proven: bool,
) {
    let settle = pb.settling.iter().cloned().fold(0.0, f64::max);
    if proven && (duration.is_nan() || duration <= settle) {
        failures.push(format!(
            "the runs ({duration} s) end before the settling bound ({settle:.4} s): nothing after it is observed"
        ));
    }
    if let Some(r) = failed.first() {
        failures.push(format!(
            "{} run(s) stopped; first: sample {}: {}",
            failed.len(),
            r.sample.index,
            r.error.as_deref().unwrap_or("")
        ));
    }
    if proven && !a.hold {
        failures.push(format!(
            "premise failed: run {} exceeds the disturbance bounds (rate or jump of T) by a factor {:.3} (assumptions_hold = false; the bounds do not apply to it)",
            a.worst_run.unwrap_or(0),
            a.worst_ratio
        ));
    }
}

/// Appends the failures of the measured worst cases: phase times over their bounds (when
/// `proven`), settling after the budget, steady error over the accuracy, torque over its
/// limit.
fn push_measured_failures(
    failures: &mut Vec<String>,
    m: &Measured,
    pb: &PhaseBounds,
    req: &Requirement,
    proven: bool,
) {
    let phases = [
        ("observer", &m.observer, &pb.observer),
        ("reaching", &m.reaching, &pb.reaching),
        ("settling", &m.settling, &pb.settling),
    ];
    for (phase, meas, bound) in phases.into_iter().filter(|_| proven) {
        for (i, (x, b)) in meas.iter().zip(bound.iter()).enumerate() {
            if x.is_nan() || x > b {
                failures.push(format!(
                    "{phase} time of coordinate {i}: measured {x:.4} s exceeds the bound {b:.4} s"
                ));
            }
        }
    }
    if let Some(b) = req.budget {
        for (i, x) in m.settled_by.iter().enumerate() {
            if *x > b {
                failures.push(format!(
                    "coordinate {i}: |e| > {:.3e} at {x:.4} s, after the budget {b} s",
                    req.accuracy[i]
                ));
            }
        }
    }
    for (i, x) in m.steady_mean_abs_error.iter().enumerate() {
        if *x > req.accuracy[i] {
            failures.push(format!(
                "coordinate {i}: steady mean |e| {x:.3e} exceeds the accuracy {:.3e}",
                req.accuracy[i]
            ));
        }
    }
}

/// The run to show: the first that stopped, else the one whose settling time is the
/// largest fraction of its bound.
fn worst_run(failed: &[&RunResult], runs: &[RunResult], pb: &PhaseBounds) -> Option<RunResult> {
    failed.first().map(|r| (*r).clone()).or_else(|| {
        let rel = |r: &RunResult| -> f64 {
            r.probe.as_ref().map_or(0.0, |p| {
                p.settling_time
                    .iter()
                    .zip(&pb.settling)
                    .map(|(t, b)| t / b)
                    .fold(0.0, f64::max)
            })
        };
        runs.iter()
            .max_by(|a, b| rel(a).total_cmp(&rel(b)))
            .cloned()
    })
}
