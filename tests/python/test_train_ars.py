"""Smoke test of examples/train_ars.py (ARS on hexapod.gym.WalkVectorEnv): tiny settings
write the learning curve's PNG and the policy, the curve has one finite point per iteration,
the same seed gives the same curve and policy, and an episode's figures stop at its end
(the vector env's autoreset adds nothing): they equal WalkEnv's episodes, a fall included."""

import importlib.util
import pathlib

import numpy as np
import pytest

pytest.importorskip("gymnasium")
pytest.importorskip("matplotlib")

from hexapod.gym import WalkEnv, WalkVectorEnv  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def ars():
    spec = importlib.util.spec_from_file_location("train_ars", ROOT / "examples" / "train_ars.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def tiny(tmp_path, name, seed=0):
    return [
        "--iterations", "2", "--directions", "2", "--top", "1", "--episode-time", "0.3",
        "--resample-every", "1", "--eval-episodes", "2", "--eval-long", "0.5",
        "--seed", str(seed), "--plot", str(tmp_path / f"{name}.png"),
        "--out", str(tmp_path / "policies" / f"{name}.npz"), "--quiet",
    ]


def test_tiny_training_writes_the_curve_and_the_policy_and_repeats_for_a_seed(ars, tmp_path, capsys):
    first = ars.main(tiny(tmp_path, "a"))
    png = (tmp_path / "a.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    saved = np.load(tmp_path / "policies" / "a.npz")
    assert saved["M"].shape == (18, 58) and saved["obs_mean"].shape == saved["obs_std"].shape == (57,)
    assert np.array_equal(saved["M"], first["M"]) and np.isfinite(saved["M"]).all()
    curve = first["curve"]
    for key in ("perturbations", "policy", "baseline", "steps"):
        assert curve[key].shape == (2,) and np.isfinite(curve[key]).all(), key
        assert np.array_equal(saved[f"curve_{key}"], curve[key]), key
    assert curve["steps"][0] == 4 * 15 and curve["steps"][1] == 2 * curve["steps"][0], "4 worlds of 15 periods"
    assert curve["baseline"][0] == curve["policy"][0], "the policy starts as the plain gait"
    assert np.any(first["M"] != 0.0), "the policy moved"
    out = capsys.readouterr().out
    assert "| nominal | plain gait | 1 |" in out and "| randomized | ARS policy | 2 |" in out
    for rows in first["table"].values():
        for r in rows.values():
            assert np.isfinite(r["returns"]).all() and np.isfinite(r["distance"]).all()

    again = ars.main(tiny(tmp_path, "b"))
    for key in ("perturbations", "policy", "baseline", "steps"):
        assert np.array_equal(again["curve"][key], curve[key]), key
    assert np.array_equal(again["M"], first["M"]) and np.array_equal(again["obs_std"], first["obs_std"])
    other = ars.main(tiny(tmp_path, "c", seed=1))
    assert not np.array_equal(other["M"], first["M"]), "another seed, other directions"


def test_an_episode_stops_at_its_end_as_in_the_single_env(ars):
    # World 1's bias tilts the body over early (a termination, then the vector env's
    # autoreset while world 0 walks on to its time limit).
    settings = {"settle_time": 0.2, "control_rate": 100.0, "episode_time": 0.6, "max_tilt": 0.1}
    rng = np.random.default_rng(0)
    policies = rng.normal(0.0, 0.002, (2, 18, 58))
    policies[1, 1:9:3, 57] += 0.3
    policies[1, 10:18:3, 57] -= 0.3
    mean, std = rng.normal(0.0, 0.1, 57), np.ones(57)
    expected = []
    for i in range(2):
        env = WalkEnv(world_index=i, **settings)
        obs, _ = env.reset(seed=5 + i)
        total, length, energy = 0.0, 0, 0.0
        while True:
            features = np.append((obs - mean) / std, 1.0)
            action = np.clip(policies[i] @ features, -0.3, 0.3).astype(np.float32)
            obs, reward, terminated, truncated, info = env.step(action)
            total, length = total + reward, length + 1
            energy += info["energy"]
            if terminated or truncated:
                break
        expected.append((total, length, energy, terminated))
    assert expected[0][1] == 60 and not expected[0][3], expected[0]
    assert expected[1][3] and expected[1][1] < 30, expected[1]
    env = WalkVectorEnv(2, **settings)
    returns, lengths, _, energy, fell, seen = ars.run_episodes(
        env, policies, mean, std, 5, 0.3, record=np.array([False, True])
    )
    for i, (total, length, joules, terminated) in enumerate(expected):
        assert returns[i] == pytest.approx(total, rel=1e-12, abs=1e-9), i
        assert lengths[i] == length and bool(fell[i]) == terminated, i
        assert energy[i] == pytest.approx(joules, rel=1e-12), i
    assert len(seen) == expected[1][1], "world 1's observations until its fall, none after"
