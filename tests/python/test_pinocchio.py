"""Independent cross-check of the bindings against Pinocchio (PyPI package `pin`), which
builds its own model from assets/phantomx.urdf: mass, foot positions and foot Jacobians."""

from pathlib import Path

import numpy as np
import pytest

import hexapod

import pinocchio as pin

URDF = Path(__file__).parents[2] / "assets" / "phantomx.urdf"
LEGS = range(1, 7)


@pytest.fixture(scope="module")
def robot():
    return hexapod.Robot.from_urdf(URDF)


@pytest.fixture(scope="module")
def floating():
    """Pinocchio model with a free-flyer root joint (the body floats in the world)."""
    return pin.buildModelFromUrdf(str(URDF), pin.JointModelFreeFlyer())


@pytest.fixture(scope="module")
def fixed():
    """Pinocchio model with the body fixed at the world origin."""
    return pin.buildModelFromUrdf(str(URDF))


def joint_slots(model, robot, attr):
    """Index in Pinocchio's q (attr "idx_q") or v ("idx_v") of each of our 18 joints."""
    return np.array([getattr(model.joints[model.getJointId(n)], attr) for n in robot.joint_names])


def random_q(robot, rng, n):
    return rng.uniform(robot.lower_limits, robot.upper_limits, (n, 18))


def pin_q(model, robot, q, base=None):
    """Pinocchio's configuration for our joint vector q; with a free flyer, base = (position,
    rotation matrix) of the body, identity by default (q layout: xyz, quaternion xyzw)."""
    full = pin.neutral(model)
    full[joint_slots(model, robot, "idx_q")] = q
    if model.joints[1].shortname() == "JointModelFreeFlyer":
        position, rotation = base if base is not None else (np.zeros(3), np.eye(3))
        full[:7] = pin.SE3ToXYZQUAT(pin.SE3(rotation, position))
    return full


def test_model_structure(robot, floating, fixed):
    assert (floating.nq, floating.nv) == (7 + 18, 6 + 18)
    assert (fixed.nq, fixed.nv) == (18, 18)
    for model in (floating, fixed):
        for name in robot.joint_names:
            assert model.existJointName(name), name
        for leg in LEGS:
            assert model.existFrame(f"leg{leg}_foot")
        slots = joint_slots(model, robot, "idx_q")
        assert len(set(slots)) == 18
        limits = slice(7, None) if model is floating else slice(None)
        order = np.argsort(slots)
        np.testing.assert_array_equal(
            model.lowerPositionLimit[limits], robot.lower_limits[order]
        )
        np.testing.assert_array_equal(
            model.upperPositionLimit[limits], robot.upper_limits[order]
        )
        np.testing.assert_array_equal(model.effortLimit[-18:], robot.effort_limits[order])
        np.testing.assert_array_equal(model.velocityLimit[-18:], robot.velocity_limits[order])


def test_total_mass(robot, floating, fixed):
    assert abs(pin.computeTotalMass(floating) - robot.total_mass) < 1e-12
    # With a fixed base, Pinocchio puts base_link's inertia on the universe, which
    # computeTotalMass leaves out: it sums the legs only.
    body = fixed.inertias[0].mass
    assert abs(pin.computeTotalMass(fixed) + body - robot.total_mass) < 1e-12
    assert abs(body - floating.inertias[1].mass) < 1e-15


def feet_and_jacobians(model, robot, full_q):
    """Pinocchio's six foot positions (6, 3) and translational foot Jacobians restricted to
    each leg's joint columns (6, 3, 3), LOCAL_WORLD_ALIGNED, at configuration full_q."""
    data = model.createData()
    pin.computeJointJacobians(model, data, full_q)
    pin.framesForwardKinematics(model, data, full_q)
    cols = joint_slots(model, robot, "idx_v")
    feet = np.empty((6, 3))
    jac = np.empty((6, 3, 3))
    for leg in LEGS:
        frame = model.getFrameId(f"leg{leg}_foot")
        feet[leg - 1] = data.oMf[frame].translation
        full = pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
        jac[leg - 1] = full[:3, cols[3 * (leg - 1) : 3 * leg]]
    return feet, jac


@pytest.mark.parametrize("which", ["floating", "fixed"])
def test_feet_and_jacobians_body_frame(robot, floating, fixed, which):
    model = floating if which == "floating" else fixed
    rng = np.random.default_rng(7)
    qs = random_q(robot, rng, 50)
    feet = robot.fk(qs, "body")
    jac = robot.jacobians(qs, "body")
    for q, our_feet, our_jac in zip(qs, feet, jac):
        pin_feet, pin_jac = feet_and_jacobians(model, robot, pin_q(model, robot, q))
        np.testing.assert_allclose(our_feet, pin_feet, rtol=0, atol=1e-12)
        np.testing.assert_allclose(our_jac, pin_jac, rtol=0, atol=1e-10)


def test_feet_and_jacobians_world_frame(robot, floating):
    """With the free flyer at a general pose, Pinocchio's world frame is our 'world' frame
    (R = Rz(yaw) Ry(pitch) Rx(roll), which is pin.rpy.rpyToMatrix)."""
    rng = np.random.default_rng(8)
    for q in random_q(robot, rng, 30):
        pose = np.concatenate([rng.uniform(-1, 1, 3), rng.uniform(-1.2, 1.2, 3)])
        base = (pose[:3], pin.rpy.rpyToMatrix(*pose[3:]))
        pin_feet, pin_jac = feet_and_jacobians(floating, robot, pin_q(floating, robot, q, base))
        np.testing.assert_allclose(robot.fk(q, "world", pose), pin_feet, rtol=0, atol=1e-12)
        np.testing.assert_allclose(robot.jacobians(q, "world", pose), pin_jac, rtol=0, atol=1e-10)


def test_ik_against_pinocchio(robot, fixed):
    """Pinocchio's foot positions at our IK solution are the targets."""
    rng = np.random.default_rng(9)
    stand = robot.fk(robot.standing_pose(), "body")
    feet = stand + rng.uniform(-0.03, 0.03, (40, 6, 3))
    qs = robot.ik(feet, "body")
    for target, q in zip(feet, qs):
        pin_feet, _ = feet_and_jacobians(fixed, robot, pin_q(fixed, robot, q))
        np.testing.assert_allclose(pin_feet, target, rtol=0, atol=1e-12)
