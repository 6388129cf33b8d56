"""Checks that a change leaves the default walk's outputs as they were, on both engines.

Builds `walk` at BASE (a git revision, in a temporary worktree built in this checkout's
target directory, so only the workspace's own crates are rebuilt) and in this work tree,
runs both on the default experiment with `--engine rapier` and `--engine native`, and
compares what they write:

- the MCAP logs record by record (header, schemas, channels, every message's topic, times and
  bytes, attachments, metadata), the wall-clock fields of the `summary` metadata aside;
- `report.json` (without `wall_time` and `real_time_factor`) and `report.md` (without its
  wall-time line);
- every figure's PNG, byte for byte.

    .venv/bin/python scripts/compare_walks.py BASE      # e.g. HEAD~3; exit 1 on a difference

Needs the `mcap` package (the Python package's test extra installs it).
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from mcap.reader import make_reader

ROOT = Path(__file__).resolve().parent.parent
WALL_CLOCK = ("wall_time", "real_time_factor")


def build_walk(tree: Path, keep: Path) -> Path:
    """Builds the release `walk` of the checkout at `tree` in this checkout's target dir (the
    dependencies' builds shared) and copies it to `keep`, before the other side's build
    replaces it there."""
    target = ROOT / "target"
    subprocess.run(
        ["cargo", "build", "--release", "--locked", "-p", "hexapod-sim", "--bin", "walk",
         "--target-dir", str(target)],
        cwd=tree, check=True,
    )
    shutil.copy2(target / "release" / "walk", keep)
    return keep


def run_walk(walk: Path, engine: str, work: Path, out: Path) -> Path:
    """Runs the default walk on `engine` in `work` (the same folder for both sides, since the
    log's config names its output paths) and moves what it wrote to `out`."""
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    subprocess.run(
        [str(walk), "--engine", engine, "--output", str(work / "walk.mcap"),
         "--report", str(work / "report"), "--plots", str(work / "plots")],
        check=True, stdout=subprocess.DEVNULL,
    )
    out.parent.mkdir(parents=True, exist_ok=True)
    shutil.move(work, out)
    return out


def without_wall_clock(value: dict) -> dict:
    """`value` (a report, or a log's summary metadata) without its wall-clock fields."""
    return {k: v for k, v in value.items() if k not in WALL_CLOCK}


def log_records(path: Path) -> list:
    """Every record of the log at `path` that a change could alter, in file order."""
    records = []
    with path.open("rb") as f:
        reader = make_reader(f)
        header = reader.get_header()
        records.append(("header", header.profile, header.library))
        summary = reader.get_summary()
        for schema in sorted(summary.schemas.values(), key=lambda s: s.id):
            records.append(("schema", schema.id, schema.name, schema.encoding, schema.data))
        for channel in sorted(summary.channels.values(), key=lambda c: c.id):
            records.append(("channel", channel.id, channel.topic, channel.schema_id,
                            channel.message_encoding, sorted(channel.metadata.items())))
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            records.append(("message", channel.topic, message.sequence, message.log_time,
                            message.publish_time, message.data))
        for attachment in reader.iter_attachments():
            records.append(("attachment", attachment.name, attachment.media_type,
                            attachment.log_time, attachment.data))
        for metadata in reader.iter_metadata():
            value = json.loads(metadata.metadata["json"])
            if metadata.name == "summary" and isinstance(value, dict):
                value = without_wall_clock(value)
            records.append(("metadata", metadata.name, value))
    return records


def differences(base: Path, new: Path) -> list[str]:
    """What differs between the outputs in `base` and `new` (empty when none does)."""
    found = []
    a, b = log_records(base / "walk.mcap"), log_records(new / "walk.mcap")
    if len(a) != len(b):
        found.append(f"walk.mcap: {len(a)} records against {len(b)}")
    for i, (x, y) in enumerate(zip(a, b)):
        if x != y:
            found.append(f"walk.mcap: record {i} ({x[0]} {x[1]!r}) differs")
            break
    reports = [json.loads((d / "report" / "report.json").read_text()) for d in (base, new)]
    if without_wall_clock(reports[0]) != without_wall_clock(reports[1]):
        found.append("report.json differs")
    markdown = [
        [line for line in (d / "report" / "report.md").read_text().splitlines()
         if "Wall time" not in line]
        for d in (base, new)
    ]
    if markdown[0] != markdown[1]:
        found.append("report.md differs")
    figures = sorted(p.name for p in (base / "plots").iterdir())
    if figures != sorted(p.name for p in (new / "plots").iterdir()):
        found.append("the figures' names differ")
    for name in figures:
        if (base / "plots" / name).read_bytes() != (new / "plots" / name).read_bytes():
            found.append(f"plots/{name} differs")
    return found


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("base", help="the git revision to compare with (e.g. HEAD~1)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        tree = tmp / "base"
        subprocess.run(["git", "worktree", "add", "--detach", str(tree), args.base],
                       cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
        try:
            walks = {"base": build_walk(tree, tmp / "walk-base"),
                     "new": build_walk(ROOT, tmp / "walk-new")}
            failed = False
            for engine in ("rapier", "native"):
                outs = {side: run_walk(walk, engine, tmp / "run", tmp / side / engine)
                        for side, walk in walks.items()}
                found = differences(outs["base"], outs["new"])
                print(f"{engine}: " + ("identical" if not found else "; ".join(found)))
                failed |= bool(found)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=ROOT,
                           check=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
