"""The corpus of public hexapod descriptions (assets/robots) from Python: each loads with its
walk.toml's options, says how it was read, and walks; the robots outside the model raise the
typed error."""

import tomllib
from pathlib import Path

import pytest

import hexapod

CORPUS = Path(__file__).parents[2] / "assets" / "robots"
WALKERS = ["pxmark4", "pexod", "kraby", "phantomx_huma", "daisy"]


def load(name):
    """A corpus robot read with its walk.toml's [robot] options as Robot.from_urdf's keywords."""
    table = tomllib.loads((CORPUS / name / "walk.toml").read_text()).get("robot", {})
    repair = table.pop("repair", {})
    return hexapod.Robot.from_urdf(
        CORPUS / name / f"{name}.urdf",
        **table,
        balance_inertia=repair.get("balance", False),
        bound_mass=repair.get("bound_mass"),
        bound_inertia=repair.get("bound_inertia"),
        inertia_from_geometry=repair.get("density"),
    )


@pytest.mark.parametrize("name", WALKERS + ["phantomx_ochs"])
def test_each_corpus_robot_loads_and_says_how(name):
    robot = load(name)
    text = robot.describe()
    assert f"body link '{robot.body_link}'" in text
    for k, short in enumerate(["LF", "LM", "LR", "RR", "RM", "RF"]):
        assert f"leg {k + 1} ({short})" in text
        assert f"coxa  joint '{robot.joint_names[3 * k]}'" in text
    assert robot.foot_points.shape == (6, 3) and robot.foot_radii.shape == (6,)
    assert len(robot.foot_sources) == 6


def test_the_options_say_what_was_guessed_and_repaired():
    huma = load("phantomx_huma")
    assert huma.foot_sources == ["given (foot offset)"] * 6
    assert len(huma.repairs) == 18 and "repaired to" in huma.repairs[0]
    daisy = load("daisy")
    assert any("continuous" in w for w in daisy.warnings)
    assert hexapod.Robot().warnings == [] and hexapod.Robot().repairs == []


def test_robots_outside_the_model_raise_the_typed_error():
    with pytest.raises(hexapod.ConfigError, match="has 5 moving joints"):
        hexapod.Robot.from_urdf(CORPUS / "bullet" / "bullet.urdf")
    with pytest.raises(hexapod.ConfigError, match="'J1' is continuous"):
        hexapod.Robot.from_urdf(CORPUS / "daisy" / "daisy.urdf")
    with pytest.raises(hexapod.ConfigError, match="not a leg's last link"):
        hexapod.Robot.from_urdf(CORPUS / "pexod" / "pexod.urdf", feet={"base_link": [0, 0, 0]})
    with pytest.raises(hexapod.ConfigError, match="continuous limits"):
        hexapod.Robot.from_urdf(CORPUS / "daisy" / "daisy.urdf", continuous_limits=[1.0, -1.0])


@pytest.mark.parametrize("name", ["pexod", "kraby"])
def test_a_corpus_robot_walks_its_fitted_walk_from_python(name):
    robot = load(name)
    summary = hexapod.rollout(robot, duration=4.0, engine="native")["summary"]
    assert summary["distance"] >= 0.5 * summary["planned_distance"], summary
