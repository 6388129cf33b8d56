//! numpy arrays in and out: float64 vectors of fixed sizes from any array-like, and 1-D
//! arrays out.

use hexapod_kin::{JointVector, NUM_JOINTS};
use nalgebra::Vector3;
use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{Element, IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::common::convert::{Input, value_error};

/// A joint vector argument, (18,).
pub(crate) fn joint_vector(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<JointVector> {
    let (input, _) = Input::with_shape(obj, name, &[&[Some(NUM_JOINTS)]])?;
    Ok(JointVector::from_column_slice(input.data()?))
}

/// A numpy array of shape `[rows, tail..]` (no rows axis for `None`) holding `values`.
pub(crate) fn array<'py, T: Element>(
    py: Python<'py>,
    rows: Option<usize>,
    tail: &[usize],
    values: Vec<T>,
) -> PyResult<Bound<'py, PyAny>> {
    let shape: Vec<usize> = rows.iter().chain(tail).copied().collect();
    let array = ArrayD::from_shape_vec(IxDyn(&shape), values).map_err(value_error)?;
    Ok(array.into_pyarray(py).into_any())
}

/// A float64 vector returned to Python.
pub(crate) type Array<'py> = Bound<'py, PyArray1<f64>>;

/// A (3,) vector argument.
pub(crate) fn vector3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<f64>> {
    let (input, _) = Input::with_shape(obj, name, &[&[Some(3)]])?;
    Ok(Vector3::from_column_slice(input.data()?))
}
