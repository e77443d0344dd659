//! Reading caller-owned C arrays and structs, and writing results only after success.

use crate::status::Status;

/// Reads `K` doubles from `p` (NULL → [`Status::NullPointer`]), all finite
/// ([`Status::NonFinite`] otherwise).
///
/// # Safety
/// `p` is NULL or points to `K` readable doubles.
#[inline]
pub unsafe fn read_finite<const K: usize>(p: *const f64) -> Result<[f64; K], Status> {
    let v = read_any::<K>(p)?;
    if v.iter().all(|x| x.is_finite()) {
        Ok(v)
    } else {
        Err(Status::NonFinite)
    }
}

/// Reads `K` doubles from `p` (NULL → [`Status::NullPointer`]) without checking them.
///
/// # Safety
/// `p` is NULL or points to `K` readable doubles.
#[inline]
pub unsafe fn read_any<const K: usize>(p: *const f64) -> Result<[f64; K], Status> {
    if p.is_null() {
        return Err(Status::NullPointer);
    }
    // SAFETY: the caller guarantees K readable doubles; unaligned reads are allowed.
    Ok(unsafe { core::ptr::read_unaligned(p.cast::<[f64; K]>()) })
}

/// Reads a `T` from `p` (NULL → [`Status::NullPointer`]).
///
/// # Safety
/// `p` is NULL or points to a readable, initialised `T`.
#[inline]
pub unsafe fn read_struct<T: Copy>(p: *const T) -> Result<T, Status> {
    if p.is_null() {
        return Err(Status::NullPointer);
    }
    // SAFETY: the caller guarantees a readable T; unaligned reads are allowed.
    Ok(unsafe { core::ptr::read_unaligned(p) })
}

/// `f` of the `T` at `p` (NULL → [`Status::NullPointer`]): borrowed in place when `p` is
/// aligned for `T` (no copy of a large struct), else read into a local copy first.
///
/// # Safety
/// `p` is NULL or points to a readable, initialised `T` that nothing writes during the
/// call (the threading rule of the header).
#[inline]
pub unsafe fn with_struct<T: Copy, R>(p: *const T, f: impl FnOnce(&T) -> R) -> Result<R, Status> {
    if p.is_null() {
        return Err(Status::NullPointer);
    }
    if p.is_aligned() {
        // SAFETY: non-NULL, aligned, and a readable initialised T not written meanwhile
        // (caller's contract).
        Ok(f(unsafe { &*p }))
    } else {
        // SAFETY: the caller guarantees a readable T; unaligned reads are allowed.
        Ok(f(&unsafe { core::ptr::read_unaligned(p) }))
    }
}

/// `Err(NullPointer)` if `p` is NULL: output pointers are checked before any work.
#[inline]
pub fn non_null<T>(p: *mut T) -> Result<(), Status> {
    if p.is_null() {
        Err(Status::NullPointer)
    } else {
        Ok(())
    }
}

/// Writes `v` to `p` (checked non-NULL before).
///
/// # Safety
/// `p` is non-NULL and points to `K` writable doubles.
#[inline]
pub unsafe fn write<const K: usize>(p: *mut f64, v: &[f64; K]) {
    // SAFETY: the caller guarantees K writable doubles.
    unsafe { core::ptr::write_unaligned(p.cast::<[f64; K]>(), *v) }
}

/// Writes the `N×N` matrix `m` row-major to `p` (checked non-NULL before).
///
/// # Safety
/// `p` is non-NULL and points to `N·N` writable doubles.
#[inline]
pub unsafe fn write_matrix<const N: usize>(p: *mut f64, m: &[[f64; N]; N]) {
    // SAFETY: `[[f64; N]; N]` is N·N contiguous doubles, row after row.
    unsafe { core::ptr::write_unaligned(p.cast::<[[f64; N]; N]>(), *m) }
}
