"""Tests of the simulation bindings (`hexapod.Simulation`, `hexapod.rollout`,
`hexapod.rollout_batch`): shapes and dtypes, the standing robot's weight on its feet, the
paper's walk (figures of merit, determinism), batches against single walks, the settings'
keywords, errors, and the GIL released while the simulation runs."""

import math
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import hexapod

G = 9.81
SENSOR_SHAPES = {
    "time": (),
    "q": (18,),
    "dq": (18,),
    "torque": (18,),
    "normal_force": (6, 3),
    "friction_force": (6, 3),
    "foot_position": (6, 3),
    "contact_point": (6, 3),
    "contact": (6,),
    "base_position": (3,),
    "base_orientation": (4,),
    "base_linear_velocity": (3,),
    "base_angular_velocity": (3,),
    "com": (3,),
}
WALK_SHAPES = {
    **SENSOR_SHAPES,
    "target": (18,),
    "feedforward": (18,),
    "external_force": (3,),
    "newton_euler_torque": (18,),
    "predicted_force": (6, 3),
    "stance": (6,),
    "cycle_phase": (),
    "planned_position": (3,),
}
BOOL_FIELDS = {"contact", "stance"}
WALK_EXTRAS = {"summary", "weight", "command", "start"}
SUMMARY_FIELDS = {
    "engine",
    "steps",
    "duration",
    "distance",
    "planned_distance",
    "weight",
    "matched_fraction",
    "stance_sum_ratio",
    "stance_sum_within_5_percent",
    "swing_force",
    "stance_normal_force",
    "peak_torque",
    "stall_torque",
    "energy",
    "stability_margin",
    "slip_speed",
    "height_range",
    "roll_range",
    "pitch_range",
    "distributor_normal_rms",
    "distributor_steps",
    "measured_normal_rms",
    "newton_euler_rms",
    "applied_torque_rms",
    "pushes",
    "events",
}
DEFAULT_CONFIG = {
    "time_step": 1e-3,
    "gravity": 9.81,
    "friction": 0.8,
    "restitution": 0.0,
    "solver_iterations": 2,
    "terrain": "flat",
    # The AX-12's default compliance slope: 32 position units of 300 deg / 1023.
    "compliance_slope": 32.0 * (300.0 / 1023.0 * math.pi / 180.0),
    "armature": 0.0,
    "stall_torque_scale": 1.0,
    "articulation": "multibody",
    "engine": "rapier",
    "contact": {
        "time_constant": 1e-3,
        "damping_ratio": 1.0,
        "friction_regularization": 1e-5,
        "margin": 5e-4,
        "tolerance": 1e-8,
        "max_iterations": 50,
    },
}
# Short walks, each exercising other settings, for the batch.
SHORT = {"duration": 0.3, "settle_time": 0.1}
BATCH = [
    dict(SHORT),
    dict(SHORT, command=(0.0, 0.01, 0.05), terrain={"kind": "slope", "angle": 0.05}),
    dict(
        SHORT,
        gait="ripple",
        cross_checks=False,
        feedforward=False,
        articulation="leg-multibodies",
        terrain={"kind": "rough", "amplitude": 0.005, "cell": 0.05, "size": 2.0, "seed": 7},
    ),
]


@pytest.fixture(scope="module")
def robot():
    return hexapod.Robot()


@pytest.fixture(scope="module")
def walk():
    """The paper's walk, 2 s of it (after the 0.5 s of settling)."""
    return hexapod.rollout(duration=2.0)


def assert_same(a, b, path="result"):
    """`a` and `b` are equal exactly: the same keys, values and dtypes (NaN equal to NaN)."""
    assert type(a) is type(b), path
    if isinstance(a, dict):
        assert list(a) == list(b), path
        for key in a:
            assert_same(a[key], b[key], f"{path}[{key!r}]")
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape, path
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), path
    elif isinstance(a, float) and math.isnan(a):
        assert math.isnan(b), path
    else:
        assert a == b, path


def check_fields(result, shapes, rows=None):
    lead = () if rows is None else (rows,)
    for key, tail in shapes.items():
        value = result[key]
        if rows is None and tail == ():
            assert type(value) is float, key
            continue
        assert isinstance(value, np.ndarray), key
        assert value.shape == lead + tail, key
        assert value.dtype == (np.bool_ if key in BOOL_FIELDS else np.float64), key
        assert value.flags.c_contiguous and value.flags.writeable, key


# --- Simulation ------------------------------------------------------------------------------


def test_sensors_shapes_and_dtypes(robot):
    sim = hexapod.Simulation()
    s = sim.sensors()
    assert set(s) == set(SENSOR_SHAPES)
    check_fields(s, SENSOR_SHAPES)
    # At rest before the first step, standing, level, just above the ground.
    assert sim.time == 0.0 and sim.steps == 0 and s["time"] == 0.0
    np.testing.assert_array_equal(s["q"], robot.standing_pose())
    np.testing.assert_array_equal(s["torque"], np.zeros(18))
    assert not s["contact"].any()
    np.testing.assert_allclose(s["base_orientation"], [0, 0, 0, 1], atol=1e-12)
    sim.step(robot.standing_pose())
    assert sim.steps == 1 and sim.time == pytest.approx(1e-3)
    s = sim.sensors()
    check_fields(s, SENSOR_SHAPES)
    assert s["time"] == sim.time
    assert "Simulation(robot='phantomx_ax12'" in repr(sim)
    assert sim.robot.name == robot.name
    assert sim.joint_error == 0.0


def test_standing_feet_carry_the_weight(robot):
    """Standing on level ground, the six normal forces sum to the weight, at every step."""
    q = robot.standing_pose()
    weight = robot.total_mass * G
    sim = hexapod.Simulation(robot)
    sim.hold(q, 0.5)
    assert sim.steps == 500 and sim.time == pytest.approx(0.5)
    for _ in range(20):
        sim.step(q)
        s = sim.sensors()
        assert s["contact"].all()
        force = s["normal_force"]
        assert (force[:, 2] > 0).all()
        assert force[:, 2].sum() == pytest.approx(weight, rel=0.01)
        np.testing.assert_allclose(force[:, :2], 0.0, atol=1e-9)
        assert np.linalg.norm(s["friction_force"].sum(axis=0)) < 0.01 * weight
        assert np.linalg.norm(s["base_linear_velocity"]) < 1e-3
    # The same with another gravity: the keyword reaches the world.
    sim = hexapod.Simulation(gravity=5.0)
    sim.hold(q, 0.5)
    total = sim.sensors()["normal_force"][:, 2].sum()
    assert total == pytest.approx(robot.total_mass * 5.0, rel=0.01)


def test_hold_is_steps_and_deterministic(robot):
    q = robot.standing_pose()
    a, b = hexapod.Simulation(), hexapod.Simulation()
    a.hold(q, 0.05)
    for _ in range(50):
        b.step(q, feedforward=None)
    assert a.steps == b.steps == 50
    assert_same(a.sensors(), b.sensors())
    # A zero feed-forward is no feed-forward.
    a.step(q, np.zeros(18))
    b.step(q)
    assert_same(a.sensors(), b.sensors())
    # Lists and ints are array-likes too.
    a.step([float(x) for x in q])
    a.hold(q, 0)
    assert a.steps == 52


def test_reset_and_torque_control(robot):
    q = robot.standing_pose()
    sim = hexapod.Simulation()
    built = sim.sensors()
    sim.hold(q, 0.5)
    holding = sim.sensors()["torque"]
    # The holding torques, commanded as torques, keep the robot up; each joint receives
    # them less its motor's back-EMF damping (1.5 N.m over 6.178 rad/s).
    for _ in range(100):
        sim.step_torques(holding)
    s = sim.sensors()
    np.testing.assert_allclose(s["torque"], holding - 1.5 / 6.178 * s["dq"], atol=1e-12)
    assert abs(s["normal_force"][:, 2].sum() / (robot.total_mass * 9.81) - 1) < 0.05
    with pytest.raises(ValueError, match="torque of joint 3"):
        sim.step_torques(np.where(np.arange(18) == 3, np.nan, holding))
    sim.reset()
    assert sim.steps == 0
    assert_same(sim.sensors(), built)


def test_config_keywords_round_trip():
    assert hexapod.Simulation().config == DEFAULT_CONFIG
    rough = {"kind": "rough", "amplitude": 0.01, "cell": 0.1, "size": 3.0, "seed": 2**64 - 1}
    settings = {
        "time_step": 2e-3,
        "gravity": 3.7,
        "friction": 0.5,
        "restitution": 0.1,
        "solver_iterations": 4,
        "terrain": rough,
        "compliance_slope": 0.2,
        "armature": 1e-4,
        "stall_torque_scale": 0.8,
        "articulation": "leg-multibodies",
        "engine": "rapier",
        "contact": dict(DEFAULT_CONFIG["contact"], time_constant=2e-3, max_iterations=20),
    }
    sim = hexapod.Simulation(**settings)
    assert sim.config == settings
    assert hexapod.Simulation(**sim.config).config == settings
    slope = {"kind": "slope", "angle": -0.2}
    assert hexapod.Simulation(terrain=slope).config["terrain"] == slope
    assert hexapod.Simulation(terrain={"kind": "flat"}).config["terrain"] == "flat"
    no_seed = hexapod.Simulation(terrain={k: v for k, v in rough.items() if k != "seed"})
    assert no_seed.config["terrain"]["seed"] == 0


# --- rollout ---------------------------------------------------------------------------------


def test_rollout_shapes_and_dtypes(walk, robot):
    n = 2000
    assert set(walk) == set(WALK_SHAPES) | WALK_EXTRAS
    check_fields(walk, WALK_SHAPES, rows=n)
    np.testing.assert_allclose(walk["time"], np.arange(1, n + 1) * 1e-3, rtol=1e-12)
    assert set(walk["summary"]) == SUMMARY_FIELDS
    check_fields(walk["start"], SENSOR_SHAPES)
    # The end of the 0.5 s settling, where the walk's times start.
    assert walk["start"]["time"] == 0.0
    assert walk["weight"] == pytest.approx(robot.total_mass * G)
    speed = hexapod.GaitPlanner().max_forward_speed
    assert walk["command"] == (speed, 0.0, 0.0)
    # Quaternions are unit; the cycle phase is in [0, 1); cross-checks and feed-forward ran.
    np.testing.assert_allclose(np.linalg.norm(walk["base_orientation"], axis=1), 1.0)
    assert ((walk["cycle_phase"] >= 0) & (walk["cycle_phase"] < 1)).all()
    assert np.isfinite(walk["newton_euler_torque"]).all()
    predicted = np.isfinite(walk["predicted_force"]).all(axis=(1, 2))
    assert predicted.mean() > 0.9
    assert np.isnan(walk["predicted_force"][~predicted]).all()
    assert np.abs(walk["feedforward"]).max() > 0
    # A tripod: three legs in stance, or all six during the double support.
    assert set(walk["stance"].sum(axis=1)) <= {3, 6}


def test_rollout_without_checks_has_nan_rows():
    out = hexapod.rollout(duration=0.1, settle_time=0.0, cross_checks=False, feedforward=False)
    assert out["time"].shape == (100,)
    assert np.isnan(out["newton_euler_torque"]).all()
    assert np.isnan(out["predicted_force"]).all()
    np.testing.assert_array_equal(out["feedforward"], 0.0)
    assert math.isnan(out["summary"]["newton_euler_rms"])
    # The shortest walk is one step; no walk at all is refused, as a walk with no figures.
    one = hexapod.rollout(duration=0.001, settle_time=0.0)
    check_fields(one, WALK_SHAPES, rows=1)
    for duration in (0.0, -0.0, 1e-9):
        with pytest.raises(
            ValueError, match=r"^duration = .* s is not allowed: the allowed range is \[0.001, 2000\] s$"
        ):
            hexapod.rollout(duration=duration, settle_time=0.3)


def test_feedforward_for_the_stance_feet_unloads_the_swing_feet():
    short = dict(duration=2.5, settle_time=0.2)
    down = hexapod.rollout(**short)["summary"]
    stance = hexapod.rollout(feedforward_feet="down-in-stance", **short)["summary"]
    assert stance["swing_force"] < 0.8 * down["swing_force"]
    with pytest.raises(
        ValueError, match=r"^feedforward_feet must be 'down' or 'down-in-stance', got 'swing'$"
    ):
        hexapod.rollout(duration=0.001, feedforward_feet="swing")


def test_walk_summary(walk, robot):
    summary = dict(walk["summary"])
    assert summary.pop("engine") == "rapier"
    for key, value in summary.items():
        assert np.isfinite(value).all(), key
    assert isinstance(summary["steps"], int) and summary["steps"] == 2000
    assert isinstance(summary["distributor_steps"], int) and summary["distributor_steps"] > 0
    assert summary["duration"] == pytest.approx(2.0)
    assert summary["weight"] == walk["weight"]
    assert summary["weight"] == pytest.approx(robot.total_mass * G)
    assert summary["stance_sum_ratio"] == pytest.approx(1.0, abs=0.05)
    assert summary["stance_normal_force"].shape == (6,)
    assert summary["peak_torque"].shape == (18,)
    # The stall torques are the URDF's effort limits, and no servo exceeded them.
    np.testing.assert_array_equal(summary["stall_torque"], robot.effort_limits.ravel())
    assert (summary["peak_torque"] < summary["stall_torque"]).all()
    for key in ["height_range", "roll_range", "pitch_range"]:
        low, high = summary[key]
        assert isinstance(low, float) and low <= high, key
    # It walks forwards, short of the plan (the servos' compliance and some slip).
    assert 0.5 * summary["planned_distance"] < summary["distance"] <= summary["planned_distance"]
    assert walk["base_position"][-1, 0] > walk["start"]["base_position"][0]


def test_rollout_deterministic(walk):
    assert_same(hexapod.rollout(duration=2.0), walk)


def test_rollout_batch_matches_rollouts(robot):
    batch = hexapod.rollout_batch(BATCH, robot)
    assert isinstance(batch, list) and len(batch) == len(BATCH)
    for config, result in zip(BATCH, batch):
        assert_same(result, hexapod.rollout(robot, **config))
    assert hexapod.rollout_batch([]) == []
    # A generator of configs does too, without a robot.
    assert_same(hexapod.rollout_batch(c for c in BATCH[:1])[0], batch[0])


# --- errors ----------------------------------------------------------------------------------


def test_step_errors(robot):
    sim = hexapod.Simulation()
    q = robot.standing_pose()
    bad = q.copy()
    bad[4] = math.nan
    with pytest.raises(ValueError, match=r"^target of joint 4 = NaN is not allowed \(within \["):
        sim.step(bad)
    bad[4] = 10.0
    with pytest.raises(ValueError, match=r"^target of joint 4 = 10 is not allowed"):
        sim.step(bad)
    with pytest.raises(ValueError, match=r"^targets must have shape \(18,\), got shape \(17,\)"):
        sim.step(q[:17])
    with pytest.raises(ValueError, match=r"^targets must have shape \(18,\), got shape \(1, 18\)"):
        sim.step(q[None])
    with pytest.raises(ValueError, match=r"^targets must be an array of real numbers"):
        sim.step(["a"] * 18)
    ff = np.zeros(18)
    ff[17] = math.inf
    with pytest.raises(ValueError, match=r"^feed-forward torque of joint 17 = inf is not allowed"):
        sim.step(q, ff)
    with pytest.raises(ValueError, match=r"^feedforward must have shape \(18,\)"):
        sim.step(q, np.zeros(6))
    with pytest.raises(ValueError, match=r"^duration = -1 s is not allowed: the allowed range is \[0, 2000\] s$"):
        sim.hold(q, -1.0)
    with pytest.raises(ValueError, match=r"^duration = NaN s is not allowed"):
        sim.hold(q, math.nan)
    with pytest.raises(ValueError, match=r"^duration = 10000 s is 10000000 steps"):
        sim.hold(q, 1e4)
    with pytest.raises(ValueError, match=r"^target of joint 4 = NaN"):
        sim.hold([math.nan if j == 4 else x for j, x in enumerate(q)], 0.1)
    # Nothing ran, and the simulation is usable after the errors.
    assert sim.steps == 0
    sim.step(q)
    assert sim.steps == 1


SETTING_ERRORS = [
    (
        {"time_step": 0.0},
        ValueError,
        r"^time_step = 0 is outside the allowed range \[0.0001, 0.01\]$",
    ),
    ({"gravity": math.nan}, ValueError, r"^gravity = NaN is outside the allowed range"),
    ({"friction": -1}, ValueError, r"^friction = -1 is outside the allowed range \[0, 10\]$"),
    (
        {"solver_iterations": 0},
        ValueError,
        r"^solver_iterations = 0 is outside the allowed range \[1, 50\]$",
    ),
    (
        {"solver_iterations": -3},
        ValueError,
        r"^solver_iterations = -3 is outside the allowed range \[1, 50\]$",
    ),
    (
        {"solver_iterations": 2**70},
        ValueError,
        r"^solver_iterations = 1180591620717411303424 is too large$",
    ),
    ({"solver_iterations": 2.0}, TypeError, r"^solver_iterations must be an int, got float$"),
    (
        {"compliance_slope": 0.0},
        ValueError,
        r"^servo.compliance_slope = 0 is outside the allowed range",
    ),
    ({"armature": 2.0}, ValueError, r"^servo.armature = 2 is outside the allowed range \[0, 1\]$"),
    (
        {"stall_torque_scale": 0.0},
        ValueError,
        r"^servo.stall_torque_scale = 0 is outside the allowed range \[0.1, 10\]$",
    ),
    (
        {"articulation": "rigid"},
        ValueError,
        r"^articulation must be 'multibody' or 'leg-multibodies', got 'rigid'$",
    ),
    (
        {"engine": "mujoco"},
        ValueError,
        r"^engine must be 'rapier' or 'native', got 'mujoco'$",
    ),
    (
        {"contact": {"stiffness": 1e5}},
        ValueError,
        r"^contact has no field 'stiffness' \(the fields are time_constant, .*max_iterations\)$",
    ),
    (
        {"contact": {"time_constant": 0.0}},
        ValueError,
        r"^contact.time_constant = 0 is outside the allowed range \[0.0001, 1\]$",
    ),
    ({"contact": {"margin": "wide"}}, TypeError, r"^contact.margin must be a float, got str$"),
    ({"contact": 3}, TypeError, r"^contact must be a dict, got int$"),
    (
        {"engine": "native", "restitution": 0.5},
        ValueError,
        r"^restitution is not modelled by the native engine: allowed is 0 ",
    ),
    ({"terrain": "moon"}, ValueError, r"^terrain must be 'flat', .*; got 'moon'$"),
    ({"terrain": {"kind": "moon"}}, ValueError, r"^terrain must be .*; got the kind 'moon'$"),
    (
        {"terrain": {"angle": 0.1}},
        ValueError,
        r"^terrain must be .*; \{'angle': 0.1\} has no 'kind'$",
    ),
    (
        {"terrain": {"kind": "slope"}},
        ValueError,
        r"^terrain must be .*; a slope terrain needs 'angle'$",
    ),
    (
        {"terrain": {"kind": "slope", "angle": 0.1, "seed": 1}},
        ValueError,
        r"; a slope terrain has no field 'seed'$",
    ),
    (
        {"terrain": {"kind": "slope", "angle": 1.0}},
        ValueError,
        r"^terrain.angle = 1 is outside the allowed range \[-0.5, 0.5\]$",
    ),
    (
        {"terrain": {"kind": "slope", "angle": "steep"}},
        TypeError,
        r"^terrain.angle must be a float, got str$",
    ),
    (
        {"terrain": {"kind": "rough", "amplitude": 0.1, "cell": 0.1, "size": 2}},
        ValueError,
        r"^terrain.amplitude = 0.1 is outside",
    ),
    (
        {"terrain": {"kind": "rough", "amplitude": 0.01, "cell": 0.01, "size": 50}},
        ValueError,
        r"^terrain.size / terrain.cell = 5000 is outside",
    ),
    (
        {"terrain": {"kind": "rough", "amplitude": 0.01, "cell": 0.1, "size": 2, "seed": -1}},
        ValueError,
        r"^terrain.seed = -1 is not allowed",
    ),
    ({"terrain": ("slope", 0.1)}, TypeError, r"^terrain must be a str or a dict"),
    ({"friction": "high"}, TypeError, r"^friction must be a float, got str$"),
    (
        {"time_stpe": 1e-3},
        TypeError,
        r"got an unexpected keyword argument 'time_stpe' \(the keywords are ",
    ),
]


def in_config(i, message):
    """The pattern `message` of an error of config `i` of a batch."""
    return rf"^configs\[{i}\]: " + (message[1:] if message.startswith("^") else ".*" + message)


@pytest.mark.parametrize("kwargs, error, message", SETTING_ERRORS)
def test_setting_errors(kwargs, error, message):
    """The world's settings are refused alike by `Simulation`, `rollout` and `rollout_batch`."""
    with pytest.raises(error, match=message):
        hexapod.Simulation(**kwargs)
    with pytest.raises(error, match=message):
        hexapod.rollout(duration=0.001, **kwargs)
    with pytest.raises(error, match=in_config(1, message)):
        hexapod.rollout_batch([{"duration": 0.001}, dict(duration=0.001, **kwargs)])


@pytest.mark.parametrize(
    "kwargs, error, message",
    [
        (
            {"duration": -1.0},
            ValueError,
            r"^duration = -1 s is not allowed: the allowed range is \[0.001, 2000\] s$",
        ),
        ({"settle_time": math.inf}, ValueError, r"^settle_time = inf s is not allowed"),
        (
            {"duration": 1e4},
            ValueError,
            r"^duration = 10000 s is 10000000 steps of 0.001 s, more than the 1000000",
        ),
        (
            {"settle_time": 2e3, "time_step": 1e-4},
            ValueError,
            r"^settle_time = 2000 s is 20000000 steps",
        ),
        ({"command": (1.0, 0.0, 0.0)}, ValueError, r"^gait: .*forward"),
        ({"command": (math.nan, 0.0, 0.0)}, ValueError, r"^gait: "),
        (
            {"command": (0.01, 0.0)},
            ValueError,
            r"^command must have shape \(3,\), got shape \(2,\)",
        ),
        (
            {"samples": -5},
            ValueError,
            r"^gait: samples = -5 is too few: the allowed range is \[2, inf\)",
        ),
        ({"step_time": 0.0}, ValueError, r"^gait: step_time = 0 is outside its allowed range"),
        ({"step_time": 1e308}, ValueError, r"^gait: step_time = 1e308 is outside .* \(0, 3600\]$"),
        (
            {"step_time": 1e-6},
            ValueError,
            r"^gait: command .* with step time 1e-6 s turns the \w+ joint of leg \d \(\w+\) at",
        ),
        (
            {"gait": "gallop"},
            ValueError,
            r"^gait must be 'tripod', 'ripple', 'wave', 'tetrapod' or a hexapod.Gait",
        ),
        ({"support": "none"}, ValueError, r"^support must be 'paper' or 'straight', got 'none'$"),
        ({"feedforward": 1}, TypeError, r"^feedforward must be a bool, got int$"),
        ({"duration": None}, TypeError, r"^duration must be a float, got NoneType$"),
        ({"robot": 3}, TypeError, r"^configs\[0\]: robot must be a Robot or None, got int$"),
    ],
)
def test_walk_errors(kwargs, error, message):
    kwargs = {"duration": 0.001, **kwargs}
    if "robot" in kwargs:  # a batch's per-walk robot; rollout's own is its argument
        with pytest.raises(error, match=message):
            hexapod.rollout_batch([kwargs])
        return
    with pytest.raises(error, match=message):
        hexapod.rollout(**kwargs)
    with pytest.raises(error, match=in_config(0, message)):
        hexapod.rollout_batch([kwargs, {"duration": 0.001}])


def test_batch_errors():
    message = r"^configs\[1\] must be a dict of rollout's keyword arguments \(and robot\), got int$"
    with pytest.raises(TypeError, match=message):
        hexapod.rollout_batch([{}, 3])
    with pytest.raises(TypeError, match=r"^configs\[0\] must be a dict"):
        hexapod.rollout_batch("abc")
    with pytest.raises(TypeError):
        hexapod.rollout_batch(3)
    # More than a million steps in all.
    message = r"^the walks are 1200000 steps in all, more than the 1000000 one call may take$"
    with pytest.raises(ValueError, match=message):
        hexapod.rollout_batch([{"duration": 600.0}] * 2)
    # The one robot is passed by position or keyword, and must be a Robot.
    with pytest.raises(TypeError):
        hexapod.rollout_batch([], robot="phantomx")


def test_none_takes_the_default(walk):
    out = hexapod.rollout(
        duration=0.05, command=None, gait=None, samples=None, ramp_time=None, neutral_feet=None
    )
    assert out["command"] == walk["command"]
    assert_same(out["summary"]["steps"], 50)


# --- the GIL ---------------------------------------------------------------------------------


def runs_other_threads(call):
    """Whether another Python thread runs while `call()` does, in this thread.

    The switch interval is set far longer than the call first, so that no thread hands the
    GIL over on its own, only when it blocks or a C call releases it. A watcher thread then
    waits for an event set just before the call and records where this thread is: it can
    run during the call only if the call releases the GIL, and otherwise runs after it (when
    this thread blocks joining it), deterministically."""
    where = ["before"]
    seen = []
    go = threading.Event()

    def watch():
        go.wait()
        seen.append(where[0])

    watcher = threading.Thread(target=watch)
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1000.0)
    try:
        watcher.start()
        go.set()
        where[0] = "during"
        call()
        where[0] = "after"
    finally:
        sys.setswitchinterval(interval)
        watcher.join()
    return seen == ["during"]


def test_gil_released(robot):
    q = robot.standing_pose()
    sim = hexapod.Simulation()
    walk = {"duration": 3.0, "settle_time": 0.0, "cross_checks": False, "feedforward": False}
    assert runs_other_threads(lambda: sim.hold(q, 3.0))
    assert runs_other_threads(lambda: hexapod.rollout(**walk))
    assert runs_other_threads(lambda: hexapod.rollout_batch([dict(walk, duration=1.5)] * 2))
    # The check itself: a call that keeps the GIL lets no other thread run.
    assert not runs_other_threads(lambda: sum(range(3_000_000)))


def test_native_engine_walks_as_rapier_does(robot):
    """A 2 s walk on both engines: the same distance, stance forces and sensors' meaning."""
    walks = {
        engine: hexapod.rollout(robot, duration=2.0, engine=engine) for engine in ("rapier", "native")
    }
    rapier, native = walks["rapier"]["summary"], walks["native"]["summary"]
    assert (rapier["engine"], native["engine"]) == ("rapier", "native")
    assert abs(native["distance"] - rapier["distance"]) < 0.05 * rapier["distance"]
    assert abs(native["stance_sum_ratio"] - 1.0) < 0.01
    np.testing.assert_allclose(
        native["stance_normal_force"], rapier["stance_normal_force"], atol=0.5
    )
    # The same series, the same sensors, and the batch gives the same walk.
    assert walks["native"]["q"].shape == walks["rapier"]["q"].shape
    force_gap = np.abs(walks["native"]["normal_force"] - walks["rapier"]["normal_force"])[..., 2]
    assert np.median(force_gap) < 0.1
    [batch] = hexapod.rollout_batch([{"duration": 2.0, "engine": "native"}], robot)
    np.testing.assert_array_equal(batch["q"], walks["native"]["q"])
    sim = hexapod.Simulation(robot, engine="native")
    assert sim.config["engine"] == "native"
    sim.hold(robot.standing_pose(), 0.5)
    assert abs(sim.sensors()["normal_force"][:, 2].sum() - robot.total_mass * 9.81) < 0.05


def test_a_walk_beyond_a_memory_limit_raises_memory_error():
    """Under `ulimit -v 1 GB` a 999 s rollout once aborted the interpreter."""
    script = (
        "import resource, hexapod\n"
        "resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))\n"
        "try:\n"
        "    hexapod.rollout(duration=999.0)\n"
        "except MemoryError as e:\n"
        "    print(e)\n"
        "print(hexapod.rollout(duration=0.01)['q'].shape)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 0, out.stderr
    refused, after = out.stdout.splitlines()
    assert refused.startswith("the walk's 999000 samples need "), refused
    assert "MB of memory, which the system refused" in refused
    assert after == "(10, 18)"


@pytest.mark.parametrize(
    "call",
    [
        "hexapod.rollout(duration=120.0)",
        "hexapod.rollout(duration=0.01); hexapod.rollout(duration=120.0)",
        "hexapod.rollout_batch([dict(duration=60.0)] * 4)",
    ],
)
def test_ctrl_c_stops_a_long_walk_at_once(call):
    """Ctrl-C during a long walk raises KeyboardInterrupt within a fraction of a second; once
    it waited for the whole walk, or (in the first call) panicked on numpy's API capsule."""
    script = f"import sys, hexapod\nprint('ready', flush=True)\n{call}\n"
    proc = subprocess.Popen(
        [sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        assert proc.stdout.readline() == "ready\n"
        time.sleep(1.0)
        sent = time.monotonic()
        proc.send_signal(signal.SIGINT)
        _, stderr = proc.communicate(timeout=60)
        waited = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert stderr.strip().splitlines()[-1] == "KeyboardInterrupt", stderr
    assert "PanicException" not in stderr, stderr
    assert waited < 5.0, waited
