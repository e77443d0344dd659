//! Fixed-time adaptive sliding mode disturbance observer (FASMDOB), paper (8)–(11).
//!
//! ```text
//! φ̇ = f₀ − ω sig^δ(ê) − ζ sig^ϑ(ê) − K_a ê + T̂,    ê = φ − q̇,  f₀ = H₀⁻¹(τ − C₀q̇)   (8)
//! σᵢ = dêᵢ/dt + ωᵢ sig^{δᵢ}(êᵢ) + ζᵢ sig^{ϑᵢ}(êᵢ) + K_aᵢ êᵢ          (9), see decision
//! dT̂ᵢ/dt = −α_sᵢ sig^{ηᵢ}(σᵢ) − β_sᵢ sig^{γᵢ}(σᵢ) − K_sᵢ σᵢ − χ̂ᵢ sgn(σᵢ)                 (10)
//! dχ̂ᵢ/dt = μᵢ (|σᵢ| − k₁ᵢ χ̂ᵢ)                                                         (11)
//! ```
//!
//! The paper writes `ω` both for the gain in (8) and for the threshold of (14), and `θ` for
//! Table 2's `ϑ`; here they are [`FasmdobGains::omega_obs`] and
//! [`NftsmGains::omega_e`](crate::NftsmGains::omega_e), and [`FasmdobGains::vartheta`].
//!
//! **Decision "observer surface".** (9) as printed, `σᵢ = êᵢ + ωᵢsig^δ(êᵢ) + ζᵢsig^ϑ(êᵢ) +
//! K_aᵢêᵢ`, has no time derivative (and a redundant pair `êᵢ + K_aᵢêᵢ`). Appendix (A1)–(A2)
//! substitutes `dê/dt = φ̇ − ẋ₂ = −ωsig^δ(ê) − ζsig^ϑ(ê) − K_aê + T̂ − T` "into (9)" and obtains
//! `σ = T̂ − T`, which holds only if the first term of (9) is `dêᵢ/dt`. That reading
//! ([`ObserverSurface::Derivative`], the default) is what Theorem 1 proves and what the paper's
//! simulation must have done; it needs the joint acceleration `q̈` (`dê/dt = φ̇ − q̈`), which
//! the simulator passes to `state_derivative` — the plant's, or an estimate from measured
//! velocities ([`AccelerationSource`], [`AccelerationEstimator`](crate::AccelerationEstimator)).
//! It is evaluated as `σ = f₀ + T̂ − q̈`, algebraically identical to
//! `(φ̇ − q̈) + ωsig^δ(ê) + ζsig^ϑ(ê) + K_aê` (the `ê` terms cancel exactly) but free of that
//! cancellation's rounding; with the plant's `q̈ = f₀ + T` it is exactly (A2) `σ = T̂ − T`.
//! A consequence the paper does not mention: under this reading `T̂` does not depend on `φ`
//! at all — (10) is a nonlinear first-order filter of the "measured" disturbance `q̈ − f₀`,
//! and `φ` (integrated for fidelity; its `ê` is reported in diagnostics) is a passive,
//! input-to-state-stable copy of `q̇`. The printed form is available as
//! [`ObserverSurface::AsPrinted`]: it needs no acceleration and is also convergent (energy
//! `∫h(σ(ê))dê + ½(T̂−T)²` is non-increasing for constant `T`), but Theorem 1 does not cover it.
//! Tests: `sigma_equals_t_hat_minus_t`, `converges_with_plant_acceleration`,
//! `as_printed_surface_also_converges`.
//!
//! **Initial conditions** (not given in the paper): `φ(0) = q̇(0)` (so `ê(0) = 0`),
//! `T̂(0) = 0`, `χ̂(0) = 0`, configurable via [`Fasmdob::with_initial_estimate`].
//!
//! **Fixed gain (Fig. 7, "without adaptive gain").** [`Fasmdob::fixed_gain`] holds `χ̂`
//! constant (`dχ̂/dt = 0`); the paper does not state the value used, so the caller gives it.

use crate::controller::state::state_struct;
use crate::controller::{AccelerationSource, ControlError, Diagnostics, Measurement};
use crate::gains::{rule, GainError, GainSet, Rule};
use crate::math::{sgn, PowBase};
use crate::observers::{DisturbanceObserver, ObserverInput};

/// Gains of FASMDOB (8)–(11).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FasmdobGains<const N: usize> {
    /// `ωᵢ > 0`, gain of `sig^δ(ê)` in (8) (printed `ω`; not the threshold of (14)).
    pub omega_obs: [f64; N],
    /// `ζᵢ > 0`, gain of `sig^ϑ(ê)` in (8).
    pub zeta: [f64; N],
    /// `δᵢ > 0`, exponent in (8) (Table 2: 1.2, the fixed-time "high power").
    pub delta: [f64; N],
    /// `0 < ϑᵢ < 1`, exponent in (8) (printed `θ`).
    pub vartheta: [f64; N],
    /// `K_aᵢ > 0`, linear gain in (8).
    pub k_a: [f64; N],
    /// `α_sᵢ > 0`, gain of `sig^η(σ)` in (10).
    pub alpha_s: [f64; N],
    /// `β_sᵢ > 0`, gain of `sig^γ(σ)` in (10).
    pub beta_s: [f64; N],
    /// `ηᵢ > 1`, exponent in (10).
    pub eta: [f64; N],
    /// `0 < γᵢ < 1`, exponent in (10).
    pub gamma: [f64; N],
    /// `K_sᵢ > 0`, linear gain in (10).
    pub k_s: [f64; N],
    /// `μᵢ > 0`, learning rate of `χ̂` (11).
    pub mu: [f64; N],
    /// `k₁ᵢ > 0`, leakage of `χ̂` (11).
    pub k1: [f64; N],
}

impl FasmdobGains<3> {
    /// Table 2: `ω = ζ = 15`, `δ = 1.2`, `ϑ = 0.7`, `K_a = 20`, `α_s = β_s = 15`, `η = 1.2`,
    /// `γ = 0.7`, `K_s = 40`, `μ = (7, 4, 5)`, `k₁ = 10`.
    pub fn paper_table2() -> Self {
        Self {
            omega_obs: [15.0; 3],
            zeta: [15.0; 3],
            delta: [1.2; 3],
            vartheta: [0.7; 3],
            k_a: [20.0; 3],
            alpha_s: [15.0; 3],
            beta_s: [15.0; 3],
            eta: [1.2; 3],
            gamma: [0.7; 3],
            k_s: [40.0; 3],
            mu: [7.0, 4.0, 5.0],
            k1: [10.0; 3],
        }
    }
}

impl<const N: usize> FasmdobGains<N> {
    /// All coordinates equal to coordinate `i` of Table 2 (for models with `N ≠ 3`).
    pub fn paper_table2_uniform(i: usize) -> Self {
        let t = FasmdobGains::paper_table2();
        Self {
            omega_obs: [t.omega_obs[i]; N],
            zeta: [t.zeta[i]; N],
            delta: [t.delta[i]; N],
            vartheta: [t.vartheta[i]; N],
            k_a: [t.k_a[i]; N],
            alpha_s: [t.alpha_s[i]; N],
            beta_s: [t.beta_s[i]; N],
            eta: [t.eta[i]; N],
            gamma: [t.gamma[i]; N],
            k_s: [t.k_s[i]; N],
            mu: [t.mu[i]; N],
            k1: [t.k1[i]; N],
        }
    }
}

impl<const N: usize> GainSet for FasmdobGains<N> {
    const NAME: &'static str = "FasmdobGains";
    const DIM: usize = N;
    const RULES: &'static [Rule<Self>] = &[
        rule!(omega_obs, Advisory, "omega > 0 (after (8))", |v| v > 0.0),
        rule!(zeta, Advisory, "zeta > 0 (after (8))", |v| v > 0.0),
        rule!(delta, Fatal, "delta >= 0 (sig^v(0), v < 0)", |v| v >= 0.0),
        rule!(delta, Advisory, "delta > 0 (after (8))", |v| v > 0.0),
        rule!(vartheta, Fatal, "vartheta >= 0 (sig^v(0), v < 0)", |v| v
            >= 0.0),
        rule!(vartheta, Advisory, "0 < vartheta < 1 (after (8))", |v| v
            > 0.0
            && v < 1.0),
        rule!(k_a, Advisory, "K_a > 0 (after (8))", |v| v > 0.0),
        rule!(alpha_s, Advisory, "alpha_s > 0 (after (10))", |v| v > 0.0),
        rule!(beta_s, Advisory, "beta_s > 0 (after (10))", |v| v > 0.0),
        rule!(eta, Fatal, "eta >= 0 (sig^v(0), v < 0)", |v| v >= 0.0),
        rule!(eta, Advisory, "eta > 1 (after (10))", |v| v > 1.0),
        rule!(gamma, Fatal, "gamma >= 0 (sig^v(0), v < 0)", |v| v >= 0.0),
        rule!(gamma, Advisory, "0 < gamma < 1 (after (10))", |v| v > 0.0
            && v < 1.0),
        rule!(k_s, Advisory, "K_s > 0 (after (10))", |v| v > 0.0),
        rule!(mu, Advisory, "mu > 0 (after (11))", |v| v > 0.0),
        rule!(k1, Advisory, "k1 > 0 (after (11))", |v| v > 0.0),
    ];
}

/// Which observer surface (9) to use (see the module's decision).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ObserverSurface {
    /// `σ = dê/dt + ωsig^δ(ê) + ζsig^ϑ(ê) + K_aê`, the reading under which (A2) `σ = T̂ − T`
    /// holds. Needs `q̈`.
    #[default]
    Derivative,
    /// (9) exactly as printed, `σ = ê + ωsig^δ(ê) + ζsig^ϑ(ê) + K_aê`. No `q̈` needed.
    AsPrinted,
}

/// Whether `χ̂` adapts by (11) or stays at its initial value (Fig. 7 baseline).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Adaptation {
    /// `dχ̂/dt = μ(|σ| − k₁χ̂)` (11).
    #[default]
    Adaptive,
    /// `dχ̂/dt = 0`.
    Fixed,
}

state_struct! {
    /// FASMDOB states.
    FasmdobState {
        /// Auxiliary variable `φ` (8), an estimate of `q̇`.
        phi,
        /// Disturbance estimate `T̂` (10).
        t_hat,
        /// Adaptive switching gain `χ̂` (11).
        chi_hat,
    }
}

/// FASMDOB (8)–(11) as a [`DisturbanceObserver`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fasmdob<const N: usize> {
    gains: FasmdobGains<N>,
    surface: ObserverSurface,
    adaptation: Adaptation,
    acceleration: AccelerationSource,
    t_hat0: [f64; N],
    chi_hat0: [f64; N],
}

impl<const N: usize> Fasmdob<N> {
    /// The paper's observer: adaptive `χ̂`, derivative surface, plant acceleration,
    /// `T̂(0) = χ̂(0) = 0`. Fails only on gains that make it undefined.
    pub fn new(gains: FasmdobGains<N>) -> Result<Self, GainError> {
        gains.check_defined()?;
        Ok(Self {
            gains,
            surface: ObserverSurface::Derivative,
            adaptation: Adaptation::Adaptive,
            acceleration: AccelerationSource::Plant,
            t_hat0: [0.0; N],
            chi_hat0: [0.0; N],
        })
    }

    /// FASMDOB "without adaptive gain" (Fig. 7): `χ̂ ≡ chi`.
    pub fn fixed_gain(gains: FasmdobGains<N>, chi: [f64; N]) -> Result<Self, GainError> {
        let mut o = Self::new(gains)?;
        o.adaptation = Adaptation::Fixed;
        o.chi_hat0 = chi;
        Ok(o)
    }

    /// Chooses the observer surface (9) reading.
    pub fn with_surface(mut self, surface: ObserverSurface) -> Self {
        self.surface = surface;
        self
    }

    /// Chooses where `q̈` comes from (reported to the simulator).
    pub fn with_acceleration(mut self, source: AccelerationSource) -> Self {
        self.acceleration = source;
        self
    }

    /// Initial `T̂(0)` and `χ̂(0)` (with [`Adaptation::Fixed`], `χ̂(0)` is the fixed gain).
    pub fn with_initial_estimate(mut self, t_hat0: [f64; N], chi_hat0: [f64; N]) -> Self {
        self.t_hat0 = t_hat0;
        self.chi_hat0 = chi_hat0;
        self
    }

    /// The gains.
    pub fn gains(&self) -> &FasmdobGains<N> {
        &self.gains
    }

    /// The surface reading in use.
    pub fn surface(&self) -> ObserverSurface {
        self.surface
    }

    /// Adaptive or fixed `χ̂`.
    pub fn adaptation(&self) -> Adaptation {
        self.adaptation
    }

    /// `σᵢ` of (9) for the current input (decision in module docs).
    #[inline]
    pub fn sigma_i(&self, i: usize, input: &ObserverInput<'_, N>, x: &FasmdobState<N>) -> f64 {
        match self.surface {
            ObserverSurface::Derivative => {
                input.nominal_acceleration[i] + x.t_hat[i] - input.qdd[i]
            }
            ObserverSurface::AsPrinted => {
                let e_hat = x.phi[i] - input.qd[i];
                e_hat + self.injection_i(i, e_hat)
            }
        }
    }

    /// `ωᵢsig^{δᵢ}(ê) + ζᵢsig^{ϑᵢ}(ê) + K_aᵢê` (the injection of (8)).
    #[inline]
    fn injection_i(&self, i: usize, e_hat: f64) -> f64 {
        let g = &self.gains;
        let p = PowBase::new(e_hat.abs()); // one logarithm for both powers (math::PowBase)
        let sg = sgn(e_hat);
        let (p_delta, p_vartheta) = p.pow2(g.delta[i], g.vartheta[i]);
        g.omega_obs[i] * p_delta * sg + g.zeta[i] * p_vartheta * sg + g.k_a[i] * e_hat
    }
}

impl<const N: usize> DisturbanceObserver<N> for Fasmdob<N> {
    type State = FasmdobState<N>;

    fn name(&self) -> &'static str {
        match self.adaptation {
            Adaptation::Adaptive => "FASMDOB",
            Adaptation::Fixed => "FASMDOB (fixed gain)",
        }
    }

    fn initial_state(&self, m: &Measurement<N>) -> FasmdobState<N> {
        FasmdobState {
            phi: m.qd,
            t_hat: self.t_hat0,
            chi_hat: self.chi_hat0,
        }
    }

    #[inline]
    fn estimate(&self, x: &FasmdobState<N>) -> [f64; N] {
        x.t_hat
    }

    fn derivative(
        &self,
        input: &ObserverInput<'_, N>,
        x: &FasmdobState<N>,
    ) -> Result<FasmdobState<N>, ControlError> {
        let g = &self.gains;
        let mut dx = FasmdobState {
            phi: [0.0; N],
            t_hat: [0.0; N],
            chi_hat: [0.0; N],
        };
        for i in 0..N {
            let e_hat = x.phi[i] - input.qd[i];
            let inj = self.injection_i(i, e_hat);
            // (8)
            dx.phi[i] = input.nominal_acceleration[i] - inj + x.t_hat[i];
            // (9), decision "observer surface"
            let sigma = match self.surface {
                ObserverSurface::Derivative => {
                    input.nominal_acceleration[i] + x.t_hat[i] - input.qdd[i]
                }
                ObserverSurface::AsPrinted => e_hat + inj,
            };
            let a = sigma.abs();
            let p = PowBase::new(a);
            let sg = sgn(sigma);
            // (10)
            let (p_eta, p_gamma) = p.pow2(g.eta[i], g.gamma[i]);
            dx.t_hat[i] = -g.alpha_s[i] * p_eta * sg
                - g.beta_s[i] * p_gamma * sg
                - g.k_s[i] * sigma
                - x.chi_hat[i] * sg;
            // (11)
            dx.chi_hat[i] = match self.adaptation {
                Adaptation::Adaptive => g.mu[i] * (a - g.k1[i] * x.chi_hat[i]),
                Adaptation::Fixed => 0.0,
            };
        }
        Ok(dx)
    }

    fn acceleration_source(&self) -> Option<AccelerationSource> {
        match self.surface {
            ObserverSurface::Derivative => Some(self.acceleration),
            ObserverSurface::AsPrinted => None,
        }
    }

    fn diagnose(&self, m: &Measurement<N>, x: &FasmdobState<N>, d: &mut Diagnostics<N>) {
        d.t_hat = Some(x.t_hat);
        d.chi_hat = Some(x.chi_hat);
        d.e_hat = Some(core::array::from_fn(|i| x.phi[i] - m.qd[i]));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observers::test_support::rk4_toy_step;

    /// Toy plant in the observer's coordinates (7): `ẋ₂ = f₀(t) + T(t)`.
    struct Toy {
        f0: fn(f64) -> f64,
        t: fn(f64) -> f64,
    }

    /// RK4 of `(x₂, observer)` with the plant acceleration fed to the observer.
    fn run(obs: &Fasmdob<1>, toy: &Toy, t_end: f64, dt: f64) -> (FasmdobState<1>, f64) {
        let m0 = Measurement {
            t: 0.0,
            q: [0.0],
            qd: [0.3],
        };
        let mut x2 = m0.qd[0];
        let mut x = obs.initial_state(&m0);
        let deriv = |t: f64, x2: f64, x: &FasmdobState<1>| {
            let f0 = [(toy.f0)(t)];
            let qdd = [(toy.f0)(t) + (toy.t)(t)];
            let inp = ObserverInput {
                qd: &[x2],
                nominal_acceleration: &f0,
                qdd: &qdd,
            };
            (qdd[0], obs.derivative(&inp, x).unwrap())
        };
        let mut t = 0.0;
        while t < t_end - 1e-12 {
            rk4_toy_step(&deriv, t, dt, &mut x2, &mut x);
            t += dt;
        }
        (x, t)
    }

    fn table2_1d() -> FasmdobGains<1> {
        FasmdobGains::paper_table2_uniform(0)
    }

    #[test]
    fn sigma_equals_t_hat_minus_t() {
        // (A2): with the plant's q̈ = f₀ + T, σ = T̂ − T whatever φ is, and equals the
        // literal dê/dt + ωsig^δ(ê) + ζsig^ϑ(ê) + K_aê with dê/dt = φ̇ − q̈.
        let obs = Fasmdob::new(table2_1d()).unwrap();
        for &(phi, qd, f0, t, t_hat) in &[
            (0.3, 0.1, -2.0, 1.5, 0.2),
            (-1.0, 0.5, 0.7, -3.0, -2.9),
            (0.0, 0.0, 0.0, 0.25, 0.0),
        ] {
            let x = FasmdobState {
                phi: [phi],
                t_hat: [t_hat],
                chi_hat: [0.4],
            };
            let qdd = [f0 + t];
            let inp = ObserverInput {
                qd: &[qd],
                nominal_acceleration: &[f0],
                qdd: &qdd,
            };
            let sigma = obs.sigma_i(0, &inp, &x);
            assert!((sigma - (t_hat - t)).abs() < 1e-15);
            let dphi = obs.derivative(&inp, &x).unwrap().phi[0];
            let e_hat = phi - qd;
            let literal = (dphi - qdd[0]) + obs.injection_i(0, e_hat);
            assert!((literal - sigma).abs() < 1e-12, "{literal} vs {sigma}");
        }
    }

    #[test]
    fn converges_with_plant_acceleration() {
        // Constant plus slowly varying disturbance; arbitrary nominal drive.
        let toy = Toy {
            f0: |t| libm::sin(2.0 * t) - 0.5,
            t: |t| 2.0 + 0.5 * libm::sin(0.25 * t),
        };
        let obs = Fasmdob::new(table2_1d()).unwrap();
        let (x, t) = run(&obs, &toy, 0.5, 1e-4);
        let err = x.t_hat[0] - (toy.t)(t);
        // Paper: convergence in 0.05–0.12 s, steady errors ~1e-4..1e-3.
        assert!(err.abs() < 2e-3, "T̂ − T = {err} at t = {t}");
        assert!(
            x.chi_hat[0] >= 0.0 && x.chi_hat[0] < 0.1,
            "χ̂ = {}",
            x.chi_hat[0]
        );
        let (x, t) = run(&obs, &toy, 3.0, 1e-4);
        assert!((x.t_hat[0] - (toy.t)(t)).abs() < 2e-3);
        // Constant T: converges essentially exactly.
        let toy_c = Toy {
            f0: |t| libm::cos(t),
            t: |_| -1.7,
        };
        let (x, _) = run(&obs, &toy_c, 1.0, 1e-4);
        assert!((x.t_hat[0] + 1.7).abs() < 1e-6, "{}", x.t_hat[0]);
    }

    #[test]
    fn fixed_gain_variant_keeps_chi() {
        let toy = Toy {
            f0: |_| 0.0,
            t: |t| 1.0 + 0.3 * libm::sin(t),
        };
        let obs = Fasmdob::fixed_gain(table2_1d(), [0.5]).unwrap();
        assert_eq!(obs.adaptation(), Adaptation::Fixed);
        let (x, t) = run(&obs, &toy, 1.0, 1e-4);
        assert_eq!(x.chi_hat[0], 0.5);
        assert!((x.t_hat[0] - (toy.t)(t)).abs() < 5e-3);
    }

    #[test]
    fn as_printed_surface_also_converges() {
        let toy = Toy {
            f0: |t| libm::sin(t),
            t: |_| 1.2,
        };
        let obs = Fasmdob::new(table2_1d())
            .unwrap()
            .with_surface(ObserverSurface::AsPrinted);
        assert_eq!(
            <Fasmdob<1> as DisturbanceObserver<1>>::acceleration_source(&obs),
            None
        );
        let (x, _) = run(&obs, &toy, 5.0, 1e-4);
        assert!((x.t_hat[0] - 1.2).abs() < 1e-3, "{}", x.t_hat[0]);
    }

    #[test]
    fn table2_gains_validate() {
        assert!(FasmdobGains::paper_table2().validate().is_ok());
        let mut g = FasmdobGains::paper_table2();
        g.vartheta[2] = 1.2;
        let e = g.validate().unwrap_err();
        assert_eq!((e.field, e.index, e.value), ("vartheta", 2, 1.2));
        assert!(Fasmdob::new(g).is_ok(), "advisory only");
        g.eta[0] = -1.0;
        assert_eq!(Fasmdob::new(g).unwrap_err().field, "eta");
    }
}
