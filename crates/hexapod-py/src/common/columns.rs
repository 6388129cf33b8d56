//! The sensors' and a walk's columns: the arrays a simulation's and a rollout's results are
//! copied into, without the GIL, and their dicts.

use hexapod_kin::{NUM_JOINTS, NUM_LEGS, WalkCommand};
use hexapod_sim::control::WalkEvent;
use hexapod_sim::walk::{Push, WalkSample, WalkSeries, WalkSummary};
use hexapod_sim::{Sensors, SimError};
use nalgebra::Vector3;
use numpy::IntoPyArray;
use numpy::ndarray::Array1;
use pyo3::IntoPyObjectExt;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::common::arrays::array;
use crate::common::convert::{dict, sim_err};

/// The float64 fields of a sensor reading and their shapes (without a rows axis), in the
/// order [`Columns::push_sensors`] writes them; the bool field `contact` (6,) follows
/// `contact_point`.
pub(crate) const SENSOR_FIELDS: [(&str, &[usize]); 13] = [
    ("time", &[]),
    ("q", &[NUM_JOINTS]),
    ("dq", &[NUM_JOINTS]),
    ("torque", &[NUM_JOINTS]),
    ("normal_force", &[NUM_LEGS, 3]),
    ("friction_force", &[NUM_LEGS, 3]),
    ("foot_position", &[NUM_LEGS, 3]),
    ("contact_point", &[NUM_LEGS, 3]),
    ("base_position", &[3]),
    ("base_orientation", &[4]),
    ("base_linear_velocity", &[3]),
    ("base_angular_velocity", &[3]),
    ("com", &[3]),
];

/// The number of float64 sensor fields.
pub(crate) const NS: usize = SENSOR_FIELDS.len();

/// The walk's own float64 fields, per step, in the order [`Columns::push_walk`] writes them;
/// the bool field `stance` (6,) follows `predicted_force`.
pub(crate) const WALK_FIELDS: [(&str, &[usize]); 7] = [
    ("target", &[NUM_JOINTS]),
    ("feedforward", &[NUM_JOINTS]),
    ("external_force", &[3]),
    ("newton_euler_torque", &[NUM_JOINTS]),
    ("predicted_force", &[NUM_LEGS, 3]),
    ("cycle_phase", &[]),
    ("planned_position", &[3]),
];

/// The number of the walk's float64 fields.
pub(crate) const NW: usize = WALK_FIELDS.len();

/// Calls `write(field, values)` for each float64 field of [`SENSOR_FIELDS`] of the reading `s`,
/// in order.
pub(crate) fn sensor_values(s: &Sensors, mut write: impl FnMut(usize, &[f64])) {
    let Sensors {
        time,
        q,
        dq,
        torque,
        feet,
        base_position,
        base_orientation,
        base_linear_velocity,
        base_angular_velocity,
        com,
    } = s;
    // The feet's normal force, friction force, position and contact point, six 3-vectors each,
    // row by row.
    let mut of_feet = [[0.0; 3 * NUM_LEGS]; 4];
    for (i, foot) in feet.iter().enumerate() {
        let vectors = [
            &foot.normal_force,
            &foot.friction_force,
            &foot.position,
            &foot.contact_point,
        ];
        for (field, vector) in of_feet.iter_mut().zip(vectors) {
            field[3 * i..3 * i + 3].copy_from_slice(vector.as_slice());
        }
    }
    // nalgebra keeps a quaternion as (i, j, k, w): x, y, z, w.
    let orientation = base_orientation.coords;
    let values: [&[f64]; NS] = [
        &[*time],
        q.as_slice(),
        dq.as_slice(),
        torque.as_slice(),
        &of_feet[0],
        &of_feet[1],
        &of_feet[2],
        &of_feet[3],
        base_position.as_slice(),
        orientation.as_slice(),
        base_linear_velocity.as_slice(),
        base_angular_velocity.as_slice(),
        com.as_slice(),
    ];
    for (field, values) in values.into_iter().enumerate() {
        write(field, values);
    }
}

/// Six 3-vectors, row by row.
pub(crate) fn flatten(v: &[Vector3<f64>; NUM_LEGS]) -> [f64; 3 * NUM_LEGS] {
    std::array::from_fn(|j| v[j / 3][j % 3])
}

/// Reserves room for `len` more items in `buffer`, adding their size to `bytes`; false if the
/// system refuses the memory.
pub(crate) fn reserve<T>(buffer: &mut Vec<T>, len: usize, bytes: &mut u64) -> bool {
    let size = std::mem::size_of::<T>() as u64;
    *bytes = bytes.saturating_add((len as u64).saturating_mul(size));
    buffer.try_reserve_exact(len).is_ok()
}

/// Sensor readings, and walk samples, copied row by row into one buffer per field, to
/// become numpy arrays (without a copy).
pub(crate) struct Columns {
    rows: usize,
    sensors: [Vec<f64>; NS],
    contact: Vec<bool>,
    /// Whether the rows are walk samples, with the walk's fields.
    walk: bool,
    walk_fields: [Vec<f64>; NW],
    stance: Vec<bool>,
}

impl Columns {
    /// Empty buffers for `rows` rows of sensor readings, or with `walk` of walk samples;
    /// [`SimError::OutOfMemory`] if the system refuses their memory.
    pub(crate) fn new(rows: usize, walk: bool) -> Result<Self, SimError> {
        let n = if walk { rows } else { 0 };
        let mut columns = Self {
            rows: 0,
            sensors: std::array::from_fn(|_| Vec::new()),
            contact: Vec::new(),
            walk,
            walk_fields: std::array::from_fn(|_| Vec::new()),
            stance: Vec::new(),
        };
        let mut bytes = 0_u64;
        let mut all = true;
        for (buffer, (_, tail)) in columns.sensors.iter_mut().zip(SENSOR_FIELDS) {
            all &= reserve(
                buffer,
                rows.saturating_mul(tail.iter().product()),
                &mut bytes,
            );
        }
        for (buffer, (_, tail)) in columns.walk_fields.iter_mut().zip(WALK_FIELDS) {
            all &= reserve(buffer, n.saturating_mul(tail.iter().product()), &mut bytes);
        }
        all &= reserve(
            &mut columns.contact,
            rows.saturating_mul(NUM_LEGS),
            &mut bytes,
        );
        all &= reserve(&mut columns.stance, n.saturating_mul(NUM_LEGS), &mut bytes);
        if all {
            Ok(columns)
        } else {
            Err(SimError::OutOfMemory {
                what: format!("the arrays of {rows} rows"),
                bytes,
            })
        }
    }

    /// Appends a sensor reading.
    pub(crate) fn push_sensors(&mut self, s: &Sensors) {
        sensor_values(s, |field, values| {
            self.sensors[field].extend_from_slice(values)
        });
        self.contact.extend(s.feet.iter().map(|f| f.in_contact));
        self.rows += 1;
    }

    /// Appends a walk sample (the buffers must be for walk samples).
    fn push_walk(&mut self, w: &WalkSample) {
        let WalkSample {
            sensors,
            target,
            feedforward,
            external_force,
            stance,
            cycle_phase,
            planned_position,
            predicted_forces,
            newton_euler_torque,
        } = w;
        self.push_sensors(sensors);
        let no_torque = [f64::NAN; NUM_JOINTS];
        let predicted = predicted_forces
            .as_ref()
            .map_or([f64::NAN; 3 * NUM_LEGS], flatten);
        let values: [&[f64]; NW] = [
            target.as_slice(),
            feedforward.as_slice(),
            external_force.as_slice(),
            newton_euler_torque
                .as_ref()
                .map_or(&no_torque[..], |t| t.as_slice()),
            &predicted,
            &[*cycle_phase],
            planned_position.as_slice(),
        ];
        for (column, values) in self.walk_fields.iter_mut().zip(values) {
            column.extend_from_slice(values);
        }
        self.stance.extend_from_slice(stance);
    }

    /// The named arrays, with a rows axis; or with `single` the one row without it (and
    /// `time` a float).
    pub(crate) fn into_items<'py>(self, py: Python<'py>, single: bool) -> PyResult<Vec<Item<'py>>> {
        let rows = (!single).then_some(self.rows);
        let mut items = Vec::with_capacity(NS + NW + 2);
        let mut contact = self.contact;
        for ((name, tail), values) in SENSOR_FIELDS.iter().zip(self.sensors) {
            items.push((*name, float_column(py, rows, tail, values)?));
            if *name == "contact_point" {
                let contact = std::mem::take(&mut contact);
                items.push(("contact", array(py, rows, &[NUM_LEGS], contact)?));
            }
        }
        if self.walk {
            let mut stance = self.stance;
            for ((name, tail), values) in WALK_FIELDS.iter().zip(self.walk_fields) {
                items.push((*name, float_column(py, rows, tail, values)?));
                if *name == "predicted_force" {
                    let stance = std::mem::take(&mut stance);
                    items.push(("stance", array(py, rows, &[NUM_LEGS], stance)?));
                }
            }
        }
        Ok(items)
    }
}

/// A named value of a result dict.
pub(crate) type Item<'py> = (&'static str, Bound<'py, PyAny>);

/// [`array`] of float64, a Python float for a scalar without a rows axis.
pub(crate) fn float_column<'py>(
    py: Python<'py>,
    rows: Option<usize>,
    tail: &[usize],
    values: Vec<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    match (rows, tail) {
        (None, []) => values
            .first()
            .copied()
            .unwrap_or(f64::NAN)
            .into_bound_py_any(py),
        _ => array(py, rows, tail, values),
    }
}

/// The dict of one sensor reading.
pub(crate) fn sensors_dict<'py>(
    py: Python<'py>,
    sensors: &Sensors,
) -> PyResult<Bound<'py, PyDict>> {
    let mut columns = Columns::new(1, false).map_err(sim_err)?;
    columns.push_sensors(sensors);
    dict(py, &columns.into_items(py, true)?)
}

/// The dict of a walk's figures of merit: the fields of [`WalkSummary`].
pub(crate) fn summary_dict<'py>(py: Python<'py>, s: &WalkSummary) -> PyResult<Bound<'py, PyDict>> {
    let WalkSummary {
        engine,
        steps,
        duration,
        distance,
        planned_distance,
        weight,
        matched_fraction,
        stance_sum_ratio,
        stance_sum_within_5_percent,
        swing_force,
        stance_normal_force,
        peak_torque,
        stall_torque,
        energy,
        stability_margin,
        slip_speed,
        height_range,
        roll_range,
        pitch_range,
        distributor_normal_rms,
        distributor_steps,
        measured_normal_rms,
        newton_euler_rms,
        applied_torque_rms,
        pushes,
        events,
    } = s;
    let float = |value: &f64| value.into_bound_py_any(py);
    let range = |value: &(f64, f64)| value.into_bound_py_any(py);
    let vector = |values: &[f64]| Array1::from(values.to_vec()).into_pyarray(py).into_any();
    dict(
        py,
        &[
            ("engine", engine.name().into_bound_py_any(py)?),
            ("steps", steps.into_bound_py_any(py)?),
            ("duration", float(duration)?),
            ("distance", float(distance)?),
            ("planned_distance", float(planned_distance)?),
            ("weight", float(weight)?),
            ("matched_fraction", float(matched_fraction)?),
            ("stance_sum_ratio", float(stance_sum_ratio)?),
            (
                "stance_sum_within_5_percent",
                float(stance_sum_within_5_percent)?,
            ),
            ("swing_force", float(swing_force)?),
            ("stance_normal_force", vector(stance_normal_force)),
            ("peak_torque", vector(peak_torque.as_slice())),
            ("stall_torque", vector(stall_torque.as_slice())),
            ("energy", float(energy)?),
            ("stability_margin", float(stability_margin)?),
            ("slip_speed", float(slip_speed)?),
            ("height_range", range(height_range)?),
            ("roll_range", range(roll_range)?),
            ("pitch_range", range(pitch_range)?),
            ("distributor_normal_rms", float(distributor_normal_rms)?),
            (
                "distributor_steps",
                distributor_steps.into_bound_py_any(py)?,
            ),
            ("measured_normal_rms", float(measured_normal_rms)?),
            ("newton_euler_rms", float(newton_euler_rms)?),
            ("applied_torque_rms", float(applied_torque_rms)?),
            ("pushes", pushes_list(py, pushes)?.into_any()),
            ("events", events_list(py, events)?),
        ],
    )
}

/// The events of a walk as a list of dicts ([`WalkEvent::to_json`]: `time` (s), `kind`,
/// `description`, and `leg` or `working`).
pub(crate) fn events_list<'py>(
    py: Python<'py>,
    events: &[WalkEvent],
) -> PyResult<Bound<'py, PyAny>> {
    let values: Vec<serde_json::Value> = events.iter().map(WalkEvent::to_json).collect();
    let text = serde_json::Value::Array(values).to_string();
    py.import("json")?.call_method1("loads", (text,))
}

/// The pushes of a walk as a list of dicts of `time`, `duration` (s), `force` (3,) (N, world
/// axes), `body` (its URDF link name) and `point` (3,) (m, body frame).
pub(crate) fn pushes_list<'py>(py: Python<'py>, pushes: &[Push]) -> PyResult<Bound<'py, PyList>> {
    let items = pushes
        .iter()
        .map(|p| {
            let vector = |v: &Vector3<f64>| Array1::from(v.as_slice().to_vec()).into_pyarray(py);
            dict(
                py,
                &[
                    ("time", p.time.into_bound_py_any(py)?),
                    ("duration", p.duration.into_bound_py_any(py)?),
                    ("force", vector(&p.force).into_any()),
                    ("body", p.body.name().into_bound_py_any(py)?),
                    ("point", vector(&p.point).into_any()),
                ],
            )
        })
        .collect::<PyResult<Vec<_>>>()?;
    PyList::new(py, items)
}

/// A walk as its dict holds it, made without the GIL.
pub(crate) struct Recorded {
    steps: Columns,
    summary: WalkSummary,
    weight: f64,
    command: WalkCommand,
    start: Columns,
}

impl Recorded {
    /// The walk's time series, figures of merit and start, copied out of `series`.
    pub(crate) fn new(series: WalkSeries) -> Result<Self, SimError> {
        let summary = series.summary();
        let mut steps = Columns::new(series.samples.len(), true)?;
        for sample in &series.samples {
            steps.push_walk(sample);
        }
        let mut start = Columns::new(1, false)?;
        start.push_sensors(&series.start);
        Ok(Self {
            steps,
            summary,
            weight: series.weight,
            command: series.command,
            start,
        })
    }

    /// The dict of the walk (see `rollout`).
    pub(crate) fn into_dict(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let c = self.command;
        let mut items = self.steps.into_items(py, false)?;
        items.push(("summary", summary_dict(py, &self.summary)?.into_any()));
        items.push(("weight", self.weight.into_bound_py_any(py)?));
        items.push((
            "command",
            (c.forward, c.sideways, c.yaw_rate).into_bound_py_any(py)?,
        ));
        let start = dict(py, &self.start.into_items(py, true)?)?;
        items.push(("start", start.into_any()));
        dict(py, &items)
    }
}
