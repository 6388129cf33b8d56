"""Tests of `hexapod.gym`: Gymnasium's own env checker, the spaces, seeds that reproduce
episodes exactly, the vector env against gymnasium's SyncVectorEnv over single envs (the same
numbers, autoreset included), randomization that does what it says, and the ends of an
episode."""

import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

import hexapod  # noqa: E402
import hexapod.gym  # noqa: E402
from hexapod.gym import OBSERVATION_NAMES, Randomization, WalkEnv, WalkVectorEnv  # noqa: E402

FAST = {"settle_time": 0.2, "control_rate": 100.0}
NOISY = Randomization(
    friction=(0.5, 1.0),
    payload_mass=(0.0, 0.4),
    payload_com=((-0.01, -0.01, 0.0), (0.01, 0.01, 0.02)),
    servo_gain=(0.8, 1.2),
    stall_torque=(0.8, 1.2),
    latency=(0, 3),
    angle_noise=0.005,
    rate_noise=0.05,
)


def test_the_env_passes_gymnasiums_checker():
    env = WalkEnv(**FAST, randomization=NOISY)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)


def test_registered_env_and_vector_env():
    env = gymnasium.make("hexapod/Walk-v0", **FAST)
    assert isinstance(env.unwrapped, WalkEnv)
    envs = gymnasium.make_vec("hexapod/Walk-v0", num_envs=3, vectorization_mode="vector_entry_point", **FAST)
    assert isinstance(envs.unwrapped, WalkVectorEnv) and envs.num_envs == 3
    observations, _ = envs.reset(seed=0)
    assert observations.shape == (3, 57) and observations.dtype == np.float32


def test_spaces_have_their_dtype_and_bounds():
    env = WalkEnv(**FAST)
    assert env.action_space.dtype == np.float32 and env.action_space.shape == (18,)
    assert np.all(env.action_space.high == np.float32(0.3)) and np.all(env.action_space.low == -np.float32(0.3))
    space = env.observation_space
    assert space.dtype == np.float32 and space.shape == (len(OBSERVATION_NAMES),) == (57,)
    assert np.isfinite(space.low).all() and np.isfinite(space.high).all()
    contacts = [i for i, n in enumerate(OBSERVATION_NAMES) if n.startswith("contact_")]
    assert space.low[contacts].tolist() == [0.0] * 6 and space.high[contacts].tolist() == [1.0] * 6
    observation, _ = env.reset(seed=1)
    assert observation in space and observation[contacts].tolist() == [1.0] * 6
    # Standing level: the quaternion's w is 1, the gait's command forward.
    assert observation[OBSERVATION_NAMES.index("orientation_w")] == pytest.approx(1.0, abs=1e-4)
    assert observation[OBSERVATION_NAMES.index("command_forward")] > 0.0
    absolute = WalkEnv(action="absolute", **FAST)
    lower, upper = absolute._task.batch.joint_limits
    assert np.allclose(absolute.action_space.low, lower[0]) and np.allclose(absolute.action_space.high, upper[0])


def run(env, seed, steps, actions):
    observation, _ = env.reset(seed=seed)
    rows = [observation]
    for k in range(steps):
        observation, reward, terminated, truncated, _ = env.step(actions[k])
        rows.append(np.append(observation, [reward, terminated, truncated]))
    return np.array(rows[1:])


def test_seeds_reproduce_episodes_exactly():
    actions = np.random.default_rng(0).uniform(-0.1, 0.1, (40, 18)).astype(np.float32)
    env = WalkEnv(**FAST, randomization=NOISY)
    a = run(env, 3, 40, actions)
    b = run(env, 3, 40, actions)
    c = run(WalkEnv(**FAST, randomization=NOISY), 3, 40, actions)
    assert np.array_equal(a, b) and np.array_equal(a, c)
    assert not np.array_equal(a, run(env, 4, 40, actions)), "another seed, other noise"


def test_the_vector_env_equals_sync_vector_env_over_single_envs():
    n, steps = 3, 30
    settings = {**FAST, "randomization": NOISY, "episode_time": 0.1}
    ours = WalkVectorEnv(n, **settings)
    theirs = gymnasium.vector.SyncVectorEnv(
        [lambda i=i: WalkEnv(world_index=i, **settings) for i in range(n)]
    )
    actions = np.random.default_rng(1).uniform(-0.2, 0.2, (steps, n, 18)).astype(np.float32)
    a, _ = ours.reset(seed=10)
    b, _ = theirs.reset(seed=10)
    assert np.array_equal(a, b)
    ends = 0
    for k in range(steps):
        mine = ours.step(actions[k])
        sync = theirs.step(actions[k])
        for x, y in zip(mine[:4], sync[:4]):
            assert np.array_equal(x, y), k
        assert mine[4].keys() == sync[4].keys() == {"position", "_position", "energy", "_energy"}
        for key in mine[4]:
            assert np.array_equal(mine[4][key], sync[4][key]), (k, key)
        ends += mine[3].sum()
    assert ends >= n, "episodes of 0.1 s ended (truncated) and were reset"


def test_randomization_changes_what_it_says():
    masses = (0.3, 0.6)
    env = WalkVectorEnv(4, **FAST, randomization={"payload_mass": masses, "friction": (0.3, 0.4), "latency": (2, 2)})
    batch = env._task.batch
    weight = batch.observation()["normal_forces"].sum(axis=1)
    robot = hexapod.Robot()
    payload = weight / 9.81 - robot.total_mass
    assert ((payload > masses[0] * 0.98) & (payload < masses[1] * 1.02)).all(), payload
    assert len(set(np.round(payload, 6))) == 4, "each world its own draw"
    # The same seed and index, the same draws.
    again = WalkVectorEnv(4, **FAST, randomization={"payload_mass": masses, "friction": (0.3, 0.4), "latency": (2, 2)})
    assert np.array_equal(again._task.batch.observation()["normal_forces"], batch.observation()["normal_forces"])
    other = WalkVectorEnv(4, **FAST, randomization_seed=1, randomization={"payload_mass": masses})
    assert not np.array_equal(other._task.batch.observation()["normal_forces"], batch.observation()["normal_forces"])
    draw = Randomization(friction=(0.3, 0.4), stall_torque=(0.5, 0.5), latency=(2, 2)).draw(np.random.default_rng(0), {})
    assert 0.3 <= draw["friction"] <= 0.4 and draw["stall_torque_scale"] == 0.5 and draw["latency"] == 2
    weak = WalkEnv(**FAST, randomization={"stall_torque": (0.5, 0.5)})
    assert np.allclose(weak._task.batch.stall_torques, 0.75)


def test_a_fall_terminates_and_time_truncates():
    env = WalkEnv(**FAST, episode_time=0.05)
    env.reset(seed=0)
    ends = [env.step(np.zeros(18, dtype=np.float32))[2:4] for _ in range(5)]
    assert ends == [(False, False)] * 4 + [(False, True)]
    push = [{"time": 0.01, "duration": 0.1, "force": [0.0, 60.0, 0.0], "point": [0.0, 0.0, 0.05]}]
    env = WalkEnv(**FAST, pushes=push)
    env.reset(seed=0)
    for k in range(200):
        _, reward, terminated, truncated, _ = env.step(np.zeros(18, dtype=np.float32))
        if terminated:
            break
    assert terminated and not truncated, k


def test_walking_the_gait_earns_more_than_standing_still():
    periods = 300
    env = WalkEnv(**FAST, episode_time=3.0)
    env.reset(seed=0)
    walked = sum(env.step(np.zeros(18, dtype=np.float32))[1] for _ in range(periods))
    # The same command, the robot held in its standing pose.
    stand = WalkEnv(**FAST, episode_time=3.0, action="absolute")
    stand.reset(seed=0)
    pose = stand._task.batch.observation()["targets"][0].astype(np.float32)
    stood = sum(stand.step(pose)[1] for _ in range(periods))
    assert walked > stood + 0.25 * periods, (walked, stood)
    assert abs(stood) < 0.1 * periods, stood


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"action": "torque"}, "action must be"),
        ({"max_offset": -1.0}, "max_offset = -1.0 is outside"),
        ({"control_rate": 5000.0}, "faster than the simulation"),
        ({"friction": -1.0}, r"worlds\[0\]: friction = -1"),
    ],
)
def test_bad_settings_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        WalkEnv(**{**FAST, **kwargs})
