//! Python values to TOML (scenario and gain dicts, overrides) and JSON to Python (reports).
//!
//! **Dicts** become TOML tables: `str` keys; `bool`, `int`, `float`, `str`, lists and
//! tuples, nested dicts, and NumPy arrays and scalars (through their `tolist()`). `None`
//! and other objects are rejected with the path of the value (`gains["observer"]["mu"][1]`).
//! Range checks are left to the library, which names the field (so `nan` in a gain dict is
//! reported exactly as in a gain file).
//!
//! **Overrides** are the `--set key.path=value` of the CLI, as typed values:
//! `{"simulation.dt": 5e-4}` and `{"simulation": {"dt": 5e-4}}` both set `simulation.dt`
//! to 0.0005 (nested dicts are flattened, so an override changes one field, not a whole
//! table).
//!
//! **Reports** are serialised by `serde_json`, exactly as the CLI's `--json` prints them,
//! and read back by Python's `json.loads`: the Python objects are the ones the CLI's
//! output parses to, bit for bit.

use crate::errors::value_error;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyList, PyString, PyTuple};

fn repr(v: &Bound<'_, PyAny>) -> String {
    v.repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "<unprintable>".into())
}

/// `v` (at `path`, for messages) as a TOML value.
pub fn to_toml(v: &Bound<'_, PyAny>, path: &str) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(toml::Value::String(s.to_cow()?.into_owned()));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        return Ok(toml::Value::Table(to_table(d, path)?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut a = Vec::new();
        for (i, x) in v.try_iter()?.enumerate() {
            a.push(to_toml(&x?, &format!("{path}[{i}]"))?);
        }
        return Ok(toml::Value::Array(a));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if let Ok(i) = v.extract::<i64>() {
        return Ok(toml::Value::Integer(i));
    }
    // NumPy arrays and scalars (and anything else with a `tolist()` giving plain values).
    if !v.is_none() && v.hasattr("tolist")? {
        let plain = v.call_method0("tolist")?;
        if !plain.is(v) {
            return to_toml(&plain, path);
        }
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(toml::Value::Float(x));
    }
    Err(value_error(format!(
        "{path} = {}: expected a number, a string, a bool, a list or a dict",
        repr(v)
    )))
}

/// Dict `d` (at `path`) as a TOML table.
pub fn to_table(d: &Bound<'_, PyDict>, path: &str) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let key: String = k
            .extract()
            .map_err(|_| value_error(format!("{path}: keys must be strings, got {}", repr(&k))))?;
        let value = to_toml(&v, &format!("{path}[{key:?}]"))?;
        t.insert(key, value);
    }
    Ok(t)
}

/// Dict `d` (at `path`) as TOML text.
pub fn to_toml_text(d: &Bound<'_, PyDict>, path: &str) -> PyResult<String> {
    let t = to_table(d, path)?;
    toml::to_string(&t).map_err(|e| value_error(format!("{path}: cannot be written as TOML: {e}")))
}

/// Appends the `(key.path, value)` overrides of dict `d` to `out` (module docs); `prefix`
/// is the key path so far.
pub fn overrides(
    d: &Bound<'_, PyDict>,
    prefix: &str,
    out: &mut Vec<(String, toml::Value)>,
) -> PyResult<()> {
    for (k, v) in d.iter() {
        let key: String = k.extract().map_err(|_| {
            value_error(format!(
                "overrides: keys must be strings such as \"simulation.dt\", got {}",
                repr(&k)
            ))
        })?;
        if key.is_empty() || key.contains('=') {
            return Err(value_error(format!(
                "overrides: key {key:?}: expected a dotted field path such as \"simulation.dt\""
            )));
        }
        let path = if prefix.is_empty() {
            key
        } else {
            format!("{prefix}.{key}")
        };
        // A dict changes its fields one by one (an empty one changes nothing).
        match v.cast::<PyDict>() {
            Ok(sub) => overrides(sub, &path, out)?,
            Err(_) => out.push((path.clone(), to_toml(&v, &path)?)),
        }
    }
    Ok(())
}

/// Argument `name`: one number or a sequence of numbers (list, tuple, NumPy array).
pub fn numbers(v: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    if let Ok(x) = v.extract::<f64>() {
        return Ok(vec![x]);
    }
    if !v.is_instance_of::<PyString>() {
        if let Ok(xs) = v.extract::<Vec<f64>>() {
            return Ok(xs);
        }
        if v.hasattr("tolist")? {
            if let Ok(xs) = v.call_method0("tolist")?.extract::<Vec<f64>>() {
                return Ok(xs);
            }
        }
    }
    Err(value_error(format!(
        "{name} = {}: expected a number or a sequence of numbers",
        repr(v)
    )))
}

/// `value` serialised as the CLI's `--json` does, parsed by Python's `json.loads`.
pub fn json_to_py<'py>(
    py: Python<'py>,
    value: &impl serde::Serialize,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| {
        pyo3::exceptions::PyRuntimeError::new_err(format!(
            "internal error in fxt: report not serialisable: {e}"
        ))
    })?;
    py.import("json")?.call_method1("loads", (text,))
}
