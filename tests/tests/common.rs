//! Shared helpers for the integration tests (included with `mod common;`).
#![allow(dead_code)]
#![allow(clippy::needless_range_loop)] // index loops mirror the matrix formulas

use fxt_control::Dynamics;
use fxt_reference::{Attitude, BaseKind, ReferenceModel};
use nalgebra::DMatrix;
use std::path::PathBuf;

/// Path of a SPART URDF in `tests/models/spart/`.
pub fn spart(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("models/spart")
        .join(file)
}

/// The variant of SPART's `ManiSat_2Arm_2_2.urdf` that the `manisat*` models are generated
/// from (physical tensors with the same planar dynamics; written by build.rs).
pub fn manisat() -> PathBuf {
    PathBuf::from(env!("OUT_DIR_FOR_TESTS")).join("manifests/ManiSat_2Arm_2_2.flat.urdf")
}

/// Path of a file in the repository's model/ folder.
pub fn repo_model(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../model")
        .join(file)
}

pub const FIXED: BaseKind = BaseKind::Fixed { gravity: None };
pub const FIXED_G_Z: BaseKind = BaseKind::Fixed {
    gravity: Some([0.0, 0.0, -9.81]),
};
pub const FIXED_G_Y: BaseKind = BaseKind::Fixed {
    gravity: Some([0.0, -9.81, 0.0]),
};
pub const FF_ACTUATED: BaseKind = BaseKind::FreeFloating {
    attitude: Attitude::Actuated,
};
pub const FF_FREE: BaseKind = BaseKind::FreeFloating {
    attitude: Attitude::Free,
};

pub fn reference(path: PathBuf, base: BaseKind) -> ReferenceModel {
    ReferenceModel::from_urdf_file(&path, base)
        .unwrap_or_else(|e| panic!("reference model {}: {e}", path.display()))
}

pub fn to_dmatrix<const N: usize>(m: &[[f64; N]; N]) -> DMatrix<f64> {
    DMatrix::from_fn(N, N, |i, j| m[i][j])
}

/// max |a − b| / max(|b|_max, tiny)
pub fn rel_err(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    let scale = b.amax().max(1e-300);
    (a - b).amax() / scale
}

/// Check a generated model against the independent numeric reference at `samples`
/// random states: coordinates, H, C, g, the fused H + bias `C q̇ + g` and inverse dynamics
/// to `tol` relative.
pub fn check_against_reference<M: Dynamics<N>, const N: usize>(
    label: &str,
    model: &M,
    reference: &ReferenceModel,
    samples: usize,
    tol: f64,
) {
    assert_eq!(reference.dof(), N, "{label}: DOF");
    let names: Vec<String> = model.coordinates().iter().map(|s| s.to_string()).collect();
    assert_eq!(
        names,
        reference.coordinates(),
        "{label}: coordinate names/order"
    );
    for (k, (q, qd)) in fxt_verify::timing::sample_states::<N>(samples, 42 + N as u64)
        .into_iter()
        .enumerate()
    {
        let h = to_dmatrix(&model.mass_matrix(&q));
        let h_ref = reference.mass_matrix(&q);
        let e = rel_err(&h, &h_ref);
        assert!(
            e <= tol,
            "{label}: H differs by {e:e} (relative) at sample {k}, q = {q:?}\n{h}\n{h_ref}"
        );
        let c = to_dmatrix(&model.coriolis_matrix(&q, &qd));
        let c_ref = reference.coriolis_matrix(&q, &qd);
        let e = rel_err(&c, &c_ref);
        assert!(
            e <= tol,
            "{label}: C differs by {e:e} at sample {k}\n{c}\n{c_ref}"
        );
        let (h2, c2) = model.mass_and_coriolis(&q, &qd);
        assert!(rel_err(&to_dmatrix(&h2), &h_ref) <= tol, "{label}: fused H");
        assert!(rel_err(&to_dmatrix(&c2), &c_ref) <= tol, "{label}: fused C");
        let (h3, b3) = model.mass_and_bias(&q, &qd);
        assert!(
            rel_err(&to_dmatrix(&h3), &h_ref) <= tol,
            "{label}: fused H of H + bias"
        );
        let b_ref = reference.inverse_dynamics(&q, &qd, &[0.0; N]);
        let bscale = b_ref.amax().max(1e-12);
        for i in 0..N {
            assert!(
                (b3[i] - b_ref[i]).abs() <= tol * bscale,
                "{label}: fused bias [{i}] {} vs {}",
                b3[i],
                b_ref[i]
            );
        }
        let g = model.gravity_torque(&q);
        let g_ref = reference.gravity_torque(&q);
        let gscale = g_ref.amax().max(1.0);
        for i in 0..N {
            assert!(
                (g[i] - g_ref[i]).abs() <= tol * gscale,
                "{label}: g[{i}] {} vs {}",
                g[i],
                g_ref[i]
            );
        }
        let qdd: [f64; N] = std::array::from_fn(|i| 0.3 * (i as f64 + 1.0) - q[i] * 0.1);
        let tau = model.inverse_dynamics(&q, &qd, &qdd);
        let tau_ref = reference.inverse_dynamics(&q, &qd, &qdd);
        let tscale = tau_ref.amax().max(1e-12);
        for i in 0..N {
            assert!(
                (tau[i] - tau_ref[i]).abs() <= tol * tscale,
                "{label}: inverse dynamics [{i}] {} vs {}",
                tau[i],
                tau_ref[i]
            );
        }
    }
}

/// One RK4 step of a generated model with constant torque.
pub fn rk4<M: Dynamics<N>, const N: usize>(
    m: &M,
    q: &[f64; N],
    qd: &[f64; N],
    tau: &[f64; N],
    dt: f64,
) -> ([f64; N], [f64; N]) {
    let f = |q: &[f64; N], v: &[f64; N]| {
        m.forward_dynamics(q, v, tau)
            .expect("H is positive definite")
    };
    let add = |a: &[f64; N], b: &[f64; N], s: f64| -> [f64; N] {
        std::array::from_fn(|i| a[i] + s * b[i])
    };
    let a1 = f(q, qd);
    let (q2, v2) = (add(q, qd, 0.5 * dt), add(qd, &a1, 0.5 * dt));
    let a2 = f(&q2, &v2);
    let (q3, v3) = (add(q, &v2, 0.5 * dt), add(qd, &a2, 0.5 * dt));
    let a3 = f(&q3, &v3);
    let (q4, v4) = (add(q, &v3, dt), add(qd, &a3, dt));
    let a4 = f(&q4, &v4);
    let qn = std::array::from_fn(|i| q[i] + dt / 6.0 * (qd[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]));
    let vn =
        std::array::from_fn(|i| qd[i] + dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]));
    (qn, vn)
}

/// Largest values seen while the full and the reduced system run side by side.
pub struct FullVsReduced {
    /// max |linear momentum| / total mass (m/s).
    pub linear: f64,
    /// max |angular momentum| / total mass.
    pub angular: f64,
    /// max |q_reduced(full) − q_reduced(generated)| (rad).
    pub deviation: f64,
    /// max |q̇| over the run, and |q̇| at its end.
    pub max_speed: f64,
    pub final_speed: f64,
}

/// Simulates the reduced generated model `m` and the reference's full unreduced system
/// (base pose included) side by side by RK4 at `dt` for `duration`, from `q(0) = q0` at
/// rest, with the same joint torques `tau(t, i)` only.
pub fn full_vs_reduced<M: Dynamics<N>, const N: usize>(
    m: &M,
    r: &ReferenceModel,
    q0: [f64; N],
    tau: impl Fn(f64, usize) -> f64,
    duration: f64,
    dt: f64,
) -> FullVsReduced {
    let full = r
        .full_model()
        .expect("free-floating model has a full model");
    let (mut qf, mut vf) = full.lift_state(&q0, &[0.0; N]);
    let (mut q, mut qd) = (q0, [0.0; N]);
    let speed = |qd: &[f64; N]| qd.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let mut out = FullVsReduced {
        linear: 0.0,
        angular: 0.0,
        deviation: 0.0,
        max_speed: 0.0,
        final_speed: 0.0,
    };
    let steps = (duration / dt).round() as usize;
    for step in 0..steps {
        let t = step as f64 * dt;
        let tau: [f64; N] = std::array::from_fn(|i| tau(t, i));
        let tau_full = full.lift_force(&tau);
        let (qn, vn) = fxt_reference::rk4_step(
            |q, v| full.forward_dynamics(q, v, tau_full.as_slice()),
            qf.as_slice(),
            vf.as_slice(),
            dt,
        );
        qf = qn;
        vf = vn;
        (q, qd) = rk4(m, &q, &qd, &tau, dt);
        let (x, v) = (qf.as_slice(), vf.as_slice());
        out.linear = out.linear.max(full.linear_momentum(x, v).amax());
        out.angular = out.angular.max(full.angular_momentum(x, v).amax());
        let (qr, _) = full.reduce_state(x, v);
        for i in 0..N {
            out.deviation = out.deviation.max((qr[i] - q[i]).abs());
        }
        out.max_speed = out.max_speed.max(speed(&qd));
    }
    out.final_speed = speed(&qd);
    out.linear /= r.total_mass();
    out.angular /= r.total_mass();
    out
}

/// `mass_and_bias(q, q̇)` equals `(mass_matrix(q), inverse_dynamics(q, q̇, 0))` of the same
/// model to `tol` relative (of each result's largest entry) at `samples` random states.
pub fn check_mass_and_bias<M: Dynamics<N>, const N: usize>(
    label: &str,
    model: &M,
    samples: usize,
    tol: f64,
) {
    for (k, (q, qd)) in fxt_verify::timing::sample_states::<N>(samples, 1812 + N as u64)
        .into_iter()
        .enumerate()
    {
        let (h, b) = model.mass_and_bias(&q, &qd);
        let h_sep = to_dmatrix(&model.mass_matrix(&q));
        let e = rel_err(&to_dmatrix(&h), &h_sep);
        assert!(e <= tol, "{label}: H differs by {e:e} at sample {k}");
        let b_sep = model.inverse_dynamics(&q, &qd, &[0.0; N]);
        let scale = b_sep.iter().fold(1e-300_f64, |m, x| m.max(x.abs()));
        for i in 0..N {
            let e = (b[i] - b_sep[i]).abs() / scale;
            assert!(
                e <= tol,
                "{label}: bias [{i}] {} vs inverse_dynamics(q, q̇, 0) {} ({e:e} relative) at sample {k}",
                b[i],
                b_sep[i]
            );
        }
    }
}
