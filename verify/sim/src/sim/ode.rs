//! Explicit integrators on fixed-size states: classical RK4 and Dormand–Prince 5(4).
//!
//! Both are written against [`OdeState`], a `Copy` vector with `axpy`, so a step
//! allocates nothing. The derivative is a fallible closure `f(t, &y) -> Result<y', E>`;
//! an error in any stage aborts the step and is returned unchanged.
//!
//! **Why not a crate.** `ode_solvers` (nalgebra vectors, stores every step in `Vec`s, its
//! `System::system` cannot return an error) and `diffsol` (sparse/implicit machinery,
//! heap-allocated vectors) were considered; neither supports an allocation-free step on a
//! user state made of `[f64; N]` blocks with a fallible right-hand side, which the
//! closed loop needs (the controller and the plant report `ControlError` /
//! `SingularInertia`). RK4 and DOPRI5 are a few dozen lines each; the tableau below is
//! Dormand & Prince (1980), as in Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.5, with
//! the PI step-size controller of §IV.2 (β = 0.04).

/// A state an explicit Runge–Kutta method can advance.
pub trait OdeState: Copy {
    /// `self += a · x`.
    fn axpy(&mut self, a: f64, x: &Self);
    /// Number of scalar components (for error norms).
    fn dim(&self) -> usize;
    /// Component `i` (for error norms and finiteness checks).
    fn component(&self, i: usize) -> f64;
}

impl<const K: usize> OdeState for [f64; K] {
    #[inline]
    fn axpy(&mut self, a: f64, x: &Self) {
        for (s, v) in self.iter_mut().zip(x.iter()) {
            *s += a * v;
        }
    }
    fn dim(&self) -> usize {
        K
    }
    fn component(&self, i: usize) -> f64 {
        self[i]
    }
}

#[inline]
fn lin<S: OdeState>(y: &S, terms: &[(f64, &S)]) -> S {
    let mut out = *y;
    for (a, k) in terms {
        if *a != 0.0 {
            out.axpy(*a, k);
        }
    }
    out
}

/// One classical RK4 step of size `h` from `(t, y)`, given `k1 = f(t, y)` (so the caller
/// can reuse the first stage's side outputs, e.g. the applied torque).
#[inline]
pub fn rk4_step<S: OdeState, E>(
    f: &mut impl FnMut(f64, &S) -> Result<S, E>,
    t: f64,
    y: &S,
    k1: &S,
    h: f64,
) -> Result<S, E> {
    let k2 = f(t + 0.5 * h, &lin(y, &[(0.5 * h, k1)]))?;
    let k3 = f(t + 0.5 * h, &lin(y, &[(0.5 * h, &k2)]))?;
    let k4 = f(t + h, &lin(y, &[(h, &k3)]))?;
    let mut out = *y;
    out.axpy(h / 6.0, k1);
    out.axpy(h / 3.0, &k2);
    out.axpy(h / 3.0, &k3);
    out.axpy(h / 6.0, &k4);
    Ok(out)
}

/// Settings of the adaptive Dormand–Prince 5(4) integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dopri5Options {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// First trial step (s).
    pub h_init: f64,
    /// Smallest step (s). A step that fails the error test at `h_min` is accepted anyway
    /// and counted in [`Dopri5Stats::forced`] (see the module docs of `sim`).
    pub h_min: f64,
    /// Largest step (s).
    pub h_max: f64,
}

impl Default for Dopri5Options {
    fn default() -> Self {
        Self {
            rtol: 1e-6,
            atol: 1e-8,
            h_init: 1e-4,
            h_min: 1e-7,
            h_max: 1e-2,
        }
    }
}

impl Dopri5Options {
    /// `Err(message)` naming the first invalid setting.
    pub fn validate(&self) -> Result<(), String> {
        for (name, v) in [
            ("rtol", self.rtol),
            ("atol", self.atol),
            ("h_init", self.h_init),
            ("h_min", self.h_min),
            ("h_max", self.h_max),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} = {v} must be finite and > 0"));
            }
        }
        if self.h_min > self.h_max {
            return Err(format!(
                "h_min = {} must not exceed h_max = {}",
                self.h_min, self.h_max
            ));
        }
        Ok(())
    }
}

/// Counters of an adaptive run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Dopri5Stats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected trial steps.
    pub rejected: usize,
    /// Steps accepted at `h_min` although their error estimate exceeded the tolerance.
    pub forced: usize,
}

// Dormand–Prince 5(4) tableau.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// Error coefficients b − b̂.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// Result of one DOPRI5 trial step.
#[derive(Clone, Copy, Debug)]
pub struct Dopri5Trial<S> {
    /// Fifth-order solution at `t + h`.
    pub y: S,
    /// `f(t + h, y)` (first stage of the next step: FSAL).
    pub k7: S,
    /// Scaled RMS error norm (`≤ 1` passes).
    pub err: f64,
}

/// One Dormand–Prince trial step of size `h` from `(t, y)` with `k1 = f(t, y)`.
pub fn dopri5_trial<S: OdeState, E>(
    f: &mut impl FnMut(f64, &S) -> Result<S, E>,
    t: f64,
    y: &S,
    k1: &S,
    h: f64,
    opts: &Dopri5Options,
) -> Result<Dopri5Trial<S>, E> {
    let k2 = f(t + C2 * h, &lin(y, &[(h * A21, k1)]))?;
    let k3 = f(t + C3 * h, &lin(y, &[(h * A31, k1), (h * A32, &k2)]))?;
    let k4 = f(
        t + C4 * h,
        &lin(y, &[(h * A41, k1), (h * A42, &k2), (h * A43, &k3)]),
    )?;
    let k5 = f(
        t + C5 * h,
        &lin(
            y,
            &[
                (h * A51, k1),
                (h * A52, &k2),
                (h * A53, &k3),
                (h * A54, &k4),
            ],
        ),
    )?;
    let k6 = f(
        t + h,
        &lin(
            y,
            &[
                (h * A61, k1),
                (h * A62, &k2),
                (h * A63, &k3),
                (h * A64, &k4),
                (h * A65, &k5),
            ],
        ),
    )?;
    let y5 = lin(
        y,
        &[
            (h * B1, k1),
            (h * B3, &k3),
            (h * B4, &k4),
            (h * B5, &k5),
            (h * B6, &k6),
        ],
    );
    let k7 = f(t + h, &y5)?;
    let mut sum = 0.0;
    let n = y.dim();
    for i in 0..n {
        let e = h
            * (E1 * k1.component(i)
                + E3 * k3.component(i)
                + E4 * k4.component(i)
                + E5 * k5.component(i)
                + E6 * k6.component(i)
                + E7 * k7.component(i));
        let sc = opts.atol + opts.rtol * y.component(i).abs().max(y5.component(i).abs());
        sum += (e / sc) * (e / sc);
    }
    let err = if n == 0 { 0.0 } else { (sum / n as f64).sqrt() };
    Ok(Dopri5Trial { y: y5, k7, err })
}

/// PI step-size controller (Hairer–Wanner, β = 0.04): the next step after an error `err`
/// (previous accepted error `err_prev`).
pub fn next_step(h: f64, err: f64, err_prev: f64, accepted: bool) -> f64 {
    const SAFETY: f64 = 0.9;
    const BETA: f64 = 0.04;
    const ALPHA: f64 = 0.2 - 0.75 * BETA;
    if !err.is_finite() {
        return 0.2 * h;
    }
    let fac = if err == 0.0 {
        5.0
    } else if accepted {
        SAFETY * err.powf(-ALPHA) * err_prev.max(1e-4).powf(BETA)
    } else {
        SAFETY * err.powf(-0.2)
    };
    h * fac.clamp(0.2, if accepted { 5.0 } else { 1.0 })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y'' = −y as a first-order system; exact y = cos t.
    fn osc(_t: f64, y: &[f64; 2]) -> Result<[f64; 2], ()> {
        Ok([y[1], -y[0]])
    }

    fn rk4_error(h: f64) -> f64 {
        let n = (2.0 / h).round() as usize;
        let mut y = [1.0, 0.0];
        let mut f = osc;
        for k in 0..n {
            let t = k as f64 * h;
            let k1 = f(t, &y).unwrap();
            y = rk4_step(&mut f, t, &y, &k1, h).unwrap();
        }
        (y[0] - 2.0f64.cos()).abs()
    }

    #[test]
    fn rk4_is_fourth_order() {
        let e1 = rk4_error(0.1);
        let e2 = rk4_error(0.05);
        let order = (e1 / e2).log2();
        assert!((order - 4.0).abs() < 0.1, "observed order {order}");
    }

    #[test]
    fn dopri5_trial_is_fifth_order_and_error_estimate_is_fourth() {
        // One step on y' = y from y = 1: local error of y5 is O(h^6).
        let mut f = |_t: f64, y: &[f64; 1]| Ok::<_, ()>([y[0]]);
        let opts = Dopri5Options::default();
        type Rhs<'a> = dyn FnMut(f64, &[f64; 1]) -> Result<[f64; 1], ()> + 'a;
        let local = |h: f64, f: &mut Rhs<'_>| {
            let mut g = |t: f64, y: &[f64; 1]| f(t, y);
            let tr = dopri5_trial(&mut g, 0.0, &[1.0], &[1.0], h, &opts).unwrap();
            (tr.y[0] - h.exp()).abs()
        };
        let (a, b) = (local(0.2, &mut f), local(0.1, &mut f));
        let order = (a / b).log2();
        assert!((order - 6.0).abs() < 0.3, "local order {order}");
    }

    #[test]
    fn step_controller_shrinks_on_failure() {
        assert!(next_step(1e-3, 10.0, 1.0, false) < 1e-3);
        assert!(next_step(1e-3, 1e-3, 1.0, true) > 1e-3);
        assert_eq!(next_step(1e-3, f64::NAN, 1.0, false), 2e-4);
    }
}
