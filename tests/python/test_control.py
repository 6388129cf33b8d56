"""The simulation under the user's control from Python: state, copies and pickles, pushes,
payloads, controllers, batch modes, and the bridges to the dynamics."""

import copy
import pickle

import numpy as np
import pytest

import hexapod

ENGINES = ["rapier", "native"]


def swinging(robot, k):
    """Joint targets swinging around the standing pose at step k."""
    stand = robot.standing_pose()
    return stand + 0.25 * np.sin(9e-3 * k + np.arange(18))


def run(sim, robot, start, stop):
    """Steps k = start..stop-1 and the sensors after each."""
    out = []
    for k in range(start, stop):
        sim.step(swinging(robot, k))
        out.append(sim.sensors())
    return out


def same(a, b):
    for x, y in zip(a, b, strict=True):
        for key in x:
            assert np.array_equal(x[key], y[key]), key


@pytest.mark.parametrize("engine", ENGINES)
def test_state_round_trip_copy_and_pickle_resume_bit_identically(engine):
    robot = hexapod.Robot()
    sim = hexapod.Simulation(robot, engine=engine)
    run(sim, robot, 0, 200)
    sim.apply_wrench([0.0, 2.0, 0.0], duration=0.03)
    state = sim.state()
    twin = copy.deepcopy(sim)
    pickled = pickle.loads(pickle.dumps(sim))
    first = run(sim, robot, 200, 350)
    sim.set_state(state)
    same(run(sim, robot, 200, 350), first)
    same(run(twin, robot, 200, 350), first)
    # The engine's warm start (Rapier's whole world) pickles with the simulation.
    same(run(pickled, robot, 200, 350), first)
    for back in (pickle.loads(pickle.dumps(state)), hexapod.SimState.from_json(state.to_json())):
        assert back.time == state.time
        assert np.array_equal(back.q, state.q) and np.array_equal(back.v, state.v)
        sim.set_state(back)
        same(run(sim, robot, 200, 350), first)
    with pytest.raises(hexapod.ConfigError, match="not a simulation state"):
        hexapod.SimState.from_bytes(state.to_bytes()[:100])


@pytest.mark.parametrize("engine", ENGINES)
def test_reset_to_and_sensors_to_state(engine):
    sim = hexapod.Simulation(engine=engine)
    q, v = hexapod.sensors_to_state(sim.sensors())
    assert q.shape == (25,) and v.shape == (24,)
    q[2] = 0.4
    q[3:7] = hexapod.rpy_to_quaternion(0.1, -0.2, 0.3)
    v[0] = 0.3
    sim.reset_to(q, v)
    q2, v2 = hexapod.sensors_to_state(sim.sensors())
    np.testing.assert_allclose(q2, q, atol=1e-9)
    np.testing.assert_allclose(v2, v, atol=1e-9)
    np.testing.assert_allclose(hexapod.quaternion_to_rpy(q2[3:7]), (0.1, -0.2, 0.3), atol=1e-12)
    assert not sim.sensors()["contact"].any()
    bad = q.copy()
    bad[3] = 3.0
    with pytest.raises(ValueError, match="unit quaternion"):
        sim.reset_to(bad, v)
    # The Newton-Euler torques of a sensed state need no hand rotation.
    dynamics = hexapod.Dynamics(sim.robot)
    tau = dynamics.rnea(q2, v2, np.zeros(24))
    assert np.isfinite(tau).all()


@pytest.mark.parametrize("engine", ENGINES)
def test_a_push_in_flight_changes_the_momentum_by_its_impulse(engine):
    robot = hexapod.Robot()
    sim = hexapod.Simulation(robot, engine=engine)
    q, v = hexapod.sensors_to_state(sim.sensors())
    q[2] = 2.0
    sim.reset_to(q, v)
    mass = robot.total_mass
    dynamics = hexapod.Dynamics(robot)

    def momentum():
        q, v = hexapod.sensors_to_state(sim.sensors())
        return dynamics.centroidal(q, v, np.zeros(24))["linear_momentum"]

    before = momentum()
    sim.apply_wrench([5.0, -10.0, 0.0], duration=0.1)
    for _ in range(100):
        sim.step(robot.standing_pose())
    change = momentum() - before - np.array([0.0, 0.0, -9.81 * mass * 0.1])
    np.testing.assert_allclose(change, [0.5, -1.0, 0.0], rtol=0, atol=0.02 * np.hypot(0.5, 1.0))
    with pytest.raises(ValueError, match="body"):
        sim.apply_wrench([1.0, 0, 0], duration=0.1, body="leg9_tibia")


def test_a_python_controller_reproduces_the_walk_and_commands_torques():
    walk = dict(duration=0.6, settle_time=0.1, engine="native")
    own = hexapod.rollout(**walk)
    calls = []

    def follow(s):
        calls.append(s["time"])
        return {"targets": s["gait_targets"], "feedforward": s["gait_feedforward"]}

    mine = hexapod.rollout(controller=follow, **walk)
    assert len(calls) == 600
    # A callable that only watches (None: the walk's own command) changes nothing either.
    watched = hexapod.rollout(controller=lambda s: None, **walk)
    for key in ("q", "torque", "normal_force", "base_position", "feedforward"):
        assert np.array_equal(mine[key], own[key]), key
        assert np.array_equal(watched[key], own[key]), key
    slow = []
    hexapod.rollout(controller=lambda s: slow.append(1) or s["gait_targets"],
                    control_rate=100.0, **walk)
    assert len(slow) == 60
    limp = hexapod.rollout(controller=lambda s: {"torques": np.zeros(18)}, **walk)
    assert limp["base_position"][-1, 2] < own["base_position"][-1, 2]

    def broken(s):
        raise KeyError("mine")

    with pytest.raises(KeyError, match="mine"):
        hexapod.rollout(controller=broken, **walk)
    with pytest.raises(ValueError, match="unknown key 'target'"):
        hexapod.rollout(controller=lambda s: {"target": 1}, **walk)
    with pytest.raises(ValueError, match="or None"):
        hexapod.rollout(controller=lambda s: {"feedforward": np.zeros(18)}, **walk)
    # A vector that is not float64 or not contiguous is converted, not read directly.
    follow_slice = hexapod.rollout(
        controller=lambda s: np.repeat(s["gait_targets"], 2)[::2], **walk)
    as_float32 = hexapod.rollout(
        controller=lambda s: s["gait_targets"].astype(np.float32), **walk)
    assert follow_slice["target"].shape == as_float32["target"].shape == own["target"].shape


def test_pushes_in_a_walk_are_in_its_arrays_and_summary():
    walk = hexapod.rollout(duration=0.5, settle_time=0.1, engine="native",
                           pushes=[{"time": 0.2, "duration": 0.1, "force": [0.0, 3.0, 0.0]}])
    pushed = walk["external_force"][:, 1] > 0
    assert pushed.sum() == 100
    assert walk["time"][pushed][0] == pytest.approx(0.201)
    assert walk["summary"]["pushes"][0]["time"] == 0.2
    with pytest.raises(ValueError, match="pushes"):
        hexapod.rollout(duration=0.1, pushes=[{"time": 0.0, "duration": 1.0}])


def test_payload_sweep_and_batch_modes():
    robot = hexapod.Robot()
    heavy = robot.with_payload(0.5, [0.0, 0.0, 0.01])
    assert heavy.total_mass == pytest.approx(robot.total_mass + 0.5)
    assert "0.5" in heavy.urdf or heavy.urdf != robot.urdf
    # The payload is in the URDF itself: the robot read back from it is as heavy.
    assert hexapod.Robot.from_urdf_string(heavy.urdf).total_mass == heavy.total_mass
    configs = [dict(duration=0.2, settle_time=0.1, engine="native", robot=r)
               for r in (robot, heavy)]
    configs.append(dict(duration=0.2, step_time=-1.0))
    results = hexapod.rollout_batch(configs, keep="summary", errors="return")
    assert [type(r) for r in results[:2]] == [dict, dict]
    assert "q" not in results[0] and results[0]["steps"] == 200
    assert results[1]["weight"] > results[0]["weight"]
    assert isinstance(results[2], ValueError) and "configs[2]" in str(results[2])
    with pytest.raises(ValueError, match="configs\\[2\\]"):
        hexapod.rollout_batch(configs)
    for bad in (robot.with_payload, robot.with_mass_scale, robot.with_joint_effort):
        with pytest.raises(ValueError):
            bad(-1.0)
    assert robot.with_joint_effort(3.0).effort_limits.max() == 3.0


@pytest.mark.parametrize("engine", ENGINES)
def test_rollout_sequence_equals_stepping_and_batches(engine):
    robot = hexapod.Robot()
    targets = np.array([swinging(robot, k) for k in range(120)])
    feedforward = 0.05 * np.sin(np.arange(120 * 18).reshape(120, 18))
    sim = hexapod.Simulation(robot, engine=engine)
    start = sim.state()
    out = hexapod.rollout_sequence(robot, targets=targets, feedforward=feedforward,
                                   initial_state=start, engine=engine)
    assert out["q"].shape == (120, 18) and out["normal_force"].shape == (120, 6, 3)
    for k in range(120):
        sim.step(targets[k], feedforward[k])
        s = sim.sensors()
        for key in ("q", "torque", "base_position", "normal_force"):
            assert np.array_equal(out[key][k], s[key]), (k, key)
    # Batched: one sequence from three states, and three sequences from one.
    sim.reset()
    states = []
    for _ in range(3):
        sim.hold(robot.standing_pose(), 0.05)
        states.append(sim.state())
    many = hexapod.rollout_sequence(robot, targets=targets, initial_state=states, engine=engine)
    assert many["q"].shape == (3, 120, 18)
    alone = hexapod.rollout_sequence(robot, targets=targets, initial_state=states[1],
                                     engine=engine)
    assert np.array_equal(many["q"][1], alone["q"])
    three = hexapod.rollout_sequence(robot, torques=np.zeros((3, 40, 18)), engine=engine)
    assert three["base_position"].shape == (3, 40, 3)
    bad = targets.copy()
    bad[7, 0] = 10.0
    with pytest.raises(ValueError, match="sequence 0, step 7"):
        hexapod.rollout_sequence(robot, targets=bad, engine=engine)
    with pytest.raises(ValueError, match="one of the two"):
        hexapod.rollout_sequence(robot, engine=engine)


def test_a_force_distributor_pickles_and_copies_with_its_settings():
    robot = hexapod.Robot()
    for fd in (hexapod.ForceDistributor(mu=0.6, f_max=20.0, weights=[1, 2, 1, 1, 2, 1]),
               hexapod.ForceDistributor(objective="torque", torque_limit=1.5,
                                        regularization=1e-5, friction="pyramid")):
        back = pickle.loads(pickle.dumps(fd))
        twin = copy.deepcopy(fd)
        assert repr(back) == repr(fd) and back.settings == fd.settings
        args = (robot, robot.standing_pose(), [0, 0, 0.14, 0, 0, 0], [True] * 6)
        np.testing.assert_array_equal(back.solve_robot(*args)["forces"],
                                      fd.solve_robot(*args)["forces"])
        np.testing.assert_array_equal(twin.solve_robot(*args)["forces"],
                                      fd.solve_robot(*args)["forces"])


def test_errors_are_typed_under_hexapod_error():
    robot = hexapod.Robot()
    for name in ("ConfigError", "UnreachableError", "JointLimitError", "DivergenceError"):
        cls = getattr(hexapod, name)
        assert issubclass(cls, hexapod.HexapodError) and issubclass(cls, ValueError)
        assert cls.__module__ == "hexapod"
    assert issubclass(hexapod.DivergenceError, RuntimeError)
    far = robot.fk(robot.standing_pose(), frame="body")
    far[0] *= 3.0
    with pytest.raises(hexapod.UnreachableError, match="unreachable"):
        robot.ik(far, frame="body")
    with pytest.raises(hexapod.UnreachableError, match="row 1"):
        robot.ik(np.stack([far * 0 + robot.fk(robot.standing_pose(), frame="body"), far]),
                 frame="body")
    sim = hexapod.Simulation()
    target = robot.standing_pose()
    target[1] = 10.0
    with pytest.raises(hexapod.JointLimitError, match="target of joint 1"):
        sim.step(target)
    with pytest.raises(hexapod.ConfigError, match="friction"):
        hexapod.Simulation(friction=-1.0)
    with pytest.raises(hexapod.ConfigError):
        robot.with_payload(-1.0)
    q, v = hexapod.sensors_to_state(sim.sensors())
    v[0] = 1e3
    sim.reset_to(q, v)
    with pytest.raises(hexapod.DivergenceError, match="diverged"):
        sim.step(robot.standing_pose())
    results = hexapod.rollout_batch([{"duration": 0.1, "friction": -1.0}], errors="return")
    assert isinstance(results[0], hexapod.ConfigError)


def test_batch_ik_can_mask_the_rows_it_cannot_solve():
    robot = hexapod.Robot()
    feet = robot.fk(robot.standing_pose(), frame="body")
    far = feet.copy()
    far[2] *= 3.0
    batch = np.stack([feet, far, feet])
    q, ok = robot.ik(batch, on_error="mask")
    assert q.shape == (3, 18) and ok.dtype == bool
    assert ok.tolist() == [True, False, True]
    np.testing.assert_allclose(q[0], robot.ik(feet), atol=1e-12)
    assert np.isnan(q[1]).all()
    q1, ok1 = robot.ik(far, on_error="mask")
    assert ok1 is False and np.isnan(q1).all()
    with pytest.raises(hexapod.UnreachableError, match="row 1"):
        robot.ik(batch)
    with pytest.raises(ValueError, match="on_error"):
        robot.ik(batch, on_error="skip")


def test_misuse_of_sequences_and_controllers_is_refused():
    with pytest.raises(ValueError, match="at least one sequence"):
        hexapod.rollout_sequence(targets=np.zeros((0, 5, 18)), initial_state=[])

    walk = dict(duration=0.01, settle_time=0.0, engine="native")
    # A view's own dtype is the controller's business (it keeps it in the dict): the buffer
    # behind it is refilled the same, and the walk is the one of a controller that leaves the
    # arrays alone.
    def retype_view(s):
        s["q"].dtype = np.float32
        return s["gait_targets"].copy()

    polite = hexapod.rollout(controller=lambda s: s["gait_targets"].copy(), **walk)
    np.testing.assert_array_equal(hexapod.rollout(controller=retype_view, **walk)["q"],
                                  polite["q"])

    # The buffer behind the views, reached through `base`, is checked before every refill.
    def retype_buffer(s):
        s["gait_targets"].base.dtype = np.float32
        return np.zeros(18)

    with pytest.raises(ValueError, match="changed an array"):
        hexapod.rollout(controller=retype_buffer, **walk)
    heavy = hexapod.rollout(config="duration = 0.01\nsettle_time = 0.0\n[robot]\npayload_mass = 0.5\n")
    plain = hexapod.rollout(config="duration = 0.01\nsettle_time = 0.0\n")
    assert heavy["weight"] == pytest.approx(plain["weight"] + 0.5 * 9.81)
