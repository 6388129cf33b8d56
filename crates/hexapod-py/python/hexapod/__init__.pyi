"""Kinematics, dynamics and simulation of the PhantomX AX-12 hexapod (Rust hexapod-kin,
hexapod-dyn and hexapod-sim), with numpy arrays.

SI units (m, rad, kg, s) and float64 arrays throughout. Legs are numbered 1..6 as in the
paper: 1 LF, 2 LM, 3 LR, 4 RR, 5 RM, 6 RF. Joint vectors hold 18 angles leg-major (leg 1
coxa, femur, tibia, then leg 2, ...). Frames (ROS REP 103, z up): ``"hip"`` (a leg's hip
frame), ``"body"`` (x forward, y left) and ``"world"`` (with the body at ``pose = [x, y, z,
roll, pitch, yaw]``, R = Rz(yaw) Ry(pitch) Rx(roll)). ``Robot`` holds the kinematics,
``Dynamics`` the Newton-Euler dynamics built from a ``Robot``, ``Gait``, ``GaitPlanner``
and ``GaitState`` the walking gaits and leg trajectories (the paper's tripod walk and others),
``ForceDistributor`` the foot-force distribution (ground forces on the stance feet), and
``Simulation``, ``rollout`` and ``rollout_batch`` the multibody simulation on Rapier with AX-12
servos and ground contact (stepped from Python, or whole walks of the gait engine run natively);
``read_log`` reads back the MCAP log that the ``walk`` program writes.
"""

import os
import pathlib
from typing import Any, Callable, Literal, Optional, Sequence, TypedDict, Union, final

import numpy
import numpy.typing

__all__ = [
    "NUM_JOINTS",
    "NUM_LEGS",
    "SINGULARITY_TOLERANCE",
    "ConfigError",
    "DivergenceError",
    "Dynamics",
    "ForceDistributor",
    "Gait",
    "GaitPlanner",
    "GaitState",
    "HexapodError",
    "JointLimitError",
    "LogWriter",
    "Robot",
    "SimState",
    "Simulation",
    "UnreachableError",
    "quaternion_to_rpy",
    "read_log",
    "rollout",
    "rollout_batch",
    "rollout_sequence",
    "rpy_to_quaternion",
    "sensors_to_state",
    "SIMD_LEVEL",
    "__version__",
]

_Array = numpy.typing.NDArray[numpy.float64]
_ArrayLike = numpy.typing.ArrayLike
_Frame = Literal["hip", "body", "world"]
_BoolArray = numpy.typing.NDArray[numpy.bool_]
_GaitName = Literal["tripod", "ripple", "wave", "tetrapod"]
_Support = Literal["paper", "straight"]
_LegPhase = Literal["stance", "swing"]
_Status = Literal["solved", "almost_solved", "infeasible", "failed"]
_Cause = Literal[
    "too_few_stance_feet",
    "ground_cannot_pull",
    "com_outside_support_polygon",
    "friction_too_low",
    "normal_force_bounds",
    "torque_limits",
    "unclassified",
    "max_iterations",
    "max_time",
    "numerical_error",
    "insufficient_progress",
    "other",
]
_Method = Literal["closed_form", "active_set", "conic", "checks"]
_Articulation = Literal["multibody", "leg-multibodies"]
_Engine = Literal["rapier", "native"]

class _ContactModel(TypedDict, total=False):
    """The native engine's contact model (the Rust ``ContactModel``): the ``contact`` keyword
    takes some of these, ``Simulation.config`` gives all."""

    time_constant: float
    damping_ratio: float
    friction_regularization: float
    margin: float
    tolerance: float
    max_iterations: int
_FeedforwardFeet = Literal["down", "down-in-stance"]

__version__: str
class HexapodError(Exception):
    """Base of every error the hexapod package raises for what it was asked to do."""

class ConfigError(HexapodError, ValueError):
    """A setting, a robot or a state that cannot be used: out of range, of an unknown name, or
    inconsistent."""

class UnreachableError(HexapodError, ValueError):
    """A foot target no leg posture reaches (also in a batch: the message names the row)."""

class JointLimitError(HexapodError, ValueError):
    """A joint angle or target beyond the joint's URDF limits."""

class DivergenceError(HexapodError, ValueError, RuntimeError):
    """A simulation that blew up: a state that is not finite, or the robot leaving the scene."""

NUM_LEGS: int
"""Number of legs (6)."""
NUM_JOINTS: int
"""Number of actuated joints (18)."""
SINGULARITY_TOLERANCE: float
"""Normalized Jacobian determinant below which ``leg_joint_rates`` reports a singularity."""
SIMD_LEVEL: Literal["x86-64-v3", "x86-64", "native"]
"""The build of the extension loaded (chosen at import): ``"x86-64-v3"`` (AVX2, FMA) or
``"x86-64"`` (any x86-64 processor), the two of the portable wheel (``scripts/build_wheel.sh``;
the environment variable ``HEXAPOD_SIMD=baseline`` or ``v3`` forces one), or ``"native"``
(built from source for the processor of the machine that built it)."""

@final
class Robot:
    """A hexapod robot model: six legs of three revolute joints (coxa, femur, tibia), built
    from a URDF and validated, then read-only.

    ``Robot()`` is the built-in PhantomX AX-12 (``assets/phantomx.urdf``);
    ``Robot.from_urdf`` and ``Robot.from_urdf_string`` load another description of the same
    structure.

    Every method accepts one configuration or a batch with a leading axis of length N, and any
    array-like convertible to float64. Errors (unreachable targets, joint limits, NaN,
    singular Jacobians, bad shapes, legs or frames) raise ``ValueError``; batch errors start
    with ``"row r: "``.
    """

    def __init__(self) -> None:
        """The built-in PhantomX AX-12 model (``assets/phantomx.urdf``)."""

    @staticmethod
    def from_urdf(
        path: Union[str, os.PathLike[str]],
        *,
        foot_offset: Optional[Sequence[float]] = None,
        feet: Optional[dict[str, Sequence[float]]] = None,
        continuous_limits: Optional[Sequence[float]] = None,
        balance_inertia: bool = False,
        bound_mass: Optional[float] = None,
        bound_inertia: Optional[float] = None,
        inertia_from_geometry: Optional[float] = None,
    ) -> "Robot":
        """Reads and compiles any hexapod's URDF file: the body, six legs found and numbered,
        the feet, the mass properties checked. Options as ``walk``'s flags of the same name:
        ``foot_offset`` (m, in each leg's last link frame), ``feet`` (by last link name),
        ``continuous_limits`` (rad), the repairs ``balance_inertia``, ``bound_mass`` (kg),
        ``bound_inertia`` (kg.m^2), ``inertia_from_geometry`` (kg/m^3). Raises
        ``ConfigError`` (a ``ValueError``) with the loader's message."""

    @staticmethod
    def from_urdf_string(
        text: str,
        *,
        foot_offset: Optional[Sequence[float]] = None,
        feet: Optional[dict[str, Sequence[float]]] = None,
        continuous_limits: Optional[Sequence[float]] = None,
        balance_inertia: bool = False,
        bound_mass: Optional[float] = None,
        bound_inertia: Optional[float] = None,
        inertia_from_geometry: Optional[float] = None,
    ) -> "Robot":
        """Parses and compiles a URDF document given as text, with ``from_urdf``'s options.
        Raises ``ConfigError`` (a ``ValueError``) with the loader's message."""

    def describe(self) -> str:
        """How the URDF was read, in words: body link, legs in order with joint names and
        roles, hips, lengths, feet and their sources, masses, repairs, extra joints, merged
        links, warnings (what ``walk inspect`` prints)."""

    @property
    def body_link(self) -> str:
        """The body's URDF link."""

    @property
    def foot_points(self) -> _Array:
        """Each leg's foot point in its last link's (turned) frame, shape (6, 3), m."""

    @property
    def foot_radii(self) -> _Array:
        """Each leg's foot contact sphere radius, shape (6,), m."""

    @property
    def foot_sources(self) -> list[str]:
        """How each leg's foot was found."""

    @property
    def extra_joints(self) -> list[str]:
        """Moving joints that belong to no leg, held fixed at zero."""

    @property
    def repairs(self) -> list[str]:
        """Each mass repair made."""

    @property
    def warnings(self) -> list[str]:
        """What the loader guessed or noticed."""

    @property
    def name(self) -> str:
        """The URDF robot name."""

    @property
    def total_mass(self) -> float:
        """Mass of the body and all 18 leg links (kg)."""

    @property
    def joint_names(self) -> list[str]:
        """The 18 URDF joint names, leg-major: ``leg1_coxa_joint``, ``leg1_femur_joint``,
        ``leg1_tibia_joint``, ``leg2_coxa_joint``, ..."""

    @property
    def leg_names(self) -> list[str]:
        """Two-letter names of legs 1..6: ``["LF", "LM", "LR", "RR", "RM", "RF"]``."""

    @property
    def hip_positions(self) -> _Array:
        """Origins of the six hip frames in the body frame, shape (6, 3), m."""

    @property
    def hip_yaws(self) -> _Array:
        """Mounting yaws of the six hip frames about the body z axis, shape (6,), rad."""

    @property
    def lengths(self) -> _Array:
        """Segment lengths (coxa, femur, tibia) of the six legs, shape (6, 3), m."""

    @property
    def lower_limits(self) -> _Array:
        """Lower joint limits, shape (18,), rad, leg-major."""

    @property
    def upper_limits(self) -> _Array:
        """Upper joint limits, shape (18,), rad, leg-major."""

    @property
    def effort_limits(self) -> _Array:
        """Actuator torque limits, shape (18,), N.m, leg-major."""

    @property
    def velocity_limits(self) -> _Array:
        """Actuator speed limits, shape (18,), rad/s, leg-major."""

    @property
    def urdf(self) -> str:
        """The URDF text the model was built from."""

    def standing_pose(self) -> _Array:
        """The standing pose: every leg at coxa 0, femur 0, tibia -pi/2 (femur level, tibia
        vertical). Shape (18,), rad."""

    def with_payload(self, mass: float, com: Optional[_ArrayLike] = None) -> "Robot":
        """This robot carrying a point mass of ``mass`` kg (> 0) at ``com`` (3,) (m, body frame;
        default the body's origin) fixed to the body, merged into ``base_link``'s inertial and
        written into the new robot's ``urdf``. ``ValueError`` for a bad mass or centre."""

    def with_mass_scale(self, factor: float) -> "Robot":
        """This robot with every link's mass and inertia multiplied by ``factor`` (> 0)."""

    def with_link_mass(self, link: str, mass: float) -> "Robot":
        """This robot with link ``link`` (``"base_link"``, ``"legN_coxa"``, ``"legN_femur"``,
        ``"legN_tibia"``) of ``mass`` kg (> 0), its inertia scaled with it."""

    def with_joint_effort(self, effort: float) -> "Robot":
        """This robot with every joint's effort limit (the servo's stall torque) set to
        ``effort`` N.m (> 0)."""

    def fk(
        self, q: _ArrayLike, frame: _Frame = "body", pose: Optional[_ArrayLike] = None
    ) -> _Array:
        """Forward kinematics of the whole robot: the six foot positions (m) for joint angles
        ``q`` (rad, leg-major).

        Shapes: q (18,) -> (6, 3); q (N, 18) -> (N, 6, 3). Row i of a result is leg i + 1.
        ``frame``: ``"body"`` (default), ``"hip"`` (each foot in its own hip frame) or
        ``"world"`` (with ``pose = [x, y, z, roll, pitch, yaw]``). Raises ``ValueError`` for
        non-finite angles.
        """

    def leg_fk(
        self,
        leg: int,
        q: _ArrayLike,
        frame: _Frame = "hip",
        pose: Optional[_ArrayLike] = None,
    ) -> _Array:
        """Forward kinematics of one leg: the foot position (m) for its joint angles ``q`` =
        (coxa, femur, tibia) (rad).

        ``leg``: 1..6. Shapes: q (3,) -> (3,); q (N, 3) -> (N, 3). ``frame``: ``"hip"``
        (default), ``"body"`` or ``"world"`` (with ``pose``). Raises ``ValueError`` for
        non-finite angles.
        """

    def ik(
        self,
        feet: _ArrayLike,
        frame: _Frame = "body",
        pose: Optional[_ArrayLike] = None,
        *,
        on_error: Literal["raise", "mask"] = "raise",
    ) -> Any:
        """Inverse kinematics of the whole robot: the 18 joint angles (rad, leg-major) that put
        the six feet at ``feet`` (m), on the knee-up branch of the real robot.

        Shapes: feet (6, 3) -> (18,); feet (N, 6, 3) -> (N, 18). Row i of ``feet`` is leg
        i + 1. ``frame``: ``"body"`` (default), ``"hip"`` (each foot in its own hip frame) or
        ``"world"`` (with ``pose``). Raises ``UnreachableError`` for targets out of reach,
        ``JointLimitError`` for solutions outside the joint limits (in a batch for the first
        failing row) and ``ValueError`` for non-finite targets. With ``on_error="mask"``,
        returns ``(q, ok)``: ``ok`` (N,) bool (a bool for one row) says which rows have a
        solution; the other rows of ``q`` are NaN.
        """

    def leg_ik(
        self,
        leg: int,
        target: _ArrayLike,
        frame: _Frame = "hip",
        pose: Optional[_ArrayLike] = None,
    ) -> _Array:
        """Inverse kinematics of one leg: the joint angles (coxa, femur, tibia; rad) that put
        its foot at ``target`` (m), on the knee-up branch.

        ``leg``: 1..6. Shapes: target (3,) -> (3,); target (N, 3) -> (N, 3). ``frame``:
        ``"hip"`` (default), ``"body"`` or ``"world"`` (with ``pose``). Raises ``ValueError``
        for non-finite targets, targets out of reach and solutions outside the joint limits;
        in a batch, for the first failing row.
        """

    def body_ik(self, pose: _ArrayLike, feet_world: _ArrayLike) -> _Array:
        """Body inverse kinematics: the 18 joint angles (rad, leg-major) that hold the body at
        ``pose`` = [x, y, z, roll, pitch, yaw] (m, rad) with the six feet at ``feet_world``
        (m, world frame) -- shifting and tilting the body with the feet planted.

        Shapes: pose (6,) and feet_world (6, 3) -> (18,); pose (N, 6) and/or feet_world
        (N, 6, 3) -> (N, 18), a single pose or single set of feet being used for every row.
        Raises ``ValueError`` as ``ik`` does; in a batch, for the first failing row.
        """

    def leg_jacobian(
        self,
        leg: int,
        q: _ArrayLike,
        frame: _Frame = "hip",
        pose: Optional[_ArrayLike] = None,
    ) -> _Array:
        """Jacobian of one leg's foot position with respect to its joint angles ``q`` = (coxa,
        femur, tibia) (rad): column k is d foot / d q_k (m/rad), expressed in ``frame``; it
        maps joint rates to the foot's velocity relative to the body.

        ``leg``: 1..6. Shapes: q (3,) -> (3, 3); q (N, 3) -> (N, 3, 3). ``frame``: ``"hip"``
        (default), ``"body"`` or ``"world"`` (with ``pose``; rotates the axes only). Raises
        ``ValueError`` for non-finite angles.
        """

    def jacobians(
        self, q: _ArrayLike, frame: _Frame = "body", pose: Optional[_ArrayLike] = None
    ) -> _Array:
        """Jacobians of all six legs: entry i is leg i + 1's 3x3 Jacobian d foot / d (coxa,
        femur, tibia) (m/rad) at the joint angles ``q`` (rad, leg-major), expressed in
        ``frame``.

        Shapes: q (18,) -> (6, 3, 3); q (N, 18) -> (N, 6, 3, 3). ``frame``: ``"body"``
        (default), ``"hip"`` (each in its own hip frame) or ``"world"`` (with ``pose``).
        Raises ``ValueError`` for non-finite angles.
        """

    def leg_joint_rates(
        self,
        leg: int,
        q: _ArrayLike,
        foot_velocity: _ArrayLike,
        frame: _Frame = "hip",
        pose: Optional[_ArrayLike] = None,
    ) -> _Array:
        """Joint rates (rad/s) of one leg at joint angles ``q`` (rad) that move its foot at
        ``foot_velocity`` (m/s, relative to the body, expressed in ``frame``): the solution of
        ``J dq = v``.

        ``leg``: 1..6. Shapes: q (3,) and foot_velocity (3,) -> (3,); q (N, 3) and
        foot_velocity (N, 3) -> (N, 3). ``frame``: ``"hip"`` (default), ``"body"`` or
        ``"world"`` (with ``pose``). Raises ``ValueError`` where the Jacobian is singular
        (foot on the coxa axis, knee straight or folded) and for non-finite input.
        """

    def __reduce__(self) -> tuple[Callable[[str], "Robot"], tuple[str]]:
        """Pickle support: a robot is rebuilt from its URDF text."""

    def __repr__(self) -> str: ...

class _Centroidal(TypedDict):
    """Result of ``Dynamics.centroidal``: arrays (3,) for one state, (N, 3) for a batch."""

    mass: float
    com: _Array
    com_velocity: _Array
    linear_momentum: _Array
    angular_momentum: _Array
    linear_momentum_rate: _Array
    angular_momentum_rate: _Array

class _LegTerms(TypedDict):
    """Result of ``Dynamics.leg_terms``; a batch adds a leading N to every array."""

    mass_matrix: _Array
    coriolis: _Array
    centrifugal: _Array
    gravity: _Array

class _PaperLegTerms(TypedDict):
    """Result of ``Dynamics.paper_leg_terms``; a batch adds a leading N to ``mass_matrix``
    and ``gravity``."""

    mass_matrix: _Array
    gravity: _Array
    lengths: _Array
    masses: _Array
    inertias: _Array

@final
class Dynamics:
    """Newton-Euler dynamics of the floating-base hexapod (19 rigid bodies: the body and the
    coxa, femur and tibia of six legs) and of one leg with its hip fixed, built from a
    ``Robot`` (its URDF inertias) and then read-only.

    Layouts are Pinocchio's free flyer: a configuration ``q`` has 25 entries (``nq``): the
    world position of the body origin (m), the body orientation as a unit quaternion ``x, y,
    z, w`` (body to world), then the 18 joint angles (rad, leg-major: leg 1 coxa, femur,
    tibia, then leg 2, ...). A velocity ``v``, acceleration ``a`` or generalized force
    ``tau`` has 24 entries (``nv``): the body's linear then angular part **in the body frame**
    (velocity of the body origin m/s and angular velocity rad/s; their time derivatives
    m/s^2 and rad/s^2 as Pinocchio's spatial acceleration; or force N and moment N.m about
    the body origin), then the 18 joints (rad/s, rad/s^2, N.m). Foot forces are the ground's
    forces on the robot at the six foot points, shape (6, 3), N, world frame, row i leg i + 1.

    Every method accepts one state or a batch with a leading axis of length N (every array
    argument then has that axis, with the same N); a batch runs in Rust without the GIL.
    Legs are numbered 1..6 as in the paper. Errors (NaN or infinity, a quaternion whose
    norm is not 1 to 1e-9, wrong shapes, legs out of 1..6) raise ``ValueError``; batch
    errors start with ``"row r: "``.
    """

    def __new__(
        cls,
        robot: Optional[Robot] = None,
        gravity: Optional[_ArrayLike] = (0.0, 0.0, -9.81),
    ) -> "Dynamics":
        """The dynamic model of ``robot`` (default: the built-in PhantomX, ``Robot()``) with
        ``gravity`` (3,), m/s^2, world frame (default ``(0, 0, -9.81)``; zeros turn it off;
        ``None`` means the default). Raises ``ValueError`` if gravity is not 3 finite numbers."""

    @property
    def nq(self) -> int:
        """Size of a configuration ``q`` (25): position (3), quaternion x y z w (4), joints
        (18)."""

    @property
    def nv(self) -> int:
        """Size of a velocity, acceleration or generalized force (24): body linear and
        angular part (6, body frame), joints (18)."""

    @property
    def total_mass(self) -> float:
        """Mass of the body and all 18 leg links (kg)."""

    @property
    def gravity(self) -> _Array:
        """Gravity, shape (3,), m/s^2, world frame."""

    @property
    def robot(self) -> Robot:
        """The kinematic model this was built from (a new copy at each access)."""

    def neutral(self) -> _Array:
        """The neutral configuration: body at the world origin, level (quaternion ``(0, 0, 0,
        1)``), joints at zero. Shape (25,)."""

    def configuration(
        self, position: _ArrayLike, rpy: _ArrayLike, joints: _ArrayLike
    ) -> _Array:
        """The configuration ``q`` with the body origin at ``position`` (m, world frame), the
        body orientation ``rpy`` = [roll, pitch, yaw] (rad, ROS: R = Rz(yaw) Ry(pitch)
        Rx(roll), turned into the quaternion x y z w) and the joint angles ``joints`` (rad,
        leg-major).

        Shapes: position (3,), rpy (3,), joints (18,) -> (25,); position (N, 3), rpy (N, 3),
        joints (N, 18) -> (N, 25). Raises ``ValueError`` for non-finite input.
        """

    def rnea(
        self,
        q: _ArrayLike,
        v: _ArrayLike,
        a: _ArrayLike,
        foot_forces: Optional[_ArrayLike] = None,
        foot_moments: Optional[_ArrayLike] = None,
    ) -> _Array:
        """Inverse dynamics (recursive Newton-Euler): the generalized forces ``tau = M(q) a +
        h(q, v) - sum_k J_k(q)^T F_k`` (body wrench N, N.m in the body frame about its
        origin, then the 18 joint torques N.m) that produce the acceleration ``a`` at
        configuration ``q`` and velocity ``v``, with gravity, and with the optional
        ``foot_forces`` F (the ground's forces on the robot at the feet, N, world frame)
        inside the recursion. ``foot_moments`` n (N.m, world axes) adds a moment on each
        tibia about its foot point, ``- sum_k J_wk^T n_k`` (``J_wk`` the tibia's
        angular-velocity Jacobian): for a force applied at a contact point ``c`` off the
        foot point ``p``, ``n = (c - p) x F``.

        Shapes: q (25,), v (24,), a (24,), foot_forces and foot_moments (6, 3) -> (24,);
        q (N, 25), v (N, 24), a (N, 24), foot_forces and foot_moments (N, 6, 3) -> (N, 24).
        """

    def mass_matrix(self, q: _ArrayLike) -> _Array:
        """The joint-space mass matrix ``M(q)`` (composite rigid bodies), symmetric positive
        definite, kg and kg.m^2; the body rows and columns in the body frame, linear then
        angular.

        Shapes: q (25,) -> (24, 24); q (N, 25) -> (N, 24, 24).
        """

    def nonlinear_effects(self, q: _ArrayLike, v: _ArrayLike) -> _Array:
        """The nonlinear effects ``h(q, v)``: Coriolis, centrifugal and gravity forces, the
        inverse dynamics at zero acceleration (layout of ``tau``, N and N.m).

        Shapes: q (25,), v (24,) -> (24,); q (N, 25), v (N, 24) -> (N, 24).
        """

    def gravity_forces(self, q: _ArrayLike) -> _Array:
        """The generalized gravity forces ``g(q)``: the inverse dynamics at rest (layout of
        ``tau``, N and N.m).

        Shapes: q (25,) -> (24,); q (N, 25) -> (N, 24).
        """

    def forward_dynamics(
        self,
        q: _ArrayLike,
        v: _ArrayLike,
        tau: _ArrayLike,
        foot_forces: Optional[_ArrayLike] = None,
    ) -> _Array:
        """Forward dynamics: the acceleration ``a = M(q)^-1 (tau - h(q, v) + sum_k J_k(q)^T
        F_k)`` (layout of ``v``, m/s^2 and rad/s^2) under the generalized forces ``tau``
        (layout of ``rnea``'s result) and the optional ``foot_forces`` F (the ground's forces
        on the robot at the feet, N, world frame). Solved on the mass matrix's block
        structure: each leg block inverted, the base on the 6x6 Schur complement.

        Shapes: q (25,), v (24,), tau (24,), foot_forces (6, 3) -> (24,); q (N, 25),
        v (N, 24), tau (N, 24), foot_forces (N, 6, 3) -> (N, 24).
        """

    def integrate(self, q: _ArrayLike, v: _ArrayLike, dt: float) -> _Array:
        """The configuration reached from ``q`` by moving at the constant velocity ``v`` for
        ``dt`` seconds: the body follows the exponential of its body-frame twist on SE(3)
        (the quaternion stays a unit quaternion), the joints move by ``v dt``. The same as
        Pinocchio's ``integrate(model, q, v * dt)``.

        Shapes: q (25,), v (24,) -> (25,); q (N, 25), v (N, 24) -> (N, 25); ``dt`` a float
        (s, may be negative). Raises ``ValueError`` for non-finite input and a non-unit
        quaternion in ``q``.
        """

    def foot_jacobian(self, q: _ArrayLike, leg: int) -> _Array:
        """Jacobian of the world-frame velocity of the foot point of ``leg`` (1..6) with
        respect to the velocity ``v``: ``foot velocity (m/s, world) = J v``, shape (3, 24);
        the translational rows of Pinocchio's ``LOCAL_WORLD_ALIGNED`` frame Jacobian.

        Shapes: q (25,) -> (3, 24); q (N, 25) -> (N, 3, 24).
        """

    def foot_jacobians(self, q: _ArrayLike) -> _Array:
        """The foot Jacobians of all six legs (entry i is leg i + 1's, as
        ``foot_jacobian``).

        Shapes: q (25,) -> (6, 3, 24); q (N, 25) -> (N, 6, 3, 24).
        """

    def centroidal(self, q: _ArrayLike, v: _ArrayLike, a: _ArrayLike) -> _Centroidal:
        """Centroidal quantities at configuration ``q``, velocity ``v`` and acceleration
        ``a``, all in the world frame, as a dict: ``mass`` (float, kg), ``com`` (centre of
        mass, m), ``com_velocity`` (m/s), ``linear_momentum`` (kg.m/s), ``angular_momentum``
        (about the centre of mass, kg.m^2/s), ``linear_momentum_rate`` (N: the net external
        force less gravity's) and ``angular_momentum_rate`` (about the centre of mass, N.m).

        Shapes: q (25,), v (24,), a (24,) -> each array (3,); q (N, 25), v (N, 24),
        a (N, 24) -> each array (N, 3) (``mass`` stays a float).
        """

    def leg_rnea(
        self,
        leg: int,
        q: _ArrayLike,
        v: _ArrayLike,
        a: _ArrayLike,
        foot_force: Optional[_ArrayLike] = None,
    ) -> _Array:
        """Inverse dynamics of one leg with its hip fixed and the body level (the paper's
        setting, Eq. 10-11): the joint torques (N.m; coxa, femur, tibia) ``tau = M a + B [dq
        dq] + C [dq^2] + G - J^T F`` for angles ``q``, rates ``v`` and accelerations ``a``
        (rad, rad/s, rad/s^2), with the model's gravity (world axes = body axes) and
        ``foot_force`` F the ground's force on the foot (N, the leg's hip frame).

        ``leg``: 1..6. Shapes: q, v, a, foot_force (3,) -> (3,); (N, 3) -> (N, 3).
        """

    def leg_mass_matrix(self, leg: int, q: _ArrayLike) -> _Array:
        """Mass matrix of one leg with its hip fixed (the paper's ``M(Theta)`` of Eq. 10),
        kg.m^2, at angles ``q`` (rad; coxa, femur, tibia): the leg's 3x3 diagonal block of
        ``mass_matrix``.

        ``leg``: 1..6. Shapes: q (3,) -> (3, 3); q (N, 3) -> (N, 3, 3).
        """

    def leg_terms(self, leg: int, q: _ArrayLike) -> _LegTerms:
        """The terms of the paper's Eq. 10 for one leg with its hip fixed, ``tau = M ddq +
        B [dq1 dq2, dq1 dq3, dq2 dq3] + C [dq1^2, dq2^2, dq3^2] + G``, computed from the
        model by the recursion at angles ``q`` (rad), as a dict: ``mass_matrix`` M (3, 3)
        kg.m^2, ``coriolis`` B (3, 3) and ``centrifugal`` C (3, 3) kg.m^2 (N.m s^2),
        ``gravity`` G (3,) N.m.

        ``leg``: 1..6. Shapes: q (3,) -> as above; q (N, 3) -> each with a leading N.
        """

    def paper_leg_terms(
        self, leg: int, q: _ArrayLike, form: Literal["corrected", "printed"] = "corrected"
    ) -> _PaperLegTerms:
        """The paper's closed forms of ``M`` and ``G`` (Eq. 10) for one leg, under its
        simplifying assumptions (each link a rod with its centre of gravity at half its
        length on the link axis and a diagonal inertia in its DH frame), with this leg's
        lengths, masses and inertia diagonals and g = 9.81 m/s^2 (whatever this model's
        gravity), at angles ``q`` (rad; coxa, femur, tibia, in this package's convention).

        ``form``: ``"corrected"`` (default; as corrected in the errata, exact for the rods)
        or ``"printed"`` (as printed in the paper, whose m11 and m22 are wrong). Returns a
        dict: ``mass_matrix`` (3, 3) kg.m^2, ``gravity`` (3,) N.m, and the rod parameters
        ``lengths`` (3,) m, ``masses`` (3,) kg and ``inertias`` (3, 3) kg.m^2 (row j: Ixx,
        Iyy, Izz of link j about its centre, DH-frame axes).

        ``leg``: 1..6. Shapes: q (3,) -> as above; q (N, 3) -> mass_matrix (N, 3, 3) and
        gravity (N, 3) (the rod parameters do not depend on q).
        """

    def __reduce__(
        self,
    ) -> tuple[type["Dynamics"], tuple[Robot, tuple[float, float, float]]]:
        """Pickle support: rebuilt from its robot and gravity."""

    def __repr__(self) -> str: ...

@final
class Gait:
    """A periodic gait pattern: the duty factor ``beta`` (the fraction of the cycle each leg
    spends in stance, on the ground) and, per leg, the cycle phase at which it lifts off.

    Time within a cycle is the cycle phase ``phi`` in [0, 1) (``phi = t / step_time``). Leg i
    lifts off at ``phi = phase_offsets[i - 1]``, swings for ``1 - beta`` of the cycle and is
    in stance for the rest. Every gait keeps at least 3 legs in stance at every instant.

    Built-in patterns: ``Gait.tripod()`` (the paper's: legs 1, 3, 5 swing in the first half
    of the cycle, 2, 4, 6 in the second; duty factor 1/2), ``Gait.ripple()`` (2/3),
    ``Gait.wave()`` (5/6, one leg at a time) and ``Gait.tetrapod()`` (2/3, diagonal pairs);
    ``Gait(duty_factor, phase_offsets)`` is a pattern of your own. Legs are numbered 1..6 as
    in the paper (1 LF, 2 LM, 3 LR, 4 RR, 5 RM, 6 RF). Immutable, comparable with ``==``.
    """

    def __new__(cls, duty_factor: float, phase_offsets: _ArrayLike) -> "Gait":
        """A user-defined gait: ``duty_factor`` in (0, 1) and ``phase_offsets`` (6,), the
        lift-off phase of legs 1..6 (fractions of a cycle in [0, 1)).

        Raises ``ValueError`` naming ``duty_factor`` or ``phase_offsets[i]`` for values out of
        range (NaN included), and when fewer than 3 legs would be in stance at some instant
        (every duty factor below 1/2 does that).
        """

    @staticmethod
    def tripod() -> "Gait":
        """The paper's tripod: duty factor 1/2; legs 1, 3, 5 swing during the first half of
        the cycle (phase offset 0), legs 2, 4, 6 during the second (offset 1/2)."""

    @staticmethod
    def ripple() -> "Gait":
        """Ripple gait: duty factor 2/3; on each side the legs swing rear to front a third of
        a cycle apart (left: 3, 2, 1), the right side half a cycle behind the left; two legs,
        one on each side, in the air at any instant."""

    @staticmethod
    def wave() -> "Gait":
        """Wave gait: duty factor 5/6; one leg at a time, in the order 3, 2, 1 (left, rear to
        front) then 4, 5, 6 (right, rear to front), a sixth of a cycle apart."""

    @staticmethod
    def tetrapod() -> "Gait":
        """Tetrapod gait: duty factor 2/3; the diagonal pairs (3, 5), (2, 6) and (1, 4) swing
        in turn (phase offsets 0, 1/3, 2/3), so four legs are always on the ground."""

    @property
    def kind(self) -> Literal["tripod", "ripple", "wave", "tetrapod", "custom"]:
        """Which pattern this is."""

    @property
    def duty_factor(self) -> float:
        """Duty factor ``beta``: the fraction of a cycle each leg spends in stance, in
        (0, 1)."""

    @property
    def swing_fraction(self) -> float:
        """Fraction of a cycle each leg spends in swing, ``1 - duty_factor``."""

    @property
    def phase_offsets(self) -> _Array:
        """The lift-off phase of legs 1..6, shape (6,), fractions of a cycle in [0, 1)."""

    @property
    def min_legs_in_stance(self) -> int:
        """The fewest legs in stance at any instant of the cycle (at least 3)."""

    def legs_in_stance(self, phase: float) -> int:
        """The number of legs in stance at cycle phase ``phase`` (any finite float, taken
        modulo 1). Raises ``ValueError`` for a non-finite phase."""

    def leg_phase(self, leg: int, phase: float) -> tuple[_LegPhase, float]:
        """Whether leg ``leg`` (1..6) is in ``"stance"`` or ``"swing"`` at cycle phase
        ``phase`` (any finite float, taken modulo 1), and the fraction of that phase already
        done (in [0, 1]). At its lift-off instant a leg is in swing, at its touch-down instant
        in stance. Raises ``ValueError`` for a bad leg or a non-finite phase."""

    def __eq__(self, other: object, /) -> bool: ...
    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        """Pickle support: a built-in gait is rebuilt by its static method, a custom one by
        the constructor."""

    def __repr__(self) -> str: ...

@final
class GaitState:
    """The state of a walk: time, body pose, the body's twist and its blend towards the last
    command, the gait clock and what each leg is doing.

    Made by a ``GaitPlanner`` (``standing()``, ``steady_state(...)``, ``simulate(...)``),
    moved on in place by its ``set_command`` and ``advance``, and read by its ``evaluate``;
    it can be used only with that planner (or one with the same robot and parameters).
    ``copy()`` (or ``copy.copy``) makes an independent copy; ``==`` compares two states.
    Not picklable.
    """

    @property
    def time(self) -> float:
        """Time (s)."""

    @property
    def walking(self) -> bool:
        """Whether the gait clock runs (false when standing: every foot on its neutral point
        and the body still)."""

    @property
    def phase(self) -> float:
        """Cycle phase, in [0, 1) (frozen while standing)."""

    @property
    def command(self) -> tuple[float, float, float]:
        """The command last given, ``(forward, sideways, yaw_rate)`` (m/s, m/s, rad/s; body
        frame); the body's twist blends towards it."""

    @property
    def twist(self) -> tuple[float, float, float]:
        """The body's twist now, ``(forward, sideways, yaw_rate)`` (m/s, m/s, rad/s; body
        frame)."""

    @property
    def body_pose(self) -> _Array:
        """Pose of the body in the world, ``[x, y, z, roll, pitch, yaw]`` (m, rad; shape
        (6,)): level (roll = pitch = 0) at the planner's body height above the ground
        ``z = 0``; yaw in (-pi, pi]."""

    def leg_phase(self, leg: int) -> tuple[_LegPhase, float]:
        """Whether leg ``leg`` (1..6) is in ``"stance"`` or ``"swing"``, and the fraction of
        its swing done (0 in stance)."""

    def copy(self) -> "GaitState":
        """An independent copy of this state."""

    def __copy__(self) -> "GaitState": ...
    def __deepcopy__(self, memo: Any) -> "GaitState": ...
    def __eq__(self, other: object, /) -> bool: ...
    def __repr__(self) -> str: ...

class _GaitSample(TypedDict):
    """Result of ``GaitPlanner.evaluate``: one instant, the keys of a trajectory without the
    rows axis."""

    t: float
    phase: float
    walking: bool
    margin: float
    com: _Array
    body_pose: _Array
    body_twist: _Array
    body_twist_rate: _Array
    q: _Array
    dq: _Array
    ddq: _Array
    stance: _BoolArray
    swing_progress: _Array
    feet_body: _Array
    feet_body_velocity: _Array
    feet_body_acceleration: _Array
    feet_world: _Array
    feet_world_velocity: _Array
    feet_world_acceleration: _Array

class _GaitTrajectory(TypedDict):
    """Result of ``GaitPlanner.steady_trajectory`` and ``simulate``: one row per instant (keys
    and shapes in the ``GaitPlanner`` docstring)."""

    t: _Array
    phase: _Array
    walking: _BoolArray
    margin: _Array
    com: _Array
    body_pose: _Array
    body_twist: _Array
    body_twist_rate: _Array
    q: _Array
    dq: _Array
    ddq: _Array
    stance: _BoolArray
    swing_progress: _Array
    feet_body: _Array
    feet_body_velocity: _Array
    feet_body_acceleration: _Array
    feet_world: _Array
    feet_world_velocity: _Array
    feet_world_acceleration: _Array

@final
class GaitPlanner:
    """The gait planner: a robot and the parameters of a walk (the paper's Fig. 6: step
    length, step height, step time, samples; plus the gait, the support mode and how fast
    commands blend in), checked against the robot's workspace when built, then read-only.

    ``GaitPlanner()`` is the paper's experiment: the built-in PhantomX, tripod gait, step
    length 40 mm, step height 30 mm, step time 2 s, 41 samples a step time, ``"paper"``
    support. Walking commands are the body's velocity in its own frame: ``forward`` and
    ``sideways`` (m/s, x forward, y left) and ``yaw_rate`` (rad/s, counter-clockwise seen
    from above positive); the body stays level at ``body_height`` above the ground.

    * Whole trajectories in one call, computed in Rust without the GIL:
      ``steady_trajectory`` (the steady walk under a constant command, in closed form; by
      default one step time at ``samples`` rows, the paper's Fig. 12 table) and
      ``simulate`` (a walk from standing, or from a given state, under a schedule of
      commands); at most 10 million rows.
    * Stepwise: ``standing()`` or ``steady_state(...)`` make a ``GaitState``;
      ``set_command(state, ...)`` and ``advance(state, dt)`` move it on in place;
      ``evaluate(state)`` reads one instant.

    Results are dicts of float64 numpy arrays (SI units), one row per instant (``evaluate``:
    no rows axis, and ``t``, ``phase``, ``walking``, ``margin`` are Python scalars):

    * ``t`` (N,) s; ``phase`` (N,) cycle phase in [0, 1); ``walking`` (N,) bool, whether the
      gait clock runs; ``margin`` (N,) m, the static stability margin (distance of the centre
      of mass's ground projection to the nearest edge of the support polygon of the stance
      feet, positive inside); ``com`` (N, 3) m, the centre of mass, world frame.
    * ``body_pose`` (N, 6): ``[x, y, z, roll, pitch, yaw]`` of the body in the world (m,
      rad; level, so roll = pitch = 0; yaw in (-pi, pi]); ``body_twist`` (N, 3): forward
      speed, sideways speed (m/s, body frame) and yaw rate (rad/s) -- planar, 3 numbers;
      ``body_twist_rate`` (N, 3): their time derivatives (m/s^2, m/s^2, rad/s^2).
    * ``q``, ``dq``, ``ddq`` (N, 18): joint angles, rates and accelerations (rad, rad/s,
      rad/s^2; leg-major: coxa, femur, tibia of leg 1, then leg 2, ...).
    * ``stance`` (N, 6) bool, true where leg i + 1 is on the ground; ``swing_progress``
      (N, 6), the fraction of its swing done (0 in stance).
    * ``feet_body``, ``feet_body_velocity``, ``feet_body_acceleration`` (N, 6, 3): the feet
      relative to the body, body frame (m, m/s, m/s^2); ``feet_world``,
      ``feet_world_velocity``, ``feet_world_acceleration`` (N, 6, 3): in the world frame
      (the ground is z = 0).

    Frames: body x forward, y left, z up, origin at hip height; world z up, the robot
    standing at the origin at t = 0 heading along x. Legs 1..6 as in the paper. Every error
    of the planner (parameters, commands, the walk) raises ``ValueError`` with the Rust
    message, which names the parameter, the value and what is allowed.
    """

    def __new__(
        cls,
        robot: Optional[Robot] = None,
        gait: Union[_GaitName, Gait, None] = "tripod",
        step_length: float = 0.04,
        step_height: float = 0.03,
        step_time: float = 2.0,
        samples: Optional[int] = 41,
        support: _Support = "paper",
        ramp_time: Optional[float] = None,
        neutral_feet: Optional[_ArrayLike] = None,
    ) -> "GaitPlanner":
        """Checks the parameters against the robot and builds the planner.

        ``robot``: a ``Robot`` (default: the built-in PhantomX). ``gait``: ``"tripod"``
        (default), ``"ripple"``, ``"wave"``, ``"tetrapod"`` or a ``Gait``. ``step_length``
        (m): the stroke of a foot relative to the body during one stance at full speed (the
        body advances one step length per stance). ``step_height`` (m): the swing foot's apex
        above the ground. ``step_time`` (s): one gait cycle, in which every leg swings once.
        ``samples``: rows per step time of ``steady_trajectory``'s default table (first and
        last instant included; the paper's 41: every 50 ms). ``support``: ``"paper"`` (in
        stance only the coxa turns, femur and tibia held, as in the paper's Fig. 12) or
        ``"straight"`` (stance feet fixed on the ground, walking without slip).
        ``ramp_time`` (s): how long a new command takes to blend in (default: one step
        time). ``neutral_feet`` (6, 3), m, body frame: the centre of each foot's stroke, all
        at one height below the hips (default: the feet of ``Robot.standing_pose()``).

        Raises ``ValueError`` naming the parameter: ``step_time``, ``step_length``,
        ``step_height``, ``ramp_time`` not positive; ``samples`` below 2; a bad ``gait`` or
        ``support``; neutral feet off one level plane or unusable; a step length or height
        that takes a foot out of its workspace somewhere in its walking envelope (with the
        largest value that works).
        """

    @property
    def robot(self) -> Robot:
        """The robot model (a new copy at each access)."""

    @property
    def gait(self) -> Gait:
        """The gait pattern."""

    @property
    def step_length(self) -> float:
        """Step length (m): the largest stroke of a foot relative to the body during one
        stance."""

    @property
    def step_height(self) -> float:
        """Step height (m): the apex of the swing foot above the ground."""

    @property
    def step_time(self) -> float:
        """Step time (s): the duration of one gait cycle."""

    @property
    def samples(self) -> int:
        """Rows per step time of the default table (both ends included)."""

    @property
    def sample_interval(self) -> float:
        """Seconds between two rows of the default table and ``simulate``'s default step,
        ``step_time / (samples - 1)`` (0.05 s for the paper's walk)."""

    @property
    def support(self) -> _Support:
        """The support mode."""

    @property
    def ramp_time(self) -> float:
        """Time over which a new command is blended in (s)."""

    @property
    def max_forward_speed(self) -> float:
        """Largest forward speed alone (m/s): one step length per stance (0.04 m/s for the
        paper's walk)."""

    @property
    def max_yaw_rate(self) -> float:
        """Largest yaw rate turning on the spot (rad/s): the farthest neutral foot makes one
        step length per stance."""

    @property
    def body_height(self) -> float:
        """Height of the body origin above the ground (m)."""

    @property
    def envelope_radius(self) -> float:
        """Radius of each foot's walking envelope (m): a vertical cylinder about its neutral
        point, from the ground to the step height, that holds every point the foot reaches
        in steady walking with any allowed command; checked reachable when the planner is
        built (23.9 mm for the paper's walk)."""

    @property
    def swing_time(self) -> float:
        """Duration of one swing, ``(1 - duty_factor) * step_time`` (s)."""

    @property
    def stance_time(self) -> float:
        """Duration of one stance, ``duty_factor * step_time`` (s)."""

    @property
    def neutral_feet(self) -> _Array:
        """Neutral foot positions, the centres of the strokes, shape (6, 3), m, body
        frame."""

    def check_command(
        self, forward: float = 0.0, sideways: float = 0.0, yaw_rate: float = 0.0
    ) -> None:
        """Checks a walking command (``forward``, ``sideways`` in m/s, body frame;
        ``yaw_rate`` in rad/s): returns ``None`` if it is allowed, raises ``ValueError`` if a
        component is not finite or a foot would travel further than the step length during
        one stance."""

    def strokes(
        self, forward: float = 0.0, sideways: float = 0.0, yaw_rate: float = 0.0
    ) -> _Array:
        """The stroke of each foot under a command: the arc it travels relative to the body
        during one stance, shape (6,), m. A command is allowed when every stroke is at most
        the step length."""

    def steady_trajectory(
        self,
        forward: float = 0.0,
        sideways: float = 0.0,
        yaw_rate: float = 0.0,
        duration: Optional[float] = None,
        times: Optional[_ArrayLike] = None,
    ) -> _GaitTrajectory:
        """The steady walk under a constant command, in closed form (walking since forever;
        legs lift off at their phase offsets from t = 0; the body on the world origin at
        t = 0), one row per instant.

        The instants: by default one step time, ``samples`` rows from 0 to ``step_time``
        (both included; the paper's Fig. 12 table: 41 rows over 2 s); with ``duration`` (s),
        from 0 to ``duration`` every ``sample_interval`` s; with ``times`` (N,), those
        instants (s, any finite values, in any order). Computed without the GIL.

        Raises ``ValueError`` for a command that is not allowed (``check_command``), a
        negative or non-finite ``duration``, non-finite ``times``, both ``duration`` and
        ``times``, or more than 10 million rows.
        """

    def simulate(
        self,
        commands: Union[_ArrayLike, Sequence[tuple[float, float, float, float]]],
        duration: float,
        dt: Optional[float] = None,
        state: Optional[GaitState] = None,
    ) -> tuple[_GaitTrajectory, GaitState]:
        """Runs a walk under a schedule of commands and records it: returns ``(trajectory,
        state)``, with a row at the start and after every step of ``dt`` s up to
        ``duration`` s, and the ``GaitState`` at the end.

        ``commands``: rows ``(t, forward, sideways, yaw_rate)`` (s from the start, m/s, m/s,
        rad/s; shape (K, 4), times non-decreasing; ``[]`` for none); each is given to the
        walk at its time (``set_command``) and blends in over ``ramp_time``. ``dt``
        defaults to ``sample_interval``. ``state``: where to start (default:
        ``standing()``, at t = 0); it is not changed. Computed without the GIL.

        Raises ``ValueError`` before anything runs for ``dt`` not positive, ``duration``
        negative or longer than a million step times, command times out of order, commands
        that are not allowed, more than 10 million rows, or a state of another planner; and
        if a foot leaves the workspace during a command change (the message gives the time).
        """

    def standing(self) -> GaitState:
        """The robot standing at the world origin, every foot on its neutral point, at
        t = 0, gait clock stopped at phase 0."""

    def steady_state(
        self,
        forward: float = 0.0,
        sideways: float = 0.0,
        yaw_rate: float = 0.0,
        time: float = 0.0,
    ) -> GaitState:
        """The state at ``time`` (s, any finite value) of the steady walk under a constant
        command, in closed form, as ``steady_trajectory`` has it (the zero command gives the
        robot standing). Raises ``ValueError`` for a command that is not allowed or a
        non-finite time."""

    def set_command(
        self,
        state: GaitState,
        forward: float = 0.0,
        sideways: float = 0.0,
        yaw_rate: float = 0.0,
    ) -> None:
        """Gives the walk ``state`` a new command (in place; ``forward``, ``sideways`` m/s,
        body frame, ``yaw_rate`` rad/s; all zero: stop). The body's twist blends into it
        over ``ramp_time`` without jumps in position, velocity or acceleration; from
        standing, the gait clock starts and each leg lifts off at its next phase offset; the
        zero command brings the body to rest and steps every foot back to its neutral point,
        then the robot stands. Raises ``ValueError`` (leaving the state unchanged) for a
        command that is not allowed or a state of another planner."""

    def advance(self, state: GaitState, dt: float) -> None:
        """Moves the walk ``state`` on by ``dt`` s (in place): the body along its twist,
        legs lifting off and touching down at their instants in between. Raises
        ``ValueError`` (leaving the state unchanged) for ``dt`` negative, non-finite or
        longer than a million step times, or a state of another planner."""

    def evaluate(self, state: GaitState) -> _GaitSample:
        """The walk ``state`` at its time, for one instant: the keys of a trajectory
        (see the class docstring) without the rows axis; ``t``, ``phase``, ``margin`` are floats
        and ``walking`` a bool. Raises ``ValueError`` if a foot is out of reach (the message
        gives the time) or for a state of another planner."""

    def __reduce__(self) -> tuple[type["GaitPlanner"], tuple[Any, ...]]:
        """Pickle support: rebuilt from its robot and parameters."""

    def __repr__(self) -> str: ...

class _CauseDetails(TypedDict, total=False):
    """What an infeasibility cause carries (``ForceDistributor.solve``'s ``details``)."""

    count: int
    """``too_few_stance_feet``: the number of stance feet (0, 1 or 2)."""
    normal_force: float
    """``ground_cannot_pull``: the total normal force the request needs (N, <= 0)."""
    distance: float
    """``com_outside_support_polygon``: horizontal distance (m) of the needed centre of
    pressure (the CoM's ground projection when quasi-static, else the zero-moment point) from
    the support polygon."""
    min_required_mu: float
    """``friction_too_low``: a lower bound of the friction coefficient the request needs."""

class _ForceSolution(TypedDict):
    """Result of ``ForceDistributor.solve``."""

    status: _Status
    cause: Optional[_Cause]
    details: _CauseDetails
    forces: _Array
    """(6, 3), N, world frame: the ground's force on each foot (zero unless solved)."""
    torques: Optional[_Array]
    """(6, 3), N.m: ``tau_i = -J_i^T f_i`` per leg, ``None`` without Jacobians."""
    objective: float
    iterations: int
    method: _Method
    solve_time: float

class _RobotForceSolution(_ForceSolution):
    """Result of ``ForceDistributor.solve_robot``: ``solve``'s, and the request's centre of
    mass (3,), m, world, and mass (kg)."""

    com: _Array
    mass: float

class _ForceBatch(TypedDict):
    """Result of ``ForceDistributor.solve_batch``: int8 codes into ``STATUSES``, ``CAUSES``
    (-1 for none) and ``METHODS``; forces and torques (N, 6, 3)."""

    status: numpy.typing.NDArray[numpy.int8]
    cause: numpy.typing.NDArray[numpy.int8]
    method: numpy.typing.NDArray[numpy.int8]
    forces: _Array
    torques: Optional[_Array]
    objective: _Array
    iterations: numpy.typing.NDArray[numpy.int64]

@final
class ForceDistributor:
    """The foot-force distributor: the ground forces on the stance feet that supply a desired
    centroidal wrench at least cost, within friction cones, normal-force bounds and optional
    joint-torque limits (an exact closed form and an active-set method, else a conic QP on
    Clarabel, set up once and reused by every call).

    For stance feet i at ``p_i`` (world, m), centre of mass ``c`` (world, m), mass ``m``
    (kg), desired CoM acceleration ``a`` (m/s^2, world) and rate of the angular momentum about
    the CoM ``dL/dt`` (N.m, world axes), it finds ``f_i`` (N, world frame, **the ground's
    force on the foot**) minimizing ``sum w_i |f_i|^2`` (``objective="force"``) or
    ``sum |J_i^T f_i|^2 + eps |f_i|^2`` (``"torque"``) subject to ``sum f_i = m (a + g e_z)``
    (g = 9.81 m/s^2 along world -z), ``sum (p_i - c) x f_i = dL/dt``, the friction cone
    ``|(f_x, f_y)| <= mu f_z`` about world z (``friction="cone"``) or the inscribed pyramid
    ``|f_x|, |f_y| <= mu f_z / sqrt 2`` (``"pyramid"``), ``f_min <= f_z <= f_max`` and
    optionally ``|(J_i^T f_i)_k| <= L_ik``. Swing feet carry exactly zero force.

    The friction model, the problem's rows and the solver tuning are fixed at construction;
    ``mu``, ``f_min``, ``f_max``, ``torque_limit`` and ``weights`` are defaults that every
    call may override. Infeasible requests are not errors: ``status`` is ``"infeasible"``
    with a ``cause`` and zero forces. Bad input raises ``ValueError`` (the Rust message).
    """

    STATUSES: list[_Status]
    """Names of ``solve_batch``'s ``status`` codes (the code is the index)."""
    CAUSES: list[_Cause]
    """Names of ``solve_batch``'s ``cause`` codes (the code is the index; -1 for none)."""
    METHODS: list[_Method]
    """Names of ``solve_batch``'s ``method`` codes (the code is the index)."""

    def __new__(
        cls,
        friction: Literal["cone", "pyramid"] = "cone",
        objective: Literal["force", "torque"] = "force",
        mu: float = 0.5,
        f_min: float = 0.0,
        f_max: Optional[float] = None,
        torque_limit: Optional[_ArrayLike] = None,
        weights: Optional[_ArrayLike] = None,
        regularization: float = 1e-6,
        *,
        min_normal_force_rows: bool = True,
        max_normal_force_rows: Optional[bool] = None,
        torque_limit_rows: Optional[bool] = None,
        tolerance: float = 1e-8,
        max_iterations: int = 50,
        fast_path: bool = True,
        active_set: bool = True,
        equilibrate: bool = False,
        iterative_refinement: bool = False,
    ) -> "ForceDistributor":
        """Builds the distributor and its solver.

        ``friction``: ``"cone"`` (exact second-order cone) or ``"pyramid"`` (inscribed,
        ``mu / sqrt 2`` per axis). ``objective``: ``"force"`` (``sum w_i |f_i|^2``, N^2, with
        ``weights`` (6,), default 1) or ``"torque"`` (``sum |J_i^T f_i|^2 + eps |f_i|^2``,
        N^2.m^2, ``eps = regularization`` m^2; every call then needs ``jacobians``).
        ``mu``, ``f_min`` (N), ``f_max`` (N or None), ``torque_limit`` (N.m: a float, (3,)
        coxa/femur/tibia or (6, 3) per leg, e.g. ``robot.effort_limits.reshape(6, 3)``) and
        ``weights`` are the defaults of every call. ``min_normal_force_rows``,
        ``max_normal_force_rows`` and ``torque_limit_rows`` (default: whether ``f_max``,
        ``torque_limit`` is given) build the rows that calls with ``f_min > 0``, ``f_max`` or
        torque limits need. ``tolerance``, ``max_iterations``, ``fast_path``, ``active_set``,
        ``equilibrate``, ``iterative_refinement``: the Rust ``DistributorSettings``. Raises
        ``ValueError`` for unknown names and values the calls would refuse."""

    @property
    def friction(self) -> Literal["cone", "pyramid"]: ...
    @property
    def objective(self) -> Literal["force", "torque"]: ...
    @property
    def mu(self) -> float:
        """The default friction coefficient."""

    @property
    def f_min(self) -> float:
        """The default minimum normal force, N."""

    @property
    def f_max(self) -> Optional[float]:
        """The default maximum normal force, N, or None."""

    @property
    def torque_limit(self) -> Optional[_Array]:
        """The default torque limits, (6, 3), N.m, or None."""

    @property
    def weights(self) -> Optional[_Array]:
        """The default force weights, (6,), or None for ``objective="torque"``."""

    @property
    def settings(self) -> dict[str, Any]:
        """The construction settings (the Rust ``DistributorSettings`` fields)."""

    def solve(
        self,
        feet: _ArrayLike,
        stance: _ArrayLike,
        com: _ArrayLike,
        mass: float,
        jacobians: Optional[_ArrayLike] = None,
        com_acceleration: Optional[_ArrayLike] = (0.0, 0.0, 0.0),
        momentum_rate: Optional[_ArrayLike] = (0.0, 0.0, 0.0),
        mu: Optional[float] = None,
        f_min: Optional[float] = None,
        f_max: Optional[float] = None,
        torque_limit: Optional[_ArrayLike] = None,
        weights: Optional[_ArrayLike] = None,
        ground_normal: Optional[_ArrayLike] = None,
    ) -> _ForceSolution:
        """Distributes one request over its stance feet.

        ``feet`` (6, 3), m, world; ``stance`` (6,) bool (or 0/1; swing legs' entries are
        ignored, NaN included); ``com`` (3,), m, world; ``mass`` kg; ``jacobians`` (6, 3, 3),
        m/rad, the world-frame leg Jacobians (``robot.jacobians(q, "world", pose)``), needed
        for ``objective="torque"``, torque limits and the returned torques;
        ``com_acceleration`` (3,), m/s^2, world; ``momentum_rate`` (3,), N.m, the rate of the
        angular momentum about the CoM (world axes); ``mu`` ... ``weights`` override the
        constructor's.

        Returns ``status``, ``cause`` (None when solved; see ``CAUSES``), ``details`` (the
        cause's ``count``, ``normal_force`` N, ``distance`` m or ``min_required_mu``),
        ``forces`` (6, 3) N, world, the ground's force on each foot; ``torques`` (6, 3) N.m
        (coxa, femur, tibia), ``tau_i = -J_i^T f_i``: what each leg's servos must add to hold
        ``f_i``, beyond the leg's own gravity and inertia (the joint part of
        ``Dynamics.rnea`` with these foot forces minus without them), None without
        ``jacobians``; ``objective`` (N^2 or N^2.m^2), ``iterations`` (Clarabel's),
        ``method`` and ``solve_time`` (s)."""

    def solve_robot(
        self,
        robot: Robot,
        q: _ArrayLike,
        pose: _ArrayLike,
        stance: _ArrayLike,
        com_acceleration: Optional[_ArrayLike] = (0.0, 0.0, 0.0),
        momentum_rate: Optional[_ArrayLike] = (0.0, 0.0, 0.0),
        mu: Optional[float] = None,
        f_min: Optional[float] = None,
        f_max: Optional[float] = None,
        torque_limit: Optional[_ArrayLike] = None,
        weights: Optional[_ArrayLike] = None,
        ground_normal: Optional[_ArrayLike] = None,
    ) -> _RobotForceSolution:
        """``solve`` for ``robot`` at joint angles ``q`` (18,), rad, with the body at ``pose``
        = [x, y, z, roll, pitch, yaw] (m, rad): feet, world-frame Jacobians, centre of mass
        and mass from the model (the Rust ``ForceRequest::from_robot``). The result adds
        ``com`` (3,) m, world, and ``mass`` kg."""

    def solve_batch(
        self,
        feet: _ArrayLike,
        stance: _ArrayLike,
        com: _ArrayLike,
        mass: float,
        jacobians: Optional[_ArrayLike] = None,
        com_acceleration: Optional[_ArrayLike] = (0.0, 0.0, 0.0),
        momentum_rate: Optional[_ArrayLike] = (0.0, 0.0, 0.0),
        mu: Optional[float] = None,
        f_min: Optional[float] = None,
        f_max: Optional[float] = None,
        torque_limit: Optional[_ArrayLike] = None,
        weights: Optional[_ArrayLike] = None,
        ground_normal: Optional[_ArrayLike] = None,
    ) -> _ForceBatch:
        """N requests in one Rust loop without the GIL, row r as ``solve`` would give it.

        ``feet`` (N, 6, 3); ``stance`` (N, 6) or (6,); ``com`` (N, 3) or (3,); ``mass`` a
        float; ``jacobians`` (N, 6, 3, 3) or None; ``com_acceleration``, ``momentum_rate``
        (N, 3) or (3,). Returns ``status``, ``cause``, ``method`` (N,) int8 codes (names in
        ``STATUSES``, ``CAUSES`` with -1 for none, ``METHODS``), ``forces`` (N, 6, 3) N,
        ``torques`` (N, 6, 3) N.m or None, ``objective`` (N,), ``iterations`` (N,) int64.
        Bad values raise ``ValueError`` starting with ``"row r: "``."""

    def __getnewargs_ex__(self) -> tuple[tuple[()], dict[str, Any]]: ...
    def __repr__(self) -> str: ...

class _FlatTerrain(TypedDict):
    """Level ground, the plane z = 0 (the same as ``"flat"``)."""

    kind: Literal["flat"]

class _SlopeTerrain(TypedDict):
    """A plane through the origin that rises along world +x by ``angle`` (rad, in
    [-0.5, 0.5]): uphill ahead of the robot for a positive angle."""

    kind: Literal["slope"]
    angle: float

class _RoughTerrainFields(TypedDict):
    kind: Literal["rough"]
    amplitude: float
    cell: float
    size: float

class _RoughTerrain(_RoughTerrainFields, total=False):
    """A heightfield of ``size`` x ``size`` m (in [0.5, 50]) centred on the origin, grid
    spacing ``cell`` m (in [0.01, 1], at most 2000 cells a side), heights drawn uniformly in
    [-amplitude, amplitude] m (``amplitude`` in [0, 0.05]) from the int ``seed`` (in
    [0, 2**64), default 0); the cell under the start is level at 0."""

    seed: int

_Terrain = Union[Literal["flat"], _FlatTerrain, _SlopeTerrain, _RoughTerrain]

class _SimConfig(TypedDict, total=False):
    """The settings of the simulated world: the keywords of ``Simulation`` (see its
    docstring), as ``Simulation.config`` gives them."""

    time_step: float
    gravity: float
    friction: float
    restitution: float
    solver_iterations: int
    terrain: _Terrain
    compliance_slope: float
    armature: float
    stall_torque_scale: float
    articulation: _Articulation
    engine: _Engine
    contact: _ContactModel

class _PushFields(TypedDict):
    time: float
    """Walk time (s) of the first step it acts in."""
    duration: float
    """How long it acts (s)."""
    force: _ArrayLike
    """The force (3,) (N, world axes)."""

class _Push(_PushFields, total=False):
    """A push during a walk."""

    body: str
    """The URDF link it acts on (default ``"base_link"``)."""
    point: _ArrayLike
    """Where on the body (3,) (m, its frame; default its origin)."""

class _WalkConfig(_SimConfig, total=False):
    """One walk of ``rollout_batch``: the keywords of ``rollout``."""

    duration: float
    settle_time: float
    gait: Union[_GaitName, Gait, None]
    step_length: float
    step_height: float
    step_time: float
    samples: Optional[int]
    support: _Support
    ramp_time: Optional[float]
    neutral_feet: Optional[_ArrayLike]
    command: Optional[_ArrayLike]
    feedforward: bool
    feedforward_feet: _FeedforwardFeet
    cross_checks: bool
    pushes: Optional[Sequence[_Push]]
    robot: Optional[Robot]

class _Sensors(TypedDict):
    """What the sensors read after a step (``Simulation.sensors``; see its docstring)."""

    time: float
    q: _Array
    dq: _Array
    torque: _Array
    normal_force: _Array
    friction_force: _Array
    foot_position: _Array
    contact_point: _Array
    contact: _BoolArray
    base_position: _Array
    base_orientation: _Array
    base_linear_velocity: _Array
    base_angular_velocity: _Array
    com: _Array

class _WalkSummary(TypedDict):
    """The figures of merit of a walk (the Rust ``WalkSummary``)."""

    engine: _Engine
    """The engine that simulated the walk."""
    steps: int
    """Steps summarized."""
    duration: float
    """Walked time (s)."""
    distance: float
    """Distance the base moved in the ground plane (m)."""
    planned_distance: float
    """The planner's distance for the same time (m)."""
    weight: float
    """The robot's weight (N)."""
    matched_fraction: float
    """Fraction of the steps where the feet on the ground are exactly the legs the gait has
    in stance (the rest are load transfers)."""
    stance_sum_ratio: float
    """Mean, over the matched steps, of the sum of the stance legs' normal forces over the
    weight."""
    stance_sum_within_5_percent: float
    """Fraction of the matched steps where that sum is within 5 % of the weight."""
    swing_force: float
    """Mean normal force (N) on the legs the gait has in swing, per step."""
    stance_normal_force: _Array
    """Each leg's mean normal force (N) while the gait has it in stance, (6,)."""
    peak_torque: _Array
    """The largest ``|torque|`` (N.m) of each joint, (18,), leg-major."""
    stall_torque: _Array
    """Each joint's stall torque (N.m, its URDF effort limit), (18,), leg-major."""
    energy: float
    """The servos' absolute mechanical work (J): ``sum |torque * rate| dt`` over joints and
    steps."""
    stability_margin: float
    """The least static stability margin (m) over the steps: the measured centre of mass's
    projection to the nearest edge of the support polygon of the feet in contact (negative
    outside it)."""
    slip_speed: float
    """Mean horizontal speed (m/s) of the feet in contact."""
    height_range: tuple[float, float]
    """Lowest and highest base height (m)."""
    roll_range: tuple[float, float]
    """Lowest and highest base roll (rad)."""
    pitch_range: tuple[float, float]
    """Lowest and highest base pitch (rad)."""
    distributor_normal_rms: float
    """RMS difference (N) between the distributor's and the measured normal forces of the
    stance feet, over the matched steps with a prediction (NaN without any)."""
    distributor_steps: int
    """The number of those steps."""
    measured_normal_rms: float
    """RMS (N) of the measured normal forces over the same feet and steps, for scale."""
    newton_euler_rms: float
    """RMS difference (N.m) between the Newton-Euler and the applied joint torques, over the
    steps with the check (NaN without cross-checks)."""
    applied_torque_rms: float
    """RMS (N.m) of the applied torques over the same steps."""
    pushes: list[_Push]
    """The walk's pushes (``force`` and ``point`` as arrays)."""

class _Rollout(TypedDict):
    """The result of ``rollout``: one row per step of the walk (see its docstring)."""

    time: _Array
    q: _Array
    dq: _Array
    torque: _Array
    normal_force: _Array
    friction_force: _Array
    foot_position: _Array
    contact_point: _Array
    contact: _BoolArray
    base_position: _Array
    base_orientation: _Array
    base_linear_velocity: _Array
    base_angular_velocity: _Array
    com: _Array
    target: _Array
    feedforward: _Array
    external_force: _Array
    newton_euler_torque: _Array
    predicted_force: _Array
    stance: _BoolArray
    cycle_phase: _Array
    planned_position: _Array
    summary: _WalkSummary
    weight: float
    command: tuple[float, float, float]
    start: _Sensors

class _WalkLog(TypedDict):
    """What ``read_log`` reads from a walk's log: one row per logged step (see its
    docstring)."""

    time: _Array
    q: _Array
    dq: _Array
    torque: _Array
    normal_force: _Array
    friction_force: _Array
    contact: _BoolArray
    base_position: _Array
    base_orientation: _Array
    base_linear_velocity: _Array
    base_angular_velocity: _Array
    target: _Array
    feedforward: _Array
    newton_euler_torque: _Array
    predicted_force: _Array
    stance: _BoolArray
    cycle_phase: _Array
    planned_position: _Array
    config: Optional[dict[str, Any]]
    robot: Optional[dict[str, Any]]
    summary: Optional[dict[str, Any]]
    urdf: Optional[str]
    complete: bool

class BatchObservation(TypedDict):
    """``Batch.observation()``: arrays with a leading axis of N worlds, refilled in place by
    every ``step`` and ``reset``."""

    time: _Array
    """Time (s) since the world's start or last reset, (N,)."""
    steps: numpy.typing.NDArray[numpy.int64]
    """Simulation steps since then, (N,)."""
    q: _Array
    """Joint angles (rad), with the world's noise, (N, 18)."""
    dq: _Array
    """Joint rates (rad/s), with the world's noise, (N, 18)."""
    orientation: _Array
    """Base orientation, base to world, quaternion x y z w, (N, 4)."""
    linear_velocity: _Array
    """Velocity of the base frame's origin (m/s, base frame), (N, 3)."""
    angular_velocity: _Array
    """Angular velocity of the base (rad/s, base frame), (N, 3)."""
    position: _Array
    """Position of the base frame's origin (m, world frame), (N, 3)."""
    contacts: numpy.typing.NDArray[numpy.bool_]
    """Which feet touch the ground, (N, 6)."""
    normal_forces: _Array
    """Each foot's normal force (N) over the last step, (N, 6)."""
    cycle_phase: _Array
    """The gait's cycle phase in [0, 1) at the end of the next step, (N,)."""
    command: _Array
    """The command walked: forward, sideways (m/s), yaw rate (rad/s), body frame, (N, 3)."""
    gait_targets: _Array
    """The gait's joint targets (rad) for the next step: what offsets add to, (N, 18)."""
    targets: _Array
    """The joint targets (rad) that drove the last step, after the latency, (N, 18)."""
    torque: _Array
    """The torques (N.m) the servos applied over the last step, (N, 18)."""
    energy: _Array
    """The servos' absolute mechanical work (J) over the last ``step``, (N,)."""
    failed: numpy.typing.NDArray[numpy.bool_]
    """Whether the world failed (diverged) and stopped, (N,)."""

@final
class Batch:
    """N simulated walks stepped together on every core, without the GIL.

    ``worlds`` is a number of worlds alike or a list of dicts, one per world, each overriding
    ``settings`` for its world: ``rollout``'s keywords (``feedforward`` and ``cross_checks``
    off; ``duration`` unused) and ``robot``, ``payload_mass`` (kg), ``payload_com`` ((3,), m,
    body frame), ``latency`` (simulation steps, [0, 1000]), ``angle_noise`` (rad, [0, 1]),
    ``rate_noise`` (rad/s, [0, 10]), ``seed`` (int), ``initial_state`` (``SimState``). Each
    world starts settled on its feet. Actions are (N, 18) rad: offsets from the gait's targets
    (``action="offsets"``) or the targets (``"absolute"``), clamped to the joints' limits,
    delayed by the latency, held for ``substeps`` simulation steps."""

    def __init__(
        self,
        worlds: Union[int, Sequence[dict[str, Any]], None] = None,
        robot: Optional[Robot] = None,
        *,
        action: Literal["offsets", "absolute"] = "offsets",
        substeps: int = 1,
        threads: Optional[int] = None,
        **settings: Any,
    ) -> None: ...
    def step(self, actions: _ArrayLike, mask: Optional[Sequence[bool]] = None) -> BatchObservation:
        """Steps every world that has not failed (and is set in ``mask``) ``substeps``
        simulation steps with its row of ``actions`` (N, 18), without the GIL; returns the
        observation dict, refilled in place."""
    def reset(
        self,
        mask: Optional[Sequence[bool]] = None,
        seed: Union[int, Sequence[Optional[int]], None] = None,
    ) -> BatchObservation:
        """Puts the worlds of ``mask`` (default all) back at their start; ``seed`` reseeds
        their noise (an int: world i gets ``seed + i``)."""
    def observation(self) -> BatchObservation:
        """The observation dict, refilled in place by every ``step`` and ``reset``."""
    def errors(self) -> list[Optional[str]]:
        """The error that stopped each world, or ``None``."""
    def state(self, i: int) -> "SimState":
        """The whole state of world ``i`` now."""
    @property
    def joint_limits(self) -> tuple[_Array, _Array]:
        """Lower and upper joint limits (rad) of each world's robot, each (N, 18)."""
    @property
    def stall_torques(self) -> _Array:
        """Each joint's stall torque (N.m) in each world, (N, 18)."""
    @property
    def time_steps(self) -> _Array:
        """Each world's simulation time step (s), (N,)."""
    @property
    def action(self) -> Literal["offsets", "absolute"]:
        """How actions are read."""
    @property
    def substeps(self) -> int:
        """Simulation steps per ``step``."""
    def __len__(self) -> int: ...

@final
class Simulation:
    """The simulated robot and its world (Rapier, the Rust ``hexapod_sim::Simulation``): the
    robot from its URDF as one reduced-coordinate multibody (a free base and the 18 revolute
    joints), an AX-12 position servo on each joint, and the ground.

    ``Simulation(robot=None, **config)`` builds the world with ``robot`` (default: the
    built-in PhantomX) in its standing pose, level above the origin facing +x, its feet just
    clear of the ground, at rest, at t = 0. The settings are keyword arguments (``rollout``
    takes the same ones):

    * ``time_step`` (s, in [1e-4, 1e-2]; default 1e-3), ``gravity`` (m/s^2 along world -z,
      in [0, 100]; 9.81), ``friction`` (Coulomb coefficient of foot and ground, in [0, 10];
      0.8), ``restitution`` (in [0, 1]; 0), ``solver_iterations`` (contact-solver iterations
      per step, an int in [1, 50]; 2).
    * ``terrain``: ``"flat"`` (default: the plane z = 0); ``{"kind": "slope", "angle": a}``,
      a plane through the origin rising along world +x by ``a`` rad (in [-0.5, 0.5]); or
      ``{"kind": "rough", "amplitude": a, "cell": c, "size": s, "seed": n}``, a heightfield
      of ``s`` x ``s`` m (in [0.5, 50]) centred on the origin, grid spacing ``c`` m (in
      [0.01, 1]), heights uniform in [-a, a] m (``a`` in [0, 0.05]) drawn from the int
      ``seed`` (default 0), level under the start.
    * The servos: ``compliance_slope`` (rad, in [1e-6, 10]: the position error at which the
      duty saturates; default the AX-12's 32 position units, 0.1638 rad), ``stall_torque_scale``
      (in [0.1, 10]; 1: the factor on each joint's stall torque, gain and damping) and ``armature``
      (kg.m^2 added to each joint, in [0, 1]; 0).
    * ``articulation``: ``"multibody"`` (default: the whole robot one multibody, exact
      joints, every servo implicit) or ``"leg-multibodies"`` (each leg a multibody on an
      impulse hip joint held by the contact solver, its servo explicit: about twice as fast,
      the hips apart by up to ``joint_error``), for Rapier.
    * ``engine``: ``"rapier"`` (default) or ``"native"``: the workspace's own engine on its
      dynamics (reduced coordinates, soft contacts with exact friction cones solved by
      Newton's method), several times faster, with the same sensors (README, "Engines"). It
      takes ``restitution`` 0 only and ignores ``solver_iterations`` and ``articulation``.
    * ``contact``: the native engine's contact model, a dict of some of ``time_constant`` (s,
      in [1e-4, 1]; 0.001), ``damping_ratio`` (in [0.1, 10]; 1), ``friction_regularization``
      (in [1e-8, 1]; 1e-5), ``margin`` (m, in [0, 0.01]; 5e-4), ``tolerance`` (in [1e-14,
      1e-2]; 1e-8) and ``max_iterations`` (an int in [1, 1000]; 50); the Rust
      ``ContactModel`` says what each does and why its default.

    ``step(targets)`` advances one time step with the servos driving towards the joint
    targets, ``hold(targets, duration)`` many (without the GIL), ``sensors()`` reads the
    state after the last step. Joint vectors are (18,) leg-major (rad, N.m); the world frame
    is z up. ``state()``, ``set_state(s)`` and ``reset_to(q, v)`` take and put the whole
    state, ``apply_wrench`` pushes a body; ``copy.deepcopy`` continues bit-identically, and
    so does an unpickled simulation, on either engine (its warm start pickles with it). Bad
    settings, targets outside the joint limits, NaN and a simulation that diverges raise
    ``ValueError`` with the Rust message (``ConfigError``, ``JointLimitError``,
    ``DivergenceError``), an unknown keyword ``TypeError``. While ``hold`` runs, a call from
    another thread raises ``RuntimeError`` (already borrowed).
    """

    def __new__(
        cls,
        robot: Optional[Robot] = None,
        *,
        time_step: float = 1e-3,
        gravity: float = 9.81,
        friction: float = 0.8,
        restitution: float = 0.0,
        solver_iterations: int = 2,
        terrain: _Terrain = "flat",
        compliance_slope: float = 0.16378456323700455,
        armature: float = 0.0,
        stall_torque_scale: float = 1.0,
        articulation: _Articulation = "multibody",
        engine: _Engine = "rapier",
        contact: Optional[_ContactModel] = None,
    ) -> "Simulation":
        """Builds the world (see the class docstring for the keywords). Raises
        ``ValueError`` naming the first setting out of its range, or for a robot whose
        geometry cannot be simulated (mesh collision shapes, a foot without its sphere);
        ``TypeError`` for an unknown keyword or a value of the wrong type."""

    def step(self, targets: _ArrayLike, feedforward: Optional[_ArrayLike] = None) -> None:
        """Advances one time step (``time_step`` s) with the servos driving towards
        ``targets`` (18,) (rad, leg-major; within the joints' URDF limits), adding
        ``feedforward`` (18,) torques (N.m) to their duty if given. Afterwards ``sensors()``
        holds the state at the end of the step.

        Raises ``ValueError`` for a wrong shape, a target outside its joint's limits or NaN,
        a non-finite feed-forward torque (before stepping), and if the simulation diverged (a
        state that is not finite, the base more than 100 m from the origin or faster than
        20 m/s; after the step)."""

    def step_torques(self, torques: _ArrayLike) -> None:
        """Advances one time step with each servo's motor commanded to a torque (18,) (N.m,
        leg-major) instead of a position: its duty is ``torque / 1.5 N.m``, clamped to full
        duty, so each joint receives that torque less the motor's back-EMF damping, which
        ``sensors()["torque"]`` reports.

        Raises ``ValueError`` for a wrong shape or a non-finite torque (before stepping) and
        if the simulation diverged (after the step)."""

    def reset(self) -> None:
        """Puts the world back as it was built: the robot standing at rest above the origin,
        time 0."""

    def hold(self, targets: _ArrayLike, duration: float) -> None:
        """Runs ``duration`` s (rounded to whole steps) holding ``targets`` (18,) (rad),
        without feed-forward and without the GIL.

        Raises ``ValueError`` as ``step`` does (at the step where it happens), and for a
        negative or non-finite ``duration`` or one of more than a million steps."""

    def sensors(self) -> _Sensors:
        """What the sensors read after the last step (at rest before the first), as a dict:

        * ``time`` (``float``, s); ``q``, ``dq`` (18,): joint angles and rates (rad, rad/s);
          ``torque`` (18,): the torque each servo applied over the step (N.m).
        * Per foot, world frame: ``normal_force``, ``friction_force`` (6, 3): the normal and
          friction parts of the ground's force on the foot over the step (N);
          ``foot_position`` (6, 3): the centre of the foot sphere (m); ``contact_point``
          (6, 3): where the ground force acts (m; the foot centre when not in contact);
          ``contact`` (6,) bool: whether the foot touched the ground.
        * ``base_position`` (3,) m and ``base_orientation`` (4,), the quaternion (x, y, z, w)
          of the base (base to world); ``base_linear_velocity`` (3,) m/s (of the base
          frame's origin) and ``base_angular_velocity`` (3,) rad/s, world frame; ``com``
          (3,) m, the robot's centre of mass."""

    @property
    def time(self) -> float:
        """Simulated time (s)."""

    @property
    def steps(self) -> int:
        """Steps done."""

    @property
    def joint_error(self) -> float:
        """The largest gap between the two sides of a joint (m): 0 with
        ``articulation="multibody"``, the constraint solver's error at the impulse hips with
        ``"leg-multibodies"``."""

    @property
    def config(self) -> _SimConfig:
        """The settings the world was built with, as the keywords of the constructor (a new
        dict: ``Simulation(robot, **sim.config)`` builds the same world)."""

    @property
    def robot(self) -> Robot:
        """The robot simulated (a new copy at each access)."""

    def state(self) -> "SimState":
        """The whole state now (time, ``q`` (25,), ``v`` (24,), the sensors; kept inside, the
        wrenches acting and the engine's warm start); the world goes on unchanged."""

    def set_state(self, state: "SimState") -> None:
        """Puts the world in ``state``: one from ``state()`` (or unpickled from one) in a
        simulation of the same robot and settings continues bit-identically; an edited one,
        or one from another robot, settings or engine, starts cold from its ``q`` and ``v`` at
        its time. ``ValueError`` for a bad state."""

    def reset_to(self, q: _ArrayLike, v: Optional[_ArrayLike] = None) -> None:
        """Starts over at time 0 from ``q`` (25,) moving with ``v`` (24,) (hexapod-dyn's layout;
        default at rest). ``ValueError`` for numbers that are not finite or a quaternion that
        is not unit within 1e-6."""

    def apply_wrench(
        self,
        force: _ArrayLike,
        torque: Optional[_ArrayLike] = None,
        point: Optional[_ArrayLike] = None,
        *,
        duration: float,
        body: str = "base_link",
        frame: Literal["world", "body"] = "world",
    ) -> None:
        """Applies ``force`` (3,) (N) and ``torque`` (3,) (N.m) to ``body`` at ``point`` (3,) (m,
        body frame) for ``duration`` s from the next step on, in ``frame``'s axes."""

    @property
    def external_force(self) -> _Array:
        """The sum of the external forces acting in the next step (3,) (N, world axes)."""

    def apply_fault(
        self,
        leg: int,
        joint: Literal["coxa", "femur", "tibia", "all"],
        kind: Literal["limp", "stuck", "weak", "lost"],
        *,
        fraction: Optional[float] = None,
    ) -> None:
        """Makes a fault happen now, from the next step on: ``joint`` of ``leg`` (1-6) goes
        limp (no torque), stuck (locked at its angle), weak (``fraction`` in (0, 1) of its stall
        torque kept), or, with ``joint="all"``, the leg is lost (out of the contact and the
        load). Raises ``ValueError`` naming what is wrong."""

    @property
    def health(self) -> dict[str, Any]:
        """The faults in effect: ``joints`` (18 str: ``"working"``, ``"limp"``, ``"stuck"``,
        ``"weak"``), ``stuck_angle`` (18,) (rad, NaN where not stuck), ``strength`` (18,)
        (fraction of stall torque kept) and ``lost`` (6,) bool."""

    def __copy__(self) -> "Simulation": ...
    def __deepcopy__(self, memo: Any) -> "Simulation": ...
    def __reduce__(self) -> Any: ...
    def __repr__(self) -> str: ...

@final
class SimState:
    """Everything a simulation is at one instant (see ``Simulation.state``); it pickles."""

    def __init__(self, q: _ArrayLike, v: Optional[_ArrayLike] = None, time: float = 0.0) -> None:
        """A state at ``time`` s in ``q`` (25,) with ``v`` (24,), no wrenches: ``set_state``
        of it starts cold there."""

    @property
    def time(self) -> float:
        """Simulated time (s)."""

    @property
    def q(self) -> _Array:
        """Configuration (25,): base position (m), quaternion x y z w, joint angles (rad)."""

    @property
    def v(self) -> _Array:
        """Velocity (24,): the base's linear and angular velocity in the base frame, joint
        rates."""

    @property
    def sensors(self) -> _Sensors:
        """What the sensors read in this state."""

    def to_bytes(self) -> bytes:
        """The state as bytes (MessagePack; exact, the engine's warm start included): what
        ``pickle`` stores."""

    @staticmethod
    def from_bytes(data: bytes) -> "SimState":
        """The state of ``to_bytes``' bytes. ``ValueError`` for bytes that are not one."""

    def to_json(self) -> str:
        """The state as JSON text (floats exact; the warm start included, Rapier's world as a
        list of bytes)."""

    @staticmethod
    def from_json(text: str) -> "SimState":
        """The state of ``to_json``'s text. ``ValueError`` for text that is not one."""

    def __reduce__(self) -> Any: ...
    def __repr__(self) -> str: ...

def sensors_to_state(sensors: _Sensors) -> tuple[_Array, _Array]:
    """The configuration ``q`` (25,) and velocity ``v`` (24,) of a sensor reading in
    hexapod-dyn's layout (the base's velocities turned into the base frame), as
    ``Dynamics.rnea`` and ``Simulation.reset_to`` take them."""

def rpy_to_quaternion(roll: float, pitch: float, yaw: float) -> _Array:
    """The unit quaternion (4,) (x, y, z, w) of ROS roll, pitch, yaw (rad)."""

def quaternion_to_rpy(q: _ArrayLike) -> tuple[float, float, float]:
    """ROS roll, pitch, yaw (rad) of the quaternion ``q`` (4,) (x, y, z, w)."""

def rollout(
    robot: Optional[Robot] = None,
    *,
    config: Optional[str] = None,
    controller: Optional[Callable[[dict[str, Any]], Any]] = None,
    control_rate: Optional[float] = None,
    duration: float = 10.0,
    settle_time: float = 0.5,
    gait: Union[_GaitName, Gait, None] = "tripod",
    step_length: float = 0.04,
    step_height: float = 0.03,
    step_time: float = 2.0,
    samples: Optional[int] = 41,
    support: _Support = "paper",
    ramp_time: Optional[float] = None,
    neutral_feet: Optional[_ArrayLike] = None,
    command: Optional[_ArrayLike] = None,
    feedforward: bool = True,
    feedforward_feet: _FeedforwardFeet = "down",
    cross_checks: bool = True,
    pushes: Optional[Sequence[_Push]] = None,
    faults: Optional[Sequence[Union[str, dict[str, Any]]]] = None,
    recovery: Optional[dict[str, Any]] = None,
    time_step: float = 1e-3,
    gravity: float = 9.81,
    friction: float = 0.8,
    restitution: float = 0.0,
    solver_iterations: int = 2,
    terrain: _Terrain = "flat",
    compliance_slope: float = 0.16378456323700455,
    armature: float = 0.0,
    stall_torque_scale: float = 1.0,
    articulation: _Articulation = "multibody",
    engine: _Engine = "rapier",
    contact: Optional[_ContactModel] = None,
) -> _Rollout:
    """Runs a walk of the gait engine in the simulation and records it: builds the world
    (the keywords of ``Simulation``), settles the robot standing for ``settle_time`` s, then
    walks for ``duration`` s, the planner's joint targets given to the servos at every step.
    Computed in Rust without the GIL.

    ``robot``: a ``Robot`` (default: the built-in PhantomX). The walk: ``duration`` (s,
    default 10), ``settle_time`` (s, default 0.5), ``command`` (``(forward, sideways,
    yaw_rate)``, m/s, m/s, rad/s, body frame, given at the start and blended in over the
    ramp time; default ``None``: straight ahead at the planner's largest forward speed),
    ``feedforward`` (default ``True``: add the Newton-Euler torques of the planned motion,
    with the distributor's forces, to the servos' duty), ``feedforward_feet`` (the feet
    those forces are planned for: ``"down"``, the default, the feet on the ground; or
    ``"down-in-stance"``, those of them the gait has in stance, which unloads a lifting foot
    at once), ``cross_checks`` (default ``True``:
    the force distributor's prediction and the Newton-Euler torques every step). The gait:
    ``gait``, ``step_length``, ``step_height``, ``step_time``, ``samples``, ``support``,
    ``ramp_time``, ``neutral_feet`` as ``GaitPlanner`` takes them (default: the paper's
    walk, fitted to another robot's size: ``step_length``, ``step_height``, ``step_time`` and
    ``support`` not given are scaled to its legs' reach, as ``walk inspect`` prints them; the
    signature's are the PhantomX's). ``pushes``: a list of dicts of ``time``, ``duration`` (s), ``force`` (3,) (N,
    world axes), and optionally ``body`` and ``point`` (3,) (m, body frame).

    ``controller``: a callable driving the servos instead of the walk's own controller,
    called every ``1 / control_rate`` s (default every step) with the GIL taken for the call
    only; it gets the sensors dict with ``time`` (walk time), ``gait_targets``,
    ``gait_feedforward`` (the walk's own command), ``stance`` and ``cycle_phase`` (reused
    from call to call: copy what you keep), and returns (18,) targets, a dict of
    ``targets`` (and ``feedforward``) or of ``torques``, or ``None`` for the walk's own
    command.

    ``config``: instead of those keywords, the settings of a walk as ``walk --config FILE``
    reads them, the TOML text of the file (``walk --print-config`` prints every key; the keys
    not given keep their defaults, the paper's walk; ``[output]`` is checked, not used): the
    same walk as ``walk`` runs and logs. No other keyword may be given with it. Its ``urdf``,
    if set, is the robot (a path from the current directory, as for ``walk``) and ``robot``
    must be ``None``; without it, the robot is ``robot``. The settings the TOML has no key
    for are the paper walk's: ``gravity``, ``compliance_slope``, ``armature`` and
    ``neutral_feet`` their defaults (``[gait] ramp_time`` defaults to ``step_time``, as
    the keyword does).

    Returns a dict of arrays with one row per step of the walk (N steps, ``time`` from the
    start of the walk, the end of each step): the keys of ``Simulation.sensors()`` with a
    rows axis; ``target``, ``feedforward`` (N, 18): the joint targets (rad) and feed-forward
    torques (N.m; zero without feed-forward); ``external_force`` (N, 3): the pushes' force
    (N, world axes); ``newton_euler_torque`` (N, 18): the joint
    torques of the measured motion with the measured foot forces (N.m; NaN rows without
    cross-checks); ``predicted_force`` (N, 6, 3): the distributor's quasi-static ground
    forces for the feet in contact at the start of the step (N, world frame; NaN where it
    has none); ``stance`` (N, 6) bool: the legs the gait has in stance; ``cycle_phase``
    (N,); ``planned_position`` (N, 3): the planned body position (m, world frame; its ground
    is the start height, so compare x and y). Besides: ``summary``, the walk's figures of
    merit (a dict of ``int``, ``float``, ``(low, high)`` tuples and arrays), ``weight`` (N),
    ``command`` (the command walked), ``start`` (the sensors at the end of the settling,
    at time 0: the walk's times count from there).

    Raises ``ValueError`` with the Rust message for a bad setting (durations negative or
    not finite, the world's ranges, the planner's parameters, a command it does not allow),
    for more than a million steps, and if the simulation diverges; for a ``config`` that does
    not parse (its message after ``"config: "``: TOML syntax, an unknown key, a value of the
    wrong type or an unknown choice, a URDF that cannot be loaded), and for ``config`` given
    with other keywords, or with ``robot`` when it sets ``urdf``; ``TypeError`` for an unknown
    keyword, and for a ``config`` that is not a ``str``.
    """

def rollout_batch(
    configs: Sequence[_WalkConfig],
    robot: Optional[Robot] = None,
    *,
    keep: Literal["all", "summary"] = "all",
    errors: Literal["raise", "return"] = "raise",
) -> list[Any]:
    """Runs many walks on the available cores (the Rust ``rollout_batch``, one thread per
    core, without the GIL): ``configs`` is a list of dicts of ``rollout``'s keyword
    arguments, one per walk, on ``robot`` (default: the built-in PhantomX) or the ``Robot``
    under its own ``"robot"`` key. Returns the list of their ``rollout`` dicts, in order, or
    with ``keep="summary"`` their ``summary`` dicts only; with ``errors="return"`` a failing
    config's item is its exception (not raised).

    Raises the error of the first failing config, its message prefixed by ``"configs[i]:
    "``: an unknown keyword, a value of the wrong type or form (an unknown terrain, gait or
    support...) or more than a million steps before anything runs, an error of the rollout
    (``ValueError``) after all have run; ``ValueError`` for more than a million steps in
    all.
    """

def rollout_sequence(
    robot: Optional[Robot] = None,
    *,
    targets: Optional[_ArrayLike] = None,
    feedforward: Optional[_ArrayLike] = None,
    torques: Optional[_ArrayLike] = None,
    initial_state: Union["SimState", Sequence["SimState"], None] = None,
    time_step: float = 1e-3,
    gravity: float = 9.81,
    friction: float = 0.8,
    restitution: float = 0.0,
    solver_iterations: int = 2,
    terrain: _Terrain = "flat",
    compliance_slope: float = 0.16378456323700455,
    armature: float = 0.0,
    stall_torque_scale: float = 1.0,
    articulation: _Articulation = "multibody",
    engine: _Engine = "rapier",
    contact: Optional[_ContactModel] = None,
) -> dict[str, _Array]:
    """Runs open-loop sequences natively without the GIL (as ``mujoco.rollout``): ``targets``
    (N, 18) (rad, with ``feedforward`` (N, 18) N.m) or ``torques`` (N, 18) (N.m), one row per
    step, from ``initial_state`` (default the world as built); a leading axis B on the
    sequences and/or a list of B states runs B rollouts on all cores. Returns the sensors
    after each step with a rows axis (N, ...) or (B, N, ...); equals stepping the same
    commands one by one. ``ValueError`` for wrong shapes or a failing step."""

def read_log(path: Union[str, os.PathLike[str]]) -> _WalkLog:
    """Reads the MCAP log that ``walk`` writes (``walk.mcap``, or the ``walk.mcap.partial``
    a killed run leaves) with the Rust ``mcap`` crate, without the GIL. The file is read from
    its start, not through its summary section, so a ``.partial`` file gives what its
    complete chunks hold.

    ``path``: ``str`` or ``os.PathLike``. Returns a dict of arrays with one row per logged
    step (N, at the log's ``output.log_rate``; float64 arrays holding the log's float32
    values exactly, in the layout of ``rollout``'s keys):

    * ``time`` (N,): the log time of the ``/joint_states`` messages (s from the start of the
      walk, the end of each step); ``q``, ``dq``, ``torque``, ``target``, ``feedforward``
      (N, 18) from ``/joint_states`` (rad, rad/s, N.m, rad, N.m); ``newton_euler_torque``
      (N, 18) from ``/newton_euler`` (N.m; NaN rows at steps without the check).
    * ``normal_force``, ``friction_force`` (N, 6, 3) (N, world frame) and ``contact``
      (N, 6) bool from ``/foot_forces``; ``predicted_force`` (N, 6, 3) from
      ``/distributor`` (N; NaN rows where it is not ``available``).
    * ``base_position`` (N, 3) (m) and ``base_orientation`` (N, 4) (quaternion x, y, z, w)
      from ``/base``; ``base_linear_velocity``, ``base_angular_velocity`` (N, 3) (m/s,
      rad/s, world frame) from ``/base_twist``.
    * ``cycle_phase`` (N,), ``stance`` (N, 6) bool and ``planned_position`` (N, 3) (m) from
      ``/gait``.
    * ``config``, ``robot``, ``summary``: the metadata records, parsed from their JSON
      (``None`` when missing: a ``.partial`` file has no ``summary``); ``urdf``: the URDF
      attachment (``str``, ``None`` when missing); ``complete``: whether the file ends as a
      finished log does (``False`` for one cut off).

    A row is a step at which every topic logged at every step has its message (in a cut-off
    file, the last steps may lack some). Raises ``ValueError`` with a message naming the
    file when it cannot be opened or read, is not an MCAP file, has no ``/joint_states``
    topic, or holds a record or message that does not parse (a chunk whose CRC does not
    match, a message that does not decode or lacks a field).
    """

class LogWriter:
    """Writes the MCAP log ``walk`` writes (the same topics, schemas, layout and reader)
    from a simulation stepped in Python, so that a controller of one's own gives a log that
    opens in Foxglove and Rerun as ``walk``'s does::

        with hexapod.LogWriter("mine.mcap") as log:
            sim = hexapod.Simulation()
            log.record(sim)                      # the start: /tf and /scene at its time
            for _ in range(2000):
                sim.step(targets)
                log.record(sim, targets=targets)  # after each step

    ``path`` is written as ``<path>.partial`` and renamed when the writer is closed (by
    ``close``, the ``with`` block, or when it is garbage-collected). ``robot``: the robot
    simulated (the built-in PhantomX by default). ``time_step`` (s): the simulation's.
    ``log_rate`` and ``scene_rate`` (Hz): how often the numeric topics and ``/tf`` with
    ``/scene`` are recorded, in the simulation's steps. ``config``: a dict of JSON values
    kept as the ``config`` metadata record, with ``output`` (the rates) and ``sim``
    (``time_step``) added (replacing any of its own). ``ValueError`` for rates or a time step
    that are not positive, a path that cannot be written, or a ``config`` with NaN or
    infinity; ``TypeError`` for a ``config`` that is not JSON."""

    def __init__(
        self,
        path: Union[str, os.PathLike[str]],
        robot: Optional[Robot] = None,
        *,
        time_step: float = 0.001,
        log_rate: float = 250.0,
        scene_rate: float = 50.0,
        config: Optional[dict[str, Any]] = None,
    ) -> None: ...
    def record(
        self,
        sim: Simulation,
        targets: Optional[_ArrayLike] = None,
        feedforward: Optional[_ArrayLike] = None,
        *,
        stance: Optional[Sequence[bool]] = None,
        cycle_phase: float = 0.0,
        planned_position: Optional[_ArrayLike] = None,
        predicted_forces: Optional[_ArrayLike] = None,
    ) -> None:
        """Records the simulation's state after a step: the topics due at its step by the
        rates (counted in the simulation's steps from the first record, so that recording only
        some steps keeps the rates). The first call records the state the log starts from
        (``/tf`` and ``/scene`` at the simulation's time). Defaults for what the simulation
        does not know: ``targets`` the joint angles, ``feedforward`` zeros, ``stance`` (6,)
        bools, the feet in contact, ``cycle_phase`` 0, ``planned_position`` the base's,
        ``predicted_forces`` none (``/distributor`` not ``available``). ``ValueError`` for a
        simulation of another robot or time step than the writer's, one that has not stepped
        since the last record (or was set back), wrong shapes or values, or a closed
        writer."""
    def close(self, summary: Optional[dict[str, Any]] = None) -> Optional[pathlib.Path]:
        """Finishes the log (``summary``, by default the simulation steps it covers, as its
        ``summary`` record) and renames it into place; its path, or ``None`` if already closed."""
    def __enter__(self) -> "LogWriter": ...
    def __exit__(self, *exc: Any) -> bool: ...
