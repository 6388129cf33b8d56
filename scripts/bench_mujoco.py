#!/usr/bin/env python3
"""MuJoCo reference for the simulation benchmark: the PhantomX walking the paper's tripod gait
in MuJoCo 4.0.1 (PyPI ``mujoco==4.0.1``), with the same robot, servo model, gait and time step
as the Rapier simulation (crates/hexapod-sim), so that the two can be compared in one sitting.

Reproduce (after ``bash scripts/test.sh``, which creates .venv; ``scripts/bench.sh`` installs
MuJoCo into it and runs this):

    .venv/bin/python scripts/bench_mujoco.py [--repeats N] [--json PATH] [--terrain rough]

``--terrain rough`` walks on the rough ground of the Rust benchmark instead (``ROUGH``: the
same heights at the grid's vertices, checked by rays; MuJoCo may split a cell into its two
triangles along the other diagonal), the robot starting above its highest point.

The model is ``assets/phantomx.urdf`` loaded with ``mujoco.MjSpec.from_file`` and changed in
the spec only:
* a free joint on ``base_link`` (the URDF has none: the importer would weld the body to the
  world), a ground plane at z = 0, gravity -9.81 m/s^2 along z, time step 1 ms, integrator
  ``implicitfast``;
* the URDF inertials as given: ``fusestatic`` off (the importer's default for URDF would fuse
  the fixed foot links into the tibias) and ``inertiafromgeom`` off (its default "auto" would
  give each massless foot link the mass of its sphere at water density, 4.2 g a leg). The
  script checks the total mass against ``hexapod.Robot().total_mass`` and the mass matrix
  and foot positions against ``hexapod.Dynamics`` and ``Robot.fk`` at a tilted pose;
* contacts between the ground and the six foot spheres (r = 10 mm, centred on the
  ``legN_foot`` frames) and the body box only (contype / conaffinity), no leg-leg contacts;
  the non-colliding link boxes are then dropped by the importer (``discardvisual``), which
  changes nothing in the dynamics. Friction 0.8 on feet, body and floor (MuJoCo takes the
  max), condim 3 (sliding only, no torsional or rolling friction), elliptic cones (the exact
  Coulomb cone). MuJoCo's contacts are soft: with its default solref (time constant 0.02 s)
  the standing feet sink 5 mm into the floor, the walking body 9 mm lower still, and the
  swing feet touch the floor for half of their swing. This reference uses the stiffest
  contact MuJoCo allows at this step, solref (2 dt = 0.002 s, damping ratio 1): 0.1 mm
  standing, closer to Rapier's near-rigid contacts; --contact-timeconst 0.02 gives MuJoCo's
  default. solimp is the default (0.9 0.95 0.001);
* the AX-12 servo of every joint: torque = tau_stall * clamp(Kp_u (q_target - q), -1, 1) -
  D qdot, with tau_stall the URDF effort limit (1.5 N.m), Kp = tau_stall Kp_u = tau_stall /
  (32 * 300/1023 deg) = 9.16 N.m/rad (the default compliance slope of 32 position units) and
  D = tau_stall / omega_noload = 0.243 N.m.s/rad (the torque-speed line, omega_noload the URDF
  velocity limit, 59 rpm): a ``position`` actuator with kp = Kp clamped to +-tau_stall
  (forcerange) and the joint damping D (passive, integrated implicitly by implicitfast).
  No armature, no joint friction.

The experiment: the robot placed in ``Robot.standing_pose()`` with the body origin at the
planner's body height plus the foot radius (the planner puts the foot frames, the sphere
centres, on z = 0; here the sphere bottoms touch the floor), settled for 1 s holding that pose,
then the paper's walk (``GaitPlanner()``: tripod, step length 40 mm, height 30 mm, step time
2 s, 41 samples, "paper" support) commanded straight ahead at ``max_forward_speed`` at t = 0
from standing (the planner blends it in over its ramp time) for 10 s: 10 000 steps of 1 ms,
step k (from t = k to k + 1 ms) holding the planner's joint targets at its end, t = k + 1 ms,
as the Rapier walk does (``GaitPlanner.simulate`` with dt = 1 ms: 10 001 rows from t = 0,
precomputed before any timing; row 0 is the standing pose).

It prints:
* steps/s and wall time of the 10 s walk, median over --repeats runs, each from the same
  settled state (``mj_resetData`` then ``mj_setState`` of the whole integration state, warm
  start included, so every run is the same trajectory bit for bit, which is checked): a Python
  loop of ``ctrl[:] = target; mj_step`` (the mj_step loop only), and the same steps in MuJoCo's
  C loop ``mujoco.rollout`` (no interpreter in the loop);
* the six foot normal forces after settling (``mj_contactForce``, contact frame, normal =
  component 0) and their sum against the weight m g;
* from one more run of the same walk that records each step: the mean sum of the stance
  feet's normal forces while exactly one tripod is commanded in stance, against m g, and the
  forces on the commanded swing feet; per tripod, the mean normal force of its middle leg and
  of its two corner legs, with the split that statics gives for the neutral feet; which feet
  touch the floor, against the commanded stance; the distance walked along x against the
  planner's body x at 10 s, the sideways drift and the yaw; the roll and pitch ranges; the peak
  |actuator force| of every joint and the share of steps at the torque limit;
* one final JSON line with these numbers. ``--json PATH`` writes the same object to PATH,
  with the contact pattern of every step added (run-length encoded: [first step, "101010"]
  for legs 1..6, 1 = the foot touches the floor; step k runs from t = k ms).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import platform
import statistics
import time

import mujoco
import mujoco.rollout
import numpy as np

import hexapod
from bench_machine import cpu_model

ROOT = pathlib.Path(__file__).resolve().parent.parent
URDF = ROOT / "assets" / "phantomx.urdf"

TIMESTEP = 0.001  # s
SETTLE_TIME = 1.0  # s
WALK_TIME = 10.0  # s
GRAVITY = 9.81  # m/s^2
FRICTION = 0.8
# AX-12 compliance slope: 32 position units of 300/1023 deg each for the full stall torque.
COMPLIANCE_SLOPE = 32 * math.radians(300.0 / 1023.0)  # rad
# The tripods (0-based leg indices) and the middle leg of each: legs 1, 3, 5 (LF, LR, RM)
# and 2, 4, 6 (LM, RR, RF).
TRIPODS = ((0, 2, 4), (1, 3, 5))
MIDDLE = (4, 1)
# The rough ground of the simulation benchmark (crates/hexapod-sim/benches/simulation.rs,
# ROUGH): a 4 m heightfield of 5 cm cells, heights uniform in [-5, 5] mm from seed 0.
ROUGH = {"amplitude": 0.005, "cell": 0.05, "size": 4.0, "seed": 0}
MASK64 = (1 << 64) - 1
# The geom group of the rough floor alone, for the rays that check it.
FLOOR_GROUP = 3


def rough_heights(amplitude: float, cell: float, size: float, seed: int) -> np.ndarray:
    """The heights (m) of ``Terrain::Rough`` as the simulation draws them (SplitMix64 from
    ``seed``, crates/hexapod-sim/src/geometry.rs), as MuJoCo lays out an hfield: (n, n), row r
    at world y = -size/2 + r cell, column c at x = -size/2 + c cell. The Rust grid is parry's,
    column-major over (row i at local z = -y, column j at x)."""
    n = round(size / cell) + 1
    state, drawn = seed, np.empty(n * n)
    for k in range(n * n):
        state = (state + 0x9E3779B97F4A7C15) & MASK64
        z = state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK64
        z ^= z >> 31
        drawn[k] = amplitude * (2.0 * ((z >> 11) / float(1 << 53)) - 1.0)
    parry = drawn.reshape(n, n, order="F")  # [i, j]: local z row i, x column j
    return parry[::-1, :].copy()  # row r = n - 1 - i, at y = -z_i


def servo_gains(robot: hexapod.Robot) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per joint (leg-major): the stall torque (N.m), Kp (N.m/rad) and D (N.m.s/rad)."""
    tau_stall = robot.effort_limits
    return tau_stall, tau_stall / COMPLIANCE_SLOPE, tau_stall / robot.velocity_limits


def build_model(
    robot: hexapod.Robot, contact_timeconst: float, rough: bool
) -> tuple[mujoco.MjModel, dict]:
    """The MuJoCo model of the URDF with the changes listed in the module docstring, on level
    ground or on the rough heightfield ``ROUGH``, and what the importer's defaults would have
    made of it (for the report)."""
    spec = mujoco.MjSpec.from_file(str(URDF))
    spec.body("base_link").add_freejoint(name="base")
    c = spec.compiler
    as_imported = spec.copy().compile()
    defaults = {
        "fusestatic": bool(c.fusestatic),
        "inertiafromgeom": c.inertiafromgeom.name,
        "balanceinertia": bool(c.balanceinertia),
        "discardvisual": bool(c.discardvisual),
        "boundmass": c.boundmass,
        "boundinertia": c.boundinertia,
        "bodies": as_imported.nbody - 1,
        "mass": mujoco.mj_getTotalmass(as_imported),
    }
    c.fusestatic = False
    c.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    c.balanceinertia = False
    c.boundmass = c.boundinertia = 0.0

    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.gravity = [0.0, 0.0, -GRAVITY]
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC

    # contype 1 collides with conaffinity 1: robot geoms (contype 1, conaffinity 0) touch the
    # floor (contype 0, conaffinity 1) and never each other.
    for geom in spec.geoms:
        body = geom.parent.name
        if body == "base_link" or body.endswith("_foot"):
            geom.name = body
            geom.contype, geom.conaffinity = 1, 0
            geom.condim = 3
            geom.friction = [FRICTION, 0.0, 0.0]
            geom.solref = [contact_timeconst, 1.0]
        else:
            geom.contype = geom.conaffinity = 0
    floor = {"type": mujoco.mjtGeom.mjGEOM_PLANE, "size": [0.0, 0.0, 1.0]}
    if rough:
        heights = rough_heights(**ROUGH)
        low, high = float(heights.min()), float(heights.max())
        half = ROUGH["size"] / 2
        n = heights.shape[0]
        # MuJoCo scales the elevations to [0, 1] of size[2] above the geom's origin.
        spec.add_hfield(
            name="rough",
            size=[half, half, high - low, 0.01],
            nrow=n,
            ncol=n,
            userdata=((heights - low) / (high - low)).ravel().tolist(),
        )
        floor = {
            "type": mujoco.mjtGeom.mjGEOM_HFIELD,
            "hfieldname": "rough",
            "pos": [0, 0, low],
            "group": FLOOR_GROUP,
        }
    spec.worldbody.add_geom(
        name="floor",
        **floor,
        contype=0,
        conaffinity=1,
        condim=3,
        friction=[FRICTION, 0.0, 0.0],
        solref=[contact_timeconst, 1.0],
    )

    tau_stall, kp, damping = servo_gains(robot)
    for name, tau, k, d in zip(robot.joint_names, tau_stall, kp, damping):
        spec.joint(name).damping = [d, 0.0, 0.0]
        act = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_position(kp=k)
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-tau, tau]
    return spec.compile(), defaults


class Indices:
    """Addresses in the model: the robot's 18 joints (leg-major, as ``hexapod``), the foot and
    body geoms, the floor."""

    def __init__(self, m: mujoco.MjModel, robot: hexapod.Robot):
        jids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in robot.joint_names]
        self.qpos = m.jnt_qposadr[jids]
        self.dof = m.jnt_dofadr[jids]
        geoms = [f"leg{i}_foot" for i in range(1, 7)] + ["base_link", "floor"]
        *self.feet, self.body, self.floor = [
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, n) for n in geoms
        ]
        # Which foot (0..5) a geom is, -1 for the others.
        self.leg_of_geom = np.full(m.ngeom, -1)
        self.leg_of_geom[self.feet] = np.arange(6)
        for i, a in enumerate(robot.joint_names):
            assert mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i) == a


def check_model(m: mujoco.MjModel, ix: Indices, robot: hexapod.Robot) -> dict:
    """Masses, bodies kept, the options, the dynamics against ``hexapod`` (the mass matrix
    and the feet at a tilted pose with bent joints) and the servo law (actuator and damping
    torques at random angle errors and joint rates, some beyond the torque limit)."""
    dyn = hexapod.Dynamics(robot)
    rng = np.random.default_rng(1)
    joints = robot.standing_pose() + rng.uniform(-0.4, 0.4, 18)
    pose = np.array([0.1, -0.05, 0.2, 0.1, -0.15, 0.3])
    q_hex = dyn.configuration(pose[:3], pose[3:], joints)  # quaternion x y z w
    d = mujoco.MjData(m)
    d.qpos[:3] = q_hex[:3]
    d.qpos[3:7] = q_hex[[6, 3, 4, 5]]  # MuJoCo: w x y z
    d.qpos[ix.qpos] = joints
    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    # MuJoCo's free joint velocity is (linear in the world frame, angular in the body frame),
    # hexapod's (both in the body frame): v_mujoco = T v_hexapod with T = diag(R, 1, 1).
    order = np.r_[0:6, ix.dof]
    t = np.eye(m.nv)
    t[:3, :3] = d.xmat[1].reshape(3, 3)
    m_mujoco = (t.T @ full @ t)[np.ix_(order, order)]
    m_hexapod = dyn.mass_matrix(q_hex)
    feet = d.geom_xpos[ix.feet]

    tau_stall, kp, damping = servo_gains(robot)
    d.qvel[ix.dof] = rng.uniform(-3.0, 3.0, 18)
    d.ctrl[:] = joints + rng.uniform(-0.3, 0.3, 18)
    mujoco.mj_forward(m, d)
    servo = tau_stall * np.clip(kp * (d.ctrl - joints) / tau_stall, -1, 1)
    servo_error = max(
        np.abs(d.actuator_force - servo).max(),
        np.abs(d.qfrc_passive[ix.dof] + damping * d.qvel[ix.dof]).max(),
    )
    body_names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) for b in range(m.nbody)]
    return {
        "mass": mujoco.mj_getTotalmass(m),
        "bodies": m.nbody - 1,
        "foot_bodies_kept": all(f"leg{i}_foot" in body_names for i in range(1, 7)),
        "mass_matrix_error": float(np.abs(m_mujoco - m_hexapod).max()),
        "mass_matrix_scale": float(np.abs(m_hexapod).max()),
        "feet_error": float(np.abs(feet - robot.fk(joints, "world", pose)).max()),
        "servo_error": float(servo_error),
        "servo_saturated": int((np.abs(servo) == tau_stall).sum()),
        "timestep": m.opt.timestep,
        "integrator": mujoco.mjtIntegrator(m.opt.integrator).name,
        "cone": mujoco.mjtCone(m.opt.cone).name,
        "gravity": m.opt.gravity.tolist(),
    }


def hfield_error(m: mujoco.MjModel) -> float:
    """The largest gap (m) between the hfield and ``rough_heights`` at grid vertices near the
    start, by rays cast down onto the floor."""
    heights = rough_heights(**ROUGH)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    n, cell, half = heights.shape[0], ROUGH["cell"], ROUGH["size"] / 2
    floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    geomid = np.zeros(1, np.int32)
    floor_only = np.zeros(6, np.uint8)
    floor_only[FLOOR_GROUP] = 1
    worst = 0.0
    for r in range(n // 2 - 5, n // 2 + 6):
        for c in range(n // 2 - 5, n // 2 + 6, 2):
            x, y = -half + c * cell, -half + r * cell
            dist = mujoco.mj_ray(m, d, [x, y, 1.0], [0, 0, -1.0], floor_only, 1, -1, geomid)
            if geomid[0] != floor:
                return float("inf")
            worst = max(worst, abs((1.0 - dist) - heights[r, c]))
    return worst


def foot_contacts(m, d, ix: Indices, force: np.ndarray, touching: np.ndarray) -> bool:
    """Fills the normal force (N) of each foot on the floor and whether it touches; returns
    whether the body box touches the floor."""
    force[:] = 0.0
    touching[:] = False
    body_contact = False
    f6 = np.zeros(6)
    for i in range(d.ncon):
        g1, g2 = d.contact.geom[i]
        other = g2 if g1 == ix.floor else g1
        leg = ix.leg_of_geom[other]
        if leg >= 0:
            mujoco.mj_contactForce(m, d, i, f6)
            force[leg] += f6[0]
            touching[leg] = True
        elif other == ix.body:
            body_contact = True
    return body_contact


def reset(m, d, state: np.ndarray) -> None:
    """Back to the settled state, warm start included."""
    mujoco.mj_resetData(m, d)
    mujoco.mj_setState(m, d, state, mujoco.mjtState.mjSTATE_INTEGRATION)


def walk_python(m, d, targets: np.ndarray) -> float:
    """The walk as a Python mj_step loop; returns the wall time (s)."""
    ctrl = d.ctrl
    start = time.perf_counter()
    for row in targets:
        ctrl[:] = row
        mujoco.mj_step(m, d)
    return time.perf_counter() - start


def walk_rollout(m, d, targets: np.ndarray) -> tuple[float, np.ndarray]:
    """The walk in MuJoCo's C loop (``mujoco.rollout``, one thread) from the state in ``d``;
    returns the wall time (s) and the final qpos."""
    sig = mujoco.mjtState.mjSTATE_FULLPHYSICS
    initial = np.zeros(mujoco.mj_stateSize(m, sig))
    mujoco.mj_getState(m, d, initial, sig)
    control = targets[None]
    out = np.zeros((1, len(targets), initial.size))
    warmstart = d.qacc_warmstart.copy()
    start = time.perf_counter()
    mujoco.rollout.rollout(m, d, initial, control, initial_warmstart=warmstart, state=out)
    elapsed = time.perf_counter() - start
    return elapsed, out[0, -1, 1 : 1 + m.nq]  # FULLPHYSICS starts with time, then qpos


def walk_recorded(m, d, ix: Indices, targets: np.ndarray) -> dict:
    """The walk once more, recording after each step k the contacts and actuator forces it
    applied (MuJoCo computes them at its start, t = k ms) and the base position and
    orientation it reached."""
    n = len(targets)
    rec = {
        "force": np.zeros((n, 6)),
        "touching": np.zeros((n, 6), bool),
        "body_contact": np.zeros(n, bool),
        "actuator": np.zeros((n, 18)),
        "base": np.zeros((n + 1, 7)),
    }
    rec["base"][0] = d.qpos[:7]
    for k, row in enumerate(targets):
        d.ctrl[:] = row
        mujoco.mj_step(m, d)
        rec["body_contact"][k] = foot_contacts(m, d, ix, rec["force"][k], rec["touching"][k])
        rec["actuator"][k] = d.actuator_force
        rec["base"][k + 1] = d.qpos[:7]
    return rec


def roll_pitch_yaw(quat: np.ndarray) -> np.ndarray:
    """ROS roll, pitch, yaw (R = Rz Ry Rx) of quaternions w x y z, shape (N, 4) -> (N, 3)."""
    w, x, y, z = quat.T
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1, 1))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.stack([roll, pitch, yaw], axis=1)


def static_split(feet: np.ndarray, com: np.ndarray, legs: tuple[int, ...]) -> np.ndarray:
    """Vertical forces (fractions of the weight) on three feet that hold the centre of mass
    still: force balance and the moments about the horizontal axes through the CoM."""
    p = feet[list(legs)]
    a = np.vstack([np.ones(3), p[:, 0] - com[0], p[:, 1] - com[1]])
    return np.linalg.solve(a, [1.0, 0.0, 0.0])


def run_lengths(touching: np.ndarray) -> list:
    """[first step, "101010"] for every step where the contact pattern changes."""
    codes = ["".join("1" if t else "0" for t in row) for row in touching]
    return [[k, c] for k, c in enumerate(codes) if k == 0 or c != codes[k - 1]]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="timed runs (default 7)")
    parser.add_argument("--json", type=pathlib.Path, help="write the results here as JSON")
    parser.add_argument(
        "--terrain",
        choices=("flat", "rough"),
        default="flat",
        help="level ground (default) or the rough heightfield of the Rust benchmark",
    )
    parser.add_argument(
        "--contact-timeconst",
        type=float,
        default=2 * TIMESTEP,
        help="contact solref time constant, s (default 2 dt = 0.002; MuJoCo's own 0.02)",
    )
    args = parser.parse_args()
    if args.repeats < 1:
        parser.error("--repeats must be at least 1")
    if args.contact_timeconst < 2 * TIMESTEP:
        # MuJoCo would silently raise it to 2 dt (its "refsafe" rule).
        parser.error(f"--contact-timeconst must be at least 2 dt = {2 * TIMESTEP}")

    robot = hexapod.Robot()
    planner = hexapod.GaitPlanner(robot)
    rough = args.terrain == "rough"
    m, defaults = build_model(robot, args.contact_timeconst, rough)
    ix = Indices(m, robot)
    check = check_model(m, ix, robot)
    errors = [check[k] for k in ("mass_matrix_error", "feet_error", "servo_error")]
    if abs(check["mass"] - robot.total_mass) > 1e-9 or max(errors) > 1e-9:
        raise SystemExit(f"the MuJoCo model does not match hexapod.Robot(): {check}")
    if not check["foot_bodies_kept"]:
        raise SystemExit(f"the importer fused the foot links away: {check}")
    weight = check["mass"] * GRAVITY
    tau_stall, kp, damping = servo_gains(robot)

    # The targets, before anything is timed: row k of the trajectory is the walk at t = k ms;
    # step k (from k to k + 1 ms) holds row k + 1, and the stance of that row.
    speed = planner.max_forward_speed
    traj, _ = planner.simulate([(0.0, speed, 0.0, 0.0)], WALK_TIME, dt=TIMESTEP)
    steps = round(WALK_TIME / TIMESTEP)
    targets = np.ascontiguousarray(traj["q"][1 : steps + 1])
    stance = traj["stance"][1 : steps + 1]
    q_stand = robot.standing_pose()
    assert np.allclose(traj["q"][0], q_stand)

    # Standing: the foot sphere centres (the foot frames) one radius above the floor (on rough
    # ground, above its highest point, as the simulation places the robot).
    foot_radius = float(m.geom_size[ix.feet, 0].max())
    ground_top = ROUGH["amplitude"] if rough else 0.0
    if rough:
        check["hfield_error"] = hfield_error(m)
        if check["hfield_error"] > 1e-6:
            raise SystemExit(f"the hfield does not match Terrain::Rough: {check['hfield_error']}")
    d = mujoco.MjData(m)
    d.qpos[:7] = [0.0, 0.0, ground_top + planner.body_height + foot_radius, 1.0, 0.0, 0.0, 0.0]
    d.qpos[ix.qpos] = q_stand
    mujoco.mj_forward(m, d)
    lowest_point = float((d.geom_xpos[ix.feet, 2] - foot_radius).min())
    d.ctrl[:] = q_stand
    for _ in range(round(SETTLE_TIME / TIMESTEP)):
        mujoco.mj_step(m, d)
    settled = np.zeros(mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_INTEGRATION))
    mujoco.mj_getState(m, d, settled, mujoco.mjtState.mjSTATE_INTEGRATION)
    mujoco.mj_forward(m, d)
    stand_force, stand_touch = np.zeros(6), np.zeros(6, bool)
    foot_contacts(m, d, ix, stand_force, stand_touch)
    settled_z = float(d.qpos[2])
    stand_penetration = float(-d.contact.dist[: d.ncon].min())

    # Timing: every run from the settled state must give the same final state.
    python_times, rollout_times, finals = [], [], []
    for _ in range(args.repeats):
        reset(m, d, settled)
        python_times.append(walk_python(m, d, targets))
        finals.append(d.qpos.copy())
        reset(m, d, settled)
        elapsed, qpos = walk_rollout(m, d, targets)
        rollout_times.append(elapsed)
        finals.append(qpos)
    reset(m, d, settled)
    rec = walk_recorded(m, d, ix, targets)
    finals.append(d.qpos.copy())
    identical = all(np.array_equal(f, finals[0]) for f in finals)
    warnings = {
        mujoco.mjtWarning(i).name: int(w.number) for i, w in enumerate(d.warning) if w.number
    }

    # Walking forces while exactly one tripod is commanded in stance.
    one_tripod = stance.sum(axis=1) == 3
    force = rec["force"]
    stance_sum = (force * stance)[one_tripod].sum(axis=1)
    swing_sum = (force * ~stance)[one_tripod].sum(axis=1)
    neutral = planner.neutral_feet
    com = traj["com"][0] - traj["body_pose"][0, :3]  # in the body frame, standing
    tripods = []
    for legs, middle in zip(TRIPODS, MIDDLE):
        alone = one_tripod & stance[:, legs].all(axis=1)
        corners = [leg for leg in legs if leg != middle]
        split = static_split(neutral, com, legs)
        total = force[alone][:, list(legs)].sum(axis=1).mean()
        tripods.append(
            {
                "legs": [leg + 1 for leg in legs],
                "steps": int(alone.sum()),
                "middle_leg": middle + 1,
                "middle_N": float(force[alone, middle].mean()),
                "corner_legs": [leg + 1 for leg in corners],
                "corner_N": [float(force[alone, leg].mean()) for leg in corners],
                "middle_share": float(force[alone, middle].mean() / total),
                "static_middle_share": float(split[legs.index(middle)]),
            }
        )

    contact_legs = []
    for leg in range(6):
        on = rec["touching"][:, leg]
        contact_legs.append(
            {
                "leg": leg + 1,
                "stance_steps_touching": float(on[stance[:, leg]].mean()),
                "swing_steps_touching": float(on[~stance[:, leg]].mean()),
            }
        )

    rpy = roll_pitch_yaw(rec["base"][:, 3:7])
    start, end = rec["base"][0, :3], rec["base"][-1, :3]
    commanded_x = float(traj["body_pose"][steps, 0] - traj["body_pose"][0, 0])
    peak = np.abs(rec["actuator"]).max(axis=0)
    at_limit = (np.abs(rec["actuator"]) >= tau_stall * (1 - 1e-9)).mean(axis=0)

    python_wall = statistics.median(python_times)
    rollout_wall = statistics.median(rollout_times)
    result = {
        "mujoco": mujoco.__version__,
        "machine": f"{cpu_model()}, {os.cpu_count()} cores, Python {platform.python_version()}",
        "terrain": args.terrain,
        "steps": steps,
        "repeats": args.repeats,
        "steps_per_s": steps / python_wall,
        "wall_s": python_wall,
        "rollout_steps_per_s": steps / rollout_wall,
        "rollout_wall_s": rollout_wall,
        "runs_identical": identical,
        "importer_defaults": defaults,
        "model": check,
        "kp": float(kp[0]),
        "damping": float(damping[0]),
        "foot_radius": foot_radius,
        "initial_base_z": ground_top + planner.body_height + foot_radius,
        "initial_lowest_foot_point": lowest_point,
        "settled_base_z": settled_z,
        "contact_timeconst": args.contact_timeconst,
        "standing_penetration_m": stand_penetration,
        "weight_N": weight,
        "standing_foot_N": stand_force.tolist(),
        "standing_sum_N": float(stand_force.sum()),
        "walk_one_tripod_steps": int(one_tripod.sum()),
        "walk_stance_sum_N": float(stance_sum.mean()),
        "walk_stance_sum_min_max_N": [float(stance_sum.min()), float(stance_sum.max())],
        "walk_swing_sum_N": float(swing_sum.mean()),
        "tripods": tripods,
        "contacts": contact_legs,
        "body_contact_steps": int(rec["body_contact"].sum()),
        "distance_x_m": float(end[0] - start[0]),
        "commanded_x_m": commanded_x,
        "drift_y_m": float(end[1] - start[1]),
        "yaw_deg": float(np.degrees(rpy[-1, 2] - rpy[0, 2])),
        "roll_deg": np.degrees([rpy[:, 0].min(), rpy[:, 0].max()]).tolist(),
        "pitch_deg": np.degrees([rpy[:, 1].min(), rpy[:, 1].max()]).tolist(),
        "walk_base_z_m": [float(rec["base"][:, 2].min()), float(rec["base"][:, 2].max())],
        "peak_torque_Nm": peak.reshape(6, 3).tolist(),
        "at_limit_share": at_limit.reshape(6, 3).tolist(),
        "warnings": warnings,
    }
    report(result, robot)
    if args.json:
        args.json.write_text(json.dumps(dict(result, contact_runs=run_lengths(rec["touching"]))))
    print(json.dumps(result))


def report(r: dict, robot: hexapod.Robot) -> None:
    """The human-readable tables."""
    mc, w, imp = r["model"], r["weight_N"], r["importer_defaults"]
    print(f"## MuJoCo {r['mujoco']}: the paper's tripod walk, 1 ms steps ({r['machine']})")
    print(
        f"URDF importer defaults: fusestatic={imp['fusestatic']}, "
        f"inertiafromgeom={imp['inertiafromgeom']}, balanceinertia={imp['balanceinertia']}, "
        f"discardvisual={imp['discardvisual']}, boundmass={imp['boundmass']}, "
        f"boundinertia={imp['boundinertia']}: {imp['bodies']} bodies, {imp['mass']:.6f} kg"
    )
    print(
        f"used fusestatic=False, inertiafromgeom=FALSE: {mc['bodies']} bodies (foot links kept: "
        f"{mc['foot_bodies_kept']}), {mc['mass']:.6f} kg (hexapod {robot.total_mass:.6f} kg); "
        f"mass matrix - hexapod.Dynamics {mc['mass_matrix_error']:.1e} (largest entry "
        f"{mc['mass_matrix_scale']:.2f}), feet - Robot.fk {mc['feet_error']:.1e} m"
    )
    print(
        f"options: dt {mc['timestep']} s, {mc['integrator']}, {mc['cone']}, gravity "
        f"{mc['gravity']}; contact solref ({r['contact_timeconst']} s, 1)"
    )
    print(
        f"servo: Kp {r['kp']:.4f} N.m/rad, clamped to +-{robot.effort_limits[0]} N.m, damping "
        f"{r['damping']:.4f} N.m.s/rad; MuJoCo - the servo law {mc['servo_error']:.1e} N.m "
        f"(18 joints, {mc['servo_saturated']} saturated)"
    )
    z0, z1 = r["walk_base_z_m"]
    print(
        f"start: base z {r['initial_base_z']:.4f} m = body height + foot radius "
        f"{r['foot_radius'] * 1e3:.1f} mm (lowest foot point "
        f"{r['initial_lowest_foot_point'] * 1e3:+.3f} mm); settled: base z "
        f"{r['settled_base_z']:.4f} m, feet {r['standing_penetration_m'] * 1e3:.2f} mm into "
        f"the floor; walking: base z {z0:.4f} .. {z1:.4f} m"
    )
    print()
    print(f"| 10 s walk ({r['steps']} steps), median of {r['repeats']} | steps/s | wall time |")
    print("|---|---:|---:|")
    print(f"| Python loop of mj_step | {r['steps_per_s']:,.0f} | {r['wall_s'] * 1e3:.1f} ms |")
    print(
        f"| mujoco.rollout (C loop) | {r['rollout_steps_per_s']:,.0f} | "
        f"{r['rollout_wall_s'] * 1e3:.1f} ms |"
    )
    print(f"every run gave the same trajectory bit for bit: {r['runs_identical']}")
    print()
    print(f"| normal forces, N (m g = {w:.3f} N) | N | / m g |")
    print("|---|---:|---:|")
    stand = r["standing_sum_N"]
    print(f"| standing after 1 s: sum of the six feet | {stand:.3f} | {stand / w:.4f} |")
    feet = ", ".join(f"{f:.2f}" for f in r["standing_foot_N"])
    print(f"| standing: legs 1..6 | {feet} | |")
    n, walk = r["walk_one_tripod_steps"], r["walk_stance_sum_N"]
    print(
        f"| walking, one tripod in stance ({n} steps): stance feet, mean | {walk:.3f} | "
        f"{walk / w:.4f} |"
    )
    lo, hi = r["walk_stance_sum_min_max_N"]
    print(f"| walking: stance feet, min .. max | {lo:.2f} .. {hi:.2f} | |")
    swing = r["walk_swing_sum_N"]
    print(f"| walking: swing feet (dragging), mean | {swing:.3f} | {swing / w:.4f} |")
    print()
    print("| tripod in stance | middle leg, N | corner legs, N | middle share | statics |")
    print("|---|---:|---:|---:|---:|")
    for t in r["tripods"]:
        corners = ", ".join(f"{leg}: {f:.2f}" for leg, f in zip(t["corner_legs"], t["corner_N"]))
        print(
            f"| {t['legs']} | {t['middle_leg']}: {t['middle_N']:.2f} | {corners} | "
            f"{t['middle_share']:.1%} | {t['static_middle_share']:.1%} |"
        )
    print()
    print("| leg | steps touching the floor, commanded stance | commanded swing |")
    print("|---|---:|---:|")
    for name, c in zip(robot.leg_names, r["contacts"]):
        stance, swing = c["stance_steps_touching"], c["swing_steps_touching"]
        print(f"| {c['leg']} {name} | {stance:.1%} | {swing:.1%} |")
    print(f"steps with the body box on the floor: {r['body_contact_steps']}")
    print()
    dx, cx = r["distance_x_m"], r["commanded_x_m"]
    print(
        f"walked {dx:.4f} m along x, commanded {cx:.4f} m ({dx / cx:.1%}); sideways "
        f"{r['drift_y_m'] * 1e3:+.1f} mm, yaw {r['yaw_deg']:+.2f} deg"
    )
    (r0, r1), (p0, p1) = r["roll_deg"], r["pitch_deg"]
    print(
        f"roll {r0:+.2f} .. {r1:+.2f} deg (range {r1 - r0:.2f}), pitch {p0:+.2f} .. {p1:+.2f} deg "
        f"(range {p1 - p0:.2f})"
    )
    print()
    print("| peak abs actuator force, N.m (steps at the limit) | coxa | femur | tibia |")
    print("|---|---:|---:|---:|")
    for leg, name in enumerate(robot.leg_names):
        peaks, limits = r["peak_torque_Nm"][leg], r["at_limit_share"][leg]
        cells = " | ".join(f"{p:.3f} ({s:.1%})" for p, s in zip(peaks, limits))
        print(f"| {leg + 1} {name} | {cells} |")
    print(f"MuJoCo warnings: {r['warnings'] or 'none'}")
    print()


if __name__ == "__main__":
    main()
