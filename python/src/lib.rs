//! # fxt (Python)
//!
//! The Python module `fxt`: a thin binding of the FXT crates.
//!
//! - [`model::Model`]: the generated dynamics of a model compiled into the module
//!   (`fxt_generated`), evaluated on NumPy arrays, one state or a batch per call.
//! - [`verify`]: `simulate`, `check`, `synthesize` and `certify`, which call the
//!   FXT library crates (`fxt-sim`, `fxt-proof`, `fxt-certify`, `fxt-synth`) exactly as the `verify` CLI does and return what its `--json`
//!   output holds, as Python objects.
//!
//! Errors become Python exceptions carrying the message the CLI prints after `error: `
//! ([`errors`]). Work runs without the GIL, and a panic is caught at the boundary and
//! raised as `RuntimeError` (it would be a bug).

mod arrays;
mod errors;
mod model;
mod values;
mod verify;

use pyo3::prelude::*;

/// Names of the models compiled into this module (the model files of `model/`, or of
/// `$FXT_MODEL_DIR`, when the module was built).
#[pyfunction]
fn models() -> Vec<&'static str> {
    fxt_generated::MODELS.iter().map(|m| m.name).collect()
}

/// FXT from Python: closed-form robot dynamics generated from URDF files, and the
/// simulation, gain checks, synthesis and certificates of FXT's fixed-time controllers.
///
/// ``fxt.models()`` lists the compiled models, ``fxt.Model(name)`` evaluates one, and
/// ``fxt.simulate``, ``fxt.check``, ``fxt.synthesize`` and ``fxt.certify`` are the
/// ``verify`` CLI's subcommands.
#[pymodule]
fn fxt(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(models, m)?)?;
    m.add_class::<model::Model>()?;
    m.add_class::<verify::Simulation>()?;
    m.add_function(wrap_pyfunction!(verify::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(verify::check, m)?)?;
    m.add_function(wrap_pyfunction!(verify::synthesize, m)?)?;
    m.add_function(wrap_pyfunction!(verify::certify, m)?)?;
    Ok(())
}
