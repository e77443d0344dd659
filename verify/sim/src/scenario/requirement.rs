//! The requirement a gain set is synthesised for and certified against, resolved for one
//! model: settling budget `T`, accuracy `ε`, torque limit, and the classes of initial
//! states, uncertainty and disturbance that certificates sample from.
//!
//! **Initial set (defaults from the model).** `q(0)` lies within the URDF's joint limits
//! where it states them, so `e(0) ∈ [lower − q_d(0), upper − q_d(0)]`; elsewhere (base
//! coordinates, continuous joints, joints without `<limit>`) `|e(0)| ≤ 1 rad` (0.1 m for
//! prismatic joints). `|q̇(0)| ≤ 0.1 rad/s` (0.01 m/s). `[initial_set]` overrides both.

use super::{PerCoord, Scenario, ScenarioError, TorqueLimitSpec, DEFAULT_ACCURACY};
use fxt_control::{CoordinateKind, GeneratedModel, Harmonic};
use serde::{Deserialize, Serialize};

/// `|e(0)|` box where no joint limit applies (rad; a tenth for lengths, m).
pub const DEFAULT_E_BOX: f64 = 1.0;
/// `|q̇(0)|` box (rad/s; a tenth for lengths, m/s).
pub const DEFAULT_QD_BOX: f64 = 0.1;

/// A requirement for a model's `N` coordinates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Requirement {
    /// Settling budget `T` (s), if one is required.
    pub budget: Option<f64>,
    /// Accuracy `εᵢ` (rad or m): `|eᵢ(t)| ≤ εᵢ` for `t ≥ T`.
    pub accuracy: Vec<f64>,
    /// Torque limit `τ̄ᵢ` (N·m or N), if any.
    pub torque_limit: Option<Vec<f64>>,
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
        let (initial_error, source, qd_box) = initial_set::<G, N>(sc, file, r)?;
        Ok(Self {
            budget: req.budget,
            accuracy: accuracy.to_vec(),
            torque_limit,
            initial_error,
            initial_error_source: source,
            initial_velocity: qd_box.to_vec(),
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

/// The torque limit of `requirement.torque_limit`: numbers > 0, or the URDF's efforts.
fn torque_limit<G: GeneratedModel<N>, const N: usize>(
    spec: Option<&TorqueLimitSpec>,
    file: &str,
) -> Result<Option<Vec<f64>>, ScenarioError> {
    Ok(match spec {
        None => None,
        Some(TorqueLimitSpec::Values(v)) => {
            let t = v.to_array::<N>(file, "requirement.torque_limit")?;
            if let Some((i, x)) = t.iter().enumerate().find(|(_, x)| **x <= 0.0) {
                return Err(ScenarioError::invalid(
                    file,
                    format!("requirement.torque_limit[{i}]"),
                    x,
                    "must be > 0",
                ));
            }
            Some(t.to_vec())
        }
        Some(TorqueLimitSpec::Urdf(_)) => {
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

/// The initial set of `[initial_set]`: per coordinate the initial-error interval and
/// where it comes from (URDF limits about `r(0)`, or the box), and the velocity box.
fn initial_set<G: GeneratedModel<N>, const N: usize>(
    sc: &Scenario,
    file: &str,
    r: &Harmonic<N>,
) -> Result<(Vec<[f64; 2]>, Vec<String>, [f64; N]), ScenarioError> {
    let set = &sc.initial_set;
    let unit = |i: usize| match G::COORDINATES[i].kind {
        CoordinateKind::Angle => 1.0,
        CoordinateKind::Length => 0.1,
    };
    let e_box = per_coord::<N>(&set.e_box, file, "initial_set.e_box", |i| {
        DEFAULT_E_BOX * unit(i)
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
    let use_limits = set.limits.unwrap_or(true);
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
    Ok((initial_error, source, qd_box))
}
