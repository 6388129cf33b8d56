#!/usr/bin/env python3
"""Dynamics from Python: the `hexapod` bindings (Rust hexapod-dyn) against Pinocchio (PyPI `pin`).

Three algorithms, each timed from Python as the median of repeats with timeit, the number of
calls per repeat chosen so that each repeat takes more than 50 ms:
* inverse dynamics: ``dyn.rnea(q, v, a)`` vs ``pin.rnea(model, data, q, v, a)``;
* mass matrix: ``dyn.mass_matrix(q)`` vs ``pin.crba(model, data, q)``;
* forward dynamics: ``dyn.forward_dynamics(q, v, tau)`` vs ``pin.aba(model, data, q, v, tau)``;

first for one state per call (Pinocchio with a preallocated ``data``), then for a batch of
10 000 states: one hexapod batch call (arrays (N, 25), (N, 24)) against a Python loop over
the Pinocchio calls, storing each result into an (N, ...) array as the batch call returns.
Pinocchio has no batch API in Python, so its loop includes the per-call overhead of the
Python interpreter and of the eigenpy argument conversion.

Both results are first checked to agree to 1e-10 (relative) at every state of the batch.

Run in the venv that has the bindings and `pin` installed:  python scripts/bench_python_dynamics.py
Options: --n ROWS (default 10000), --repeat R (default 7), --min-time SECONDS (default 0.05).
"""

import argparse
import os
import platform
import statistics
import timeit
from pathlib import Path

import numpy as np
import pinocchio as pin

import hexapod
from bench_machine import cpu_model

URDF = Path(__file__).resolve().parents[1] / "assets" / "phantomx.urdf"


def per_call_seconds(fn, repeat, min_time):
    """Median over `repeat` repeats of the time of one call of `fn`, each repeat running `fn`
    `number` times, with `number` the smallest power of two whose repeat takes > min_time."""
    timer = timeit.Timer(fn)
    number = 1
    while True:
        if timer.timeit(number) > min_time:
            break
        number *= 2
    times = timer.repeat(repeat=repeat, number=number)
    return statistics.median(times) / number, number


def machine_lines():
    return [
        f"- platform: {platform.platform()}",
        f"- CPU: {cpu_model()} ({os.cpu_count()} logical CPUs)",
        f"- Python {platform.python_version()}, numpy {np.__version__}, "
        f"pinocchio {pin.__version__}, hexapod {hexapod.__version__}",
    ]


class PinocchioModel:
    """Pinocchio's free-flyer model of the URDF and the maps of our joint order into its q and
    v (the free-flyer parts have the same layout; joints are matched by name)."""

    def __init__(self, robot):
        self.model = pin.buildModelFromUrdf(str(URDF), pin.JointModelFreeFlyer())
        self.model.gravity.linear = np.array([0.0, 0.0, -9.81])
        self.data = self.model.createData()
        joints = [self.model.joints[self.model.getJointId(n)] for n in robot.joint_names]
        self.q_index = np.concatenate([np.arange(7), [j.idx_q for j in joints]])
        self.v_index = np.concatenate([np.arange(6), [j.idx_v for j in joints]])

    def q(self, q):
        out = np.empty(q.shape)
        out[..., self.q_index] = q
        return out

    def v(self, v):
        out = np.empty(v.shape)
        out[..., self.v_index] = v
        return out


def random_states(rng, n):
    quat = rng.normal(size=(n, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    q = np.concatenate(
        [rng.uniform(-1, 1, (n, 3)), quat, rng.uniform(-2.5, 2.5, (n, 18))], axis=1
    )
    return q, rng.uniform(-2, 2, (n, 24)), rng.uniform(-2, 2, (n, 24)), rng.uniform(-2, 2, (n, 24))


def relative_difference(ours, theirs):
    return float(np.max(np.abs(ours - theirs)) / max(1.0, np.max(np.abs(theirs))))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=10_000, help="states per batch (default 10000)")
    parser.add_argument("--repeat", type=int, default=7, help="timed repeats per case (default 7)")
    parser.add_argument(
        "--min-time", type=float, default=0.05, help="minimum seconds per repeat (default 0.05)"
    )
    args = parser.parse_args()
    n = args.n

    robot = hexapod.Robot.from_urdf(URDF)
    dyn = hexapod.Dynamics(robot)
    pm = PinocchioModel(robot)
    model, data = pm.model, pm.data
    rng = np.random.default_rng(2024)
    q, v, a, tau = random_states(rng, n)
    # Pinocchio's inputs, in its joint order (the identity for this URDF), row by row.
    pq, pv, pa, ptau = pm.q(q), pm.v(v), pm.v(a), pm.v(tau)

    def pin_rnea_loop():
        out = np.empty((n, 24))
        for i in range(n):
            out[i] = pin.rnea(model, data, pq[i], pv[i], pa[i])
        return out

    def pin_crba_loop():
        out = np.empty((n, 24, 24))
        for i in range(n):
            out[i] = pin.crba(model, data, pq[i])
        return out

    def pin_aba_loop():
        out = np.empty((n, 24))
        for i in range(n):
            out[i] = pin.aba(model, data, pq[i], pv[i], ptau[i])
        return out

    # Agreement first, over the whole batch (ours[k] = Pinocchio's[v_index[k]]).
    agreement = {}
    ours = dyn.rnea(q, v, a)
    agreement["rnea"] = relative_difference(ours, pin_rnea_loop()[:, pm.v_index])
    upper = np.triu(pin_crba_loop())  # crba fills the upper triangle only
    full = upper + np.transpose(np.triu(upper, 1), (0, 2, 1))
    agreement["mass matrix"] = relative_difference(
        dyn.mass_matrix(q), full[:, pm.v_index][:, :, pm.v_index]
    )
    agreement["forward dynamics"] = relative_difference(
        dyn.forward_dynamics(q, v, tau), pin_aba_loop()[:, pm.v_index]
    )
    for name, diff in agreement.items():
        assert diff <= 1e-10, f"{name}: hexapod and Pinocchio differ by {diff:.3g} (relative)"

    q0, v0, a0, tau0 = q[0].copy(), v[0].copy(), a[0].copy(), tau[0].copy()
    pq0, pv0, pa0, ptau0 = pq[0].copy(), pv[0].copy(), pa[0].copy(), ptau[0].copy()
    cases = [
        (
            "rnea, one state",
            1,
            lambda: dyn.rnea(q0, v0, a0),
            lambda: pin.rnea(model, data, pq0, pv0, pa0),
        ),
        (
            "mass matrix, one state",
            1,
            lambda: dyn.mass_matrix(q0),
            lambda: pin.crba(model, data, pq0),
        ),
        (
            "forward dynamics, one state",
            1,
            lambda: dyn.forward_dynamics(q0, v0, tau0),
            lambda: pin.aba(model, data, pq0, pv0, ptau0),
        ),
        (f"rnea, batch of {n:,}", n, lambda: dyn.rnea(q, v, a), pin_rnea_loop),
        (f"mass matrix, batch of {n:,}", n, lambda: dyn.mass_matrix(q), pin_crba_loop),
        (
            f"forward dynamics, batch of {n:,}",
            n,
            lambda: dyn.forward_dynamics(q, v, tau),
            pin_aba_loop,
        ),
    ]
    print(
        f"# Dynamics from Python: hexapod vs Pinocchio "
        f"(median of {args.repeat} repeats of > {args.min_time * 1e3:.0f} ms)\n"
    )
    print("| workload | hexapod (us/state) | pinocchio (us/state) | pinocchio / hexapod |")
    print("| --- | ---: | ---: | ---: |")
    for name, states, ours_fn, theirs_fn in cases:
        t_ours, _ = per_call_seconds(ours_fn, args.repeat, args.min_time)
        t_theirs, _ = per_call_seconds(theirs_fn, args.repeat, args.min_time)
        print(
            f"| {name} | {t_ours / states * 1e6:.3f} | {t_theirs / states * 1e6:.3f} "
            f"| {t_theirs / t_ours:.2f}x |"
        )
    print()
    print(
        "- Times are whole Python calls. hexapod's include the argument conversion and checks "
        "(finite input, unit quaternion) and a new output array per call; Pinocchio's single "
        "calls return a view of its preallocated data."
    )
    print(
        "- Pinocchio has no batch API in Python: its batch column is a Python loop over the "
        "single calls (storing each result in an (N, ...) array), so it includes the "
        "per-call overhead of the interpreter and of eigenpy's conversions. hexapod's batch "
        "is one call that runs the N states in Rust on one thread, without the GIL."
    )
    print(
        "- The algorithms differ: pin.crba fills the upper triangle of M only, hexapod's "
        "mass_matrix the whole symmetric matrix; pin.aba is the O(n) articulated-body "
        "algorithm, hexapod's forward_dynamics is RNEA + CRBA + a solve on the mass matrix's "
        "block structure."
    )
    for name, diff in agreement.items():
        print(f"- agreement over the {n:,} states, {name}: max relative difference {diff:.1e}")
    print("\nMachine:")
    for line in machine_lines():
        print(line)


if __name__ == "__main__":
    main()
