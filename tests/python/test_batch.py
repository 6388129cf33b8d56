"""Tests of `hexapod.Batch`: N worlds stepped together equal each world stepped alone, bit for
bit; resets by mask; per-world settings that change what they say (a payload's weight on
the feet, latency, seeded noise); a world that fails stops alone; bad input refused."""

import threading
import time

import numpy as np
import pytest

import hexapod

G = 9.81
SHORT = {"engine": "native", "settle_time": 0.2}


def offsets(n, k):
    """Offsets (rad) that move every joint a little, differently per world and step."""
    i = np.arange(n)[:, None]
    j = np.arange(18)[None, :]
    return 0.05 * np.sin(0.02 * k + 0.3 * j + i)


def test_observation_arrays_are_refilled_in_place():
    batch = hexapod.Batch(3, **SHORT)
    o = batch.observation()
    shapes = {k: v.shape for k, v in o.items()}
    assert shapes["q"] == (3, 18) and shapes["orientation"] == (3, 4)
    assert shapes["contacts"] == (3, 6) and o["contacts"].dtype == np.bool_
    assert shapes["time"] == (3,) and o["steps"].dtype == np.int64
    assert o["contacts"].all() and (o["steps"] == 0).all()
    q0 = o["q"].copy()
    assert batch.step(np.zeros((3, 18))) is o
    assert (o["steps"] == 1).all() and not np.array_equal(o["q"], q0)
    assert len(batch) == 3 and batch.action == "offsets" and batch.substeps == 1
    assert batch.time_steps.tolist() == [1e-3] * 3
    lower, upper = batch.joint_limits
    assert lower.shape == (3, 18) and (lower < upper).all()
    assert np.allclose(batch.stall_torques, 1.5)


def test_a_batch_equals_its_worlds_stepped_alone():
    worlds = [
        {},
        {"payload_mass": 0.3, "payload_com": [0.01, 0.0, 0.02], "friction": 0.5},
        {"latency": 3, "angle_noise": 0.01, "rate_noise": 0.1, "seed": 5},
        {"stall_torque_scale": 0.8, "compliance_slope": 0.2},
    ]
    together = hexapod.Batch(worlds, substeps=5, **SHORT)
    for k in range(30):
        together.step(offsets(4, k))
    for i, world in enumerate(worlds):
        alone = hexapod.Batch([world], substeps=5, threads=1, **SHORT)
        for k in range(30):
            alone.step(offsets(4, k)[i : i + 1])
        for name, value in alone.observation().items():
            assert np.array_equal(value[0], together.observation()[name][i]), (i, name)
        assert together.state(i).to_bytes() == alone.state(0).to_bytes()


def test_reset_by_mask_and_seeds():
    batch = hexapod.Batch(3, angle_noise=0.01, **SHORT)
    fresh = {k: v.copy() for k, v in batch.observation().items()}
    for k in range(20):
        batch.step(offsets(3, k))
    before = {k: v.copy() for k, v in batch.observation().items()}
    o = batch.reset([False, True, False])
    for name in o:
        assert np.array_equal(o[name][[0, 2]], before[name][[0, 2]]), name
    assert np.array_equal(o["position"][1], fresh["position"][1])
    assert o["steps"].tolist() == [20, 0, 20]
    # The same seed, the same noise; world i of an int seed gets seed + i.
    a = batch.reset(seed=[7, 7, 8])["q"].copy()
    assert np.array_equal(a[0], a[1]) and not np.array_equal(a[0], a[2])
    b = batch.reset(seed=7)["q"]
    assert np.array_equal(b[0], a[0]) and np.array_equal(b[1], a[2])


def test_a_payload_raises_the_stance_forces_by_its_weight():
    robot = hexapod.Robot()
    batch = hexapod.Batch([{}, {"payload_mass": 0.5}, {"robot": robot.with_payload(0.5)}], **SHORT)
    total = batch.observation()["normal_forces"].sum(axis=1)
    assert total[0] == pytest.approx(robot.total_mass * G, rel=0.01)
    assert total[1] - total[0] == pytest.approx(0.5 * G, rel=0.02)
    assert total[2] == total[1]


def test_latency_delays_the_targets():
    batch = hexapod.Batch([{"latency": 4}], action="absolute", **SHORT)
    start = batch.observation()["targets"][0].copy()
    given = []
    for k in range(12):
        target = start + 0.002 * k
        given.append(target)
        applied = batch.step(target[None, :])["targets"][0]
        assert np.array_equal(applied, given[k - 4] if k >= 4 else start), k


def test_a_failed_world_stops_alone():
    push = [{"time": 0.01, "duration": 0.05, "force": [0, 0, 2000.0]}]
    batch = hexapod.Batch([{}, {"pushes": push}], substeps=10, **SHORT)
    for _ in range(20):
        o = batch.step(np.zeros((2, 18)))
    assert o["failed"].tolist() == [False, True]
    errors = batch.errors()
    assert errors[0] is None and "diverged" in errors[1]
    assert o["steps"][0] == 200 and o["steps"][1] < 200
    batch.reset([False, True])
    assert batch.errors() == [None, None] and not o["failed"].any()


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"worlds": 0}, ValueError, r"^worlds = 0 is not allowed"),
        ({"worlds": [{}, {"friction": -1.0}]}, ValueError, r"^worlds\[1\]: friction = -1 is outside"),
        ({"worlds": [{"latency": 5000}]}, ValueError, r"^worlds\[0\]: latency = 5000 is outside"),
        ({"worlds": [{"latency": -1}]}, TypeError, r"latency"),
        ({"feedforward": True}, ValueError, r"^worlds\[0\]: .*feed-forward"),
        ({"frictoin": 0.5}, TypeError, r"frictoin"),
        ({"action": "torques"}, ValueError, r"^action must be 'offsets' or 'absolute'"),
        ({"substeps": 0}, ValueError, r"^substeps = 0"),
        ({"worlds": [3]}, TypeError, r"worlds\[0\]"),
        ({"initial_state": 1}, TypeError, r"initial_state"),
    ],
)
def test_bad_settings_are_refused(kwargs, error, message):
    with pytest.raises(error, match=message):
        hexapod.Batch(**{**SHORT, **kwargs})


def test_bad_actions_are_refused_and_nothing_steps():
    batch = hexapod.Batch(2, **SHORT)
    with pytest.raises(ValueError, match=r"actions must have shape \(2, 18\)"):
        batch.step(np.zeros((3, 18)))
    bad = np.zeros((2, 18))
    bad[1, 4] = np.nan
    with pytest.raises(ValueError, match="world 1 at joint 4 is NaN"):
        batch.step(bad)
    assert (batch.observation()["steps"] == 0).all()
    # An inactive world's action is not read.
    batch.step(bad, mask=[True, False])
    assert batch.observation()["steps"].tolist() == [1, 0]
    with pytest.raises(ValueError, match="mask has 1 values for 2 worlds"):
        batch.reset([True])
    with pytest.raises(IndexError):
        batch.state(2)


def test_an_initial_state_starts_the_world_there():
    sim = hexapod.Simulation(engine="native")
    sim.hold(hexapod.Robot().standing_pose(), 0.1)
    state = sim.state()
    batch = hexapod.Batch([{"initial_state": state}], **SHORT)
    assert np.array_equal(batch.observation()["q"][0], sim.sensors()["q"])


def test_the_gil_is_released_while_stepping():
    batch = hexapod.Batch(8, substeps=2000, **SHORT)
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    thread = threading.Thread(target=tick)
    thread.start()
    try:
        start = time.perf_counter()
        batch.step(np.zeros((8, 18)))
        end = time.perf_counter()
    finally:
        stop.set()
        thread.join()
    during = [t for t in ticks if start < t < end]
    assert end - start > 0.02 and len(during) >= 5, (end - start, len(during))
