//! What a certificate may claim: whether the set-up is one the paper's proof covers
//! ([`Kind`]), which proof applies to the runs ([`Proof`], [`select_proof`]), and what of
//! the loop that ran the proof does not cover ([`not_covered`]).
//!
//! **Set-ups** (docs/bounds.md, "What a certificate covers"):
//!
//! | set-up | kind | why |
//! |---|---|---|
//! | NFTSMC (21) + FASMDOB (8)–(11), surface `derivative` | `certificate` | Theorems 1–2 |
//! | `controller.observer_surface = "as-printed"` | `simulation_only` | Theorem 1's (A2) `σ = T̂ − T` needs `dê/dt` in (9) |
//! | `observer = "fasmdob-fixed-gain"` | `simulation_only` | (A3)–(A5) use the adaptive law (11) for `χ̂` |
//! | `observer = "ftdob"` or `"none"` | `simulation_only` | Theorem 2 rests on Theorem 1's `T_v` and region of FASMDOB |
//! | `law = "ftc"` or `"fxtntsmc"` | refused | neither the bounds nor the gain file are about these laws |
//!
//! A sampled loop (zero-order hold) and the estimated `q̈` are certificates: the proof is
//! about the continuous loop with the plant's `q̈`, so those parts are listed in
//! `not_covered` and measured only.

use fxt_sim::scenario::{AccelKind, LawKind, ModeKind, ObserverKind, Scenario, SurfaceKind};
use serde::{Deserialize, Serialize};

/// `kind` of a certificate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// The set-up is one the proof covers: the bounds and the guarantee are claims.
    #[default]
    Certificate,
    /// The set-up is outside the proof: the sweep's measurements only, no bound claims, and
    /// `ok` is false (it never reads as a passing certificate).
    SimulationOnly,
}

/// `proof` of a certificate: which proof the runs are checked against.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Proof {
    /// The commanded torque stayed within its limits on every run (or there is no limit):
    /// the proven chain (Theorems 1–2, the accuracy chain) holds from `t = 0`.
    #[default]
    Unsaturated,
    /// Some run commanded more than its limit: the chain is applied from each run's last
    /// saturation instant, and each run is checked against that.
    AfterSaturation,
    /// No proof applies ([`Kind::SimulationOnly`]).
    None,
}

/// What the proof covers of a certificate's scenario.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Coverage {
    /// [`Kind::SimulationOnly`] when `outside_proof` names a reason.
    pub kind: Kind,
    /// Why the set-up is outside the proof ([`outside_proof`]).
    pub outside_proof: Option<String>,
    /// The parts of the loop the proof does not cover ([`not_covered`]).
    pub not_covered: Vec<String>,
}

impl Coverage {
    /// The coverage of scenario `sc` (the baselines are refused before this).
    pub fn of(sc: &Scenario) -> Self {
        let outside = outside_proof(sc);
        Self {
            kind: if outside.is_some() {
                Kind::SimulationOnly
            } else {
                Kind::Certificate
            },
            outside_proof: outside,
            not_covered: not_covered(sc),
        }
    }
}

/// Why scenario `sc`'s controller is outside the proof, or `None` when the proof covers it.
/// The baseline laws are not handled here: [`crate::certify_model`] refuses them outright.
pub fn outside_proof(sc: &Scenario) -> Option<String> {
    let c = &sc.controller;
    match c.observer {
        ObserverKind::Fasmdob => {}
        ObserverKind::FasmdobFixedGain => {
            return Some(
                "observer = \"fasmdob-fixed-gain\": Theorem 1's proof (A3)-(A5) uses the adaptive law (11) for the switching gain".into(),
            )
        }
        ObserverKind::Ftdob | ObserverKind::None => {
            return Some(format!(
                "observer = \"{}\": Theorem 2 rests on FASMDOB's fixed-time bound T_v and region (Theorem 1)",
                if c.observer == ObserverKind::Ftdob { "ftdob" } else { "none" }
            ))
        }
    }
    (c.observer_surface == SurfaceKind::AsPrinted).then(|| {
        "controller.observer_surface = \"as-printed\": Theorem 1 proves the surface with dê/dt in (9) ((A2): sigma = T_hat - T), not (9) as printed".into()
    })
}

/// Whether scenario `sc`'s law is one of the baselines, which no certificate covers.
pub fn is_baseline(sc: &Scenario) -> bool {
    sc.controller.law != LawKind::Nftsmc
}

/// The parts of the loop that ran which the proof (a continuous-time loop with the plant's
/// `q̈`) does not cover; they are measured by the sweep only.
pub fn not_covered(sc: &Scenario) -> Vec<String> {
    let mut v = Vec::new();
    if sc.simulation.mode == ModeKind::Sampled {
        v.push(format!(
            "sampling: zero-order hold at {} Hz",
            sc.simulation.rate_hz
        ));
    }
    let z = &sc.sensors;
    if z.quantization.is_some() {
        v.push(format!(
            "encoder quantization (step {})",
            z.quantization
                .as_ref()
                .map(ToString::to_string)
                .unwrap_or_default()
        ));
    }
    if z.noise_q.is_some() || z.noise_qd.is_some() {
        v.push("measurement noise on q and q̇".into());
    }
    if sc.requirement.torque_rate_limit.is_some() {
        v.push("the actuator rate limit".into());
    }
    if sc.controller.acceleration == AccelKind::Estimated {
        v.push(format!(
            "q̈ estimate: low-passed difference of sampled q̇ (cutoff {} Hz)",
            sc.controller.acceleration_cutoff_hz
        ));
    }
    v
}

/// The proof that applies to a sweep, from each finished run's last saturation instant
/// (`saturation_ends`, 0 for a run whose applied torque always equalled the commanded one:
/// [`crate::saturation_end`]) and whether the plant has a torque limit.
/// [`Proof::Unsaturated`] when no run saturated, else [`Proof::AfterSaturation`]; with the
/// reason.
pub fn select_proof(
    saturation_ends: impl IntoIterator<Item = f64>,
    limit: Option<&[f64]>,
) -> (Proof, String) {
    if limit.is_none() {
        return (
            Proof::Unsaturated,
            "unsaturated: the plant has no torque limit, so the proven chain holds from t = 0"
                .into(),
        );
    }
    let (mut over, mut latest) = (0usize, 0.0f64);
    for t in saturation_ends {
        if t > 0.0 {
            over += 1;
            latest = latest.max(t);
        }
    }
    if over == 0 {
        (
            Proof::Unsaturated,
            "unsaturated: the commanded torque stayed within the limit on every run, so the proven chain holds from t = 0".into(),
        )
    } else {
        (
            Proof::AfterSaturation,
            format!("after_saturation: {over} run(s) saturated an actuator (the last at {latest:.4} s); the proven chain is applied from each run's last saturation instant, and each run is checked against it"),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    /// The proof follows the runs' saturation: none saturated, unsaturated; one did,
    /// after_saturation with its count and instant; no limit, unsaturated.
    fn the_proof_follows_the_saturation() {
        assert_eq!(select_proof([0.0, 0.0], None).0, Proof::Unsaturated);
        assert_eq!(select_proof([0.0, 0.0], Some(&[1.0])).0, Proof::Unsaturated);
        let (p, why) = select_proof([0.0, 0.25], Some(&[1.0]));
        assert_eq!(p, Proof::AfterSaturation);
        assert!(why.contains("1 run(s)") && why.contains("0.2500"), "{why}");
    }

    #[test]
    fn sampling_and_the_estimate_are_not_covered() {
        let mut sc = Scenario::default();
        assert!(not_covered(&sc).is_empty());
        assert_eq!(outside_proof(&sc), None);
        sc.simulation.mode = ModeKind::Sampled;
        sc.controller.acceleration = AccelKind::Estimated;
        let v = not_covered(&sc);
        assert!(
            v[0].starts_with("sampling") && v[1].starts_with("q̈ estimate"),
            "{v:?}"
        );
        sc.controller.observer_surface = SurfaceKind::AsPrinted;
        assert!(outside_proof(&sc).unwrap().contains("as-printed"));
        for o in [
            ObserverKind::FasmdobFixedGain,
            ObserverKind::Ftdob,
            ObserverKind::None,
        ] {
            sc.controller.observer = o;
            assert!(outside_proof(&sc).is_some(), "{o:?}");
        }
    }
}
