//! Nominal models built from a true model, for the paper's uncertainty setup.
//!
//! Section 5: "the nominal parts in dynamic of the space robot are defined as `H₀ = 0.8H` and
//! `C₀ = 0.8C`". [`Scaled`] wraps any [`Dynamics`] and scales `H`, `C` (and `g`, zero in
//! orbit) by a factor `k > 0`, so a simulator can hand `Scaled::new(model, 0.8)` to the
//! controller as its nominal model while integrating the plant with `model` itself.

use crate::gains::{GainError, Severity};
use crate::model::dynamics::{Dynamics, SingularInertia};

/// `k·H`, `k·C`, `k·g` of an inner model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scaled<M> {
    inner: M,
    factor: f64,
}

impl<M> Scaled<M> {
    /// Scales `inner` by `factor` (finite, `> 0`).
    pub fn new(inner: M, factor: f64) -> Result<Self, GainError> {
        if factor.is_finite() && factor > 0.0 {
            Ok(Self { inner, factor })
        } else {
            Err(GainError {
                gains: "Scaled",
                field: "factor",
                index: 0,
                value: factor,
                requirement: "finite factor > 0",
                severity: Severity::Fatal,
            })
        }
    }

    /// The wrapped model.
    pub fn inner(&self) -> &M {
        &self.inner
    }

    /// The factor `k`.
    pub fn factor(&self) -> f64 {
        self.factor
    }
}

fn scale_mat<const N: usize>(k: f64, mut m: [[f64; N]; N]) -> [[f64; N]; N] {
    for row in m.iter_mut() {
        for v in row.iter_mut() {
            *v *= k;
        }
    }
    m
}

fn scale_vec<const N: usize>(k: f64, mut v: [f64; N]) -> [f64; N] {
    for x in v.iter_mut() {
        *x *= k;
    }
    v
}

impl<const N: usize, M: Dynamics<N>> Dynamics<N> for Scaled<M> {
    fn coordinates(&self) -> [&'static str; N] {
        self.inner.coordinates()
    }

    fn mass_matrix(&self, q: &[f64; N]) -> [[f64; N]; N] {
        scale_mat(self.factor, self.inner.mass_matrix(q))
    }

    fn coriolis_matrix(&self, q: &[f64; N], qd: &[f64; N]) -> [[f64; N]; N] {
        scale_mat(self.factor, self.inner.coriolis_matrix(q, qd))
    }

    fn mass_and_coriolis(&self, q: &[f64; N], qd: &[f64; N]) -> ([[f64; N]; N], [[f64; N]; N]) {
        let (h, c) = self.inner.mass_and_coriolis(q, qd);
        (scale_mat(self.factor, h), scale_mat(self.factor, c))
    }

    fn mass_and_bias(&self, q: &[f64; N], qd: &[f64; N]) -> ([[f64; N]; N], [f64; N]) {
        let (h, b) = self.inner.mass_and_bias(q, qd);
        (scale_mat(self.factor, h), scale_vec(self.factor, b))
    }

    fn gravity_torque(&self, q: &[f64; N]) -> [f64; N] {
        scale_vec(self.factor, self.inner.gravity_torque(q))
    }

    fn inverse_dynamics(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> [f64; N] {
        scale_vec(self.factor, self.inner.inverse_dynamics(q, qd, qdd))
    }

    /// `(kH)⁻¹(τ − kCq̇ − kg) = H⁻¹(τ/k − Cq̇ − g)`.
    fn forward_dynamics(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        tau: &[f64; N],
    ) -> Result<[f64; N], SingularInertia> {
        self.inner
            .forward_dynamics(q, qd, &scale_vec(1.0 / self.factor, *tau))
    }

    /// The inner model's: scaling every inertia by `k` leaves the momentum map unchanged.
    fn floating_base_twist(&self, q: &[f64; N], qd: &[f64; N]) -> Option<([f64; 3], [f64; 3])> {
        self.inner.floating_base_twist(q, qd)
    }

    fn kinetic_energy(&self, q: &[f64; N], qd: &[f64; N]) -> f64 {
        self.factor * self.inner.kinetic_energy(q, qd)
    }
}
