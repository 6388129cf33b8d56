"""Kinematics and dynamics of the PhantomX AX-12 hexapod (Rust hexapod-kin and hexapod-dyn),
with numpy arrays.

SI units (m, rad, kg, s) and float64 arrays throughout. Legs are numbered 1..6 as in the
paper: 1 LF, 2 LM, 3 LR, 4 RR, 5 RM, 6 RF. Joint vectors hold 18 angles leg-major (leg 1
coxa, femur, tibia, then leg 2, ...). Frames (ROS REP 103, z up): ``"hip"`` (a leg's hip
frame), ``"body"`` (x forward, y left) and ``"world"`` (with the body at ``pose = [x, y, z,
roll, pitch, yaw]``, R = Rz(yaw) Ry(pitch) Rx(roll)). ``Robot`` holds the kinematics,
``Dynamics`` the Newton-Euler dynamics built from a ``Robot``.
"""

import os
from typing import Callable, Literal, Optional, TypedDict, Union, final

import numpy
import numpy.typing

__all__ = [
    "NUM_JOINTS",
    "NUM_LEGS",
    "SINGULARITY_TOLERANCE",
    "Dynamics",
    "Robot",
    "__version__",
]

_Array = numpy.typing.NDArray[numpy.float64]
_ArrayLike = numpy.typing.ArrayLike
_Frame = Literal["hip", "body", "world"]

__version__: str
NUM_LEGS: int
"""Number of legs (6)."""
NUM_JOINTS: int
"""Number of actuated joints (18)."""
SINGULARITY_TOLERANCE: float
"""Normalized Jacobian determinant below which ``leg_joint_rates`` reports a singularity."""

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
    def from_urdf(path: Union[str, os.PathLike[str]]) -> "Robot":
        """Loads and validates a URDF file. Raises ``ValueError`` (with the loader's message)
        when the file cannot be read or is not a valid hexapod description."""

    @staticmethod
    def from_urdf_string(text: str) -> "Robot":
        """Parses and validates a URDF document given as text. Raises ``ValueError`` (with the
        loader's message) when the text is not a valid hexapod description."""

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
        self, feet: _ArrayLike, frame: _Frame = "body", pose: Optional[_ArrayLike] = None
    ) -> _Array:
        """Inverse kinematics of the whole robot: the 18 joint angles (rad, leg-major) that put
        the six feet at ``feet`` (m), on the knee-up branch of the real robot.

        Shapes: feet (6, 3) -> (18,); feet (N, 6, 3) -> (N, 18). Row i of ``feet`` is leg
        i + 1. ``frame``: ``"body"`` (default), ``"hip"`` (each foot in its own hip frame) or
        ``"world"`` (with ``pose``). Raises ``ValueError`` for non-finite targets, targets out
        of reach and solutions outside the joint limits; in a batch, for the first failing
        row.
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
    ) -> _Array:
        """Inverse dynamics (recursive Newton-Euler): the generalized forces ``tau = M(q) a +
        h(q, v) - sum_k J_k(q)^T F_k`` (body wrench N, N.m in the body frame about its
        origin, then the 18 joint torques N.m) that produce the acceleration ``a`` at
        configuration ``q`` and velocity ``v``, with gravity, and with the optional
        ``foot_forces`` F (the ground's forces on the robot at the feet, N, world frame)
        inside the recursion.

        Shapes: q (25,), v (24,), a (24,), foot_forces (6, 3) -> (24,); q (N, 25),
        v (N, 24), a (N, 24), foot_forces (N, 6, 3) -> (N, 24).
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
        on the robot at the feet, N, world frame). Solved by a Cholesky factorization of
        ``M``.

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
