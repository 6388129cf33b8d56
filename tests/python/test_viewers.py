"""The walk's log in the viewers it is written for, checked on a real log of `walk`
(target/release/walk):

* Foxglove: the layout (`assets/foxglove-layout.json`) against the log, every panel's topics
  present and every Plot path evaluating to numbers with Foxglove's message-path rules; what
  the 3D panel has after a seek (it keeps only the latest message of each topic): every
  `/scene` message complete, every frame on `/tf` from 0, the robot drawn from the URDF on
  `/robot_description`; and the force arrows outside the robot's solids and visible from the
  layout's camera height.
* Rerun: its own MCAP importer (`rerun-sdk`'s `McapReader`, the one `rerun mcap convert` and
  its viewer use) turns every topic into an entity with one row per message (per transform
  on `/tf`), and decodes the same numbers as `hexapod.read_log`.

The messages are decoded by Google's protobuf runtime from the schemas the log carries
(`foxglove_form`); the scene geometry is `log_scene`."""

import collections
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from foxglove_form import evaluate, read_decoded, split_path
from log_scene import arrow_axis, arrow_points, blocked, camera_position, inside, place
from log_scene import urdf_solids, world_poses

import hexapod

ROOT = Path(__file__).resolve().parents[2]
WALK = ROOT / "target" / "release" / "walk"
LAYOUT = ROOT / "assets" / "foxglove-layout.json"
DURATION = 2.0


@pytest.fixture(scope="module")
def log_path(tmp_path_factory):
    if not WALK.is_file():
        pytest.skip(f"{WALK.relative_to(ROOT)} is missing: `cargo build --release --bin walk`")
    out = tmp_path_factory.mktemp("viewers")
    done = subprocess.run(
        [str(WALK), "--duration", str(DURATION), "--output", str(out / "walk.mcap"),
         "--report", str(out / "report"), "--plots", str(out / "plots")],
        cwd=out, capture_output=True, text=True, timeout=120,
    )
    assert done.returncode == 0, done.stderr
    return out / "walk.mcap"


@pytest.fixture(scope="module")
def messages(log_path):
    """{topic: [(log time ns, publish time, message in Foxglove's form)]}."""
    return read_decoded(log_path)[1]


@pytest.fixture(scope="module")
def layout():
    return json.loads(LAYOUT.read_text())


def panel_ids(node):
    """The panel ids of a layout's tree of splits."""
    if isinstance(node, str):
        return [node]
    return panel_ids(node["first"]) + panel_ids(node["second"])


def frames_of(tf_message):
    return {t["child_frame_id"] for t in tf_message["transforms"]} | {
        t["parent_frame_id"] for t in tf_message["transforms"]
    }


# --- Foxglove: the layout ----------------------------------------------------------------------


def test_the_layout_tree_names_exactly_its_panels(layout):
    assert sorted(panel_ids(layout["layout"])) == sorted(layout["configById"])
    for panel, config in layout["configById"].items():
        # The current layout format's names: the panel title, not `title`.
        assert "title" not in config and config["foxglovePanelTitle"], panel


def test_every_plot_path_evaluates_to_numbers_that_move(layout, messages):
    plots = {k: v for k, v in layout["configById"].items() if k.startswith("Plot!")}
    assert len(plots) == 4
    for panel, config in plots.items():
        assert config["xAxisVal"] == "timestamp", panel
        for entry in config["paths"]:
            path = entry["value"]
            topic, parts = split_path(path)
            assert topic in messages, f"{panel}: {path}: no topic {topic}"
            values = [evaluate(m, parts, path) for _, _, m in messages[topic]]
            assert all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                for v in values
            ), f"{panel}: {path} is not a number on every message"
            assert np.ptp(values) > 0, f"{panel}: {path} is the same on every message"
            assert entry["enabled"] and entry["timestampMethod"] == "receiveTime"


def test_the_paths_refuse_what_foxglove_would_not_resolve(messages):
    _, parts = split_path("/distributor.forces[2].z")
    assert evaluate(messages["/distributor"][0][2], parts, "") == pytest.approx(
        messages["/distributor"][0][2]["forces"][2]["z"]
    )
    for bad in ["/distributor.feet[0].normal.z", "/distributor.forces[6].z"]:
        topic, parts = split_path(bad)
        with pytest.raises(KeyError):
            evaluate(messages[topic][0][2], parts, bad)
    with pytest.raises(ValueError):
        split_path("distributor.forces")


def test_the_3d_panel_shows_the_urdf_robot_and_the_arrows_without_axes(layout, messages):
    panel = layout["configById"]["3D!robot"]
    topics = panel["topics"]
    # Foxglove's 3D panel subscribes to `/robot_description` by name and draws its `data`
    # (a URDF), but hides every topic it is not told to show.
    assert topics["/robot_description"]["visible"] is True
    assert topics["/scene"]["visible"] is True
    assert set(topics) <= set(messages)
    assert panel["scene"]["transforms"]["visible"] is False, "frame axes clutter the robot"
    tf_frames = frames_of(messages["/tf"][0][2])
    assert panel["followTf"] in tf_frames
    for layer in panel["layers"].values():
        assert layer["frameId"] in tf_frames
    urdf = messages["/robot_description"][0][2]["data"]
    assert urdf == hexapod.Robot().urdf
    links = {s.frame for s in urdf_solids(urdf)}
    assert links <= tf_frames, f"URDF links without a /tf frame: {links - tf_frames}"


# --- Foxglove: after a seek ----------------------------------------------------------------------


def test_tf_gives_every_frame_from_the_first_instant(messages):
    tf = messages["/tf"]
    assert tf[0][0] == 0
    first = frames_of(tf[0][2])
    for t, _, message in tf:
        assert frames_of(message) == first, f"/tf at {t} ns"
        stamps = {x["timestamp"]["sec"] * 10**9 + x["timestamp"]["nsec"] for x in message["transforms"]}
        assert stamps == {t}
    earliest = min(t for topic in messages.values() for t, _, _ in topic)
    assert earliest == 0


def test_every_scene_message_holds_everything_of_its_instant(messages):
    frames_at = {t: frames_of(m) for t, _, m in messages["/tf"]}
    feet_at = {t: m["feet"] for t, _, m in messages["/foot_forces"]}
    assert messages["/scene"][0][0] == 0
    for t, _, message in messages["/scene"]:
        assert message["deletions"] == []
        [entity] = message["entities"]
        # The one entity replaces its predecessor; without a lifetime it stays until then.
        assert entity["id"] == "foot_forces" and entity["lifetime"] == {"sec": 0, "nsec": 0}
        assert entity["frame_id"] in frames_at[t], f"/scene at {t} ns"
        if t in feet_at:
            loaded = [f for f in feet_at[t] if f["contact"]]
            assert len(entity["arrows"]) == len(loaded), f"/scene at {t} ns"
            for arrow, foot in zip(entity["arrows"], loaded):
                force = np.array([foot["normal"][a] + foot["friction"][a] for a in "xyz"])
                _, direction, length = arrow_axis(arrow)
                # Out of the foot, along its push on the ground, 1 cm per newton.
                assert np.dot(direction, -force) == pytest.approx(np.linalg.norm(force), rel=1e-5)
                assert length == pytest.approx(0.01 * np.linalg.norm(force) + 0.01, rel=1e-5)
        else:
            assert t == 0 and len(entity["arrows"]) == 6, "standing on six feet at the start"


def test_force_arrows_are_outside_the_robot_and_seen_from_the_layouts_camera(layout, messages):
    solids = urdf_solids(messages["/robot_description"][0][2]["data"])
    tf_at = {t: m for t, _, m in messages["/tf"]}
    camera = layout["configById"]["3D!robot"]["cameraState"]
    seen, arrows = [], 0
    for t, _, message in messages["/scene"][::2]:
        poses = world_poses(tf_at[t])
        placed = place(solids, poses)
        base = poses["base_link"][:3, 3]
        for arrow in message["entities"][0]["arrows"]:
            arrows += 1
            points = arrow_points(arrow)
            # The tail is the contact point on the foot's surface (0.5 mm of contact depth).
            assert not inside(placed, points, margin=5e-4).any(), f"an arrow inside at {t} ns"
            # From the layout's camera height, all round the robot (every 30 degrees).
            for heading in range(0, 360, 30):
                eye = camera_position({**camera, "thetaOffset": heading}, base)
                hidden = blocked(placed, np.repeat(eye[None], len(points), 0), points)
                seen.append(1 - hidden.mean())
    seen = np.array(seen)
    assert arrows > 150
    assert np.median(seen) >= 0.9, f"median {np.median(seen):.2f} of an arrow seen"
    assert (seen < 0.5).mean() <= 0.1, f"{(seen < 0.5).mean():.0%} of the arrows half hidden"


# --- Rerun ----------------------------------------------------------------------------------------


def rerun_rows(log_path):
    """Rerun's import of the log: rows and columns of each entity (time-indexed chunks)."""
    from rerun.chunk import McapReader

    rows, columns, batches = collections.Counter(), collections.defaultdict(set), {}
    for chunk in McapReader(log_path, timeline_type="duration_ns").stream():
        if chunk.is_static:
            continue
        path = str(chunk.entity_path)
        batch = chunk.to_record_batch()
        rows[path] += chunk.num_rows
        columns[path] |= set(batch.schema.names)
        batches.setdefault(path, []).append(batch)
    return rows, columns, batches


def test_rerun_imports_every_topic_as_entities_with_every_message(log_path, messages):
    rows, columns, batches = rerun_rows(log_path)
    counts = {topic: len(m) for topic, m in messages.items()}
    # Foxglove's FrameTransforms become Transform3D rows, one per transform.
    assert rows["/tf"] == 25 * counts["/tf"]
    assert {"Transform3D:translation", "Transform3D:quaternion",
            "Transform3D:parent_frame", "Transform3D:child_frame"} <= columns["/tf"]
    assert rows["/base"] == counts["/base"] and "InstancePoses3D:translations" in columns["/base"]
    for topic, schema in [
        ("/scene", "foxglove.SceneUpdate"),
        ("/joint_states", "hexapod.JointState"),
        ("/foot_forces", "hexapod.FootForces"),
        ("/distributor", "hexapod.PredictedForces"),
        ("/gait", "hexapod.GaitPhase"),
    ]:
        assert rows[topic] == counts[topic], topic
        assert f"{schema}:message" in columns[topic], topic


def test_rerun_finds_no_structural_or_timeline_issue(log_path, messages):
    """`rerun mcap check --full`: no topic out of order on any timeline, every topic ok."""
    rerun = Path(sys.executable).with_name("rerun")
    done = subprocess.run(
        [str(rerun), "mcap", "check", "--full", str(log_path)],
        capture_output=True, text=True, timeout=120,
    )
    assert done.returncode == 0, done.stderr
    status = {
        fields[3]: fields[0]
        for fields in (line.split() for line in done.stdout.splitlines())
        if len(fields) >= 4 and fields[3].startswith("/")
    }
    assert status == {topic: "ok" for topic in messages}, done.stdout


def test_rerun_decodes_the_numbers_read_log_reads(log_path, messages):
    _, _, batches = rerun_rows(log_path)
    got = hexapod.read_log(log_path)
    position = [
        m["position"]
        for batch in batches["/joint_states"]
        for cell in batch.column("hexapod.JointState:message").to_pylist()
        for m in cell
    ]
    assert np.array_equal(np.array(position), got["q"])
    normals = [
        [foot["normal"]["z"] for foot in m["feet"]]
        for batch in batches["/foot_forces"]
        for cell in batch.column("hexapod.FootForces:message").to_pylist()
        for m in cell
    ]
    assert np.array_equal(np.array(normals), got["normal_force"][:, :, 2])
    translations = np.concatenate(
        [np.array(b.column("Transform3D:translation").to_pylist()).reshape(-1, 3) for b in batches["/tf"]]
    )
    assert np.isfinite(translations).all() and len(translations) == 25 * len(messages["/tf"])


def test_the_screenshot_script_draws_the_robot_and_its_force_arrows(log_path, tmp_path):
    """`scripts/render_log.py`, which makes the README's picture, renders the log's robot and
    its arrows from the layout's camera: orange arrow pixels and grey robot pixels in the 3D
    view (the left part of the figure; the plots on the right have orange lines too)."""
    import matplotlib.image

    png = tmp_path / "walk-log.png"
    done = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "render_log.py"), str(log_path), str(png),
         "--time", "1.5", "--width", "320", "--height", "300"],
        capture_output=True, text=True, timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert "at 1.50 s, 3 force arrows" in done.stdout, done.stdout
    image = matplotlib.image.imread(png)[:, :, :3]
    view = image[:, : int(0.48 * image.shape[1])]
    r, g, b = view[..., 0], view[..., 1], view[..., 2]
    arrows = (r > 0.4) & (g > 0.22) & (b < 0.2) & (r > 1.5 * g)
    grey = (np.abs(r - g) < 0.03) & (np.abs(g - b) < 0.03) & (r > 0.25)
    assert arrows.sum() > 100, arrows.sum()
    assert grey.sum() > 4000, grey.sum()
