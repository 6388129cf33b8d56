#!/usr/bin/env bash
# Pinocchio (C++, -O3 -march=native) on the work of `cargo bench -p hexapod-dyn --bench
# dynamics`: builds benches/pinocchio/dynamics.cpp against the headers of the `pin` wheel in
# .venv (with `cmeel-eigen` for Eigen's headers, which the wheel leaves out) and runs it on
# assets/phantomx.urdf. Needs the .venv of scripts/test.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
[ -x "$PY" ] || { echo "run scripts/test.sh first: it creates .venv" >&2; exit 2; }
"$PY" -m pip install --quiet --disable-pip-version-check "cmeel-eigen>=3.4.1"
PREFIX=$("$PY" -c 'import cmeel, sys; print(cmeel.__path__[0] + ".prefix")' 2>/dev/null ||
         "$PY" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"] + "/cmeel.prefix")')
mkdir -p target/pinocchio-bench
# Pinocchio's URDF parser builds both models (floating base, and fixed base for the one-leg
# case); text archives carry them to the C++ benchmark, compiled with its own flags.
"$PY" - <<'PY'
import pinocchio as pin
urdf = "assets/phantomx.urdf"
pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer()).saveToText("target/pinocchio-bench/floating.txt")
pin.buildModelFromUrdf(urdf).saveToText("target/pinocchio-bench/fixed.txt")
PY
g++ -O3 -march=native -DNDEBUG -std=c++17 -w \
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 \
    -I"$PREFIX/include" -I"$PREFIX/include/eigen3" \
    benches/pinocchio/dynamics.cpp -o target/pinocchio-bench/dynamics \
    -L"$PREFIX/lib" -Wl,-rpath,"$PREFIX/lib" -lboost_serialization
target/pinocchio-bench/dynamics target/pinocchio-bench/floating.txt target/pinocchio-bench/fixed.txt
