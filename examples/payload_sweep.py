"""The largest payload the paper's walk carries with every joint under its stall torque.

One ``rollout_batch`` call walks the paper's 10 s tripod walk (on the native engine unless `--engine rapier`) with a
payload of each mass of the grid at the body's origin (``Robot.with_payload``), keeping the
summaries only; prints a Markdown table of the peak joint torque against the stall torque.

    python examples/payload_sweep.py [--max 3.0] [--step 0.25] [--engine native]
"""

import argparse

import numpy as np

import hexapod


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max", type=float, default=3.0, help="largest payload (kg)")
    parser.add_argument("--step", type=float, default=0.25, help="grid step (kg)")
    parser.add_argument("--duration", type=float, default=10.0, help="walk time (s)")
    parser.add_argument("--engine", default="native", choices=["native", "rapier"])
    args = parser.parse_args()
    robot = hexapod.Robot()
    masses = np.arange(0.0, args.max + 1e-9, args.step)
    configs = [
        dict(robot=robot.with_payload(float(m)) if m > 0 else robot,
             duration=args.duration, engine=args.engine)
        for m in masses
    ]
    results = hexapod.rollout_batch(configs, keep="summary", errors="return")
    print("| payload (kg) | peak joint torque (N.m) | of stall | distance (m) |")
    print("|---:|---:|---:|---:|")
    largest = None
    for mass, result in zip(masses, results):
        if not isinstance(result, dict):
            print(f"| {mass:.2f} | failed: {result} | | |")
            continue
        peak = float(np.max(result["peak_torque"]))
        stall = float(np.min(result["stall_torque"]))
        print(f"| {mass:.2f} | {peak:.3f} | {100 * peak / stall:.0f} % | {result['distance']:.4f} |")
        if peak < stall and (largest is None or mass > largest):
            largest = mass
    print(f"\nLargest payload with every joint under stall: {largest} kg "
          f"(grid step {args.step} kg, robot {robot.total_mass:.3f} kg)")


if __name__ == "__main__":
    main()
