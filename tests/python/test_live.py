"""`walk --live`: a WebSocket client on loopback speaking Foxglove's protocol (subprotocol
`foxglove.sdk.v1`, as the Foxglove app does) connects to a walk while it runs, subscribes,
and decodes the `/tf`, `/joint_states` and `/robot_description` messages it is sent with the
schemas the server advertises (Google's protobuf runtime). Needs `walk` built with the `live`
feature, as the README's test command builds it."""

import base64
import json
import struct
import subprocess
import time
from pathlib import Path

import pytest
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from websockets.sync.client import connect

import hexapod

ROOT = Path(__file__).resolve().parents[2]
WALK = ROOT / "target" / "release" / "walk"
WANTED = ["/tf", "/joint_states", "/robot_description"]


def message_class(channel):
    """The protobuf class of an advertised channel, from its schema (a FileDescriptorSet)."""
    assert channel["encoding"] == "protobuf" and channel["schemaEncoding"] == "protobuf"
    files = descriptor_pb2.FileDescriptorSet.FromString(base64.b64decode(channel["schema"]))
    pool = descriptor_pool.DescriptorPool()
    for file in files.file:
        pool.Add(file)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(channel["schemaName"]))


@pytest.fixture
def live_walk(tmp_path):
    if not WALK.is_file():
        pytest.skip(f"{WALK.relative_to(ROOT)} is missing")
    proc = subprocess.Popen(
        [str(WALK), "--live", "--live-port", "0", "--real-time", "--duration", "4",
         "--output", str(tmp_path / "walk.mcap"), "--report", str(tmp_path / "report"),
         "--plots", str(tmp_path / "plots")],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    try:
        yield proc, tmp_path
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait(timeout=60)


def test_a_client_subscribes_and_receives_the_walk_as_it_runs(live_walk):
    proc, out = live_walk
    line = proc.stdout.readline()
    assert line.startswith("live: ws://127.0.0.1:"), line + proc.stderr.read()
    url = line.split()[1]
    received = {topic: [] for topic in WANTED}
    with connect(url, subprotocols=["foxglove.sdk.v1"], open_timeout=10) as ws:
        channels = {}
        deadline = time.monotonic() + 10
        while not all(t in channels for t in WANTED):
            assert time.monotonic() < deadline, f"advertised: {sorted(channels)}"
            message = json.loads(ws.recv(timeout=10))
            if message["op"] == "advertise":
                for channel in message["channels"]:
                    channels[channel["topic"]] = channel
        classes = {t: message_class(channels[t]) for t in WANTED}
        ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": i, "channelId": channels[t]["id"]} for i, t in enumerate(WANTED)
        ]}))
        while min(len(v) for v in received.values()) < 3:
            assert time.monotonic() < deadline + 10, {t: len(v) for t, v in received.items()}
            frame = ws.recv(timeout=10)
            if isinstance(frame, str):
                continue
            opcode, subscription, log_time = struct.unpack_from("<BIQ", frame)
            if opcode != 1:
                continue
            topic = WANTED[subscription]
            received[topic].append((log_time, classes[topic].FromString(frame[13:])))
    for log_time, tf in received["/tf"]:
        assert len(tf.transforms) == 25
        assert {t.child_frame_id for t in tf.transforms} >= {"base_link", "leg1_foot"}
    for log_time, joints in received["/joint_states"]:
        assert len(joints.position) == 18 and len(joints.effort) == 18
        assert joints.timestamp.seconds * 10**9 + joints.timestamp.nanos == log_time
    times = [t for t, _ in received["/joint_states"]]
    assert times == sorted(times) and times[-1] > times[0]
    # Sent again every second of the walk, for the clients that come late.
    assert received["/robot_description"][0][1].data == hexapod.Robot().urdf
    assert proc.wait(timeout=60) == 0, proc.stderr.read()
    assert hexapod.read_log(out / "walk.mcap")["complete"] is True
