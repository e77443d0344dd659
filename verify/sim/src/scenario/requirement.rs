//! The requirement a gain set is synthesised for and certified against, resolved for one
//! model: settling budget `T`, accuracy `ε`, torque limit, and the classes of initial
//! states, uncertainty and disturbance that certificates sample from.
//!
//! **Initial set (defaults from the model).** With unlimited actuators `q(0)` lies within
//! the URDF's joint limits where it states them, so `e(0) ∈ [lower − q_d(0), upper −
//! q_d(0)]`; elsewhere (base coordinates, continuous joints, joints without `<limit>`)
//! `|e(0)| ≤ 1 rad` (0.1 m for prismatic joints). With a torque limit the default is the
//! box `|e(0)| ≤ 0.5 rad` (0.05 m) on every coordinate ([`DEFAULT_E_BOX_LIMITED`]).
//! `|q̇(0)| ≤ 0.1 rad/s` (0.01 m/s). `[initial_set]` overrides both.

use super::{PerCoord, Scenario, ScenarioError, TorqueLimitSpec, UrdfKeyword, DEFAULT_ACCURACY};
use fxt_control::{CoordinateKind, GeneratedModel, Harmonic};
use serde::{Deserialize, Serialize};

/// `|e(0)|` box where no joint limit applies (rad; a tenth for lengths, m).
pub const DEFAULT_E_BOX: f64 = 1.0;
/// `|e(0)|` box of every coordinate when the actuators are limited (rad; a tenth for
/// lengths, m). Decision: with bounded torque no fixed time holds for every initial state
/// (the least time grows like `√|e(0)|`), and from the far ends of a joint range (3.44 rad
/// on the paper robot) the saturated loop of fixed-time gains is measured to lose
/// control; the box of the flown-loop requirement (|e(0)| ≤ 0.5 rad) is the default then.
pub const DEFAULT_E_BOX_LIMITED: f64 = 0.5;
/// `|q̇(0)|` box (rad/s; a tenth for lengths, m/s).
pub const DEFAULT_QD_BOX: f64 = 0.1;

/// A requirement for a model's `N` coordinates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Requirement {
    /// Settling budget `T` (s), if one is required.
    pub budget: Option<f64>,
    /// Accuracy `εᵢ` (rad or m): `|eᵢ(t)| ≤ εᵢ` for `t ≥ T`.
    pub accuracy: Vec<f64>,
    /// Actuator limit `τ̄ᵢ` (N·m or N), if any: the plant applies `sat(τ)`.
    pub torque_limit: Option<Vec<f64>>,
    /// Actuator rate limit (N·m/s or N/s), if any (sampled mode).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_rate_limit: Option<Vec<f64>>,
    /// With a torque limit, per coordinate the least time the actuators allow to move
    /// through the initial set ([`super::minimum_time`]; a lower estimate, not a proof).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub minimum_time: Option<Vec<f64>>,
    /// `[lo, hi]` of `eᵢ(0)`.
    pub initial_error: Vec<[f64; 2]>,
    /// Where each interval comes from (`URDF limits` or `box`).
    pub initial_error_source: Vec<String>,
    /// `|q̇ᵢ(0)| ≤` this.
    pub initial_velocity: Vec<f64>,
    /// Range of the nominal factor `f` (`H₀ = fH`).
    pub nominal_factor: [f64; 2],
    /// Range of the disturbance's amplitude factor.
    pub disturbance_amplitude: [f64; 2],
    /// Range of the disturbance's frequency factor.
    pub disturbance_frequency: [f64; 2],
}

fn per_coord<const N: usize>(
    v: &Option<PerCoord>,
    file: &str,
    field: &str,
    default: impl Fn(usize) -> f64,
) -> Result<[f64; N], ScenarioError> {
    match v {
        Some(v) => v.to_array::<N>(file, field),
        None => Ok(core::array::from_fn(default)),
    }
}

fn check_range(
    file: &str,
    field: &str,
    r: [f64; 2],
    positive: bool,
) -> Result<[f64; 2], ScenarioError> {
    let ok = r.iter().all(|x| x.is_finite())
        && r[0] <= r[1]
        && if positive { r[0] > 0.0 } else { r[0] >= 0.0 };
    if ok {
        Ok(r)
    } else {
        Err(ScenarioError::invalid(
            file,
            field,
            format!("[{}, {}]", r[0], r[1]),
            if positive {
                "must be [lo, hi] with 0 < lo <= hi"
            } else {
                "must be [lo, hi] with 0 <= lo <= hi"
            },
        ))
    }
}

impl Requirement {
    /// The requirement of scenario `sc` (file `file`) on model `G`, whose reference is `r`.
    pub fn resolve<G: GeneratedModel<N>, const N: usize>(
        sc: &Scenario,
        file: &str,
        r: &Harmonic<N>,
    ) -> Result<Self, ScenarioError> {
        let req = &sc.requirement;
        if let Some(b) = req.budget {
            if !(b.is_finite() && b > 0.0) {
                return Err(ScenarioError::invalid(
                    file,
                    "requirement.budget",
                    b,
                    "must be finite and > 0",
                ));
            }
        }
        let accuracy = per_coord::<N>(&req.accuracy, file, "requirement.accuracy", |_| {
            DEFAULT_ACCURACY
        })?;
        if let Some((i, a)) = accuracy.iter().enumerate().find(|(_, a)| **a <= 0.0) {
            return Err(ScenarioError::invalid(
                file,
                format!("requirement.accuracy[{i}]"),
                a,
                "must be > 0",
            ));
        }
        let torque_limit = torque_limit::<G, N>(req.torque_limit.as_ref(), file)?;
        let torque_rate_limit = match &req.torque_rate_limit {
            None => None,
            Some(v) => Some(positive_values::<N>(
                v,
                file,
                "requirement.torque_rate_limit",
            )?),
        };
        let set = initial_set::<G, N>(sc, file, r, torque_limit.is_some())?;
        let minimum_time = torque_limit
            .as_ref()
            .map(|lim| super::minimum_time::minimum_time::<G, N>(&r.value(0.0), &set.error, lim));
        if let Some(t) = minimum_time.iter().flatten().find(|t| !t.is_finite()) {
            return Err(ScenarioError::invalid(
                file,
                "requirement.torque_limit",
                format!("{:?}", torque_limit.unwrap_or_default()),
                format!("the least time to move through the initial set with it is {t}: the actuators cannot move the robot"),
            ));
        }
        Ok(Self {
            budget: req.budget,
            accuracy: accuracy.to_vec(),
            torque_limit,
            torque_rate_limit,
            minimum_time,
            initial_error: set.error,
            initial_error_source: set.source,
            initial_velocity: set.velocity.to_vec(),
            nominal_factor: check_range(
                file,
                "uncertainty.nominal_factor_range",
                sc.uncertainty.nominal_factor_range,
                true,
            )?,
            disturbance_amplitude: check_range(
                file,
                "disturbance.amplitude_range",
                sc.disturbance.amplitude_range,
                false,
            )?,
            disturbance_frequency: check_range(
                file,
                "disturbance.frequency_range",
                sc.disturbance.frequency_range,
                true,
            )?,
        })
    }
}

/// The torque limit `τ̄` that scenario `sc` (from `file`) states in
/// `requirement.torque_limit`, resolved on the model it names (`"urdf"`: the URDF's
/// `<limit effort>`; by default the model's limits when every coordinate states one);
/// `None` for no limit. The figures draw it
/// (`fxt_paper::plot`); the same rule as [`Requirement::resolve`].
pub fn scenario_torque_limit(sc: &Scenario, file: &str) -> Result<Option<Vec<f64>>, ScenarioError> {
    struct Limit<'a>(&'a Scenario, &'a str);
    impl crate::model::ModelVisitor for Limit<'_> {
        type Output = Result<Option<Vec<f64>>, ScenarioError>;
        fn visit<G: GeneratedModel<N>, const N: usize>(self) -> Self::Output {
            torque_limit::<G, N>(self.0.requirement.torque_limit.as_ref(), self.1)
        }
    }
    crate::model::ModelHandle::resolve(&sc.model)
        .map_err(|e| super::run::unknown_model(file, e))?
        .dispatch(Limit(sc, file))
}

/// `N` finite values > 0 of `field`.
fn positive_values<const N: usize>(
    v: &PerCoord,
    file: &str,
    field: &str,
) -> Result<Vec<f64>, ScenarioError> {
    let t = v.to_array::<N>(file, field)?;
    if let Some((i, x)) = t
        .iter()
        .enumerate()
        .find(|(_, x)| !(x.is_finite() && **x > 0.0))
    {
        return Err(ScenarioError::invalid(
            file,
            format!("{field}[{i}]"),
            x,
            "must be finite and > 0",
        ));
    }
    Ok(t.to_vec())
}

/// The actuator limit of `requirement.torque_limit`: numbers > 0, the model's efforts,
/// none; by default the model's efforts when every coordinate states one.
fn torque_limit<G: GeneratedModel<N>, const N: usize>(
    spec: Option<&TorqueLimitSpec>,
    file: &str,
) -> Result<Option<Vec<f64>>, ScenarioError> {
    Ok(match spec {
        None => G::COORDINATES.iter().map(|c| c.effort).collect(),
        Some(TorqueLimitSpec::Urdf(UrdfKeyword::None)) => None,
        Some(TorqueLimitSpec::Values(v)) => {
            Some(positive_values::<N>(v, file, "requirement.torque_limit")?)
        }
        Some(TorqueLimitSpec::Urdf(UrdfKeyword::Urdf)) => {
            let mut t = Vec::with_capacity(N);
            for c in &G::COORDINATES {
                let Some(e) = c.effort else {
                    return Err(ScenarioError::invalid(
                        file,
                        "requirement.torque_limit",
                        "\"urdf\"",
                        format!("coordinate {:?} has no <limit effort> in the URDF; give numbers instead", c.name),
                    ));
                };
                t.push(e);
            }
            Some(t)
        }
    })
}

/// The initial set of `[initial_set]`, resolved on a model.
struct InitialSet<const N: usize> {
    /// Per coordinate, the initial-error interval.
    error: Vec<[f64; 2]>,
    /// Per coordinate, where it comes from: `"URDF limits"` (about `r(0)`) or `"box"`.
    source: Vec<String>,
    /// The velocity box `|q̇(0)| <= v`.
    velocity: [f64; N],
}

/// The initial set of `[initial_set]`: per coordinate the initial-error interval and
/// where it comes from (URDF limits about `r(0)`, or the box), and the velocity box.
fn initial_set<G: GeneratedModel<N>, const N: usize>(
    sc: &Scenario,
    file: &str,
    r: &Harmonic<N>,
    limited: bool,
) -> Result<InitialSet<N>, ScenarioError> {
    let set = &sc.initial_set;
    let unit = |i: usize| match G::COORDINATES[i].kind {
        CoordinateKind::Angle => 1.0,
        CoordinateKind::Length => 0.1,
    };
    let e_default = if limited {
        DEFAULT_E_BOX_LIMITED
    } else {
        DEFAULT_E_BOX
    };
    let e_box = per_coord::<N>(&set.e_box, file, "initial_set.e_box", |i| {
        e_default * unit(i)
    })?;
    let qd_box = per_coord::<N>(&set.qd_box, file, "initial_set.qd_box", |i| {
        DEFAULT_QD_BOX * unit(i)
    })?;
    for (f, v) in [
        ("initial_set.e_box", &e_box),
        ("initial_set.qd_box", &qd_box),
    ] {
        if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| **x < 0.0) {
            return Err(ScenarioError::invalid(
                file,
                format!("{f}[{i}]"),
                x,
                "must be >= 0",
            ));
        }
    }
    let q0 = r.value(0.0);
    let use_limits = set.limits.unwrap_or(!limited);
    let mut initial_error = Vec::with_capacity(N);
    let mut source = Vec::with_capacity(N);
    for i in 0..N {
        match G::COORDINATES[i].limits.filter(|_| use_limits) {
            Some((lo, hi)) => {
                initial_error.push([lo - q0[i], hi - q0[i]]);
                source.push("URDF limits".to_string());
            }
            None => {
                initial_error.push([-e_box[i], e_box[i]]);
                source.push("box".to_string());
            }
        }
    }
    Ok(InitialSet {
        error: initial_error,
        source,
        velocity: qd_box,
    })
}
