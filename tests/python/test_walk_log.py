"""Tests of the MCAP log of the `walk` program (target/release/walk), read with the Python
`mcap` package and decoded by Google's protobuf runtime from the schemas the log carries,
independently of the Rust `mcap` and `prost` crates that write it: its topics, schemas and
encodings, message counts at the log's rates, time stamps, every message against its schema,
the metadata records, the URDF attachment and the report; `hexapod.read_log` (the Rust reader)
against the `mcap` package; a run stopped by Ctrl-C (exit 130, log and report finished) and
one killed outright (its `.partial` file read up to its last complete chunk); and
`hexapod.rollout(config=...)`, the walk `walk --config` runs."""

import json
import math
import signal
import struct
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
from foxglove_form import as_foxglove, read_decoded
from mcap.exceptions import EndOfFile, RecordLengthLimitExceeded
from mcap.reader import make_reader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import Writer
from mcap_protobuf.decoder import DecoderFactory

import hexapod

ROOT = Path(__file__).resolve().parents[2]
WALK = ROOT / "target" / "release" / "walk"
DURATION = 4.0
TIME_STEP = 1e-3
STEPS = 4000
# Topic: (schema name, rate: "data" at output.log_rate, "scene" at output.scene_rate, "once").
TOPICS = {
    "/tf": ("foxglove.FrameTransforms", "scene"),
    "/scene": ("foxglove.SceneUpdate", "scene"),
    "/robot_description": ("hexapod.RobotDescription", "once"),
    "/joint_states": ("hexapod.JointState", "data"),
    "/foot_forces": ("hexapod.FootForces", "data"),
    "/distributor": ("hexapod.PredictedForces", "data"),
    "/newton_euler": ("hexapod.JointTorques", "data"),
    "/base": ("foxglove.PoseInFrame", "data"),
    "/base_twist": ("hexapod.Twist", "data"),
    "/gait": ("hexapod.GaitPhase", "data"),
    "/external_force": ("hexapod.ExternalForce", "data"),
    "/events": ("foxglove.Log", "events"),
}
# A fault in the walk: its /events are the fault, its detection and the re-plan.
FAULT = "0.5,6,tibia,weak:0.5"
FAULT_TOML = '[[faults]]\ntime = 0.5\nleg = 6\njoint = "tibia"\nkind = "weak"\nfraction = 0.5\n'
METADATA = {"config", "robot", "summary"}
# How long a run may take to write what a test waits for (s).
TIMEOUT = 60.0


@pytest.fixture(scope="module")
def walk_binary():
    if not WALK.is_file():
        pytest.skip(
            f"{WALK.relative_to(ROOT)} is missing: build it with "
            "`cargo build --release --bin walk` (scripts/test.sh does before pytest)"
        )
    return WALK


def walk_command(binary, out, duration):
    """`walk` writing its log, report and figures into the folder `out`."""
    return [
        str(binary),
        "--duration",
        str(duration),
        "--output",
        str(out / "walk.mcap"),
        "--report",
        str(out / "report"),
        "--plots",
        str(out / "plots"),
    ]


@pytest.fixture(scope="module")
def run(walk_binary, tmp_path_factory):
    """A finished 4 s walk (a few chunks of the log) with a fault: its folder, exit code and output."""
    out = tmp_path_factory.mktemp("walk")
    done = subprocess.run(
        walk_command(walk_binary, out, DURATION) + ["--fault", FAULT],
        cwd=out,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    return out, done


@pytest.fixture(scope="module")
def log(run):
    """The finished walk's log as the `mcap` package reads it."""
    out, done = run
    assert done.returncode == 0, done.stderr
    return read_with_mcap(out / "walk.mcap")


def read_with_mcap(path):
    """A log through the `mcap` package: its summary, messages per topic (log time, publish
    time, the message decoded from the log's own schema) in file order, schemas per topic,
    metadata and attachments."""
    summary, messages, schemas, metadata, attachments = read_decoded(path)
    return {
        "summary": summary,
        "messages": messages,
        "schemas": schemas,
        "metadata": metadata,
        "attachments": attachments,
    }


def whole_records(path):
    """The messages of a cut-off log that the `mcap` package reads from its start, by topic
    ((log time, decoded message) in file order), and the error that stopped it: `EndOfFile` in
    a record cut short, `RecordLengthLimitExceeded` at the placeholder header (lengths of
    2^64 - 1) of the chunk a killed run was writing."""
    schemas, channels, messages = {}, {}, {}
    factory = DecoderFactory()
    with open(path, "rb") as f:
        try:
            for record in StreamReader(f, validate_crcs=True).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    decoder = factory.decoder_for(record.message_encoding, schemas[record.schema_id])
                    channels[record.id] = (record.topic, decoder)
                elif isinstance(record, Message):
                    topic, decoder = channels[record.channel_id]
                    messages.setdefault(topic, []).append(
                        (record.log_time, as_foxglove(decoder(record.data)))
                    )
        except (EndOfFile, RecordLengthLimitExceeded) as error:
            return messages, error
    return messages, None


def check_cut_off(path):
    """`read_log` of a cut-off log gives the steps of its whole chunks, as the `mcap` package
    reads them: those with a message on every topic logged at every step. Returns it."""
    got = hexapod.read_log(path)
    messages, error = whole_records(path)
    assert error is not None, "the file is not cut off"
    assert got["complete"] is False and got["summary"] is None
    # The topics read_log reads at every step (not /newton_euler, logged only with the
    # cross-checks, nor /external_force, which it does not read).
    unread = ("/newton_euler", "/external_force")
    every_step = [t for t, (_, rate) in TOPICS.items() if rate == "data" and t not in unread]
    by_time = {topic: dict(messages.get(topic, [])) for topic in every_step}
    times = sorted(set.intersection(*(set(m) for m in by_time.values())))
    assert np.array_equal(got["time"], np.array(times, dtype=np.int64) / 1e9)
    joints = [by_time["/joint_states"][t] for t in times]
    assert np.array_equal(got["q"], f32([m["position"] for m in joints]).reshape(-1, 18))
    gait = [by_time["/gait"][t] for t in times]
    assert np.array_equal(got["stance"], np.array([m["stance"] for m in gait]).reshape(-1, 6))
    return got


def config_of(log):
    return json.loads(dict(log["metadata"])["config"]["json"])


def every(rate):
    """Steps between two records at `rate` Hz (as `LogRates::from_hz` rounds them)."""
    return max(1, round(1.0 / rate / TIME_STEP))


def check_numbers(value, path):
    """Every number in a decoded message is finite."""
    if isinstance(value, dict):
        for key, item in value.items():
            check_numbers(item, f"{path}.{key}")
    elif isinstance(value, list):
        for i, item in enumerate(value):
            check_numbers(item, f"{path}[{i}]")
    elif isinstance(value, float):
        assert math.isfinite(value), path


def stamps(value):
    """Every `timestamp` ({sec, nsec}) in a message, as ns."""
    if isinstance(value, dict):
        for key, item in value.items():
            if key == "timestamp":
                yield item["sec"] * 1_000_000_000 + item["nsec"]
            else:
                yield from stamps(item)
    elif isinstance(value, list):
        for item in value:
            yield from stamps(item)


def vectors(message, key, axes="xyz"):
    return [message[key][a] for a in axes]


def f32(values):
    return np.asarray(values, dtype=np.float64).astype(np.float32)


def wait_for_size(proc, path, size):
    """Waits until the running `proc` has written `size` bytes to `path`."""
    deadline = time.monotonic() + TIMEOUT
    while not (path.exists() and path.stat().st_size > size):
        assert proc.poll() is None, f"walk ended early (exit {proc.returncode})"
        assert time.monotonic() < deadline, f"{path.name} did not reach {size} bytes"
        time.sleep(0.01)


# --- the finished log ----------------------------------------------------------------------


def test_walk_exits_zero_and_writes_its_outputs(run):
    out, done = run
    assert done.returncode == 0, done.stderr
    assert (out / "walk.mcap").is_file()
    assert not (out / "walk.mcap.partial").exists()
    report = json.loads((out / "report" / "report.json").read_text())
    assert report["steps"] == STEPS
    assert report["interrupted"] is False and report["error"] is None
    assert (out / "report" / "report.md").is_file()
    assert list((out / "plots").glob("*.png"))


def test_topics_schemas_and_encodings(log):
    summary = log["summary"]
    channels = {c.topic: c for c in summary.channels.values()}
    assert set(channels) == set(TOPICS)
    for topic, (name, _) in TOPICS.items():
        channel = channels[topic]
        schema = summary.schemas[channel.schema_id]
        assert channel.message_encoding == "protobuf", topic
        assert schema.name == name, topic
        assert schema.encoding == "protobuf", topic


def test_message_counts_follow_the_rates(log):
    output = config_of(log)["output"]
    data, scene = every(output["log_rate"]), every(output["scene_rate"])
    expected = {
        "data": STEPS // data,
        # At 0 (the state the walk starts from), then at the end of each interval.
        "scene": STEPS // scene + 1,
        "once": 1,
        "events": 3,
    }
    counts = {topic: len(m) for topic, m in log["messages"].items()}
    for topic, (_, rate) in TOPICS.items():
        assert counts.get(topic) == expected[rate], topic
    stats = log["summary"].statistics
    channels = {c.id: c.topic for c in log["summary"].channels.values()}
    assert {channels[i]: n for i, n in stats.channel_message_counts.items()} == counts
    assert stats.message_count == sum(counts.values())


def test_time_stamps(log):
    stats = log["summary"].statistics
    assert stats.message_start_time == 0
    data = every(config_of(log)["output"]["log_rate"])
    end = int(round(DURATION * 1e9))
    assert stats.message_end_time == end
    step_ns = int(round(TIME_STEP * 1e9))
    for topic, messages in log["messages"].items():
        times = np.array([t for t, _, _ in messages])
        assert all(p == t for t, p, _ in messages), topic
        assert np.all(np.diff(times) >= 0), topic
        assert times.min() >= 0 and times.max() <= end, topic
        assert np.all(times % step_ns == 0), topic
        for t, _, message in messages:
            assert all(s == t for s in stamps(message)), f"{topic} at {t} ns"
        if TOPICS[topic][1] == "data":
            # The end of each interval of `data` steps, the walk's last step included.
            assert times[0] == data * step_ns, topic
            assert times[-1] == end, topic
            assert np.all(np.diff(times) == data * step_ns), topic


def test_every_message_decoded_from_its_own_schema_holds_finite_numbers(log):
    for topic, messages in log["messages"].items():
        for t, _, message in messages:
            check_numbers(message, f"{topic} at {t} ns")


def test_events_are_logged_at_their_times(log):
    events = log["messages"]["/events"]
    # Foxglove's Log levels: 3 a warning (the fault), 2 information.
    assert [(t, m["level"]) for t, _, m in events] == [
        (500_000_000, 3),
        (600_000_000, 2),
        (600_000_000, 2),
    ]
    assert "leg 6 (RF) tibia weak (0.5)" in events[0][2]["message"]
    assert "re-planned on legs 1, 2, 3, 4, 5" in events[2][2]["message"]
    summary = json.loads(dict(log["metadata"])["summary"]["json"])
    assert [e["kind"] for e in summary["events"]] == ["fault", "detected", "replanned"]
    assert [e["description"] for e in summary["events"]] == [m["message"] for _, _, m in events]


def test_metadata_and_attachment(log):
    metadata = dict(log["metadata"])
    assert len(log["metadata"]) == len(metadata), "a metadata record is repeated"
    assert set(metadata) == METADATA
    for name, record in metadata.items():
        assert list(record) == ["json"], name
    config = config_of(log)
    assert config["duration"] == DURATION and config["sim"]["time_step"] == TIME_STEP
    robot = json.loads(metadata["robot"]["json"])
    assert robot["joint_names"] == hexapod.Robot().joint_names
    assert math.isclose(robot["total_mass"], hexapod.Robot().total_mass)
    summary = json.loads(metadata["summary"]["json"])
    assert summary["steps"] == STEPS and summary["interrupted"] is False
    assert summary["error"] is None
    assert len(log["attachments"]) == 1
    name, media_type, data = log["attachments"][0]
    assert name.endswith(".urdf") and media_type == "application/xml"
    assert data.decode() == hexapod.Robot().urdf
    [(_, _, description)] = log["messages"]["/robot_description"]
    assert description["data"] == hexapod.Robot().urdf


# --- hexapod.read_log ------------------------------------------------------------------------


def test_read_log_matches_the_mcap_package(run, log):
    out, _ = run
    got = hexapod.read_log(out / "walk.mcap")
    joints = log["messages"]["/joint_states"]
    n = len(joints)
    assert got["time"].shape == (n,)
    assert np.array_equal(got["time"], [t / 1e9 for t, _, _ in joints])
    for key, field in [("q", "position"), ("dq", "velocity"), ("torque", "effort")]:
        assert got[key].shape == (n, 18) and got[key].dtype == np.float64
        assert np.array_equal(got[key], f32([m[field] for _, _, m in joints])), key
    feet = [m["feet"] for _, _, m in log["messages"]["/foot_forces"]]
    assert np.array_equal(
        got["normal_force"], f32([[vectors(f, "normal") for f in m] for m in feet])
    )
    assert np.array_equal(got["contact"], [[f["contact"] for f in m] for m in feet])
    base = [m["pose"] for _, _, m in log["messages"]["/base"]]
    assert np.array_equal(
        got["base_orientation"], f32([vectors(p, "orientation", "xyzw") for p in base])
    )
    assert np.allclose(np.linalg.norm(got["base_orientation"], axis=1), 1.0, atol=1e-6)
    predicted = [m for _, _, m in log["messages"]["/distributor"]]
    available = np.array([m["available"] for m in predicted])
    assert available.any() and np.array_equal(
        np.isnan(got["predicted_force"]).all(axis=(1, 2)), ~available
    )
    forces = f32([[[f[a] for a in "xyz"] for f in m["forces"]] for m in predicted])
    assert np.array_equal(got["predicted_force"][available], forces[available])
    gait = [m for _, _, m in log["messages"]["/gait"]]
    assert np.array_equal(got["stance"], [m["stance"] for m in gait])
    assert np.array_equal(got["cycle_phase"], f32([m["cycle_phase"] for m in gait]))
    assert got["contact"].dtype == np.bool_ and got["stance"].dtype == np.bool_
    # Every other column against the field the schema names for it (a schema whose names
    # were swapped, target for feedforward or linear for angular, fails here).
    twist = [m for _, _, m in log["messages"]["/base_twist"]]
    newton_euler = [m["effort"] for _, _, m in log["messages"]["/newton_euler"]]
    for key, values in [
        ("target", [m["target"] for _, _, m in joints]),
        ("feedforward", [m["feedforward"] for _, _, m in joints]),
        ("newton_euler_torque", newton_euler),
        ("friction_force", [[vectors(f, "friction") for f in m] for m in feet]),
        ("base_position", [vectors(p, "position") for p in base]),
        ("base_linear_velocity", [vectors(m, "linear") for m in twist]),
        ("base_angular_velocity", [vectors(m, "angular") for m in twist]),
        ("planned_position", [vectors(m, "planned_position") for m in gait]),
    ]:
        assert np.array_equal(got[key], f32(values)), key
    assert not np.array_equal(got["target"], got["feedforward"])
    assert not np.array_equal(got["base_linear_velocity"], got["base_angular_velocity"])
    for key, shape in [
        ("target", (18,)),
        ("feedforward", (18,)),
        ("newton_euler_torque", (18,)),
        ("friction_force", (6, 3)),
        ("base_position", (3,)),
        ("base_linear_velocity", (3,)),
        ("base_angular_velocity", (3,)),
        ("planned_position", (3,)),
    ]:
        assert got[key].shape == (n, *shape), key
        assert np.isfinite(got[key]).all(), key
    metadata = {name: json.loads(r["json"]) for name, r in log["metadata"]}
    for name in METADATA:
        assert got[name] == metadata[name], name
    assert got["urdf"] == log["attachments"][0][2].decode()
    assert got["complete"] is True


def test_read_log_of_a_cut_off_file_gives_its_whole_chunks(run, tmp_path):
    out, _ = run
    whole = hexapod.read_log(out / "walk.mcap")
    with open(out / "walk.mcap", "rb") as f:
        chunks = sorted(
            make_reader(f).get_summary().chunk_indexes, key=lambda c: c.chunk_start_offset
        )
    assert len(chunks) >= 3, "the walk's log should span a few chunks"
    last = chunks[-1]
    data = (out / "walk.mcap").read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: last.chunk_start_offset + last.chunk_length // 2])
    part = check_cut_off(cut)
    n = len(part["time"])
    assert 0 < n < len(whole["time"])
    for key, value in part.items():
        if isinstance(value, np.ndarray):
            assert np.array_equal(value, whole[key][:n], equal_nan=True), key
    assert part["config"] == whole["config"] and part["urdf"] == whole["urdf"]


def test_read_log_errors(run, tmp_path):
    out, _ = run
    with pytest.raises(ValueError, match="cannot open .*missing.mcap"):
        hexapod.read_log(tmp_path / "missing.mcap")
    text = tmp_path / "text.mcap"
    text.write_text("not a log\n")
    with pytest.raises(ValueError, match="text.mcap is not an MCAP file"):
        hexapod.read_log(text)
    empty = tmp_path / "empty.mcap"
    empty.write_bytes(b"")
    with pytest.raises(ValueError, match="empty.mcap is not an MCAP file"):
        hexapod.read_log(empty)
    other = tmp_path / "other.mcap"
    with open(other, "wb") as f:
        writer = Writer(f)
        writer.start()
        writer.finish()
    with pytest.raises(ValueError, match="no /joint_states topic"):
        hexapod.read_log(other)
    # A damaged chunk in a finished file (one with its end magic) is an error, not an end.
    with open(out / "walk.mcap", "rb") as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    chunk = max(chunks, key=lambda c: c.chunk_length)
    data = bytearray((out / "walk.mcap").read_bytes())
    data[chunk.chunk_start_offset + chunk.chunk_length // 2] ^= 0xFF
    damaged = tmp_path / "damaged.mcap"
    damaged.write_bytes(bytes(data))
    with pytest.raises(ValueError, match="damaged.mcap: "):
        hexapod.read_log(damaged)


def test_lengths_read_from_a_file_allocate_no_more_than_the_file(tmp_path):
    """A 98-byte file whose chunk says 2^40 bytes once aborted the interpreter ("memory
    allocation of 1099511627810 bytes failed"); now it reads as a file cut off in that chunk."""
    magic = b"\x89MCAP0\r\n"
    header = b"\x01" + struct.pack("<Q", 8) + struct.pack("<II", 0, 0)
    chunk = b"\x06" + struct.pack("<Q", 1 << 40) + bytes(64)
    cut = magic + header + chunk
    for name, data in [("cut.mcap", cut), ("ended.mcap", cut + magic)]:
        path = tmp_path / name
        path.write_bytes(data)
        with pytest.raises(ValueError, match=f"{name}"):
            hexapod.read_log(path)
    assert len(cut) == 98


# --- interrupted runs ------------------------------------------------------------------------


def test_ctrl_c_finishes_the_log_and_the_report(walk_binary, tmp_path):
    log_path = tmp_path / "walk.mcap"
    partial = tmp_path / "walk.mcap.partial"
    with open(tmp_path / "stderr.txt", "w") as stderr:
        proc = subprocess.Popen(
            walk_command(walk_binary, tmp_path, 60.0),
            cwd=tmp_path,
            stdout=subprocess.DEVNULL,
            stderr=stderr,
        )
        try:
            wait_for_size(proc, partial, 300_000)
            proc.send_signal(signal.SIGINT)
            code = proc.wait(timeout=TIMEOUT)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    assert code == 130, (tmp_path / "stderr.txt").read_text()
    assert log_path.is_file() and not partial.exists()
    log = read_with_mcap(log_path)
    summary = json.loads(dict(log["metadata"])["summary"]["json"])
    assert summary["interrupted"] is True and summary["error"] is None
    steps = summary["steps"]
    assert 0 < steps < 60_000
    data = every(config_of(log)["output"]["log_rate"])
    assert len(log["messages"]["/joint_states"]) == steps // data
    report = json.loads((tmp_path / "report" / "report.json").read_text())
    assert report["interrupted"] is True and report["steps"] == steps
    got = hexapod.read_log(log_path)
    assert got["complete"] is True and got["summary"] == summary
    assert len(got["time"]) == steps // data


def test_a_killed_run_leaves_a_partial_log_that_reads(walk_binary, tmp_path):
    partial = tmp_path / "walk.mcap.partial"
    proc = subprocess.Popen(
        walk_command(walk_binary, tmp_path, 60.0),
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        wait_for_size(proc, partial, 1_000_000)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=TIMEOUT)
    assert proc.returncode == -signal.SIGKILL
    assert partial.is_file() and not (tmp_path / "walk.mcap").exists()
    got = check_cut_off(partial)
    n = len(got["time"])
    assert n > 0
    assert got["config"]["duration"] == 60.0 and got["urdf"] == hexapod.Robot().urdf
    data = every(got["config"]["output"]["log_rate"])
    assert np.allclose(got["time"], data * (1 + np.arange(n)) * TIME_STEP, rtol=0, atol=1e-12)
    assert np.isfinite(got["q"]).all() and got["q"].shape == (n, 18)


# --- rollout(config=...) ---------------------------------------------------------------------

# A walk given as `walk --config` reads it, and the same one as rollout's keywords.
TOML = """\
duration = 0.3
settle_time = 0.2
feedforward = false

[gait]
gait = "ripple"
step_length = 0.03
step_time = 1.5

[command]
forward = 0.01
sideways = 0.005

[sim]
time_step = 0.002
friction = 0.7
solver_iterations = 3
articulation = "leg-multibodies"
terrain = "slope"
slope = 0.05
"""
KEYWORDS = dict(
    duration=0.3,
    settle_time=0.2,
    feedforward=False,
    gait="ripple",
    step_length=0.03,
    step_time=1.5,
    command=(0.01, 0.005, 0.0),
    time_step=0.002,
    friction=0.7,
    solver_iterations=3,
    articulation="leg-multibodies",
    terrain={"kind": "slope", "angle": 0.05},
)


def test_rollout_config_equals_the_keywords():
    a = hexapod.rollout(config=TOML)
    b = hexapod.rollout(**KEYWORDS)
    assert list(a) == list(b)
    for key, value in a.items():
        if isinstance(value, np.ndarray):
            assert np.array_equal(value, b[key], equal_nan=True), key
    assert a["summary"]["steps"] == 150
    assert a["command"] == b["command"]


def test_rollout_config_is_the_walk_that_walk_logs(run):
    out, _ = run
    logged = hexapod.read_log(out / "walk.mcap")
    walked = hexapod.rollout(config=f"duration = {DURATION}\n" + FAULT_TOML)
    data = every(logged["config"]["output"]["log_rate"])
    # The log records the end of each interval of `data` steps.
    rows = slice(data - 1, None, data)
    assert np.allclose(walked["time"][rows], logged["time"], rtol=0, atol=1e-12)
    for key in ["q", "dq", "torque", "normal_force", "base_position", "predicted_force"]:
        assert np.array_equal(
            walked[key][rows].astype(np.float32), logged[key], equal_nan=True
        ), key
    assert np.array_equal(walked["contact"][rows], logged["contact"])


def test_rollout_config_errors(tmp_path):
    with pytest.raises(ValueError, match="config .* takes the place of the other keywords"):
        hexapod.rollout(config="duration = 0.1\n", duration=0.1)
    with pytest.raises(ValueError, match="(?s)^config: .*unknown field `speed`"):
        hexapod.rollout(config="speed = 3\n")
    with pytest.raises(ValueError, match='^config: gait.gait = "gallop" is not one of'):
        hexapod.rollout(config='[gait]\ngait = "gallop"\n')
    # Once accepted, though no log could be written at that rate.
    with pytest.raises(ValueError, match=r"^config: output.log_rate = NaN Hz is not allowed"):
        hexapod.rollout(config="[output]\nlog_rate = nan\n")
    # A TOML error is one line, with its place.
    with pytest.raises(
        ValueError, match=r'^config: line 2, column 13: invalid type: string "a", expected f64$'
    ):
        hexapod.rollout(config='[sim]\ntime_step = "a"\n')
    with pytest.raises(ValueError, match="^config: .*missing.urdf"):
        hexapod.rollout(config=f'urdf = "{tmp_path / "missing.urdf"}"\n')
    urdf = tmp_path / "robot.urdf"
    urdf.write_text(hexapod.Robot().urdf)
    config = f'urdf = "{urdf}"\nduration = 0.01\nsettle_time = 0.0\n'
    with pytest.raises(ValueError, match="config sets urdf.*robot is given"):
        hexapod.rollout(hexapod.Robot(), config=config)
    assert hexapod.rollout(config=config)["q"].shape == (10, 18)
    with pytest.raises(TypeError):
        hexapod.rollout(config={"duration": 0.1})
