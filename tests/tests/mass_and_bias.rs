//! The fused `mass_and_bias(q, q̇) = (H, C q̇ + g)` (paper eq. (1)) agrees with the separate
//! calls `(mass_matrix(q), inverse_dynamics(q, q̇, 0))` of the same generated model to
//! 1e-12 relative, for both variants of the paper robot, the KUKA iiwa with gravity and
//! SPART's 7-DOF free-floating arm. (The comparison with the independent reference
//! `fxt_reference` is in `check_against_reference`, which every reference test runs.)

mod common;
use common::check_mass_and_bias;

const TOL: f64 = 1e-12;
const SAMPLES: usize = 200;

#[test]
fn paper_robot_mass_and_bias_equals_separate_calls() {
    use fxt_generated::paper_robot as m;
    check_mass_and_bias::<_, { m::DOF }>("paper_robot/Specialized", &m::Specialized, SAMPLES, TOL);
    check_mass_and_bias::<_, { m::DOF }>("paper_robot/Model", &m::Model::default(), SAMPLES, TOL);
}

#[test]
fn iiwa_gravity_mass_and_bias_equals_separate_calls() {
    use fxt_tests::iiwa_gravity as m;
    check_mass_and_bias::<_, { m::DOF }>("iiwa_gravity/Specialized", &m::Specialized, SAMPLES, TOL);
    check_mass_and_bias::<_, { m::DOF }>("iiwa_gravity/Model", &m::Model::default(), SAMPLES, TOL);
}

#[test]
fn floating_7dof_mass_and_bias_equals_separate_calls() {
    use fxt_tests::floating_7dof as m;
    check_mass_and_bias::<_, { m::DOF }>(
        "floating_7dof/Specialized",
        &m::Specialized,
        SAMPLES,
        TOL,
    );
    check_mass_and_bias::<_, { m::DOF }>("floating_7dof/Model", &m::Model::default(), SAMPLES, TOL);
}

/// The nominal model `Scaled` and the per-state cache `Shared` answer with the inner
/// model's fused call, scaled.
#[test]
fn scaled_and_shared_forward_mass_and_bias() {
    use fxt_tests::iiwa_gravity as m;
    let cache = fxt_control::StageCache::new();
    let nominal = fxt_control::Scaled::new(fxt_control::Shared::new(m::Specialized, &cache), 0.8)
        .expect("a positive factor");
    let plain = fxt_control::Scaled::new(m::Specialized, 0.8).expect("a positive factor");
    for (q, qd) in fxt_verify::timing::sample_states::<{ m::DOF }>(20, 3) {
        let (h, b) = fxt_control::Dynamics::mass_and_bias(&nominal, &q, &qd);
        let (h0, b0) = fxt_control::Dynamics::mass_and_bias(&plain, &q, &qd);
        assert_eq!(h, h0);
        assert_eq!(b, b0);
    }
}
