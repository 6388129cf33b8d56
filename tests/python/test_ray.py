"""Tests of `hexapod.ray` on a real local Ray instance (two CPUs, not local mode): walks as Ray
tasks equal to `hexapod.rollout` run here, errors returned per config as `rollout_batch`
returns them, configs and results through pickle, and a tiny Tune search over the gait with
the stall-torque constraint."""

import pickle

import numpy as np
import pytest

import hexapod

ray = pytest.importorskip("ray")
hexapod_ray = pytest.importorskip("hexapod.ray")  # after ray: it needs it

WALK = dict(duration=0.5, engine="native")
CONFIGS = [
    dict(WALK, gait="tripod"),
    dict(WALK, gait="ripple", step_length=0.03, friction=0.6),
    dict(WALK, gait="tetrapod", step_time=1.5, robot=hexapod.Robot().with_payload(0.5)),
]


@pytest.fixture(scope="module", autouse=True)
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False)
    yield
    ray.shutdown()


def test_tasks_give_the_walks_run_here():
    summaries = hexapod_ray.map_rollouts(CONFIGS)
    assert len(summaries) == len(CONFIGS)
    for config, summary in zip(CONFIGS, summaries):
        np.testing.assert_equal(summary, hexapod.rollout(**config)["summary"])
    (walk,) = hexapod_ray.map_rollouts(CONFIGS[:1], keep="all")
    np.testing.assert_equal(walk, hexapod.rollout(**CONFIGS[0]))


def test_errors_are_returned_per_config_as_rollout_batch_returns_them():
    configs = [CONFIGS[0], dict(WALK, step_time=-1.0), dict(WALK, bogus=1)]
    results = hexapod_ray.map_rollouts(configs)
    expected = hexapod.rollout_batch(configs, keep="summary", errors="return")
    np.testing.assert_equal(results[0], expected[0])
    assert isinstance(results[1], hexapod.ConfigError)
    assert isinstance(results[2], TypeError)
    for result, batch in zip(results[1:], expected[1:]):
        assert type(result) is type(batch) and str(result) == str(batch)
    assert str(results[1]).startswith("configs[1]: ") and "step_time" in str(results[1])
    with pytest.raises(ValueError, match="keep"):
        hexapod_ray.map_rollouts(configs, keep="none")


def test_configs_and_results_pickle():
    for config in CONFIGS:
        back = pickle.loads(pickle.dumps(config))
        walk = hexapod.rollout(**back)["summary"]
        np.testing.assert_equal(walk, hexapod.rollout(**config)["summary"])
    results = hexapod_ray.map_rollouts([CONFIGS[0], dict(WALK, step_time=-1.0)])
    summary, error = pickle.loads(pickle.dumps(results))
    np.testing.assert_equal(summary, results[0])
    assert type(error) is hexapod.ConfigError and str(error) == str(results[1])
    objective = hexapod_ray.gait_objective(CONFIGS[1])
    assert pickle.loads(pickle.dumps(objective)) == objective


def test_gait_objective_figures():
    config = dict(WALK, gait="tripod", step_time=1.0)
    figures = hexapod_ray.gait_objective(config)
    summary = hexapod.rollout(**config)["summary"]
    assert figures["distance"] == summary["distance"] > 0
    assert figures["energy"] == summary["energy"] > 0
    assert figures["distance_per_joule"] == summary["distance"] / summary["energy"]
    assert figures["torque_ratio"] == np.max(summary["peak_torque"] / summary["stall_torque"])
    assert figures["stability_margin"] == summary["stability_margin"]
    assert figures["feasible"] is True and figures["score"] == figures["distance_per_joule"]


def test_a_tiny_tune_search_keeps_the_stall_constraint(tmp_path):
    tune = pytest.importorskip("ray.tune")
    # At 1 N.m of stall torque the tripod walk's peak is over it (about 1.04 N.m), the ripple
    # and wave walks' under it (about 0.65 N.m).
    robot = hexapod.Robot().with_joint_effort(1.0)
    tuner = tune.Tuner(
        hexapod_ray.gait_objective,
        param_space=dict(WALK, robot=robot, gait=tune.grid_search(["tripod", "ripple", "wave"])),
        tune_config=tune.TuneConfig(metric="score", mode="max"),
        run_config=tune.RunConfig(storage_path=str(tmp_path), verbose=0),
    )
    results = tuner.fit()
    assert not results.errors
    trials = {r.config["gait"]: r.metrics for r in results}
    assert sorted(trials) == ["ripple", "tripod", "wave"]
    for metrics in trials.values():
        assert metrics["feasible"] == (metrics["torque_ratio"] <= 1.0)
        penalty = -metrics["torque_ratio"]
        expected = metrics["distance_per_joule"] if metrics["feasible"] else penalty
        assert metrics["score"] == expected
    assert not trials["tripod"]["feasible"] and trials["tripod"]["score"] < -1.0
    assert trials["ripple"]["feasible"] and trials["wave"]["feasible"]
    best = results.get_best_result()
    assert best.metrics["score"] == max(m["score"] for m in trials.values())
    assert best.metrics["feasible"] and best.config["gait"] != "tripod"
    again = hexapod_ray.gait_objective(best.config)
    assert again == {key: best.metrics[key] for key in again}
