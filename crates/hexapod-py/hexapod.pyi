"""Kinematics of the PhantomX AX-12 hexapod (Rust hexapod-kin), with numpy arrays.

SI units (m, rad, kg, s) and float64 arrays throughout. Legs are numbered 1..6 as in the
paper: 1 LF, 2 LM, 3 LR, 4 RR, 5 RM, 6 RF. Joint vectors hold 18 angles leg-major (leg 1
coxa, femur, tibia, then leg 2, ...). Frames (ROS REP 103, z up): ``"hip"`` (a leg's hip
frame), ``"body"`` (x forward, y left) and ``"world"`` (with the body at ``pose = [x, y, z,
roll, pitch, yaw]``, R = Rz(yaw) Ry(pitch) Rx(roll)).
"""

import os
from typing import Callable, Literal, Optional, Union, final

import numpy
import numpy.typing

__all__ = ["NUM_JOINTS", "NUM_LEGS", "SINGULARITY_TOLERANCE", "Robot", "__version__"]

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
