//! The dynamics entry points, generic over the model: `H(q)`, `C(q, q̇)`, `g(q)`, the
//! inverse dynamics `τ = H q̈ + C q̇ + g` and the forward dynamics `q̈ = H⁻¹(τ − C q̇ − g)`
//! of (1), and the free-floating base twist. Every function checks its pointers and the
//! finiteness of its inputs, and writes its outputs only on success.

use crate::io::{non_null, read_finite, write, write_matrix};
use crate::status::Status;
use fxt_control::{Dynamics, GeneratedModel};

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
    G::parametric(&values, 1.0).ok_or(Status::WrongModel)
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
        write_matrix(h_out, &m.mass_matrix(&q));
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
        write_matrix(c_out, &m.coriolis_matrix(&q, &qd));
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
        write(g_out, &m.gravity_torque(&q));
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
        write(tau_out, &m.inverse_dynamics(&q, &qd, &qdd));
    }
    Ok(())
}

/// `q̈ = H(q)⁻¹(τ − C(q, q̇) q̇ − g(q))` (the model's LDLᵀ solve).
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
        write(omega_out, &w);
        write(v_out, &v);
    }
    Ok(())
}
