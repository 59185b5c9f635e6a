//! `griplimit._griplimit`, the native part of the Python package `griplimit`: the environment, the
//! vector environment (Rust threads, the GIL released) and the studies. The pure-Python package
//! (python/griplimit) puts Gymnasium, Stable-Baselines3 and Ray faces on them. Bad arguments raise
//! `ValueError` with the Rust error's message; nothing panics across the boundary.

mod convert;
mod envs;
mod spec;
mod study;

use pyo3::prelude::*;

#[pymodule]
fn _griplimit(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<envs::Shared>()?;
    m.add_class::<envs::Env>()?;
    m.add_class::<envs::VecEnv>()?;
    m.add_function(wrap_pyfunction!(study::study_lap, m)?)?;
    m.add_function(wrap_pyfunction!(bundled, m)?)?;
    m.add("STATE_LEN", griplimit::env::STATE_LEN)?;
    Ok(())
}

/// The files bundled in the package (open one as `bundled:NAME`).
#[pyfunction]
fn bundled() -> Vec<&'static str> {
    spec::bundled_names()
}
