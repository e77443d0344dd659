//! Unit tests of the reference dynamics.
//!
//! The SPART test URDFs are read by path from `tests/models/spart/` of the repository.
//! A missing file fails the test.

use std::path::PathBuf;

use nalgebra::{DMatrix, DVector, Vector3};
use num_dual::Dual64;

use super::kinematics::{forward_kinematics, locked_mass_matrix, schur_complement};
use super::tree::Motion;
use super::*;

// ---------------------------------------------------------------- helpers

const G: [f64; 3] = [0.0, 0.0, -9.81];

/// Path of a SPART test model in `tests/models/spart/`. A missing model fails the test:
/// these checks must not silently pass.
fn spart(name: &str) -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/models/spart");
    let p = dir.join(name);
    assert!(p.is_file(), "test model {} not found", p.display());
    Some(p)
}

fn load(name: &str, base: BaseKind) -> Option<ReferenceModel> {
    spart(name).map(|p| {
        ReferenceModel::from_urdf_file(&p, base)
            .unwrap_or_else(|e| panic!("loading {}: {e}", p.display()))
    })
}

const FREE: BaseKind = BaseKind::FreeFloating {
    attitude: Attitude::Free,
};
const ACTUATED: BaseKind = BaseKind::FreeFloating {
    attitude: Attitude::Actuated,
};

/// The paper's planar robot (same as model/paper_robot.urdf should be).
fn paper_robot_urdf() -> String {
    r#"<?xml version="1.0"?>
<robot name="paper_robot">
  <link name="base">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="40"/>
      <inertia ixx="16.67" ixy="0" ixz="0" iyy="16.67" iyz="0" izz="16.67"/></inertial>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="10"/>
  </joint>
  <link name="link1">
    <inertial><origin xyz="0.5 0 0" rpy="0 0 0"/><mass value="4"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="1.5" iyz="0" izz="1.5"/></inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="10"/>
  </joint>
  <link name="link2">
    <inertial><origin xyz="0.5 0 0" rpy="0 0 0"/><mass value="3"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="1.5" iyz="0" izz="1.5"/></inertial>
  </link>
</robot>"#
        .to_owned()
}

/// A spatial tree with revolute, continuous, prismatic (unnormalised axis) and fixed joints,
/// rotated origins, rotated inertial frames and full inertia tensors. The joints are listed
/// so that file order (j_rev, j_cont, j_pri) differs from depth-first order
/// (j_rev, j_pri, j_cont).
fn mixed_urdf() -> String {
    r#"<robot name="mixed">
  <link name="base">
    <inertial><origin xyz="0.1 -0.05 0.02" rpy="0.1 0.2 0.3"/><mass value="12"/>
      <inertia ixx="2.0" ixy="0.1" ixz="-0.05" iyy="1.5" iyz="0.08" izz="1.8"/></inertial>
  </link>
  <link name="l1">
    <inertial><origin xyz="0.2 0.05 0.1" rpy="0.3 -0.2 0.5"/><mass value="3"/>
      <inertia ixx="0.05" ixy="0.004" ixz="0.002" iyy="0.04" iyz="-0.003" izz="0.03"/></inertial>
  </link>
  <link name="l1b">
    <inertial><origin xyz="0.0 0.1 0.0" rpy="0 0 0"/><mass value="0.5"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>
  </link>
  <link name="l2">
    <inertial><origin xyz="0.1 0.0 -0.05" rpy="0.4 0.1 -0.3"/><mass value="1.5"/>
      <inertia ixx="0.02" ixy="-0.001" ixz="0.003" iyy="0.03" iyz="0.001" izz="0.025"/></inertial>
  </link>
  <link name="l3">
    <inertial><origin xyz="0.15 0.02 0.03" rpy="0 0.3 0"/><mass value="2"/>
      <inertia ixx="0.03" ixy="0.002" ixz="0" iyy="0.02" iyz="0.001" izz="0.04"/></inertial>
  </link>
  <joint name="j_rev" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0.3 0.1 0.2" rpy="0.2 -0.4 0.7"/><axis xyz="0.2 0.3 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="j_fix" type="fixed">
    <parent link="l1"/><child link="l1b"/>
    <origin xyz="0.4 0.0 0.1" rpy="0.5 0.1 -0.2"/>
  </joint>
  <joint name="j_cont" type="continuous">
    <parent link="l1"/><child link="l3"/>
    <origin xyz="0.0 0.2 0.3" rpy="-0.3 0.6 0.1"/><axis xyz="1 0 0.5"/>
  </joint>
  <joint name="j_pri" type="prismatic">
    <parent link="l1b"/><child link="l2"/>
    <origin xyz="0.1 0.1 0.0" rpy="0.0 0.3 0.2"/><axis xyz="1 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>"#
        .to_owned()
}

/// Two-link planar arm on a fixed base, for the closed-form check.
fn double_pendulum_urdf() -> String {
    r#"<robot name="dp">
  <link name="world"/>
  <joint name="q1" type="revolute">
    <parent link="world"/><child link="a"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <link name="a">
    <inertial><origin xyz="0.4 0 0"/><mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
  </link>
  <joint name="q2" type="revolute">
    <parent link="a"/><child link="b"/>
    <origin xyz="1.0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <link name="b">
    <inertial><origin xyz="0.3 0 0"/><mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial>
  </link>
</robot>"#
        .to_owned()
}

/// Deterministic pseudo-random numbers in [-1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    fn vec(&mut self, n: usize, scale: f64) -> Vec<f64> {
        (0..n).map(|_| scale * self.next()).collect()
    }
}

fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0, |a, &x| a.max(x.abs()))
}

/// All test models that are available: (label, model).
fn all_models() -> Vec<(String, ReferenceModel)> {
    let mut v = vec![
        (
            "paper (FF actuated)".to_owned(),
            ReferenceModel::from_urdf_str(&paper_robot_urdf(), ACTUATED).unwrap(),
        ),
        (
            "paper (FF free)".to_owned(),
            ReferenceModel::from_urdf_str(&paper_robot_urdf(), FREE).unwrap(),
        ),
        (
            "mixed (fixed, gravity)".to_owned(),
            ReferenceModel::from_urdf_str(&mixed_urdf(), BaseKind::Fixed { gravity: Some(G) })
                .unwrap(),
        ),
        (
            "mixed (FF free)".to_owned(),
            ReferenceModel::from_urdf_str(&mixed_urdf(), FREE).unwrap(),
        ),
    ];
    let files: [(&str, BaseKind); 8] = [
        ("kuka_iiwa.urdf", BaseKind::Fixed { gravity: Some(G) }),
        (
            "fixed_planar_4dof_manipulator.urdf",
            BaseKind::Fixed { gravity: None },
        ),
        ("floating_planar_4dof_manipulator.urdf", ACTUATED),
        ("floating_planar_4dof_manipulator.urdf", FREE),
        ("ManiSat_2Arm_2_2.urdf", ACTUATED),
        ("floating_7dof_manipulator.urdf", FREE),
        ("SC_3DoF.urdf", FREE),
        ("2_iiwa_base.urdf", FREE),
    ];
    for (f, b) in files {
        if let Some(m) = load(f, b) {
            v.push((format!("{f} ({b:?})"), m));
        }
    }
    v
}

/// Simulates `steps` RK4 steps of `q̈ = f(t, q, q̇)`, returning the states at every step.
fn simulate<F>(
    f: F,
    q0: &[f64],
    qd0: &[f64],
    dt: f64,
    steps: usize,
) -> Vec<(DVector<f64>, DVector<f64>)>
where
    F: Fn(f64, &[f64], &[f64]) -> DVector<f64>,
{
    let mut out = Vec::with_capacity(steps + 1);
    let mut q = DVector::from_column_slice(q0);
    let mut qd = DVector::from_column_slice(qd0);
    out.push((q.clone(), qd.clone()));
    for s in 0..steps {
        // torques held constant over a step (evaluated at its start)
        let t = s as f64 * dt;
        let (qn, qdn) = rk4_step(|a, b| f(t, a, b), q.as_slice(), qd.as_slice(), dt);
        q = qn;
        qd = qdn;
        out.push((q.clone(), qd.clone()));
    }
    out
}

// ---------------------------------------------------------------- check values

#[test]
fn paper_robot_check_value() {
    let m = ReferenceModel::from_urdf_str(&paper_robot_urdf(), ACTUATED).unwrap();
    assert!(m.is_planar());
    assert_eq!(m.dof(), 3);
    assert_eq!(m.coordinates(), ["base:theta", "joint1", "joint2"]);
    let h = m.mass_matrix(&[0.0, 0.0, 0.0]);
    let expected = DMatrix::from_row_slice(
        3,
        3,
        &[
            33.5423, 12.6170, 4.1809, //
            12.6170, 9.8511, 3.5426, //
            4.1809, 3.5426, 2.2021,
        ],
    );
    let err = max_abs(&(&h - &expected));
    assert!(err < 5.1e-5, "H(0) = {h} expected {expected} (err {err})");
    // independent of the base attitude coordinate
    let h2 = m.mass_matrix(&[1.3, 0.0, 0.0]);
    assert!(max_abs(&(&h2 - &h)) < 1e-12);
    let c = m.coriolis_matrix(&[0.4, 0.3, -0.7], &[0.0, 0.0, 0.0]);
    assert_eq!(max_abs(&c), 0.0);
}

#[test]
fn paper_robot_file_matches_the_table_1_robot() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../model/paper_robot.urdf");
    let file = ReferenceModel::from_urdf_file(&path, ACTUATED).unwrap();
    let ours = ReferenceModel::from_urdf_str(&paper_robot_urdf(), ACTUATED).unwrap();
    assert_eq!(file.dof(), 3);
    let mut rng = Rng(7);
    for _ in 0..5 {
        let q = rng.vec(3, 3.0);
        let d = max_abs(&(file.mass_matrix(&q) - ours.mass_matrix(&q)));
        assert!(
            d < 1e-3,
            "{} differs from the brief's robot by {d}",
            path.display()
        );
    }
}

#[test]
fn double_pendulum_closed_form() {
    let g = 9.81;
    let m = ReferenceModel::from_urdf_str(
        &double_pendulum_urdf(),
        BaseKind::Fixed {
            gravity: Some([0.0, -g, 0.0]),
        },
    )
    .unwrap();
    let (m1, m2, l1, lc1, lc2, i1, i2) = (2.0, 1.5, 1.0, 0.4, 0.3, 0.1, 0.05);
    let mut rng = Rng(11);
    for _ in 0..10 {
        let q = rng.vec(2, 3.0);
        let qd = rng.vec(2, 2.0);
        let c2 = q[1].cos();
        let h11 = i1 + i2 + m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2);
        let h12 = i2 + m2 * (lc2 * lc2 + l1 * lc2 * c2);
        let h22 = i2 + m2 * lc2 * lc2;
        let hx = DMatrix::from_row_slice(2, 2, &[h11, h12, h12, h22]);
        let s = -m2 * l1 * lc2 * q[1].sin();
        let cx = DMatrix::from_row_slice(2, 2, &[s * qd[1], s * (qd[0] + qd[1]), -s * qd[0], 0.0]);
        let g1 = (m1 * lc1 + m2 * l1) * g * q[0].cos() + m2 * lc2 * g * (q[0] + q[1]).cos();
        let g2 = m2 * lc2 * g * (q[0] + q[1]).cos();
        assert!(max_abs(&(m.mass_matrix(&q) - &hx)) < 1e-13);
        assert!(max_abs(&(m.coriolis_matrix(&q, &qd) - &cx)) < 1e-13);
        let gt = m.gravity_torque(&q);
        assert!(
            (gt[0] - g1).abs() < 1e-12 && (gt[1] - g2).abs() < 1e-12,
            "{gt}"
        );
    }
}

// ---------------------------------------------------------------- structural properties

#[test]
fn mass_matrix_symmetric_positive_definite() {
    let mut rng = Rng(1);
    for (label, m) in all_models() {
        for _ in 0..3 {
            let q = rng.vec(m.dof(), 2.0);
            let h = m.mass_matrix(&q);
            let scale = max_abs(&h);
            assert!(scale > 0.0, "{label}: H = 0");
            assert!(
                max_abs(&(&h - h.transpose())) <= 1e-14 * scale,
                "{label}: H not symmetric"
            );
            let eig = h.clone().symmetric_eigen().eigenvalues;
            assert!(
                eig.min() > 1e-10 * scale,
                "{label}: H not PD, eigenvalues {eig}"
            );
        }
    }
}

#[test]
fn hdot_minus_2c_is_skew() {
    let mut rng = Rng(2);
    for (label, m) in all_models() {
        let q = rng.vec(m.dof(), 2.0);
        let qd = rng.vec(m.dof(), 1.5);
        let hdot = m.mass_matrix_derivative(&q, &qd);
        let c = m.coriolis_matrix(&q, &qd);
        let n = &hdot - &c * 2.0;
        let skew_err = max_abs(&(&n + n.transpose()));
        let scale = max_abs(&hdot).max(1e-300);
        assert!(
            skew_err <= 1e-12 * scale,
            "{label}: Ḣ − 2C not skew ({skew_err} vs {scale})"
        );
        // and Ḣ = C + Cᵀ
        assert!(
            max_abs(&(&hdot - &c - c.transpose())) <= 1e-12 * scale,
            "{label}"
        );
    }
}

/// The dual-number derivative is the derivative (central differences agree).
#[test]
fn dual_derivatives_match_finite_differences() {
    let mut rng = Rng(3);
    for (label, m) in all_models() {
        let q = rng.vec(m.dof(), 2.0);
        let dir = rng.vec(m.dof(), 1.0);
        let hdot = m.mass_matrix_derivative(&q, &dir);
        let eps = 1e-6;
        let qp: Vec<f64> = q.iter().zip(&dir).map(|(a, b)| a + eps * b).collect();
        let qm: Vec<f64> = q.iter().zip(&dir).map(|(a, b)| a - eps * b).collect();
        let fd = (m.mass_matrix(&qp) - m.mass_matrix(&qm)) / (2.0 * eps);
        let scale = max_abs(&m.mass_matrix(&q));
        assert!(
            max_abs(&(&fd - &hdot)) <= 1e-7 * scale,
            "{label}: dual {hdot} vs fd {fd}"
        );
    }
}

/// `C q̇ = Ḣ q̇ − ½ ∂(q̇ᵀ H q̇)/∂q` — the Lagrangian form of the velocity terms.
#[test]
fn coriolis_vector_matches_lagrangian_form() {
    let mut rng = Rng(4);
    for (label, m) in all_models() {
        let q = rng.vec(m.dof(), 2.0);
        let qd = DVector::from_vec(rng.vec(m.dof(), 1.5));
        let cq = m.coriolis_matrix(&q, qd.as_slice()) * &qd;
        let dh = m.mass_matrix_partials(&q);
        let hdot: DMatrix<f64> = dh
            .iter()
            .zip(qd.iter())
            .fold(DMatrix::zeros(m.dof(), m.dof()), |a, (d, &v)| a + d * v);
        let grad = DVector::from_fn(m.dof(), |k, _| 0.5 * qd.dot(&(&dh[k] * &qd)));
        let lag = hdot * &qd - grad;
        let scale = lag.amax().max(1e-300);
        assert!(
            (&cq - &lag).amax() <= 1e-12 * scale,
            "{label}: {cq} vs {lag}"
        );
    }
}

#[test]
fn gravity_is_gradient_of_potential() {
    let mut rng = Rng(5);
    for (label, m) in all_models() {
        let q = rng.vec(m.dof(), 2.0);
        let g = m.gravity_torque(&q);
        let num: Vec<f64> = (0..m.dof())
            .map(|k| {
                let x: Vec<Dual64> = q
                    .iter()
                    .enumerate()
                    .map(|(i, &v)| Dual64::new(v, if i == k { 1.0 } else { 0.0 }))
                    .collect();
                m.potential::<Dual64>(&x).eps
            })
            .collect();
        let num = DVector::from_vec(num);
        assert!(
            (&g - &num).amax() <= 1e-12 * g.amax().max(1.0),
            "{label}: g {g} vs dU/dq {num}"
        );
        if !matches!(m.base_kind(), BaseKind::Fixed { gravity: Some(_) }) {
            assert_eq!(g.amax(), 0.0, "{label}");
        }
    }
}

// ---------------------------------------------------------------- Newton–Euler cross-check

/// Recursive Newton–Euler inverse dynamics of a fixed-base tree, written independently of the
/// Lagrangian code (shares only the forward kinematics).
fn rnea(
    m: &ReferenceModel,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    gravity: Vector3<f64>,
) -> DVector<f64> {
    let tree = &m.tree;
    let kin = forward_kinematics(tree, q);
    let nb = tree.bodies.len();
    let z = Vector3::zeros();
    let (mut w, mut al, mut ao) = (vec![z; nb], vec![z; nb], vec![z; nb]);
    ao[0] = -gravity; // gravity as a fictitious base acceleration
    for k in 1..nb {
        let body = &tree.bodies[k];
        let p = body.parent.unwrap();
        let r = kin.pos[k] - kin.pos[p];
        let a_pt = ao[p] + al[p].cross(&r) + w[p].cross(&w[p].cross(&r));
        match (body.motion, body.coord) {
            (Motion::Fixed, _) => {
                w[k] = w[p];
                al[k] = al[p];
                ao[k] = a_pt;
            }
            (Motion::Revolute, Some(c)) => {
                let a = kin.axis[c];
                w[k] = w[p] + a * qd[c];
                al[k] = al[p] + a * qdd[c] + w[p].cross(&(a * qd[c]));
                ao[k] = a_pt;
            }
            (Motion::Prismatic, Some(c)) => {
                let a = kin.axis[c];
                w[k] = w[p];
                al[k] = al[p];
                ao[k] = a_pt + a * qdd[c] + w[p].cross(&(a * qd[c])) * 2.0;
            }
            _ => unreachable!(),
        }
    }
    let (mut f, mut n) = (vec![z; nb], vec![z; nb]);
    let mut tau = DVector::zeros(tree.n_joints());
    for k in (0..nb).rev() {
        let body = &tree.bodies[k];
        let rc = kin.com[k] - kin.pos[k];
        let ac = ao[k] + al[k].cross(&rc) + w[k].cross(&w[k].cross(&rc));
        let fk = ac * body.mass;
        let i = kin.inertia[k];
        let nk = i * al[k] + w[k].cross(&(i * w[k]));
        f[k] += fk;
        n[k] += nk + rc.cross(&fk);
        if let Some(c) = body.coord {
            tau[c] = match body.motion {
                Motion::Revolute => kin.axis[c].dot(&n[k]),
                Motion::Prismatic => kin.axis[c].dot(&f[k]),
                Motion::Fixed => unreachable!(),
            };
        }
        if let Some(p) = body.parent {
            let (fk, nk) = (f[k], n[k]);
            f[p] += fk;
            n[p] += nk + (kin.pos[k] - kin.pos[p]).cross(&fk);
        }
    }
    tau
}

#[test]
fn fixed_base_matches_newton_euler() {
    let mut models = vec![(
        "mixed".to_owned(),
        ReferenceModel::from_urdf_str(&mixed_urdf(), BaseKind::Fixed { gravity: Some(G) }).unwrap(),
    )];
    if let Some(m) = load("kuka_iiwa.urdf", BaseKind::Fixed { gravity: Some(G) }) {
        models.push(("kuka_iiwa".to_owned(), m));
    }
    let mut rng = Rng(6);
    for (label, m) in models {
        for _ in 0..3 {
            let q = rng.vec(m.dof(), 2.0);
            let qd = rng.vec(m.dof(), 2.0);
            let qdd = rng.vec(m.dof(), 3.0);
            let lag = m.inverse_dynamics(&q, &qd, &qdd);
            let ne = rnea(&m, &q, &qd, &qdd, Vector3::from(G));
            assert!(
                (&lag - &ne).amax() <= 1e-10 * ne.amax(),
                "{label}: Lagrange {lag} vs Newton–Euler {ne}"
            );
            // forward dynamics inverts inverse dynamics
            let back = m.forward_dynamics(&q, &qd, lag.as_slice());
            assert!((back - DVector::from_vec(qdd)).amax() < 1e-8, "{label}");
        }
    }
}

// ---------------------------------------------------------------- parsing, ordering, planarity

#[test]
fn coordinates_are_depth_first_in_file_order() {
    let m =
        ReferenceModel::from_urdf_str(&mixed_urdf(), BaseKind::Fixed { gravity: None }).unwrap();
    assert_eq!(m.coordinates(), ["j_rev", "j_pri", "j_cont"]);
    assert_eq!(m.link_names(), ["base", "l1", "l1b", "l2", "l3"]);
    assert!(!m.is_planar());
    let free = ReferenceModel::from_urdf_str(&mixed_urdf(), FREE).unwrap();
    assert_eq!(free.coordinates(), ["j_rev", "j_pri", "j_cont"]);
    assert_eq!(free.full_model().unwrap().dof(), 9);

    if let Some(m) = load("ManiSat_2Arm_2_2.urdf", ACTUATED) {
        assert_eq!(
            m.coordinates(),
            ["Base-Spacecraft:theta", "JA", "JB", "JC", "JD"]
        );
        assert!(m.is_planar());
        assert_eq!(
            m.full_model().unwrap().coordinates(),
            [
                "Base-Spacecraft:x",
                "Base-Spacecraft:y",
                "Base-Spacecraft:theta",
                "JA",
                "JB",
                "JC",
                "JD"
            ]
        );
    }
    if let Some(m) = load("floating_planar_4dof_manipulator.urdf", FREE) {
        assert_eq!(
            m.coordinates(),
            ["Joint_1", "Joint_2", "Joint_3", "Joint_4"]
        );
        assert_eq!(m.link_names().last().unwrap(), "EndEffector");
    }
    if let Some(m) = load("2_iiwa_base.urdf", FREE) {
        assert_eq!(m.dof(), 14);
        assert_eq!(
            m.full_model().unwrap().coordinates()[..6],
            [
                "base_spacecraft:x",
                "base_spacecraft:y",
                "base_spacecraft:z",
                "base_spacecraft:roll",
                "base_spacecraft:pitch",
                "base_spacecraft:yaw"
            ]
        );
    }
}

#[test]
fn planar_detection() {
    let planar = |urdf: &str| {
        ReferenceModel::from_urdf_str(urdf, BaseKind::Fixed { gravity: None })
            .unwrap()
            .is_planar()
    };
    assert!(planar(&paper_robot_urdf()));
    assert!(planar(&double_pendulum_urdf()));
    assert!(!planar(&mixed_urdf()));
    // antiparallel axis via a flipped fixed frame, an in-plane prismatic joint: still planar
    let flipped = paper_robot_urdf()
        .replace(
            r#"<origin xyz="1.0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>"#,
            r#"<origin xyz="1.0 0 0" rpy="3.141592653589793 0 0"/><axis xyz="0 0 -1"/>"#,
        )
        .replace(
            r#"<joint name="joint2" type="revolute">"#,
            r#"<joint name="joint2" type="prismatic">"#,
        )
        .replace(r#"<axis xyz="0 0 -1"/>"#, r#"<axis xyz="1 1 0"/>"#);
    assert!(planar(&flipped), "in-plane prismatic should be planar");
    let antiparallel = paper_robot_urdf().replace(
        r#"<origin xyz="1.0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>"#,
        r#"<origin xyz="1.0 0 0" rpy="0 0 0"/><axis xyz="0 0 -1"/>"#,
    );
    assert!(planar(&antiparallel));
    // out-of-plane joint offset
    let offset = paper_robot_urdf().replace(r#"xyz="1.0 0 0""#, r#"xyz="1.0 0 0.1""#);
    let m = ReferenceModel::from_urdf_str(&offset, BaseKind::Fixed { gravity: None }).unwrap();
    assert!(!m.is_planar());
    assert!(
        m.non_planar_reason().unwrap().contains("joint2"),
        "{:?}",
        m.non_planar_reason()
    );
    // tilted axis
    let tilted = paper_robot_urdf().replace(
        r#"<origin xyz="1.0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>"#,
        r#"<origin xyz="1.0 0 0" rpy="0 0 0"/><axis xyz="0 0.01 1"/>"#,
    );
    assert!(!planar(&tilted));
    // plane basis for n = z: u = x, w = y
    let m = ReferenceModel::from_urdf_str(&paper_robot_urdf(), ACTUATED).unwrap();
    let [n, u, w] = m.plane_basis().unwrap();
    assert_eq!(
        (n, u, w),
        ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    );

    for (f, expect) in [
        ("floating_planar_4dof_manipulator.urdf", true),
        ("fixed_planar_4dof_manipulator.urdf", true),
        ("ManiSat_2Arm_2_2.urdf", true),
        ("kuka_iiwa.urdf", false),
        ("floating_7dof_manipulator.urdf", false),
        ("SC_3DoF.urdf", false),
        ("2_iiwa_base.urdf", false),
    ] {
        if let Some(m) = load(f, BaseKind::Fixed { gravity: None }) {
            assert_eq!(m.is_planar(), expect, "{f}: {:?}", m.non_planar_reason());
        }
    }
}

#[test]
fn errors_name_source_element_and_value() {
    let err = |urdf: &str, base: BaseKind| {
        ReferenceModel::from_urdf_str(urdf, base).expect_err("expected an error")
    };
    let fixed = BaseKind::Fixed { gravity: None };

    let floating = paper_robot_urdf().replace(
        r#"<joint name="joint2" type="revolute">"#,
        r#"<joint name="joint2" type="floating">"#,
    );
    let e = err(&floating, fixed);
    assert!(matches!(e, ReferenceError::UnsupportedJoint { .. }), "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains("<string>") && msg.contains("joint2") && msg.contains("floating"),
        "{msg}"
    );

    let zero = paper_robot_urdf().replace(
        r#"<origin xyz="1.0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>"#,
        r#"<origin xyz="1.0 0 0" rpy="0 0 0"/><axis xyz="0 0 0"/>"#,
    );
    let e = err(&zero, fixed);
    assert!(
        matches!(e, ReferenceError::ZeroAxis { .. }) && e.to_string().contains("joint2"),
        "{e}"
    );

    let e = err(&mixed_urdf(), ACTUATED);
    assert!(matches!(e, ReferenceError::UnsupportedBase { .. }), "{e}");
    assert!(e.to_string().contains("not planar"), "{e}");

    let two_roots = paper_robot_urdf().replace("</robot>", r#"<link name="stray"/></robot>"#);
    let e = err(&two_roots, fixed);
    assert!(
        matches!(e, ReferenceError::Root { .. }) && e.to_string().contains("stray"),
        "{e}"
    );

    let unknown = paper_robot_urdf().replace(r#"<child link="link2"/>"#, r#"<child link="nope"/>"#);
    let e = err(&unknown, fixed);
    assert!(
        matches!(e, ReferenceError::UnknownLink { .. }) && e.to_string().contains("nope"),
        "{e}"
    );

    let negative = paper_robot_urdf().replace(r#"<mass value="3"/>"#, r#"<mass value="-3"/>"#);
    let e = err(&negative, fixed);
    assert!(
        matches!(e, ReferenceError::NegativeMass { .. }) && e.to_string().contains("link2"),
        "{e}"
    );

    let massless = r#"<robot name="r"><link name="b"/><link name="c"/>
      <joint name="j" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    let e = err(massless, ACTUATED);
    assert!(matches!(e, ReferenceError::SingularBase { .. }), "{e}");

    let e = err("<robot", fixed);
    assert!(matches!(e, ReferenceError::Parse { .. }), "{e}");

    let e = ReferenceModel::from_urdf_file("/nonexistent/x.urdf", fixed)
        .err()
        .unwrap();
    assert!(
        matches!(e, ReferenceError::Io { .. }) && e.to_string().contains("/nonexistent/x.urdf")
    );
}

// ---------------------------------------------------------------- reductions

/// The reduced planar H is the Schur complement of the full H at any base pose.
#[test]
fn planar_reduction_is_schur_complement_at_any_base_pose() {
    let mut models = vec![
        ReferenceModel::from_urdf_str(&paper_robot_urdf(), ACTUATED).unwrap(),
        ReferenceModel::from_urdf_str(&paper_robot_urdf(), FREE).unwrap(),
    ];
    models.extend(load("ManiSat_2Arm_2_2.urdf", ACTUATED));
    models.extend(load("ManiSat_2Arm_2_2.urdf", FREE));
    let mut rng = Rng(8);
    for m in models {
        let full = m.full_model().unwrap();
        assert!(full.is_planar());
        let nq = full.dof();
        for _ in 0..3 {
            let q = rng.vec(nq, 3.0);
            let hf = full.mass_matrix(&q);
            let ne = nq - m.dof();
            let s = schur_complement(&hf, ne).unwrap();
            let (q_red, _) = full.reduce_state(&q, &q);
            let hr = m.mass_matrix(q_red.as_slice());
            assert!(max_abs(&(&s - &hr)) < 1e-12 * max_abs(&hr), "{s} vs {hr}");
        }
    }
}

/// With principal axes along n̂, the planar 3×3 Schur complement equals the spatial 6×6 one.
#[test]
fn planar_free_equals_spatial_free_for_decoupled_inertia() {
    let mut models = vec![ReferenceModel::from_urdf_str(&paper_robot_urdf(), FREE).unwrap()];
    models.extend(load("floating_planar_4dof_manipulator.urdf", FREE));
    let mut rng = Rng(9);
    for m in models {
        for _ in 0..3 {
            let q = rng.vec(m.dof(), 3.0);
            let kin = forward_kinematics(&m.tree, &q);
            let spatial = schur_complement(&locked_mass_matrix(&m.tree, &kin), 6).unwrap();
            let planar = m.mass_matrix(&q);
            assert!(max_abs(&(&spatial - &planar)) < 1e-12 * max_abs(&planar));
        }
    }
}

#[test]
fn lifted_state_has_zero_momentum_and_same_energy() {
    let mut models = vec![
        ReferenceModel::from_urdf_str(&paper_robot_urdf(), ACTUATED).unwrap(),
        ReferenceModel::from_urdf_str(&paper_robot_urdf(), FREE).unwrap(),
        ReferenceModel::from_urdf_str(&mixed_urdf(), FREE).unwrap(),
    ];
    models.extend(load("ManiSat_2Arm_2_2.urdf", FREE));
    models.extend(load("SC_3DoF.urdf", FREE));
    let mut rng = Rng(10);
    for m in models {
        let full = m.full_model().unwrap();
        let q = rng.vec(m.dof(), 2.0);
        let qd = rng.vec(m.dof(), 1.0);
        let (qf, qdf) = full.lift_state(&q, &qd);
        let p = full.linear_momentum(qf.as_slice(), qdf.as_slice());
        let scale = m.total_mass() * qd.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
        assert!(p.amax() < 1e-12 * scale, "{} P = {p}", m.base_link());
        if m.dof() == m.joint_names().len() {
            let l = full.angular_momentum(qf.as_slice(), qdf.as_slice());
            assert!(l.amax() < 1e-12 * scale, "L = {l}");
        }
        let e_full = full.kinetic_energy(qf.as_slice(), qdf.as_slice());
        let e_red = m.kinetic_energy(&q, &qd);
        assert!(
            (e_full - e_red).abs() < 1e-12 * e_red,
            "{e_full} vs {e_red}"
        );
        let (qr, qdr) = full.reduce_state(qf.as_slice(), qdf.as_slice());
        assert_eq!(qr.as_slice(), q.as_slice());
        assert_eq!(qdr.as_slice(), qd.as_slice());
    }
}

/// Simulates the full and the reduced system from the same zero-momentum state under the
/// same torques; checks momentum conservation and that the trajectories agree.
fn full_vs_reduced(m: &ReferenceModel, dt: f64, steps: usize, seed: u64) {
    let full = m.full_model().unwrap();
    let mut rng = Rng(seed);
    let q0 = rng.vec(m.dof(), 1.0);
    let qd0 = rng.vec(m.dof(), 0.5);
    let amp = rng.vec(m.dof(), 2.0);
    let torque = |t: f64| -> Vec<f64> {
        amp.iter()
            .enumerate()
            .map(|(i, a)| a * (2.0 * t + i as f64).sin())
            .collect()
    };
    let red = simulate(
        |t, q, qd| m.forward_dynamics(q, qd, &torque(t)),
        &q0,
        &qd0,
        dt,
        steps,
    );
    let (qf0, qdf0) = full.lift_state(&q0, &qd0);
    let fullsim = simulate(
        |t, q, qd| full.forward_dynamics(q, qd, full.lift_force(&torque(t)).as_slice()),
        qf0.as_slice(),
        qdf0.as_slice(),
        dt,
        steps,
    );
    let free_attitude = m.dof() == m.joint_names().len();
    // RK4 conserves momentum only up to its O(dt⁴) truncation error (checked: the drift
    // falls 16× when dt halves); the exact statement is `momentum_rate_is_zero_...`.
    let p_scale = m.total_mass();
    for ((qr, qdr), (qf, qdf)) in red.iter().zip(&fullsim) {
        let p = full.linear_momentum(qf.as_slice(), qdf.as_slice());
        assert!(p.amax() < 1e-9 * p_scale, "linear momentum drifted: {p}");
        if free_attitude {
            let l = full.angular_momentum(qf.as_slice(), qdf.as_slice());
            assert!(l.amax() < 1e-9 * p_scale, "angular momentum drifted: {l}");
        }
        let (qfr, qdfr) = full.reduce_state(qf.as_slice(), qdf.as_slice());
        assert!((&qfr - qr).amax() < 1e-7, "q: reduced {qr} vs full {qfr}");
        assert!(
            (&qdfr - qdr).amax() < 1e-6,
            "q̇: reduced {qdr} vs full {qdfr}"
        );
    }
    let (qr, _) = red.last().unwrap();
    assert!(
        (qr - DVector::from_vec(q0)).amax() > 1e-2,
        "the system barely moved"
    );
}

#[test]
fn planar_actuated_full_vs_reduced_simulation() {
    let m = ReferenceModel::from_urdf_str(&paper_robot_urdf(), ACTUATED).unwrap();
    full_vs_reduced(&m, 0.005, 80, 21);
    if let Some(m) = load("floating_planar_4dof_manipulator.urdf", ACTUATED) {
        full_vs_reduced(&m, 0.005, 80, 22);
    }
}

#[test]
fn planar_free_full_vs_reduced_simulation() {
    if let Some(m) = load("ManiSat_2Arm_2_2.urdf", FREE) {
        full_vs_reduced(&m, 0.005, 80, 23);
    }
    let m = ReferenceModel::from_urdf_str(&paper_robot_urdf(), FREE).unwrap();
    full_vs_reduced(&m, 0.005, 80, 24);
}

#[test]
fn spatial_free_full_vs_reduced_simulation() {
    if let Some(m) = load("SC_3DoF.urdf", FREE) {
        full_vs_reduced(&m, 0.005, 80, 25);
    }
    let m = ReferenceModel::from_urdf_str(&mixed_urdf(), FREE).unwrap();
    full_vs_reduced(&m, 0.005, 80, 26);
}

/// Free motion (τ = 0, no gravity) conserves energy, and the full model conserves
/// momentum from any start (not only zero momentum).
#[test]
fn energy_and_momentum_conservation_in_free_motion() {
    let dt = 0.005;
    let steps = 80;
    let check = |label: &str, e: &[f64]| {
        let e0 = e[0];
        let drift = e.iter().fold(0.0_f64, |a, x| a.max((x - e0).abs()));
        assert!(drift < 1e-8 * e0, "{label}: energy drift {drift} of {e0}");
    };
    let mut rng = Rng(31);
    // reduced models
    let paper = ReferenceModel::from_urdf_str(&paper_robot_urdf(), ACTUATED).unwrap();
    let mixed_fixed =
        ReferenceModel::from_urdf_str(&mixed_urdf(), BaseKind::Fixed { gravity: Some(G) }).unwrap();
    for (label, m) in [
        ("paper", &paper),
        ("mixed fixed with gravity", &mixed_fixed),
    ] {
        let q0 = rng.vec(m.dof(), 1.0);
        let qd0 = rng.vec(m.dof(), 1.0);
        let zero = vec![0.0; m.dof()];
        let sim = simulate(
            |_, q, qd| m.forward_dynamics(q, qd, &zero),
            &q0,
            &qd0,
            dt,
            steps,
        );
        let e: Vec<f64> = sim
            .iter()
            .map(|(q, qd)| {
                m.kinetic_energy(q.as_slice(), qd.as_slice()) + m.potential_energy(q.as_slice())
            })
            .collect();
        check(label, &e);
    }
    // full models from a state with nonzero momentum
    let mut fulls = vec![
        ("paper full", paper.full_model().unwrap()),
        (
            "mixed spatial full",
            ReferenceModel::from_urdf_str(&mixed_urdf(), FREE)
                .unwrap()
                .full_model()
                .unwrap(),
        ),
    ];
    if let Some(m) = load("floating_planar_4dof_manipulator.urdf", ACTUATED) {
        fulls.push(("floating_planar_4dof full", m.full_model().unwrap()));
    }
    for (label, full) in fulls {
        let q0 = rng.vec(full.dof(), 1.0);
        let qd0 = rng.vec(full.dof(), 0.5);
        let zero = vec![0.0; full.dof()];
        let sim = simulate(
            |_, q, qd| full.forward_dynamics(q, qd, &zero),
            &q0,
            &qd0,
            dt,
            steps,
        );
        let e: Vec<f64> = sim
            .iter()
            .map(|(q, qd)| full.kinetic_energy(q.as_slice(), qd.as_slice()))
            .collect();
        check(label, &e);
        let (p0, l0) = full.momentum_3d(&q0, &qd0);
        assert!(
            p0.amax() > 0.1 && l0.amax() > 0.01,
            "{label}: start has momentum"
        );
        for (q, qd) in &sim {
            let (p, l) = full.momentum_3d(q.as_slice(), qd.as_slice());
            assert!((p - p0).amax() < 1e-8 * p0.amax(), "{label}: P drift");
            assert!((l - l0).amax() < 1e-8 * l0.amax(), "{label}: L drift");
        }
    }
}

/// Exact (dual-number) momentum rates of the full models at arbitrary states: joint torques
/// change neither P nor L; a base torque about n̂ (planar, actuated) changes only L·n̂, at
/// exactly the applied rate.
#[test]
fn momentum_rate_is_zero_under_internal_torques() {
    let mut models = vec![
        ReferenceModel::from_urdf_str(&paper_robot_urdf(), ACTUATED).unwrap(),
        ReferenceModel::from_urdf_str(&mixed_urdf(), FREE).unwrap(),
    ];
    models.extend(load("ManiSat_2Arm_2_2.urdf", FREE));
    models.extend(load("floating_planar_4dof_manipulator.urdf", ACTUATED));
    models.extend(load("SC_3DoF.urdf", FREE));
    models.extend(load("floating_7dof_manipulator.urdf", FREE));
    let mut rng = Rng(41);
    for m in &models {
        let mut fulls = vec![m.full_model().unwrap()];
        if m.is_planar() {
            fulls.push(m.spatial_full_model().unwrap());
        }
        for full in fulls {
            let q = rng.vec(full.dof(), 1.0);
            let qd = rng.vec(full.dof(), 1.0);
            let nb = full.n_base();
            let mut tau = rng.vec(full.dof(), 5.0);
            tau[..nb].iter_mut().for_each(|t| *t = 0.0);
            let base_torque = if full.is_planar() && m.dof() > m.joint_names().len() {
                tau[2] = 3.0;
                3.0
            } else {
                0.0
            };
            let qdd = full.forward_dynamics(&q, &qd, &tau);
            let (dp, dl) = full.momentum_rate(&q, &qd, qdd.as_slice());
            let (p, l) = full.momentum_3d(&q, &qd);
            let scale = m.total_mass() * (1.0 + qdd.amax());
            assert!(
                p.amax() > 1e-3 && l.amax() > 1e-3,
                "nonzero momentum at the test state"
            );
            assert!(dp.amax() < 1e-11 * scale, "{}: dP/dt = {dp}", m.base_link());
            let dl_expected = match full.kind {
                super::full::FullKind::Planar(pl) => pl.n * base_torque,
                super::full::FullKind::Spatial => Vector3::zeros(),
            };
            assert!(
                (dl - dl_expected).amax() < 1e-11 * scale,
                "{}: dL/dt = {dl}, expected {dl_expected}",
                m.base_link()
            );
        }
    }
}
