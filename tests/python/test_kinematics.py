"""Tests of the `hexapod` Python bindings: kinematics, batch forms, conversions and errors."""

import math
from pathlib import Path

import numpy as np
import pytest

import hexapod

URDF = Path(__file__).parents[2] / "assets" / "phantomx.urdf"
LEGS = range(1, 7)
FRAMES = ["hip", "body", "world"]
POSE = np.array([0.03, -0.02, 0.12, 0.07, -0.05, 0.4])


@pytest.fixture(scope="module")
def robot():
    return hexapod.Robot()


@pytest.fixture
def rng():
    return np.random.default_rng(20240601)


def frame_kwargs(frame):
    return {"frame": frame, "pose": POSE} if frame == "world" else {"frame": frame}


def random_leg_q(robot, rng, n):
    """n leg configurations (coxa, femur, tibia) within limits on the knee-up branch, with
    the foot well away from the coxa axis (so that the inverse is unique)."""
    lengths = robot.lengths[0]
    # The knee-up branch is tibia in (-pi, 0); keep 0.2 rad from its ends and within limits.
    tibia_low = max(-math.pi + 0.2, robot.lower_limits[2])
    out = np.empty((0, 3))
    while len(out) < n:
        q = np.column_stack(
            [
                rng.uniform(-1.2, 1.2, 4 * n),
                rng.uniform(-1.2, 1.2, 4 * n),
                rng.uniform(tibia_low, -0.2, 4 * n),
            ]
        )
        r = lengths[0] + lengths[1] * np.cos(q[:, 1]) + lengths[2] * np.cos(q[:, 1] + q[:, 2])
        out = np.concatenate([out, q[r > 0.01]])
    q = out[:n]
    assert np.all(q >= robot.lower_limits[:3]) and np.all(q <= robot.upper_limits[:3])
    return q


def random_q(robot, rng, n):
    """n whole-robot configurations (n, 18) as in random_leg_q."""
    return random_leg_q(robot, rng, 6 * n).reshape(n, 18)


# --- the model -------------------------------------------------------------------------------


def test_model_properties(robot):
    assert robot.name == "phantomx_ax12"
    assert robot.total_mass == pytest.approx(2.65, abs=1e-9)
    assert robot.leg_names == ["LF", "LM", "LR", "RR", "RM", "RF"]
    assert len(robot.joint_names) == 18
    assert robot.joint_names[:3] == ["leg1_coxa_joint", "leg1_femur_joint", "leg1_tibia_joint"]
    assert robot.joint_names[-1] == "leg6_tibia_joint"
    for name, shape in [
        ("hip_positions", (6, 3)),
        ("hip_yaws", (6,)),
        ("lengths", (6, 3)),
        ("lower_limits", (18,)),
        ("upper_limits", (18,)),
        ("effort_limits", (18,)),
        ("velocity_limits", (18,)),
    ]:
        value = getattr(robot, name)
        assert value.shape == shape and value.dtype == np.float64, name
    np.testing.assert_allclose(robot.lengths, np.tile([0.052, 0.082, 0.140], (6, 1)))
    np.testing.assert_allclose(robot.hip_positions[0], [0.12, 0.06, 0.0])
    np.testing.assert_allclose(robot.hip_yaws[0], math.pi / 4)
    assert np.all(robot.lower_limits < robot.upper_limits)
    assert np.all(robot.effort_limits > 0) and np.all(robot.velocity_limits > 0)
    assert "<robot" in robot.urdf
    np.testing.assert_array_equal(robot.standing_pose(), np.tile([0.0, 0.0, -math.pi / 2], 6))
    assert "phantomx_ax12" in repr(robot)


def test_properties_are_read_only(robot):
    with pytest.raises(AttributeError):
        robot.name = "other"


def test_from_urdf_matches_builtin(robot):
    for other in [hexapod.Robot.from_urdf(str(URDF)), hexapod.Robot.from_urdf(URDF),
                  hexapod.Robot.from_urdf_string(URDF.read_text())]:
        assert other.name == robot.name
        assert other.total_mass == robot.total_mass
        np.testing.assert_array_equal(other.hip_positions, robot.hip_positions)
        np.testing.assert_array_equal(other.lengths, robot.lengths)


def test_module_constants():
    assert hexapod.NUM_LEGS == 6 and hexapod.NUM_JOINTS == 18
    assert hexapod.SINGULARITY_TOLERANCE > 0
    assert isinstance(hexapod.__version__, str)


# --- inverse and forward kinematics -------------------------------------------------------------


def test_errata_check_value(robot):
    q = robot.leg_ik(1, [0.134, 0.0, -0.140])
    assert q.shape == (3,) and q.dtype == np.float64
    assert abs(q[0]) < 1e-12
    assert abs(q[1]) < 1e-12
    assert abs(q[2] + math.pi / 2) < 1e-12


def test_standing_pose_fk(robot):
    feet = robot.fk(robot.standing_pose(), "hip")
    np.testing.assert_allclose(feet, np.tile([0.134, 0.0, -0.140], (6, 1)), atol=1e-15)


@pytest.mark.parametrize("leg", LEGS)
@pytest.mark.parametrize("frame", FRAMES)
def test_leg_round_trip(robot, rng, leg, frame):
    kw = frame_kwargs(frame)
    q = random_leg_q(robot, rng, 200)
    targets = robot.leg_fk(leg, q, **kw)
    assert targets.shape == (200, 3)
    back = robot.leg_ik(leg, targets, **kw)
    np.testing.assert_allclose(back, q, rtol=0, atol=1e-9)
    np.testing.assert_allclose(robot.leg_fk(leg, back, **kw), targets, rtol=0, atol=1e-9)
    for i in range(0, 200, 37):
        single = robot.leg_ik(leg, targets[i], **kw)
        np.testing.assert_allclose(single, back[i], rtol=0, atol=1e-12)
        np.testing.assert_array_equal(robot.leg_fk(leg, q[i], **kw), targets[i])


@pytest.mark.parametrize("frame", FRAMES)
def test_robot_round_trip(robot, rng, frame):
    kw = frame_kwargs(frame)
    q = random_q(robot, rng, 100)
    feet = robot.fk(q, **kw)
    assert feet.shape == (100, 6, 3)
    back = robot.ik(feet, **kw)
    assert back.shape == (100, 18)
    np.testing.assert_allclose(back, q, rtol=0, atol=1e-9)
    np.testing.assert_allclose(robot.fk(back, **kw), feet, rtol=0, atol=1e-9)
    for i in range(0, 100, 17):
        np.testing.assert_array_equal(robot.fk(q[i], **kw), feet[i])
        np.testing.assert_allclose(robot.ik(feet[i], **kw), back[i], rtol=0, atol=1e-12)


def test_fk_frames_agree(robot, rng):
    q = random_q(robot, rng, 20)
    hip = robot.fk(q, "hip")
    body = robot.fk(q, "body")
    world = robot.fk(q, "world", POSE)
    for leg in LEGS:
        i = leg - 1
        c, s = math.cos(robot.hip_yaws[i]), math.sin(robot.hip_yaws[i])
        yaw = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
        expected = hip[:, i] @ yaw.T + robot.hip_positions[i]
        np.testing.assert_allclose(body[:, i], expected, rtol=0, atol=1e-15)
        np.testing.assert_array_equal(robot.leg_fk(leg, q[:, 3 * i : 3 * i + 3], "body"), body[:, i])
    rotation = rpy_matrix(*POSE[3:])
    np.testing.assert_allclose(world, body @ rotation.T + POSE[:3], rtol=0, atol=1e-15)


def rpy_matrix(roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = (f(a) for a in (roll, pitch, yaw) for f in (math.cos, math.sin))
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def test_ik_hip_frame(robot, rng):
    q = random_q(robot, rng, 10)
    feet = robot.fk(q, "hip")
    np.testing.assert_allclose(robot.ik(feet, "hip"), q, rtol=0, atol=1e-9)


def test_batch_shapes(robot):
    for n in [0, 1, 5]:
        q = np.tile(robot.standing_pose(), (n, 1))
        assert robot.fk(q).shape == (n, 6, 3)
        assert robot.jacobians(q).shape == (n, 6, 3, 3)
        assert robot.ik(robot.fk(q)).shape == (n, 18)
        leg_q = q[:, :3]
        assert robot.leg_fk(2, leg_q).shape == (n, 3)
        assert robot.leg_ik(2, robot.leg_fk(2, leg_q)).shape == (n, 3)
        assert robot.leg_jacobian(2, leg_q).shape == (n, 3, 3)
        assert robot.leg_joint_rates(2, leg_q, np.zeros((n, 3))).shape == (n, 3)
    assert robot.fk(robot.standing_pose()).shape == (6, 3)
    assert robot.jacobians(robot.standing_pose()).shape == (6, 3, 3)
    assert robot.leg_jacobian(1, [0.0, 0.0, -1.0]).shape == (3, 3)


def test_array_likes(robot, rng):
    q = random_q(robot, rng, 8)
    expected = robot.fk(q)
    # Lists, float32, Fortran order and non-contiguous views give the same result.
    np.testing.assert_array_equal(robot.fk(q.tolist()), expected)
    np.testing.assert_allclose(robot.fk(q.astype(np.float32)), expected, atol=1e-6)
    np.testing.assert_array_equal(robot.fk(np.asfortranarray(q)), expected)
    wide = np.zeros((8, 36))
    wide[:, ::2] = q
    assert not wide[:, ::2].flags.c_contiguous
    np.testing.assert_array_equal(robot.fk(wide[:, ::2]), expected)
    np.testing.assert_array_equal(robot.fk(q[::-1]), expected[::-1])
    np.testing.assert_array_equal(robot.fk(q.astype(">f8")), expected)
    feet = robot.fk(q)
    np.testing.assert_array_equal(robot.ik(np.asfortranarray(feet)), robot.ik(feet))
    np.testing.assert_array_equal(robot.ik(feet.transpose(1, 0, 2).copy().transpose(1, 0, 2)),
                                  robot.ik(feet))
    # Integers are converted.
    np.testing.assert_array_equal(robot.leg_fk(1, [0, 0, 0]), [0.274, 0.0, 0.0])


def test_inputs_are_not_modified(robot, rng):
    q = random_q(robot, rng, 4)
    copy = q.copy()
    robot.fk(q)
    robot.jacobians(q)
    np.testing.assert_array_equal(q, copy)


# --- Jacobians and joint rates ------------------------------------------------------------------


@pytest.mark.parametrize("leg", LEGS)
@pytest.mark.parametrize("frame", FRAMES)
def test_jacobian_finite_differences(robot, rng, leg, frame):
    kw = frame_kwargs(frame)
    h = 1e-6
    q = random_leg_q(robot, rng, 20)
    jac = robot.leg_jacobian(leg, q, **kw)
    for k in range(3):
        dq = np.zeros(3)
        dq[k] = h
        numeric = (robot.leg_fk(leg, q + dq, **kw) - robot.leg_fk(leg, q - dq, **kw)) / (2 * h)
        np.testing.assert_allclose(jac[:, :, k], numeric, rtol=0, atol=1e-7)
    np.testing.assert_array_equal(robot.leg_jacobian(leg, q[3], **kw), jac[3])


@pytest.mark.parametrize("frame", FRAMES)
def test_jacobians_match_leg_jacobian(robot, rng, frame):
    kw = frame_kwargs(frame)
    q = random_q(robot, rng, 5)
    jac = robot.jacobians(q, **kw)
    for leg in LEGS:
        i = leg - 1
        np.testing.assert_array_equal(jac[:, i], robot.leg_jacobian(leg, q[:, 3 * i : 3 * i + 3], **kw))
    np.testing.assert_array_equal(robot.jacobians(q[2], **kw), jac[2])


@pytest.mark.parametrize("leg", LEGS)
@pytest.mark.parametrize("frame", FRAMES)
def test_joint_rates_solve(robot, rng, leg, frame):
    kw = frame_kwargs(frame)
    q = random_leg_q(robot, rng, 50)
    v = rng.uniform(-0.5, 0.5, (50, 3))
    rates = robot.leg_joint_rates(leg, q, v, **kw)
    jac = robot.leg_jacobian(leg, q, **kw)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", jac, rates), v, rtol=0, atol=1e-9)
    np.testing.assert_allclose(robot.leg_joint_rates(leg, q[7], v[7], **kw), rates[7], rtol=0, atol=1e-12)


def test_joint_rates_singular(robot):
    with pytest.raises(ValueError, match="singular"):
        robot.leg_joint_rates(1, [0.0, 0.3, 0.0], [0.0, 0.0, 0.1])
    with pytest.raises(ValueError, match=r"^row 1: Jacobian of leg 1 \(LF\) is singular"):
        robot.leg_joint_rates(1, [[0.0, 0.3, -1.0], [0.0, 0.3, 0.0]], np.ones((2, 3)))


# --- body inverse kinematics --------------------------------------------------------------------


def test_body_ik_identity_pose(robot, rng):
    q = random_q(robot, rng, 10)
    feet = robot.fk(q, "body")
    identity = np.zeros(6)
    for i in range(10):
        np.testing.assert_array_equal(robot.body_ik(identity, feet[i]), robot.ik(feet[i], "body"))
    np.testing.assert_array_equal(robot.body_ik(np.zeros((10, 6)), feet), robot.ik(feet, "body"))


def test_body_ik_shifted_and_tilted(robot):
    stand = robot.standing_pose()
    feet_world = robot.fk(stand, "world", [0.0, 0.0, 0.14, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(feet_world[:, 2], 0.0, atol=1e-15)
    pose = np.array([0.015, -0.02, 0.12, 0.06, -0.08, 0.1])
    q = robot.body_ik(pose, feet_world)
    assert q.shape == (18,)
    assert np.abs(q - stand).max() > 0.01
    np.testing.assert_allclose(robot.fk(q, "world", pose), feet_world, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(q, robot.ik(feet_world, "world", pose))


def test_body_ik_batch(robot, rng):
    feet_world = robot.fk(robot.standing_pose(), "world", [0.0, 0.0, 0.14, 0.0, 0.0, 0.0])
    n = 25
    poses = np.column_stack(
        [rng.uniform(-0.02, 0.02, (n, 2)), rng.uniform(0.11, 0.15, n), rng.uniform(-0.1, 0.1, (n, 3))]
    )
    q = robot.body_ik(poses, feet_world)  # one set of feet for every pose
    assert q.shape == (n, 18)
    for i in range(n):
        np.testing.assert_array_equal(q[i], robot.body_ik(poses[i], feet_world))
        np.testing.assert_allclose(robot.fk(q[i], "world", poses[i]), feet_world, rtol=0, atol=1e-12)
    many_feet = np.broadcast_to(feet_world, (n, 6, 3))
    np.testing.assert_array_equal(robot.body_ik(poses, many_feet), q)
    np.testing.assert_array_equal(robot.body_ik(poses[3], many_feet[:4])[3], q[3])
    with pytest.raises(ValueError, match="same N"):
        robot.body_ik(poses, many_feet[:3])


# --- errors -------------------------------------------------------------------------------------


def test_unreachable_message(robot):
    # 0.5 m out along the leg: 0.448 m from the femur joint, the reach is [0.058, 0.222] m.
    expected = (
        "foot target of leg 1 (LF) is unreachable: it is 0.448000 m from the femur joint, "
        "0.226000 m outside the reachable range [0.058000, 0.222000] m"
    )
    with pytest.raises(ValueError) as info:
        robot.leg_ik(1, [0.5, 0.0, 0.0])
    assert str(info.value) == expected
    assert "unreachable" in str(info.value) and "outside the reachable range" in str(info.value)
    with pytest.raises(ValueError, match="unreachable"):
        robot.leg_ik(3, [0.06, 0.0, 0.0])  # too close to the femur joint
    with pytest.raises(ValueError, match=r"leg 2 \(LM\) is unreachable"):
        feet = robot.fk(robot.standing_pose())
        feet[1] = [0.0, 1.0, 0.0]
        robot.ik(feet)


def test_joint_limit(robot):
    # Straight behind the hip: the coxa would have to turn by pi, beyond its 150 deg.
    with pytest.raises(ValueError, match="limits") as info:
        robot.leg_ik(1, [-0.134, 0.0, -0.140])
    assert str(info.value).startswith("leg 1 (LF) coxa angle 3.141593 rad is outside its limits")


def test_non_finite(robot):
    with pytest.raises(ValueError, match="finite"):
        robot.leg_ik(1, [math.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="finite"):
        robot.ik(np.full((6, 3), math.inf))
    q = robot.standing_pose()
    q[4] = math.nan
    with pytest.raises(ValueError, match=r"joint angle of leg 2 \(LM\) femur must be finite, got NaN"):
        robot.fk(q)
    with pytest.raises(ValueError, match="finite"):
        robot.jacobians(q)
    with pytest.raises(ValueError, match=r"^row 1: .*finite"):
        robot.fk(np.stack([robot.standing_pose(), q]))
    with pytest.raises(ValueError, match=r"^row 1: .*finite"):
        robot.jacobians(np.stack([robot.standing_pose(), q]))
    with pytest.raises(ValueError, match="finite"):
        robot.leg_fk(1, [0.0, math.inf, 0.0])
    with pytest.raises(ValueError, match="finite"):
        robot.leg_jacobian(1, [0.0, math.nan, 0.0])
    with pytest.raises(ValueError, match="finite"):
        robot.leg_joint_rates(1, [0.0, 0.3, -1.0], [math.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="body pose roll must be finite"):
        robot.fk(robot.standing_pose(), "world", [0, 0, 0, math.nan, 0, 0])
    with pytest.raises(ValueError, match="finite"):
        robot.body_ik([0, 0, math.inf, 0, 0, 0], robot.fk(robot.standing_pose()))


@pytest.mark.parametrize("leg", [0, 7, -1, 10**30, 1.5, "1", None])
def test_bad_leg(robot, leg):
    with pytest.raises(ValueError, match="leg"):
        robot.leg_fk(leg, [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="leg"):
        robot.leg_ik(leg, [0.134, 0.0, -0.14])
    with pytest.raises(ValueError, match="leg"):
        robot.leg_jacobian(leg, [0.0, 0.0, -1.0])
    with pytest.raises(ValueError, match="leg"):
        robot.leg_joint_rates(leg, [0.0, 0.0, -1.0], [0.0, 0.0, 0.0])


def test_bad_leg_message(robot):
    with pytest.raises(ValueError, match=r"^invalid leg number 7: legs are numbered 1 to 6"):
        robot.leg_ik(7, [0.134, 0.0, -0.14])
    # numpy integers are accepted
    np.testing.assert_array_equal(robot.leg_fk(np.int64(2), [0, 0, 0]), robot.leg_fk(2, [0, 0, 0]))


def test_bad_frame(robot):
    q = robot.standing_pose()
    with pytest.raises(ValueError, match="frame must be 'hip', 'body' or 'world', got 'foot'"):
        robot.fk(q, "foot")
    with pytest.raises(ValueError, match="frame"):
        robot.leg_ik(1, [0.134, 0.0, -0.14], frame="Body")
    with pytest.raises(ValueError, match="needs pose"):
        robot.fk(q, "world")
    with pytest.raises(ValueError, match="only used with frame 'world'"):
        robot.fk(q, "body", POSE)
    with pytest.raises(ValueError, match="pose must have shape"):
        robot.fk(q, "world", [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="only used with frame 'world'"):
        robot.jacobians(q, "hip", POSE)


def test_wrong_shapes(robot):
    with pytest.raises(ValueError, match=r"q must have shape \(18,\) or \(N, 18\), got shape \(17,\)"):
        robot.fk(np.zeros(17))
    with pytest.raises(ValueError, match=r"\(N, 18\)"):
        robot.fk(np.zeros((2, 3, 18)))
    with pytest.raises(ValueError, match=r"\(N, 18\)"):
        robot.jacobians(np.zeros((4, 6, 3)))
    with pytest.raises(ValueError, match=r"feet must have shape \(6, 3\) or \(N, 6, 3\)"):
        robot.ik(np.zeros((6, 2)))
    with pytest.raises(ValueError, match=r"\(N, 6, 3\)"):
        robot.ik(np.zeros(18))
    with pytest.raises(ValueError, match=r"target must have shape \(3,\) or \(N, 3\)"):
        robot.leg_ik(1, np.zeros((2, 4)))
    with pytest.raises(ValueError, match=r"\(3,\)"):
        robot.leg_fk(1, 0.0)
    with pytest.raises(ValueError, match=r"foot_velocity must have shape \(4, 3\)"):
        robot.leg_joint_rates(1, np.zeros((4, 3)), np.zeros((5, 3)))
    with pytest.raises(ValueError, match=r"foot_velocity must have shape \(3,\)"):
        robot.leg_joint_rates(1, np.zeros(3), np.zeros((1, 3)))
    with pytest.raises(ValueError, match=r"pose must have shape \(6,\) or \(N, 6\)"):
        robot.body_ik(np.zeros(5), np.zeros((6, 3)))
    with pytest.raises(ValueError, match="feet_world must have shape"):
        robot.body_ik(np.zeros(6), np.zeros((5, 3)))


def test_wrong_dtypes(robot):
    with pytest.raises(ValueError, match=r"q must be an array of real numbers .* shape \(18,\)"):
        robot.fk(["a"] * 18)
    with pytest.raises(ValueError, match="real numbers"):
        robot.fk(np.zeros(18, dtype=complex))
    with pytest.raises(ValueError, match="real numbers"):
        robot.leg_ik(1, [[0.1, 0.0], [0.1, 0.0, 0.0]])  # ragged
    with pytest.raises(ValueError, match="q must"):
        robot.leg_fk(1, None)


def test_batch_error_names_row(robot):
    targets = np.tile([0.134, 0.0, -0.14], (10, 1))
    targets[3] = [0.5, 0.0, 0.0]
    targets[7] = [math.nan, 0.0, 0.0]  # in the same SIMD chunk as row 3
    with pytest.raises(ValueError, match=r"^row 3: foot target of leg 1 \(LF\) is unreachable"):
        robot.leg_ik(1, targets)
    targets[3] = targets[0]
    with pytest.raises(ValueError, match=r"^row 7: foot target of leg 1 \(LF\), component 0 must be finite"):
        robot.leg_ik(1, targets)
    big = np.tile([0.134, 0.0, -0.14], (1000, 1))
    big[[517, 900]] = [0.0, 0.0, -0.3]
    with pytest.raises(ValueError, match=r"^row 517: .*unreachable"):
        robot.leg_ik(1, big, "body")
    feet = np.tile(robot.fk(robot.standing_pose()), (10, 1, 1))
    feet[6, 0] = [1.0, 1.0, 1.0]  # leg 1 of row 6
    feet[2, 4] = [0.0, -1.0, 0.0]  # leg 5 of row 2: the first failing row
    with pytest.raises(ValueError, match=r"^row 2: foot target of leg 5 \(RM\) is unreachable"):
        robot.ik(feet)
    feet[2, 4] = feet[0, 4]
    with pytest.raises(ValueError, match=r"^row 6: foot target of leg 1 \(LF\) is unreachable"):
        robot.ik(feet)
    poses = np.tile([0.0, 0.0, 0.14, 0.0, 0.0, 0.0], (5, 1))
    poses[4, 2] = 1.0
    with pytest.raises(ValueError, match=r"^row 4: .*unreachable"):
        robot.body_ik(poses, robot.fk(robot.standing_pose(), "world", poses[0]))


def test_bad_urdf(tmp_path):
    with pytest.raises(ValueError, match="cannot parse URDF"):
        hexapod.Robot.from_urdf_string("<robot name='x'><link")
    with pytest.raises(hexapod.ConfigError, match="'base_link' has 0 chains of moving joints"):
        hexapod.Robot.from_urdf_string("<robot name='x'><link name='base_link'/></robot>")
    broken = URDF.read_text().replace('name="leg3_tibia_joint" type="revolute"',
                                      'name="leg3_tibia_joint" type="continuous"')
    assert broken != URDF.read_text()
    with pytest.raises(ValueError, match="leg3_tibia_joint"):
        hexapod.Robot.from_urdf_string(broken)
    missing = tmp_path / "missing.urdf"
    with pytest.raises(ValueError, match="cannot read URDF file") as info:
        hexapod.Robot.from_urdf(str(missing))
    assert str(missing) in str(info.value)


def test_gil_released_batch_in_threads(robot, rng):
    """Batch calls from several threads give the same results as one after the other."""
    from concurrent.futures import ThreadPoolExecutor

    feet = robot.fk(random_q(robot, rng, 2000))
    expected = robot.ik(feet)
    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lambda _: robot.ik(feet), range(8)))
    for result in results:
        np.testing.assert_array_equal(result, expected)


def test_pickle_and_copy(robot):
    import copy
    import pickle

    for other in [pickle.loads(pickle.dumps(robot)), copy.deepcopy(robot), copy.copy(robot)]:
        assert isinstance(other, hexapod.Robot)
        assert other.urdf == robot.urdf
        np.testing.assert_array_equal(other.fk(robot.standing_pose()), robot.fk(robot.standing_pose()))


def test_broadcast_inputs(robot):
    """Stride-0 views are copied in C order; one too large to copy raises MemoryError."""
    q = robot.standing_pose()
    many = np.broadcast_to(q, (5, 18))
    np.testing.assert_array_equal(robot.fk(many), np.broadcast_to(robot.fk(q), (5, 6, 3)))
    with pytest.raises(MemoryError):
        robot.fk(np.broadcast_to(q, (10**12, 18)))
