//! NumPy arguments and results of the dynamics functions.
//!
//! An argument is one state, shape `(dof,)`, or a batch of `k` states, shape `(k, dof)`;
//! anything NumPy can turn into such a `float64` array is accepted (lists, tuples, integer
//! arrays). Its values must be finite. A result has the argument's leading shape: `(dof,
//! dof)` or `(k, dof, dof)` for a matrix, `(dof,)` or `(k, dof)` for a vector.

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
