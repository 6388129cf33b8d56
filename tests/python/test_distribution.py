"""Tests of the foot-force distributor bindings (`hexapod.ForceDistributor`): the statics of
the standing PhantomX, an independent solve of the conic problem with cvxpy (PyPI `cvxpy`,
optional), infeasibility causes, bad input and the batch form."""

import math
import threading
import warnings

import numpy as np
import pytest

import hexapod

G = 9.81
POSE = np.array([0.0, 0.0, 0.15, 0.0, 0.0, 0.0])
ALL = [True] * 6
TRIPOD_246 = [False, True, False, True, False, True]
TRIPOD_135 = [True, False, True, False, True, False]
MIRROR = [5, 4, 3, 2, 1, 0]  # leg index i <-> its mirror image across the body's x-z plane


@pytest.fixture(scope="module")
def robot():
    return hexapod.Robot()


@pytest.fixture(scope="module")
def standing(robot):
    """Feet (6, 3), Jacobians (6, 3, 3), centre of mass (3,) and mass of the standing robot,
    body 0.15 m up."""
    q = robot.standing_pose()
    feet = robot.fk(q, "world", POSE)
    jac = robot.jacobians(q, "world", POSE)
    s = hexapod.ForceDistributor().solve_robot(robot, q, POSE, ALL)
    return feet, jac, s["com"], s["mass"]


@pytest.fixture
def rng():
    return np.random.default_rng(20240711)


def wrench_residual(feet, stance, com, mass, forces, acc=(0, 0, 0), momentum=(0, 0, 0)):
    """(force residual N, moment residual N.m) of the wrench equalities."""
    stance = np.asarray(stance, bool)
    f = forces[stance]
    force = f.sum(axis=0) - mass * (np.asarray(acc) + [0, 0, G])
    moment = np.cross(feet[stance] - com, f).sum(axis=0) - np.asarray(momentum)
    return float(np.abs(force).max()), float(np.abs(moment).max())


def cone_violation(forces, mu):
    """Largest |f_t| - mu f_z over the feet (<= 0 inside every cone)."""
    return float(np.max(np.hypot(forces[:, 0], forces[:, 1]) - mu * forces[:, 2]))


# ------------------------------------------------------------------------------ statics


def test_standing_six_feet_meet_the_equalities_and_cones(robot, standing):
    feet, jac, com, mass = standing
    assert mass == pytest.approx(robot.total_mass)
    d = hexapod.ForceDistributor(mu=0.5)
    s = d.solve(feet, ALL, com, mass, jac)
    assert s["status"] == "solved" and s["cause"] is None and s["details"] == {}
    assert s["method"] == "closed_form" and s["iterations"] == 0
    f = s["forces"]
    assert f.shape == (6, 3) and f.dtype == np.float64
    np.testing.assert_allclose(f.sum(axis=0), [0, 0, mass * G], atol=1e-8)
    np.testing.assert_allclose(np.cross(feet - com, f).sum(axis=0), 0, atol=1e-8)
    assert cone_violation(f, 0.5) <= 0
    assert np.all(f[:, 2] > 0)
    assert s["objective"] == pytest.approx(float(np.sum(f**2)), rel=1e-12)
    # solve_robot builds the same request from the model.
    r = d.solve_robot(robot, robot.standing_pose(), POSE, ALL)
    np.testing.assert_allclose(r["forces"], f, atol=1e-12)
    np.testing.assert_allclose(r["torques"], s["torques"], atol=1e-12)


@pytest.mark.parametrize(
    "stance, middle, corners", [(TRIPOD_246, 1, (3, 5)), (TRIPOD_135, 4, (0, 2))]
)
def test_paper_tripod_middle_foot_carries_the_statics_share(standing, stance, middle, corners):
    feet, jac, com, mass = standing
    s = hexapod.ForceDistributor().solve(feet, stance, com, mass, jac)
    assert s["status"] == "solved" and s["method"] == "closed_form"
    f = s["forces"]
    w = mass * G
    # Geometry of the errata: d_m = 0.234 m, d_c = 0.060 + 0.134 / sqrt(2) m.
    d_m = abs(feet[middle, 1] - com[1])
    d_c = abs(feet[corners[0], 1] - com[1])
    assert d_m == pytest.approx(0.234, abs=1e-6)
    assert d_c == pytest.approx(0.060 + 0.134 / math.sqrt(2), abs=1e-6)
    share = w * d_c / (d_m + d_c)
    assert f[middle, 2] == pytest.approx(share, abs=1e-4)
    assert f[middle, 2] == pytest.approx(10.35, abs=5e-3)
    for c in corners:
        assert f[c, 2] == pytest.approx((w - share) / 2, abs=1e-4)
        assert f[c, 2] == pytest.approx(7.82, abs=5e-3)
    swing = ~np.asarray(stance)
    assert np.all(f[swing] == 0) and np.all(s["torques"][swing] == 0)
    np.testing.assert_allclose(np.abs(f[:, :2]), 0, atol=1e-12)
    r = wrench_residual(feet, stance, com, mass, f)
    assert max(r) < 1e-8


def mirrored(feet, stance, com, acc, momentum):
    """The mirror image across the x-z plane: y -> -y, legs swapped left-right; the angular
    momentum rate is a pseudovector, (x, y, z) -> (-x, y, -z)."""
    flip = np.array([1.0, -1.0, 1.0])
    return (
        feet[MIRROR] * flip,
        [stance[i] for i in MIRROR],
        com * flip,
        np.asarray(acc) * flip,
        np.asarray(momentum) * np.array([-1.0, 1.0, -1.0]),
    )


@pytest.mark.parametrize("friction", ["cone", "pyramid"])
@pytest.mark.parametrize(
    "stance, acc, momentum, mu",
    [
        (ALL, (0, 0, 0), (0, 0, 0), 0.5),
        (ALL, (4.0, 1.0, 0.0), (0.0, 0.0, 0.0), 0.5),
        ([True, True, False, True, True, False], (3.0, -1.5, 0.5), (0.05, -0.1, 0.1), 0.6),
        (TRIPOD_246, (3.0, 0.0, 0.0), (0.0, 0.0, 0.1), 0.4),
    ],
)
def test_mirror_image_gives_mirrored_forces(standing, friction, stance, acc, momentum, mu):
    feet, _, com, mass = standing
    com = com + [0.01, 0.015, 0.0]
    if friction == "pyramid":
        mu *= math.sqrt(2)  # the same face coefficient mu as the cone's
    d = hexapod.ForceDistributor(friction=friction, mu=mu)
    a = d.solve(feet, stance, com, mass, com_acceleration=acc, momentum_rate=momentum)
    mf, ms, mc, macc, mmom = mirrored(feet, stance, com, acc, momentum)
    b = d.solve(mf, ms, mc, mass, com_acceleration=macc, momentum_rate=mmom)
    assert a["status"] == b["status"] == "solved"
    np.testing.assert_allclose(b["forces"], a["forces"][MIRROR] * [1, -1, 1], atol=1e-7)
    assert b["objective"] == pytest.approx(a["objective"], rel=1e-9)
    assert max(wrench_residual(feet, stance, com, mass, a["forces"], acc, momentum)) < 1e-8


def test_torques_are_the_contact_term_of_the_dynamics(robot, standing):
    """torques = -J^T f per leg, which is the joint part of rnea with the foot forces minus
    rnea without them."""
    feet, jac, com, mass = standing
    s = hexapod.ForceDistributor().solve(
        feet, ALL, com, mass, jac, com_acceleration=(2.0, -1.0, 0.5)
    )
    f, tau = s["forces"], s["torques"]
    np.testing.assert_allclose(tau, -np.einsum("ikj,ik->ij", jac, f), atol=1e-12)
    dyn = hexapod.Dynamics(robot)
    q = dyn.configuration(POSE[:3], POSE[3:], robot.standing_pose())
    zero = np.zeros(dyn.nv)
    diff = dyn.rnea(q, zero, zero, f) - dyn.rnea(q, zero, zero)
    np.testing.assert_allclose(diff[6:].reshape(6, 3), tau, atol=1e-10)
    # Without Jacobians the forces are the same and no torques are returned.
    s2 = hexapod.ForceDistributor().solve(
        feet, ALL, com, mass, com_acceleration=(2.0, -1.0, 0.5)
    )
    np.testing.assert_array_equal(s2["forces"], f)
    assert s2["torques"] is None


def test_torque_objective_lowers_torques(standing):
    feet, jac, com, mass = standing
    acc = (1.5, 0.5, 0.0)
    by_force = hexapod.ForceDistributor().solve(feet, ALL, com, mass, jac, com_acceleration=acc)
    by_torque = hexapod.ForceDistributor(objective="torque").solve(
        feet, ALL, com, mass, jac, com_acceleration=acc
    )
    assert by_force["status"] == by_torque["status"] == "solved"
    assert np.sum(by_torque["torques"] ** 2) < np.sum(by_force["torques"] ** 2)
    assert np.sum(by_force["forces"] ** 2) < np.sum(by_torque["forces"] ** 2)
    eps = 1e-6
    expected = np.sum(by_torque["torques"] ** 2) + eps * np.sum(by_torque["forces"] ** 2)
    assert by_torque["objective"] == pytest.approx(expected, rel=1e-12)
    assert max(wrench_residual(feet, ALL, com, mass, by_torque["forces"], acc)) < 1e-8


def test_weights_bounds_and_limits_hold(standing):
    feet, jac, com, mass = standing
    w = np.array([1.0, 2.0, 1.0, 1.0, 4.0, 1.0])
    s = hexapod.ForceDistributor(weights=w).solve(feet, ALL, com, mass)
    assert s["objective"] == pytest.approx(float(np.sum(w[:, None] * s["forces"] ** 2)))
    # A heavier weight, a smaller share.
    assert s["forces"][4, 2] < s["forces"][1, 2] < s["forces"][0, 2] + 1e-12
    d = hexapod.ForceDistributor(f_min=1.0, f_max=6.0, torque_limit=0.5)
    assert d.settings["max_normal_force_rows"] and d.settings["torque_limit_rows"]
    for acc in [(0, 0, 0), (3.0, 1.0, 0.0), (0.0, 0.0, 2.0)]:
        s = d.solve(feet, TRIPOD_246 if acc == (0, 0, 0) else ALL, com, mass, jac,
                    com_acceleration=acc)
        assert s["status"] in ("solved", "infeasible")
        if s["status"] == "infeasible":
            continue
        stance = np.asarray(TRIPOD_246 if acc == (0, 0, 0) else ALL)
        fz = s["forces"][stance, 2]
        assert np.all(fz >= 1.0 - 1e-7) and np.all(fz <= 6.0 + 1e-7)
        assert np.all(np.abs(s["torques"]) <= 0.5 + 1e-7)
        assert cone_violation(s["forces"][stance], 0.5) <= 1e-7


# ---------------------------------------------------------------- independent solve (cvxpy)


def random_cone_active_requests(standing, rng, count, friction, objective="force"):
    """Random accelerating requests (stance sets of 3 to 6 feet, horizontal accelerations of
    2-5 m/s^2, small momentum rates, mu 0.4-0.8) that the distributor solves with at least one
    friction cone (or pyramid face) active."""
    feet, jac, com0, mass = standing
    stances = [ALL, TRIPOD_246, TRIPOD_135, [True, True, False, True, True, False],
               [True, False, True, True, False, True], [False, True, True, True, True, True]]
    d = hexapod.ForceDistributor(friction=friction, objective=objective)
    out = []
    while len(out) < count:
        stance = stances[rng.integers(len(stances))]
        angle = rng.uniform(0, 2 * math.pi)
        acc = rng.uniform(2, 5) * np.array([math.cos(angle), math.sin(angle), 0.0])
        acc[2] = rng.uniform(-1, 1)
        momentum = rng.uniform(-0.1, 0.1, 3)
        mu = rng.uniform(0.4, 0.8)
        com = com0 + np.append(rng.uniform(-0.02, 0.02, 2), 0.0)
        s = d.solve(feet, stance, com, mass, jac, com_acceleration=acc, momentum_rate=momentum,
                    mu=mu)
        if s["status"] != "solved":
            continue
        f = s["forces"][np.asarray(stance)]
        if friction == "cone":
            gap = np.hypot(f[:, 0], f[:, 1]) - mu * f[:, 2]
        else:
            gap = np.max(np.abs(f[:, :2]), axis=1) - mu / math.sqrt(2) * f[:, 2]
        if np.max(gap) > -1e-6 * np.max(np.abs(f)):
            out.append((stance, com, acc, momentum, mu))
    return out


def cvxpy_solve(cp, feet, jac, stance, com, mass, acc, momentum, mu, friction, objective):
    """The distribution problem posed and solved independently by cvxpy (Clarabel, tight
    tolerances): forces (6, 3) and the optimal objective. Posed in units of the total normal
    force ``W`` (f = W x, lever arms in units of their largest ``l``, torque costs in units of
    the mean squared Jacobian entry) so that every number is of order one."""
    legs = [i for i in range(6) if stance[i]]
    x = cp.Variable((len(legs), 3))
    total = mass * (np.asarray(acc) + [0, 0, G])
    w = total[2]
    arms = [feet[i] - com for i in legs]
    l = max(np.linalg.norm(a) for a in arms)
    constraints = [cp.sum(x, axis=0) == total / w]
    moment = 0
    for k, r in enumerate(arms):
        r = r / l
        skew = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
        moment = moment + skew @ x[k]
        if friction == "cone":
            constraints.append(cp.SOC(mu * x[k, 2], x[k, :2]))
        else:
            constraints.append(cp.abs(x[k, :2]) <= mu / math.sqrt(2) * x[k, 2])
    constraints.append(moment == np.asarray(momentum) / (w * l))
    if objective == "force":
        scale = w**2
        cost = cp.sum_squares(x)
    else:
        j2 = float(np.mean([np.sum(jac[i] ** 2) for i in legs]))
        scale = w**2 * j2
        # One sum of squares of the stacked [J_i^T x_i; sqrt(eps) x_i], over j2.
        rows = [jac[i].T @ x[k] / math.sqrt(j2) for k, i in enumerate(legs)]
        rows += [math.sqrt(1e-6 / j2) * x[k] for k in range(len(legs))]
        cost = cp.sum_squares(cp.hstack(rows))
    problem = cp.Problem(cp.Minimize(cost), constraints)
    # An active second-order cone is approached as the square root of the duality gap: ask for
    # a tiny gap, and relax it only if Clarabel stalls there (it then reports "inaccurate").
    for tol in [1e-12, 1e-11, 1e-10]:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # "Solution may be inaccurate"
            problem.solve(solver=cp.CLARABEL, tol_gap_abs=tol, tol_gap_rel=tol, tol_feas=tol,
                          max_iter=300)
        if problem.status == cp.OPTIMAL:
            break
    assert problem.status == cp.OPTIMAL, problem.status
    forces = np.zeros((6, 3))
    forces[legs] = w * x.value
    return forces, scale * problem.value


@pytest.mark.parametrize("objective", ["force", "torque"])
@pytest.mark.parametrize("friction", ["cone", "pyramid"])
def test_cone_active_optimum_matches_cvxpy(standing, rng, friction, objective):
    cp = pytest.importorskip("cvxpy")
    if "CLARABEL" not in cp.installed_solvers():
        pytest.skip("cvxpy without Clarabel")
    feet, jac, _, mass = standing
    d = hexapod.ForceDistributor(friction=friction, objective=objective)
    methods = set()
    for stance, com, acc, momentum, mu in random_cone_active_requests(
        standing, rng, 12, friction, objective
    ):
        s = d.solve(feet, stance, com, mass, jac, com_acceleration=acc, momentum_rate=momentum,
                    mu=mu)
        assert s["status"] in ("solved", "almost_solved")
        methods.add(s["method"])
        ref, value = cvxpy_solve(cp, feet, jac, stance, com, mass, acc, momentum, mu, friction,
                                 objective)
        np.testing.assert_allclose(s["forces"], ref, atol=1e-5)
        assert s["objective"] == pytest.approx(value, rel=1e-6)
        assert max(wrench_residual(feet, stance, com, mass, s["forces"], acc, momentum)) < 1e-8
    assert methods <= {"active_set", "conic"}


@pytest.mark.parametrize("friction", ["cone", "pyramid"])
def test_conic_path_matches_the_shortcuts(standing, rng, friction):
    """The same requests through Clarabel alone (no closed form, no active set)."""
    feet, jac, _, mass = standing
    fast = hexapod.ForceDistributor(friction=friction)
    conic = hexapod.ForceDistributor(friction=friction, fast_path=False, active_set=False,
                                     tolerance=1e-10)
    for stance, com, acc, momentum, mu in random_cone_active_requests(standing, rng, 8, friction):
        kw = dict(com_acceleration=acc, momentum_rate=momentum, mu=mu)
        a = fast.solve(feet, stance, com, mass, jac, **kw)
        b = conic.solve(feet, stance, com, mass, jac, **kw)
        assert b["method"] == "conic" and b["iterations"] > 0
        np.testing.assert_allclose(a["forces"], b["forces"], atol=1e-4)
        assert a["objective"] == pytest.approx(b["objective"], rel=1e-6)


# ------------------------------------------------------------------------------ infeasible


def test_com_outside_the_support_polygon(standing):
    feet, jac, com, mass = standing
    # The tripod {2, 4, 6}'s front edge runs from leg 2 to leg 6; put the CoM 5 cm beyond it.
    a, b = feet[1, :2], feet[5, :2]
    edge = (b - a) / np.linalg.norm(b - a)
    outward = np.array([-edge[1], edge[0]])
    foot_of = a + edge * np.dot(com[:2] - a, edge)
    outside = com.copy()
    outside[:2] = foot_of + 0.05 * outward
    s = hexapod.ForceDistributor().solve(feet, TRIPOD_246, outside, mass, jac)
    assert s["status"] == "infeasible"
    assert s["cause"] == "com_outside_support_polygon"
    assert s["details"]["distance"] == pytest.approx(0.05, abs=1e-9)
    assert s["method"] == "checks"
    assert np.all(s["forces"] == 0) and np.all(s["torques"] == 0) and s["objective"] == 0


@pytest.mark.parametrize(
    "stance",
    [[False] * 6, [True] + [False] * 5, [True, True] + [False] * 4, [True] + [False] * 4 + [True]],
)
def test_fewer_than_three_stance_feet(standing, stance):
    feet, jac, com, mass = standing
    s = hexapod.ForceDistributor().solve(feet, stance, com, mass, jac)
    assert s["status"] == "infeasible" and s["cause"] == "too_few_stance_feet"
    assert s["details"] == {"count": sum(stance)}
    assert isinstance(s["details"]["count"], int)


def test_friction_too_low(standing):
    feet, jac, com, mass = standing
    d = hexapod.ForceDistributor(mu=0.5)
    s = d.solve(feet, ALL, com, mass, jac, com_acceleration=(6.0, 0.0, 0.0))
    assert s["status"] == "infeasible" and s["cause"] == "friction_too_low"
    assert s["details"]["min_required_mu"] == pytest.approx(6.0 / G, abs=1e-12)
    # A yaw moment the feet cannot grip for: found by the solver.
    s = d.solve(feet, ALL, com, mass, jac, momentum_rate=(0.0, 0.0, 3.0), mu=0.3)
    assert s["cause"] == "friction_too_low" and s["method"] == "conic"
    assert s["details"]["min_required_mu"] == pytest.approx(0.3)
    assert d.solve(feet, ALL, com, mass, jac, momentum_rate=(0, 0, 3.0), mu=1.0)["status"] == (
        "solved"
    )


def test_other_causes(standing):
    feet, jac, com, mass = standing
    d = hexapod.ForceDistributor(max_normal_force_rows=True, torque_limit_rows=True)
    s = d.solve(feet, ALL, com, mass, jac, com_acceleration=(0, 0, -12.0))
    assert s["cause"] == "ground_cannot_pull" and s["details"]["normal_force"] < 0
    assert d.solve(feet, ALL, com, mass, jac, f_min=5.0)["cause"] == "normal_force_bounds"
    assert d.solve(feet, ALL, com, mass, jac, f_max=4.0)["cause"] == "normal_force_bounds"
    s = d.solve(feet, TRIPOD_246, com, mass, jac, torque_limit=0.02)
    assert s["cause"] == "torque_limits" and s["details"] == {}


# ------------------------------------------------------------------------------ bad input


def test_bad_input_raises_value_error_with_the_rust_message(standing):
    feet, jac, com, mass = standing
    d = hexapod.ForceDistributor()
    bad = feet.copy()
    bad[0, 1] = np.nan
    with pytest.raises(ValueError, match=r"^the foot position of leg 1 \(LF\) must be finite, "
                                         r"got NaN$"):
        d.solve(bad, ALL, com, mass)
    # A swing leg's entries are ignored, NaN included.
    assert d.solve(bad, TRIPOD_246, com, mass)["status"] == "solved"
    badj = jac.copy()
    badj[3, 0, 0] = np.inf
    with pytest.raises(ValueError, match=r"^the leg Jacobian of leg 4 \(RR\) must be finite"):
        d.solve(feet, ALL, com, mass, badj)
    with pytest.raises(ValueError, match=r"^the total mass must be positive, got -1 kg$"):
        d.solve(feet, ALL, com, -1.0)
    with pytest.raises(ValueError, match=r"^the total mass must be finite, got NaN$"):
        d.solve(feet, ALL, com, math.nan)
    with pytest.raises(ValueError, match=r"^the centre of mass must be finite, got inf$"):
        d.solve(feet, ALL, [0, math.inf, 0], mass)
    with pytest.raises(ValueError, match=r"^the friction coefficient must be positive, got 0$"):
        d.solve(feet, ALL, com, mass, mu=0.0)
    with pytest.raises(ValueError, match=r"^the minimum normal force must be >= 0, got -1 N$"):
        d.solve(feet, ALL, com, mass, f_min=-1.0)
    with pytest.raises(ValueError, match=r"^the request sets max_normal_force, but the "
                                         r"distributor was built without its rows "
                                         r"\(max_normal_force_rows\)$"):
        d.solve(feet, ALL, com, mass, f_max=10.0)
    with pytest.raises(ValueError, match=r"^the force weight of leg 2 \(LM\) must be positive, "
                                         r"got 0$"):
        d.solve(feet, ALL, com, mass, weights=[1, 0, 1, 1, 1, 1])
    with pytest.raises(ValueError, match=r"^feet must have shape \(6, 3\), got shape \(5, 3\)$"):
        d.solve(feet[:5], ALL, com, mass)
    with pytest.raises(ValueError, match=r"^stance must have shape \(6,\)"):
        d.solve(feet, ALL[:5], com, mass)
    with pytest.raises(ValueError, match=r"^stance must hold booleans"):
        d.solve(feet, [2, 1, 1, 1, 1, 1], com, mass)
    with pytest.raises(ValueError, match=r"^jacobians must have shape \(6, 3, 3\)"):
        d.solve(feet, ALL, com, mass, jac[:, :2])
    with pytest.raises(ValueError, match=r"^com_acceleration must have shape \(3,\)"):
        d.solve(feet, ALL, com, mass, com_acceleration=(1.0, 2.0))
    with pytest.raises(ValueError, match=r"^jacobians .* are needed"):
        hexapod.ForceDistributor(objective="torque").solve(feet, ALL, com, mass)
    with pytest.raises(ValueError, match=r"^jacobians .* are needed"):
        hexapod.ForceDistributor(torque_limit=1.5).solve(feet, ALL, com, mass)
    with pytest.raises(ValueError, match=r"^weights apply to objective='force' only"):
        hexapod.ForceDistributor(objective="torque").solve(feet, ALL, com, mass, jac,
                                                           weights=np.ones(6))
    with pytest.raises(ValueError, match="must be finite"):
        d.solve_robot(hexapod.Robot(), np.full(18, np.nan), POSE, ALL)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"friction": "square"}, r"^friction must be 'cone' or 'pyramid', got 'square'$"),
        ({"objective": "energy"}, r"^objective must be 'force' or 'torque', got 'energy'$"),
        ({"mu": -0.1}, r"^the friction coefficient must be positive, got -0.1$"),
        ({"mu": math.nan}, r"^the friction coefficient must be positive, got NaN$"),
        ({"f_min": 2.0, "f_max": 1.0},
         r"^the maximum normal force \(1 N\) must be positive and >= the minimum \(2 N\)$"),
        ({"torque_limit": [1.5, 0.0, 1.5]},
         r"^the torque limit of joint 1 of leg 1 \(LF\) must be positive, got 0 N.m$"),
        ({"torque_limit": np.ones((6, 2))}, r"^torque_limit must have shape"),
        ({"objective": "torque", "regularization": 0.0},
         r"^the torque objective's regularization must be positive, got 0 m\^2$"),
        ({"tolerance": 0.0},
         r"^the distributor could not be set up: the tolerance must be positive and finite, "
         r"got 0$"),
        ({"max_iterations": 0},
         r"^the distributor could not be set up: the iteration limit must be at least 1$"),
        ({"f_min": 1.0, "min_normal_force_rows": False},
         r"^the request sets min_normal_force > 0, but the distributor was built without its "
         r"rows \(min_normal_force_rows\)$"),
    ],
)
def test_bad_settings_raise_value_error(kwargs, message):
    with pytest.raises(ValueError, match=message):
        hexapod.ForceDistributor(**kwargs)


def test_attributes_and_repr():
    d = hexapod.ForceDistributor("pyramid", "force", mu=0.7, f_min=0.5, f_max=20.0,
                                 torque_limit=[1.5, 1.5, 1.5])
    assert d.friction == "pyramid" and d.objective == "force"
    assert d.mu == 0.7 and d.f_min == 0.5 and d.f_max == 20.0
    np.testing.assert_array_equal(d.torque_limit, np.full((6, 3), 1.5))
    np.testing.assert_array_equal(d.weights, np.ones(6))
    assert d.settings["friction"] == "pyramid" and d.settings["max_iterations"] == 50
    assert repr(d).startswith("ForceDistributor(friction='pyramid'")
    assert hexapod.ForceDistributor(objective="torque").weights is None
    assert hexapod.ForceDistributor.STATUSES == ["solved", "almost_solved", "infeasible",
                                                 "failed"]
    assert "ForceDistributor" in hexapod.__all__


# ------------------------------------------------------------------------------ batch


def batch_cases(standing, rng, n):
    feet, jac, com0, mass = standing
    stances = [ALL, TRIPOD_246, TRIPOD_135, [True, True] + [False] * 4,
               [True, True, False, True, True, False]]
    stance = np.array([stances[k % len(stances)] for k in range(n)])
    feet = np.repeat(feet[None], n, axis=0) + rng.normal(0, 0.005, (n, 6, 3)) * [1, 1, 0]
    jac = np.repeat(jac[None], n, axis=0)
    com = com0 + np.column_stack([rng.uniform(-0.03, 0.03, (n, 2)), np.zeros(n)])
    acc = rng.uniform(-5, 5, (n, 3)) * [1, 1, 0.3]
    momentum = rng.uniform(-0.2, 0.2, (n, 3))
    return feet, stance, com, mass, jac, acc, momentum


@pytest.mark.parametrize("objective", ["force", "torque"])
def test_batch_equals_single_rows(standing, rng, objective):
    feet, stance, com, mass, jac, acc, momentum = batch_cases(standing, rng, 40)
    d = hexapod.ForceDistributor(objective=objective, mu=0.6)
    b = d.solve_batch(feet, stance, com, mass, jac, acc, momentum)
    assert b["forces"].shape == (40, 6, 3) and b["torques"].shape == (40, 6, 3)
    for key in ["status", "cause", "method", "objective", "iterations"]:
        assert b[key].shape == (40,)
    assert b["status"].dtype == np.int8 and b["iterations"].dtype == np.int64
    statuses = set()
    for r in range(40):
        s = d.solve(feet[r], stance[r], com[r], mass, jac[r], acc[r], momentum[r])
        assert hexapod.ForceDistributor.STATUSES[b["status"][r]] == s["status"]
        assert hexapod.ForceDistributor.METHODS[b["method"][r]] == s["method"]
        cause = b["cause"][r]
        assert (hexapod.ForceDistributor.CAUSES[cause] if cause >= 0 else None) == s["cause"]
        np.testing.assert_array_equal(b["forces"][r], s["forces"])
        np.testing.assert_array_equal(b["torques"][r], s["torques"])
        assert b["objective"][r] == s["objective"]
        assert b["iterations"][r] == s["iterations"]
        statuses.add(s["status"])
        if s["status"] != "solved":
            assert np.all(b["forces"][r] == 0)
    assert {"solved", "infeasible"} <= statuses


def test_batch_broadcasts_and_omits_torques_without_jacobians(standing):
    feet, _, com, mass = standing
    n = 5
    acc = np.column_stack([np.linspace(0, 4, n), np.zeros(n), np.zeros(n)])
    d = hexapod.ForceDistributor()
    b = d.solve_batch(np.repeat(feet[None], n, axis=0), ALL, com, mass, com_acceleration=acc)
    assert b["torques"] is None
    for r in range(n):
        s = d.solve(feet, ALL, com, mass, com_acceleration=acc[r])
        np.testing.assert_array_equal(b["forces"][r], s["forces"])
    empty = d.solve_batch(np.zeros((0, 6, 3)), np.zeros((0, 6), bool), np.zeros((0, 3)), mass)
    assert empty["forces"].shape == (0, 6, 3) and empty["status"].shape == (0,)


def test_batch_bad_input_names_the_row(standing, rng):
    feet, stance, com, mass, jac, acc, momentum = batch_cases(standing, rng, 6)
    d = hexapod.ForceDistributor()
    bad = feet.copy()
    bad[3, 0, 2] = np.nan
    stance[3] = True
    with pytest.raises(ValueError, match=r"^row 3: the foot position of leg 1 \(LF\) must be "
                                         r"finite, got NaN$"):
        d.solve_batch(bad, stance, com, mass, jac, acc)
    with pytest.raises(ValueError, match=r"^row 0: the total mass must be positive"):
        d.solve_batch(feet, stance, com, 0.0)
    bad_stance = stance.astype(float)
    bad_stance[2, 1] = 0.5
    with pytest.raises(ValueError, match=r"^row 2: stance must hold booleans"):
        d.solve_batch(feet, bad_stance, com, mass)
    with pytest.raises(ValueError, match=r"^com must have shape \(6, 3\) or \(3,\)"):
        d.solve_batch(feet, stance, com[:4], mass)
    with pytest.raises(ValueError, match=r"^jacobians must have shape \(6, 6, 3, 3\)"):
        d.solve_batch(feet, stance, com, mass, jac[:1])
    with pytest.raises(ValueError, match=r"^feet must have shape \(N, 6, 3\)"):
        d.solve_batch(feet[0], stance, com, mass)
    # The distributor is usable after an error.
    assert d.solve_batch(feet, stance, com, mass)["forces"].shape == (6, 6, 3)


def test_batch_from_threads(standing, rng):
    """Batches from several threads share the one solver (the GIL is released) and give the
    answers of one thread."""
    feet, stance, com, mass, jac, acc, momentum = batch_cases(standing, rng, 60)
    d = hexapod.ForceDistributor()
    expected = d.solve_batch(feet, stance, com, mass, jac, acc, momentum)["forces"]
    results = [None] * 4

    def work(k):
        results[k] = d.solve_batch(feet, stance, com, mass, jac, acc, momentum)["forces"]

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results:
        np.testing.assert_array_equal(r, expected)
