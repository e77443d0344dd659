//! The interface between generated dynamics models and everything that uses them.
//!
//! A model with `N` coordinates `q` obeys
//!
//! ```text
//! H(q) q̈ + C(q, q̇) q̇ + g(q) = τ            (paper eq. (1), with g = 0 in orbit)
//! ```
//!
//! where `H` is the joint-space inertia (for free-floating bases: after eliminating the
//! base motion by momentum conservation), `C` is the Coriolis matrix built from the
//! Christoffel symbols of `H` (so `Ḣ − 2C` is skew-symmetric) and `g` the gravity torque.
//!
//! Matrices are row-major `[[f64; N]; N]`: `h[i][j]` is row `i`, column `j`.

/// Forward dynamics failed because the inertia matrix is not numerically positive
/// definite: pivot `pivot` of its LDLᵀ factorisation was `value ≤ 0` (or not finite).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingularInertia {
    /// Index of the failing pivot (0-based, in coordinate order).
    pub pivot: usize,
    /// The pivot's value.
    pub value: f64,
}

impl core::fmt::Display for SingularInertia {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "inertia matrix is not positive definite: LDLᵀ pivot {} is {:e}",
            self.pivot, self.value
        )
    }
}

#[cfg(feature = "std")]
impl std::error::Error for SingularInertia {}

/// Rigid-body dynamics of one model with `N` coordinates.
///
/// Implemented by every model that `fxt-codegen` generates, both by the parametrised
/// `Model` (link parameters read from a `Params` value) and by the `Specialized` variant
/// (the URDF's parameters folded into the code). Controllers and simulators are generic
/// over this trait.
pub trait Dynamics<const N: usize> {
    /// Names of the coordinates, in order (base coordinates first, then joints
    /// depth-first from the root, siblings in URDF order).
    fn coordinates(&self) -> [&'static str; N];

    /// Joint-space inertia `H(q)`, symmetric positive definite.
    fn mass_matrix(&self, q: &[f64; N]) -> [[f64; N]; N];

    /// Coriolis/centrifugal matrix `C(q, q̇)` from the Christoffel symbols of `H`.
    fn coriolis_matrix(&self, q: &[f64; N], qd: &[f64; N]) -> [[f64; N]; N];

    /// `H(q)` and `C(q, q̇)` together, sharing subexpressions.
    fn mass_and_coriolis(&self, q: &[f64; N], qd: &[f64; N]) -> ([[f64; N]; N], [[f64; N]; N]) {
        (self.mass_matrix(q), self.coriolis_matrix(q, qd))
    }

    /// Gravity torque `g(q)` (all zeros for models without gravity).
    fn gravity_torque(&self, q: &[f64; N]) -> [f64; N];

    /// `τ = H(q) q̈ + C(q, q̇) q̇ + g(q)`, computed without forming `H` or `C`.
    fn inverse_dynamics(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> [f64; N];

    /// `H(q)` and the bias `b = C(q, q̇) q̇ + g(q)` of eq. (1) together: everything a
    /// caller needs for both the inverse dynamics `τ = H q̈ + b` and the forward dynamics
    /// `q̈ = H⁻¹ (τ − b)` at one state.
    ///
    /// Generated models override it with one straight-line body that shares the
    /// trigonometry, the kinematics and the common subexpressions of `H` and `b` and never
    /// forms `C`. The default calls [`Self::mass_matrix`] and [`Self::inverse_dynamics`] at
    /// `q̈ = 0`, so models written by hand keep working.
    fn mass_and_bias(&self, q: &[f64; N], qd: &[f64; N]) -> ([[f64; N]; N], [f64; N]) {
        (self.mass_matrix(q), self.inverse_dynamics(q, qd, &[0.0; N]))
    }

    /// `q̈ = H(q)⁻¹ (τ − C(q, q̇) q̇ − g(q))` by an unrolled LDLᵀ solve.
    fn forward_dynamics(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        tau: &[f64; N],
    ) -> Result<[f64; N], SingularInertia>;

    /// The base twist `(ω₀, v₀)` that the rates `q̇` imply under zero momentum (angular
    /// velocity of the base and velocity of its frame origin, base-frame components), for
    /// models with a free-floating base; `None` otherwise.
    ///
    /// Generated free-floating modules answer with their inherent `base_twist`, so code
    /// that is generic over models (bindings, simulators) can reach the momentum map
    /// without knowing the base kind at compile time. The default is `None`.
    fn floating_base_twist(&self, q: &[f64; N], qd: &[f64; N]) -> Option<([f64; 3], [f64; 3])> {
        let _ = (q, qd);
        None
    }

    /// Kinetic energy `½ q̇ᵀ H(q) q̇`.
    fn kinetic_energy(&self, q: &[f64; N], qd: &[f64; N]) -> f64 {
        let h = self.mass_matrix(q);
        let mut e = 0.0;
        for i in 0..N {
            for j in 0..N {
                e += qd[i] * h[i][j] * qd[j];
            }
        }
        0.5 * e
    }
}
