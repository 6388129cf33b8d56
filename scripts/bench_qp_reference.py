#!/usr/bin/env python3
"""Reference timings of the foot-force distribution QP: OSQP, proxsuite and quadprog on the
instances of `crates/hexapod-dyn/benches/distribution.rs`, beside the Rust distributor's own
criterion numbers, as one Markdown table with the machine it ran on.

The instances (the built-in PhantomX standing with its body 0.15 m up: the tripod {2, 4, 6}
and all six feet, quasi-static and accelerating 4 m/s^2 forward and 1 m/s^2 left, mu = 0.6)
are written by the Rust benchmark itself (`HEXAPOD_QP_INSTANCES=path cargo bench -p hexapod-dyn
--bench distribution`), with the Rust answers, so both sides solve exactly the same numbers;
this script runs that command when the file is missing or with --regenerate.

The QP, over the stance feet's forces only (3 per foot, world frame, N):

    minimize    sum_i w_i |f_i|^2
    subject to  sum_i f_i = m (a + g e_z),  sum_i (p_i - c) x f_i = dL/dt
                |f_x| <= mu' f_z,  |f_y| <= mu' f_z,  mu' = mu / sqrt 2   (inscribed pyramid)

None of the three solvers has second-order cones, so they solve the pyramid; the Rust rows
"cone" solve the exact cone (Clarabel's second-order cone), the "pyramid" rows the same pyramid.
The |df| column compares each reference's forces with the Rust default path's pyramid answer.
Timings are medians over --repeats calls, each timed alone with time.perf_counter_ns (so they
include the Python call into each solver, a microsecond or so):

* quadprog (Goldfarb-Idnani dual active set, dense): one `solve_qp` call, set-up included (it
  keeps no state between calls).
* OSQP (ADMM, sparse): "cold" = construct + setup + solve; "warm" = update(Px, Ax, q, l, u) +
  solve on a solver set up once, iterate warm start off (as Clarabel, which restarts its
  iterates each call). eps_abs = eps_rel = 1e-6 with solution polishing on.
* proxsuite (proxqp, dense): "cold" = construct + init + solve; "warm" = update(...) + solve,
  initial guess from the equality-constrained problem (not from the previous answer).
  eps_abs = 1e-8.

Usage: .venv/bin/python scripts/bench_qp_reference.py [--repeats N] [--regenerate]
Needs numpy, scipy, osqp, proxsuite, quadprog (scripts/bench.sh installs them and runs this). Run
`cargo bench -p hexapod-dyn --bench distribution` first for the Rust column.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import pathlib
import platform
import statistics
import subprocess
import sys
import time
from importlib import metadata

import numpy as np
import osqp
import proxsuite
import quadprog
import scipy.sparse as sp

ROOT = pathlib.Path(__file__).resolve().parent.parent
DEFAULT_INSTANCES = ROOT / "target" / "qp_instances.json"
CRITERION = ROOT / "target" / "criterion" / "distribution"


def regenerate(path: pathlib.Path) -> None:
    """Writes the instances with the Rust benchmark binary (a release build)."""
    env = dict(os.environ, HEXAPOD_QP_INSTANCES=str(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    subprocess.run(
        ["cargo", "bench", "-p", "hexapod-dyn", "--bench", "distribution"],
        cwd=ROOT,
        env=env,
        check=True,
    )


class Problem:
    """One instance as matrices over the stance feet's forces."""

    def __init__(self, data: dict, gravity: float):
        self.name = data["name"]
        self.legs = [i for i, s in enumerate(data["stance"]) if s]
        k = len(self.legs)
        self.n = 3 * k
        feet = np.array(data["feet"])
        com = np.array(data["com"])
        weights = np.array(data["weights"])
        mass = data["mass"]
        accel = np.array(data["com_acceleration"])
        self.h = np.concatenate(
            [mass * (accel + np.array([0.0, 0.0, gravity])), np.array(data["angular_momentum_rate"])]
        )
        g = np.zeros((6, self.n))
        for c, i in enumerate(self.legs):
            r = feet[i] - com
            g[0:3, 3 * c : 3 * c + 3] = np.eye(3)
            g[3:6, 3 * c : 3 * c + 3] = np.array(
                [[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]]
            )
        self.g = g
        # Objective sum w |f|^2 = x^T Q x; the solvers minimize x^T H x / 2 with H = 2 Q.
        self.q_diag = np.repeat(weights[self.legs], 3)
        self.hess = np.diag(2.0 * self.q_diag)
        mu = data["friction"] / np.sqrt(2.0)
        rows = []
        for c in range(k):
            for axis, sign in ((0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)):
                row = np.zeros(self.n)
                row[3 * c + axis] = sign
                row[3 * c + 2] = -mu
                rows.append(row)
        f_min = data["min_normal_force"]
        self.ineq_b = [0.0] * len(rows)
        if f_min > 0.0:
            for c in range(k):
                row = np.zeros(self.n)
                row[3 * c + 2] = -1.0
                rows.append(row)
                self.ineq_b.append(-f_min)
        self.c = np.array(rows)  # C x <= d
        self.d = np.array(self.ineq_b)
        self.ours = {
            f"{m}_{path}": data[f"{m}_{path}"] for m in ("cone", "pyramid") for path in ("auto", "clarabel")
        }

    def objective(self, x: np.ndarray) -> float:
        return float(np.sum(self.q_diag * x * x))

    def check(self, x: np.ndarray) -> tuple[float, float]:
        """Equality residual (N, N.m) and worst pyramid violation (N)."""
        return float(np.abs(self.g @ x - self.h).max()), float((self.c @ x - self.d).max())

    def forces_error(self, x: np.ndarray) -> float:
        """Largest difference (N) from the Rust pyramid answer (of the default path)."""
        ours = np.array(self.ours["pyramid_auto"]["forces"])[self.legs].reshape(-1)
        return float(np.abs(x - ours).max())


def time_calls(fn, repeats: int) -> tuple[float, object]:
    """Median wall time (us) of `repeats` calls of `fn`, and its last result."""
    samples = []
    result = None
    for _ in range(min(50, repeats)):  # warm-up
        result = fn()
    for _ in range(repeats):
        t0 = time.perf_counter_ns()
        result = fn()
        samples.append(time.perf_counter_ns() - t0)
    return statistics.median(samples) / 1e3, result


def run_quadprog(p: Problem, repeats: int):
    # quadprog: min x^T G x / 2 - a^T x  s.t.  C^T x >= b, the first meq as equalities.
    cmat = np.vstack([p.g, -p.c]).T.copy()
    bvec = np.concatenate([p.h, -p.d])
    a = np.zeros(p.n)

    def solve():
        return quadprog.solve_qp(p.hess, a, cmat, bvec, 6)

    t, res = time_calls(solve, repeats)
    x, _, _, iterations, _, _ = res
    return [("quadprog", "set-up + solve", t, x, int(iterations[0]))]


def osqp_problem(p: Problem):
    hess = sp.csc_matrix(np.triu(p.hess))
    amat = sp.csc_matrix(np.vstack([p.g, p.c]))
    lower = np.concatenate([p.h, np.full(len(p.d), -np.inf)])
    upper = np.concatenate([p.h, p.d])
    return hess, amat, lower, upper


OSQP_SETTINGS = dict(verbose=False, eps_abs=1e-6, eps_rel=1e-6, polishing=True, warm_starting=False)


def run_osqp(p: Problem, repeats: int):
    hess, amat, lower, upper = osqp_problem(p)
    q = np.zeros(p.n)

    def cold():
        s = osqp.OSQP()
        s.setup(hess, q, amat, lower, upper, **OSQP_SETTINGS)
        return s.solve()

    solver = osqp.OSQP()
    solver.setup(hess, q, amat, lower, upper, **OSQP_SETTINGS)

    def warm():
        solver.update(q=q, l=lower, u=upper, Px=hess.data, Ax=amat.data)
        return solver.solve()

    out = []
    for mode, fn in (("cold", cold), ("warm", warm)):
        t, res = time_calls(fn, repeats)
        if res.info.status != "solved":
            raise RuntimeError(f"OSQP {mode} on {p.name}: {res.info.status}")
        out.append(("OSQP", mode, t, np.array(res.x), res.info.iter))
    return out


def run_proxsuite(p: Problem, repeats: int):
    g = np.zeros(p.n)
    lower = np.full(len(p.d), -1e20)

    def configure(qp):
        qp.settings.eps_abs = 1e-8
        qp.settings.eps_rel = 0.0
        qp.settings.verbose = False
        qp.settings.initial_guess = proxsuite.proxqp.InitialGuess.EQUALITY_CONSTRAINED_INITIAL_GUESS

    def cold():
        qp = proxsuite.proxqp.dense.QP(p.n, 6, len(p.d))
        configure(qp)
        qp.init(p.hess, g, p.g, p.h, p.c, lower, p.d)
        qp.solve()
        return qp

    solver = proxsuite.proxqp.dense.QP(p.n, 6, len(p.d))
    configure(solver)
    solver.init(p.hess, g, p.g, p.h, p.c, lower, p.d)

    def warm():
        solver.update(p.hess, g, p.g, p.h, p.c, lower, p.d)
        solver.solve()
        return solver

    out = []
    for mode, fn in (("cold", cold), ("warm", warm)):
        t, qp = time_calls(fn, repeats)
        status = qp.results.info.status
        if status != proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED:
            raise RuntimeError(f"proxsuite {mode} on {p.name}: {status}")
        out.append(("proxsuite", mode, t, np.array(qp.results.x), qp.results.info.iter))
    return out


METHODS = {"ClosedForm": "closed form", "ActiveSet": "active set", "Conic": "Clarabel"}


def criterion_median(bench: str) -> float | None:
    """Median (us) of a criterion benchmark of the distribution group, if it has been run."""
    path = CRITERION / bench.replace("/", "_") / "new" / "estimates.json"
    if not path.exists():
        return None
    return json.loads(path.read_text())["median"]["point_estimate"] / 1e3


def cpu_name() -> str:
    try:
        for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def version(name: str) -> str:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return "?"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--instances", type=pathlib.Path, default=DEFAULT_INSTANCES)
    parser.add_argument("--repeats", type=int, default=2000)
    parser.add_argument("--regenerate", action="store_true", help="rewrite the instance file")
    args = parser.parse_args()
    if args.regenerate or not args.instances.exists():
        regenerate(args.instances)
    data = json.loads(args.instances.read_text())
    problems = [Problem(d, data["gravity"]) for d in data["instances"]]

    rows = []
    for p in problems:
        k = len(p.legs)
        for model in ("cone", "pyramid"):
            for path in ("auto", "clarabel"):
                ours = p.ours[f"{model}_{path}"]
                method = METHODS.get(ours["method"], ours["method"])
                for mode in ("warm", "cold"):
                    t = criterion_median(f"{mode}/{p.name}/{model}/{path}/{k}feet")
                    rows.append(
                        (p.name, k, f"hexapod-dyn {path} ({model}: {method})", mode, t,
                         ours["iterations"], ours["objective"], None, None, None)
                    )
        for solver, mode, t, x, iters in (
            run_quadprog(p, args.repeats) + run_osqp(p, args.repeats) + run_proxsuite(p, args.repeats)
        ):
            eq, ineq = p.check(x)
            rows.append(
                (p.name, k, f"{solver} (pyramid)", mode, t, iters, p.objective(x),
                 p.forces_error(x), eq, ineq)
            )

    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    print("## Foot-force distribution: Rust distributor and Python QP solvers\n")
    print(f"* Date: {datetime.date.today().isoformat()}")
    print(f"* Machine: {cpu_name()}, {os.cpu_count()} cores, {platform.platform()}")
    print(f"* Load average when the references ran: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    print(
        f"* Python {platform.python_version()}, numpy {version('numpy')}, scipy {version('scipy')}, "
        f"osqp {version('osqp')}, proxsuite {version('proxsuite')}, quadprog {version('quadprog')}"
    )
    print(f"* References: median of {args.repeats} calls each; hexapod-dyn: criterion median")
    print(
        "* |df|: largest difference from the Rust pyramid answer (N); eq: equality residual; "
        "viol: worst pyramid violation (N, negative = inside)\n"
    )
    print("| instance | feet | solver | mode | median (us) | iterations | objective (N^2) | |df| (N) | eq | viol |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    fmt = lambda v, f: "-" if v is None else format(v, f)  # noqa: E731
    for name, k, solver, mode, t, iters, obj, df, eq, viol in rows:
        print(
            f"| {name} | {k} | {solver} | {mode} | {fmt(t, '.2f')} | {iters} | {obj:.6f} | "
            f"{fmt(df, '.1e')} | {fmt(eq, '.1e')} | {fmt(viol, '.1e')} |"
        )
    missing = [r for r in rows if r[4] is None]
    if missing:
        print("\n(no criterion result for some Rust rows: run `cargo bench -p hexapod-dyn --bench distribution`)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
