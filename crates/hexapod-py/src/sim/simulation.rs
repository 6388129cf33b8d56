//! `Simulation`: the world of [`hexapod_sim`] (either engine) stepped from Python, with numpy
//! arrays; its settings are the keywords of [`crate::common::options`], the same as
//! `rollout`'s and `Batch`'s. `hold` releases the GIL. Every [`SimError`] becomes a
//! `ValueError` with the Rust message.

use hexapod_kin::NUM_JOINTS;
use hexapod_sim::engine::JointHealth;
use hexapod_sim::walk::ScheduledFault;
use hexapod_sim::{Simulation as SimSimulation, Wrench, WrenchFrame};
use nalgebra::Vector3;
use numpy::ndarray::Array1;
use numpy::{IntoPyArray, PyArray1};
use pyo3::IntoPyObjectExt;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::common::arrays::{joint_vector, vector3};
use crate::common::columns::sensors_dict;
use crate::common::convert::{dict, sim_err, value_error};
use crate::common::options::{
    Options, SIM_KEYWORDS, config_dict, parse_body, sim_config, steps_of,
};
use crate::kinematics::{Robot, robot_or_default};
use crate::sim::state::{SimState, configuration_and_velocity};

/// The simulated robot and its world (Rapier, the Rust ``hexapod_sim::Simulation``): the robot
/// from its URDF as one reduced-coordinate multibody (a free base and the 18 revolute joints),
/// an AX-12 position servo on each joint, and the ground.
///
/// ``Simulation(robot=None, **config)`` builds the world with ``robot`` (default: the built-in
/// PhantomX) in its standing pose, level above the origin facing +x, its feet just clear of
/// the ground, at rest, at t = 0. The settings are keyword arguments (``rollout`` takes the
/// same ones):
///
/// * ``time_step`` (s, in [1e-4, 1e-2]; default 1e-3), ``gravity`` (m/s^2 along world -z, in
///   [0, 100]; 9.81), ``friction`` (Coulomb coefficient of foot and ground, in [0, 10]; 0.8),
///   ``restitution`` (in [0, 1]; 0), ``solver_iterations`` (contact-solver iterations per
///   step, an int in [1, 50]; 2).
/// * ``terrain``: ``"flat"`` (default: the plane z = 0); ``{"kind": "slope", "angle": a}``, a
///   plane through the origin rising along world +x by ``a`` rad (in [-0.5, 0.5]); or
///   ``{"kind": "rough", "amplitude": a, "cell": c, "size": s, "seed": n}``, a heightfield of
///   ``s`` x ``s`` m (in [0.5, 50]) centred on the origin, grid spacing ``c`` m (in [0.01, 1]),
///   heights uniform in [-a, a] m (``a`` in [0, 0.05]) drawn from the int ``seed`` (default
///   0), level under the start.
/// * The servos: ``compliance_slope`` (rad, in [1e-6, 10]: the position error at which the
///   duty saturates; default the AX-12's 32 position units, 0.1638 rad), ``armature``
///   (kg.m^2 added to each joint, in [0, 1]; 0) and ``stall_torque_scale`` (in [0.1, 10]; 1:
///   the factor on every joint's stall torque, its URDF effort limit, and with it on the
///   servo's gain and damping).
/// * ``articulation``: ``"multibody"`` (default: the whole robot one multibody, exact joints,
///   every servo implicit) or ``"leg-multibodies"`` (each leg a multibody on an impulse hip
///   joint held by the contact solver, its servo explicit: about twice as fast, the hips
///   apart by up to ``joint_error``), for Rapier.
/// * ``engine``: ``"rapier"`` (default) or ``"native"``: the workspace's own engine on its
///   dynamics (reduced coordinates, soft contacts with exact friction cones solved by Newton's
///   method), several times faster, with the same sensors (README, "Engines"). It takes
///   ``restitution`` 0 only and ignores ``solver_iterations`` and ``articulation``.
/// * ``contact``: the native engine's contact model, a dict of some of ``time_constant`` (s, in
///   [1e-4, 1]; 0.001), ``damping_ratio`` (in [0.1, 10]; 1), ``friction_regularization`` (in
///   [1e-8, 1]; 1e-5), ``margin`` (m, in [0, 0.01]; 5e-4), ``tolerance`` (in [1e-14, 1e-2];
///   1e-8) and ``max_iterations`` (an int in [1, 1000]; 50); the Rust ``ContactModel`` says
///   what each does and why its default.
///
/// ``step(targets)`` advances one time step with the servos driving towards the joint
/// targets, ``hold(targets, duration)`` many (without the GIL), ``sensors()`` reads the state
/// after the last step. Joint vectors are (18,) leg-major (rad, N.m); the world frame is z up.
/// ``state()``, ``set_state(s)`` and ``reset_to(q, v)`` take and put the whole state,
/// ``apply_wrench`` pushes a body; ``copy.deepcopy`` continues bit-identically, and so does an
/// unpickled native simulation (a Rapier one from its state with its contacts cold).
/// Bad settings, targets outside the joint limits, NaN and a simulation that diverges raise
/// ``ValueError`` with the Rust message (``ConfigError``, ``JointLimitError``,
/// ``DivergenceError``), an unknown keyword ``TypeError``. While ``hold`` runs, a call from
/// another thread raises ``RuntimeError`` (already borrowed).
#[pyclass(module = "hexapod", name = "Simulation")]
pub(crate) struct Simulation {
    pub(crate) inner: SimSimulation,
}

#[pymethods]
impl Simulation {
    /// Builds the world (see the class docstring for the keywords). Raises ``ValueError``
    /// naming the first setting out of its range, or for a robot whose geometry cannot be
    /// simulated (mesh collision shapes, a foot without its sphere); ``TypeError`` for an
    /// unknown keyword or a value of the wrong type.
    #[new]
    #[pyo3(
        signature = (robot = None, **config),
        text_signature = "(robot=None, *, time_step=0.001, gravity=9.81, friction=0.8, \
                          restitution=0.0, solver_iterations=2, terrain='flat', \
                          compliance_slope=0.16378456323700455, armature=0.0, stall_torque_scale=1.0, \
                          articulation='multibody', engine='rapier', contact=None)"
    )]
    fn new(
        py: Python<'_>,
        robot: Option<PyRef<'_, Robot>>,
        config: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let options = Options::new(py, config, "")?;
        let config = sim_config(&options)?;
        options.finish("Simulation()", &[&SIM_KEYWORDS])?;
        let robot = robot_or_default(robot);
        py.detach(|| SimSimulation::new(&robot, config))
            .map(|inner| Self { inner })
            .map_err(sim_err)
    }

    /// Advances one time step (``time_step`` s) with the servos driving towards ``targets``
    /// (18,) (rad, leg-major; within the joints' URDF limits), adding ``feedforward`` (18,)
    /// torques (N.m) to their duty if given. Afterwards ``sensors()`` holds the state at the
    /// end of the step.
    ///
    /// Raises ``ValueError`` for a wrong shape, a target outside its joint's limits or NaN, a
    /// non-finite feed-forward torque (before stepping), and if the simulation diverged (a
    /// state that is not finite, the base more than 100 m from the origin or faster than
    /// 20 m/s; after the step).
    #[pyo3(signature = (targets, feedforward = None))]
    fn step(
        &mut self,
        targets: &Bound<'_, PyAny>,
        feedforward: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let targets = joint_vector(targets, "targets")?;
        let feedforward = feedforward
            .map(|f| joint_vector(f, "feedforward"))
            .transpose()?;
        self.inner
            .step(&targets, feedforward.as_ref())
            .map(|_| ())
            .map_err(sim_err)
    }

    /// Advances one time step with each servo's motor commanded to a torque (18,) (N.m,
    /// leg-major) instead of a position: its duty is ``torque / 1.5 N.m``, clamped to full
    /// duty, so each joint receives that torque less the motor's back-EMF damping, which
    /// ``sensors()["torque"]`` reports.
    ///
    /// Raises ``ValueError`` for a wrong shape or a non-finite torque (before stepping) and if
    /// the simulation diverged (after the step).
    fn step_torques(&mut self, torques: &Bound<'_, PyAny>) -> PyResult<()> {
        let torques = joint_vector(torques, "torques")?;
        self.inner
            .step_torques(&torques)
            .map(|_| ())
            .map_err(sim_err)
    }

    /// Puts the world back as it was built: the robot standing at rest above the origin,
    /// time 0.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// Runs ``duration`` s (rounded to whole steps) holding ``targets`` (18,) (rad), without
    /// feed-forward and without the GIL.
    ///
    /// Raises ``ValueError`` as ``step`` does (at the step where it happens), and for a
    /// negative or non-finite ``duration`` or one of more than a million steps.
    fn hold(&mut self, py: Python<'_>, targets: &Bound<'_, PyAny>, duration: f64) -> PyResult<()> {
        let targets = joint_vector(targets, "targets")?;
        if duration.is_finite() && duration >= 0.0 {
            steps_of("duration", duration, self.inner.config().time_step)?;
        }
        let sim = &mut self.inner;
        py.detach(|| sim.hold(&targets, duration).map(|_| ()))
            .map_err(sim_err)
    }

    /// What the sensors read after the last step (at rest before the first), as a dict:
    ///
    /// * ``time`` (``float``, s); ``q``, ``dq`` (18,): joint angles and rates (rad, rad/s);
    ///   ``torque`` (18,): the torque each servo applied over the step (N.m).
    /// * Per foot, world frame: ``normal_force``, ``friction_force`` (6, 3): the normal and
    ///   friction parts of the ground's force on the foot over the step (N);
    ///   ``foot_position`` (6, 3): the centre of the foot sphere (m); ``contact_point``
    ///   (6, 3): where the ground force acts (m; the foot centre when not in contact);
    ///   ``contact`` (6,) bool: whether the foot touched the ground.
    /// * ``base_position`` (3,) m and ``base_orientation`` (4,), the quaternion (x, y, z, w)
    ///   of the base (base to world); ``base_linear_velocity`` (3,) m/s (of the base
    ///   frame's origin) and ``base_angular_velocity`` (3,) rad/s, world frame; ``com`` (3,)
    ///   m, the robot's centre of mass.
    fn sensors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        sensors_dict(py, self.inner.sensors())
    }

    /// Simulated time (``float``, s).
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// Steps done (``int``).
    #[getter]
    fn steps(&self) -> u64 {
        self.inner.steps()
    }

    /// The largest gap between the two sides of a joint (``float``, m): 0 with
    /// ``articulation="multibody"``, the constraint solver's error at the impulse hips with
    /// ``"leg-multibodies"``.
    #[getter]
    fn joint_error(&self) -> f64 {
        self.inner.joint_error()
    }

    /// The settings the world was built with, as the keywords of the constructor (a new
    /// ``dict``: ``Simulation(robot, **sim.config)`` builds the same world).
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        config_dict(py, self.inner.config())
    }

    /// The robot simulated (a ``Robot``; a new copy at each access).
    #[getter]
    fn robot(&self) -> Robot {
        Robot {
            inner: self.inner.robot().clone(),
        }
    }

    /// The whole state now (a ``SimState``: time, ``q`` (25,), ``v`` (24,), the sensors, and
    /// kept inside, the wrenches still acting and the engine's warm start); the world goes on
    /// unchanged.
    fn state(&self) -> SimState {
        SimState {
            inner: self.inner.state(),
        }
    }

    /// Puts the world in ``state`` (a ``SimState``). One taken by ``state()`` (or unpickled
    /// from one) in a simulation of the same robot and settings continues bit-identically; one
    /// edited, or taken on another robot, settings or engine, starts cold from its ``q`` and
    /// ``v`` (``reset_to``) at its time. Raises
    /// ``ValueError`` for numbers that are not finite or a quaternion that is not unit, leaving
    /// the world as it was.
    fn set_state(&mut self, state: PyRef<'_, SimState>) -> PyResult<()> {
        self.inner.set_state(&state.inner).map_err(sim_err)
    }

    /// Starts over at time 0 from the configuration ``q`` (25,) (base position m, quaternion
    /// x y z w, 18 joint angles rad) moving with ``v`` (24,) (the base's linear velocity m/s of
    /// its origin and angular velocity rad/s, both in the base frame, then the joint rates;
    /// default at rest): hexapod-dyn's layout, as ``Dynamics`` and ``sensors_to_state`` have
    /// them. Feet may start in the air or in the ground. Raises ``ValueError`` for numbers that
    /// are not finite or a quaternion whose norm is not 1 within 1e-6.
    #[pyo3(signature = (q, v = None))]
    fn reset_to(&mut self, q: &Bound<'_, PyAny>, v: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let (q, v) = configuration_and_velocity(q, v)?;
        self.inner.reset_to(&q, &v).map_err(sim_err)
    }

    /// Applies an external ``force`` (3,) (N) and ``torque`` (3,) (N.m, default none) to
    /// ``body`` (a URDF link name: ``"base_link"``, the default, or ``"legN_coxa"``,
    /// ``"legN_femur"``, ``"legN_tibia"``) for ``duration`` s (rounded to whole steps) from the
    /// next step on: the impulse is ``force * duration``. The force acts at ``point`` (3,) (m,
    /// in the body's own frame; default its origin); ``frame`` says the axes of force and
    /// torque: ``"world"`` (default, fixed directions) or ``"body"`` (turning with the body).
    /// Raises ``ValueError`` for numbers that are not finite, a negative duration, an unknown
    /// body or frame, or more than 64 wrenches at once.
    #[pyo3(signature = (force, torque = None, point = None, *, duration, body = "base_link", frame = "world"))]
    fn apply_wrench(
        &mut self,
        force: &Bound<'_, PyAny>,
        torque: Option<&Bound<'_, PyAny>>,
        point: Option<&Bound<'_, PyAny>>,
        duration: f64,
        body: &str,
        frame: &str,
    ) -> PyResult<()> {
        let wrench = Wrench {
            body: parse_body(body)?,
            force: vector3(force, "force")?,
            torque: torque.map_or(Ok(Vector3::zeros()), |t| vector3(t, "torque"))?,
            point: point.map_or(Ok(Vector3::zeros()), |p| vector3(p, "point"))?,
            frame: WrenchFrame::from_name(frame).ok_or_else(|| {
                value_error(format!("frame must be 'world' or 'body', got '{frame}'"))
            })?,
        };
        self.inner.apply_wrench(wrench, duration).map_err(sim_err)
    }

    /// Makes a fault happen now, from the next step on: on ``leg`` (1-6), ``joint``
    /// (``"coxa"``, ``"femur"``, ``"tibia"`` or ``"all"``) goes ``kind``: ``"limp"`` (no
    /// torque), ``"stuck"`` (locked at its present angle whatever the command), ``"weak"``
    /// (``fraction``, in (0, 1), of its stall torque and gain kept) or, for ``joint="all"``,
    /// ``"lost"`` (the leg's links out of the contact and, but for 0.1 %, of the load). A
    /// joint's new fault replaces its old one. Raises ``ValueError`` naming what is wrong and
    /// what is allowed.
    #[pyo3(signature = (leg, joint, kind, *, fraction = None))]
    fn apply_fault(
        &mut self,
        leg: i64,
        joint: &str,
        kind: &str,
        fraction: Option<f64>,
    ) -> PyResult<()> {
        let scheduled =
            ScheduledFault::parse_parts(0.0, leg, joint, kind, fraction).map_err(sim_err)?;
        self.inner.apply_fault(&scheduled.fault).map_err(sim_err)
    }

    /// The faults in effect: a dict of ``joints`` (18 str, leg-major: ``"working"``,
    /// ``"limp"``, ``"stuck"`` or ``"weak"``), ``stuck_angle`` (18,) (rad; NaN where not
    /// stuck), ``strength`` (18,) (the fraction of its stall torque each servo keeps: 1 working
    /// or stuck, 0 limp) and ``lost`` (6,) bool (legs lost).
    #[getter]
    fn health<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let health = self.inner.health();
        let mut names = Vec::with_capacity(NUM_JOINTS);
        let mut angles = Vec::with_capacity(NUM_JOINTS);
        let mut strength = Vec::with_capacity(NUM_JOINTS);
        for joint in &health.joints {
            let (name, angle, kept) = match *joint {
                JointHealth::Working => ("working", f64::NAN, 1.0),
                JointHealth::Limp => ("limp", f64::NAN, 0.0),
                JointHealth::Stuck { angle } => ("stuck", angle, 1.0),
                JointHealth::Weak { fraction } => ("weak", f64::NAN, fraction),
            };
            names.push(name);
            angles.push(angle);
            strength.push(kept);
        }
        dict(
            py,
            &[
                ("joints", names.into_bound_py_any(py)?),
                (
                    "stuck_angle",
                    Array1::from(angles).into_pyarray(py).into_any(),
                ),
                (
                    "strength",
                    Array1::from(strength).into_pyarray(py).into_any(),
                ),
                (
                    "lost",
                    Array1::from(health.lost.to_vec())
                        .into_pyarray(py)
                        .into_any(),
                ),
            ],
        )
    }

    /// The sum of the external forces that act in the next step (3,) (N, world axes).
    #[getter]
    fn external_force<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Array1::from(self.inner.external_force().as_slice().to_vec()).into_pyarray(py)
    }

    /// A simulation of the same robot and settings in the same state, continuing as this one
    /// would (bit-identically).
    fn __copy__(&self) -> PyResult<Self> {
        let mut copy =
            SimSimulation::new(self.inner.robot(), *self.inner.config()).map_err(sim_err)?;
        copy.set_state(&self.inner.state()).map_err(sim_err)?;
        Ok(Self { inner: copy })
    }

    /// See ``__copy__`` (a simulation shares nothing with its copies).
    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> PyResult<Self> {
        self.__copy__()
    }

    /// Pickle support: the robot, the settings and the state (the engine's warm start
    /// included: Rapier's whole world, or the native engine's last velocity change). An
    /// unpickled simulation continues bit-identically on either engine.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py>> {
        let py = slf.py();
        let this = slf.borrow();
        let restore = slf.get_type().getattr("_restore")?;
        Ok((
            restore,
            (
                Robot {
                    inner: this.inner.robot().clone(),
                },
                config_dict(py, this.inner.config())?,
                SimState {
                    inner: this.inner.state(),
                },
            ),
        ))
    }

    /// The simulation of ``robot`` with the settings ``config`` (the keywords of the
    /// constructor) put in ``state``: what a pickle holds.
    #[staticmethod]
    fn _restore(
        py: Python<'_>,
        robot: PyRef<'_, Robot>,
        config: &Bound<'_, PyDict>,
        state: PyRef<'_, SimState>,
    ) -> PyResult<Self> {
        let options = Options::new(py, Some(config), "")?;
        let config = sim_config(&options)?;
        options.finish("Simulation()", &[&SIM_KEYWORDS])?;
        let mut inner = SimSimulation::new(&robot.inner, config).map_err(sim_err)?;
        inner.set_state(&state.inner).map_err(sim_err)?;
        Ok(Self { inner })
    }

    fn __repr__(&self) -> String {
        format!(
            "Simulation(robot='{}', time={} s, steps={}, time_step={} s)",
            self.inner.robot().name(),
            self.inner.time(),
            self.inner.steps(),
            self.inner.config().time_step
        )
    }
}

/// What `Simulation.__reduce__` gives: the function that rebuilds it and its arguments.
pub(crate) type Reduced<'py> = (Bound<'py, PyAny>, (Robot, Bound<'py, PyDict>, SimState));
