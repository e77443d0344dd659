//! Planar detection: a model whose joints all move in one plane is reduced to the planar
//! base coordinates (x, y, θ) and its dynamics see only the in-plane quantities.

use super::{JointKind, Offset, Plane, Robot};
use crate::linalg::{self, Vec3};

/// Numeric value of an offset list.
fn offset_value(model: &Robot, offs: &[Offset]) -> Vec3 {
    let mut p = [0.0; 3];
    for o in offs {
        let v = o.xyz.map(|id| model.params[id.0].value);
        let r = linalg::mat_vec(&o.rotation, &v);
        for k in 0..3 {
            p[k] += r[k];
        }
    }
    p
}

/// The plane of a planar model, if it is one: every revolute axis ∥ n̂ (the first
/// revolute axis), every prismatic axis ⊥ n̂, every joint offset ⊥ n̂ — all in the base
/// frame at q = 0, with tolerance 1e-9. The in-plane basis is `u` (the base's x axis
/// projected into the plane, or its y axis when x is nearly ∥ n̂) and `w = n̂ × u`.
pub(super) fn detect_plane(model: &Robot) -> Option<Plane> {
    const TOL: f64 = 1e-9;
    // Orientation of every body frame in the base frame at q = 0.
    let mut rot = vec![linalg::IDENTITY; model.bodies.len()];
    let mut normal: Option<Vec3> = None;
    for (k, b) in model.bodies.iter().enumerate().skip(1) {
        let j = b.joint.as_ref().expect("joint");
        let parent = b.parent.expect("parent");
        rot[k] = linalg::mat_mul(&rot[parent], &j.rotation);
        let axis = linalg::mat_vec(&rot[k], &j.axis);
        if j.kind == JointKind::Revolute && normal.is_none() {
            normal = Some(axis);
        }
    }
    let n = normal?;
    for (k, b) in model.bodies.iter().enumerate().skip(1) {
        let j = b.joint.as_ref().expect("joint");
        let axis = linalg::mat_vec(&rot[k], &j.axis);
        match j.kind {
            JointKind::Revolute => {
                if linalg::norm(&linalg::cross(&axis, &n)) > TOL {
                    return None;
                }
            }
            JointKind::Prismatic => {
                if linalg::dot(&axis, &n).abs() > TOL {
                    return None;
                }
            }
        }
        // Joint offset, in the base frame.
        let parent = b.parent.expect("parent");
        let off = linalg::mat_vec(&rot[parent], &offset_value(model, &j.translation));
        if linalg::dot(&off, &n).abs() > TOL * (1.0 + linalg::norm(&off)) {
            return None;
        }
    }
    let xb = [1.0, 0.0, 0.0];
    let e = if linalg::dot(&xb, &n).abs() > 0.9 {
        [0.0, 1.0, 0.0]
    } else {
        xb
    };
    let d = linalg::dot(&e, &n);
    let u0 = [e[0] - d * n[0], e[1] - d * n[1], e[2] - d * n[2]];
    let nu = linalg::norm(&u0);
    let u = u0.map(|x| x / nu);
    let w = linalg::cross(&n, &u);
    Some(Plane { normal: n, u, w })
}
