#!/usr/bin/env python3
"""Batch inverse kinematics: the `hexapod` bindings (Rust, SIMD) against the same closed form
written in vectorized numpy.

Two workloads, each timed as the median of repeated single calls:
* one leg, 100 000 hip-frame targets: ``robot.leg_ik(1, targets)``, targets (N, 3);
* the whole robot, 100 000 x 6 body-frame targets: ``robot.ik(feet)``, feet (N, 6, 3).

The numpy version does the same work as hexapod-kin's ik.rs: the body-to-hip transform (for
the body-frame case), the atan2 closed form, and the reachability and joint-limit checks
(raising on failure, as the bindings do). Both results are checked to agree to 1e-12 rad.

Run in the venv that has the bindings installed:  python scripts/bench_python_ik.py
Options: --n ROWS (default 100000), --repeat R (default 15).
"""

import argparse
import os
import platform
import statistics
import timeit

import numpy as np

import hexapod
from bench_machine import cpu_model

REACH_TOLERANCE = 1e-12  # as in hexapod-kin's ik.rs


def numpy_ik_hip(x, y, z, lengths, lower, upper):
    """The closed form of ik.rs on hip-frame targets, broadcasting over any shape; lengths,
    lower and upper are (..., 3) arrays of (coxa, femur, tibia) broadcastable to the targets'
    shape + (3,). Returns angles of shape x.shape + (3,); raises ValueError if any target is
    out of reach or any angle outside its limits."""
    lc, lf, lt = lengths[..., 0], lengths[..., 1], lengths[..., 2]
    coxa = np.arctan2(y, x)
    rho = np.sqrt(x * x + y * y) - lc
    cos_knee = (rho * rho + z * z - (lf * lf + lt * lt)) * (0.5 / (lf * lt))
    sin_knee = -np.sqrt(np.maximum(1.0 - cos_knee * cos_knee, 0.0))
    tibia = np.arctan2(sin_knee, cos_knee)
    a = lf + lt * cos_knee
    b = lt * sin_knee
    femur = np.arctan2(z * a - rho * b, rho * a + z * b)
    q = np.stack([coxa, femur, tibia], axis=-1)
    valid = (np.abs(cos_knee) <= 1.0 + REACH_TOLERANCE) & np.all((q >= lower) & (q <= upper), axis=-1)
    if not valid.all():
        raise ValueError("unreachable target or joint limit")
    return q


def numpy_leg_ik(robot_consts, targets):
    """One leg (leg 1), hip-frame targets (N, 3) -> (N, 3)."""
    lengths, lower, upper = robot_consts["lengths"][0], robot_consts["lower"][0], robot_consts["upper"][0]
    return numpy_ik_hip(targets[:, 0], targets[:, 1], targets[:, 2], lengths, lower, upper)


def numpy_ik(robot_consts, feet):
    """Whole robot, body-frame feet (N, 6, 3) -> (N, 18)."""
    c, s, hips = robot_consts["cos"], robot_consts["sin"], robot_consts["hips"]
    d = feet - hips  # (N, 6, 3)
    x = c * d[..., 0] + s * d[..., 1]
    y = -s * d[..., 0] + c * d[..., 1]
    q = numpy_ik_hip(x, y, d[..., 2], robot_consts["lengths"], robot_consts["lower"], robot_consts["upper"])
    return q.reshape(len(feet), 18)


def random_leg_q(robot, rng, n):
    """n joint triples within limits on the knee-up branch, foot away from the coxa axis."""
    lengths = robot.lengths[0]
    tibia_low = max(-np.pi + 0.2, robot.lower_limits[2])
    out = []
    count = 0
    while count < n:
        q = np.column_stack(
            [rng.uniform(-1.2, 1.2, n), rng.uniform(-1.2, 1.2, n), rng.uniform(tibia_low, -0.2, n)]
        )
        r = lengths[0] + lengths[1] * np.cos(q[:, 1]) + lengths[2] * np.cos(q[:, 1] + q[:, 2])
        q = q[r > 0.01]
        out.append(q)
        count += len(q)
    return np.concatenate(out)[:n]


def median_seconds(fn, repeat):
    fn()  # warm up (page faults of the output, caches)
    return statistics.median(timeit.repeat(fn, number=1, repeat=repeat))


def cpu_simd_flags():
    """The SIMD extensions the CPU reports (the package is built for this processor:
    .cargo/config.toml sets target-cpu=native)."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("flags"):
                    flags = set(line.split(":", 1)[1].split())
                    wanted = ["sse4_2", "avx", "avx2", "fma", "avx512f"]
                    return " ".join(w for w in wanted if w in flags) or "none of " + " ".join(wanted)
    except OSError:
        pass
    return "unknown"


def machine_lines():
    lines = [
        f"- platform: {platform.platform()}",
        f"- CPU: {cpu_model()} ({os.cpu_count()} logical CPUs; SIMD: {cpu_simd_flags()})",
        f"- Python {platform.python_version()}, numpy {np.__version__}, hexapod {hexapod.__version__}",
    ]
    for var in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE", "OMP_NUM_THREADS"):
        if var in os.environ:
            lines.append(f"- {var}={os.environ[var]}")
    try:
        from threadpoolctl import threadpool_info

        for pool in threadpool_info():
            lines.append(
                "- threadpool: {} {} ({}), {} threads, {}".format(
                    pool.get("internal_api"),
                    pool.get("version"),
                    pool.get("architecture", "?"),
                    pool.get("num_threads"),
                    os.path.basename(pool.get("filepath", "")),
                )
            )
    except ImportError:
        lines.append("- threadpoolctl: not installed")
    lines.append("- (the numpy code is element-wise ufuncs: single-threaded, no BLAS)")
    return lines


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100_000, help="rows per batch (default 100000)")
    parser.add_argument("--repeat", type=int, default=15, help="timed calls per case (default 15)")
    args = parser.parse_args()
    n, repeat = args.n, args.repeat

    robot = hexapod.Robot()
    consts = {
        "lengths": robot.lengths,  # (6, 3)
        "lower": robot.lower_limits.reshape(6, 3),
        "upper": robot.upper_limits.reshape(6, 3),
        "hips": robot.hip_positions,  # (6, 3)
        "cos": np.cos(robot.hip_yaws),
        "sin": np.sin(robot.hip_yaws),
    }
    rng = np.random.default_rng(12345)
    leg_q = random_leg_q(robot, rng, n)
    leg_targets = robot.leg_fk(1, leg_q, "hip")  # (n, 3)
    q = random_leg_q(robot, rng, 6 * n).reshape(n, 18)
    feet = robot.fk(q, "body")  # (n, 6, 3)

    # Agreement first: the two implementations, and both against the joint angles used.
    checks = []
    ours, theirs = robot.leg_ik(1, leg_targets), numpy_leg_ik(consts, leg_targets)
    checks.append(("leg_ik, hip frame", np.abs(ours - theirs).max(), np.abs(ours - leg_q).max()))
    ours, theirs = robot.ik(feet), numpy_ik(consts, feet)
    checks.append(("ik, body frame", np.abs(ours - theirs).max(), np.abs(ours - q).max()))
    for name, diff, err in checks:
        assert diff <= 1e-12, f"{name}: hexapod and numpy differ by {diff:.3g} rad"
        assert err <= 1e-9, f"{name}: IK(FK(q)) differs from q by {err:.3g} rad"

    cases = [
        (
            f"one leg, {n:,} hip-frame targets",
            n,
            lambda: robot.leg_ik(1, leg_targets),
            lambda: numpy_leg_ik(consts, leg_targets),
        ),
        (
            f"six legs, {n:,} x 6 body-frame targets",
            6 * n,
            lambda: robot.ik(feet),
            lambda: numpy_ik(consts, feet),
        ),
    ]
    print(f"# Batch IK: hexapod bindings vs vectorized numpy (median of {repeat} calls)\n")
    print("| workload | hexapod (ms) | numpy (ms) | hexapod ns/leg | numpy ns/leg | numpy / hexapod |")
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    for name, legs, ours, theirs in cases:
        t_ours = median_seconds(ours, repeat)
        t_theirs = median_seconds(theirs, repeat)
        print(
            f"| {name} | {t_ours * 1e3:.2f} | {t_theirs * 1e3:.2f} | {t_ours / legs * 1e9:.1f} "
            f"| {t_theirs / legs * 1e9:.1f} | {t_theirs / t_ours:.1f}x |"
        )
    print()
    print("hexapod times are whole Python calls (argument checks, output allocation, GIL release).")
    for name, diff, err in checks:
        print(f"- agreement, {name}: max |hexapod - numpy| = {diff:.2e} rad; max |IK(FK(q)) - q| = {err:.2e} rad")
    print("\nMachine:")
    for line in machine_lines():
        print(line)


if __name__ == "__main__":
    main()
