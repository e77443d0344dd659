//! `fxt.Model`: the generated dynamics of one compiled model.
//!
//! The model size `N` is a const generic of the generated code; [`Erased`] hides it behind
//! slices so that one Python class serves every model. Each method of [`Erased`] evaluates
//! a whole batch (states laid end to end) in one monomorphised loop, so a batch costs one
//! crossing of the Python boundary and runs without the GIL.

use crate::arrays::{finite_result, States};
use crate::errors::{detached, library_error, value_error};
use fxt_control::{Dynamics, GeneratedModel, SingularInertia};
use fxt_sim::model::{ModelHandle, ModelVisitor};
use numpy::PyArrayDyn;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// A model's dynamics over batches of states (slices of `k · N` values).
trait Erased: Send + Sync {
    /// `H(q)`, `k · N · N` values.
    fn mass_matrix(&self, q: &[f64], h: &mut [f64]);
    /// `C(q, q̇)`.
    fn coriolis_matrix(&self, q: &[f64], qd: &[f64], c: &mut [f64]);
    /// `H(q)` and `C(q, q̇)` by the fused function.
    fn mass_and_coriolis(&self, q: &[f64], qd: &[f64], h: &mut [f64], c: &mut [f64]);
    /// `H(q)` and the bias `C(q, q̇) q̇ + g(q)` by the fused function.
    fn mass_and_bias(&self, q: &[f64], qd: &[f64], h: &mut [f64], b: &mut [f64]);
    /// `g(q)`, `k · N` values.
    fn gravity_torque(&self, q: &[f64], g: &mut [f64]);
    /// `τ(q, q̇, q̈)`.
    fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]);
    /// `q̈(q, q̇, τ)`; the first state whose inertia is singular stops it.
    fn forward_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), (usize, SingularInertia)>;
    /// `(ω₀, v₀)`, `k · 3` values each; `false` for a model without a floating base.
    fn base_twist(&self, q: &[f64], qd: &[f64], w: &mut [f64], v: &mut [f64]) -> bool;
}

/// One variant (specialised or parametrised) of a model with `N` coordinates.
struct Variant<M, const N: usize>(M);

/// `s` (exactly `N` values, as `chunks_exact` yields) as an array.
fn arr<const N: usize>(s: &[f64]) -> [f64; N] {
    core::array::from_fn(|i| s[i])
}

fn put_matrix<const N: usize>(m: &[[f64; N]; N], out: &mut [f64]) {
    for (row, o) in m.iter().zip(out.chunks_exact_mut(N)) {
        o.copy_from_slice(row);
    }
}

impl<M: Dynamics<N> + Send + Sync, const N: usize> Erased for Variant<M, N> {
    fn mass_matrix(&self, q: &[f64], h: &mut [f64]) {
        for (q, h) in q.chunks_exact(N).zip(h.chunks_exact_mut(N * N)) {
            put_matrix(&self.0.mass_matrix(&arr(q)), h);
        }
    }

    fn coriolis_matrix(&self, q: &[f64], qd: &[f64], c: &mut [f64]) {
        for ((q, qd), c) in q
            .chunks_exact(N)
            .zip(qd.chunks_exact(N))
            .zip(c.chunks_exact_mut(N * N))
        {
            put_matrix(&self.0.coriolis_matrix(&arr(q), &arr(qd)), c);
        }
    }

    fn mass_and_coriolis(&self, q: &[f64], qd: &[f64], h: &mut [f64], c: &mut [f64]) {
        for (((q, qd), h), c) in q
            .chunks_exact(N)
            .zip(qd.chunks_exact(N))
            .zip(h.chunks_exact_mut(N * N))
            .zip(c.chunks_exact_mut(N * N))
        {
            let (hm, cm) = self.0.mass_and_coriolis(&arr(q), &arr(qd));
            put_matrix(&hm, h);
            put_matrix(&cm, c);
        }
    }

    fn mass_and_bias(&self, q: &[f64], qd: &[f64], h: &mut [f64], b: &mut [f64]) {
        for (((q, qd), h), b) in q
            .chunks_exact(N)
            .zip(qd.chunks_exact(N))
            .zip(h.chunks_exact_mut(N * N))
            .zip(b.chunks_exact_mut(N))
        {
            let (hm, bv) = self.0.mass_and_bias(&arr(q), &arr(qd));
            put_matrix(&hm, h);
            b.copy_from_slice(&bv);
        }
    }

    fn gravity_torque(&self, q: &[f64], g: &mut [f64]) {
        for (q, g) in q.chunks_exact(N).zip(g.chunks_exact_mut(N)) {
            g.copy_from_slice(&self.0.gravity_torque(&arr(q)));
        }
    }

    fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]) {
        for (((q, qd), qdd), tau) in q
            .chunks_exact(N)
            .zip(qd.chunks_exact(N))
            .zip(qdd.chunks_exact(N))
            .zip(tau.chunks_exact_mut(N))
        {
            tau.copy_from_slice(&self.0.inverse_dynamics(&arr(q), &arr(qd), &arr(qdd)));
        }
    }

    fn forward_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), (usize, SingularInertia)> {
        for (k, (((q, qd), tau), qdd)) in q
            .chunks_exact(N)
            .zip(qd.chunks_exact(N))
            .zip(tau.chunks_exact(N))
            .zip(qdd.chunks_exact_mut(N))
            .enumerate()
        {
            let a = self
                .0
                .forward_dynamics(&arr(q), &arr(qd), &arr(tau))
                .map_err(|e| (k, e))?;
            qdd.copy_from_slice(&a);
        }
        Ok(())
    }

    fn base_twist(&self, q: &[f64], qd: &[f64], w: &mut [f64], v: &mut [f64]) -> bool {
        for (((q, qd), w), v) in q
            .chunks_exact(N)
            .zip(qd.chunks_exact(N))
            .zip(w.chunks_exact_mut(3))
            .zip(v.chunks_exact_mut(3))
        {
            match self.0.floating_base_twist(&arr(q), &arr(qd)) {
                Some((a, b)) => {
                    w.copy_from_slice(&a);
                    v.copy_from_slice(&b);
                }
                None => return false,
            }
        }
        true
    }
}

/// What [`build`] makes of a model name and parameter overrides.
struct Built {
    name: &'static str,
    sha256: &'static str,
    coordinates: Vec<&'static str>,
    param_names: &'static [&'static str],
    values: Vec<f64>,
    specialized: bool,
    inner: Box<dyn Erased>,
}

/// [`build`] as a [`ModelVisitor`].
struct Build<'a, 'py> {
    params: Option<&'a Bound<'py, PyDict>>,
}

impl ModelVisitor for Build<'_, '_> {
    type Output = PyResult<Built>;
    fn visit<G: GeneratedModel<N>, const N: usize>(self) -> Self::Output {
        build::<G, N>(self.params)
    }
}

/// The URDF's numbers of model `G` with `overrides` applied: the `Specialized` variant if
/// they equal the URDF's, else the parametrised one.
fn build<G: GeneratedModel<N>, const N: usize>(
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<Built> {
    let names = G::PARAM_NAMES;
    let mut values = G::URDF_PARAMS.to_vec();
    for (k, v) in overrides.into_iter().flat_map(|d| d.iter()) {
        let key: String = k.extract().map_err(|_| {
            value_error(format!(
                "params: keys must be parameter names (str), got {}",
                k.repr().map(|r| r.to_string()).unwrap_or_default()
            ))
        })?;
        let Some(i) = names.iter().position(|n| *n == key) else {
            return Err(value_error(format!(
                "params: unknown parameter {key:?} of model {}; its parameters are: {}",
                G::NAME,
                names.join(", ")
            )));
        };
        let x: f64 = v.extract().map_err(|_| {
            value_error(format!(
                "params[{key:?}] = {}: expected a number",
                v.repr().map(|r| r.to_string()).unwrap_or_default()
            ))
        })?;
        if !x.is_finite() {
            return Err(value_error(format!(
                "params[{key:?}] = {x}: values must be finite"
            )));
        }
        values[i] = x;
    }
    let specialized = values.as_slice() == G::URDF_PARAMS;
    let inner: Box<dyn Erased> = if specialized {
        Box::new(Variant::<_, N>(G::specialized()))
    } else {
        let m = G::parametric(&values, 1.0)
            .map_err(|e| value_error(format!("params of model {}: {e}", G::NAME)))?;
        Box::new(Variant::<_, N>(m))
    };
    Ok(Built {
        name: G::NAME,
        sha256: G::SOURCE_SHA256,
        coordinates: G::COORDINATES.iter().map(|c| c.name).collect(),
        param_names: names,
        values,
        specialized,
        inner,
    })
}

/// The generated dynamics of a compiled model.
///
/// ``Model(name, params=None)``: ``name`` is one of ``fxt.models()``; ``params`` a dict of
/// overrides of the URDF's numbers (masses, centres of mass, inertia components, joint
/// offsets; see ``Model(name).params`` for the names). With the URDF's numbers the
/// constant-folded ``Specialized`` code runs, otherwise the parametrised ``Model``.
///
/// The model obeys ``H(q) q̈ + C(q, q̇) q̇ + g(q) = τ``. Every method takes one state, shape
/// ``(dof,)``, or a batch of ``k`` states, shape ``(k, dof)``, evaluated in one call
/// without the GIL, and returns NumPy arrays of shape ``(dof, dof)`` / ``(k, dof, dof)``
/// (matrices) or ``(dof,)`` / ``(k, dof)`` (vectors). Wrong shapes and non-finite values
/// raise ``ValueError``.
#[pyclass(frozen, module = "fxt")]
pub struct Model {
    name: &'static str,
    sha256: &'static str,
    coordinates: Vec<&'static str>,
    param_names: &'static [&'static str],
    values: Vec<f64>,
    specialized: bool,
    free_floating: bool,
    inner: Box<dyn Erased>,
}

impl Model {
    fn dof(&self) -> usize {
        self.coordinates.len()
    }

    fn read(&self, arg: &Bound<'_, PyAny>, name: &str) -> PyResult<States> {
        States::read(arg, name, self.name, self.dof())
    }

    /// Reads `args` (named `names`), which must have one shape.
    fn read_all<const K: usize>(
        &self,
        args: [&Bound<'_, PyAny>; K],
        names: [&str; K],
    ) -> PyResult<[States; K]> {
        let mut out = Vec::with_capacity(K);
        for (a, n) in args.iter().zip(names) {
            let s = self.read(a, n)?;
            if let Some(first) = out.first() {
                States::same_shape(first, names[0], &s, n, self.dof())?;
            }
            out.push(s);
        }
        out.try_into()
            .map_err(|_| PyRuntimeError::new_err("internal error in fxt: argument count"))
    }
}

#[pymethods]
impl Model {
    #[new]
    #[pyo3(signature = (name, params = None))]
    fn new(name: &str, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let model = ModelHandle::resolve(name).map_err(|e| library_error(&e))?;
        let b = model.dispatch(Build { params })?;
        let n = b.coordinates.len();
        let zeros = vec![0.0; n];
        let free_floating = b
            .inner
            .base_twist(&zeros, &zeros, &mut [0.0; 3], &mut [0.0; 3]);
        Ok(Self {
            name: b.name,
            sha256: b.sha256,
            coordinates: b.coordinates,
            param_names: b.param_names,
            values: b.values,
            specialized: b.specialized,
            free_floating,
            inner: b.inner,
        })
    }

    /// Model name.
    #[getter]
    fn name(&self) -> &'static str {
        self.name
    }

    /// SHA-256 of the model files (manifest, then URDF) the module was generated from (the
    /// ``model_sha256`` of certificates).
    #[getter]
    fn source_sha256(&self) -> &'static str {
        self.sha256
    }

    /// Degrees of freedom (the number of coordinates).
    #[getter(dof)]
    fn dof_py(&self) -> usize {
        self.dof()
    }

    /// Coordinate names, in order (base coordinates first, then joints depth-first).
    #[getter]
    fn coordinates(&self) -> Vec<&'static str> {
        self.coordinates.clone()
    }

    /// The URDF numbers this model evaluates with (a new dict: name -> value).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in self.param_names.iter().zip(&self.values) {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    /// True if the URDF's numbers are folded into the code (``Specialized``), False for
    /// the parametrised model (``params`` differ from the URDF).
    #[getter]
    fn specialized(&self) -> bool {
        self.specialized
    }

    /// True for a free-floating model (one with ``base_twist``).
    #[getter]
    fn free_floating(&self) -> bool {
        self.free_floating
    }

    fn __repr__(&self) -> String {
        format!(
            "fxt.Model({:?}, dof={}, coordinates={:?}, {})",
            self.name,
            self.dof(),
            self.coordinates,
            if self.specialized {
                "URDF parameters"
            } else {
                "custom parameters"
            }
        )
    }

    /// Joint-space inertia ``H(q)``: shape ``(dof, dof)``, or ``(k, dof, dof)`` for a batch.
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let q = self.read(q, "q")?;
        let n = self.dof();
        let inner = &self.inner;
        let h = detached(py, || {
            let mut h = vec![0.0; q.count(n) * n * n];
            inner.mass_matrix(&q.data, &mut h);
            Ok(h)
        })?;
        finite_result(self.name, "mass_matrix", &h, n * n, &[("q", &q)], n)?;
        q.result(py, h, &[n, n])
    }

    /// Coriolis matrix ``C(q, q̇)`` (from the Christoffel symbols of ``H``).
    fn coriolis_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let [q, qd] = self.read_all([q, qd], ["q", "qd"])?;
        let n = self.dof();
        let inner = &self.inner;
        let c = detached(py, || {
            let mut c = vec![0.0; q.count(n) * n * n];
            inner.coriolis_matrix(&q.data, &qd.data, &mut c);
            Ok(c)
        })?;
        let at = [("q", &q), ("qd", &qd)];
        finite_result(self.name, "coriolis_matrix", &c, n * n, &at, n)?;
        q.result(py, c, &[n, n])
    }

    /// ``(H(q), C(q, q̇))`` by the fused function (what ``verify dynamics`` prints).
    fn mass_and_coriolis<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let [q, qd] = self.read_all([q, qd], ["q", "qd"])?;
        let n = self.dof();
        let inner = &self.inner;
        let (h, c) = detached(py, || {
            let len = q.count(n) * n * n;
            let (mut h, mut c) = (vec![0.0; len], vec![0.0; len]);
            inner.mass_and_coriolis(&q.data, &qd.data, &mut h, &mut c);
            Ok((h, c))
        })?;
        let at = [("q", &q), ("qd", &qd)];
        finite_result(self.name, "mass_and_coriolis (H)", &h, n * n, &at, n)?;
        finite_result(self.name, "mass_and_coriolis (C)", &c, n * n, &at, n)?;
        PyTuple::new(py, [q.result(py, h, &[n, n])?, q.result(py, c, &[n, n])?])
    }

    /// ``(H(q), C(q, q̇) q̇ + g(q))`` by the fused function: the inertia and the bias of
    /// eq. (1) from one evaluation that shares their subexpressions and never forms ``C``.
    /// Equals ``(mass_matrix(q), inverse_dynamics(q, qd, 0))`` to rounding.
    fn mass_and_bias<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let [q, qd] = self.read_all([q, qd], ["q", "qd"])?;
        let n = self.dof();
        let inner = &self.inner;
        let (h, b) = detached(py, || {
            let k = q.count(n);
            let (mut h, mut b) = (vec![0.0; k * n * n], vec![0.0; k * n]);
            inner.mass_and_bias(&q.data, &qd.data, &mut h, &mut b);
            Ok((h, b))
        })?;
        let at = [("q", &q), ("qd", &qd)];
        finite_result(self.name, "mass_and_bias (H)", &h, n * n, &at, n)?;
        finite_result(self.name, "mass_and_bias (bias)", &b, n, &at, n)?;
        PyTuple::new(py, [q.result(py, h, &[n, n])?, q.result(py, b, &[n])?])
    }

    /// Gravity torque ``g(q)`` (zeros for a model without gravity).
    fn gravity_torque<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let q = self.read(q, "q")?;
        let n = self.dof();
        let inner = &self.inner;
        let g = detached(py, || {
            let mut g = vec![0.0; q.count(n) * n];
            inner.gravity_torque(&q.data, &mut g);
            Ok(g)
        })?;
        finite_result(self.name, "gravity_torque", &g, n, &[("q", &q)], n)?;
        q.result(py, g, &[n])
    }

    /// ``τ = H(q) q̈ + C(q, q̇) q̇ + g(q)``.
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let [q, qd, qdd] = self.read_all([q, qd, qdd], ["q", "qd", "qdd"])?;
        let n = self.dof();
        let inner = &self.inner;
        let tau = detached(py, || {
            let mut tau = vec![0.0; q.count(n) * n];
            inner.inverse_dynamics(&q.data, &qd.data, &qdd.data, &mut tau);
            Ok(tau)
        })?;
        let at = [("q", &q), ("qd", &qd), ("qdd", &qdd)];
        finite_result(self.name, "inverse_dynamics", &tau, n, &at, n)?;
        q.result(py, tau, &[n])
    }

    /// ``q̈ = H(q)⁻¹ (τ − C(q, q̇) q̇ − g(q))``. Raises ``ValueError`` if ``H`` is not
    /// positive definite at a state (naming the state of a batch).
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let [q, qd, tau] = self.read_all([q, qd, tau], ["q", "qd", "tau"])?;
        let n = self.dof();
        let inner = &self.inner;
        let batch = q.batch.is_some();
        let qdd = detached(py, || {
            let mut qdd = vec![0.0; q.count(n) * n];
            inner
                .forward_dynamics(&q.data, &qd.data, &tau.data, &mut qdd)
                .map_err(|(k, e)| {
                    value_error(if batch {
                        format!("forward_dynamics: state {k}: {e}")
                    } else {
                        format!("forward_dynamics: {e}")
                    })
                })?;
            Ok(qdd)
        })?;
        let at = [("q", &q), ("qd", &qd), ("tau", &tau)];
        finite_result(self.name, "forward_dynamics", &qdd, n, &at, n)?;
        q.result(py, qdd, &[n])
    }

    /// Free-floating models: the base twist ``(ω₀, v₀)`` that the rates imply under zero
    /// momentum (angular velocity of the base and velocity of its frame origin, in
    /// base-frame components), as two arrays of shape ``(3,)`` or ``(k, 3)``. Raises
    /// ``ValueError`` for a fixed-base model (see ``free_floating``).
    fn base_twist<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        if !self.free_floating {
            return Err(value_error(format!(
                "base_twist: model {} has a fixed base (no momentum map)",
                self.name
            )));
        }
        let [q, qd] = self.read_all([q, qd], ["q", "qd"])?;
        let n = self.dof();
        let inner = &self.inner;
        let (w, v) = detached(py, || {
            let k = q.count(n);
            let (mut w, mut v) = (vec![0.0; 3 * k], vec![0.0; 3 * k]);
            if !inner.base_twist(&q.data, &qd.data, &mut w, &mut v) {
                return Err(PyRuntimeError::new_err(
                    "internal error in fxt: free-floating model without a base twist",
                ));
            }
            Ok((w, v))
        })?;
        let at = [("q", &q), ("qd", &qd)];
        finite_result(self.name, "base_twist (omega)", &w, 3, &at, n)?;
        finite_result(self.name, "base_twist (v)", &v, 3, &at, n)?;
        PyTuple::new(py, [q.result(py, w, &[3])?, q.result(py, v, &[3])?])
    }
}
