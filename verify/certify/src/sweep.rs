//! The sampled perturbations of a certificate and one run of each.

use fxt_control::GeneratedModel;
use fxt_proof::bounds::{Chain, DisturbanceBounds};
use fxt_sim::rng::Rng;
use fxt_sim::scenario::{Experiment, Perturbation, Requirement, RunOptions};
use fxt_sim::sim::{CoarseGuard, InitialState, ProbeConfig, ProbeResult};
use serde::{Deserialize, Serialize};

/// How long each run lasts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Horizon {
    /// The scenario's `duration`.
    Scenario,
    /// The largest settling bound `T_b` plus a checked window of `max(1 s, T_b/4)` after it
    /// ([`horizon`]).
    Bound,
}

/// Sweep settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepOptions {
    /// Number of samples in the whole sweep.
    pub samples: usize,
    /// Seed of the sample generator.
    pub seed: u64,
    /// Shard `(i, n)`: this process runs samples `k ≡ i (mod n)`.
    pub shard: (usize, usize),
    /// Run length.
    pub horizon: Horizon,
    /// RK4 step once every coordinate is in its observer and reaching regions
    /// ([`fxt_sim::sim::SimConfig::settled_dt`]); `None`: the scenario's step throughout.
    pub settled_dt: Option<f64>,
    /// Confidence `1 − β` of the guarantee ([`super::guarantee`]).
    #[serde(default = "default_confidence")]
    pub confidence: f64,
    /// Target violation probability the sample count was chosen for (`--epsilon`).
    #[serde(default)]
    pub epsilon: Option<f64>,
    /// Issue a `simulation_only` report for a set-up outside the proof instead of refusing
    /// it (`--allow-simulation-only`; [`crate::coverage`]).
    #[serde(default)]
    pub allow_simulation_only: bool,
}

/// [`SweepOptions::confidence`] by default.
pub const CONFIDENCE: f64 = 0.95;

fn default_confidence() -> f64 {
    CONFIDENCE
}

/// [`SweepOptions::settled_dt`] by default (s).
pub const SETTLED_DT: f64 = 1e-3;

impl Default for SweepOptions {
    fn default() -> Self {
        Self {
            samples: crate::DEFAULT_SAMPLES,
            seed: 1,
            shard: (0, 1),
            horizon: Horizon::Bound,
            settled_dt: Some(SETTLED_DT),
            confidence: CONFIDENCE,
            epsilon: None,
            allow_simulation_only: false,
        }
    }
}

/// The run length for settling bound `bound` (s): `bound + max(1, bound/4)` with
/// [`Horizon::Bound`], else the scenario's `duration`. Decision: after the bound the chain
/// keeps every region invariant as long as the premise holds, so the runs go on long
/// enough to check that (`|e| ≤ ε`, the premise, the steady error) over a window of at
/// least a second, and a quarter of the bound for slow designs.
pub fn horizon(h: Horizon, bound: f64, duration: f64) -> f64 {
    match h {
        Horizon::Scenario => duration,
        Horizon::Bound => bound + (0.25 * bound).max(1.0),
    }
}

/// One sampled perturbation of the scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Index in the sweep.
    pub index: usize,
    /// Initial tracking error `e(0)`.
    pub e0: Vec<f64>,
    /// Initial velocity `q̇(0)`.
    pub qd0: Vec<f64>,
    /// Disturbance amplitude factor.
    pub disturbance_amplitude: f64,
    /// Disturbance frequency factor.
    pub disturbance_frequency: f64,
    /// Nominal factor `f` (`H₀ = fH`).
    pub nominal_factor: f64,
}

/// Samples `0..DETERMINISTIC_SAMPLES` are fixed, not drawn: the scenario's own start and
/// two opposite corners of the initial set ([`sample`]). They are run and judged, but the
/// guarantee does not count them ([`crate::guarantee`]).
pub const DETERMINISTIC_SAMPLES: usize = 3;

/// Whether sample `k` is a random draw (counted by the guarantee), not a fixed sample.
pub fn is_random_draw(k: usize) -> bool {
    k >= DETERMINISTIC_SAMPLES
}

/// Sample `k` of the sweep over the classes of `req`: sample 0 is the scenario itself;
/// samples 1 and 2 are opposite corners of the initial set (alternating low/high ends,
/// the velocity box's corners); the rest are uniform over every class (each from its own
/// generator seeded by `(seed, k)`, so shards and threads do not change them).
pub fn sample<const N: usize>(experiment: &Experiment<N>, seed: u64, k: usize) -> Sample {
    let req: &Requirement = &experiment.requirement;
    let r0 = experiment.reference.reference(0.0);
    let nominal = experiment.scenario.uncertainty.nominal_factor;
    let corner = |flip: bool| Sample {
        index: k,
        e0: (0..N)
            .map(|i| req.initial_error[i][usize::from((i % 2 == 0) != flip)])
            .collect(),
        qd0: (0..N)
            .map(|i| if (i % 2 == 0) != flip { 1.0 } else { -1.0 } * req.initial_velocity[i])
            .collect(),
        disturbance_amplitude: req.disturbance_amplitude[1],
        disturbance_frequency: req.disturbance_frequency[1],
        nominal_factor: req.nominal_factor[0],
    };
    match k {
        0 => Sample {
            index: 0,
            e0: (0..N).map(|i| experiment.initial.q[i] - r0.q[i]).collect(),
            qd0: experiment.initial.qd.to_vec(),
            disturbance_amplitude: 1.0,
            disturbance_frequency: 1.0,
            nominal_factor: nominal,
        },
        1 => corner(false),
        2 => corner(true),
        _ => {
            let mut r = Rng::new(seed, k);
            let mut u = |b: [f64; 2]| r.uniform(b[0], b[1]);
            Sample {
                index: k,
                e0: (0..N).map(|i| u(req.initial_error[i])).collect(),
                qd0: (0..N)
                    .map(|i| u([-req.initial_velocity[i], req.initial_velocity[i]]))
                    .collect(),
                disturbance_amplitude: u(req.disturbance_amplitude),
                disturbance_frequency: u(req.disturbance_frequency),
                nominal_factor: u(req.nominal_factor),
            }
        }
    }
}

/// What one run measured.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// The sample.
    pub sample: Sample,
    /// The probe's measurements (`None` when the run stopped: see `error`).
    pub probe: Option<ProbeResult>,
    /// `max |τᵢ|` of the commanded torque over the run.
    pub max_abs_torque: Option<Vec<f64>>,
    /// Per coordinate, the fraction of the run's time saturated.
    #[serde(default)]
    pub saturated_fraction: Option<Vec<f64>>,
    /// Per coordinate, the end of the last saturated step (s; 0: never).
    #[serde(default)]
    pub last_saturation: Option<Vec<f64>>,
    /// Why the run stopped (divergence, NaN, singular inertia).
    pub error: Option<String>,
    /// Time from which the run kept coarse steps ([`SweepOptions::settled_dt`]); `None`:
    /// the run took the fine step throughout, so its result is the fine-step result.
    #[serde(default)]
    pub coarse_from: Option<f64>,
}

/// The probe of a certificate: accuracy, the chain's regions and premise windows, the
/// steady window `[steady_from, duration)`, and as the coarse step's guard the limits the
/// [`super::Judge`] counts as violations and the probe can watch along the run: the
/// premise `premise` and `|e| ≤ ε` after the settling bound or the budget.
pub fn probe_config(
    req: &Requirement,
    chain: &Chain,
    premise: &DisturbanceBounds,
    steady_from: f64,
    duration: f64,
) -> ProbeConfig {
    let n = chain.coordinates.len();
    let budget = req.budget.unwrap_or(f64::INFINITY);
    let coarse_guard = CoarseGuard {
        t_rate: premise.t_rate_max.clone(),
        t_jump: (0..n).map(|i| premise.jump(i)).collect(),
        settle_by: chain
            .coordinates
            .iter()
            .map(|c| c.settling_bound.min(budget))
            .collect(),
    };
    ProbeConfig {
        accuracy: req.accuracy.clone(),
        sigma_region: chain
            .coordinates
            .iter()
            .map(|c| c.observer_region)
            .collect(),
        s_region: chain
            .coordinates
            .iter()
            .map(|c| c.reaching_region)
            .collect(),
        window_start: chain.coordinates.iter().map(|c| c.window_start).collect(),
        time_scale: premise.time_scale,
        steady_window: (steady_from.min(duration), duration),
        coarse_guard: Some(coarse_guard),
    }
}

/// Runs sample `s` of experiment `x` on model `G` with probe `probe`.
pub fn run_sample<G: GeneratedModel<N>, const N: usize>(
    experiment: &Experiment<N>,
    s: &Sample,
    probe: &ProbeConfig,
) -> RunResult {
    let r0 = experiment.reference.reference(0.0);
    let p = Perturbation {
        initial: Some(InitialState {
            q: core::array::from_fn(|i| r0.q[i] + s.e0[i]),
            qd: core::array::from_fn(|i| s.qd0[i]),
        }),
        disturbance_scale: s.disturbance_amplitude,
        disturbance_speed: s.disturbance_frequency,
        nominal_factor: Some(s.nominal_factor),
        // Each run its own noise stream (the scenario's seed, offset by the sample index).
        sensor_seed: Some(experiment.config.sensors.seed.wrapping_add(s.index as u64)),
    };
    let o = RunOptions {
        record: false,
        probe: Some(probe.clone()),
    };
    match experiment.run::<G>(&p, &o) {
        Ok(run) => RunResult {
            sample: s.clone(),
            probe: run.metrics.probe,
            max_abs_torque: Some(run.metrics.max_abs_torque),
            saturated_fraction: Some(run.metrics.saturated_fraction),
            last_saturation: Some(run.metrics.last_saturation),
            error: None,
            coarse_from: run.stats.coarse_from,
        },
        Err(e) => RunResult {
            sample: s.clone(),
            probe: None,
            max_abs_torque: None,
            saturated_fraction: None,
            last_saturation: None,
            error: Some(e.to_string()),
            coarse_from: None,
        },
    }
}
