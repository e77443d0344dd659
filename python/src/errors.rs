//! Library errors as Python exceptions, and running work without the GIL.
//!
//! The message of every exception raised for a library error is the error's `Display`,
//! i.e. what the `verify` CLI prints after `error: `. The exception type says what kind
//! of failure it was:
//!
//! | failure | exception |
//! |---|---|
//! | a file that cannot be read or written (the error's cause is an `io::Error`) | `FileNotFoundError`, `PermissionError`, else `OSError` |
//! | a simulation that stopped (divergence, singular inertia) | `RuntimeError` |
//! | anything else: an unknown name, a malformed or out-of-range value | `ValueError` |
//! | a panic inside the library (a bug) | `RuntimeError` |

use pyo3::exceptions::{
    PyFileNotFoundError, PyOSError, PyPermissionError, PyRuntimeError, PyValueError,
};
use pyo3::prelude::*;
use std::error::Error;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// A `ValueError` with message `msg`.
pub fn value_error(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

/// The Python exception for library error `e` (module docs).
pub fn library_error(e: &(dyn Error + 'static)) -> PyErr {
    let msg = e.to_string();
    let mut cause: Option<&(dyn Error + 'static)> = Some(e);
    while let Some(c) = cause {
        if let Some(io) = c.downcast_ref::<std::io::Error>() {
            return match io.kind() {
                std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(msg),
                std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(msg),
                _ => PyOSError::new_err(msg),
            };
        }
        cause = c.source();
    }
    PyValueError::new_err(msg)
}

/// The text of a panic payload.
fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "(no message)".to_string()
    }
}

/// Runs `f` with the GIL released. A panic in `f` is caught here and raised as
/// `RuntimeError` instead of unwinding into Python.
pub fn detached<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    F: FnOnce() -> PyResult<T> + Send,
    T: Send,
{
    py.detach(move || {
        catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|p| {
            Err(PyRuntimeError::new_err(format!(
                "internal error in fxt (please report it): {}",
                panic_message(p.as_ref())
            )))
        })
    })
}
