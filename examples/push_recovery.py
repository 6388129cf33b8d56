"""The largest lateral push the paper's walk survives, with and without the feed-forward.

Each walk is the paper's tripod walk (on the native engine unless `--engine rapier`); at t = 2 s a push along the
body's left (+y, world axes) acts on the base for 0.1 s. A walk survives when it runs to the
end with the body upright (|roll|, |pitch| < 30 deg) and no lower than half its start
height. All walks of the grid run in one ``rollout_batch`` call; prints a Markdown table.

    python examples/push_recovery.py [--duration 4] [--step 5] [--max 200] [--engine native]
"""

import argparse

import numpy as np

import hexapod


def survived(summary, start_height):
    roll = max(abs(v) for v in summary["roll_range"])
    pitch = max(abs(v) for v in summary["pitch_range"])
    return (np.degrees(max(roll, pitch)) < 30.0
            and summary["height_range"][0] > 0.5 * start_height)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=4.0, help="walk time (s)")
    parser.add_argument("--step", type=float, default=5.0, help="force step of the grid (N)")
    parser.add_argument("--max", type=float, default=200.0, help="largest force tried (N)")
    parser.add_argument("--engine", default="native", choices=["native", "rapier"])
    args = parser.parse_args()
    forces = np.arange(args.step, args.max + 1e-9, args.step)
    start = hexapod.Simulation(engine=args.engine).sensors()["base_position"][2]
    rows = []
    for feedforward in (True, False):
        configs = [
            dict(duration=args.duration, engine=args.engine, feedforward=feedforward,
                 cross_checks=False,
                 pushes=[{"time": 2.0, "duration": 0.1, "force": [0.0, float(f), 0.0]}])
            for f in forces
        ]
        results = hexapod.rollout_batch(configs, keep="summary", errors="return")
        ok = [isinstance(r, dict) and survived(r, start) for r in results]
        # The largest force below the first failure.
        largest = 0.0
        for force, good in zip(forces, ok):
            if not good:
                break
            largest = force
        rows.append((feedforward, largest, largest * 0.1))
    print("| feed-forward | largest lateral push survived (N over 0.1 s) | impulse (N.s) |")
    print("|---|---:|---:|")
    for feedforward, force, impulse in rows:
        print(f"| {'on' if feedforward else 'off'} | {force:.1f} | {impulse:.2f} |")
    print(f"\n(grid step {args.step} N; robot weight {hexapod.Robot().total_mass * 9.81:.1f} N)")


if __name__ == "__main__":
    main()
