"""Walks as Ray tasks over a cluster: a payload by ground friction sweep of the paper's walk.

Each walk of the grid (a payload at the body's origin, ``Robot.with_payload``, on ground of
each friction coefficient) is one Ray task (``hexapod.ray.map_rollouts``, summaries only) on
the native engine; prints a Markdown table of distance, energy, peak joint torque over stall
and stability margin. ``--address`` (or the ``RAY_ADDRESS`` environment variable) names the
cluster to join, e.g. ``auto`` or ``ray://head:10001``; without it a local Ray instance runs.
Needs ``pip install "hexapod[ray]"``.

    python examples/ray_rollouts.py [--address ADDRESS] [--payloads 0 0.5 1 1.5] [--frictions 0.4 0.8] [--duration 10]
"""

import argparse
import os

import numpy as np
import ray

import hexapod
from hexapod.ray import map_rollouts


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--address", default=os.environ.get("RAY_ADDRESS"),
                        help="Ray cluster to join (default $RAY_ADDRESS, else a local instance)")
    parser.add_argument("--payloads", type=float, nargs="+", default=[0.0, 0.5, 1.0, 1.5],
                        help="payload masses (kg)")
    parser.add_argument("--frictions", type=float, nargs="+", default=[0.4, 0.8],
                        help="ground friction coefficients")
    parser.add_argument("--duration", type=float, default=10.0, help="walk time (s)")
    args = parser.parse_args()
    ray.init(address=args.address)
    robot = hexapod.Robot()
    grid = [(m, mu) for m in args.payloads for mu in args.frictions]
    configs = [
        dict(robot=robot.with_payload(m) if m > 0 else robot, friction=mu,
             duration=args.duration, engine="native")
        for m, mu in grid
    ]
    results = map_rollouts(configs)
    cpus = ray.cluster_resources().get("CPU", 0)
    print(f"{len(configs)} walks of {args.duration:g} s as Ray tasks on {cpus:g} CPUs")
    print("| payload (kg) | friction | distance (m) | energy (J) | peak torque / stall "
          "| stability margin (mm) |")
    print("|---:|---:|---:|---:|---:|---:|")
    for (mass, mu), summary in zip(grid, results):
        if isinstance(summary, Exception):
            print(f"| {mass:.2f} | {mu:.2f} | failed: {summary} | | | |")
            continue
        ratio = float(np.max(summary["peak_torque"] / summary["stall_torque"]))
        print(f"| {mass:.2f} | {mu:.2f} | {summary['distance']:.4f} | {summary['energy']:.2f} "
              f"| {ratio:.3f} | {1e3 * summary['stability_margin']:.1f} |")
    ray.shutdown()


if __name__ == "__main__":
    main()
