#!/usr/bin/env python3
"""The paper's Fig. 12: joint trajectories of legs 1, 2 and 3 over one gait cycle.

Beaber et al. (IMECE2018-88226) walk the PhantomX in a tripod gait on a straight path with a
step length of 40 mm, a step height of 30 mm, a step time of 2 s and 41 samples. In the first
second legs 1, 3 and 5 swing (coxa, femur and tibia all move) while legs 2, 4 and 6 support
the body (only the coxa turns, femur and tibia are held); in the next second the tripods
swap. This script computes that walk with ``hexapod.GaitPlanner`` and plots the coxa, femur
and tibia angles of legs 1-3 over one cycle, the swing phases shaded, with matplotlib.

    pip install ./crates/hexapod-py matplotlib
    python examples/plot_fig12.py                     # writes fig12.png
    python examples/plot_fig12.py out.png             # writes out.png
    python examples/plot_fig12.py --support straight  # stance feet fixed on the ground instead
    python examples/plot_fig12.py --csv fig12.csv --show

``--support paper`` (the default) is the paper's support phase: only the coxa turns, so the
foot follows an arc about the coxa axis. ``--support straight`` keeps each stance foot still
on the ground (femur and tibia move in stance too), which is what walking without slip needs.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

import hexapod

JOINTS = ("coxa", "femur", "tibia")
LEGS = (1, 2, 3)


def paper_walk(support: str) -> dict[str, np.ndarray]:
    """One cycle (41 samples over 2 s) of the paper's tripod walk, straight ahead at full stride."""
    planner = hexapod.GaitPlanner(
        hexapod.Robot(),
        gait="tripod",
        step_length=0.040,  # m
        step_height=0.030,  # m
        step_time=2.0,  # s, one gait cycle
        samples=41,  # samples a step time
        support=support,
    )
    # Full stride: one step length (40 mm) per stance of 1 s. By default the trajectory is one
    # step time at `samples` rows: t = 0, 0.05, ..., 2 s.
    return planner.steady_trajectory(forward=planner.max_forward_speed)


def legs_text(legs) -> str:
    return "legs " + ", ".join(str(leg) for leg in legs)


def swing_intervals(t: np.ndarray, stance: np.ndarray) -> list[tuple[float, float]]:
    """The time intervals in which a leg is in swing, from its stance flags."""
    intervals = []
    start = None
    for k, down in enumerate(stance):
        if not down and start is None:
            start = t[k]
        if down and start is not None:
            intervals.append((start, t[k]))
            start = None
    if start is not None:
        intervals.append((start, t[-1]))
    return intervals


def plot(trajectory: dict[str, np.ndarray], support: str, show: bool):
    import matplotlib

    if not show:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = trajectory["t"]
    q = np.degrees(trajectory["q"])  # (N, 18), leg-major: coxa, femur, tibia of leg 1, ...
    stance = trajectory["stance"]  # (N, 6) bool
    fig, axes = plt.subplots(len(LEGS), 1, sharex=True, figsize=(7.5, 8.0))
    for ax, leg in zip(axes, LEGS):
        i = leg - 1
        for a, b in swing_intervals(t, stance[:, i]):
            ax.axvspan(a, b, color="0.9", zorder=0)
        for k, joint in enumerate(JOINTS):
            ax.plot(t, q[:, 3 * i + k], marker=".", markersize=3, label=joint)
        ax.set_ylabel(f"leg {leg} (deg)")
        ax.grid(True, linewidth=0.3)
    axes[0].legend(loc="upper right", ncol=3, fontsize="small")
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(
        "Trajectory of legs 1, 2 and 3 (tripod, 40 mm, 30 mm, 2 s, 41 samples; "
        f"{support} support)\nshaded: swing (transfer) phase",
        fontsize="medium",
    )
    fig.tight_layout()
    return fig


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--support", choices=("paper", "straight"), default="paper")
    parser.add_argument(
        "output", nargs="?", default="fig12.png", help="image file to write (default fig12.png)"
    )
    parser.add_argument("-o", "--output", dest="output_option", help="the same, as an option")
    parser.add_argument("--csv", help="also write t and the 9 angles (rad) to this CSV file")
    parser.add_argument("--show", action="store_true", help="open a window as well")
    args = parser.parse_args()
    args.output = args.output_option or args.output

    trajectory = paper_walk(args.support)
    t, q, stance = trajectory["t"], trajectory["q"], trajectory["stance"]
    assert t.shape == (41,) and q.shape == (41, 18) and stance.shape == (41, 6)
    print(f"{len(t)} samples over {t[-1]:.1f} s, {args.support} support")
    for name, rows in [("first second", t < 1.0), ("next second", (t >= 1.0) & (t < 2.0))]:
        swing = [leg for leg in range(1, 7) if not stance[rows, leg - 1].any()]
        support = [leg for leg in range(1, 7) if stance[rows, leg - 1].all()]
        print(f"{name}: {legs_text(swing)} swing, {legs_text(support)} support the body")
    k = int(np.argmin(trajectory["margin"]))
    print(
        f"smallest stability margin {1e3 * trajectory['margin'][k]:.1f} mm (at t = {t[k]:.2f} s)"
    )
    if args.csv:
        columns = [f"leg{leg}_{joint}" for leg in LEGS for joint in JOINTS]
        data = np.column_stack([t, q[:, : 3 * len(LEGS)]])
        np.savetxt(args.csv, data, delimiter=",", header="t," + ",".join(columns), comments="")
    fig = plot(trajectory, args.support, args.show)
    fig.savefig(args.output, dpi=150)
    print(f"wrote {args.output}")
    if args.show:
        import matplotlib.pyplot as plt

        plt.show()
    return 0


if __name__ == "__main__":
    sys.exit(main())
