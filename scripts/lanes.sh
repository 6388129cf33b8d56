#!/usr/bin/env bash
# Lints and tests the SIMD lane code for both x86-64 levels, whatever this machine has.
#
# The workspace builds with `-C target-cpu=native` (.cargo/config.toml), so the lanes of
# hexapod-kin and hexapod-dyn are `f64x8` on an AVX-512 machine and `f64x4` on an AVX2-only
# one: a plain build lints and tests only the path of the CPU it runs on. Here each level is
# built explicitly (RUSTFLAGS overrides the config's flags), in a target directory of its own
# so that neither evicts the other's or the main build's artifacts:
#
#   bash scripts/lanes.sh          # clippy -D warnings and the tests, x86-64-v3 and x86-64-v4
#
# A level's tests run where this CPU has its instructions (AVX2 and FMA for v3, AVX-512 F, BW,
# CD, DQ and VL for v4); elsewhere they are compiled and not run, and the script says so.
set -euo pipefail
cd "$(dirname "$0")/.."

has_flags() {
    local flag
    for flag in "$@"; do
        grep -qw "$flag" /proc/cpuinfo || return 1
    done
}

for level in v3 v4; do
    case "$level" in
        v3) needs=(avx2 fma bmi2) ;;
        v4) needs=(avx512f avx512bw avx512cd avx512dq avx512vl) ;;
    esac
    export RUSTFLAGS="-C target-cpu=x86-64-$level"
    dir="target/lanes-$level"
    echo "== lanes: clippy of hexapod-kin and hexapod-dyn for x86-64-$level"
    cargo clippy -p hexapod-kin -p hexapod-dyn --all-targets --release --locked \
        --target-dir "$dir" -- -D warnings
    if has_flags "${needs[@]}"; then
        echo "== lanes: tests of hexapod-kin and hexapod-dyn for x86-64-$level"
        cargo test -p hexapod-kin -p hexapod-dyn --release --locked --target-dir "$dir"
    else
        echo "== lanes: this CPU lacks x86-64-$level (${needs[*]}): its tests are built, not run"
        cargo test -p hexapod-kin -p hexapod-dyn --release --locked --target-dir "$dir" --no-run
    fi
done
