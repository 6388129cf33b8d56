"""Renders a walk's MCAP log the way Foxglove shows it with `assets/foxglove-layout.json`:
the 3D panel (the URDF robot from `/robot_description` posed by `/tf`, the force arrows of
`/scene`, the grid, from the layout's camera) at one instant, beside the layout's four Plot
panels (their paths evaluated on the log's messages with Foxglove's path rules). Everything
drawn comes from the log itself, decoded from its own schemas; the 3D view is ray-marched
through the solids' distance fields, so what hides what is right.

    .venv/bin/python scripts/render_log.py walk.mcap docs/walk-log.png [--time 4.5]

Needs the `test` extra (matplotlib, mcap, mcap-protobuf-support)."""

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "python"))

from foxglove_form import evaluate, read_decoded, split_path  # noqa: E402
from log_scene import arrow_axis, camera_position, place, to_local  # noqa: E402
from log_scene import urdf_solids, world_poses  # noqa: E402

BACKGROUND = np.array([0.09, 0.09, 0.11])
GRID = np.array([0x24, 0x8E, 0xFF]) / 255
ARROW = (0.95, 0.45, 0.05, 1.0)


def box_distance(local, half):
    q = np.abs(local) - half
    outside = np.linalg.norm(np.maximum(q, 0), axis=1)
    return outside + np.minimum(q.max(axis=1), 0)


def round_cone_distance(p, a, b, r1, r2):
    """Distance to a cone from `a` (radius r1) to `b` (radius r2) with rounded ends."""
    ba = b - a
    l2 = ba @ ba
    rr = r1 - r2
    a2 = l2 - rr * rr
    pa = p - a
    y = pa @ ba
    z = y - l2
    x2 = np.sum((pa * l2 - np.outer(y, ba)) ** 2, axis=1)
    y2, z2 = y * y * l2, z * z * l2
    k = np.sign(rr) * rr * rr * x2
    return np.where(
        np.sign(z) * a2 * z2 > k,
        np.sqrt(x2 + z2) / l2 - r2,
        np.where(
            np.sign(y) * a2 * y2 < k,
            np.sqrt(x2 + y2) / l2 - r1,
            (np.sqrt(np.maximum(x2 * a2 / l2, 0)) + y * rr) / l2 - r1,
        ),
    )


def scene_primitives(solids, arrows):
    """Distance functions of the scene's primitives, with their colours."""
    primitives = []
    for solid in solids:
        if solid.kind == "box":
            f = lambda p, s=solid: box_distance(to_local(s, p), s.size / 2)  # noqa: E731
        else:
            f = lambda p, s=solid: np.linalg.norm(to_local(s, p), axis=1) - s.size[0]  # noqa: E731
        primitives.append((f, solid.rgba))
    for arrow in arrows:
        tail, direction, _ = arrow_axis(arrow)
        neck = tail + direction * arrow["shaft_length"]
        tip = neck + direction * arrow["head_length"]
        shaft = arrow["shaft_diameter"] / 2
        head = arrow["head_diameter"] / 2
        primitives.append(
            (lambda p, a=tail, b=neck, r=shaft: round_cone_distance(p, a, b, r, r), ARROW)
        )
        primitives.append(
            (lambda p, a=neck, b=tip, r=head: round_cone_distance(p, a, b, r, 2e-4), ARROW)
        )
    return primitives


def distances(primitives, points):
    return np.stack([f(points) for f, _ in primitives])


def render(primitives, eye, target, fovy, size, grid):
    """The image (h, w, 3) of the primitives seen from `eye` looking at `target`."""
    w, h = size
    forward = target - eye
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, [0, 0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    scale = math.tan(math.radians(fovy) / 2)
    xs = (np.arange(w) + 0.5) / w * 2 - 1
    ys = 1 - (np.arange(h) + 0.5) / h * 2
    px, py = np.meshgrid(xs * scale * w / h, ys * scale)
    rays = forward + px.reshape(-1, 1) * right + py.reshape(-1, 1) * up
    rays /= np.linalg.norm(rays, axis=1, keepdims=True)
    n = len(rays)
    t = np.full(n, 0.05)
    hit = np.zeros(n, dtype=bool)
    active = np.arange(n)
    for _ in range(160):
        if len(active) == 0:
            break
        d = distances(primitives, eye + rays[active] * t[active, None]).min(axis=0)
        t[active] += d
        done = d < 2e-5
        hit[active[done]] = True
        active = active[~done & (t[active] < 5.0)]
    colour = np.tile(BACKGROUND, (n, 1))
    where = np.flatnonzero(hit)
    points = eye + rays[where] * t[where, None]
    nearest = distances(primitives, points).argmin(axis=0)
    e = 1e-5
    normal = np.stack(
        [
            distances(primitives, points + e * axis).min(axis=0)
            - distances(primitives, points - e * axis).min(axis=0)
            for axis in np.eye(3)
        ],
        axis=1,
    )
    normal /= np.linalg.norm(normal, axis=1, keepdims=True) + 1e-12
    light = np.array([0.4, 0.3, 0.85])
    light /= np.linalg.norm(light)
    shade = 0.35 + 0.65 * np.clip(normal @ light, 0, 1)
    base = np.array([primitives[k][1][:3] for k in nearest])
    colour[where] = np.clip(base * shade[:, None] + 0.08, 0, 1)
    # The grid's lines (not a surface: what is under the ground shows between them).
    size, divisions = grid
    spacing = size / divisions
    with np.errstate(divide="ignore", invalid="ignore"):
        tz = -eye[2] / rays[:, 2]
    on_plane = (tz > 0) & (~hit | (tz < t))
    ground = eye + rays * np.where(on_plane, tz, 0)[:, None]
    footprint = 1.2 * tz * 2 * scale / h
    line = np.zeros(n, dtype=bool)
    for axis in (0, 1):
        offset = np.abs((ground[:, axis] + size / 2) % spacing)
        line |= np.minimum(offset, spacing - offset) < footprint
    line &= on_plane & np.all(np.abs(ground[:, :2]) <= size / 2, axis=1)
    colour[line] = 0.55 * colour[line] + 0.45 * GRID
    return colour.reshape(h, w, 3)


def at_or_before(messages, time_ns):
    """The latest message at or before `time_ns`, as Foxglove keeps after a seek."""
    earlier = [(t, m) for t, _, m in messages if t <= time_ns]
    return earlier[-1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("log", type=Path)
    parser.add_argument("png", type=Path)
    parser.add_argument("--time", type=float, default=4.5, help="walk time shown (s)")
    parser.add_argument("--layout", type=Path, default=ROOT / "assets" / "foxglove-layout.json")
    parser.add_argument("--width", type=int, default=720)
    parser.add_argument("--height", type=int, default=700)
    args = parser.parse_args()

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    _, messages, _, _, _ = read_decoded(args.log)
    layout = json.loads(args.layout.read_text())
    panel = layout["configById"]["3D!robot"]
    time_ns = round(args.time * 1e9)
    shown, tf = at_or_before(messages["/tf"], time_ns)
    _, scene = at_or_before(messages["/scene"], time_ns)
    poses = world_poses(tf)
    solids = place(urdf_solids(messages["/robot_description"][0][2]["data"]), poses)
    arrows = [a for e in scene["entities"] for a in e["arrows"]]
    camera = panel["cameraState"]
    followed = poses[panel["followTf"]][:3, 3]
    eye = camera_position(camera, followed)
    target = followed + np.asarray(camera["targetOffset"], dtype=float)
    grid = panel["layers"]["grid"]
    image = render(
        scene_primitives(solids, arrows),
        eye,
        target,
        camera["fovy"],
        (args.width, args.height),
        (grid["size"], grid["divisions"]),
    )

    plots = [k for k in layout["configById"] if k.startswith("Plot!")]
    figure = plt.figure(figsize=(15, 7.5), dpi=100, facecolor="#17171c")
    view = figure.add_axes([0.0, 0.0, 0.48, 0.94])
    view.imshow(image)
    view.set_axis_off()
    view.set_title(
        f"{panel['foxglovePanelTitle']} at {shown / 1e9:.2f} s", color="white", fontsize=11
    )
    for row, key in enumerate(plots):
        config = layout["configById"][key]
        axes = figure.add_axes([0.53, 0.76 - row * 0.235, 0.38, 0.18], facecolor="#1f1f26")
        for entry in config["paths"]:
            topic, parts = split_path(entry["value"])
            times = [t / 1e9 for t, _, _ in messages[topic]]
            values = [evaluate(m, parts, entry["value"]) for _, _, m in messages[topic]]
            axes.plot(times, values, linewidth=0.9, label=entry.get("label"))
        axes.axvline(shown / 1e9, color="white", linewidth=0.8, alpha=0.6)
        axes.set_title(config["foxglovePanelTitle"], color="white", fontsize=10, loc="left")
        axes.tick_params(colors="#bbbbbb", labelsize=8)
        for spine in axes.spines.values():
            spine.set_color("#444444")
        if config.get("showLegend"):
            axes.legend(
                fontsize=7,
                loc="center left",
                bbox_to_anchor=(1.0, 0.5),
                frameon=False,
                labelcolor="white",
            )
    args.png.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(args.png, facecolor=figure.get_facecolor())
    print(f"{args.png}: {args.log} at {shown / 1e9:.2f} s, {len(arrows)} force arrows")


if __name__ == "__main__":
    main()
