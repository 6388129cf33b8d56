"""`hexapod.LogWriter`: the walk's MCAP log written from a simulation stepped in Python, read
back with `hexapod.read_log` and with the `mcap` package (decoded from its own schemas), with
the same topics and schemas as `walk`'s, so that the layout's paths resolve on it too; and its
errors, and a writer dropped unclosed still finishing its file."""

import gc
import json
from pathlib import Path

import numpy as np
import pytest
from foxglove_form import evaluate, read_decoded, split_path

import hexapod

ROOT = Path(__file__).resolve().parents[2]
TOPICS = {
    "/tf", "/scene", "/robot_description", "/joint_states", "/foot_forces", "/distributor",
    "/newton_euler", "/base", "/base_twist", "/gait", "/external_force", "/events",
}
STEPS = 400


def swinging(robot, k):
    """Joint targets swinging around the standing pose at step k."""
    return robot.standing_pose() + 0.2 * np.sin(0.01 * k + np.arange(18))


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """A 0.4 s swing of the legs stepped in Python and logged; the log and what was sent."""
    path = tmp_path_factory.mktemp("writer") / "mine.mcap"
    robot = hexapod.Robot()
    sim = hexapod.Simulation(robot, engine="native")
    sent = []
    with hexapod.LogWriter(path, robot, config={"controller": "swinging"}) as log:
        log.record(sim)
        for k in range(STEPS):
            targets = swinging(robot, k)
            sim.step(targets)
            log.record(sim, targets=targets, cycle_phase=(k % 100) / 100)
            sent.append((sim.sensors(), targets))
    return path, sent


def test_read_log_gives_what_was_recorded(written):
    path, sent = written
    got = hexapod.read_log(path)
    # 250 Hz at 1 ms steps: every fourth step, its last included.
    rows = [sent[k] for k in range(3, STEPS, 4)]
    assert got["complete"] is True and got["q"].shape == (len(rows), 18)
    f32 = lambda a: np.asarray(a).astype(np.float32).astype(np.float64)  # noqa: E731
    assert np.array_equal(got["time"], np.round([s["time"] * 1e9 for s, _ in rows]) / 1e9)
    assert np.array_equal(got["q"], f32([s["q"] for s, _ in rows]))
    assert np.array_equal(got["target"], f32([t for _, t in rows]))
    assert np.array_equal(got["normal_force"], f32([s["normal_force"] for s, _ in rows]))
    assert np.array_equal(got["stance"], [s["contact"] for s, _ in rows])
    assert np.isnan(got["predicted_force"]).all() and np.isnan(got["newton_euler_torque"]).all()
    assert got["config"]["controller"] == "swinging"
    assert got["config"]["output"] == {"log_rate": 250.0, "scene_rate": 50.0}
    assert got["summary"] == {"steps": STEPS}
    assert got["urdf"] == hexapod.Robot().urdf


def test_the_log_has_walks_topics_and_the_layout_reads_it(written):
    path, _ = written
    summary, messages, _, _, _ = read_decoded(path)
    assert {c.topic for c in summary.channels.values()} == TOPICS
    assert messages["/tf"][0][0] == 0 and messages["/scene"][0][0] == 0
    assert len(messages["/tf"]) == STEPS // 20 + 1
    layout = json.loads((ROOT / "assets" / "foxglove-layout.json").read_text())
    for panel, config in layout["configById"].items():
        for entry in config.get("paths", []):
            topic, parts = split_path(entry["value"])
            for _, _, message in messages[topic]:
                value = evaluate(message, parts, entry["value"])
                assert isinstance(value, float), (panel, entry["value"])


def test_writer_errors(tmp_path):
    with pytest.raises(ValueError, match="log_rate"):
        hexapod.LogWriter(tmp_path / "a.mcap", log_rate=0)
    with pytest.raises(ValueError, match="time_step"):
        hexapod.LogWriter(tmp_path / "a.mcap", time_step=-1)
    with pytest.raises(ValueError, match="no/such/dir"):
        hexapod.LogWriter(tmp_path / "no" / "such" / "dir" / "a.mcap")
    with pytest.raises(TypeError):
        hexapod.LogWriter(tmp_path / "a.mcap", config={"x": object()})
    with pytest.raises(ValueError, match="JSON"):
        hexapod.LogWriter(tmp_path / "a.mcap", config={"x": float("nan")})
    assert not list(tmp_path.glob("a.mcap*"))
    log = hexapod.LogWriter(tmp_path / "b.mcap")
    with pytest.raises(ValueError, match="time step of 0.001 s; this simulation .* 0.002 s"):
        log.record(hexapod.Simulation(time_step=0.002))
    sim = hexapod.Simulation()
    sim.step(sim.sensors()["q"])
    with pytest.raises(ValueError, match=r"targets .* shape \(18,\)"):
        log.record(sim, targets=np.zeros(3))
    with pytest.raises(ValueError, match=r"predicted_forces .* shape \(6, 3\)"):
        log.record(sim, predicted_forces=np.zeros(6))
    with pytest.raises(ValueError, match=r"stance .* shape \(6,\)"):
        log.record(sim, stance=[True] * 5)
    with pytest.raises(ValueError, match="stance must hold booleans"):
        log.record(sim, stance=[0, 1, 2, 0, 1, 0])
    log.record(sim, stance=np.array([True, False] * 3))
    with pytest.raises(ValueError, match="at step 1, and step 1 was recorded"):
        log.record(sim)
    assert log.close() == tmp_path / "b.mcap"
    assert log.close() is None
    with pytest.raises(ValueError, match="closed"):
        log.record(sim)


def test_a_writer_dropped_open_still_finishes_its_file(tmp_path):
    path = tmp_path / "dropped.mcap"
    log = hexapod.LogWriter(path)
    sim = hexapod.Simulation(engine="native")
    log.record(sim)
    for _ in range(8):
        sim.step(sim.sensors()["q"])
        log.record(sim)
    del log
    gc.collect()
    got = hexapod.read_log(path)
    assert got["complete"] is True and len(got["time"]) == 2
    assert not Path(f"{path}.partial").exists()


def test_the_rates_count_the_simulations_steps_when_some_are_not_recorded(tmp_path):
    """Recording every other step logs the same rows as recording every step (the rates
    count the simulation's steps), and the stance given as a numpy array is logged."""
    robot = hexapod.Robot()
    logs = {}
    for every in (1, 2):
        sim = hexapod.Simulation(robot, engine="native")
        path = tmp_path / f"every-{every}.mcap"
        with hexapod.LogWriter(path, robot) as log:
            log.record(sim)
            for k in range(1, 41):
                sim.step(swinging(robot, k))
                if k % every == 0:
                    log.record(sim, stance=np.arange(6) % 2 == 0)
        logs[every] = hexapod.read_log(path)
    assert len(logs[1]["time"]) == 10
    for key in ("time", "q", "stance"):
        assert np.array_equal(logs[1][key], logs[2][key]), key
    assert (logs[2]["stance"] == (np.arange(6) % 2 == 0)).all()
