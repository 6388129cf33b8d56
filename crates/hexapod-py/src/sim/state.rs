//! A simulation's state from Python: `SimState` (the Rust [`hexapod_sim::SimState`], with
//! pickling), and the bridges between the sensors and hexapod-dyn's layout
//! (`sensors_to_state`, the quaternion and roll-pitch-yaw helpers).

use hexapod_dyn::{Configuration, NQ, NV, Tangent};
use hexapod_kin::{JointVector, NUM_JOINTS};
use hexapod_sim::Sensors;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use numpy::ndarray::Array1;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use crate::common::arrays::Array;
use crate::common::columns::sensors_dict;
use crate::common::convert::{Input, sim_err, value_error};

/// Everything a simulation is at one instant (the Rust ``hexapod_sim::SimState``): ``time``
/// (s), ``q`` (25,) and ``v`` (24,) in hexapod-dyn's layout (see ``Simulation.reset_to``),
/// ``sensors`` (the dict ``Simulation.sensors()`` gives in this state), and privately the
/// engine's warm start (Rapier's whole world, or the native engine's last velocity change).
/// ``Simulation.state()`` gives one, ``Simulation.set_state`` takes one; it pickles, warm
/// start included (``to_bytes``).
#[pyclass(frozen, module = "hexapod", name = "SimState")]
pub(crate) struct SimState {
    pub(crate) inner: hexapod_sim::SimState,
}

#[pymethods]
impl SimState {
    /// A state at ``time`` s in the configuration ``q`` (25,) with the velocity ``v`` (24,),
    /// no wrenches; ``set_state`` of it starts cold there, as ``reset_to`` does.
    #[new]
    #[pyo3(signature = (q, v = None, time = 0.0))]
    fn new(q: &Bound<'_, PyAny>, v: Option<&Bound<'_, PyAny>>, time: f64) -> PyResult<Self> {
        let (q, v) = configuration_and_velocity(q, v)?;
        let inner = hexapod_sim::SimState::cold(time, q, v);
        inner.validate().map_err(sim_err)?;
        Ok(Self { inner })
    }

    /// Simulated time (``float``, s).
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time
    }

    /// Configuration (25,): base position (m), quaternion x y z w, 18 joint angles (rad).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Array1::from(self.inner.q.as_slice().to_vec()).into_pyarray(py)
    }

    /// Velocity (24,): the base's linear (m/s, of its origin) and angular (rad/s) velocity in
    /// the base frame, then the 18 joint rates (rad/s).
    #[getter]
    fn v<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Array1::from(self.inner.v.as_slice().to_vec()).into_pyarray(py)
    }

    /// What the sensors read in this state (a dict as ``Simulation.sensors()``).
    #[getter]
    fn sensors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        sensors_dict(py, &self.inner.sensors)
    }

    /// The state as bytes (MessagePack; exact, the warm start included), and back with
    /// ``from_bytes``: ``set_state`` of it continues bit-identically in a simulation of the
    /// same robot and settings.
    fn to_bytes<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        PyBytes::new(py, &self.inner.to_bytes())
    }

    /// The state of ``to_bytes``' bytes. Raises ``ValueError`` for bytes that are not one.
    #[staticmethod]
    fn from_bytes(data: &[u8]) -> PyResult<Self> {
        let inner = hexapod_sim::SimState::from_bytes(data).map_err(sim_err)?;
        inner.validate().map_err(sim_err)?;
        Ok(Self { inner })
    }

    /// The state as JSON text (exact: floats round-trip; the warm start included, Rapier's
    /// world as a list of bytes), and back with ``from_json``.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.inner).map_err(value_error)
    }

    /// The state of ``to_json``'s text. Raises ``ValueError`` for text that is not one.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let inner: hexapod_sim::SimState =
            serde_json::from_str(text).map_err(|e| value_error(format!("SimState JSON: {e}")))?;
        inner.validate().map_err(sim_err)?;
        Ok(Self { inner })
    }

    /// Pickle support, through ``to_bytes``.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyBytes>,))> {
        let from_bytes = slf.get_type().getattr("from_bytes")?;
        Ok((from_bytes, (slf.get().to_bytes(slf.py()),)))
    }

    fn __repr__(&self) -> String {
        format!(
            "SimState(time={} s, base at {:?} m, {} wrenches)",
            self.inner.time,
            [self.inner.q[0], self.inner.q[1], self.inner.q[2]],
            self.inner.wrenches.len()
        )
    }
}

/// The arguments `q` (25,) and `v` (24,; default zero) in hexapod-dyn's layout.
pub(crate) fn configuration_and_velocity(
    q: &Bound<'_, PyAny>,
    v: Option<&Bound<'_, PyAny>>,
) -> PyResult<(Configuration, Tangent)> {
    let (q, _) = Input::with_shape(q, "q", &[&[Some(NQ)]])?;
    let q = Configuration::from_column_slice(q.data()?);
    let v = match v {
        Some(v) => {
            let (v, _) = Input::with_shape(v, "v", &[&[Some(NV)]])?;
            Tangent::from_column_slice(v.data()?)
        }
        None => Tangent::zeros(),
    };
    Ok((q, v))
}

/// The configuration ``q`` (25,) and velocity ``v`` (24,) of a sensor reading (the dict of
/// ``Simulation.sensors()``, or one row of a rollout's arrays as a dict) in hexapod-dyn's layout,
/// as ``Dynamics.rnea`` and ``Simulation.reset_to`` take them: the base's world-frame
/// velocities turned into the base frame. Raises ``KeyError`` for a missing key and
/// ``ValueError`` for a wrong shape.
#[pyfunction]
pub(crate) fn sensors_to_state<'py>(
    py: Python<'py>,
    sensors: &Bound<'py, PyDict>,
) -> PyResult<(Array<'py>, Array<'py>)> {
    let field = |name: &str, n: usize| -> PyResult<Vec<f64>> {
        let value = sensors
            .get_item(name)?
            .ok_or_else(|| pyo3::exceptions::PyKeyError::new_err(name.to_owned()))?;
        let (input, _) = Input::with_shape(&value, name, &[&[Some(n)]])?;
        Ok(input.data()?.to_vec())
    };
    let orientation = field("base_orientation", 4)?;
    let reading = Sensors {
        q: JointVector::from_column_slice(&field("q", NUM_JOINTS)?),
        dq: JointVector::from_column_slice(&field("dq", NUM_JOINTS)?),
        base_position: Vector3::from_column_slice(&field("base_position", 3)?),
        base_orientation: UnitQuaternion::new_normalize(Quaternion::new(
            orientation[3],
            orientation[0],
            orientation[1],
            orientation[2],
        )),
        base_linear_velocity: Vector3::from_column_slice(&field("base_linear_velocity", 3)?),
        base_angular_velocity: Vector3::from_column_slice(&field("base_angular_velocity", 3)?),
        ..Sensors::default()
    };
    let (q, v) = reading.dyn_state();
    Ok((
        Array1::from(q.as_slice().to_vec()).into_pyarray(py),
        Array1::from(v.as_slice().to_vec()).into_pyarray(py),
    ))
}

/// The unit quaternion (4,) (x, y, z, w) of ROS roll, pitch, yaw (rad): ``R = Rz(yaw) Ry(pitch)
/// Rx(roll)``, as ``base_orientation`` and ``q[3:7]`` hold it.
#[pyfunction]
pub(crate) fn rpy_to_quaternion(
    py: Python<'_>,
    roll: f64,
    pitch: f64,
    yaw: f64,
) -> Bound<'_, PyArray1<f64>> {
    let q = UnitQuaternion::from_euler_angles(roll, pitch, yaw);
    Array1::from(q.coords.as_slice().to_vec()).into_pyarray(py)
}

/// ROS roll, pitch, yaw (rad; pitch in [-pi/2, pi/2]) of the quaternion ``q`` (4,) (x, y, z,
/// w; normalized first), the inverse of ``rpy_to_quaternion``. Raises ``ValueError`` for a
/// zero or non-finite quaternion.
#[pyfunction]
pub(crate) fn quaternion_to_rpy(q: &Bound<'_, PyAny>) -> PyResult<(f64, f64, f64)> {
    let (input, _) = Input::with_shape(q, "q", &[&[Some(4)]])?;
    let c = input.data()?;
    let quaternion = Quaternion::new(c[3], c[0], c[1], c[2]);
    let norm = quaternion.norm();
    if !(norm.is_finite() && norm > 0.0) {
        return Err(value_error(format!(
            "q must be a non-zero finite quaternion (x, y, z, w), got norm {norm}"
        )));
    }
    Ok(UnitQuaternion::new_normalize(quaternion).euler_angles())
}
