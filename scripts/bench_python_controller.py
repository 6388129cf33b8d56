"""What a Python controller costs per step over the native walk: the paper's walk on the native
engine (2 s, no settling) without a controller, and with a Python callable called at every
step (1 kHz) that reproduces it (the gait's targets and feed-forward, in a dict: the same
walk, step for step), that returns None (the walk's own command: the same walk, the call
alone), or that returns the gait's targets alone (a walk without the feed-forward). And an open-loop sequence of 2000 steps swinging the
joints, run by ``rollout_sequence`` against the same steps of ``Simulation.step`` from
Python and the engine's own ``Simulation.hold`` loop (standing targets). The walks' times
are the CPU time of the calling thread (``time.thread_time``: what the machine's other
tenants take is not counted), the sequences' wall time (``rollout_sequence`` runs on its
own threads); medians of
--repeats runs each, interleaved; prints one line per case, and the overhead in
microseconds per step (the median of the differences within each round).

    .venv/bin/python scripts/bench_python_controller.py [--repeats 15]
"""

import argparse
import statistics
import time

import numpy as np

import hexapod


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()
    walk = dict(duration=2.0, settle_time=0.0, engine="native")
    steps = 2000
    cases = {
        "no controller": lambda: hexapod.rollout(**walk),
        "controller reproducing the walk": lambda: hexapod.rollout(
            controller=lambda s: {"targets": s["gait_targets"],
                                  "feedforward": s["gait_feedforward"]}, **walk),
        "controller returning None (the call alone)": lambda: hexapod.rollout(
            controller=lambda s: None, **walk),
        "controller returning s['gait_targets']": lambda: hexapod.rollout(
            controller=lambda s: s["gait_targets"], **walk),
    }
    times = {name: [] for name in cases}
    for _ in range(args.repeats):
        for name, run in cases.items():
            start = time.thread_time()
            run()
            times[name].append(time.thread_time() - start)
    report(times, "no controller", steps)

    robot = hexapod.Robot()
    stand = robot.standing_pose()
    swing = stand + 0.2 * np.sin(1e-2 * np.arange(steps)[:, None] + np.arange(18))
    stand_rows = np.tile(stand, (steps, 1))

    def by_step():
        sim = hexapod.Simulation(robot, engine="native")
        for row in swing:
            sim.step(row)

    def hold():
        sim = hexapod.Simulation(robot, engine="native")
        sim.hold(stand, steps * 1e-3)

    sequences = {
        "Simulation.hold (the engine's loop)": hold,
        "rollout_sequence, standing targets": lambda: hexapod.rollout_sequence(
            robot, targets=stand_rows, engine="native"),
        "rollout_sequence, swinging targets": lambda: hexapod.rollout_sequence(
            robot, targets=swing, engine="native"),
        "Simulation.step from Python, swinging": by_step,
    }
    times = {name: [] for name in sequences}
    for _ in range(args.repeats):
        for name, run in sequences.items():
            start = time.perf_counter()
            run()
            times[name].append(time.perf_counter() - start)
    report(times, "Simulation.hold (the engine's loop)", steps)


def report(times, reference, steps):
    """One line per case: median time, per step, and the median over the runs of its time
    less the `reference` case's in the same round (paired, so that the machine's drift
    between rounds cancels)."""
    for name, values in times.items():
        median = statistics.median(values)
        extra = statistics.median(
            v - r for v, r in zip(values, times[reference], strict=True)) / steps * 1e6
        print(f"{name:40s} {median * 1e3:8.2f} ms  {median / steps * 1e6:6.2f} us/step"
              f"  ({extra:+.2f} us/step)")


if __name__ == "__main__":
    main()
