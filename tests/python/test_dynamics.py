"""Tests of the dynamics bindings (`hexapod.Dynamics`): an independent cross-check against
Pinocchio (PyPI package `pin`, which builds its own model from assets/phantomx.urdf), identities
between the methods, batch forms and errors."""

import math
import pickle
from pathlib import Path

import numpy as np
import pytest

import hexapod

pin = pytest.importorskip("pinocchio")

URDF = Path(__file__).parents[2] / "assets" / "phantomx.urdf"
LEGS = range(1, 7)
GRAVITY = np.array([0.0, 0.0, -9.81])
STATES = 25  # random states of the Pinocchio cross-check
TOLERANCE = 1e-10  # relative, see `relative_difference`


def relative_difference(ours, theirs):
    """max |ours - theirs| / max(1, max |theirs|)."""
    ours, theirs = np.asarray(ours), np.asarray(theirs)
    assert ours.shape == theirs.shape, (ours.shape, theirs.shape)
    return float(np.max(np.abs(ours - theirs)) / max(1.0, np.max(np.abs(theirs))))


@pytest.fixture(scope="module")
def robot():
    return hexapod.Robot.from_urdf(URDF)


@pytest.fixture(scope="module")
def dyn(robot):
    return hexapod.Dynamics(robot)


@pytest.fixture
def rng():
    return np.random.default_rng(20240617)


def random_quaternions(rng, n):
    """n uniformly distributed unit quaternions (x, y, z, w)."""
    quat = rng.normal(size=(n, 4))
    return quat / np.linalg.norm(quat, axis=1, keepdims=True)


def random_states(rng, n):
    """n random states: q (n, 25) with the base anywhere in [-1, 1]^3 at a random orientation
    and joints in [-2.5, 2.5]; v, a (n, 24) in [-2, 2]; tau (n, 24) in [-2, 2]; foot forces
    (n, 6, 3) in [-10, 10] N."""
    q = np.concatenate(
        [rng.uniform(-1, 1, (n, 3)), random_quaternions(rng, n), rng.uniform(-2.5, 2.5, (n, 18))],
        axis=1,
    )
    v = rng.uniform(-2, 2, (n, 24))
    a = rng.uniform(-2, 2, (n, 24))
    tau = rng.uniform(-2, 2, (n, 24))
    forces = rng.uniform(-10, 10, (n, 6, 3))
    return q, v, a, tau, forces


# --- Pinocchio -------------------------------------------------------------------------------


class Pinocchio:
    """Pinocchio's free-flyer model of the URDF, with the maps between its q and v and ours:
    the free-flyer parts (q[0:7], v[0:6]) have the same layout, the 18 joints are matched by
    name."""

    def __init__(self, robot, gravity=GRAVITY):
        self.model = pin.buildModelFromUrdf(str(URDF), pin.JointModelFreeFlyer())
        self.model.gravity.linear = np.asarray(gravity, dtype=float)
        self.data = self.model.createData()
        joints = [self.model.joints[self.model.getJointId(n)] for n in robot.joint_names]
        self.q_index = np.concatenate([np.arange(7), [j.idx_q for j in joints]])
        self.v_index = np.concatenate([np.arange(6), [j.idx_v for j in joints]])
        assert sorted(self.q_index) == list(range(25)) and sorted(self.v_index) == list(range(24))
        self.tibia = [self.model.getJointId(f"leg{k}_tibia_joint") for k in LEGS]
        self.foot = [self.model.getFrameId(f"leg{k}_foot") for k in LEGS]

    def q(self, q):
        """Our configuration (25,) in Pinocchio's order."""
        out = np.empty(25)
        out[self.q_index] = q
        return out

    def v(self, v):
        """Our tangent vector (24,) in Pinocchio's order."""
        out = np.empty(24)
        out[self.v_index] = v
        return out

    def ours_q(self, pin_q):
        return np.asarray(pin_q)[self.q_index]

    def ours_v(self, pin_v):
        """Pinocchio's tangent vector (24,) in our order (columns of a matrix too)."""
        return np.asarray(pin_v)[..., self.v_index]

    def external_forces(self, pin_q, forces, moments=None):
        """The world-frame foot forces (6, 3), and moments about the foot points (6, 3, world
        axes), as Pinocchio's external forces: each a spatial force in its tibia joint's local
        frame, f_local = R_tibia^T F applied at the foot point p_foot_local, moment
        p_foot_local x f_local + R_tibia^T N."""
        if moments is None:
            moments = np.zeros_like(forces)
        model, data = self.model, self.data
        pin.framesForwardKinematics(model, data, pin_q)
        fext = pin.StdVec_Force()
        for _ in range(model.njoints):
            fext.append(pin.Force.Zero())
        for joint, frame, force, moment in zip(self.tibia, self.foot, forces, moments):
            placement = data.oMi[joint]
            rotation = placement.rotation
            foot_local = rotation.T @ (data.oMf[frame].translation - placement.translation)
            f_local = rotation.T @ force
            fext[joint] = pin.Force(f_local, np.cross(foot_local, f_local) + rotation.T @ moment)
        return fext


@pytest.fixture(scope="module")
def pinocchio(robot):
    return Pinocchio(robot)


QUANTITIES = [
    "rnea",
    "rnea with foot forces",
    "rnea with foot wrenches",
    "mass matrix",
    "nonlinear effects",
    "gravity forces",
    "forward dynamics",
    "forward dynamics with foot forces",
    "centre of mass",
    "centre of mass velocity",
    "linear momentum",
    "angular momentum",
    "linear momentum rate",
    "angular momentum rate",
    "foot jacobians",
    "integrate",
]


def pinocchio_differences(dyn, pinocchio, rng, n=STATES):
    """The largest relative difference (see `relative_difference`) between our results and
    Pinocchio's over n random states, for each of QUANTITIES. Ours come from batch calls."""
    model, data = pinocchio.model, pinocchio.data
    q, v, a, tau, forces = random_states(rng, n)
    moments = rng.uniform(-0.5, 0.5, size=forces.shape)
    dt = 0.37
    ours = {
        "rnea": dyn.rnea(q, v, a),
        "rnea with foot forces": dyn.rnea(q, v, a, forces),
        "rnea with foot wrenches": dyn.rnea(q, v, a, forces, foot_moments=moments),
        "mass matrix": dyn.mass_matrix(q),
        "nonlinear effects": dyn.nonlinear_effects(q, v),
        "gravity forces": dyn.gravity_forces(q),
        "forward dynamics": dyn.forward_dynamics(q, v, tau),
        "forward dynamics with foot forces": dyn.forward_dynamics(q, v, tau, forces),
        "foot jacobians": dyn.foot_jacobians(q),
        "integrate": dyn.integrate(q, v, dt),
    }
    centroidal = dyn.centroidal(q, v, a)
    for key, name in [
        ("com", "centre of mass"),
        ("com_velocity", "centre of mass velocity"),
        ("linear_momentum", "linear momentum"),
        ("angular_momentum", "angular momentum"),
        ("linear_momentum_rate", "linear momentum rate"),
        ("angular_momentum_rate", "angular momentum rate"),
    ]:
        ours[name] = centroidal[key]
    worst = dict.fromkeys(QUANTITIES, 0.0)

    def check(name, row, theirs):
        worst[name] = max(worst[name], relative_difference(ours[name][row], theirs))

    for i in range(n):
        pq, pv, pa, ptau = pinocchio.q(q[i]), pinocchio.v(v[i]), pinocchio.v(a[i]), pinocchio.v(tau[i])
        fext = pinocchio.external_forces(pq, forces[i])
        check("rnea", i, pinocchio.ours_v(pin.rnea(model, data, pq, pv, pa)))
        check("rnea with foot forces", i, pinocchio.ours_v(pin.rnea(model, data, pq, pv, pa, fext)))
        wrenches = pinocchio.external_forces(pq, forces[i], moments[i])
        check("rnea with foot wrenches", i, pinocchio.ours_v(pin.rnea(model, data, pq, pv, pa, wrenches)))
        # crba fills the upper triangle only.
        upper = np.triu(pin.crba(model, data, pq))
        mass = upper + np.triu(upper, 1).T
        check("mass matrix", i, pinocchio.ours_v(pinocchio.ours_v(mass).T))
        check("nonlinear effects", i, pinocchio.ours_v(pin.nonLinearEffects(model, data, pq, pv)))
        check("gravity forces", i, pinocchio.ours_v(pin.computeGeneralizedGravity(model, data, pq)))
        check("forward dynamics", i, pinocchio.ours_v(pin.aba(model, data, pq, pv, ptau)))
        check(
            "forward dynamics with foot forces",
            i,
            pinocchio.ours_v(pin.aba(model, data, pq, pv, ptau, fext)),
        )
        check("centre of mass", i, pin.centerOfMass(model, data, pq))
        pin.centerOfMass(model, data, pq, pv)
        check("centre of mass velocity", i, data.vcom[0])
        # hg: momentum about the centre of mass, world axes; dhg: its time derivative.
        hg = pin.computeCentroidalMomentum(model, data, pq, pv)
        check("linear momentum", i, hg.linear)
        check("angular momentum", i, hg.angular)
        dhg = pin.computeCentroidalMomentumTimeVariation(model, data, pq, pv, pa)
        check("linear momentum rate", i, dhg.linear)
        check("angular momentum rate", i, dhg.angular)
        jacobians = np.empty((6, 3, 24))
        for leg, frame in enumerate(pinocchio.foot):
            full = pin.computeFrameJacobian(model, data, pq, frame, pin.LOCAL_WORLD_ALIGNED)
            jacobians[leg] = pinocchio.ours_v(full[:3])
        check("foot jacobians", i, jacobians)
        check("integrate", i, pinocchio.ours_q(pin.integrate(model, pq, pv * dt)))
    return worst


@pytest.fixture(scope="module")
def differences(dyn, pinocchio):
    return pinocchio_differences(dyn, pinocchio, np.random.default_rng(31415))


@pytest.mark.parametrize("quantity", QUANTITIES)
def test_agrees_with_pinocchio(differences, quantity):
    assert differences[quantity] <= TOLERANCE, f"{quantity}: {differences[quantity]:.3g}"


def test_agrees_with_pinocchio_under_another_gravity(robot, rng):
    gravity = np.array([1.5, -2.0, -7.0])
    dyn = hexapod.Dynamics(robot, gravity)
    np.testing.assert_array_equal(dyn.gravity, gravity)
    pinocchio = Pinocchio(robot, gravity)
    model, data = pinocchio.model, pinocchio.data
    q, v, a, tau, forces = random_states(rng, 5)
    for i in range(5):
        pq, pv, pa = pinocchio.q(q[i]), pinocchio.v(v[i]), pinocchio.v(a[i])
        theirs = pinocchio.ours_v(pin.rnea(model, data, pq, pv, pa))
        assert relative_difference(dyn.rnea(q[i], v[i], a[i]), theirs) <= TOLERANCE
        theirs = pinocchio.ours_v(pin.computeGeneralizedGravity(model, data, pq))
        assert relative_difference(dyn.gravity_forces(q[i]), theirs) <= TOLERANCE
    off = hexapod.Dynamics(robot, gravity=[0, 0, 0])
    np.testing.assert_array_equal(off.gravity_forces(q), np.zeros((5, 24)))


def test_model_matches_pinocchio(dyn, pinocchio):
    assert (dyn.nq, dyn.nv) == (pinocchio.model.nq, pinocchio.model.nv) == (25, 24)
    assert abs(dyn.total_mass - pin.computeTotalMass(pinocchio.model)) < 1e-12
    np.testing.assert_array_equal(dyn.gravity, GRAVITY)
    np.testing.assert_array_equal(pinocchio.ours_q(pin.neutral(pinocchio.model)), dyn.neutral())


def test_configuration_uses_ros_rpy(dyn, pinocchio, rng):
    for _ in range(20):
        position, rpy, joints = rng.uniform(-1, 1, 3), rng.uniform(-3, 3, 3), rng.uniform(-2, 2, 18)
        q = dyn.configuration(position, rpy, joints)
        assert q.shape == (25,)
        np.testing.assert_array_equal(q[:3], position)
        np.testing.assert_array_equal(q[7:], joints)
        assert abs(np.linalg.norm(q[3:7]) - 1) < 1e-15
        rotation = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
        np.testing.assert_allclose(rotation, pin.rpy.rpyToMatrix(*rpy), rtol=0, atol=1e-14)


# --- identities ------------------------------------------------------------------------------


def test_foot_moments_alone_act_with_zero_foot_forces(dyn, rng):
    q, v, a, _, forces = random_states(rng, 5)
    moments = forces / 10
    alone = dyn.rnea(q, v, a, foot_moments=moments)
    assert np.array_equal(alone, dyn.rnea(q, v, a, np.zeros_like(forces), moments))
    # Zero moments: the wrench recursion gives the force-only one.
    with_zero = dyn.rnea(q, v, a, forces, foot_moments=np.zeros_like(forces))
    assert relative_difference(with_zero, dyn.rnea(q, v, a, forces)) <= 1e-15
    assert relative_difference(alone, dyn.rnea(q, v, a)) > 1e-6


def test_batch_equals_single_rows(dyn, rng):
    n = 4
    q, v, a, tau, forces = random_states(rng, n)
    leg_q, leg_v, leg_a = (rng.uniform(-2, 2, (n, 3)) for _ in range(3))
    batch_and_single = [
        (lambda s: dyn.rnea(q[s], v[s], a[s]), (24,)),
        (lambda s: dyn.rnea(q[s], v[s], a[s], forces[s]), (24,)),
        (lambda s: dyn.rnea(q[s], v[s], a[s], forces[s], forces[s] / 10), (24,)),
        (lambda s: dyn.mass_matrix(q[s]), (24, 24)),
        (lambda s: dyn.nonlinear_effects(q[s], v[s]), (24,)),
        (lambda s: dyn.gravity_forces(q[s]), (24,)),
        (lambda s: dyn.forward_dynamics(q[s], v[s], tau[s]), (24,)),
        (lambda s: dyn.forward_dynamics(q[s], v[s], tau[s], forces[s]), (24,)),
        (lambda s: dyn.integrate(q[s], v[s], 0.01), (25,)),
        (lambda s: dyn.foot_jacobian(q[s], 3), (3, 24)),
        (lambda s: dyn.foot_jacobians(q[s]), (6, 3, 24)),
        (lambda s: dyn.configuration(q[s][..., :3], leg_q[s], q[s][..., 7:]), (25,)),
        (lambda s: dyn.leg_rnea(2, leg_q[s], leg_v[s], leg_a[s]), (3,)),
        (lambda s: dyn.leg_rnea(2, leg_q[s], leg_v[s], leg_a[s], forces[s][..., 0, :]), (3,)),
        (lambda s: dyn.leg_mass_matrix(5, leg_q[s]), (3, 3)),
    ]
    for fn, shape in batch_and_single:
        batch = fn(slice(None))
        assert batch.shape == (n, *shape) and batch.dtype == np.float64
        for i in range(n):
            single = fn(i)
            assert single.shape == shape
            np.testing.assert_array_equal(single, batch[i])
    dicts = [
        (lambda s: dyn.centroidal(q[s], v[s], a[s]), {"mass"}),
        (lambda s: dyn.leg_terms(4, leg_q[s]), set()),
        (lambda s: dyn.paper_leg_terms(4, leg_q[s]), {"lengths", "masses", "inertias"}),
        (lambda s: dyn.paper_leg_terms(4, leg_q[s], "printed"), {"lengths", "masses", "inertias"}),
    ]
    for fn, constant in dicts:
        batch = fn(slice(None))
        for i in range(n):
            single = fn(i)
            assert single.keys() == batch.keys()
            for key in single:
                if key in constant:
                    np.testing.assert_array_equal(single[key], batch[key])
                else:
                    np.testing.assert_array_equal(single[key], batch[key][i])


def test_inverse_dynamics_undoes_forward_dynamics(dyn, rng):
    q, v, _, tau, forces = random_states(rng, 20)
    for f in (None, forces):
        a = dyn.forward_dynamics(q, v, tau, f)
        back = dyn.rnea(q, v, a, f)
        assert relative_difference(back, tau) <= 1e-9
        for i in range(3):
            a = dyn.forward_dynamics(q[i], v[i], tau[i], None if f is None else f[i])
            assert relative_difference(dyn.rnea(q[i], v[i], a, None if f is None else f[i]), tau[i]) <= 1e-9


def test_rnea_is_mass_matrix_times_acceleration_plus_nonlinear_effects(dyn, rng):
    q, v, a, _, forces = random_states(rng, 10)
    m = dyn.mass_matrix(q)
    h = dyn.nonlinear_effects(q, v)
    tau = dyn.rnea(q, v, a)
    np.testing.assert_allclose(tau, np.einsum("nij,nj->ni", m, a) + h, rtol=0, atol=1e-10)
    # Foot forces enter as J^T F.
    jt_f = np.einsum("nkij,nki->nj", dyn.foot_jacobians(q), forces)
    np.testing.assert_allclose(dyn.rnea(q, v, a, forces), tau - jt_f, rtol=0, atol=1e-10)
    # The foot Jacobian of each leg is the matching entry of foot_jacobians.
    for leg in LEGS:
        np.testing.assert_array_equal(dyn.foot_jacobian(q, leg), dyn.foot_jacobians(q)[:, leg - 1])


def test_centroidal_is_consistent(dyn, rng):
    q, v, a, _, _ = random_states(rng, 10)
    c = dyn.centroidal(q, v, a)
    assert c["mass"] == dyn.total_mass
    for key in c.keys() - {"mass"}:
        assert c[key].shape == (10, 3), key
    np.testing.assert_allclose(c["linear_momentum"], c["mass"] * c["com_velocity"], rtol=0, atol=1e-14)
    # The base force of the inverse dynamics (body frame) is the momentum rate less gravity's.
    tau = dyn.rnea(q, v, a)
    for i in range(10):
        x, y, z, w = q[i, 3:7]
        rotation = pin.Quaternion(w, x, y, z).toRotationMatrix()
        net = rotation @ tau[i, :3]
        expected = c["linear_momentum_rate"][i] - c["mass"] * GRAVITY
        np.testing.assert_allclose(net, expected, rtol=0, atol=1e-10)


def test_integrate_keeps_a_unit_quaternion(dyn, rng):
    q, v, _, _, _ = random_states(rng, 50)
    moved = dyn.integrate(q, v, 1.3)
    np.testing.assert_allclose(np.linalg.norm(moved[:, 3:7], axis=1), 1, rtol=0, atol=1e-14)
    np.testing.assert_allclose(moved[:, 7:], q[:, 7:] + 1.3 * v[:, 6:], rtol=0, atol=1e-14)
    back = dyn.integrate(moved, v, -1.3)
    np.testing.assert_allclose(back, q, rtol=0, atol=1e-12)


def test_fixed_hip_leg_equals_floating_base_held(dyn, robot, rng):
    """At the identity base pose with zero base velocity and acceleration, the joint torques of
    the floating base are those of the six fixed-hip legs (foot forces turned from the world
    frame, which is the body frame here, into each hip frame)."""
    n = 10
    joints = rng.uniform(-2.5, 2.5, (n, 18))
    q = dyn.configuration(np.zeros((n, 3)), np.zeros((n, 3)), joints)
    v = np.zeros((n, 24))
    a = np.zeros((n, 24))
    v[:, 6:] = rng.uniform(-3, 3, (n, 18))
    a[:, 6:] = rng.uniform(-5, 5, (n, 18))
    forces = rng.uniform(-10, 10, (n, 6, 3))
    tau = dyn.rnea(q, v, a, forces)
    tau_free = dyn.rnea(q, v, a)
    mass = dyn.mass_matrix(q)
    for leg, yaw in zip(LEGS, robot.hip_yaws):
        cols = slice(6 + 3 * (leg - 1), 9 + 3 * (leg - 1))
        c, s = math.cos(yaw), math.sin(yaw)
        body_to_hip = np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]])
        hip_forces = forces[:, leg - 1] @ body_to_hip.T
        leg_q, leg_v, leg_a = q[:, 7 + 3 * (leg - 1) : 10 + 3 * (leg - 1)], v[:, cols], a[:, cols]
        alone = dyn.leg_rnea(leg, leg_q, leg_v, leg_a, hip_forces)
        np.testing.assert_allclose(alone, tau[:, cols], rtol=0, atol=1e-10)
        alone = dyn.leg_rnea(leg, leg_q, leg_v, leg_a)
        np.testing.assert_allclose(alone, tau_free[:, cols], rtol=0, atol=1e-10)
        np.testing.assert_allclose(dyn.leg_mass_matrix(leg, leg_q), mass[:, cols, cols], rtol=0, atol=1e-14)


def test_leg_terms_rebuild_the_leg_dynamics(dyn, rng):
    for leg in LEGS:
        q, dq, ddq = (rng.uniform(-2, 2, 3) for _ in range(3))
        t = dyn.leg_terms(leg, q)
        assert set(t) == {"mass_matrix", "coriolis", "centrifugal", "gravity"}
        np.testing.assert_array_equal(t["mass_matrix"], dyn.leg_mass_matrix(leg, q))
        products = np.array([dq[0] * dq[1], dq[0] * dq[2], dq[1] * dq[2]])
        rebuilt = t["mass_matrix"] @ ddq + t["coriolis"] @ products + t["centrifugal"] @ dq**2 + t["gravity"]
        np.testing.assert_allclose(dyn.leg_rnea(leg, q, dq, ddq), rebuilt, rtol=0, atol=1e-12)
        np.testing.assert_allclose(t["gravity"], dyn.leg_rnea(leg, q, [0, 0, 0], [0, 0, 0]), rtol=0, atol=0)


def test_paper_closed_forms_differ_where_the_errata_say(dyn, pinocchio, rng):
    """The printed M misses Izz3 in m22 (and has a wrong m11); m23, m33 and G agree with the
    corrected form."""
    for leg in LEGS:
        tibia = pinocchio.model.inertias[pinocchio.tibia[leg - 1]]
        izz3 = tibia.inertia[2, 2]  # Pinocchio's inertia about the centre, tibia joint axes
        qs = rng.uniform(-2, 2, (10, 3))
        corrected = dyn.paper_leg_terms(leg, qs)
        printed = dyn.paper_leg_terms(leg, qs, form="printed")
        assert corrected["inertias"][2, 2] == pytest.approx(izz3, rel=1e-12)
        assert corrected["masses"][2] == pytest.approx(tibia.mass, rel=1e-15)
        np.testing.assert_array_equal(corrected["lengths"], dyn.robot.lengths[leg - 1])
        m_c, m_p = corrected["mass_matrix"], printed["mass_matrix"]
        np.testing.assert_allclose(m_c[:, 1, 1] - m_p[:, 1, 1], izz3, rtol=1e-12, atol=0)
        np.testing.assert_allclose(m_c[:, 1, 2], m_p[:, 1, 2], rtol=0, atol=1e-15)
        np.testing.assert_allclose(m_c[:, 2, 2], m_p[:, 2, 2], rtol=0, atol=1e-15)
        np.testing.assert_allclose(corrected["gravity"], printed["gravity"], rtol=0, atol=1e-14)
        assert np.max(np.abs(m_c[:, 0, 0] - m_p[:, 0, 0]) / m_c[:, 0, 0]) > 0.01
        assert corrected["gravity"].shape == (10, 3) and m_c.shape == (10, 3, 3)
        np.testing.assert_array_equal(m_c, np.transpose(m_c, (0, 2, 1)))


def test_inputs_are_converted(dyn, rng):
    q, v, a, _, forces = random_states(rng, 3)
    expected = dyn.rnea(q, v, a, forces)
    np.testing.assert_array_equal(dyn.rnea(q.tolist(), v.tolist(), a.tolist(), forces.tolist()), expected)
    np.testing.assert_array_equal(dyn.rnea(np.asfortranarray(q), v, a, forces), expected)
    neutral = np.zeros(25, dtype=np.int64)
    neutral[6] = 1
    np.testing.assert_array_equal(dyn.gravity_forces(neutral), dyn.gravity_forces(dyn.neutral()))
    np.testing.assert_array_equal(dyn.rnea(q[:, ::1], v[::-1][::-1], a, forces[:, :, :]), expected)
    # Strided views.
    wide = np.zeros((3, 50))
    wide[:, ::2] = q
    np.testing.assert_array_equal(dyn.rnea(wide[:, ::2], v, a, forces), expected)
    assert dyn.rnea(np.zeros((0, 25)), np.zeros((0, 24)), np.zeros((0, 24))).shape == (0, 24)
    assert dyn.mass_matrix(np.zeros((0, 25))).shape == (0, 24, 24)


def test_pickle_and_repr(dyn, robot):
    other = hexapod.Dynamics(robot, gravity=(0.0, 0.5, -3.0))
    for d in (dyn, other):
        back = pickle.loads(pickle.dumps(d))
        np.testing.assert_array_equal(back.gravity, d.gravity)
        q = d.neutral()
        np.testing.assert_array_equal(back.gravity_forces(q), d.gravity_forces(q))
    assert "Dynamics(" in repr(dyn) and "nq=25" in repr(dyn)
    assert hexapod.Dynamics().total_mass == pytest.approx(2.65, abs=1e-9)
    assert isinstance(dyn.robot, hexapod.Robot) and dyn.robot.urdf == robot.urdf
    assert "Dynamics" in hexapod.__all__


# --- errors ----------------------------------------------------------------------------------


def test_bad_input_raises_value_error(dyn):
    q, zero = dyn.neutral(), np.zeros(24)
    bad = q.copy()
    bad[9] = np.nan
    with pytest.raises(ValueError, match=r"^configuration must be finite, but entry 9 is NaN$"):
        dyn.rnea(bad, zero, zero)
    bad = q.copy()
    bad[6] = 2.0
    message = r"^the base quaternion \(entries 3..7 of q, x y z w\) has norm 2, it must be 1 \(to 1e-9\)$"
    for call in (
        lambda: dyn.rnea(bad, zero, zero),
        lambda: dyn.mass_matrix(bad),
        lambda: dyn.forward_dynamics(bad, zero, zero),
        lambda: dyn.integrate(bad, zero, 0.1),
        lambda: dyn.foot_jacobian(bad, 1),
        lambda: dyn.foot_jacobians(bad),
        lambda: dyn.centroidal(bad, zero, zero),
        lambda: dyn.gravity_forces(bad),
        lambda: dyn.nonlinear_effects(bad, zero),
    ):
        with pytest.raises(ValueError, match=message):
            call()
    # Batch errors name the row.
    batch = np.tile(q, (4, 1))
    batch[2, 6] = 2.0
    with pytest.raises(ValueError, match=r"^row 2: the base quaternion"):
        dyn.mass_matrix(batch)
    v = zero.copy()
    v[3] = np.inf
    with pytest.raises(ValueError, match="^velocity must be finite, but entry 3 is inf$"):
        dyn.rnea(q, v, zero)
    with pytest.raises(ValueError, match="^acceleration must be finite"):
        dyn.rnea(q, zero, v)
    with pytest.raises(ValueError, match="^generalized forces must be finite"):
        dyn.forward_dynamics(q, zero, v)
    forces = np.zeros((6, 3))
    forces[1, 1] = np.nan
    with pytest.raises(ValueError, match="^foot forces must be finite"):
        dyn.rnea(q, zero, zero, forces)
    with pytest.raises(ValueError, match="^dt must be finite"):
        dyn.integrate(q, zero, float("nan"))
    with pytest.raises(ValueError, match="^velocity must be finite"):
        dyn.integrate(q, v, 0.1)
    with pytest.raises(ValueError, match="^leg angles must be finite"):
        dyn.leg_rnea(1, [np.nan, 0, 0], [0, 0, 0], [0, 0, 0])
    with pytest.raises(ValueError, match="^leg angles must be finite"):
        dyn.paper_leg_terms(1, [np.nan, 0, 0])
    with pytest.raises(ValueError, match="^leg angles must be finite"):
        dyn.leg_terms(1, [np.nan, 0, 0])
    with pytest.raises(ValueError, match="^foot force must be finite"):
        dyn.leg_rnea(1, [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, np.inf, 0])
    with pytest.raises(ValueError, match="^rpy must be finite"):
        dyn.configuration([0, 0, 0], [0, np.nan, 0], np.zeros(18))
    with pytest.raises(ValueError, match="^gravity must be finite"):
        hexapod.Dynamics(gravity=[0, 0, np.nan])


def test_finite_inputs_that_overflow_raise_value_error(dyn):
    """Once these returned inf or NaN arrays without a word."""
    q, zero = dyn.neutral(), np.zeros(24)
    overflow = r"the result overflowed: its entry \d+ is (NaN|-?inf) \(the inputs are finite"
    with pytest.raises(ValueError, match="^" + overflow):
        dyn.rnea(q, np.full(24, 1e200), zero)
    with pytest.raises(ValueError, match="^" + overflow):
        dyn.forward_dynamics(q, zero, np.full(24, 1e308))
    with pytest.raises(ValueError, match="^" + overflow):
        dyn.integrate(q, np.ones(24), 1e308)
    with pytest.raises(ValueError, match="^row 1: " + overflow):
        dyn.rnea(np.stack([q, q]), np.stack([zero, np.full(24, 1e200)]), np.zeros((2, 24)))
    for gravity in ([0, 0, -1e308], [1e3, 1e3, 0]):
        with pytest.raises(ValueError, match=r"^gravity has magnitude .* at most 1000 m/s\^2"):
            hexapod.Dynamics(gravity=gravity)
    # The largest allowed still gives finite results, and ordinary large inputs work.
    strong = hexapod.Dynamics(gravity=[0, 0, -1000])
    assert np.isfinite(strong.rnea(q, zero, zero)).all()
    assert np.isfinite(dyn.rnea(q, np.full(24, 1e3), zero)).all()


def test_bad_shapes_legs_and_forms_raise_value_error(dyn):
    q, zero = dyn.neutral(), np.zeros(24)
    q3, zero3 = np.tile(q, (3, 1)), [0, 0, 0]
    cases = [
        (
            r"q must have shape \(25,\) or \(N, 25\), got shape \(24,\)",
            lambda: dyn.rnea(q[:24], zero, zero),
        ),
        (
            r"v must have shape \(24,\), got shape \(23,\)",
            lambda: dyn.rnea(q, zero[:23], zero),
        ),
        (
            r"v must have shape \(3, 24\), got shape \(2, 24\)",
            lambda: dyn.rnea(q3, np.zeros((2, 24)), np.zeros((3, 24))),
        ),
        (
            r"v must have shape \(3, 24\), got shape \(24,\)",
            lambda: dyn.rnea(q3, zero, zero),
        ),
        (
            r"foot_forces must have shape \(6, 3\), got shape \(6, 2\)",
            lambda: dyn.rnea(q, zero, zero, np.zeros((6, 2))),
        ),
        (
            r"foot_moments must have shape \(6, 3\), got shape \(3,\)",
            lambda: dyn.rnea(q, zero, zero, foot_moments=np.zeros(3)),
        ),
        (
            r"foot moments must be finite, but entry 7 is NaN",
            lambda: dyn.rnea(q, zero, zero, foot_moments=np.where(np.arange(18) == 7, np.nan, 0.0).reshape(6, 3)),
        ),
        (
            r"q must have shape \(25,\) or \(N, 25\)",
            lambda: dyn.mass_matrix(np.zeros((2, 3, 25))),
        ),
        (
            r"tau must have shape \(24,\)",
            lambda: dyn.forward_dynamics(q, zero, np.zeros(25)),
        ),
        (
            r"v must have shape \(24,\)",
            lambda: dyn.integrate(q, np.zeros(25), 0.1),
        ),
        (
            r"q must have shape \(3,\) or \(N, 3\)",
            lambda: dyn.leg_rnea(1, [0, 0], zero3, zero3),
        ),
        (
            r"foot_force must have shape \(3,\)",
            lambda: dyn.leg_rnea(1, zero3, zero3, zero3, np.zeros((6, 3))),
        ),
        (
            r"joints must have shape \(18,\)",
            lambda: dyn.configuration(zero3, zero3, np.zeros(17)),
        ),
        (
            r"q must be an array of real numbers",
            lambda: dyn.rnea("abc", zero, zero),
        ),
        (
            r"q must be an array of real numbers",
            lambda: dyn.rnea(q.astype(complex), zero, zero),
        ),
        (
            r"gravity must have shape \(3,\)",
            lambda: hexapod.Dynamics(gravity=[0, -9.81]),
        ),
        (
            r"form must be 'corrected' or 'printed', got 'errata'",
            lambda: dyn.paper_leg_terms(1, zero3, form="errata"),
        ),
    ]
    for message, call in cases:
        with pytest.raises(ValueError, match=message):
            call()
    for leg in (0, 7, -1, 1.5, "1", None):
        for call in (
            lambda: dyn.foot_jacobian(q, leg),
            lambda: dyn.leg_rnea(leg, [0, 0, 0], [0, 0, 0], [0, 0, 0]),
            lambda: dyn.leg_mass_matrix(leg, [0, 0, 0]),
            lambda: dyn.leg_terms(leg, [0, 0, 0]),
            lambda: dyn.paper_leg_terms(leg, [0, 0, 0]),
        ):
            with pytest.raises(ValueError, match="leg"):
                call()


# --- the corpus of public hexapods against Pinocchio -----------------------------------------

CORPUS = Path(__file__).parents[2] / "assets" / "robots"
# Their URDFs as published, whose bodies are their roots (Pinocchio's free flyer) and whose
# inertias are read unrepaired; Daisy's continuous joints are two coordinates in Pinocchio,
# and Huma's inertias are repaired in ours.
CORPUS_DYNAMICS = ["pxmark4", "pexod", "kraby", "phantomx_ochs"]
CORPUS_TOLERANCE = 1e-12  # relative, see `relative_difference`


def corpus_robot(name):
    """A corpus robot read with its walk.toml's [robot] options, and its URDF's path."""
    import tomllib

    path = CORPUS / name / f"{name}.urdf"
    table = tomllib.loads((CORPUS / name / "walk.toml").read_text()).get("robot", {})
    repair = table.pop("repair", {})
    keywords = {
        **table,
        "balance_inertia": repair.get("balance", False),
        "bound_mass": repair.get("bound_mass"),
        "bound_inertia": repair.get("bound_inertia"),
        "inertia_from_geometry": repair.get("density"),
    }
    return hexapod.Robot.from_urdf(path, **keywords), path


@pytest.mark.parametrize("name", CORPUS_DYNAMICS)
def test_corpus_dynamics_agree_with_pinocchio(name):
    """Inverse and forward dynamics, the mass matrix, the bias and gravity forces and the
    centre of mass of each corpus robot, on random states, against Pinocchio's own model of
    the same file (its joints matched by name), to 1e-12 relative."""
    robot, path = corpus_robot(name)
    dyn = hexapod.Dynamics(robot)
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    model.gravity.linear = GRAVITY
    data = model.createData()
    joints = [model.joints[model.getJointId(n)] for n in robot.joint_names]
    q_index = np.concatenate([np.arange(7), [j.idx_q for j in joints]])
    v_index = np.concatenate([np.arange(6), [j.idx_v for j in joints]])
    # The joints that belong to no leg (Ochs' head) are held at zero in ours: at zero in
    # Pinocchio's too, and its forward dynamics, where they would move, is not compared.
    held = model.nv - len(v_index)
    assert held == len(robot.extra_joints) and len(set(v_index)) == len(v_index)
    rng = np.random.default_rng(27182)
    q, v, a, tau, _ = random_states(rng, STATES)
    ours = {
        "rnea": dyn.rnea(q, v, a),
        "mass matrix": dyn.mass_matrix(q),
        "nonlinear effects": dyn.nonlinear_effects(q, v),
        "gravity forces": dyn.gravity_forces(q),
        "forward dynamics": dyn.forward_dynamics(q, v, tau),
        "centre of mass": dyn.centroidal(q, v, a)["com"],
    }
    for i in range(STATES):
        pq, pv, pa, ptau = (np.zeros(model.nq), np.zeros(model.nv), np.zeros(model.nv), np.zeros(model.nv))
        pq[q_index], pv[v_index], pa[v_index], ptau[v_index] = q[i], v[i], a[i], tau[i]
        upper = np.triu(pin.crba(model, data, pq))
        mass = (upper + np.triu(upper, 1).T)[np.ix_(v_index, v_index)]
        theirs = {
            "rnea": pin.rnea(model, data, pq, pv, pa)[v_index],
            "mass matrix": mass,
            "nonlinear effects": pin.nonLinearEffects(model, data, pq, pv)[v_index],
            "gravity forces": pin.computeGeneralizedGravity(model, data, pq)[v_index],
            "centre of mass": pin.centerOfMass(model, data, pq),
        }
        if held == 0:
            theirs["forward dynamics"] = pin.aba(model, data, pq, pv, ptau)[v_index]
        for quantity, value in theirs.items():
            difference = relative_difference(ours[quantity][i], value)
            assert difference < CORPUS_TOLERANCE, (name, quantity, i, difference)
    # The check can fail: the same comparison with another robot's model does.
    other = hexapod.Dynamics(hexapod.Robot())
    assert relative_difference(other.mass_matrix(q[0]), ours["mass matrix"][0]) > 1e-3
