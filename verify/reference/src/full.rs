//! The full, unreduced free-floating system in true generalised coordinates.

use std::sync::Arc;

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use num_dual::Dual64;

use super::autodiff::{christoffel, directional_derivative, mass_and_christoffel, seed, spd_solve};
use super::kinematics::{
    axis_angle, cst, forward_kinematics, locked_mass_matrix, mm3, mv3, rot_x, rot_y, rot_z, Real,
};
use super::tree::{Plane, Tree};
use super::Attitude;

/// Planar or spatial base coordinates.
#[derive(Debug, Clone, Copy)]
pub(crate) enum FullKind {
    /// `[x, y, θ0]`: base-frame origin along `u`, `w` of the inertial plane; rotation about +n̂.
    Planar(Plane),
    /// `[x, y, z, roll, pitch, yaw]`: base-frame origin in the inertial frame, and
    /// `R0 = Rz(yaw)·Ry(pitch)·Rx(roll)` (URDF convention).
    Spatial,
}

impl FullKind {
    /// Number of base coordinates.
    pub(crate) fn n_base(&self) -> usize {
        match self {
            FullKind::Planar(_) => 3,
            FullKind::Spatial => 6,
        }
    }
}

/// Base attitude `R0` (base frame → inertial frame).
pub(crate) fn base_rotation<T: Real>(kind: &FullKind, q: &[T]) -> Matrix3<T> {
    match kind {
        FullKind::Planar(p) => axis_angle(&p.n.map(cst::<T>), q[2]),
        FullKind::Spatial => mm3(&mm3(&rot_z(q[5]), &rot_y(q[4])), &rot_x(q[3])),
    }
}

/// The base block `B_b(q)` (6 × n_base): `ν0 = B_b(q) q̇_base`, with `ν0` the base twist
/// in base-frame coordinates.
pub(crate) fn base_block<T: Real>(kind: &FullKind, q: &[T]) -> DMatrix<T> {
    let nb = kind.n_base();
    let mut b = DMatrix::<T>::zeros(6, nb);
    let r0t = base_rotation(kind, q).transpose();
    match kind {
        FullKind::Planar(p) => {
            let u = mv3(&r0t, &p.u.map(cst::<T>));
            let w = mv3(&r0t, &p.w.map(cst::<T>));
            for i in 0..3 {
                b[(i, 0)] = u[i];
                b[(i, 1)] = w[i];
                b[(3 + i, 2)] = cst(p.n[i]);
            }
        }
        FullKind::Spatial => {
            // v0 (base coords) = R0ᵀ ṙ0
            for i in 0..3 {
                for j in 0..3 {
                    b[(i, j)] = r0t[(i, j)];
                }
            }
            // ω0 (base coords) = e_x roll' + Rx(roll)ᵀ e_y pitch' + (Ry(pitch) Rx(roll))ᵀ e_z yaw'
            let rx = rot_x(q[3]);
            let ry = rot_y(q[4]);
            let c_roll = Vector3::<T>::x();
            let c_pitch = mv3(&rx.transpose(), &Vector3::<T>::y());
            let c_yaw = mv3(&mm3(&ry, &rx).transpose(), &Vector3::<T>::z());
            for i in 0..3 {
                b[(3 + i, 3)] = c_roll[i];
                b[(3 + i, 4)] = c_pitch[i];
                b[(3 + i, 5)] = c_yaw[i];
            }
        }
    }
    b
}

/// `B(q)`: `[ν0; q̇_m] = B(q) q̇_full`, `(6+n)×(n_base+n)`, block diagonal `[B_b, I]`.
pub(crate) fn base_velocity_map<T: Real>(tree: &Tree, kind: &FullKind, q: &[T]) -> DMatrix<T> {
    let nj = tree.n_joints();
    let nb = kind.n_base();
    let mut b = DMatrix::<T>::zeros(6 + nj, nb + nj);
    b.view_mut((0, 0), (6, nb)).copy_from(&base_block(kind, q));
    for j in 0..nj {
        b[(6 + j, nb + j)] = T::one();
    }
    b
}

/// Full mass matrix `H(q) = Bᵀ M B`, using the block structure of `B`:
/// `H = [[B_bᵀ M00 B_b, B_bᵀ M0m], [M0mᵀ B_b, Mmm]]`.
pub(crate) fn full_mass_matrix<T: Real>(tree: &Tree, kind: &FullKind, q: &[T]) -> DMatrix<T> {
    let nb = kind.n_base();
    let nj = tree.n_joints();
    assert_eq!(q.len(), nb + nj, "full coordinate vector length");
    let kin = forward_kinematics(tree, &q[nb..]);
    let m = locked_mass_matrix(tree, &kin);
    let bb = base_block(kind, q);
    let mut h = DMatrix::<T>::zeros(nb + nj, nb + nj);
    // M B_b restricted to the rows we need: (6+n) × nb
    let mut mb = DMatrix::<T>::zeros(6 + nj, nb);
    for r in 0..6 + nj {
        for c in 0..nb {
            let mut acc = T::zero();
            for k in 0..6 {
                acc += m[(r, k)] * bb[(k, c)];
            }
            mb[(r, c)] = acc;
        }
    }
    for i in 0..nb {
        for j in i..nb {
            let mut acc = T::zero();
            for k in 0..6 {
                acc += bb[(k, i)] * mb[(k, j)];
            }
            h[(i, j)] = acc;
            h[(j, i)] = acc;
        }
        for j in 0..nj {
            let x = mb[(6 + j, i)];
            h[(i, nb + j)] = x;
            h[(nb + j, i)] = x;
        }
    }
    for i in 0..nj {
        for j in 0..nj {
            h[(nb + i, nb + j)] = m[(6 + i, 6 + j)];
        }
    }
    h
}

/// The full free-floating model: base pose coordinates, then the joints.
///
/// Obtained from [`super::ReferenceModel::full_model`]. No gravity, no external force:
/// total linear and angular momentum are conserved under joint torques (and, for a planar
/// model with an actuated attitude, under a torque about n̂ on the base).
#[derive(Debug, Clone)]
pub struct FullFloatingModel {
    pub(crate) tree: Arc<Tree>,
    pub(crate) kind: FullKind,
    pub(crate) attitude: Attitude,
}

impl FullFloatingModel {
    /// Number of base coordinates (3 planar, 6 spatial).
    pub fn n_base(&self) -> usize {
        self.kind.n_base()
    }

    /// Number of coordinates: base coordinates + movable joints.
    pub fn dof(&self) -> usize {
        self.n_base() + self.tree.n_joints()
    }

    /// Whether this is the planar full model.
    pub fn is_planar(&self) -> bool {
        matches!(self.kind, FullKind::Planar(_))
    }

    /// Coordinate names. Planar: `<base>:x`, `<base>:y`, `<base>:theta`, joints.
    /// Spatial: `<base>:x`, `<base>:y`, `<base>:z`, `<base>:roll`, `<base>:pitch`,
    /// `<base>:yaw`, joints.
    pub fn coordinates(&self) -> Vec<String> {
        let b = self.tree.base_name();
        let base: &[&str] = match self.kind {
            FullKind::Planar(_) => &["x", "y", "theta"],
            FullKind::Spatial => &["x", "y", "z", "roll", "pitch", "yaw"],
        };
        base.iter()
            .map(|s| format!("{b}:{s}"))
            .chain(self.tree.joint_names.iter().cloned())
            .collect()
    }

    /// Which coordinates `H` can depend on: not the base position (it never enters `H`).
    fn active(&self) -> Vec<bool> {
        let n_pos = match self.kind {
            FullKind::Planar(_) => 2,
            FullKind::Spatial => 3,
        };
        (0..self.dof()).map(|i| i >= n_pos).collect()
    }

    fn h<T: Real>(&self, q: &[T]) -> DMatrix<T> {
        full_mass_matrix(&self.tree, &self.kind, q)
    }

    /// Full mass matrix `H(q)`.
    pub fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        self.h(q)
    }

    /// `Ḣ = Σ_k ∂H/∂q_k q̇_k` (dual numbers).
    pub fn mass_matrix_derivative(&self, q: &[f64], qd: &[f64]) -> DMatrix<f64> {
        directional_derivative(q, qd, |x: &[Dual64]| self.h(x))
    }

    /// Christoffel Coriolis matrix of the full `H` (exact derivatives).
    pub fn coriolis_matrix(&self, q: &[f64], qd: &[f64]) -> DMatrix<f64> {
        christoffel(q, qd, &self.active(), |x: &[Dual64]| self.h(x))
    }

    /// `q̈ = H⁻¹ (τ − C q̇)`.
    pub fn forward_dynamics(&self, q: &[f64], qd: &[f64], tau: &[f64]) -> DVector<f64> {
        assert_eq!(tau.len(), self.dof(), "torque vector length");
        let (h, c) = mass_and_christoffel(q, qd, &self.active(), |x: &[Dual64]| self.h(x));
        let rhs = DVector::from_column_slice(tau) - c * DVector::from_column_slice(qd);
        spd_solve(h, &rhs, "FullFloatingModel::forward_dynamics")
    }

    /// Kinetic energy `½ q̇ᵀ H q̇`.
    pub fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        let v = DVector::from_column_slice(qd);
        0.5 * v.dot(&(self.mass_matrix(q) * &v))
    }

    /// Linear momentum `P` and angular momentum about the system COM `L`, both in
    /// inertial coordinates (3-vectors).
    pub fn momentum_3d(&self, q: &[f64], qd: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
        self.momentum_generic(q, qd)
    }

    /// Time derivatives `(dP/dt, dL/dt)` along `(q̇, q̈)`, exact (dual numbers). Zero for
    /// any state when `q̈` comes from [`Self::forward_dynamics`] with internal torques only.
    pub fn momentum_rate(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) -> (Vector3<f64>, Vector3<f64>) {
        let x = seed(q, qd);
        let v = seed(qd, qdd);
        let (p, l) = self.momentum_generic(&x, &v);
        (p.map(|d| d.eps), l.map(|d| d.eps))
    }

    fn momentum_generic<T: Real>(&self, q: &[T], qd: &[T]) -> (Vector3<T>, Vector3<T>) {
        let nb = self.n_base();
        assert_eq!(q.len(), self.dof(), "full coordinate vector length");
        assert_eq!(qd.len(), self.dof(), "full velocity vector length");
        let kin = forward_kinematics(&self.tree, &q[nb..]);
        let m = locked_mass_matrix(&self.tree, &kin);
        let b = base_velocity_map(&self.tree, &self.kind, q);
        let nu = b * DVector::from_column_slice(qd);
        let h = m * nu;
        let p_b = Vector3::new(h[0], h[1], h[2]);
        let l_o = Vector3::new(h[3], h[4], h[5]);
        let mtot = cst::<T>(self.tree.total_mass());
        let c_sys = self
            .tree
            .bodies
            .iter()
            .zip(&kin.com)
            .fold(Vector3::<T>::zeros(), |a, (body, c)| {
                a + c * cst::<T>(body.mass)
            })
            / mtot;
        let l_com = l_o - c_sys.cross(&p_b);
        let r0 = base_rotation(&self.kind, q);
        (r0 * p_b, r0 * l_com)
    }

    /// Linear momentum in inertial coordinates: planar `[P·u, P·w]` (2 entries),
    /// spatial `[Px, Py, Pz]` (3 entries).
    pub fn linear_momentum(&self, q: &[f64], qd: &[f64]) -> DVector<f64> {
        let (p, _) = self.momentum_3d(q, qd);
        match self.kind {
            FullKind::Planar(pl) => DVector::from_vec(vec![p.dot(&pl.u), p.dot(&pl.w)]),
            FullKind::Spatial => DVector::from_column_slice(p.as_slice()),
        }
    }

    /// Angular momentum about the system COM: planar the n̂ component (1 entry), spatial
    /// the inertial 3-vector.
    pub fn angular_momentum(&self, q: &[f64], qd: &[f64]) -> DVector<f64> {
        let (_, l) = self.momentum_3d(q, qd);
        match self.kind {
            FullKind::Planar(pl) => DVector::from_vec(vec![l.dot(&pl.n)]),
            FullKind::Spatial => DVector::from_column_slice(l.as_slice()),
        }
    }

    /// Number of base coordinates that the reduced model eliminated: planar Actuated 2
    /// (x, y), planar Free 3, spatial Free 6.
    fn n_eliminated(&self) -> usize {
        match (self.kind, self.attitude) {
            (FullKind::Planar(_), Attitude::Actuated) => 2,
            (FullKind::Planar(_), Attitude::Free) => 3,
            (FullKind::Spatial, _) => 6,
        }
    }

    /// Maps a reduced state (coordinates of the [`super::ReferenceModel`] this came from)
    /// to a full state: base position at the inertial origin, base attitude θ0 = the reduced
    /// `base:theta` (Actuated) or zero (Free), and eliminated base velocities such that
    /// their generalised momenta vanish — zero linear momentum, plus zero angular momentum
    /// when the attitude is free.
    pub fn lift_state(&self, q_red: &[f64], qd_red: &[f64]) -> (DVector<f64>, DVector<f64>) {
        let ne = self.n_eliminated();
        let n = self.dof();
        assert_eq!(q_red.len(), n - ne, "reduced coordinate vector length");
        assert_eq!(qd_red.len(), n - ne, "reduced velocity vector length");
        let mut q = DVector::zeros(n);
        q.rows_mut(ne, n - ne).copy_from_slice(q_red);
        let h = self.mass_matrix(q.as_slice());
        let h_ee = h.view((0, 0), (ne, ne)).clone_owned();
        let h_er = h.view((0, ne), (ne, n - ne)).clone_owned();
        let rhs = -(h_er * DVector::from_column_slice(qd_red));
        let v_e = spd_solve(h_ee, &rhs, "FullFloatingModel::lift_state");
        let mut qd = DVector::zeros(n);
        qd.rows_mut(0, ne).copy_from(&v_e);
        qd.rows_mut(ne, n - ne).copy_from_slice(qd_red);
        (q, qd)
    }

    /// The reduced coordinates and velocities contained in a full state.
    pub fn reduce_state(&self, q: &[f64], qd: &[f64]) -> (DVector<f64>, DVector<f64>) {
        let ne = self.n_eliminated();
        (
            DVector::from_column_slice(&q[ne..]),
            DVector::from_column_slice(&qd[ne..]),
        )
    }

    /// The full generalised force of a reduced one (zero on the eliminated coordinates).
    pub fn lift_force(&self, tau_red: &[f64]) -> DVector<f64> {
        let ne = self.n_eliminated();
        assert_eq!(
            tau_red.len(),
            self.dof() - ne,
            "reduced torque vector length"
        );
        let mut t = DVector::zeros(self.dof());
        t.rows_mut(ne, self.dof() - ne).copy_from_slice(tau_red);
        t
    }
}
