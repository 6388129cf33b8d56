//! Python bindings (placeholder while the kinematics compile).
use pyo3::prelude::*;

/// The `hexapod` module.
#[pymodule]
fn hexapod(_m: &Bound<'_, PyModule>) -> PyResult<()> {
    Ok(())
}
