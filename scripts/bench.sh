#!/usr/bin/env bash
# Reproduces every number in BENCHMARKS.md in one sitting: the criterion benchmarks of the
# Rust crates, then the Python scripts that time the bindings against numpy and Pinocchio on
# the same work. Needs the .venv that scripts/test.sh creates (hexapod, numpy, pin installed).
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x .venv/bin/python ] || { echo "run scripts/test.sh first: it creates .venv" >&2; exit 2; }

echo "## $(date -u +%Y-%m-%d) on $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores"
echo "### criterion (median-centred estimate, ns per call)"
cargo bench -p hexapod-kin --bench kinematics -- --output-format bencher 2>/dev/null | grep '^test'
cargo bench -p hexapod-dyn --bench dynamics -- --output-format bencher 2>/dev/null | grep '^test'
echo "### Python: batch IK against numpy"
.venv/bin/python scripts/bench_python_ik.py
if [ -f scripts/bench_python_dynamics.py ]; then
  echo "### Python: dynamics against Pinocchio"
  .venv/bin/python scripts/bench_python_dynamics.py
fi
