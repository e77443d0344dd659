//! Running a scenario: [`Experiment`] resolves it once for a model, then runs it with or
//! without a [`Perturbation`] (what a certificate samples), through one code path.

use super::*;
use crate::model::{ModelHandle, ModelVisitor};
use crate::sim::{
    self, ClosedLoop, InitialState, Metrics, ProbeConfig, RunStats, SimConfig, TimeSeries,
};
use fxt_control::controller::presets::{
    fasmdob_nftsmc, ftc, ftdob_nftsmc, fxtntsmc, nftsmc_fixed_gain, nftsmc_without_observer,
};
use fxt_control::paper::PaperGains;
use fxt_control::{
    AccelerationSource, Controller, Dynamics, Fasmdob, FasmdobGains, Ftdob, GainError,
    GeneratedModel, Harmonic, NoObserver, ObserverSurface, Reference, Scaled, Shared, StageCache,
};
use std::collections::BTreeMap;

/// What a scenario run produced (model size erased).
#[derive(Clone, Debug)]
pub struct ScenarioRun {
    /// Scenario name.
    pub name: String,
    /// Controller name (e.g. `FASMDOB-NFTSMC`).
    pub controller: String,
    /// Coordinate names.
    pub coordinates: Vec<String>,
    /// Figures of merit (with the certificate probe's, if it ran).
    pub metrics: Metrics,
    /// Counters and wall time.
    pub stats: RunStats,
    /// Recorded time series (if requested).
    pub series: Option<TimeSeries>,
    /// Whether the plant and nominal model were the constant-folded `Specialized` code.
    pub specialized: bool,
}

impl ScenarioRun {
    /// What `verify simulate --json` prints (and `fxt.simulate(...).summary` holds):
    /// scenario name, controller, coordinates, metrics, counters and the files written.
    pub fn summary(&self, files: &[String]) -> serde_json::Value {
        serde_json::json!({
            "scenario": self.name,
            "controller": self.controller,
            "coordinates": self.coordinates,
            "metrics": self.metrics,
            "stats": self.stats,
            "files": files,
        })
    }
}

/// How to run: record the time series, and/or run the certificate probe.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunOptions {
    /// Keep the time series at the scenario's recording interval.
    pub record: bool,
    /// The certificate probe.
    pub probe: Option<ProbeConfig>,
}

/// A change to a scenario's run: what a certificate samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Perturbation<const N: usize> {
    /// Initial state instead of the scenario's.
    pub initial: Option<InitialState<N>>,
    /// Factor on the disturbance's amplitude (times the scenario's `scale`).
    pub disturbance_scale: f64,
    /// Factor on the disturbance's frequency (times the scenario's `speed`).
    pub disturbance_speed: f64,
    /// Nominal factor `f` instead of the scenario's.
    pub nominal_factor: Option<f64>,
    /// Seed of the measurement noise instead of the scenario's `sensors.seed`.
    pub sensor_seed: Option<u64>,
}

impl<const N: usize> Default for Perturbation<N> {
    fn default() -> Self {
        Self {
            initial: None,
            disturbance_scale: 1.0,
            disturbance_speed: 1.0,
            nominal_factor: None,
            sensor_seed: None,
        }
    }
}

/// A scenario resolved for model `G`: gains, signals, initial state, settings.
#[derive(Clone, Debug)]
pub struct Experiment<const N: usize> {
    /// The scenario.
    pub scenario: Scenario,
    /// Its file (for error messages).
    pub file: String,
    /// Its gains.
    pub gains: ResolvedGains<N>,
    /// Reference trajectory.
    pub reference: Harmonic<N>,
    /// External disturbance (with the scenario's `scale` and `speed`).
    pub disturbance: Harmonic<N>,
    /// Initial state.
    pub initial: InitialState<N>,
    /// Simulator settings (recording off).
    pub config: SimConfig,
    /// The requirement and sample classes.
    pub requirement: Requirement,
    /// Coordinate names.
    pub coordinates: Vec<String>,
    plant_params: Option<Vec<f64>>,
    nominal_params: Option<Vec<f64>>,
}

fn params_with(
    base: &[f64],
    names: &[&str],
    overrides: &BTreeMap<String, f64>,
    file: &str,
    section: &str,
) -> Result<Option<Vec<f64>>, ScenarioError> {
    if overrides.is_empty() {
        return Ok(None);
    }
    let mut a = base.to_vec();
    for (k, v) in overrides {
        let field = format!("uncertainty.{section}.{k}");
        let Some(i) = names.iter().position(|n| n == k) else {
            return Err(ScenarioError::invalid(
                file,
                field,
                v,
                format!(
                    "unknown parameter; the model's parameters are: {}",
                    names.join(", ")
                ),
            ));
        };
        if !v.is_finite() {
            return Err(ScenarioError::invalid(file, field, v, "must be finite"));
        }
        a[i] = *v;
    }
    Ok(Some(a))
}

/// `[sensors]` for `N` coordinates: every value finite and `>= 0`.
fn sensors<const N: usize>(
    s: &SensorSpec,
    file: &str,
) -> Result<crate::sim::Sensors, ScenarioError> {
    let values = |v: &Option<PerCoord>, field: &str| -> Result<Vec<f64>, ScenarioError> {
        let Some(v) = v else { return Ok(Vec::new()) };
        let a = v.to_array::<N>(file, field)?;
        if let Some((i, x)) = a.iter().enumerate().find(|(_, x)| **x < 0.0) {
            return Err(ScenarioError::invalid(
                file,
                format!("{field}[{i}]"),
                x,
                "must be >= 0",
            ));
        }
        Ok(a.to_vec())
    };
    Ok(crate::sim::Sensors {
        quantization: values(&s.quantization, "sensors.quantization")?,
        noise_q: values(&s.noise_q, "sensors.noise_q")?,
        noise_qd: values(&s.noise_qd, "sensors.noise_qd")?,
        seed: s.seed.unwrap_or(0),
    })
}

fn gain_err(file: &str, e: GainError) -> ScenarioError {
    ScenarioError::invalid(
        file,
        format!("gains ({}.{}[{}])", e.gains, e.field, e.index),
        e.value,
        e.to_string(),
    )
}

fn initial_state<const N: usize>(
    sc: &Scenario,
    file: &str,
    r0: &Reference<N>,
) -> Result<InitialState<N>, ScenarioError> {
    let i = &sc.initial;
    let q = match (&i.q, &i.e) {
        (Some(q), _) => q.to_array::<N>(file, "initial.q")?,
        (None, Some(e)) => {
            let e = e.to_array::<N>(file, "initial.e")?;
            core::array::from_fn(|k| r0.q[k] + e[k])
        }
        (None, None) => [0.0; N],
    };
    let qd = match (&i.qd, &i.ed) {
        (Some(v), _) => v.to_array::<N>(file, "initial.qd")?,
        (None, Some(e)) => {
            let e = e.to_array::<N>(file, "initial.ed")?;
            core::array::from_fn(|k| r0.qd[k] + e[k])
        }
        (None, None) => [0.0; N],
    };
    Ok(InitialState { q, qd })
}

impl<const N: usize> Experiment<N> {
    /// Resolves scenario `sc` (read from `file`) for model `G`.
    pub fn new<G: GeneratedModel<N>>(sc: &Scenario, file: &str) -> Result<Self, ScenarioError> {
        sc.validate_for(file, G::NAME)?;
        Self::build::<G>(sc, file, ResolvedGains::<N>::resolve(sc, file)?)
    }

    /// [`Self::new`] with the paper's gains `paper` (a gain file loaded once by the
    /// caller) in place of the scenario's `gains.file`.
    pub fn with_gains<G: GeneratedModel<N>>(
        sc: &Scenario,
        file: &str,
        paper: &PaperGains<N>,
    ) -> Result<Self, ScenarioError> {
        sc.validate_for(file, G::NAME)?;
        Self::build::<G>(
            sc,
            file,
            ResolvedGains::<N>::resolve_with(sc, file, *paper)?,
        )
    }

    fn build<G: GeneratedModel<N>>(
        sc: &Scenario,
        file: &str,
        gains: ResolvedGains<N>,
    ) -> Result<Self, ScenarioError> {
        let u = &sc.uncertainty;
        let reference = signals::resolve(
            &sc.reference,
            file,
            "reference",
            &fxt_control::paper::REFERENCE,
            signals::model_reference::<G, N>(),
        )?;
        let disturbance = signals::resolve(
            &sc.disturbance.as_signal(),
            file,
            "disturbance",
            &fxt_control::paper::DISTURBANCE,
            signals::model_disturbance::<G, N>(&reference),
        )?
        .scaled(sc.disturbance.scale)
        .sped_up(sc.disturbance.speed);
        let initial = initial_state::<N>(sc, file, &reference.reference(0.0))?;
        let requirement = Requirement::resolve::<G, N>(sc, file, &reference)?;
        let mut config = sc.sim_config(false);
        config.actuators = crate::sim::Actuators {
            torque_limit: requirement.torque_limit.clone().unwrap_or_default(),
            rate_limit: requirement.torque_rate_limit.clone().unwrap_or_default(),
        };
        config.sensors = sensors::<N>(&sc.sensors, file)?;
        if let Err(crate::sim::SimError::Config(m)) = config.validate() {
            let mode = format!("{:?}", sc.simulation.mode).to_lowercase();
            return Err(ScenarioError::invalid(file, "simulation.mode", mode, m));
        }
        Ok(Self {
            scenario: sc.clone(),
            file: file.to_string(),
            gains,
            reference,
            disturbance,
            initial,
            config,
            requirement,
            coordinates: G::COORDINATES.iter().map(|c| c.name.to_string()).collect(),
            plant_params: params_with(
                G::URDF_PARAMS,
                G::PARAM_NAMES,
                &u.plant_params,
                file,
                "plant_params",
            )?,
            nominal_params: params_with(
                G::URDF_PARAMS,
                G::PARAM_NAMES,
                &u.nominal_params,
                file,
                "nominal_params",
            )?,
        })
    }

    /// Runs the scenario on model `G` with perturbation `p`.
    pub fn run<G: GeneratedModel<N>>(
        &self,
        p: &Perturbation<N>,
        o: &RunOptions,
    ) -> Result<ScenarioRun, RunError> {
        let f = p
            .nominal_factor
            .unwrap_or(self.scenario.uncertainty.nominal_factor);
        let ge = |e: GainError| RunError::from(gain_err(&self.file, e));
        let env = Env {
            experiment: self,
            p,
            o,
            specialized: self.plant_params.is_none() && self.nominal_params.is_none(),
        };
        if env.specialized {
            // Constant-folded code for both (the common case; ~35 % faster dynamics), and
            // one evaluation of H and Cq̇ + g per state for the plant and the nominal
            // model H₀ = fH alike (fxt_control::model::stage_cache).
            let cache = StageCache::new();
            let plant = Shared::new(G::specialized(), &cache);
            let nominal = Scaled::new(Shared::new(G::specialized(), &cache), f).map_err(ge)?;
            env.dispatch(&plant, &nominal)
        } else {
            let model = |v: &Option<Vec<f64>>, k: f64, section: &str| {
                G::parametric(v.as_deref().unwrap_or(G::URDF_PARAMS), k).map_err(|e| {
                    let field = format!("uncertainty.{section}");
                    RunError::from(ScenarioError::invalid(&self.file, field, k, e.to_string()))
                })
            };
            // Different parameters: one cache each (the controller's inverse dynamics and
            // the observer's nominal acceleration still share theirs).
            let (plant_cache, nominal_cache) = (StageCache::new(), StageCache::new());
            env.dispatch(
                &Shared::new(
                    model(&self.plant_params, 1.0, "plant_params")?,
                    &plant_cache,
                ),
                &Shared::new(
                    model(&self.nominal_params, f, "nominal_params")?,
                    &nominal_cache,
                ),
            )
        }
    }
}

/// Runs a scenario on the generated model it names; `record` keeps the time series.
pub fn run(sc: &Scenario, file: &str, record: bool) -> Result<ScenarioRun, RunError> {
    let model = ModelHandle::resolve(&sc.model).map_err(|e| unknown_model(file, e))?;
    let o = RunOptions {
        record,
        probe: None,
    };
    model.dispatch(RunOn { sc, file, o: &o })
}

/// The scenario error for an unknown model name.
pub(crate) fn unknown_model(file: &str, e: crate::model::UnknownModel) -> ScenarioError {
    ScenarioError::invalid(
        file,
        "model",
        format!("{:?}", e.name),
        format!("unknown model; generated models: {}", e.known),
    )
}

/// [`run_model`] as a [`ModelVisitor`].
struct RunOn<'a> {
    sc: &'a Scenario,
    file: &'a str,
    o: &'a RunOptions,
}

impl ModelVisitor for RunOn<'_> {
    type Output = Result<ScenarioRun, RunError>;
    fn visit<G: GeneratedModel<N>, const N: usize>(self) -> Self::Output {
        run_model::<G, N>(self.sc, self.file, self.o)
    }
}

/// The first non-finite recorded value, as `(series.signal[t = …, coordinate], value)`.
fn series_non_finite(s: &TimeSeries) -> Option<(String, f64)> {
    let n = s.n.max(1);
    s.signals.iter().find_map(|sig| {
        let (k, x) = sig.data.iter().enumerate().find(|(_, x)| !x.is_finite())?;
        let t = s.t.get(k / n).copied().unwrap_or(f64::NAN);
        Some((format!("series.{}[t = {t:.6}, {}]", sig.name, k % n), *x))
    })
}

/// Runs a scenario on model `G` (which must be the model it names).
pub fn run_model<G: GeneratedModel<N>, const N: usize>(
    sc: &Scenario,
    file: &str,
    o: &RunOptions,
) -> Result<ScenarioRun, RunError> {
    Experiment::<N>::new::<G>(sc, file)?.run::<G>(&Perturbation::default(), o)
}

struct Env<'a, const N: usize> {
    experiment: &'a Experiment<N>,
    p: &'a Perturbation<N>,
    o: &'a RunOptions,
    specialized: bool,
}

impl<const N: usize> Env<'_, N> {
    fn dispatch<P, NM>(&self, plant: &P, nominal: &NM) -> Result<ScenarioRun, RunError>
    where
        P: Dynamics<N>,
        NM: Dynamics<N> + Clone,
    {
        let experiment = self.experiment;
        let file = experiment.file.as_str();
        let g = &experiment.gains;
        let ge = |e: GainError| RunError::from(gain_err(file, e));
        let c = &experiment.scenario.controller;
        let (fasmdob, fixed) = fasmdob_observers(c, g.paper.observer, g.fixed_chi).map_err(ge)?;
        let ftdob = Ftdob::new(g.ftdob).map_err(ge)?;
        let nom = || nominal.clone();
        let p = &g.paper;
        use LawKind as L;
        use ObserverKind as O;
        match (c.law, c.observer) {
            (L::Nftsmc, O::Fasmdob) => self.execute(
                plant,
                nominal,
                &fasmdob_nftsmc(nom(), p).map_err(ge)?.with_observer(fasmdob),
            ),
            (L::Nftsmc, O::FasmdobFixedGain) => self.execute(
                plant,
                nominal,
                &nftsmc_fixed_gain(nom(), p, g.fixed_chi)
                    .map_err(ge)?
                    .with_observer(fixed),
            ),
            (L::Nftsmc, O::Ftdob) => self.execute(
                plant,
                nominal,
                &ftdob_nftsmc(nom(), &g.ftdob, &p.surface, &p.reaching).map_err(ge)?,
            ),
            (L::Nftsmc, O::None) => self.execute(
                plant,
                nominal,
                &nftsmc_without_observer(nom(), &p.surface, &p.reaching).map_err(ge)?,
            ),
            (L::Ftc, O::Fasmdob) => {
                self.execute(plant, nominal, &ftc(nom(), &g.ftc, fasmdob).map_err(ge)?)
            }
            (L::Ftc, O::FasmdobFixedGain) => {
                self.execute(plant, nominal, &ftc(nom(), &g.ftc, fixed).map_err(ge)?)
            }
            (L::Ftc, O::Ftdob) => {
                self.execute(plant, nominal, &ftc(nom(), &g.ftc, ftdob).map_err(ge)?)
            }
            (L::Ftc, O::None) => {
                self.execute(plant, nominal, &ftc(nom(), &g.ftc, NoObserver).map_err(ge)?)
            }
            (L::Fxtntsmc, O::Fasmdob) => self.execute(
                plant,
                nominal,
                &fxtntsmc(nom(), &g.fxtntsmc, fasmdob).map_err(ge)?,
            ),
            (L::Fxtntsmc, O::FasmdobFixedGain) => self.execute(
                plant,
                nominal,
                &fxtntsmc(nom(), &g.fxtntsmc, fixed).map_err(ge)?,
            ),
            (L::Fxtntsmc, O::Ftdob) => self.execute(
                plant,
                nominal,
                &fxtntsmc(nom(), &g.fxtntsmc, ftdob).map_err(ge)?,
            ),
            (L::Fxtntsmc, O::None) => self.execute(
                plant,
                nominal,
                &fxtntsmc(nom(), &g.fxtntsmc, NoObserver).map_err(ge)?,
            ),
        }
    }

    fn execute<P, NM, C>(&self, plant: &P, nominal: &NM, ctrl: &C) -> Result<ScenarioRun, RunError>
    where
        P: Dynamics<N>,
        NM: Dynamics<N>,
        C: Controller<N>,
    {
        let experiment = self.experiment;
        let dist = experiment
            .disturbance
            .scaled(self.p.disturbance_scale)
            .sped_up(self.p.disturbance_speed);
        let reference = |t: f64| experiment.reference.reference(t);
        let disturbance = |t: f64| dist.value(t);
        let cl = ClosedLoop {
            plant,
            nominal,
            controller: ctrl,
            reference: &reference,
            disturbance: &disturbance,
        };
        let mut cfg = experiment.config.clone();
        if self.o.record {
            cfg.record_interval = Some(experiment.scenario.simulation.record_interval);
        }
        cfg.probe = self.o.probe.clone();
        if let Some(seed) = self.p.sensor_seed {
            cfg.sensors.seed = seed;
        }
        let init = self.p.initial.unwrap_or(experiment.initial);
        let name = experiment.scenario.name().to_string();
        let out = sim::simulate(&cl, &init, &cfg).map_err(|source| RunError::Sim {
            name: name.clone(),
            source: Box::new(source),
        })?;
        let coords: Vec<&str> = experiment.coordinates.iter().map(|s| s.as_str()).collect();
        let series =
            (!out.records.is_empty()).then(|| TimeSeries::from_records(&out.records, &coords));
        let bad = out
            .metrics
            .first_non_finite()
            .map(|(k, v)| (format!("metrics.{k}"), v))
            .or_else(|| series.as_ref().and_then(series_non_finite));
        if let Some((what, value)) = bad {
            return Err(RunError::NonFinite(Box::new(NonFiniteOutput {
                name,
                model: experiment.scenario.model.clone(),
                what,
                value,
                t: out.metrics.t_end,
                q: out.final_state.0.to_vec(),
                qd: out.final_state.1.to_vec(),
            })));
        }
        Ok(ScenarioRun {
            name,
            controller: ctrl.name().to_string(),
            coordinates: experiment.coordinates.clone(),
            metrics: out.metrics,
            stats: out.stats,
            series,
            specialized: self.specialized,
        })
    }
}

/// The FASMDOB with adaptive gain and with fixed gain `chi`, each with the reading of its
/// surface (9) and the source of `q̈` that `[controller]` chooses.
fn fasmdob_observers<const N: usize>(
    c: &ControllerSpec,
    gains: FasmdobGains<N>,
    chi: [f64; N],
) -> Result<(Fasmdob<N>, Fasmdob<N>), GainError> {
    let surface = match c.observer_surface {
        SurfaceKind::Derivative => ObserverSurface::Derivative,
        SurfaceKind::AsPrinted => ObserverSurface::AsPrinted,
    };
    let accel = match c.acceleration {
        AccelKind::Plant => AccelerationSource::Plant,
        AccelKind::Estimated => AccelerationSource::Estimated {
            cutoff_hz: c.acceleration_cutoff_hz,
        },
    };
    let adaptive = Fasmdob::new(gains)?
        .with_surface(surface)
        .with_acceleration(accel);
    let fixed = Fasmdob::fixed_gain(gains, chi)?
        .with_surface(surface)
        .with_acceleration(accel);
    Ok((adaptive, fixed))
}
