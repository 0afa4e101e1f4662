//! Conversions at the boundary: Python objects to JSON values (the form every granhydro
//! specification takes) and back, numpy arrays in and out.

use crate::errors::input;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::{Map, Value};

/// A Python value as JSON: None, bools, ints, floats (finite), strings, lists and tuples,
/// dicts with string keys, numpy arrays and numpy scalars (through `tolist`). `what` names the
/// value in errors.
pub fn to_json(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Value> {
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if obj.is_instance_of::<PyInt>() {
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(Value::from(i));
        }
        return Ok(Value::from(obj.extract::<f64>()?));
    }
    if obj.is_instance_of::<PyFloat>() {
        let x: f64 = obj.extract()?;
        return serde_json::Number::from_f64(x)
            .map(Value::Number)
            .ok_or_else(|| input(format!("{what}: {x} is not a finite number")));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_str()?.to_owned()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut map = Map::new();
        for (k, v) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| input(format!("{what}: keys must be strings, got {k}")))?;
            let value = to_json(&v, &format!("{what}.{key}"))?;
            map.insert(key, value);
        }
        return Ok(Value::Object(map));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let items = obj
            .try_iter()?
            .enumerate()
            .map(|(i, v)| to_json(&v?, &format!("{what}[{i}]")))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(Value::Array(items));
    }
    if obj.hasattr("tolist")? {
        // numpy arrays and scalars
        return to_json(&obj.call_method0("tolist")?, what);
    }
    if obj.hasattr("__fspath__")? {
        return to_json(&obj.call_method0("__fspath__")?, what);
    }
    Err(input(format!(
        "{what}: {} is not a number, string, list or dict",
        obj.get_type().name()?
    )))
}

/// A JSON value as a Python object (null as None, objects as dicts).
pub fn to_py(py: Python<'_>, value: &Value) -> PyResult<Py<PyAny>> {
    Ok(match value {
        Value::Null => py.None(),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any().unbind(),
        Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any().unbind(),
            (None, Some(x)) => x.into_pyobject(py)?.into_any().unbind(),
            (None, None) => py.None(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any().unbind(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for v in items {
                list.append(to_py(py, v)?)?;
            }
            list.into_any().unbind()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, v) in map {
                dict.set_item(k, to_py(py, v)?)?;
            }
            dict.into_any().unbind()
        }
    })
}

/// A read-only 1-D float64 array from a vector (moved, not copied): every array the module
/// hands out is read-only, as the objects it comes from are immutable.
pub fn array<'py>(py: Python<'py>, values: Vec<f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let a = PyArray1::from_vec(py, values);
    read_only(a.as_any())?;
    Ok(a)
}

/// Marks a numpy array read-only (`ndarray.setflags(write=False)`).
pub fn read_only(array: &Bound<'_, PyAny>) -> PyResult<()> {
    let kwargs = PyDict::new(array.py());
    kwargs.set_item("write", false)?;
    array.call_method("setflags", (), Some(&kwargs))?;
    Ok(())
}

/// Any array-like of numbers as a C-contiguous float64 array (`numpy.ascontiguousarray`: no
/// copy for an array that is one already).
pub fn contiguous<'py>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    let np = py.import("numpy")?;
    let a = np.call_method1("ascontiguousarray", (obj, "float64"))?;
    let a: Bound<'py, numpy::PyArrayDyn<f64>> = a.cast_into()?;
    Ok(a.readonly())
}

/// A float64 array's values as a vector (any array-like, any shape, flattened), `what` naming
/// it in errors; refuses non-finite values.
pub fn finite_vector(py: Python<'_>, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    let a =
        contiguous(py, obj).map_err(|e| input(format!("{what}: not an array of numbers ({e})")))?;
    let v = a.as_slice()?.to_vec();
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(input(format!(
            "{what}: element {i} is {}, not a finite number",
            v[i]
        )));
    }
    Ok(v)
}
