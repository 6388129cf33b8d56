"""The 3D scene of a walk's log as Foxglove's 3D panel builds it: the robot's solids from the
URDF on `/robot_description` (its links' visual boxes and spheres, in the link frames), posed
by the frames of a `/tf` message, and the force arrows of a `/scene` message; with the ray
and point tests the viewer tests use (what is inside a solid, what the camera sees) and the
layout's camera. Messages are in the form of `foxglove_form.as_foxglove`."""

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np


def rpy_matrix(roll, pitch, yaw):
    """URDF's fixed-axis roll, pitch, yaw as a rotation matrix (Rz(yaw) Ry(pitch) Rx(roll))."""
    cr, sr, cp, sp, cy, sy = (f(a) for a in (roll, pitch, yaw) for f in (math.cos, math.sin))
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def quaternion_matrix(q):
    """A unit quaternion {x, y, z, w} as a rotation matrix."""
    x, y, z, w = q["x"], q["y"], q["z"], q["w"]
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def transform(rotation, translation):
    """The 4x4 homogeneous transform of a rotation matrix and a translation."""
    t = np.eye(4)
    t[:3, :3] = rotation
    t[:3, 3] = translation
    return t


def message_pose(pose):
    """A Foxglove `Pose` ({position, orientation}) as a 4x4 transform."""
    p = pose["position"]
    return transform(quaternion_matrix(pose["orientation"]), [p["x"], p["y"], p["z"]])


@dataclass
class Solid:
    """One visual of a URDF link: a box (`size`, m) or a sphere (`size[0]` its radius, m) at
    `origin` in the link's frame `frame`, of colour `rgba`."""

    frame: str
    kind: str
    origin: np.ndarray
    size: np.ndarray
    rgba: tuple


def urdf_solids(urdf):
    """The visuals of every link of the URDF text `urdf`. Only boxes and spheres are taken
    (the robot's URDF has no other shape); any other is an error, not left out."""
    root = ET.fromstring(urdf)
    colours = {
        m.get("name"): tuple(float(v) for v in m.find("color").get("rgba").split())
        for m in root.findall("material")
        if m.find("color") is not None
    }
    solids = []
    for link in root.findall("link"):
        for visual in link.findall("visual"):
            origin = visual.find("origin")
            xyz = [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()]
            rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
            geometry = visual.find("geometry")[0]
            if geometry.tag == "box":
                kind, size = "box", [float(v) for v in geometry.get("size").split()]
            elif geometry.tag == "sphere":
                kind, size = "sphere", [float(geometry.get("radius"))] * 3
            else:
                raise ValueError(f"link {link.get('name')}: a {geometry.tag} visual")
            material = visual.find("material")
            rgba = colours.get(material.get("name"), (0.7, 0.7, 0.7, 1.0)) if material is not None else (0.7, 0.7, 0.7, 1.0)
            solids.append(
                Solid(link.get("name"), kind, transform(rpy_matrix(*rpy), xyz), np.array(size), rgba)
            )
    return solids


def world_poses(tf):
    """The world pose (4x4) of every frame of a `foxglove.FrameTransforms` message, composed
    from `world` down its parent-child tree."""
    edges = {
        t["child_frame_id"]: (
            t["parent_frame_id"],
            transform(
                quaternion_matrix(t["rotation"]),
                [t["translation"][a] for a in "xyz"],
            ),
        )
        for t in tf["transforms"]
    }
    poses = {"world": np.eye(4)}

    def pose(frame):
        if frame not in poses:
            parent, local = edges[frame]
            poses[frame] = pose(parent) @ local
        return poses[frame]

    for frame in edges:
        pose(frame)
    return poses


@dataclass
class Placed:
    """A solid in the world: `world` maps its own frame (centred on it) to the world."""

    kind: str
    world: np.ndarray
    size: np.ndarray
    rgba: tuple


def place(solids, poses):
    """The solids posed by the frames `poses`."""
    return [Placed(s.kind, poses[s.frame] @ s.origin, s.size, s.rgba) for s in solids]


def to_local(solid, points):
    """World points (N, 3) in the solid's own frame."""
    r, t = solid.world[:3, :3], solid.world[:3, 3]
    return (points - t) @ r


def inside(placed, points, margin=0.0):
    """Whether each point (N, 3) is inside some solid (shrunk by `margin`, m)."""
    hit = np.zeros(len(points), dtype=bool)
    for solid in placed:
        local = to_local(solid, points)
        if solid.kind == "box":
            hit |= np.all(np.abs(local) < solid.size / 2 - margin, axis=1)
        else:
            hit |= np.linalg.norm(local, axis=1) < solid.size[0] - margin
    return hit


def blocked(placed, origins, targets):
    """Whether each segment from `origins` to `targets` (N, 3) passes through a solid."""
    hit = np.zeros(len(targets), dtype=bool)
    for solid in placed:
        a, b = to_local(solid, origins), to_local(solid, targets)
        d = b - a
        if solid.kind == "box":
            half = solid.size / 2
            with np.errstate(divide="ignore", invalid="ignore"):
                t1, t2 = (-half - a) / d, (half - a) / d
            lo = np.nanmax(np.where(np.isfinite(t1), np.minimum(t1, t2), -np.inf), axis=1)
            hi = np.nanmin(np.where(np.isfinite(t1), np.maximum(t1, t2), np.inf), axis=1)
            # A segment parallel to a slab and outside it misses.
            outside = np.any((d == 0) & (np.abs(a) > half), axis=1)
            hit |= (lo <= hi) & (hi > 0) & (lo < 1) & ~outside
        else:
            length2 = np.einsum("ij,ij->i", d, d)
            s = np.clip(-np.einsum("ij,ij->i", a, d) / length2, 0, 1)
            closest = a + s[:, None] * d
            hit |= np.linalg.norm(closest, axis=1) < solid.size[0]
    return hit


def arrow_axis(arrow):
    """An arrow's tail (its pose's position), unit direction (its pose's x axis) and whole
    length (shaft and head, m)."""
    pose = message_pose(arrow["pose"])
    return pose[:3, 3], pose[:3, 0], arrow["shaft_length"] + arrow["head_length"]


def arrow_points(arrow, n=21):
    """`n` points along an arrow's axis, tail to tip (n, 3)."""
    tail, direction, length = arrow_axis(arrow)
    return tail + np.linspace(0, length, n)[:, None] * direction


def camera_position(camera, target):
    """Where the camera of a 3D panel's `cameraState` is, looking at `target` (the followed
    frame's position plus `targetOffset`): `distance` away, `phi` degrees from the vertical,
    turned `thetaOffset` degrees about it."""
    phi, theta = math.radians(camera["phi"]), math.radians(camera["thetaOffset"])
    look = np.asarray(target) + np.asarray(camera["targetOffset"], dtype=float)
    offset = camera["distance"] * np.array(
        [math.sin(phi) * math.cos(theta), math.sin(phi) * math.sin(theta), math.cos(phi)]
    )
    return look + offset
