//! One evaluation of the dynamics per state, shared by every caller at that state.
//!
//! A closed-loop stage evaluates the model at one `(q, q̇)` several times: the controller's
//! inverse dynamics `τ = H₀v + C₀q̇ + g₀` (through its nominal model), the observer's
//! nominal acceleration `H₀⁻¹(τ − C₀q̇ − g₀)`, and the plant's forward dynamics
//! `H⁻¹(τ + d − Cq̇ − g)`. When the nominal model is the plant scaled
//! ([`crate::Scaled`]), all of them use the same `H(q)` and bias `b = C(q, q̇)q̇ + g(q)`.
//! [`Shared`] wraps a model and a [`StageCache`]: the first call at a state computes
//! `H`, `b` and the `LDLᵀ` factors of `H` once (with the model's fused
//! [`Dynamics::mass_and_bias`]); the others at the same state are a matrix-vector
//! product or a triangular solve. Several `Shared` values may hold the same cache (the
//! plant and the nominal model's inner model); a call at another state refreshes it.
//!
//! The results equal the wrapped model's to rounding (a different order of operations);
//! the factorisation refuses a non-positive or non-finite pivot like the generated
//! forward dynamics ([`SingularInertia`] with the pivot's index and value).
//!
//! The cache is a [`core::cell::RefCell`]: one per thread (a simulation run), not `Sync`.

use crate::model::dynamics::{Dynamics, SingularInertia};
use core::cell::RefCell;

/// `H`, `b` and the `LDLᵀ` factors at one state.
#[derive(Clone, Debug)]
struct Evaluation<const N: usize> {
    /// Whether the fields hold an evaluation (at `q`, `qd`).
    filled: bool,
    q: [f64; N],
    qd: [f64; N],
    /// `H(q)`.
    h: [[f64; N]; N],
    /// `C(q, q̇) q̇ + g(q)`.
    bias: [f64; N],
    /// Unit lower-triangular `L` (below the diagonal) of `H = L D Lᵀ`.
    l: [[f64; N]; N],
    /// `D`, or the first failing pivot.
    d: Result<[f64; N], SingularInertia>,
}

/// The last evaluation of a model, shared by the [`Shared`] wrappers that hold it.
#[derive(Debug)]
pub struct StageCache<const N: usize> {
    last: RefCell<Evaluation<N>>,
    evaluations: core::cell::Cell<usize>,
}

impl<const N: usize> Default for StageCache<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> StageCache<N> {
    /// An empty cache.
    pub const fn new() -> Self {
        Self {
            last: RefCell::new(Evaluation::EMPTY),
            evaluations: core::cell::Cell::new(0),
        }
    }

    /// How many times the model was evaluated (cache misses).
    pub fn evaluations(&self) -> usize {
        self.evaluations.get()
    }
}

/// `LDLᵀ` of a symmetric `H` (lower triangle read) into `l` (below the diagonal) and `d`;
/// `Err` at the first pivot that is not finite and positive.
fn ldl<const N: usize>(
    h: &[[f64; N]; N],
    l: &mut [[f64; N]; N],
    d: &mut [f64; N],
) -> Result<(), SingularInertia> {
    for j in 0..N {
        let mut dj = h[j][j];
        for k in 0..j {
            dj -= l[j][k] * l[j][k] * d[k];
        }
        if !(dj > 0.0 && dj.is_finite()) {
            return Err(SingularInertia {
                pivot: j,
                value: dj,
            });
        }
        d[j] = dj;
        for i in j + 1..N {
            let mut v = h[i][j];
            for k in 0..j {
                v -= l[i][k] * l[j][k] * d[k];
            }
            l[i][j] = v / dj;
        }
    }
    Ok(())
}

impl<const N: usize> Evaluation<N> {
    const EMPTY: Self = Self {
        filled: false,
        q: [0.0; N],
        qd: [0.0; N],
        h: [[0.0; N]; N],
        bias: [0.0; N],
        l: [[0.0; N]; N],
        d: Ok([0.0; N]),
    };

    /// Evaluates `model` at `(q, q̇)` in place (no copy of the whole evaluation).
    fn fill<M: Dynamics<N>>(&mut self, model: &M, q: &[f64; N], qd: &[f64; N]) {
        (self.h, self.bias) = model.mass_and_bias(q, qd);
        let mut d = [0.0; N];
        self.d = ldl(&self.h, &mut self.l, &mut d).map(|()| d);
        (self.q, self.qd, self.filled) = (*q, *qd, true);
    }

    /// `H a + b`.
    fn inverse(&self, a: &[f64; N]) -> [f64; N] {
        let mut tau = self.bias;
        for (tau_i, h_i) in tau.iter_mut().zip(&self.h) {
            *tau_i = h_i.iter().zip(a).fold(*tau_i, |acc, (h, a)| acc + h * a);
        }
        tau
    }

    /// `H⁻¹(τ − b)` by the factors.
    fn forward(&self, tau: &[f64; N]) -> Result<[f64; N], SingularInertia> {
        let d = self.d?;
        let mut x = [0.0; N];
        for i in 0..N {
            let rhs = tau[i] - self.bias[i];
            x[i] = self.l[i][..i]
                .iter()
                .zip(&x[..i])
                .fold(rhs, |v, (l, x)| v - l * x);
        }
        for i in 0..N {
            x[i] /= d[i];
        }
        for i in (0..N).rev() {
            for k in i + 1..N {
                x[i] -= self.l[k][i] * x[k];
            }
        }
        Ok(x)
    }
}

/// A model whose inverse and forward dynamics share one evaluation per state through a
/// [`StageCache`] (module docs).
#[derive(Clone, Copy, Debug)]
pub struct Shared<'c, M, const N: usize> {
    model: M,
    cache: &'c StageCache<N>,
}

impl<'c, M: Dynamics<N>, const N: usize> Shared<'c, M, N> {
    /// `model` evaluated through `cache`. Every `Shared` on one cache must wrap the same
    /// model (the cache is keyed by the state only).
    pub fn new(model: M, cache: &'c StageCache<N>) -> Self {
        Self { model, cache }
    }

    fn with<T>(&self, q: &[f64; N], qd: &[f64; N], f: impl FnOnce(&Evaluation<N>) -> T) -> T {
        let mut last = self.cache.last.borrow_mut();
        if !(last.filled && last.q == *q && last.qd == *qd) {
            self.cache.evaluations.set(self.cache.evaluations.get() + 1);
            last.fill(&self.model, q, qd);
        }
        f(&last)
    }
}

impl<M: Dynamics<N>, const N: usize> Dynamics<N> for Shared<'_, M, N> {
    fn coordinates(&self) -> [&'static str; N] {
        self.model.coordinates()
    }

    fn mass_matrix(&self, q: &[f64; N]) -> [[f64; N]; N] {
        self.model.mass_matrix(q)
    }

    fn coriolis_matrix(&self, q: &[f64; N], qd: &[f64; N]) -> [[f64; N]; N] {
        self.model.coriolis_matrix(q, qd)
    }

    fn mass_and_coriolis(&self, q: &[f64; N], qd: &[f64; N]) -> ([[f64; N]; N], [[f64; N]; N]) {
        self.model.mass_and_coriolis(q, qd)
    }

    /// The cached `H` and `b` (one evaluation per state, shared with the inverse and
    /// forward dynamics).
    fn mass_and_bias(&self, q: &[f64; N], qd: &[f64; N]) -> ([[f64; N]; N], [f64; N]) {
        self.with(q, qd, |e| (e.h, e.bias))
    }

    fn gravity_torque(&self, q: &[f64; N]) -> [f64; N] {
        self.model.gravity_torque(q)
    }

    fn inverse_dynamics(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> [f64; N] {
        self.with(q, qd, |e| e.inverse(qdd))
    }

    fn forward_dynamics(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        tau: &[f64; N],
    ) -> Result<[f64; N], SingularInertia> {
        self.with(q, qd, |e| e.forward(tau))
    }

    fn floating_base_twist(&self, q: &[f64; N], qd: &[f64; N]) -> Option<([f64; 3], [f64; 3])> {
        self.model.floating_base_twist(q, qd)
    }

    fn kinetic_energy(&self, q: &[f64; N], qd: &[f64; N]) -> f64 {
        self.model.kinetic_energy(q, qd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 3-DOF model with a configuration-dependent SPD inertia, a Coriolis matrix and
    /// gravity, whose inverse and forward dynamics are written out independently.
    #[derive(Clone, Copy)]
    struct Toy;

    impl Dynamics<3> for Toy {
        fn coordinates(&self) -> [&'static str; 3] {
            ["a", "b", "c"]
        }
        fn mass_matrix(&self, q: &[f64; 3]) -> [[f64; 3]; 3] {
            let (s, c) = (q[1].sin(), q[2].cos());
            [
                [3.0 + c, 0.5 * s, 0.2],
                [0.5 * s, 2.0, 0.3 * c],
                [0.2, 0.3 * c, 1.5],
            ]
        }
        fn coriolis_matrix(&self, q: &[f64; 3], qd: &[f64; 3]) -> [[f64; 3]; 3] {
            let s = q[2].sin();
            [
                [0.1 * qd[1], -0.2 * s * qd[2], 0.0],
                [0.3 * qd[0], 0.0, 0.1 * qd[2]],
                [0.0, -0.1 * qd[1], 0.05 * qd[0]],
            ]
        }
        fn gravity_torque(&self, q: &[f64; 3]) -> [f64; 3] {
            [0.0, 9.81 * q[1].cos(), 2.0 * q[2].sin()]
        }
        fn inverse_dynamics(&self, q: &[f64; 3], qd: &[f64; 3], a: &[f64; 3]) -> [f64; 3] {
            let (h, c, g) = (
                self.mass_matrix(q),
                self.coriolis_matrix(q, qd),
                self.gravity_torque(q),
            );
            core::array::from_fn(|i| {
                g[i] + (0..3)
                    .map(|j| h[i][j] * a[j] + c[i][j] * qd[j])
                    .sum::<f64>()
            })
        }
        fn forward_dynamics(
            &self,
            q: &[f64; 3],
            qd: &[f64; 3],
            tau: &[f64; 3],
        ) -> Result<[f64; 3], SingularInertia> {
            // Cramer's rule on H a = τ − C q̇ − g.
            let z = self.inverse_dynamics(q, qd, &[0.0; 3]);
            let r: [f64; 3] = core::array::from_fn(|i| tau[i] - z[i]);
            let h = self.mass_matrix(q);
            let det = |m: [[f64; 3]; 3]| {
                m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                    - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                    + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
            };
            let d = det(h);
            Ok(core::array::from_fn(|k| {
                let mut m = h;
                for i in 0..3 {
                    m[i][k] = r[i];
                }
                det(m) / d
            }))
        }
    }

    #[test]
    fn shared_evaluation_matches_the_model_and_evaluates_once_per_state() {
        let cache = StageCache::new();
        let plant = Shared::new(Toy, &cache);
        let nominal = crate::Scaled::new(Shared::new(Toy, &cache), 0.8).unwrap();
        let (q, qd) = ([0.3, -1.1, 2.0], [0.5, -0.2, 1.4]);
        let a = [1.0, -2.0, 0.5];
        let tau = nominal.inverse_dynamics(&q, &qd, &a);
        let want = crate::Scaled::new(Toy, 0.8)
            .unwrap()
            .inverse_dynamics(&q, &qd, &a);
        for i in 0..3 {
            assert!((tau[i] - want[i]).abs() < 1e-12 * want[i].abs().max(1.0));
        }
        // The nominal acceleration of its own torque is `a` again; the plant's is Toy's.
        let back = nominal.forward_dynamics(&q, &qd, &tau).unwrap();
        let plant_acc = plant.forward_dynamics(&q, &qd, &tau).unwrap();
        let want_acc = Toy.forward_dynamics(&q, &qd, &tau).unwrap();
        for i in 0..3 {
            assert!((back[i] - a[i]).abs() < 1e-12);
            assert!((plant_acc[i] - want_acc[i]).abs() < 1e-12);
        }
        assert_eq!(cache.evaluations(), 1, "one evaluation for the three calls");
        let _ = plant.forward_dynamics(&[0.0; 3], &qd, &tau).unwrap();
        assert_eq!(cache.evaluations(), 2, "a new state refreshes the cache");
    }

    #[test]
    fn a_singular_inertia_names_its_pivot() {
        let (mut l, mut d) = ([[0.0; 2]; 2], [0.0; 2]);
        let e = ldl(&[[1.0, 2.0], [2.0, 4.0]], &mut l, &mut d).unwrap_err();
        assert_eq!(e.pivot, 1);
        assert!(e.value.abs() < 1e-15);
        let e = ldl(&[[f64::NAN, 0.0], [0.0, 1.0]], &mut l, &mut d).unwrap_err();
        assert_eq!(e.pivot, 0);
    }
}
