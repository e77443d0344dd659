//! NumPy arguments and results of the dynamics functions.
//!
//! An argument is one state, shape `(dof,)`, or a batch of `k` states, shape `(k, dof)`;
//! anything NumPy can turn into such a `float64` array is accepted (lists, tuples, integer
//! arrays). Its values must be finite. A result has the argument's leading shape: `(dof,
//! dof)` or `(k, dof, dof)` for a matrix, `(dof,)` or `(k, dof)` for a vector. A result
//! is finite too: a value that overflows at a finite state raises `ValueError` naming the
//! model, the function, the state and the entry ([`finite_result`]), never an array with
//! `inf` or `NaN` in it.

use crate::errors::value_error;
use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{AllowTypeChange, IntoPyArray, PyArrayDyn, PyArrayLikeDyn};
use pyo3::prelude::*;

/// One argument, copied out of NumPy (row-major, so state `i` is
/// `data[i * dof..(i + 1) * dof]`).
pub struct States {
    /// The values.
    pub data: Vec<f64>,
    /// `Some(k)` for a batch of `k` states, `None` for one state.
    pub batch: Option<usize>,
}

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

impl States {
    /// Reads argument `name` of a model called `model` with `dof` coordinates.
    pub fn read(arg: &Bound<'_, PyAny>, name: &str, model: &str, dof: usize) -> PyResult<Self> {
        let expected = format!("shape ({dof},) or (k, {dof}) ({model} has {dof} coordinates)");
        if arg.is_none() {
            // NumPy would read None as NaN.
            return Err(value_error(format!(
                "{name}: expected an array of numbers of {expected}, got None"
            )));
        }
        let arr = arg
            .extract::<PyArrayLikeDyn<'_, f64, AllowTypeChange>>()
            .map_err(|e| {
                value_error(format!(
                    "{name}: expected an array of numbers of {expected}, got {}: {e}",
                    arg.get_type()
                        .name()
                        .map(|n| n.to_string())
                        .unwrap_or_else(|_| "?".into())
                ))
            })?;
        let view = arr.as_array();
        let shape = view.shape().to_vec();
        let batch = match shape.as_slice() {
            [n] if *n == dof => None,
            [k, n] if *n == dof => Some(*k),
            _ => {
                return Err(value_error(format!(
                    "{name} has shape {}; expected {expected}",
                    shape_text(&shape)
                )))
            }
        };
        let data: Vec<f64> = view.iter().copied().collect();
        if let Some((p, x)) = data.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            let at = match batch {
                Some(_) => format!("{name}[{}, {}]", p / dof, p % dof),
                None => format!("{name}[{p}]"),
            };
            return Err(value_error(format!("{at} = {x}: values must be finite")));
        }
        Ok(Self { data, batch })
    }

    /// Number of states.
    pub fn count(&self, dof: usize) -> usize {
        self.batch.unwrap_or(self.data.len() / dof.max(1))
    }

    /// `Ok` if `other` (argument `name`) has the same shape as `self` (argument `first`).
    pub fn same_shape(&self, first: &str, other: &States, name: &str, dof: usize) -> PyResult<()> {
        let shape = |s: &States| match s.batch {
            Some(k) => shape_text(&[k, dof]),
            None => shape_text(&[dof]),
        };
        if self.batch == other.batch {
            Ok(())
        } else {
            Err(value_error(format!(
                "{name} has shape {} but {first} has shape {}: pass one state to both or batches of the same length",
                shape(other),
                shape(self)
            )))
        }
    }

    /// A result with this argument's leading shape followed by `tail`.
    pub fn result<'py>(
        &self,
        py: Python<'py>,
        data: Vec<f64>,
        tail: &[usize],
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let mut shape: Vec<usize> = self.batch.into_iter().collect();
        shape.extend_from_slice(tail);
        let a = ArrayD::from_shape_vec(IxDyn(&shape), data).map_err(|e| {
            pyo3::exceptions::PyRuntimeError::new_err(format!(
                "internal error in fxt: result of shape {}: {e}",
                shape_text(&shape)
            ))
        })?;
        Ok(a.into_pyarray(py))
    }
}

/// `Ok` if every value of result `data` of function `what` of model `model` is finite;
/// else a `ValueError` naming the state (of `states`, `per_state` values each) and the
/// entry.
pub fn finite_result(
    model: &str,
    what: &str,
    data: &[f64],
    per_state: usize,
    states: &[(&str, &States)],
    dof: usize,
) -> PyResult<()> {
    let Some((p, x)) = data.iter().enumerate().find(|(_, x)| !x.is_finite()) else {
        return Ok(());
    };
    let k = p / per_state.max(1);
    let at: Vec<String> = states
        .iter()
        .map(|(name, s)| {
            let v = s.data.get(k * dof..(k + 1) * dof).unwrap_or(&[]);
            format!("{name} = {v:?}")
        })
        .collect();
    let which = match states.first().and_then(|(_, s)| s.batch) {
        Some(_) => format!("state {k}: "),
        None => String::new(),
    };
    Err(value_error(format!(
        "{what}: model {model}: {which}entry {} = {x} is not finite at {} (the state is outside what double precision can evaluate for this model)",
        p % per_state.max(1),
        at.join(", ")
    )))
}
