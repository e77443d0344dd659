//! The run-time guard of the generated `Params`: the range of each parameter (emitted as
//! `Params::RANGES`, checked by `Model::new` through `fxt_control::params`), and the
//! generation-time promise behind `Model::default()`: the URDF's own values pass the
//! same checks.

use crate::derive::Derivation;
use crate::error::{Error, Result};
use crate::expr::{Env, Id};
use crate::model::{Robot, MAX_INERTIA, MAX_LENGTH, MAX_MASS};

/// `(min, max)` of every parameter, in `Robot::params` order: masses `[0, MAX_MASS]`,
/// inertia components `±MAX_INERTIA`, lengths (centres of mass, joint origins)
/// `±MAX_LENGTH` — the ranges `model::load` checks the URDF against.
pub fn param_ranges(model: &Robot) -> Vec<(f64, f64)> {
    let mut ranges = vec![(-MAX_LENGTH, MAX_LENGTH); model.params.len()];
    let inertials = model
        .bodies
        .iter()
        .flat_map(|b| &b.parts)
        .filter_map(|p| p.inertial.as_ref());
    for inr in inertials {
        ranges[inr.mass.0] = (0.0, MAX_MASS);
        for i in inr.inertia {
            ranges[i.0] = (-MAX_INERTIA, MAX_INERTIA);
        }
    }
    ranges
}

/// The URDF's values in range and the parameter-only subexpressions `derived` (the cache
/// `Model::new` computes) finite at them, so that `Model::new(Params::URDF)` cannot fail.
pub fn check_urdf_params(model: &Robot, parametric: &Derivation, derived: &[Id]) -> Result<()> {
    let values = model.default_values();
    let internal = |message: String| Error::Derivation {
        path: model.urdf_path.clone(),
        message,
    };
    for ((p, v), (min, max)) in model.params.iter().zip(&values).zip(param_ranges(model)) {
        if !(min..=max).contains(v) {
            return Err(internal(format!(
                "{} = {v} is outside its range [{min:e}, {max:e}]",
                p.doc
            )));
        }
    }
    let zeros = vec![0.0; parametric.dof];
    let env = Env {
        params: &values,
        q: &zeros,
        qd: &zeros,
        qdd: &zeros,
        tau: &zeros,
    };
    let cache = parametric.graph.evaluate(derived, &env);
    match cache.iter().position(|x| !x.is_finite()) {
        Some(k) => Err(internal(format!(
            "the model's parameter-only subexpression {k} is {} with the URDF's values: the dynamics are undefined (is every mass zero?)",
            cache[k]
        ))),
        None => Ok(()),
    }
}
