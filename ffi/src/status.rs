//! Status codes of every entry point, their texts, and the guard that turns a panic into
//! [`Status::Internal`] instead of unwinding into C.

use core::ffi::c_char;

/// What an entry point returns (`fxt_status` in C, an `int32_t`). `Ok` is 0; on any other
/// code the function has written nothing to its outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(i32)]
pub enum Status {
    /// Success.
    Ok = 0,
    /// A required pointer argument is NULL.
    NullPointer = 1,
    /// An input value is NaN or infinite.
    NonFinite = 2,
    /// The inertia matrix `H(q)` (or the nominal `H₀`) is not positive definite.
    SingularInertia = 3,
    /// A gain makes the control law undefined (out of its range).
    BadGain = 4,
    /// The struct belongs to another model (wrong degrees of freedom or controller tag).
    WrongModel = 5,
    /// The controller state was not initialised by `fxt_<model>_controller_init`.
    NotInitialized = 6,
    /// A scalar argument is out of range (a step `dt <= 0`, a nominal factor `<= 0`).
    BadArgument = 7,
    /// A computed result is not finite (a torque, a state derivative, or a dynamics output
    /// of parameters that make `H` infinite).
    NonFiniteResult = 8,
    /// The model has no floating base (`base_twist` of a fixed-base model).
    NotFreeFloating = 9,
    /// An internal error (a bug): the panic was caught at the boundary.
    Internal = 10,
}

impl Status {
    /// Every code, in order.
    pub const ALL: [Status; 11] = [
        Status::Ok,
        Status::NullPointer,
        Status::NonFinite,
        Status::SingularInertia,
        Status::BadGain,
        Status::WrongModel,
        Status::NotInitialized,
        Status::BadArgument,
        Status::NonFiniteResult,
        Status::NotFreeFloating,
        Status::Internal,
    ];

    /// The C enumerator name (`FXT_OK`, `FXT_ERR_NULL_POINTER`, …).
    pub fn c_name(self) -> &'static str {
        match self {
            Status::Ok => "FXT_OK",
            Status::NullPointer => "FXT_ERR_NULL_POINTER",
            Status::NonFinite => "FXT_ERR_NON_FINITE",
            Status::SingularInertia => "FXT_ERR_SINGULAR_INERTIA",
            Status::BadGain => "FXT_ERR_BAD_GAIN",
            Status::WrongModel => "FXT_ERR_WRONG_MODEL",
            Status::NotInitialized => "FXT_ERR_NOT_INITIALIZED",
            Status::BadArgument => "FXT_ERR_BAD_ARGUMENT",
            Status::NonFiniteResult => "FXT_ERR_NON_FINITE_RESULT",
            Status::NotFreeFloating => "FXT_ERR_NOT_FREE_FLOATING",
            Status::Internal => "FXT_ERR_INTERNAL",
        }
    }

    /// The text `fxt_status_message` returns (NUL-terminated).
    pub fn message(self) -> &'static str {
        match self {
            Status::Ok => "ok\0",
            Status::NullPointer => "a required pointer argument is NULL\0",
            Status::NonFinite => "an input value is NaN or infinite\0",
            Status::SingularInertia => {
                "the inertia matrix H(q) (or the nominal H0) is not positive definite\0"
            }
            Status::BadGain => "a gain makes the control law undefined (out of its range)\0",
            Status::WrongModel => {
                "the struct belongs to another model (degrees of freedom or controller tag)\0"
            }
            Status::NotInitialized => {
                "the controller state was not initialised by _controller_init\0"
            }
            Status::BadArgument => {
                "a scalar argument is out of range (dt <= 0, nominal factor <= 0)\0"
            }
            Status::NonFiniteResult => {
                "a computed result (torque, state derivative, dynamics output) is not finite\0"
            }
            Status::NotFreeFloating => "the model has no floating base\0",
            Status::Internal => "internal error (a bug in fxt-ffi): please report it\0",
        }
    }
}

/// The text of a status code; unknown codes give `"unknown status code"`. The string is
/// static: never free it.
#[no_mangle]
pub extern "C" fn fxt_status_message(code: i32) -> *const c_char {
    let text = Status::ALL
        .iter()
        .find(|s| **s as i32 == code)
        .map_or("unknown status code\0", |s| s.message());
    text.as_ptr().cast()
}

/// Runs `f`, mapping its error to the code and a panic to [`Status::Internal`] (the last
/// resort: no input is meant to reach a panic, every entry point checks its arguments).
#[inline]
pub fn guard(f: impl FnOnce() -> Result<(), Status>) -> i32 {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(Ok(())) => Status::Ok as i32,
        Ok(Err(s)) => s as i32,
        Err(_) => Status::Internal as i32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_inside_the_guard_is_the_internal_status() {
        let prev = std::panic::take_hook();
        std::panic::set_hook(Box::new(|_| {}));
        let code = guard(|| panic!("a bug"));
        std::panic::set_hook(prev);
        assert_eq!(code, Status::Internal as i32);
        assert_eq!(guard(|| Err(Status::BadGain)), 4);
        assert_eq!(guard(|| Ok(())), 0);
    }

    #[test]
    fn every_code_has_its_own_message() {
        let texts: std::collections::BTreeSet<_> =
            Status::ALL.iter().map(|s| s.message()).collect();
        assert_eq!(texts.len(), Status::ALL.len());
        for s in Status::ALL {
            // SAFETY: fxt_status_message returns a static NUL-terminated string.
            let c = unsafe { std::ffi::CStr::from_ptr(fxt_status_message(s as i32)) };
            assert_eq!(c.to_str().ok(), Some(s.message().trim_end_matches('\0')));
        }
        let unknown = unsafe { std::ffi::CStr::from_ptr(fxt_status_message(99)) };
        assert_eq!(unknown.to_str().ok(), Some("unknown status code"));
    }
}
