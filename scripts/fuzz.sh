#!/usr/bin/env bash
# Fuzzes what reads user input (fuzz/: the URDF loader, the walk's TOML config, the MCAP log
# reader, the simulation state's bytes) with cargo fuzz (libFuzzer, AddressSanitizer) on the
# nightly toolchain, starting from the seed corpus in fuzz/corpus/<target>.
#
#   bash scripts/fuzz.sh [SECONDS]    # each target for SECONDS (default 5; the test command's)
#
# New inputs go to target/fuzz-corpus/<target>, not the repository's seeds. A crash, a
# panic, a leak or an allocation over 2 GB fails the run and leaves its input in
# fuzz/artifacts/<target>/; `cargo +nightly fuzz run <target> <that file>` replays it.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-5}"

if ! rustup toolchain list | grep -q '^nightly'; then
    echo "scripts/fuzz.sh: cargo fuzz needs the nightly toolchain (rustup toolchain list)" >&2
    exit 1
fi
if ! cargo fuzz --version > /dev/null 2>&1; then
    echo "== cargo install cargo-fuzz"
    cargo install cargo-fuzz --version 0.13.2 --locked
fi

echo "== cargo fuzz build"
(cd fuzz && cargo +nightly fuzz build)
for target in urdf config log state; do
    echo "== cargo fuzz run $target for ${seconds} s"
    corpus="target/fuzz-corpus/$target"
    log="target/fuzz-corpus/$target.log"
    mkdir -p "$corpus"
    if ! (cd fuzz && cargo +nightly fuzz run "$target" "../$corpus" "corpus/$target" -- \
        -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=2048 \
        -print_final_stats=1) > "$log" 2>&1; then
        tail -n 60 "$log" >&2
        echo "scripts/fuzz.sh: $target failed (log: $log)" >&2
        exit 1
    fi
    grep -E "^(Done|stat::number_of_executed_units|stat::peak_rss_mb)" "$log"
done
