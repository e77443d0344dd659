//! A tracking law plus a disturbance observer on a nominal model: one [`Controller`].
//!
//! ```text
//! τ = H₀(q) (q̈_d + u − T̂) + C₀(q, q̇) q̇ + g₀(q)  =  inverse_dynamics₀(q, q̇, q̈_d + u − T̂)
//! ```
//!
//! with `u` from the [`TrackingLaw`] and `T̂` from the [`DisturbanceObserver`]. For the NFTSMC
//! this is (21) with two corrections (see [`crate::laws::nftsm_surface`] and [`crate::laws::reaching_laws`] for the
//! surface-side ones):
//!
//! **Decision "sign of the estimate".** (17) and (21) print `+T̂` inside `H₀(…)`. The plant
//! (7) gives `ë = H₀⁻¹(τ − C₀q̇) + T − q̈_d`, so with `+T̂` the closed loop would be
//! `ṡ = R(s) + T + T̂ → R(s) + 2T` once the observer converges (`T̂ → T`, Theorem 1): the
//! disturbance is doubled, not cancelled. The proof's (24) keeps a residual `+Tᵢ`
//! (`Πᵢ = sᵢTᵢ`, convergence region (32)) that is small only if read as the estimation error
//! `T̃ = T − T̂` of Theorem 1 — i.e. with `−T̂` in the torque. The estimate therefore enters
//! as `−T̂`, here and in the FTC (46) which has the same misprint. Test:
//! `tests/closed_loop_identity.rs::estimate_sign_cancels_and_plus_sign_doubles`.
//!
//! `g₀` is the nominal model's gravity torque (zero in orbit, where (21) has none); including
//! it is the natural extension of the computed-torque structure to models with gravity.

use crate::controller::state::{ControllerState, StateVector};
use crate::controller::{
    check_finite, tracking_errors, AccelerationSource, ControlError, Controller, Diagnostics,
    Measurement, Reference,
};
use crate::laws::TrackingLaw;
use crate::model::dynamics::Dynamics;
use crate::observers::{DisturbanceObserver, ObserverInput};

/// A [`TrackingLaw`] `L` with disturbance compensation by observer `O` on nominal model `M`.
#[derive(Clone, Copy, Debug)]
pub struct ObserverBasedController<M, L, O> {
    model: M,
    law: L,
    observer: O,
    name: &'static str,
}

impl<M, L, O> ObserverBasedController<M, L, O> {
    /// Composes a nominal model (`H₀`, `C₀`, `g₀`), a law and an observer.
    pub fn new(model: M, law: L, observer: O) -> Self {
        Self {
            model,
            law,
            observer,
            name: "controller",
        }
    }

    /// Sets the name returned by [`Controller::name`].
    pub fn with_name(mut self, name: &'static str) -> Self {
        self.name = name;
        self
    }

    /// The nominal model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The tracking law.
    pub fn law(&self) -> &L {
        &self.law
    }

    /// The observer.
    pub fn observer(&self) -> &O {
        &self.observer
    }

    /// Replaces the observer (e.g. FASMDOB → FTDOB for Fig. 6), keeping model and law.
    pub fn with_observer<P>(self, observer: P) -> ObserverBasedController<M, L, P> {
        ObserverBasedController {
            model: self.model,
            law: self.law,
            observer,
            name: self.name,
        }
    }
}

impl<const N: usize, M, L, O> Controller<N> for ObserverBasedController<M, L, O>
where
    M: Dynamics<N>,
    L: TrackingLaw<N>,
    O: DisturbanceObserver<N>,
{
    type State = ControllerState<L::State, O::State>;

    fn name(&self) -> &'static str {
        self.name
    }

    fn initial_state(&self, m: &Measurement<N>, r: &Reference<N>) -> Self::State {
        let (e, ed) = tracking_errors(m, r);
        ControllerState {
            law: self.law.initial_state(&e, &ed),
            observer: self.observer.initial_state(m),
        }
    }

    fn torque(
        &self,
        m: &Measurement<N>,
        r: &Reference<N>,
        x: &Self::State,
    ) -> Result<[f64; N], ControlError> {
        let (e, ed) = tracking_errors(m, r);
        let u = self.law.error_acceleration(&e, &ed, &x.law)?;
        let t_hat = self.observer.estimate(&x.observer);
        check_finite("disturbance estimate t_hat", &t_hat)?;
        let mut v = [0.0; N];
        for i in 0..N {
            // Decision "sign of the estimate": −T̂ (module docs).
            v[i] = r.qdd[i] + u[i] - t_hat[i];
        }
        let tau = self.model.inverse_dynamics(&m.q, &m.qd, &v);
        check_finite("torque", &tau)?;
        Ok(tau)
    }

    fn state_derivative(
        &self,
        m: &Measurement<N>,
        r: &Reference<N>,
        x: &Self::State,
        tau: &[f64; N],
        qdd: &[f64; N],
    ) -> Result<Self::State, ControlError> {
        let (e, ed) = tracking_errors(m, r);
        let law = self.law.state_derivative(&e, &ed, &x.law);
        let f0 = if O::NEEDS_NOMINAL {
            let f0 = self.model.forward_dynamics(&m.q, &m.qd, tau)?;
            check_finite("nominal acceleration H0^-1(tau - C0 qd - g0)", &f0)?;
            f0
        } else {
            [0.0; N]
        };
        let input = ObserverInput {
            qd: &m.qd,
            nominal_acceleration: &f0,
            qdd,
        };
        let observer = self.observer.derivative(&input, &x.observer)?;
        let dx = ControllerState { law, observer };
        // `is_finite` checks the blocks directly; the element-wise search only runs on failure.
        if !dx.is_finite() {
            if let Some((index, value)) = dx.first_non_finite() {
                return Err(ControlError::NonFinite {
                    quantity: "controller state derivative",
                    index,
                    value,
                });
            }
        }
        Ok(dx)
    }

    fn sliding_variable(
        &self,
        m: &Measurement<N>,
        r: &Reference<N>,
        x: &Self::State,
    ) -> Option<[f64; N]> {
        let (e, ed) = tracking_errors(m, r);
        self.law.sliding_variable(&e, &ed, &x.law)
    }

    fn diagnostics(&self, m: &Measurement<N>, r: &Reference<N>, x: &Self::State) -> Diagnostics<N> {
        let (e, ed) = tracking_errors(m, r);
        let mut d = Diagnostics::new(e, ed);
        self.law.diagnose(&e, &ed, &x.law, &mut d);
        self.observer.diagnose(m, &x.observer, &mut d);
        d
    }

    fn acceleration_source(&self) -> Option<AccelerationSource> {
        self.observer.acceleration_source()
    }
}
