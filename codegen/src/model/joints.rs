//! Reading one `<joint>`: its origin (a structural rotation and three offset parameters),
//! its motion (revolute, prismatic, or fixed and merged), its unit axis and its `<limit>`.

use super::params::{ParamTable, Rotations};
use super::validate::{self, model_error, MAX_ANGLE, MAX_LENGTH};
use super::{names::sanitize, JointKind, JointLimits, ParamId};
use crate::error::Result;
use crate::linalg::{self, Mat3, Vec3};
use std::path::Path;

/// The element name used in messages, e.g. `joint "elbow"`.
pub(super) fn element(j: &urdf_rs::Joint) -> String {
    format!("joint \"{}\"", j.name)
}

/// A joint's `<origin>`: the rotation of the joint frame in its parent link's frame, and
/// the offset's components as parameters.
pub(super) struct Origin {
    pub rotation: Mat3,
    pub xyz: [ParamId; 3],
}

/// Read and check `<origin>`, adding its offset to the parameter table.
pub(super) fn origin(
    path: &Path,
    j: &urdf_rs::Joint,
    params: &mut ParamTable,
    rotations: &mut Rotations,
) -> Result<Origin> {
    let el = element(j);
    let (xyz, rpy) = (&j.origin.xyz.0, &j.origin.rpy.0);
    validate::in_range(path, &el, "<origin xyz>", xyz, MAX_LENGTH, "length (m)")?;
    validate::in_range(path, &el, "<origin rpy>", rpy, MAX_ANGLE, "angle (rad)")?;
    let rotation = rotations.rpy(format!("{el} <origin rpy>"), &j.origin.rpy.0);
    let field = sanitize(&j.name);
    let xyz = [0, 1, 2].map(|k| {
        let axis = ["x", "y", "z"][k];
        params.add(
            format!("{field}_origin_{axis}"),
            format!("joint \"{}\" origin {axis} (m)", j.name),
            j.origin.xyz.0[k],
        )
    });
    Ok(Origin { rotation, xyz })
}

/// The joint's motion; `None` for a fixed joint, whose child is merged into the parent
/// body. Floating, planar and spherical joints are not supported inside the arm.
pub(super) fn motion(path: &Path, j: &urdf_rs::Joint) -> Result<Option<JointKind>> {
    use urdf_rs::JointType as T;
    let unsupported = match j.joint_type {
        T::Revolute | T::Continuous => return Ok(Some(JointKind::Revolute)),
        T::Prismatic => return Ok(Some(JointKind::Prismatic)),
        T::Fixed => return Ok(None),
        T::Floating => "floating",
        T::Planar => "planar",
        T::Spherical => "spherical",
    };
    Err(model_error(
        path,
        element(j),
        format!(
            "type \"{unsupported}\" is not supported inside the arm (only revolute, continuous, prismatic and fixed; the base's own motion is set by the manifest's `base`)"
        ),
    ))
}

/// `<axis xyz>` normalised; a zero vector is an error. Components so large that the
/// norm overflows (`1e200`) are first scaled by the largest.
pub(super) fn unit_axis(path: &Path, j: &urdf_rs::Joint) -> Result<Vec3> {
    let el = element(j);
    validate::finite(path, &el, "<axis xyz>", &j.axis.xyz.0)?;
    let mut a = j.axis.xyz.0;
    if !linalg::norm(&a).is_finite() {
        let largest = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        a = a.map(|x| x / largest);
    }
    let n = linalg::norm(&a);
    if n < 1e-12 {
        let a = j.axis.xyz.0;
        return Err(model_error(
            path,
            el,
            format!("<axis xyz=\"{} {} {}\"> is a zero vector", a[0], a[1], a[2]),
        ));
    }
    Ok([a[0] / n, a[1] / n, a[2] / n])
}

/// The `<limit>` of a movable joint. URDF requires `<limit>` on revolute and prismatic
/// joints, but a missing element reads as all zeros, so `lower = upper` (and a
/// non-positive effort or velocity) means "not stated". Values must be finite, and
/// `lower ≤ upper`.
pub(super) fn limits(path: &Path, j: &urdf_rs::Joint) -> Result<JointLimits> {
    let l = &j.limit;
    let err = |message: String| model_error(path, element(j), message);
    for (name, v) in [
        ("lower", l.lower),
        ("upper", l.upper),
        ("effort", l.effort),
        ("velocity", l.velocity),
    ] {
        if !v.is_finite() {
            return Err(err(format!(
                "<limit {name}=\"{v}\"> is not a finite number"
            )));
        }
    }
    if l.lower > l.upper {
        return Err(err(format!(
            "<limit lower=\"{}\" upper=\"{}\">: lower is above upper",
            l.lower, l.upper
        )));
    }
    let limited = j.joint_type != urdf_rs::JointType::Continuous && l.lower < l.upper;
    Ok(JointLimits {
        position: limited.then_some((l.lower, l.upper)),
        effort: (l.effort > 0.0).then_some(l.effort),
        velocity: (l.velocity > 0.0).then_some(l.velocity),
    })
}
