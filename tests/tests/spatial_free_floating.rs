//! Spatial free-floating models (issue 3): the generalized inertia H* = Hm − H0mᵀ H0⁻¹ H0m
//! and its Christoffel C* agree with the reference's independent full 6 + n model reduced
//! by a Schur complement; the full unreduced system keeps zero linear and angular
//! momentum and follows the reduced joint trajectory; the momentum map and the
//! generalized Jacobians agree with the reference's own momentum solve and kinematics.
#![allow(clippy::needless_range_loop)] // index loops mirror the matrix formulas

mod common;
use common::*;
use fxt_control::Dynamics;
use nalgebra::{Matrix3, Vector3};

const TOL: f64 = 1e-9;

#[test]
fn floating_7dof_matches_reference() {
    use fxt_tests::floating_7dof as m;
    let r = reference(spart("floating_7dof_manipulator.urdf"), FF_FREE);
    check_against_reference::<_, { m::DOF }>("floating_7dof", &m::Specialized, &r, 20, TOL);
    check_against_reference::<_, { m::DOF }>(
        "floating_7dof/Model",
        &m::Model::default(),
        &r,
        5,
        TOL,
    );
}

/// SPART's 7-DOF file with its rounded quarter and half turns (`1.5708`, `1.570796`,
/// `3.1416`) read as exact (`angle_tolerance = 1e-5`), against the reference on the same
/// file with those angles written exactly.
#[test]
fn floating_7dof_with_angle_tolerance_matches_exact_angles() {
    use fxt_tests::floating_7dof_snapped as m;
    let text = std::fs::read_to_string(spart("floating_7dof_manipulator.urdf")).unwrap();
    let exact = exact_quarter_turns(&text);
    assert_ne!(exact, text);
    let r = fxt_reference::ReferenceModel::from_urdf_str(&exact, FF_FREE).unwrap();
    check_against_reference::<_, { m::DOF }>("floating_7dof_snapped", &m::Specialized, &r, 20, TOL);
    // As written, the file's model differs from the exact-angle one by more than TOL.
    let literal = reference(spart("floating_7dof_manipulator.urdf"), FF_FREE);
    let q = [0.3, -0.2, 0.5, 0.1, -0.4, 0.6, 0.2];
    let (a, b) = (r.mass_matrix(&q), literal.mass_matrix(&q));
    let worst = (0..7)
        .flat_map(|i| (0..7).map(move |j| (i, j)))
        .map(|(i, j)| (a[(i, j)] - b[(i, j)]).abs() / a[(i, i)].abs().max(a[(j, j)].abs()))
        .fold(0.0, f64::max);
    assert!(worst > 1e-7, "{worst}");
}

/// The URDF text with SPART's rounded π/2 and π replaced by exact values.
fn exact_quarter_turns(text: &str) -> String {
    let (q, p) = (
        std::f64::consts::FRAC_PI_2.to_string(),
        std::f64::consts::PI.to_string(),
    );
    text.replace("1.570796", &q)
        .replace("1.5708", &q)
        .replace("3.1416", &p)
}

#[test]
fn sc_3dof_matches_reference() {
    use fxt_tests::sc_3dof as m;
    let r = reference(spart("SC_3DoF.urdf"), FF_FREE);
    check_against_reference::<_, { m::DOF }>("sc_3dof", &m::Specialized, &r, 20, TOL);
}

#[test]
fn dual_iiwa_matches_reference() {
    use fxt_tests::dual_iiwa as m;
    let r = reference(spart("2_iiwa_base.urdf"), FF_FREE);
    check_against_reference::<_, { m::DOF }>("dual_iiwa", &m::Specialized, &r, 8, TOL);
}

/// Full 6 + n system (reference; base pose by position and ZYX Euler angles) against the
/// reduced generated model, from rest, joint torques only: (max |linear and angular
/// momentum| / total mass, max joint deviation, final speed).
fn run_full<M: Dynamics<N>, const N: usize>(m: &M, urdf: &str, dt: f64) -> (f64, f64, f64) {
    let r = reference(spart(urdf), FF_FREE);
    let q0: [f64; N] = std::array::from_fn(|i| 0.15 * (i as f64) - 0.4);
    let tau = |t: f64, i: usize| (0.5 + 0.2 * i as f64) * (3.0 * t + i as f64).sin();
    let run = full_vs_reduced(m, &r, q0, tau, 0.8, dt);
    assert!(
        run.final_speed > 0.05,
        "the torques must move the arm (speed {})",
        run.final_speed
    );
    (run.linear.max(run.angular), run.deviation, run.final_speed)
}

fn check_full_vs_reduced<M: Dynamics<N>, const N: usize>(m: &M, urdf: &str) {
    let (p1, d1, _) = run_full(m, urdf, 4e-3);
    let (p2, d2, speed) = run_full(m, urdf, 2e-3);
    assert!(p2 < 1e-8 * speed.max(1.0), "{urdf}: momentum / mass {p2:e}");
    assert!(
        p2 < 1e-14 || p1 / p2 > 8.0,
        "{urdf}: momentum error not O(dt⁴): {p1:e} → {p2:e}"
    );
    assert!(
        d2 < 1e-7,
        "{urdf}: full and reduced joint trajectories differ by {d2:e}"
    );
    assert!(
        d2 < 1e-13 || d1 / d2 > 8.0,
        "{urdf}: deviation not O(dt⁴): {d1:e} → {d2:e}"
    );
}

#[test]
fn sc_3dof_full_system_conserves_momentum_and_matches() {
    check_full_vs_reduced::<_, 3>(&fxt_tests::sc_3dof::Specialized, "SC_3DoF.urdf");
}

#[test]
fn floating_7dof_full_system_conserves_momentum_and_matches() {
    check_full_vs_reduced::<_, 7>(
        &fxt_tests::floating_7dof::Specialized,
        "floating_7dof_manipulator.urdf",
    );
}

fn skew_inverse(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    ) * 0.5
}

#[test]
fn momentum_map_and_generalized_jacobians_match_reference() {
    use fxt_tests::floating_7dof as m;
    let r = reference(spart("floating_7dof_manipulator.urdf"), FF_FREE);
    let full = r.full_model().unwrap();
    for (q, qd) in fxt_verify::timing::sample_states::<{ m::DOF }>(5, 3) {
        // Base twist: the reference solves zero momentum itself (lift_state); at zero base
        // attitude its Euler rates are the base angular velocity.
        let (_, vf) = full.lift_state(&q, &qd);
        let (w0, v0) = m::Specialized.base_twist(&q, &qd);
        let coords = full.coordinates();
        let idx = |name: &str| coords.iter().position(|c| c.ends_with(name)).unwrap();
        let ref_v0 = [vf[idx(":x")], vf[idx(":y")], vf[idx(":z")]];
        let ref_w0 = [vf[idx(":roll")], vf[idx(":pitch")], vf[idx(":yaw")]];
        for a in 0..3 {
            assert!(
                (v0[a] - ref_v0[a]).abs() < 1e-9 * (1.0 + ref_v0[a].abs()),
                "v0[{a}] {} vs {}",
                v0[a],
                ref_v0[a]
            );
            assert!(
                (w0[a] - ref_w0[a]).abs() < 1e-9 * (1.0 + ref_w0[a].abs()),
                "ω0[{a}] {} vs {}",
                w0[a],
                ref_w0[a]
            );
        }
        // Leaf link twist = base motion + relative motion from finite differences of the
        // reference's forward kinematics.
        let jac = m::Specialized.generalized_jacobians(&q);
        for (leaf, j) in m::LEAF_LINKS.iter().zip(jac.iter()) {
            let h = 1e-6;
            let qp: Vec<f64> = (0..m::DOF).map(|i| q[i] + h * qd[i]).collect();
            let qm: Vec<f64> = (0..m::DOF).map(|i| q[i] - h * qd[i]).collect();
            let (r0, p0) = r.link_pose(&q, leaf).unwrap();
            let (rp, pp) = r.link_pose(&qp, leaf).unwrap();
            let (rm, pm) = r.link_pose(&qm, leaf).unwrap();
            let rdot = (rp - rm) / (2.0 * h);
            let w_rel = skew_inverse(&(rdot * r0.transpose()));
            let p_rel = (pp - pm) / (2.0 * h);
            let w0v = Vector3::from(w0);
            let w = w0v + w_rel;
            let v = Vector3::from(v0) + w0v.cross(&p0) + p_rel;
            let mut twist = [0.0; 6];
            for row in 0..6 {
                twist[row] = (0..m::DOF).map(|c| j[row][c] * qd[c]).sum();
            }
            for a in 0..3 {
                assert!(
                    (twist[a] - w[a]).abs() < 1e-7,
                    "{leaf}: ω[{a}] {} vs {}",
                    twist[a],
                    w[a]
                );
                assert!(
                    (twist[3 + a] - v[a]).abs() < 1e-7,
                    "{leaf}: v[{a}] {} vs {}",
                    twist[3 + a],
                    v[a]
                );
            }
        }
    }
}

#[test]
fn floating_base_twist_is_the_inherent_base_twist_and_none_for_a_fixed_base() {
    use fxt_tests::floating_7dof as m;
    let par = m::Model::default();
    for (q, qd) in fxt_verify::timing::sample_states::<{ m::DOF }>(5, 3) {
        assert_eq!(
            m::Specialized.floating_base_twist(&q, &qd),
            Some(m::Specialized.base_twist(&q, &qd))
        );
        assert_eq!(
            par.floating_base_twist(&q, &qd),
            Some(par.base_twist(&q, &qd))
        );
        // Wrappers forward it: a uniformly scaled model has the same momentum map.
        let cache = fxt_control::StageCache::new();
        let wrapped =
            fxt_control::Scaled::new(fxt_control::Shared::new(m::Specialized, &cache), 0.8)
                .unwrap();
        assert_eq!(
            wrapped.floating_base_twist(&q, &qd),
            Some(m::Specialized.base_twist(&q, &qd))
        );
    }
    use fxt_tests::iiwa as f;
    for (q, qd) in fxt_verify::timing::sample_states::<{ f::DOF }>(2, 3) {
        assert_eq!(f::Specialized.floating_base_twist(&q, &qd), None);
        assert_eq!(f::Model::default().floating_base_twist(&q, &qd), None);
    }
}

#[test]
fn dual_arm_has_one_jacobian_per_arm() {
    assert_eq!(
        fxt_tests::dual_iiwa::LEAF_LINKS,
        ["lbr_iiwa_link_7", "lbr_iiwa_link_7_2"]
    );
    assert_eq!(fxt_tests::floating_7dof::LEAF_LINKS, ["Link_7"]);
}
