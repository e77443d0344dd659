//! The generated dynamics agree with the independent numeric reference
//! (`fxt_reference`: its own URDF reading, kinematics, Schur reduction and
//! dual-number Christoffel symbols) to 1e-9 relative, for both the parametrised `Model`
//! (default parameters) and the `Specialized` variant.
#![allow(clippy::needless_range_loop)] // index loops mirror the matrix formulas

mod common;
use common::*;

const TOL: f64 = 1e-9;
const SAMPLES: usize = 25;

#[test]
fn paper_robot_matches_reference() {
    use fxt_generated::paper_robot as m;
    let r = reference(repo_model("paper_robot.urdf"), FF_ACTUATED);
    check_against_reference::<_, { m::DOF }>(
        "paper_robot/Specialized",
        &m::Specialized,
        &r,
        SAMPLES,
        TOL,
    );
    check_against_reference::<_, { m::DOF }>(
        "paper_robot/Model",
        &m::Model::default(),
        &r,
        SAMPLES,
        TOL,
    );
}

#[test]
fn paper_robot_l0_matches_reference() {
    // The paper robot with joint 1 at Table 1's L0 = 1.0 m (docs/paper-reproduction.md).
    use fxt_generated::paper_robot_l0 as m;
    let r = reference(repo_model("paper_robot_l0.urdf"), FF_ACTUATED);
    check_against_reference::<_, { m::DOF }>(
        "paper_robot_l0/Specialized",
        &m::Specialized,
        &r,
        SAMPLES,
        TOL,
    );
}

#[test]
fn paper_robot_check_values() {
    // Issue 2: H(0,0,0) to 4 decimals.
    use fxt_control::Dynamics;
    let h = fxt_generated::paper_robot::Specialized.mass_matrix(&[0.0; 3]);
    let expected = [
        [33.5423, 12.6170, 4.1809],
        [12.6170, 9.8511, 3.5426],
        [4.1809, 3.5426, 2.2021],
    ];
    for i in 0..3 {
        for j in 0..3 {
            assert!(
                (h[i][j] - expected[i][j]).abs() < 5e-5,
                "H[{i}][{j}] = {}",
                h[i][j]
            );
        }
    }
}

#[test]
fn iiwa_fixed_matches_reference() {
    use fxt_tests::iiwa as m;
    let r = reference(spart("kuka_iiwa.urdf"), FIXED);
    check_against_reference::<_, { m::DOF }>("iiwa/Specialized", &m::Specialized, &r, SAMPLES, TOL);
    check_against_reference::<_, { m::DOF }>("iiwa/Model", &m::Model::default(), &r, SAMPLES, TOL);
}

#[test]
fn iiwa_with_gravity_matches_reference() {
    use fxt_tests::iiwa_gravity as m;
    let r = reference(spart("kuka_iiwa.urdf"), FIXED_G_Z);
    check_against_reference::<_, { m::DOF }>("iiwa_gravity", &m::Specialized, &r, SAMPLES, TOL);
    check_against_reference::<_, { m::DOF }>(
        "iiwa_gravity/Model",
        &m::Model::default(),
        &r,
        5,
        TOL,
    );
}

#[test]
fn fixed_planar_with_gravity_matches_reference() {
    use fxt_tests::fixed_planar_4dof as m;
    let r = reference(spart("fixed_planar_4dof_manipulator.urdf"), FIXED_G_Y);
    check_against_reference::<_, { m::DOF }>(
        "fixed_planar_4dof",
        &m::Specialized,
        &r,
        SAMPLES,
        TOL,
    );
}

/// A tree with two root joints on a fixed base, with gravity: the generator derives H, C
/// and the velocity terms with the root joints held at zero (they do not depend on them)
/// and gravity with the true root angles; the reference uses the full kinematics at random
/// states, root angles included.
#[test]
fn fixed_dual_arm_tree_with_gravity_matches_reference() {
    use fxt_control::Dynamics;
    use fxt_tests::manisat_fixed as m;
    let r = reference(manisat(), FIXED_G_Y);
    check_against_reference::<_, { m::DOF }>("manisat_fixed", &m::Specialized, &r, SAMPLES, TOL);
    check_against_reference::<_, { m::DOF }>(
        "manisat_fixed/Model",
        &m::Model::default(),
        &r,
        SAMPLES,
        TOL,
    );
    // The root joints' angles change gravity but not H.
    assert_eq!(m::COORDINATES, ["JA", "JB", "JC", "JD"]);
    let q0 = [0.1, -0.2, 0.3, 0.4];
    let q1 = [1.1, -0.2, -0.7, 0.4];
    assert_eq!(
        m::Specialized.mass_matrix(&q0),
        m::Specialized.mass_matrix(&q1)
    );
    assert_ne!(
        m::Specialized.gravity_torque(&q0),
        m::Specialized.gravity_torque(&q1)
    );
}

#[test]
fn floating_planar_4dof_matches_reference() {
    use fxt_tests::floating_planar_4dof as m;
    let r = reference(spart("floating_planar_4dof_manipulator.urdf"), FF_ACTUATED);
    check_against_reference::<_, { m::DOF }>(
        "floating_planar_4dof",
        &m::Specialized,
        &r,
        SAMPLES,
        TOL,
    );
    check_against_reference::<_, { m::DOF }>(
        "floating_planar_4dof/Model",
        &m::Model::default(),
        &r,
        SAMPLES,
        TOL,
    );
}

#[test]
fn floating_planar_4dof_free_attitude_matches_reference() {
    use fxt_tests::floating_planar_4dof_free as m;
    let r = reference(spart("floating_planar_4dof_manipulator.urdf"), FF_FREE);
    check_against_reference::<_, { m::DOF }>(
        "floating_planar_4dof_free",
        &m::Specialized,
        &r,
        SAMPLES,
        TOL,
    );
    check_against_reference::<_, { m::DOF }>(
        "floating_planar_4dof_free/Model",
        &m::Model::default(),
        &r,
        SAMPLES,
        TOL,
    );
}

#[test]
fn manisat_dual_arm_tree_matches_reference() {
    use fxt_tests::manisat as m;
    let r = reference(manisat(), FF_ACTUATED);
    check_against_reference::<_, { m::DOF }>("manisat", &m::Specialized, &r, SAMPLES, TOL);
    check_against_reference::<_, { m::DOF }>(
        "manisat/Model",
        &m::Model::default(),
        &r,
        SAMPLES,
        TOL,
    );
}

#[test]
fn manisat_free_attitude_matches_reference() {
    use fxt_tests::manisat_free as m;
    let r = reference(manisat(), FF_FREE);
    check_against_reference::<_, { m::DOF }>("manisat_free", &m::Specialized, &r, SAMPLES, TOL);
}

#[test]
fn parametric_model_follows_changed_parameters() {
    // The same compiled code serves other link parameters: change masses and lengths and
    // compare with a reference built from a URDF carrying the same numbers.
    use fxt_generated::paper_robot as m;
    let p = m::Params {
        link1_mass: 5.5,
        link2_com_x: 0.35,
        joint2_origin_x: 1.2,
        base_izz: 20.0,
        ..m::Params::default()
    };
    let text = std::fs::read_to_string(repo_model("paper_robot.urdf")).unwrap();
    let text = text
        .replacen("<mass value=\"4.0\"/>", "<mass value=\"5.5\"/>", 1)
        .replacen(
            "<origin xyz=\"1.0 0 0\" rpy=\"0 0 0\"/>",
            "<origin xyz=\"1.2 0 0\" rpy=\"0 0 0\"/>",
            1,
        )
        .replacen("izz=\"16.67\"", "izz=\"20.0\"", 1);
    // link2's COM is the second `<origin xyz="0.5 0 0"` inside an inertial: replace the last.
    let idx = text.rfind("<origin xyz=\"0.5 0 0\"").unwrap();
    let text = format!(
        "{}<origin xyz=\"0.35 0 0\"{}",
        &text[..idx],
        &text[idx + "<origin xyz=\"0.5 0 0\"".len()..]
    );
    let r = fxt_reference::ReferenceModel::from_urdf_str(&text, FF_ACTUATED).unwrap();
    check_against_reference::<_, { m::DOF }>(
        "paper_robot/changed params",
        &m::Model::new(p).unwrap(),
        &r,
        SAMPLES,
        TOL,
    );
    // ... and it is not the default model any more.
    use fxt_control::Dynamics;
    let h0 = m::Specialized.mass_matrix(&[0.0; 3]);
    let h1 = m::Model::new(p).unwrap().mass_matrix(&[0.0; 3]);
    assert!((h0[0][0] - h1[0][0]).abs() > 0.1);
}

#[test]
fn nominal_model_scales_inertia_exactly() {
    // The paper's nominal model H0 = 0.8 H, C0 = 0.8 C.
    use fxt_control::Dynamics;
    use fxt_generated::paper_robot as m;
    let nominal = m::Model::new(m::Params::default().with_inertia_scaled(0.8)).unwrap();
    for (q, qd) in fxt_verify::timing::sample_states::<3>(10, 7) {
        let (h, c) = m::Specialized.mass_and_coriolis(&q, &qd);
        let (h0, c0) = nominal.mass_and_coriolis(&q, &qd);
        for i in 0..3 {
            for j in 0..3 {
                assert!((h0[i][j] - 0.8 * h[i][j]).abs() <= 1e-12 * h[0][0]);
                assert!((c0[i][j] - 0.8 * c[i][j]).abs() <= 1e-12 * (1.0 + c[i][j].abs()));
            }
        }
    }
}

/// `Model::new` refuses parameters that are not finite, out of range, or that make a
/// parameter-only subexpression non-finite, instead of returning a model that computes
/// NaN; `GeneratedModel::parametric` also refuses a wrong count.
#[test]
fn model_new_refuses_hostile_params() {
    use fxt_control::{GeneratedModel, ParamsError};
    use fxt_generated::paper_robot as m;
    let p = m::Params::default();
    let nan = m::Params {
        link1_mass: f64::NAN,
        ..p
    };
    assert!(matches!(
        m::Model::new(nan).unwrap_err(),
        ParamsError::NotFinite {
            field: "link1_mass",
            ..
        }
    ));
    let far = m::Params {
        link2_com_x: 1e200,
        ..p
    };
    let e = m::Model::new(far).unwrap_err();
    assert!(
        e.to_string()
            .contains("link2_com_x` = 1e200 is outside its range"),
        "{e}"
    );
    assert!(matches!(
        m::Model::new(p.with_inertia_scaled(-1.0)),
        Err(ParamsError::OutOfRange { .. })
    ));
    assert!(m::Model::new(p.with_inertia_scaled(f64::INFINITY)).is_err());
    // Every mass zero: the free-floating reduction divides by the total mass.
    let massless = m::Params {
        base_mass: 0.0,
        link1_mass: 0.0,
        link2_mass: 0.0,
        ..p
    };
    assert!(matches!(
        m::Model::new(massless),
        Err(ParamsError::Derived { .. })
    ));
    assert_eq!(
        m::Generated::parametric(&[1.0; 2], 1.0).unwrap_err(),
        ParamsError::Count {
            expected: m::PARAM_COUNT,
            found: 2
        }
    );
    assert!(m::Generated::parametric(m::Generated::URDF_PARAMS, 0.8).is_ok());
}
