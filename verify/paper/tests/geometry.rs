//! The paper robot's geometry (Table 1's `d₀ = 0.5 m` against `L₀ = 1.0 m` for the distance
//! from the base centre of mass to joint 1), checked through the steady mean torque.
//!
//! Under perfect tracking (`q = q_d` of (44)) the plant `H q̈ + C q̇ = τ + d` (1) needs
//! `τ(t) = H(q_d) q̈_d + C(q_d, q̇_d) q̇_d − d(t)` with `d` of (45); the time average of
//! `|τᵢ|` over 5–30 s is the paper's "average control input" (10.1044, 8.0811, 8.0071 N·m
//! in Case 1) up to the small tracking error, and a fingerprint of the geometry. An
//! independent computation (not FXT's generated code) gives 10.077 / 8.079 / 8.004 N·m for
//! joint 1 at 1.0 m and 8.823 / 8.041 / 8.001 N·m at 0.5 m.
//!
//! Tolerance: 2e-3 N·m. The independent figures are rounded to 1e-3 (±5e-4); the composite
//! Simpson rule on 1 ms steps of this smooth integrand (|τᵢ| stays above 4 N·m, so no kink)
//! is exact to far below that (the test checks it against 2 ms steps). The two geometries
//! differ by 1.25 N·m on the base torque, 600 times the tolerance, so a wrong `L₀` (or a
//! wrong base mass, inertia or link offset) fails here.

use fxt_control::{paper, Dynamics};

/// Start and end of the averaging window (s): the paper's "5 s ~ 30 s".
const WINDOW: (f64, f64) = (5.0, 30.0);

/// Allowed difference from the independent figures (N·m), module docs.
const TOLERANCE: f64 = 2e-3;

/// The paper's average control inputs of Case 1 (N·m).
const PAPER: [f64; 3] = [10.1044, 8.0811, 8.0071];

/// `|τᵢ(t)|` under perfect tracking of (44) against (45), on model `m`.
fn abs_torque<D: Dynamics<3>>(m: &D, t: f64) -> [f64; 3] {
    let r = paper::reference(t);
    let id = m.inverse_dynamics(&r.q, &r.qd, &r.qdd);
    let d = paper::external_disturbance(t);
    core::array::from_fn(|i| (id[i] - d[i]).abs())
}

/// Time average of `|τᵢ|` over [`WINDOW`] by the composite Simpson rule with `n` (even)
/// intervals.
fn mean_abs_torque<D: Dynamics<3>>(m: &D, n: usize) -> [f64; 3] {
    let (a, b) = WINDOW;
    let h = (b - a) / n as f64;
    let mut sum = [0.0; 3];
    for k in 0..=n {
        let w = match k {
            0 => 1.0,
            k if k == n => 1.0,
            k if k % 2 == 1 => 4.0,
            _ => 2.0,
        };
        let tau = abs_torque(m, a + k as f64 * h);
        for i in 0..3 {
            sum[i] += w * tau[i];
        }
    }
    sum.map(|s| s * h / 3.0 / (b - a))
}

fn assert_near(label: &str, ours: [f64; 3], want: [f64; 3], tol: f64) {
    for i in 0..3 {
        assert!(
            (ours[i] - want[i]).abs() <= tol,
            "{label}: coordinate {}: mean |tau| {:.5} N m, expected {:.3} +- {tol}",
            i + 1,
            ours[i],
            want[i]
        );
    }
}

#[test]
fn paper_robot_l0_has_the_independent_steady_mean_torque() {
    let m = fxt_generated::paper_robot_l0::Specialized;
    assert_eq!(
        m.gravity_torque(&[0.1, 0.2, 0.3]),
        [0.0; 3],
        "free-floating: no gravity"
    );
    let ours = mean_abs_torque(&m, 25_000);
    assert_near(
        "paper_robot_l0 (L0 = 1.0 m)",
        ours,
        [10.077, 8.079, 8.004],
        TOLERANCE,
    );
    // The quadrature is converged: halving the steps moves nothing at the tolerance's scale.
    assert_near(
        "paper_robot_l0, 2 ms steps",
        mean_abs_torque(&m, 12_500),
        ours,
        1e-6,
    );
}

#[test]
fn paper_robot_has_the_independent_steady_mean_torque() {
    let ours = mean_abs_torque(&fxt_generated::paper_robot::Specialized, 25_000);
    assert_near(
        "paper_robot (0.5 m)",
        ours,
        [8.823, 8.041, 8.001],
        TOLERANCE,
    );
}

#[test]
fn only_joint1_at_l0_matches_the_papers_base_torque() {
    // The decision of docs/paper-reproduction.md in numbers: at L0 every coordinate is
    // within 0.3 % of the paper; at d0 the base torque is 13 % low.
    let l0 = mean_abs_torque(&fxt_generated::paper_robot_l0::Specialized, 25_000);
    let d0 = mean_abs_torque(&fxt_generated::paper_robot::Specialized, 25_000);
    for i in 0..3 {
        let rel = (l0[i] - PAPER[i]).abs() / PAPER[i];
        assert!(
            rel < 3e-3,
            "L0: coordinate {}: {:.4} vs paper {}",
            i + 1,
            l0[i],
            PAPER[i]
        );
    }
    let base = (d0[0] - PAPER[0]) / PAPER[0];
    assert!(base < -0.1, "d0: base {:.4} vs paper {}", d0[0], PAPER[0]);
}
