//! The dynamics entry points, generic over the model: `H(q)`, `C(q, q̇)`, `g(q)`, the
//! inverse dynamics `τ = H q̈ + C q̇ + g` and the forward dynamics `q̈ = H⁻¹(τ − C q̇ − g)`
//! of (1), and the free-floating base twist. Every function checks its pointers and the
//! finiteness of its inputs, and writes its outputs only on success.

use crate::io::{non_null, read_finite, write, write_matrix};
use crate::status::Status;
use fxt_control::{Dynamics, GeneratedModel};

/// `Err(NonFiniteResult)` unless every value is finite (parameters can make `H` infinite).
fn finite<'a>(values: impl IntoIterator<Item = &'a f64>) -> Result<(), Status> {
    if values.into_iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Status::NonFiniteResult)
    }
}

/// The parametrised model of `G` with the numbers at `params` (`P` of them, in
/// `G::PARAM_NAMES` order). The one place the FFI builds a parametrised model.
///
/// # Safety
/// `params` is NULL or points to `P` readable doubles.
pub unsafe fn parametric<G: GeneratedModel<N>, const N: usize, const P: usize>(
    params: *const f64,
) -> Result<G::Parametric, Status> {
    // SAFETY: forwarded from the caller.
    let values = unsafe { read_finite::<P>(params)? };
    // A wrong count is a model mismatch; a number outside `Params::RANGES` (or whose
    // derived values overflow) is a bad argument.
    G::parametric(&values, 1.0).map_err(|e| match e {
        fxt_control::ParamsError::Count { .. } => Status::WrongModel,
        _ => Status::BadArgument,
    })
}

/// `H(q)`, row-major `N×N`.
///
/// # Safety
/// Pointers are NULL or point to arrays of the documented sizes.
pub unsafe fn mass_matrix<M: Dynamics<N>, const N: usize>(
    m: &M,
    q: *const f64,
    h_out: *mut f64,
) -> Result<(), Status> {
    non_null(h_out)?;
    // SAFETY: forwarded from the caller.
    unsafe {
        let q = read_finite::<N>(q)?;
        let h = m.mass_matrix(&q);
        finite(h.iter().flatten())?;
        write_matrix(h_out, &h);
    }
    Ok(())
}

/// `C(q, q̇)`, row-major `N×N`.
///
/// # Safety
/// Pointers are NULL or point to arrays of the documented sizes.
pub unsafe fn coriolis_matrix<M: Dynamics<N>, const N: usize>(
    m: &M,
    q: *const f64,
    qd: *const f64,
    c_out: *mut f64,
) -> Result<(), Status> {
    non_null(c_out)?;
    // SAFETY: forwarded from the caller.
    unsafe {
        let (q, qd) = (read_finite::<N>(q)?, read_finite::<N>(qd)?);
        let c = m.coriolis_matrix(&q, &qd);
        finite(c.iter().flatten())?;
        write_matrix(c_out, &c);
    }
    Ok(())
}

/// `H(q)` and `C(q, q̇)` in one fused evaluation, both row-major `N×N`.
///
/// # Safety
/// Pointers are NULL or point to arrays of the documented sizes.
pub unsafe fn mass_and_coriolis<M: Dynamics<N>, const N: usize>(
    m: &M,
    q: *const f64,
    qd: *const f64,
    h_out: *mut f64,
    c_out: *mut f64,
) -> Result<(), Status> {
    non_null(h_out)?;
    non_null(c_out)?;
    // SAFETY: forwarded from the caller.
    unsafe {
        let (q, qd) = (read_finite::<N>(q)?, read_finite::<N>(qd)?);
        let (h, c) = m.mass_and_coriolis(&q, &qd);
        finite(h.iter().flatten().chain(c.iter().flatten()))?;
        write_matrix(h_out, &h);
        write_matrix(c_out, &c);
    }
    Ok(())
}

/// `g(q)`.
///
/// # Safety
/// Pointers are NULL or point to arrays of the documented sizes.
pub unsafe fn gravity<M: Dynamics<N>, const N: usize>(
    m: &M,
    q: *const f64,
    g_out: *mut f64,
) -> Result<(), Status> {
    non_null(g_out)?;
    // SAFETY: forwarded from the caller.
    unsafe {
        let q = read_finite::<N>(q)?;
        let g = m.gravity_torque(&q);
        finite(&g)?;
        write(g_out, &g);
    }
    Ok(())
}

/// `τ = H(q) q̈ + C(q, q̇) q̇ + g(q)`.
///
/// # Safety
/// Pointers are NULL or point to arrays of the documented sizes.
pub unsafe fn inverse_dynamics<M: Dynamics<N>, const N: usize>(
    m: &M,
    q: *const f64,
    qd: *const f64,
    qdd: *const f64,
    tau_out: *mut f64,
) -> Result<(), Status> {
    non_null(tau_out)?;
    // SAFETY: forwarded from the caller.
    unsafe {
        let (q, qd, qdd) = (
            read_finite::<N>(q)?,
            read_finite::<N>(qd)?,
            read_finite::<N>(qdd)?,
        );
        let tau = m.inverse_dynamics(&q, &qd, &qdd);
        finite(&tau)?;
        write(tau_out, &tau);
    }
    Ok(())
}

/// `q̈ = H(q)⁻¹(τ − C(q, q̇) q̇ − g(q))` (the model's LDLᵀ solve); a non-finite result
/// (an `H` with a tiny pivot) is reported as [`Status::SingularInertia`].
///
/// # Safety
/// Pointers are NULL or point to arrays of the documented sizes.
pub unsafe fn forward_dynamics<M: Dynamics<N>, const N: usize>(
    m: &M,
    q: *const f64,
    qd: *const f64,
    tau: *const f64,
    qdd_out: *mut f64,
) -> Result<(), Status> {
    non_null(qdd_out)?;
    // SAFETY: forwarded from the caller.
    unsafe {
        let (q, qd, tau) = (
            read_finite::<N>(q)?,
            read_finite::<N>(qd)?,
            read_finite::<N>(tau)?,
        );
        let qdd = m
            .forward_dynamics(&q, &qd, &tau)
            .map_err(|_| Status::SingularInertia)?;
        if !qdd.iter().all(|v| v.is_finite()) {
            return Err(Status::SingularInertia);
        }
        write(qdd_out, &qdd);
    }
    Ok(())
}

/// The base twist under zero momentum: angular velocity `ω₀` and origin velocity `v₀`,
/// both in base-frame components.
///
/// # Safety
/// Pointers are NULL or point to arrays of the documented sizes.
pub unsafe fn base_twist<M: Dynamics<N>, const N: usize>(
    m: &M,
    q: *const f64,
    qd: *const f64,
    omega_out: *mut f64,
    v_out: *mut f64,
) -> Result<(), Status> {
    non_null(omega_out)?;
    non_null(v_out)?;
    // SAFETY: forwarded from the caller.
    unsafe {
        let (q, qd) = (read_finite::<N>(q)?, read_finite::<N>(qd)?);
        let (w, v) = m
            .floating_base_twist(&q, &qd)
            .ok_or(Status::NotFreeFloating)?;
        finite(w.iter().chain(&v))?;
        write(omega_out, &w);
        write(v_out, &v);
    }
    Ok(())
}

/// `sin x` and `cos x` as the generated dynamics compute them (the `libm` crate's `sincos`,
/// a port of musl's), so that C code can evaluate its own signals bit for bit like Rust
/// (the system's `sin`/`cos` may differ in the last bit). Writes nothing on a NULL output.
///
/// # Safety
/// `s_out` and `c_out` are NULL or point to a writable double each.
#[no_mangle]
pub unsafe extern "C" fn fxt_sincos(x: f64, s_out: *mut f64, c_out: *mut f64) -> i32 {
    crate::status::guard(|| {
        non_null(s_out)?;
        non_null(c_out)?;
        let (s, c) = fxt_control::math::sin_cos(x);
        // SAFETY: both non-NULL, one writable double each (caller's contract).
        unsafe {
            s_out.write_unaligned(s);
            c_out.write_unaligned(c);
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use fxt_control::SingularInertia;

    /// A fixed-base 1-DOF model (no base twist) with a configurable inertia.
    struct Pendulum(f64);

    impl Dynamics<1> for Pendulum {
        fn coordinates(&self) -> [&'static str; 1] {
            ["joint"]
        }
        fn mass_matrix(&self, _q: &[f64; 1]) -> [[f64; 1]; 1] {
            [[self.0]]
        }
        fn coriolis_matrix(&self, _q: &[f64; 1], _qd: &[f64; 1]) -> [[f64; 1]; 1] {
            [[0.0]]
        }
        fn gravity_torque(&self, q: &[f64; 1]) -> [f64; 1] {
            [9.81 * q[0].sin()]
        }
        fn inverse_dynamics(&self, q: &[f64; 1], _qd: &[f64; 1], a: &[f64; 1]) -> [f64; 1] {
            [self.0 * a[0] + self.gravity_torque(q)[0]]
        }
        fn forward_dynamics(
            &self,
            q: &[f64; 1],
            _qd: &[f64; 1],
            tau: &[f64; 1],
        ) -> Result<[f64; 1], SingularInertia> {
            if self.0 > 0.0 {
                Ok([(tau[0] - self.gravity_torque(q)[0]) / self.0])
            } else {
                Err(SingularInertia {
                    pivot: 0,
                    value: self.0,
                })
            }
        }
    }

    #[test]
    fn fixed_base_and_singular_and_infinite_results_are_refused_untouched() {
        let (q, qd, tau) = ([0.3], [0.0], [1.0]);
        let (mut w, mut v, mut out) = ([7.0; 3], [7.0; 3], [7.0]);
        let r = unsafe {
            base_twist(
                &Pendulum(1.0),
                q.as_ptr(),
                qd.as_ptr(),
                w.as_mut_ptr(),
                v.as_mut_ptr(),
            )
        };
        assert_eq!(r, Err(Status::NotFreeFloating));
        assert_eq!((w, v), ([7.0; 3], [7.0; 3]));
        let r = unsafe {
            forward_dynamics(
                &Pendulum(-1.0),
                q.as_ptr(),
                qd.as_ptr(),
                tau.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        assert_eq!(r, Err(Status::SingularInertia));
        let mut h = [7.0];
        let r = unsafe { mass_matrix(&Pendulum(f64::INFINITY), q.as_ptr(), h.as_mut_ptr()) };
        assert_eq!(r, Err(Status::NonFiniteResult));
        assert_eq!((out, h), ([7.0], [7.0]));
    }
}
