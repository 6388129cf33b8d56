//! `read_log`: the MCAP log of `walk`, read by [`hexapod_sim::log_reader`], as numpy arrays in
//! the layout of `rollout`'s, with its metadata records and its URDF.

use std::path::PathBuf;

use hexapod_sim::log_reader::{FIELDS, LogContents, LogSeries, METADATA};
use pyo3::IntoPyObjectExt;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::value_error;
use crate::sim::array;

/// The result dict of `read_log`.
fn into_dict<'py>(
    py: Python<'py>,
    log: LogContents,
    series: LogSeries,
) -> PyResult<Bound<'py, PyDict>> {
    let rows = Some(series.time.len());
    let out = PyDict::new(py);
    out.set_item("time", array(py, rows, &[], series.time)?)?;
    for ((name, _, shape, is_bool), column) in FIELDS.iter().zip(series.columns) {
        let value = if *is_bool {
            let flags = column.iter().map(|&x| x != 0.0).collect();
            array(py, rows, shape, flags)?
        } else {
            array(py, rows, shape, column)?
        };
        out.set_item(*name, value)?;
    }
    let loads = py.import("json")?.getattr("loads")?;
    for name in METADATA {
        let value = match log.metadata.get(name) {
            Some(text) => loads.call1((text,)).map_err(|e| {
                value_error(format!(
                    "the metadata record '{name}' is not JSON: {}",
                    e.value(py)
                ))
            })?,
            None => py.None().into_bound(py),
        };
        out.set_item(name, value)?;
    }
    out.set_item("urdf", log.urdf.into_bound_py_any(py)?)?;
    out.set_item("complete", log.complete)?;
    Ok(out)
}

/// Reads the MCAP log that ``walk`` writes (``walk.mcap``, or the ``walk.mcap.partial`` a
/// killed run leaves) with the Rust ``mcap`` crate, without the GIL. The file is read from
/// its start, not through its summary section, so a ``.partial`` file gives what its
/// complete chunks hold.
///
/// ``path``: ``str`` or ``os.PathLike``. Returns a dict of arrays with one row per logged
/// step (N, at the log's ``output.log_rate``; float64 arrays holding the log's float32 values
/// exactly, in the layout of ``rollout``'s keys):
///
/// * ``time`` (N,): the log time of the ``/joint_states`` messages (s from the start of the
///   walk, the end of each step); ``q``, ``dq``, ``torque``, ``target``, ``feedforward``
///   (N, 18) from ``/joint_states`` (rad, rad/s, N.m, rad, N.m); ``newton_euler_torque``
///   (N, 18) from ``/newton_euler`` (N.m; NaN rows at steps without the check).
/// * ``normal_force``, ``friction_force`` (N, 6, 3) (N, world frame) and ``contact`` (N, 6)
///   bool from ``/foot_forces``; ``predicted_force`` (N, 6, 3) from ``/distributor`` (N;
///   NaN rows where it is not ``available``).
/// * ``base_position`` (N, 3) (m) and ``base_orientation`` (N, 4) (quaternion x, y, z, w)
///   from ``/base``; ``base_linear_velocity``, ``base_angular_velocity`` (N, 3) (m/s, rad/s,
///   world frame) from ``/base_twist``.
/// * ``cycle_phase`` (N,), ``stance`` (N, 6) bool and ``planned_position`` (N, 3) (m) from
///   ``/gait``.
/// * ``config``, ``robot``, ``summary``: the metadata records, parsed from their JSON
///   (``None`` when missing: a ``.partial`` file has no ``summary``); ``urdf``: the URDF
///   attachment (``str``, ``None`` when missing); ``complete``: whether the file ends as a
///   finished log does (``False`` for one cut off).
///
/// A row is a step at which every topic logged at every step has its message (in a cut-off
/// file, the last steps may lack some). Raises ``ValueError`` with a message naming the file
/// when it cannot be opened or read, is not an MCAP file, has no ``/joint_states`` topic, or
/// holds a record or message that does not parse (a chunk whose CRC does not match, a
/// message that is not JSON or lacks a field).
#[pyfunction]
pub(crate) fn read_log(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyDict>> {
    let (log, series) = py
        .detach(|| {
            let log = hexapod_sim::log_reader::read_log(&path)?;
            let series = log.series();
            Ok::<_, String>((log, series))
        })
        .map_err(value_error)?;
    into_dict(py, log, series)
}
