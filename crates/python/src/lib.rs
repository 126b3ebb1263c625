//! The Python package `rehab_layout` (its native module `rehab_layout._native`): the library
//! crates behind PyO3 and numpy, with no logic of their own. Arrays in and out are numpy
//! `float64`, in SI units and radians; reports are the dicts the CLI prints with `--json`.
//! Every library error arrives in Python as `ValueError` with the library's message, a pose
//! without an inverse-kinematics solution as `rehab_layout.NoSolution`.

// PyO3 hands every extracted argument over by value (arrays, paths).
#![allow(clippy::needless_pass_by_value)]

mod arrays;
mod dicts;
mod errors;
mod maps;
mod robot;
mod scenario;
mod sessions;
mod station;

use pyo3::prelude::*;

/// The native module: classes, functions and the `NoSolution` exception.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<robot::Robot>()?;
    m.add_class::<station::Station>()?;
    m.add_function(wrap_pyfunction!(station::optimise, m)?)?;
    m.add_function(wrap_pyfunction!(maps::workspace_map, m)?)?;
    m.add_function(wrap_pyfunction!(maps::place, m)?)?;
    m.add_function(wrap_pyfunction!(sessions::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sessions::read_session, m)?)?;
    m.add_function(wrap_pyfunction!(sessions::report, m)?)?;
    m.add_function(wrap_pyfunction!(robot::presets, m)?)?;
    m.add("NoSolution", m.py().get_type::<errors::NoSolution>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
