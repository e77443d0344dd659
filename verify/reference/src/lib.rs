//! Independent numeric reference for the rigid-body dynamics `H(q)`, `C(q, q̇)`, `g(q)` of
//! (space) manipulators described by URDF.
//!
//! This module is deliberately independent of `fxt-codegen`: it parses the URDF itself
//! (urdf-rs), has its own kinematics (body Jacobians in the base frame), and takes exact
//! derivatives of `H` with forward-mode dual numbers (num-dual), so it can check the
//! symbolic generator to ~1e-9 relative. It favours clarity over speed.
//!
//! # Conventions
//! * The URDF root link (no joint's child) is the spacecraft base; it carries no joint.
//!   Joints: `revolute`/`continuous` (rotation about `axis`), `prismatic` (translation
//!   along `axis`), `fixed`; `floating`/`planar`/`spherical` are errors. Axes are
//!   normalised (a zero axis is an error). A joint maps parent → child as: origin
//!   (`xyz`, then `R = Rz(yaw)·Ry(pitch)·Rx(roll)`), then the motion about/along the axis
//!   in the joint frame. `<inertial>` `origin` gives the COM frame in the link frame; the
//!   inertia is about the COM in that frame. A link without `<inertial>` has zero mass.
//! * Coordinates: base coordinates first, then the movable joints depth-first from the
//!   root, the children of a link in the order their joints appear in the file.
//!   Names: the joint names; the planar base attitude is `"<base link>:theta"`.
//! * [`BaseKind::Fixed`]: `τ = H q̈ + C q̇ + g(q)`, `g = ∂U/∂q`, `U = −Σ m_k gᵀ c_k(q)` with
//!   the gravity vector in the base (world) frame.
//! * [`BaseKind::FreeFloating`]: no gravity, zero total momentum, the base velocity is
//!   eliminated (Routh reduction at zero momentum):
//!   - planar + [`Attitude::Actuated`]: coordinates `[base:theta, joints]`,
//!     `H = H_θθ − H_θx H_xx⁻¹ H_xθ` (x = in-plane base translation);
//!   - planar + [`Attitude::Free`]: coordinates = joints, Schur complement of the whole
//!     3×3 planar base block;
//!   - spatial + [`Attitude::Free`]: coordinates = joints, `H* = Hm − H0mᵀ H0⁻¹ H0m`
//!     (Schur complement of the 6×6 base block, the SpaceDyn/SPART generalised inertia);
//!   - spatial + [`Attitude::Actuated`]: error.
//! * Planar detection: n̂ = axis of the first revolute joint (coordinate order) in the base
//!   frame at q = 0. Planar iff every revolute axis is (anti)parallel to n̂, every prismatic
//!   axis is perpendicular to n̂, and every joint-origin translation (fixed joints included)
//!   expressed in the base frame at q = 0 has no n̂ component (tolerance 1e-9). No revolute
//!   joint ⇒ not planar. Plane basis `u = normalise(x_b − (x_b·n̂) n̂)` (`y_b` instead of
//!   `x_b` if `|x_b·n̂| > 0.9`), `w = n̂ × u`; θ0 is the rotation about +n̂.
//! * `C` is the Christoffel-symbol matrix of the (reduced) `H`:
//!   `C_ij = Σ_k ½ (∂H_ij/∂q_k + ∂H_ik/∂q_j − ∂H_jk/∂q_i) q̇_k`, so `Ḣ − 2C` is skew.
//!
//! The full, unreduced free-floating system is available through
//! [`ReferenceModel::full_model`] for momentum and trajectory checks.

mod autodiff;
mod error;
mod fast;
mod full;
mod kinematics;
mod tree;

#[cfg(test)]
mod tests;

use std::path::Path;
use std::sync::Arc;

use nalgebra::{DMatrix, DVector, Vector3};
use num_dual::Dual64;

pub use error::ReferenceError;
pub use full::FullFloatingModel;

use autodiff::{christoffel, directional_derivative, mass_and_christoffel, spd_solve};
pub use fast::FastFreeFloating;
use full::{full_mass_matrix, FullKind};
use kinematics::Real;
use kinematics::{body_columns, cst, forward_kinematics, locked_mass_matrix, schur_complement};
use tree::{build_tree, detect_plane, Plane, Tree};

/// How the base attitude of a free-floating model is treated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Attitude {
    /// The base attitude is a controlled coordinate (planar: `base:theta`).
    Actuated,
    /// The base attitude floats freely (zero angular momentum) and is eliminated.
    Free,
}

/// The kind of base.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BaseKind {
    /// The root link is fixed in the world; optional gravity vector in the base frame,
    /// e.g. `Some([0.0, 0.0, -9.81])`.
    Fixed {
        /// Gravity acceleration in the base frame.
        gravity: Option<[f64; 3]>,
    },
    /// The root link is a free-floating spacecraft (no gravity, zero total momentum).
    FreeFloating {
        /// Actuated or free base attitude.
        attitude: Attitude,
    },
}

/// Which reduced system the model represents.
#[derive(Debug, Clone, Copy)]
enum Reduction {
    Fixed { gravity: Vector3<f64> },
    PlanarActuated(Plane),
    PlanarFree(Plane),
    SpatialFree,
}

/// Numeric reference dynamics of one URDF robot with one base kind.
///
/// All methods take plain slices in the order of [`ReferenceModel::coordinates`] and
/// panic on a wrong length (it is a test reference).
#[derive(Debug, Clone)]
pub struct ReferenceModel {
    tree: Arc<Tree>,
    base: BaseKind,
    plane: Option<Plane>,
    planar_reason: Option<String>,
    reduction: Reduction,
}

impl ReferenceModel {
    /// Reads a URDF file.
    pub fn from_urdf_file(path: impl AsRef<Path>, base: BaseKind) -> Result<Self, ReferenceError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ReferenceError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::from_source(&text, &path.display().to_string(), base)
    }

    /// Parses URDF text (messages call the source `<string>`).
    pub fn from_urdf_str(urdf: &str, base: BaseKind) -> Result<Self, ReferenceError> {
        Self::from_source(urdf, "<string>", base)
    }

    fn from_source(text: &str, src: &str, base: BaseKind) -> Result<Self, ReferenceError> {
        let robot = urdf_rs::read_from_string(text).map_err(|e| ReferenceError::Parse {
            src: src.to_owned(),
            message: e.to_string(),
        })?;
        let tree = build_tree(&robot, src)?;
        let (plane, planar_reason) = match detect_plane(&tree) {
            Ok(p) => (Some(p), None),
            Err(reason) => (None, Some(reason)),
        };
        let reduction = match base {
            BaseKind::Fixed { gravity } => Reduction::Fixed {
                gravity: Vector3::from(gravity.unwrap_or([0.0; 3])),
            },
            BaseKind::FreeFloating { attitude } => match (plane, attitude) {
                (Some(p), Attitude::Actuated) => Reduction::PlanarActuated(p),
                (Some(p), Attitude::Free) => Reduction::PlanarFree(p),
                (None, Attitude::Free) => Reduction::SpatialFree,
                (None, Attitude::Actuated) => {
                    return Err(ReferenceError::UnsupportedBase {
                        src: src.to_owned(),
                        base: "FreeFloating { attitude: Actuated }".to_owned(),
                        reason: format!(
                            "the model is not planar ({}), and a spatial base attitude is not a \
                             single coordinate; use Attitude::Free",
                            planar_reason.as_deref().unwrap_or("?")
                        ),
                    })
                }
            },
        };
        if let BaseKind::Fixed {
            gravity: Some(g), ..
        } = base
        {
            for (i, &x) in g.iter().enumerate() {
                if !x.is_finite() {
                    return Err(ReferenceError::NonFinite {
                        src: src.to_owned(),
                        element: "BaseKind::Fixed".to_owned(),
                        attribute: format!("gravity[{i}]"),
                        value: x,
                    });
                }
            }
        }
        let model = ReferenceModel {
            tree: Arc::new(tree),
            base,
            plane,
            planar_reason,
            reduction,
        };
        model.check_base_block()?;
        Ok(model)
    }

    /// Checks that the eliminated base block is positive definite (and not nearly singular)
    /// at q = 0.
    fn check_base_block(&self) -> Result<(), ReferenceError> {
        let (block, nb, h) = match self.reduction {
            Reduction::Fixed { .. } => return Ok(()),
            Reduction::PlanarActuated(p) => (
                "H_xx (planar base translation)",
                2,
                self.planar_full_h(p, &vec![0.0; self.tree.n_joints()]),
            ),
            Reduction::PlanarFree(p) => (
                "H_bb (planar base x, y, theta)",
                3,
                self.planar_full_h(p, &vec![0.0; self.tree.n_joints()]),
            ),
            Reduction::SpatialFree => {
                let kin = forward_kinematics(&self.tree, &vec![0.0; self.tree.n_joints()]);
                (
                    "H0 (6x6 base twist)",
                    6,
                    locked_mass_matrix(&self.tree, &kin),
                )
            }
        };
        let a = h.view((0, 0), (nb, nb)).clone_owned();
        let eig = a.clone().symmetric_eigen().eigenvalues;
        let (lo, hi) = (eig.min(), eig.max());
        if !(hi > 0.0 && lo > 1e-12 * hi) {
            return Err(ReferenceError::SingularBase {
                src: self.tree.src.clone(),
                block: block.to_owned(),
                detail: format!("eigenvalues {:?}, block {a}", eig.as_slice()),
            });
        }
        Ok(())
    }

    /// The base kind this model was built with.
    pub fn base_kind(&self) -> BaseKind {
        self.base
    }

    /// Number of (reduced) coordinates.
    pub fn dof(&self) -> usize {
        match self.reduction {
            Reduction::PlanarActuated(_) => 1 + self.tree.n_joints(),
            _ => self.tree.n_joints(),
        }
    }

    /// Coordinate names in order.
    pub fn coordinates(&self) -> Vec<String> {
        let mut names = Vec::with_capacity(self.dof());
        if let Reduction::PlanarActuated(_) = self.reduction {
            names.push(format!("{}:theta", self.tree.base_name()));
        }
        names.extend(self.tree.joint_names.iter().cloned());
        names
    }

    /// The movable joint names (coordinate order).
    pub fn joint_names(&self) -> Vec<String> {
        self.tree.joint_names.clone()
    }

    /// Link names, depth-first from the root (the root first).
    pub fn link_names(&self) -> Vec<String> {
        self.tree.bodies.iter().map(|b| b.name.clone()).collect()
    }

    /// The root (base) link name.
    pub fn base_link(&self) -> &str {
        self.tree.base_name()
    }

    /// Total mass of all links.
    pub fn total_mass(&self) -> f64 {
        self.tree.total_mass()
    }

    /// Whether the model is planar (see the module docs).
    pub fn is_planar(&self) -> bool {
        self.plane.is_some()
    }

    /// Why the model is not planar (`None` if it is).
    pub fn non_planar_reason(&self) -> Option<&str> {
        self.planar_reason.as_deref()
    }

    /// The plane normal n̂ and in-plane basis `u`, `w` (base frame), if planar.
    pub fn plane_basis(&self) -> Option<[[f64; 3]; 3]> {
        self.plane.map(|p| [p.n.into(), p.u.into(), p.w.into()])
    }

    fn planar_full_h<T: Real>(&self, p: Plane, qm: &[T]) -> DMatrix<T> {
        let mut q = vec![T::zero(); 3];
        q.extend_from_slice(qm);
        full_mass_matrix(&self.tree, &FullKind::Planar(p), &q)
    }

    /// The (reduced) mass matrix, generic over the scalar.
    fn h<T: Real>(&self, q: &[T]) -> DMatrix<T> {
        assert_eq!(q.len(), self.dof(), "coordinate vector length");
        let schur = |m: DMatrix<T>, nb: usize| {
            schur_complement(&m, nb).unwrap_or_else(|| {
                panic!(
                    "{}: base inertia block is singular at this configuration",
                    self.tree.src
                )
            })
        };
        match self.reduction {
            Reduction::Fixed { .. } => {
                let kin = forward_kinematics(&self.tree, q);
                let m = locked_mass_matrix(&self.tree, &kin);
                let n = self.dof();
                m.view((6, 6), (n, n)).clone_owned()
            }
            // H_red does not depend on θ0 (rotation invariance): evaluate at θ0 = 0 so that
            // ∂H/∂θ is exactly zero.
            Reduction::PlanarActuated(p) => schur(self.planar_full_h(p, &q[1..]), 2),
            Reduction::PlanarFree(p) => schur(self.planar_full_h(p, q), 3),
            Reduction::SpatialFree => {
                let kin = forward_kinematics(&self.tree, q);
                schur(locked_mass_matrix(&self.tree, &kin), 6)
            }
        }
    }

    /// Which coordinates `H` can depend on: all but the planar base attitude (rotation
    /// invariance; `h` evaluates at θ0 = 0).
    fn active(&self) -> Vec<bool> {
        let mut a = vec![true; self.dof()];
        if let Reduction::PlanarActuated(_) = self.reduction {
            a[0] = false;
        }
        a
    }

    /// Mass matrix `H(q)`.
    pub fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        self.h(q)
    }

    /// `Ḣ = Σ_k ∂H/∂q_k q̇_k`, exact (dual numbers).
    pub fn mass_matrix_derivative(&self, q: &[f64], qd: &[f64]) -> DMatrix<f64> {
        directional_derivative(q, qd, |x: &[Dual64]| self.h(x))
    }

    /// All partial derivatives `∂H/∂q_k`, exact (dual numbers).
    pub fn mass_matrix_partials(&self, q: &[f64]) -> Vec<DMatrix<f64>> {
        autodiff::partials(q, &self.active(), |x: &[Dual64]| self.h(x))
    }

    /// Christoffel-symbol Coriolis matrix `C(q, q̇)` of `H`.
    pub fn coriolis_matrix(&self, q: &[f64], qd: &[f64]) -> DMatrix<f64> {
        christoffel(q, qd, &self.active(), |x: &[Dual64]| self.h(x))
    }

    /// Potential energy `U = −Σ m_k gᵀ c_k(q)` (zero without gravity / free-floating).
    pub fn potential_energy(&self, q: &[f64]) -> f64 {
        self.potential::<f64>(q)
    }

    fn potential<T: Real>(&self, q: &[T]) -> T {
        match self.reduction {
            Reduction::Fixed { gravity } => {
                let kin = forward_kinematics(&self.tree, q);
                let g = gravity.map(cst::<T>);
                self.tree
                    .bodies
                    .iter()
                    .zip(&kin.com)
                    .fold(T::zero(), |u, (b, c)| u - g.dot(c) * cst::<T>(b.mass))
            }
            _ => T::zero(),
        }
    }

    /// Gravity torque `g(q) = ∂U/∂q = −Σ_k m_k J_{v,k}ᵀ g` (zero when free-floating).
    pub fn gravity_torque(&self, q: &[f64]) -> DVector<f64> {
        assert_eq!(q.len(), self.dof(), "coordinate vector length");
        let n = self.dof();
        let mut tau = DVector::zeros(n);
        if let Reduction::Fixed { gravity } = self.reduction {
            let kin = forward_kinematics(&self.tree, q);
            for (k, body) in self.tree.bodies.iter().enumerate() {
                for (col, jv, _) in body_columns(&self.tree, &kin, k) {
                    if col >= 6 {
                        tau[col - 6] -= body.mass * gravity.dot(&jv);
                    }
                }
            }
        }
        tau
    }

    /// Kinetic energy `½ q̇ᵀ H q̇`.
    pub fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        let v = DVector::from_column_slice(qd);
        0.5 * v.dot(&(self.mass_matrix(q) * &v))
    }

    /// `τ = H q̈ + C q̇ + g`.
    pub fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> DVector<f64> {
        let qd_v = DVector::from_column_slice(qd);
        self.mass_matrix(q) * DVector::from_column_slice(qdd)
            + self.coriolis_matrix(q, qd) * qd_v
            + self.gravity_torque(q)
    }

    /// `q̈ = H⁻¹ (τ − C q̇ − g)` (Cholesky).
    ///
    /// # Panics
    /// If `H` is not positive definite.
    pub fn forward_dynamics(&self, q: &[f64], qd: &[f64], tau: &[f64]) -> DVector<f64> {
        assert_eq!(tau.len(), self.dof(), "torque vector length");
        if self.dof() == 0 {
            return DVector::zeros(0);
        }
        let (h, c) = mass_and_christoffel(q, qd, &self.active(), |x: &[Dual64]| self.h(x));
        let rhs = DVector::from_column_slice(tau)
            - c * DVector::from_column_slice(qd)
            - self.gravity_torque(q);
        spd_solve(h, &rhs, "ReferenceModel::forward_dynamics")
    }

    /// Pose of link `name` in the base frame at joint coordinates `q_joints` (one per
    /// movable joint, coordinate order, no base coordinates): `(R, p)` with the link
    /// axes as the columns of `R` and `p` the link frame origin.
    pub fn link_pose(
        &self,
        q_joints: &[f64],
        name: &str,
    ) -> Option<(nalgebra::Matrix3<f64>, Vector3<f64>)> {
        let k = self.tree.bodies.iter().position(|b| b.name == name)?;
        let kin = forward_kinematics(&self.tree, q_joints);
        Some((kin.rot[k], kin.pos[k]))
    }

    /// The full, unreduced free-floating system (`None` for a fixed base). Planar models
    /// give the planar full model, others the spatial one.
    pub fn full_model(&self) -> Option<FullFloatingModel> {
        let (kind, attitude) = match self.reduction {
            Reduction::Fixed { .. } => return None,
            Reduction::PlanarActuated(p) => (FullKind::Planar(p), Attitude::Actuated),
            Reduction::PlanarFree(p) => (FullKind::Planar(p), Attitude::Free),
            Reduction::SpatialFree => (FullKind::Spatial, Attitude::Free),
        };
        Some(FullFloatingModel {
            tree: Arc::clone(&self.tree),
            kind,
            attitude,
        })
    }

    /// The spatial full model (6 base coordinates) of any free-floating model, planar
    /// or not; `None` for a fixed base. Its [`FullFloatingModel::lift_state`] treats the
    /// attitude as free (spatial Schur complement).
    pub fn spatial_full_model(&self) -> Option<FullFloatingModel> {
        match self.base {
            BaseKind::Fixed { .. } => None,
            BaseKind::FreeFloating { .. } => Some(FullFloatingModel {
                tree: Arc::clone(&self.tree),
                kind: FullKind::Spatial,
                attitude: Attitude::Free,
            }),
        }
    }
}

/// One classical Runge–Kutta step of `q̈ = f(q, q̇)`; returns `(q, q̇)` after `dt`.
pub fn rk4_step<F>(f: F, q: &[f64], qd: &[f64], dt: f64) -> (DVector<f64>, DVector<f64>)
where
    F: Fn(&[f64], &[f64]) -> DVector<f64>,
{
    let q0 = DVector::from_column_slice(q);
    let v0 = DVector::from_column_slice(qd);
    let a1 = f(q0.as_slice(), v0.as_slice());
    let (q2, v2) = (&q0 + &v0 * (0.5 * dt), &v0 + &a1 * (0.5 * dt));
    let a2 = f(q2.as_slice(), v2.as_slice());
    let (q3, v3) = (&q0 + &v2 * (0.5 * dt), &v0 + &a2 * (0.5 * dt));
    let a3 = f(q3.as_slice(), v3.as_slice());
    let (q4, v4) = (&q0 + &v3 * dt, &v0 + &a3 * dt);
    let a4 = f(q4.as_slice(), v4.as_slice());
    let q_next = &q0 + (&v0 + &v2 * 2.0 + &v3 * 2.0 + &v4) * (dt / 6.0);
    let v_next = &v0 + (&a1 + &a2 * 2.0 + &a3 * 2.0 + &a4) * (dt / 6.0);
    (q_next, v_next)
}
