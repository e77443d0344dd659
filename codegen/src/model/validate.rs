//! Checks of the numbers a URDF gives: finite values within the stated physical ranges,
//! physical masses and inertia tensors. Each failure is an [`Error::Model`] naming the
//! file, the element and the values.
//!
//! The ranges (docs/derivation.md, "Numeric ranges") keep every entry of `H`, `C` and `g`
//! far from overflow for any model of a few dozen bodies: with lengths up to
//! [`MAX_LENGTH`] and masses up to [`MAX_MASS`], `H` entries stay below ~10²⁰. Precision
//! (an ill-conditioned `H`) is checked on the derived dynamics, in `crate::numeric`.

use super::{Base, Robot};
use crate::error::{Error, Result};
use crate::linalg;
use std::path::Path;

/// An [`Error::Model`] for `element` of the URDF at `path`.
pub(super) fn model_error(
    path: &Path,
    element: impl Into<String>,
    message: impl Into<String>,
) -> Error {
    Error::Model {
        path: path.to_path_buf(),
        element: element.into(),
        message: message.into(),
    }
}

/// Largest magnitude of a length (joint origin or centre of mass component), m. The
/// largest space manipulators are tens of metres long (Canadarm2: 17.6 m).
pub const MAX_LENGTH: f64 = 1e4;
/// Largest link mass, kg (the ISS is 4.2·10⁵ kg).
pub const MAX_MASS: f64 = 1e7;
/// Largest magnitude of an inertia component, kg·m²: a body of [`MAX_MASS`] spread over
/// [`MAX_LENGTH`].
pub const MAX_INERTIA: f64 = MAX_MASS * MAX_LENGTH * MAX_LENGTH;
/// Largest magnitude of an `rpy` angle, rad: beyond it the spacing of doubles exceeds
/// 10⁻¹³ rad and the angle no longer names an orientation precisely.
pub const MAX_ANGLE: f64 = 1e3;
/// Largest magnitude of a component of the manifest's `gravity`, m/s² (100 g).
pub const MAX_GRAVITY: f64 = 1e3;

/// Every value of `what` (of `element`) is finite and at most `max` in magnitude;
/// `quantity` names what the range is for, in the message.
pub(super) fn in_range(
    path: &Path,
    element: &str,
    what: &str,
    values: &[f64],
    max: f64,
    quantity: &str,
) -> Result<()> {
    finite(path, element, what, values)?;
    match values.iter().find(|v| v.abs() > max) {
        Some(v) => Err(model_error(
            path,
            element,
            format!(
                "{what} has the value {v:e}, outside the range of a {quantity} (|value| ≤ {max:e})"
            ),
        )),
        None => Ok(()),
    }
}

/// Every value of `what` (an attribute of `element`) is finite.
pub(super) fn finite(path: &Path, element: &str, what: &str, values: &[f64]) -> Result<()> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(model_error(
            path,
            element,
            format!("{what} has a non-finite value {v}"),
        )),
        None => Ok(()),
    }
}

/// A link's `<mass value>`: positive, or (`massless_allowed`: links attached by a fixed
/// joint or to a fixed base, which may be frames without mass) non-negative.
pub(super) fn mass(path: &Path, link: &str, mass: f64, massless_allowed: bool) -> Result<()> {
    if mass > MAX_MASS {
        return Err(model_error(
            path,
            format!("link \"{link}\" <inertial>/<mass>"),
            format!("value {mass:e} is outside the range of a link mass (≤ {MAX_MASS:e} kg)"),
        ));
    }
    if mass < 0.0 || (!massless_allowed && mass <= 0.0) {
        return Err(model_error(
            path,
            format!("link \"{link}\" <inertial>/<mass>"),
            format!(
                "value {mass} must be {}",
                if massless_allowed {
                    "≥ 0 (0 for a massless frame)"
                } else {
                    "> 0"
                }
            ),
        ));
    }
    Ok(())
}

/// Physical consistency of one link's inertia tensor `c = [ixx, ixy, ixz, iyy, iyz, izz]`
/// (about its centre of mass, in its inertia frame), whatever the model reduces to:
/// symmetric positive definite, and its principal moments satisfy the triangle inequality
/// `I₁ + I₂ ≥ I₃` (as MuJoCo's compiler demands too). A planar model's dynamics see only
/// the moment about the plane normal, but a tensor no body can have is an error in the
/// file all the same. A massless frame (`mass = 0`) may have a positive semi-definite
/// tensor.
pub(super) fn inertia_tensor(path: &Path, link: &str, mass: f64, c: &[f64; 6]) -> Result<()> {
    let tensor = [[c[0], c[1], c[2]], [c[1], c[3], c[4]], [c[2], c[4], c[5]]];
    let error = |message: String| {
        model_error(
            path,
            format!("link \"{link}\" <inertial>/<inertia>"),
            message,
        )
    };
    let desc = format!(
        "ixx={} ixy={} ixz={} iyy={} iyz={} izz={}",
        c[0], c[1], c[2], c[3], c[4], c[5]
    );
    let strict = mass > 0.0;
    let e = linalg::symmetric_eigenvalues(&tensor);
    let tol = 1e-12 * e[2].abs().max(1e-300);
    if (strict && e[0] <= tol) || e[0] < -tol {
        return Err(error(format!(
            "{desc} is not positive {}definite (principal moments {:?})",
            if strict { "" } else { "semi-" },
            e
        )));
    }
    if e[0] + e[1] < e[2] - tol {
        return Err(error(format!(
            "{desc} breaks the triangle inequality: principal moments {} + {} < {}",
            e[0], e[1], e[2]
        )));
    }
    Ok(())
}

/// Every moving body (each body with a joint, and a free-floating base) has mass: the sum
/// over the links merged into it is positive.
pub(super) fn body_masses(model: &Robot, path: &Path) -> Result<()> {
    for (k, b) in model.bodies.iter().enumerate() {
        let body_mass: f64 = b
            .parts
            .iter()
            .filter_map(|part| part.inertial.as_ref())
            .map(|inr| model.params[inr.mass.0].value)
            .sum();
        let moving = k > 0 || matches!(model.base, Base::FreeFloating { .. });
        if moving && body_mass <= 0.0 {
            return Err(model_error(
                path,
                format!("link \"{}\"", b.name),
                "moves but the body it belongs to has zero mass",
            ));
        }
    }
    Ok(())
}
