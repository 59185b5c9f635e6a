//! Rust values to Python ones: observations to NumPy arrays (moved, not copied), infos to dicts,
//! and any serde-serialisable summary to plain Python objects.

use griplimit::env::{EpisodeSummary, Info, Observation};
use griplimit::sim::Sample;
use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// The Rust error as a Python `ValueError` with its whole message (cause chain included).
pub fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// An observation as a NumPy array of `shape` (its buffer handed over, no copy).
pub fn observation<'py>(
    py: Python<'py>,
    obs: Observation,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    Ok(match obs {
        Observation::Pixels(v) => v.into_pyarray(py).reshape(shape)?.into_any(),
        Observation::State(v) => v.into_pyarray(py).reshape(shape)?.into_any(),
        // the critic's privileged state is griplimit's own trainer's; Python gets the pixels
        Observation::PixelsAndState(v, _) => v.into_pyarray(py).reshape(shape)?.into_any(),
    })
}

/// A batch of observations (all of one kind) as one array of shape `[n] + shape`: the one copy.
pub fn observations<'py>(
    py: Python<'py>,
    obs: impl ExactSizeIterator<Item = Observation>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let n = obs.len();
    let per: usize = shape.iter().product();
    let mut dims = vec![n];
    dims.extend_from_slice(shape);
    // the batch's buffer is sized once, for the kind the observations are
    let mut bytes: Vec<u8> = Vec::new();
    let mut reals: Vec<f32> = Vec::new();
    for o in obs {
        match o.for_policy() {
            Observation::Pixels(v) => {
                if bytes.capacity() == 0 {
                    bytes.reserve_exact(n * per);
                }
                bytes.extend_from_slice(&v)
            }
            Observation::State(v) => {
                if reals.capacity() == 0 {
                    reals.reserve_exact(n * per);
                }
                reals.extend_from_slice(&v)
            }
            Observation::PixelsAndState(..) => unreachable!("for_policy keeps the pixels"),
        }
    }
    if !reals.is_empty() {
        Ok(reals.into_pyarray(py).reshape(dims)?.into_any())
    } else {
        Ok(bytes.into_pyarray(py).reshape(dims)?.into_any())
    }
}

/// Any JSON value as the plain Python object (dict, list, float, int, str, bool, None).
pub fn json<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value as J;
    Ok(match v {
        J::Null => py.None().into_bound(py),
        J::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        J::Number(n) => match n.as_i64() {
            Some(i) => i.into_pyobject(py)?.into_any(),
            None => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        J::String(s) => s.into_pyobject(py)?.into_any(),
        J::Array(a) => {
            let items: Vec<Bound<'py, PyAny>> =
                a.iter().map(|x| json(py, x)).collect::<PyResult<_>>()?;
            PyList::new(py, items)?.into_any()
        }
        J::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, json(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// A serde-serialisable value as the plain Python object.
pub fn serialized<'py>(py: Python<'py>, v: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    json(py, &serde_json::to_value(v).map_err(value_error)?)
}

/// The sample's fields by name (SI units, the unit in each name), in declaration order.
fn sample_fields(s: &Sample) -> serde_json::Map<String, serde_json::Value> {
    match serde_json::to_value(s) {
        Ok(serde_json::Value::Object(m)) => m,
        _ => unreachable!("a Sample serialises to a JSON object"),
    }
}

/// An episode's summary as a dict (`termination` a name or None).
pub fn summary<'py>(py: Python<'py>, e: &EpisodeSummary) -> PyResult<Bound<'py, PyAny>> {
    serialized(py, e)
}

/// The info of one step: the privileged state (every field of the car's sample), the progress and
/// action penalty of the step, the termination's name, and at an episode's end its summary.
pub fn info<'py>(py: Python<'py>, i: &Info) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in sample_fields(&i.sample) {
        d.set_item(k, json(py, &v)?)?;
    }
    d.set_item("progress_m", i.progress_m)?;
    d.set_item("action_penalty", i.action_penalty)?;
    d.set_item("termination", i.termination.map(|t| t.name()))?;
    if let Some(e) = &i.episode {
        d.set_item("episode_summary", summary(py, e)?)?;
    }
    Ok(d)
}

/// The infos of a batch as columns: every sample field as an array over the instances (shape
/// `[n]`, or `[n, 4]` for the per-wheel fields), plus `progress_m` and `action_penalty`.
pub fn info_columns<'py>(py: Python<'py>, infos: &[&Info]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let n = infos.len();
    let rows: Vec<_> = infos.iter().map(|i| sample_fields(&i.sample)).collect();
    if let Some(first) = rows.first() {
        for (k, v) in first {
            match v {
                serde_json::Value::Array(a) => {
                    let w = a.len();
                    let col: Vec<f64> = rows
                        .iter()
                        .flat_map(|r| {
                            r[k].as_array().into_iter().flatten().map(|x| x.as_f64().unwrap_or(0.0))
                        })
                        .collect();
                    d.set_item(k, col.into_pyarray(py).reshape([n, w])?)?;
                }
                serde_json::Value::Number(x) if x.is_u64() => {
                    let col: Vec<i64> = rows.iter().map(|r| r[k].as_i64().unwrap_or(0)).collect();
                    d.set_item(k, col.into_pyarray(py))?;
                }
                _ => {
                    let col: Vec<f64> =
                        rows.iter().map(|r| r[k].as_f64().unwrap_or(f64::NAN)).collect();
                    d.set_item(k, col.into_pyarray(py))?;
                }
            }
        }
    }
    let col = |f: fn(&Info) -> f64| -> Bound<'py, PyArray1<f64>> {
        infos.iter().map(|i| f(i)).collect::<Vec<f64>>().into_pyarray(py)
    };
    d.set_item("progress_m", col(|i| i.progress_m))?;
    d.set_item("action_penalty", col(|i| i.action_penalty))?;
    Ok(d)
}
