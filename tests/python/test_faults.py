"""Tests of faults from Python: `rollout(faults=..., recovery=...)` with the walk's events in
its summary, `Simulation.apply_fault` and `Simulation.health`, and the errors of bad faults."""

import numpy as np
import pytest

import hexapod

FEMUR_2 = 3 * 1 + 1  # leg 2's femur, leg-major


def test_a_limp_middle_femur_is_replanned_and_the_robot_walks_on():
    walk = hexapod.rollout(duration=8.0, engine="native", faults=["2,2,femur,limp"])
    events = walk["summary"]["events"]
    kinds = [e["kind"] for e in events]
    assert kinds == ["fault", "detected", "replanned"], events
    assert events[0]["leg"] == 2 and events[0]["time"] == pytest.approx(2.0)
    assert events[2]["working"] == [1, 3, 4, 5, 6]
    assert "femur limp" in events[0]["description"]
    after = walk["time"] > 2.0 + 1e-9  # the steps from 2 s on (times are their ends)
    assert walk["base_position"][after, 2].min() > 0.10
    assert np.all(walk["torque"][after, FEMUR_2] == 0.0)
    x = walk["base_position"][:, 0]
    assert x[-1] - x[np.argmax(after)] > 0.05
    # Leg 2 stays out of the plan's stance once re-planned.
    replanned = walk["time"] > events[2]["time"] + 0.01
    assert not walk["stance"][replanned, 1].any()


def test_faults_as_dicts_and_recovery_settings():
    walk = hexapod.rollout(
        duration=4.0,
        engine="native",
        faults=[{"time": 1.0, "leg": 5, "kind": "weak", "fraction": 0.3}],
        recovery={"replan": False, "detection": "tracking"},
    )
    kinds = [e["kind"] for e in walk["summary"]["events"]]
    assert kinds[0] == "fault" and "replanned" not in kinds


def test_the_walk_config_takes_faults_too():
    text = '[[faults]]\ntime = 1.0\nleg = 1\nkind = "lost"\n[recovery]\ndelay = 0.2\n'
    walk = hexapod.rollout(config=text + "[sim]\nengine = \"native\"\n")
    events = walk["summary"]["events"]
    assert [e["kind"] for e in events][:3] == ["fault", "detected", "replanned"]
    assert events[1]["time"] == pytest.approx(1.2)
    assert not walk["contact"][walk["time"] > 1.01, 0].any()


@pytest.mark.parametrize(
    "faults, message",
    [
        (["3,7,femur,limp"], "the legs are 1 to 6"),
        (["3,2,knee,limp"], "coxa, femur, tibia, all"),
        (["3,2,femur,weak:2"], "(0, 1)"),
        ([{"time": 1.0, "leg": 2, "kind": "limp", "force": 1}], "unknown key 'force'"),
        ([{"leg": 2, "kind": "limp"}], "needs 'time'"),
    ],
)
def test_bad_faults_are_value_errors(faults, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        hexapod.rollout(duration=1.0, faults=faults)


def test_bad_recovery_settings_are_errors():
    with pytest.raises(ValueError, match="recovery.delay"):
        hexapod.rollout(duration=1.0, recovery={"delay": -1.0})
    with pytest.raises(ValueError, match="'delay' or 'tracking'"):
        hexapod.rollout(duration=1.0, recovery={"detection": "psychic"})
    with pytest.raises(TypeError, match="replann"):
        hexapod.rollout(duration=1.0, recovery={"replann": True})


@pytest.mark.parametrize("engine", ["rapier", "native"])
def test_simulation_faults_and_health(engine):
    sim = hexapod.Simulation(engine=engine)
    stand = hexapod.Robot().standing_pose()
    sim.hold(stand, 0.2)
    assert list(sim.health["joints"]) == ["working"] * 18
    sim.apply_fault(2, "femur", "limp")
    sim.apply_fault(6, "coxa", "stuck")
    sim.apply_fault(4, "all", "weak", fraction=0.5)
    health = sim.health
    assert health["joints"][FEMUR_2] == "limp" and health["strength"][FEMUR_2] == 0.0
    assert health["joints"][15] == "stuck" and np.isfinite(health["stuck_angle"][15])
    assert list(health["strength"][9:12]) == [0.5, 0.5, 0.5]
    for _ in range(100):
        sim.step(stand)
    assert sim.sensors()["torque"][FEMUR_2] == 0.0
    assert abs(sim.sensors()["q"][15] - health["stuck_angle"][15]) < 0.01
    sim.apply_fault(1, "all", "lost")
    assert sim.health["lost"][0]
    # The faults are part of the state.
    copy = sim.__copy__()
    assert copy.health["lost"][0] and copy.health["joints"][FEMUR_2] == "limp"
    sim.reset()
    assert not sim.health["lost"].any()
    with pytest.raises(ValueError, match="loses all its joints"):
        sim.apply_fault(1, "coxa", "lost")
