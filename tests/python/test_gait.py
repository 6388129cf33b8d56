"""Tests of the gait bindings (`hexapod.Gait`, `hexapod.GaitPlanner`, `hexapod.GaitState`): the
paper's tripod walk (40 mm, 30 mm, 2 s, 41 samples) from Python, the support modes, joint
limits, stability, the swing apex, joint rates against finite differences, a cross-check with
the kinematics bindings, the gait patterns, stepwise walks against whole trajectories, and
errors."""

import copy
import math
import pickle
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import hexapod

ROOT = Path(__file__).parents[2]
GAITS = ["tripod", "ripple", "wave", "tetrapod"]
SUPPORTS = ["paper", "straight"]
ARRAY_FIELDS = {
    "t": (),
    "phase": (),
    "walking": (),
    "margin": (),
    "com": (3,),
    "body_pose": (6,),
    "body_twist": (3,),
    "body_twist_rate": (3,),
    "q": (18,),
    "dq": (18,),
    "ddq": (18,),
    "stance": (6,),
    "swing_progress": (6,),
    "feet_body": (6, 3),
    "feet_body_velocity": (6, 3),
    "feet_body_acceleration": (6, 3),
    "feet_world": (6, 3),
    "feet_world_velocity": (6, 3),
    "feet_world_acceleration": (6, 3),
}
BOOL_FIELDS = {"walking", "stance"}


@pytest.fixture(scope="module")
def robot():
    return hexapod.Robot()


@pytest.fixture(scope="module")
def paper():
    return hexapod.GaitPlanner()


def planner(gait="tripod", support="paper"):
    return hexapod.GaitPlanner(gait=gait, support=support)


def commands(p):
    """Commands at (or scaled to) the largest stroke: ahead, backwards, sideways, diagonal, on
    the spot, and a mix of all three."""
    v, w = p.max_forward_speed, p.max_yaw_rate
    raw = [
        (v, 0.0, 0.0),
        (-v, 0.0, 0.0),
        (0.0, 0.8 * v, 0.0),
        (0.5 * v, -0.5 * v, 0.0),
        (0.0, 0.0, w),
        (0.4 * v, 0.1 * v, 0.3 * w),
    ]
    out = []
    for c in raw:
        scale = min(1.0, p.step_length / p.strokes(*c).max())
        out.append(tuple(scale * x for x in c))
    return out


def stance_runs(stance):
    """(start, stop) row ranges of each contiguous run of True."""
    runs, start = [], None
    for k, down in enumerate(stance):
        if down and start is None:
            start = k
        if not down and start is not None:
            runs.append((start, k))
            start = None
    if start is not None:
        runs.append((start, len(stance)))
    return runs


# --- the paper's walk ------------------------------------------------------------------------


def test_defaults_are_the_papers_walk(paper):
    assert paper.gait == hexapod.Gait.tripod()
    assert (paper.step_length, paper.step_height, paper.step_time) == (0.04, 0.03, 2.0)
    assert paper.samples == 41 and paper.sample_interval == pytest.approx(0.05, abs=1e-15)
    assert paper.support == "paper" and paper.ramp_time == 2.0
    assert paper.max_forward_speed == pytest.approx(0.04, abs=1e-15)
    assert paper.swing_time == 1.0 and paper.stance_time == 1.0
    assert paper.body_height == pytest.approx(0.14, abs=1e-12)
    assert 0.0235 < paper.envelope_radius < 0.0242
    robot = hexapod.Robot()
    np.testing.assert_allclose(paper.neutral_feet, robot.fk(robot.standing_pose()), atol=1e-15)
    assert paper.robot.urdf == robot.urdf
    assert "tripod" in repr(paper) and "step_length=0.04 m" in repr(paper)


@pytest.mark.parametrize("support", SUPPORTS)
def test_paper_walk_swings_legs_1_3_5_then_2_4_6(support):
    p = planner(support=support)
    tr = p.steady_trajectory(forward=p.max_forward_speed)
    np.testing.assert_allclose(tr["t"], 0.05 * np.arange(41), atol=1e-12)
    assert tr["q"].shape == (41, 18) and tr["stance"].shape == (41, 6)
    odd = np.array([True, False, True, False, True, False])  # legs 1, 3, 5
    for k, t in enumerate(tr["t"]):
        first_second = t < 1.0 - 1e-12 or t > 2.0 - 1e-12
        expected_swing = odd if first_second else ~odd
        np.testing.assert_array_equal(tr["stance"][k], ~expected_swing, err_msg=f"t = {t}")
    assert tr["walking"].all()
    # The body advances one step length a stance: 80 mm over the 2 s cycle.
    np.testing.assert_allclose(tr["body_pose"][:, 0], 0.04 * tr["t"], atol=1e-12)
    np.testing.assert_allclose(tr["body_pose"][:, 2], p.body_height, atol=1e-15)
    np.testing.assert_allclose(tr["body_twist"], np.tile([0.04, 0, 0], (41, 1)), atol=1e-15)
    np.testing.assert_allclose(tr["body_twist_rate"], 0.0, atol=1e-15)


def test_paper_support_holds_femur_and_tibia_in_stance(paper):
    tr = paper.steady_trajectory(forward=paper.max_forward_speed, duration=4.0)
    dense = paper.steady_trajectory(
        forward=paper.max_forward_speed, times=np.linspace(0.0, 4.0, 4001)
    )
    for tr in (tr, dense):
        q, dq, ddq, stance = tr["q"], tr["dq"], tr["ddq"], tr["stance"]
        for i in range(6):
            down = stance[:, i]
            assert down.any() and (~down).any()
            np.testing.assert_allclose(q[down, 3 * i + 1], 0.0, atol=1e-12)  # femur level
            np.testing.assert_allclose(q[down, 3 * i + 2], -math.pi / 2, atol=1e-12)  # tibia
            np.testing.assert_allclose(dq[down, 3 * i + 1 : 3 * i + 3], 0.0, atol=1e-12)
            np.testing.assert_allclose(ddq[down, 3 * i + 1 : 3 * i + 3], 0.0, atol=1e-11)
            # ...while the coxa turns.
            assert np.ptp(q[down, 3 * i]) > 0.15
            # Stance feet on the ground; swing feet above it.
            np.testing.assert_allclose(tr["feet_world"][down, i, 2], 0.0, atol=1e-12)
            assert (tr["feet_world"][~down, i, 2] >= -1e-12).all()
        # In swing the femur and tibia move.
        assert np.ptp(q[~stance[:, 0], 1]) > 0.1


@pytest.mark.parametrize("gait", GAITS)
def test_straight_support_keeps_stance_feet_still_in_the_world(gait):
    p = planner(gait, "straight")
    for command in commands(p):
        tr = p.steady_trajectory(*command, times=np.linspace(0.0, 6.0, 1201))
        stance, feet = tr["stance"], tr["feet_world"]
        for i in range(6):
            runs = stance_runs(stance[:, i])
            assert len(runs) >= 2, (gait, command, i)
            for a, b in runs:
                moved = np.abs(feet[a:b, i] - feet[a, i]).max()
                assert moved < 1e-9, (gait, command, i + 1, moved)
            down = stance[:, i]
            assert np.abs(tr["feet_world_velocity"][down, i]).max() < 1e-12
            assert np.abs(tr["feet_world_acceleration"][down, i]).max() < 1e-11
            np.testing.assert_allclose(feet[down, i, 2], 0.0, atol=1e-12)


@pytest.mark.parametrize("gait", GAITS)
@pytest.mark.parametrize("support", SUPPORTS)
def test_every_joint_within_limits_and_the_margin_positive(robot, gait, support):
    p = planner(gait, support)
    lower, upper = robot.lower_limits, robot.upper_limits
    for command in commands(p):
        tr = p.steady_trajectory(*command, duration=2 * p.step_time)
        assert (tr["q"] >= lower).all() and (tr["q"] <= upper).all(), (gait, support, command)
        assert tr["margin"].min() > 0.0, (gait, support, command)
        assert (tr["stance"].sum(axis=1) >= 3).all()
    dense = p.steady_trajectory(
        *commands(p)[0], times=np.linspace(0.0, p.step_time, 2001)
    )
    assert (dense["q"] >= lower).all() and (dense["q"] <= upper).all()
    assert dense["margin"].min() > 0.0


def test_margin_and_centre_of_mass(paper):
    tr = paper.steady_trajectory(forward=paper.max_forward_speed)
    print(f"paper's walk: smallest stability margin {1e3 * tr['margin'].min():.2f} mm")
    assert tr["margin"].min() > 0.05
    # The centre of mass rides with the body, a little below its origin, on its centre line.
    com_body = tr["com"] - tr["body_pose"][:, :3]
    assert (np.abs(com_body[:, 1]) < 1e-3).all()
    assert ((com_body[:, 2] < 0) & (com_body[:, 2] > -0.05)).all()
    standing = paper.evaluate(paper.standing())
    assert standing["margin"] > 0.05 and not standing["walking"]


@pytest.mark.parametrize("gait", GAITS)
@pytest.mark.parametrize("support", SUPPORTS)
@pytest.mark.parametrize("height", [0.03, 0.02])
def test_swing_apex_equals_the_step_height(gait, support, height):
    p = hexapod.GaitPlanner(gait=gait, support=support, step_height=height)
    g = p.gait
    command = commands(p)[3]
    for leg in range(1, 7):
        # Mid-swing of the first swing after t = 0.
        mid = (g.phase_offsets[leg - 1] * p.step_time) + 0.5 * p.swing_time
        s = p.evaluate(p.steady_state(*command, time=mid))
        assert not s["stance"][leg - 1]
        assert s["swing_progress"][leg - 1] == pytest.approx(0.5, abs=1e-12)
        assert s["feet_world"][leg - 1, 2] == pytest.approx(height, abs=1e-12)
        assert s["feet_body"][leg - 1, 2] + p.body_height == pytest.approx(height, abs=1e-12)
        assert abs(s["feet_body_velocity"][leg - 1, 2]) < 1e-12
    tr = p.steady_trajectory(*command, times=np.linspace(0.0, p.step_time, 4001))
    top = tr["feet_world"][:, :, 2].max()
    assert top <= height + 1e-12 and top > height - 1e-6


@pytest.mark.parametrize("gait", GAITS)
@pytest.mark.parametrize("support", SUPPORTS)
def test_joint_rates_and_accelerations_equal_finite_differences(gait, support):
    p = planner(gait, support)
    h = 1e-5
    rng = np.random.default_rng(7)
    for command in commands(p)[:4]:
        t = rng.uniform(0.0, 2 * p.step_time, 60)
        # Keep away from the phase boundaries, where the one-sided values differ.
        tr = p.steady_trajectory(*command, times=np.concatenate([t - h, t, t + h]))
        n = len(t)
        q0, q1, q2 = tr["q"][:n], tr["q"][n : 2 * n], tr["q"][2 * n :]
        dq0, dq1, dq2 = tr["dq"][:n], tr["dq"][n : 2 * n], tr["dq"][2 * n :]
        same = (tr["stance"][:n] == tr["stance"][2 * n :]).all(axis=1)
        assert same.sum() > n // 2
        fd = (q2 - q0) / (2 * h)
        np.testing.assert_allclose(dq1[same], fd[same], atol=2e-6, err_msg=f"{gait} {command}")
        fdd = (dq2 - dq0) / (2 * h)
        np.testing.assert_allclose(tr["ddq"][n : 2 * n][same], fdd[same], atol=2e-5)
        # The feet's body-frame velocities likewise.
        fv = (tr["feet_body"][2 * n :] - tr["feet_body"][:n]) / (2 * h)
        np.testing.assert_allclose(tr["feet_body_velocity"][n : 2 * n][same], fv[same], atol=1e-8)
    # A dense grid: central differences of q match dq everywhere (q is C2 across boundaries).
    # (The error of the differences is h^2 / 6 times the third derivative, up to about 4000
    # rad/s^3 at a wave gait's lift-off: h = 0.1 ms.)
    step = 1e-4
    dense = p.steady_trajectory(*commands(p)[0], times=np.arange(0, 20001) * step)
    fd = (dense["q"][2:] - dense["q"][:-2]) / (2 * step)
    np.testing.assert_allclose(dense["dq"][1:-1], fd, atol=2e-5)


@pytest.mark.parametrize("support", SUPPORTS)
def test_ik_of_the_feet_gives_the_joint_angles(robot, support):
    p = planner("ripple", support)
    tr = p.steady_trajectory(*commands(p)[5], duration=2 * p.step_time)
    np.testing.assert_allclose(robot.ik(tr["feet_body"]), tr["q"], atol=1e-9)
    np.testing.assert_allclose(robot.fk(tr["q"]), tr["feet_body"], atol=1e-12)
    for k in range(0, len(tr["t"]), 7):
        world = robot.fk(tr["q"][k], frame="world", pose=tr["body_pose"][k])
        np.testing.assert_allclose(world, tr["feet_world"][k], atol=1e-12)
    # The joint rates map to the feet's body-frame velocities through the Jacobians.
    for k in range(0, len(tr["t"]), 5):
        j = robot.jacobians(tr["q"][k])
        v = np.einsum("lij,lj->li", j, tr["dq"][k].reshape(6, 3))
        np.testing.assert_allclose(v, tr["feet_body_velocity"][k], atol=1e-12)


# --- gait patterns ---------------------------------------------------------------------------


def swinging(gait, phase):
    return [leg for leg in range(1, 7) if gait.leg_phase(leg, phase)[0] == "swing"]


def test_gait_patterns():
    tripod, ripple, wave, tetrapod = (getattr(hexapod.Gait, name)() for name in GAITS)
    assert [g.kind for g in (tripod, ripple, wave, tetrapod)] == GAITS
    assert tripod.duty_factor == 0.5
    assert ripple.duty_factor == pytest.approx(2 / 3, abs=1e-15)
    assert wave.duty_factor == pytest.approx(5 / 6, abs=1e-15)
    assert tetrapod.duty_factor == pytest.approx(2 / 3, abs=1e-15)
    assert ripple.swing_fraction == pytest.approx(1 / 3, abs=1e-15)
    np.testing.assert_array_equal(tripod.phase_offsets, [0, 0.5, 0, 0.5, 0, 0.5])
    assert [g.min_legs_in_stance for g in (tripod, ripple, wave, tetrapod)] == [3, 4, 5, 4]
    for phase in np.linspace(0, 0.99, 100):
        assert swinging(tripod, phase) == ([1, 3, 5] if phase < 0.5 else [2, 4, 6])
        assert tripod.legs_in_stance(phase) == 3
    # Wave: one leg at a time, 3, 2, 1, 4, 5, 6.
    assert [swinging(wave, (k + 0.5) / 6) for k in range(6)] == [[3], [2], [1], [4], [5], [6]]
    # Tetrapod: diagonal pairs (3, 5), (2, 6), (1, 4).
    assert [swinging(tetrapod, (k + 0.5) / 3) for k in range(3)] == [[3, 5], [2, 6], [1, 4]]
    # Ripple: one leg on each side in the air, each side rear to front.
    for k in range(6):
        legs = swinging(ripple, (k + 0.5) / 6)
        assert len(legs) == 2 and legs[0] <= 3 < legs[1]
    # Phase and progress; lift-off is swing, touch-down stance; phases wrap modulo 1.
    assert tripod.leg_phase(1, 0.0) == ("swing", 0.0)
    assert tripod.leg_phase(1, 0.25) == ("swing", 0.5)
    assert tripod.leg_phase(1, 0.5) == ("stance", 0.0)
    assert tripod.leg_phase(2, 0.75) == ("swing", 0.5)
    assert tripod.leg_phase(1, 1.25) == tripod.leg_phase(1, 0.25) == tripod.leg_phase(1, -0.75)


@pytest.mark.parametrize("gait", GAITS)
def test_planner_takes_a_name_or_a_gait(gait):
    by_name = hexapod.GaitPlanner(gait=gait)
    by_gait = hexapod.GaitPlanner(gait=getattr(hexapod.Gait, gait)())
    assert by_name.gait == by_gait.gait and by_name.gait.kind == gait
    assert by_name.stance_time == pytest.approx(by_name.gait.duty_factor * 2.0, abs=1e-15)
    v = by_name.max_forward_speed
    # Every leg swings for its swing fraction of a cycle (600 instants: events fall on them).
    tr = by_name.steady_trajectory(forward=v, times=np.arange(600) / 600 * by_name.step_time)
    np.testing.assert_allclose(
        (~tr["stance"]).mean(axis=0), by_name.gait.swing_fraction, atol=1e-12
    )


def test_custom_gait():
    g = hexapod.Gait(0.75, [0.0, 0.5, 0.25, 0.75, 0.0, 0.5])
    assert g.kind == "custom" and g.duty_factor == 0.75 and g.min_legs_in_stance >= 3
    assert g == hexapod.Gait(0.75, np.array([0.0, 0.5, 0.25, 0.75, 0.0, 0.5]))
    assert g != hexapod.Gait.tripod()
    p = hexapod.GaitPlanner(gait=g, support="straight")
    tr = p.steady_trajectory(forward=p.max_forward_speed)
    assert tr["margin"].min() > 0 and (tr["stance"].sum(axis=1) >= 3).all()
    # The tripod's numbers as a custom gait give the same walk.
    same = hexapod.GaitPlanner(gait=hexapod.Gait(0.5, [0, 0.5, 0, 0.5, 0, 0.5]))
    ours = same.steady_trajectory(forward=0.03)
    theirs = hexapod.GaitPlanner().steady_trajectory(forward=0.03)
    for key in ARRAY_FIELDS:
        np.testing.assert_array_equal(ours[key], theirs[key])


# --- stepwise walks --------------------------------------------------------------------------


def test_result_fields_shapes_and_dtypes(paper):
    tr = paper.steady_trajectory(forward=0.02, duration=1.0)
    assert list(tr) == list(ARRAY_FIELDS)
    for key, tail in ARRAY_FIELDS.items():
        assert tr[key].shape == (21, *tail), key
        assert tr[key].dtype == (np.bool_ if key in BOOL_FIELDS else np.float64), key
    s = paper.evaluate(paper.steady_state(0.02, time=0.35))
    assert list(s) == list(ARRAY_FIELDS)
    for key, tail in ARRAY_FIELDS.items():
        if tail == ():
            assert isinstance(s[key], bool if key == "walking" else float), key
        else:
            assert s[key].shape == tail, key
    one = paper.steady_trajectory(forward=0.02, times=[0.35])
    for key in ARRAY_FIELDS:
        np.testing.assert_array_equal(one[key][0], s[key])
    empty = paper.steady_trajectory(forward=0.02, times=[])
    assert empty["q"].shape == (0, 18) and empty["stance"].shape == (0, 6)
    assert paper.steady_trajectory(duration=0.0)["t"].shape == (1,)


def test_standing_state(paper, robot):
    state = paper.standing()
    assert (state.time, state.walking, state.phase) == (0.0, False, 0.0)
    assert state.command == (0.0, 0.0, 0.0) and state.twist == (0.0, 0.0, 0.0)
    np.testing.assert_allclose(state.body_pose, [0, 0, paper.body_height, 0, 0, 0], atol=1e-15)
    assert all(state.leg_phase(leg) == ("stance", 0.0) for leg in range(1, 7))
    s = paper.evaluate(state)
    np.testing.assert_allclose(s["q"], robot.standing_pose(), atol=1e-12)
    assert np.abs(s["dq"]).max() == 0.0 and s["stance"].all()
    # Standing still, nothing moves however long.
    paper.advance(state, 100.0)
    assert state.time == 100.0 and not state.walking
    np.testing.assert_allclose(paper.evaluate(state)["q"], s["q"], atol=1e-15)


def test_walk_starts_and_stops_stepwise(paper):
    state = paper.standing()
    v = paper.max_forward_speed
    paper.set_command(state, forward=v)
    assert state.walking and state.command == (v, 0.0, 0.0)
    rows = []
    for k in range(1, 241):
        paper.advance(state, 0.05)
        if k == 120:
            paper.set_command(state)  # stop
        rows.append(paper.evaluate(state))
    q = np.array([r["q"] for r in rows])
    assert not state.walking, "standing again after the stop"
    assert state.twist == (0.0, 0.0, 0.0)
    assert 0.2 < state.body_pose[0] < 0.28
    np.testing.assert_allclose(q[-1], hexapod.Robot().standing_pose(), atol=1e-9)
    assert min(r["margin"] for r in rows) > 0
    # No jumps: the largest change of q between rows of 50 ms is small.
    assert np.abs(np.diff(q, axis=0)).max() < 0.1


def test_simulate_equals_stepping(paper):
    v = paper.max_forward_speed
    schedule = [(0.0, v, 0.0, 0.0), (3.0, 0.0, 0.5 * v, 0.0), (6.0, 0.0, 0.0, 0.0)]
    tr, end = paper.simulate(schedule, duration=12.0, dt=0.01)
    assert tr["t"].shape == (1201,)
    np.testing.assert_allclose(tr["t"], 0.01 * np.arange(1201), atol=1e-9)
    assert not end.walking and tr["margin"].min() > 0
    assert tr["walking"][:700].all() and not tr["walking"][-1]
    # The same walk, step by step.
    state = paper.standing()
    rows = []
    for k in range(1201):
        elapsed = 0.01 * k
        for t, *command in schedule:
            if abs(t - elapsed) < 1e-9:
                paper.advance(state, max(t - state.time, 0.0))
                paper.set_command(state, *command)
        paper.advance(state, max(elapsed - state.time, 0.0))
        rows.append(paper.evaluate(state))
    assert state == end
    for key in ARRAY_FIELDS:
        np.testing.assert_array_equal(tr[key], np.array([r[key] for r in rows]), err_msg=key)


def test_simulate_from_a_state_and_continue(paper):
    v = paper.max_forward_speed
    start = paper.steady_state(forward=v, time=0.7)
    before = start.copy()
    tr, end = paper.simulate([], duration=3.0, state=start)
    assert start == before, "the given state is not changed"
    assert tr["t"][0] == pytest.approx(0.7) and tr["t"][-1] == pytest.approx(3.7)
    steady = paper.steady_trajectory(forward=v, times=tr["t"])
    np.testing.assert_allclose(tr["q"], steady["q"], atol=1e-9)
    np.testing.assert_allclose(tr["feet_world"], steady["feet_world"], atol=1e-9)
    # Continuing from the end state is the same as one long walk.
    one, _ = paper.simulate([(0, v, 0, 0)], duration=4.0, dt=0.05)
    first, mid = paper.simulate([(0, v, 0, 0)], duration=2.0, dt=0.05)
    second, _ = paper.simulate(np.empty((0, 4)), duration=2.0, dt=0.05, state=mid)
    np.testing.assert_allclose(np.concatenate([first["q"], second["q"][1:]]), one["q"], atol=1e-9)
    # A command given at a state's time applies from that row on.
    tr, _ = paper.simulate([(0.0, v, 0, 0), (2.0, -v, 0, 0)], duration=6.0)
    assert tr["body_twist"][-1, 0] == pytest.approx(-v)


def test_steady_state_matches_the_trajectory(paper):
    for command in commands(paper):
        tr = paper.steady_trajectory(*command)
        for k in (0, 7, 20, 33):
            s = paper.evaluate(paper.steady_state(*command, time=tr["t"][k]))
            for key in ARRAY_FIELDS:
                np.testing.assert_array_equal(s[key], tr[key][k], err_msg=key)


def test_turning_on_the_spot(paper):
    w = paper.max_yaw_rate
    tr = paper.steady_trajectory(yaw_rate=w, duration=4.0)
    np.testing.assert_allclose(tr["body_pose"][:, :2], 0.0, atol=1e-12)
    yaw = np.unwrap(tr["body_pose"][:, 5])
    np.testing.assert_allclose(yaw, w * tr["t"], atol=1e-12)
    assert tr["margin"].min() > 0
    with pytest.raises(ValueError, match="moves the foot"):
        paper.check_command(yaw_rate=1.01 * w)
    paper.check_command(yaw_rate=w)
    np.testing.assert_allclose(paper.strokes(yaw_rate=w).max(), paper.step_length, rtol=1e-12)


def test_state_copy_equality_and_repr(paper):
    state = paper.steady_state(forward=0.02, time=0.3)
    for other in (state.copy(), copy.copy(state), copy.deepcopy(state)):
        assert other == state and other is not state
    other = state.copy()
    paper.advance(other, 0.1)
    assert other != state and state.time == pytest.approx(0.3)
    assert "walking=True" in repr(state)
    with pytest.raises(TypeError):
        hexapod.GaitState()


def test_pickle_and_repr():
    for gait in [hexapod.Gait.wave(), hexapod.Gait(0.7, [0, 0.5, 0, 0.5, 0, 0.5])]:
        assert pickle.loads(pickle.dumps(gait)) == gait
        assert eval(repr(gait), {"Gait": hexapod.Gait}) == gait
    feet = hexapod.GaitPlanner().neutral_feet
    feet[:, 0] *= 0.98
    p = hexapod.GaitPlanner(
        gait="ripple", step_length=0.03, step_height=0.02, step_time=1.5, samples=31,
        support="straight", ramp_time=0.8, neutral_feet=feet,
    )
    q = pickle.loads(pickle.dumps(p))
    assert repr(q) == repr(p)
    np.testing.assert_array_equal(q.neutral_feet, feet)
    np.testing.assert_array_equal(q.steady_trajectory(0.01)["q"], p.steady_trajectory(0.01)["q"])
    # A state of one works with the other (same robot and parameters) ...
    q.evaluate(p.standing())
    # ... but not with a planner of other parameters.
    with pytest.raises(ValueError, match="another GaitPlanner"):
        hexapod.GaitPlanner().evaluate(p.standing())
    with pytest.raises(ValueError, match="another GaitPlanner"):
        hexapod.GaitPlanner().advance(p.standing(), 0.1)
    with pytest.raises(ValueError, match="another GaitPlanner"):
        hexapod.GaitPlanner().simulate([], 1.0, state=p.standing())


def test_gil_released_trajectories_in_threads(paper):
    def work(_):
        tr = paper.steady_trajectory(forward=0.03, duration=20.0)
        sim, _ = paper.simulate([(0, 0.03, 0, 0)], duration=20.0, dt=0.01)
        return tr["q"], sim["q"]

    expected = work(None)
    with ThreadPoolExecutor(4) as pool:
        for result in pool.map(work, range(6)):
            np.testing.assert_array_equal(result[0], expected[0])
            np.testing.assert_array_equal(result[1], expected[1])


# --- errors ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"step_time": 0.0}, r"^step_time = 0 is outside its allowed range \(0, 3600\]$"),
        ({"step_time": -2.0}, r"^step_time = -2 is outside its allowed range \(0, 3600\]$"),
        ({"step_time": 1e308}, r"^step_time = 1e308 is outside its allowed range \(0, 3600\]$"),
        ({"step_time": math.nan}, r"^step_time = NaN is outside its allowed range"),
        ({"step_length": 0.0}, r"^step_length = 0 is outside its allowed range \(0, inf\)$"),
        ({"step_height": -0.01}, r"^step_height = -0.01 is outside"),
        ({"ramp_time": 0.0}, r"^ramp_time = 0 is outside its allowed range \(0, inf\)$"),
        ({"samples": 1}, r"^samples = 1 is too few: the allowed range is \[2, inf\)"),
        ({"samples": 0}, r"^samples = 0 is too few"),
        ({"samples": -5}, r"^samples = -5 is too few: the allowed range is \[2, inf\)"),
        ({"samples": 10**30}, r"^samples = 10+ is too large$"),
        (
            {"step_length": 0.5},
            r"^step_length = 0.5 m takes the foot of leg \d \(\w\w\) out of its workspace .*"
            r"the allowed range is \(0, 0\.\d+\] m$",
        ),
        ({"step_height": 0.3}, r"^step_height = 0.3 m takes the foot of leg"),
        ({"support": "crawl"}, r"^support must be 'paper' or 'straight', got 'crawl'$"),
        ({"gait": "trot"}, r"^gait must be 'tripod', 'ripple', 'wave', 'tetrapod' or a hexapod"),
        ({"gait": 3}, r"^gait must be .* got 3$"),
        ({"neutral_feet": np.zeros((6, 2))}, r"^neutral_feet must have shape \(6, 3\)"),
    ],
)
def test_bad_parameters_raise_value_error_naming_them(kwargs, message):
    with pytest.raises(ValueError, match=message):
        hexapod.GaitPlanner(**kwargs)


def test_bad_neutral_feet():
    feet = hexapod.GaitPlanner().neutral_feet
    feet[3, 2] -= 0.01
    with pytest.raises(ValueError, match=r"^neutral foot of leg 4 \(RR\) is at z = "):
        hexapod.GaitPlanner(neutral_feet=feet)
    feet = hexapod.GaitPlanner().neutral_feet
    feet[0, 0] = 0.5
    with pytest.raises(ValueError, match=r"^neutral foot position of leg 1 \(LF\) is not usable"):
        hexapod.GaitPlanner(neutral_feet=feet)
    feet[0, 0] = np.nan
    with pytest.raises(ValueError, match=r"not usable: .*NaN"):
        hexapod.GaitPlanner(neutral_feet=feet)


def test_step_length_limit_is_the_largest_that_works():
    with pytest.raises(ValueError) as info:
        hexapod.GaitPlanner(step_length=0.5)
    largest = float(str(info.value).rsplit("(0, ", 1)[1].split("]")[0])
    hexapod.GaitPlanner(step_length=largest * (1 - 1e-5))  # (printed to 1e-6 m)


def test_samples_must_be_an_int():
    with pytest.raises(TypeError, match="samples must be an int, got float"):
        hexapod.GaitPlanner(samples=41.0)


@pytest.mark.parametrize(
    "duty, offsets, message",
    [
        (0.0, [0] * 6, r"^duty_factor = 0 is outside its allowed range \(0, 1\)$"),
        (1.0, [0] * 6, r"^duty_factor = 1 is outside its allowed range \(0, 1\)$"),
        (math.nan, [0] * 6, r"^duty_factor = NaN is outside"),
        (0.5, [0, 0.5, 1.0, 0.5, 0, 0.5], r"^phase_offsets\[2\] = 1 is outside .* \[0, 1\)$"),
        (0.5, [0, 0.5, 0, -0.1, 0, 0.5], r"^phase_offsets\[3\] = -0.1 is outside"),
        (0.4, [0, 0.5, 0, 0.5, 0, 0.5], r"^the gait pattern .* leaves 0 legs in stance .* at least 3"),
        (0.5, [0] * 6, r"leaves 0 legs in stance"),
        (0.6, [0, 0, 0, 0, 0.5, 0.5], r"leaves 2 legs in stance"),
        (0.5, [0] * 5, r"^phase_offsets must have shape \(6,\), got shape \(5,\)$"),
    ],
)
def test_bad_gaits_raise_value_error(duty, offsets, message):
    with pytest.raises(ValueError, match=message):
        hexapod.Gait(duty, offsets)


def test_bad_commands_and_steps(paper):
    with pytest.raises(ValueError, match=r"^command \(forward 0.05 m/s.* the allowed stroke is \[0, 0.04\] m"):
        paper.check_command(forward=0.05)
    with pytest.raises(ValueError, match=r"^command.forward = NaN is outside its allowed range \(-inf, inf\)$"):
        paper.check_command(forward=math.nan)
    with pytest.raises(ValueError, match=r"^command.yaw_rate = inf is outside"):
        paper.steady_trajectory(yaw_rate=math.inf)
    state = paper.steady_state(forward=0.02, time=0.4)
    before = state.copy()
    with pytest.raises(ValueError, match="moves the foot"):
        paper.set_command(state, forward=0.05)
    with pytest.raises(ValueError, match=r"^dt = -0.001 is outside its allowed range \[0, inf\)$"):
        paper.advance(state, -1e-3)
    with pytest.raises(ValueError, match=r"^dt = NaN is outside its allowed range \[0, inf\)$"):
        paper.advance(state, math.nan)
    with pytest.raises(ValueError, match=r"^dt = 10000000 is outside its allowed range \[0, 2000000\]$"):
        paper.advance(state, 1e7)
    assert state == before, "a refused call leaves the state unchanged"
    with pytest.raises(ValueError, match=r"^time = NaN is outside"):
        paper.steady_state(forward=0.02, time=math.nan)
    with pytest.raises(ValueError, match=r"^leg must be an integer from 1 to 6"):
        state.leg_phase("LF")
    with pytest.raises(ValueError, match=r"^invalid leg number 7: legs are numbered 1 to 6"):
        hexapod.Gait.tripod().leg_phase(7, 0.1)
    with pytest.raises(ValueError, match=r"^phase = NaN is outside"):
        hexapod.Gait.tripod().leg_phase(1, math.nan)


def test_bad_trajectories(paper):
    cases = [
        (lambda: paper.steady_trajectory(duration=-1.0), r"^duration = -1 is outside its allowed range \[0, inf\)$"),
        (lambda: paper.steady_trajectory(duration=math.inf), r"^duration = inf is outside"),
        (lambda: paper.steady_trajectory(duration=1.0, times=[0.0]), r"^give duration .* or times, not both$"),
        (lambda: paper.steady_trajectory(times=[0.0, math.nan]), r"^times\[1\] = NaN is outside its allowed range \(-inf, inf\)$"),
        (lambda: paper.steady_trajectory(times=[[0.0]]), r"^times must have shape \(N,\), got shape \(1, 1\)$"),
        (lambda: paper.steady_trajectory(times=["a"]), r"^times must be an array of real numbers"),
        (
            lambda: paper.steady_trajectory(duration=1e9),
            r"^duration = 1000000000 s at one row every 0.05 s gives 20000000001 rows, more than "
            r"the 10000000 a trajectory may have$",
        ),
        (lambda: paper.simulate([], 1.0, dt=0.0), r"^dt = 0 is outside its allowed range \(0, inf\)$"),
        (lambda: paper.simulate([], 1.0, dt=-0.1), r"^dt = -0.1 is outside"),
        (lambda: paper.simulate([], math.nan), r"^duration = NaN is outside its allowed range \[0, inf\)$"),
        (lambda: paper.simulate([], -1.0), r"^duration = -1 is outside"),
        (lambda: paper.simulate([], 1e12, dt=1e6), r"^duration = 1000000000000 is outside its allowed range \[0, 2000000\]$"),
        (lambda: paper.simulate([], 1e6, dt=1e-3), r"gives 1000000001 rows, more than the 10000000"),
        (lambda: paper.simulate([(-1.0, 0, 0, 0)], 1.0), r"^commands\[0\].time = -1 is outside its allowed range \[0, inf\)$"),
        (lambda: paper.simulate([(1.0, 0, 0, 0), (0.5, 0, 0, 0)], 2.0), r"^commands\[1\].time = 0.5 is outside its allowed range \[1, inf\)$"),
        (lambda: paper.simulate([(0.0, 0.1, 0, 0)], 1.0), r"^command \(forward 0.1 m/s"),
        (lambda: paper.simulate([(0.0, math.nan, 0, 0)], 1.0), r"^command.forward = NaN"),
        (lambda: paper.simulate([(0.0, 0.01, 0)], 1.0), r"^commands must have shape \(N, 4\) or \(0,\), got shape \(1, 3\)$"),
    ]
    for call, message in cases:
        with pytest.raises(ValueError, match=message):
            call()


# --- the example -----------------------------------------------------------------------------


def test_fig12_example_runs(tmp_path):
    pytest.importorskip("matplotlib")
    out = tmp_path / "fig12.png"
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "plot_fig12.py"), str(out)],
        capture_output=True, text=True, check=True, timeout=120,
    )
    assert out.stat().st_size > 10_000
    assert "legs 1, 3, 5 swing" in result.stdout and "legs 2, 4, 6 swing" in result.stdout
    assert "stability margin" in result.stdout
