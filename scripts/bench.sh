#!/usr/bin/env bash
# Reproduces every number in BENCHMARKS.md in one sitting: the criterion benchmarks of the
# Rust crates, Pinocchio (C++) on the dynamics, and the Python scripts that time the bindings
# against numpy and Pinocchio and the QP solvers (quadprog, OSQP, proxsuite) on the same work,
# MuJoCo running the simulation's walk (the reference for crates/hexapod-sim), and many worlds at
# once against mujoco.rollout (scripts/bench_batch.py).
# Needs the .venv that scripts/test.sh creates; installs the reference solvers and MuJoCo into it.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
[ -x "$PY" ] || { echo "run scripts/test.sh first: it creates .venv" >&2; exit 2; }
"$PY" -m pip install --quiet --disable-pip-version-check \
    "osqp==1.1.3" "proxsuite==0.8.0" "quadprog==0.1.14" "scipy>=1.11"
# MuJoCo 4.0.1 (it pins mujoco-core 4.0.1), the newest that installed on 2026-12-13: mujoco
# 4.1.0 requires mujoco-core 4.1.0, which pip could not find.
"$PY" -m pip install --quiet --disable-pip-version-check "mujoco==4.0.1"

echo "## $(date -u +%Y-%m-%d) on $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores"
for bench in "hexapod-kin kinematics" "hexapod-kin gait" "hexapod-dyn dynamics" "hexapod-dyn distribution" "hexapod-sim simulation"; do
  set -- $bench
  echo "### criterion: $1 --bench $2 (ns per call, criterion's central estimate)"
  cargo bench -p "$1" --bench "$2" -- --output-format bencher 2>/dev/null | grep '^test' || true
done
echo "### size of the paper's walk log written by the simulation benchmark (bytes)"
stat -c %s "${TMPDIR:-/tmp}/hexapod-bench-walk.mcap"
# The distribution benchmark, run with this variable, writes its instances (the exact numbers
# it solves, with its answers) for the QP reference script instead of timing them.
HEXAPOD_QP_INSTANCES="$PWD/target/qp-instances.json" \
  cargo bench -p hexapod-dyn --bench distribution > /dev/null 2>&1
echo "### Clarabel's settings on the six-foot accelerating instance (warm solves)"
cargo run --release -q -p hexapod-dyn --example clarabel_settings
echo "### Pinocchio C++ on the dynamics"
bash scripts/bench_pinocchio.sh
echo "### Python: batch IK against numpy"
"$PY" scripts/bench_python_ik.py
echo "### Python: dynamics against Pinocchio's Python bindings"
"$PY" scripts/bench_python_dynamics.py
echo "### QP references on the distributor's instances"
env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE "$PY" scripts/bench_qp_reference.py \
    --instances target/qp-instances.json
echo "### MuJoCo reference for the simulation: the paper's walk, 10 s of 1 ms steps"
"$PY" scripts/bench_mujoco.py --json target/mujoco-reference.json
echo "### The walk's log: its overhead on both engines, its size and its own work"
bash scripts/bench_log.sh
echo "### Many worlds: hexapod.Batch against mujoco.rollout, and the vector env against SyncVectorEnv"
"$PY" -m pip install --quiet --disable-pip-version-check "gymnasium==1.4.0"
"$PY" scripts/bench_batch.py --json target/batch-reference.json
