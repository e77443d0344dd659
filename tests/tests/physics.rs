//! Physics tests: energy conservation in free motion, and for free-floating models the
//! full unreduced system (from the reference: base position, attitude and joints, no
//! reduction) keeps zero linear momentum and follows the same joint trajectory as the
//! reduced generated model.
#![allow(clippy::needless_range_loop)] // index loops mirror the matrix formulas

mod common;
use common::*;
use fxt_control::Dynamics;

fn energy_drift<M: Dynamics<N>, const N: usize>(m: &M, seconds: f64, dt: f64) -> f64 {
    let mut q: [f64; N] = std::array::from_fn(|i| 0.3 * (i as f64) - 0.4);
    let mut qd: [f64; N] = std::array::from_fn(|i| 0.8 - 0.25 * (i as f64));
    let e0 = m.kinetic_energy(&q, &qd);
    let tau = [0.0; N];
    let steps = (seconds / dt).round() as usize;
    let mut worst = 0.0f64;
    for _ in 0..steps {
        (q, qd) = rk4(m, &q, &qd, &tau, dt);
        worst = worst.max((m.kinetic_energy(&q, &qd) - e0).abs() / e0);
    }
    worst
}

#[test]
fn energy_is_conserved_in_free_motion() {
    // RK4 at dt = 1e-3 over 2 s: the drift is the integrator's (O(dt⁴)); a wrong C (not
    // the Christoffel one, or a sign error) breaks conservation at O(1).
    let cases: [(&str, f64); 5] = [
        (
            "paper_robot",
            energy_drift::<_, 3>(&fxt_generated::paper_robot::Specialized, 2.0, 1e-3),
        ),
        (
            "iiwa",
            energy_drift::<_, 7>(&fxt_tests::iiwa::Specialized, 2.0, 1e-3),
        ),
        (
            "floating_planar_4dof",
            energy_drift::<_, 5>(&fxt_tests::floating_planar_4dof::Specialized, 2.0, 1e-3),
        ),
        (
            "floating_planar_4dof_free",
            energy_drift::<_, 4>(
                &fxt_tests::floating_planar_4dof_free::Specialized,
                2.0,
                1e-3,
            ),
        ),
        (
            "manisat",
            energy_drift::<_, 5>(&fxt_tests::manisat::Specialized, 2.0, 1e-3),
        ),
    ];
    for (name, drift) in cases {
        assert!(drift < 1e-8, "{name}: relative energy drift {drift:e}");
    }
}

/// Run at dt and dt/2. Zero momentum is a property of the exact flow, so what remains is
/// RK4's truncation error: it must be tiny and shrink like dt⁴ (by > 8× when halving dt).
/// Returns (momentum/mass at dt, joint deviation at dt, max speed).
fn momentum_and_agreement<M: Dynamics<N>, const N: usize>(
    m: &M,
    urdf: std::path::PathBuf,
    base: fxt_reference::BaseKind,
) -> (f64, f64, f64) {
    let r = reference(urdf, base);
    let q0: [f64; N] = std::array::from_fn(|i| 0.2 * (i as f64) - 0.3);
    // Joint torques only (the base attitude torque, if actuated, is a torque on the base).
    let tau = |t: f64, i: usize| (1.5 + i as f64) * (2.0 * t + i as f64).sin();
    let run1 = full_vs_reduced(m, &r, q0, tau, 1.5, 2e-3);
    let run2 = full_vs_reduced(m, &r, q0, tau, 1.5, 1e-3);
    let (p1, dev1, speed) = (run1.linear, run1.deviation, run1.max_speed);
    let (p2, dev2) = (run2.linear, run2.deviation);
    assert!(
        speed > 0.1,
        "the torques must actually move the robot (max speed {speed})"
    );
    assert!(
        p2 < 1e-8 * speed,
        "linear momentum / total mass = {p2:e} m/s at joint speeds up to {speed} rad/s"
    );
    assert!(
        p2 < 1e-14 || p1 / p2 > 8.0,
        "momentum error does not shrink like dt⁴: {p1:e} → {p2:e}"
    );
    assert!(
        dev2 < 1e-8,
        "reduced and full joint trajectories differ by {dev2:e} rad"
    );
    assert!(
        dev2 < 1e-13 || dev1 / dev2 > 8.0,
        "trajectory difference does not shrink like dt⁴: {dev1:e} → {dev2:e}"
    );
    (p2, dev2, speed)
}

#[test]
fn paper_robot_full_system_keeps_zero_linear_momentum() {
    momentum_and_agreement::<_, 3>(
        &fxt_generated::paper_robot::Specialized,
        repo_model("paper_robot.urdf"),
        FF_ACTUATED,
    );
}

#[test]
fn floating_planar_full_system_keeps_zero_linear_momentum() {
    momentum_and_agreement::<_, 5>(
        &fxt_tests::floating_planar_4dof::Specialized,
        spart("floating_planar_4dof_manipulator.urdf"),
        FF_ACTUATED,
    );
}

#[test]
fn floating_planar_full_system_in_free_attitude_mode() {
    momentum_and_agreement::<_, 4>(
        &fxt_tests::floating_planar_4dof_free::Specialized,
        spart("floating_planar_4dof_manipulator.urdf"),
        FF_FREE,
    );
}

#[test]
fn manisat_full_system_keeps_zero_momentum() {
    momentum_and_agreement::<_, 5>(&fxt_tests::manisat::Specialized, manisat(), FF_ACTUATED);
    momentum_and_agreement::<_, 4>(&fxt_tests::manisat_free::Specialized, manisat(), FF_FREE);
}
