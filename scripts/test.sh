#!/usr/bin/env bash
# Builds everything from nothing and runs every test: the Rust workspace (release profile,
# see README "Building") and the Python package, installed with pip (maturin backend) into a
# fresh virtual environment, under pytest; the fuzz harnesses for a bounded time; and the
# portable wheel (scripts/build_wheel.sh), installed and run in a venv of its own.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo test (release)"
cargo test --workspace --release --locked

echo "== fuzzing: each harness of fuzz/ for a few seconds (scripts/fuzz.sh)"
bash scripts/fuzz.sh 5

echo "== walk (the main job) on the built-in robot, into target/walk"
mkdir -p target/walk
cargo run --release --locked --bin walk -- --output target/walk/walk.mcap \
    --report target/walk/report --plots target/walk/plots > /dev/null

echo "== walk with its live view (the live feature), for tests/python/test_live.py"
cargo build --release --locked -p hexapod-sim --features live --bin walk

echo "== Python package into a fresh .venv (the project's own; rebuilt on every run)"
python3 -m venv --clear .venv
.venv/bin/python -m pip install --quiet --disable-pip-version-check "./crates/hexapod-py[test,ray]"

echo "== pytest"
# test_wheel.py runs below, on the wheel this run builds (not on one left by an earlier run).
.venv/bin/python -m pytest tests/python -q --ignore=tests/python/test_wheel.py

echo "== the portable wheel (scripts/build_wheel.sh: x86-64 and x86-64-v3 builds, abi3), tested in a fresh venv"
# maturin as pyproject.toml's build-system requires it, the version the script was checked with.
.venv/bin/python -m pip install --quiet --disable-pip-version-check "maturin==1.16.0"
bash scripts/build_wheel.sh --out target/wheels
wheel="$(ls -t target/wheels/hexapod-*-abi3-*.whl | head -n 1)"
HEXAPOD_WHEEL="$wheel" .venv/bin/python -m pytest -q tests/python/test_wheel.py
