#!/usr/bin/env bash
# A crate's criterion benchmarks (by default the simulation's) of this tree against another
# revision's, in one
# sitting: both built in this checkout's target directory (the base in a temporary worktree,
# so only the workspace's crates are built twice), then run alternately, ROUNDS times each
# (default 2; the first side swapped each round),
# and each benchmark's median (the median over the rounds of criterion's medians) printed
# side by side with their ratio, and the ratio of the two sides' fastest rounds.
#
#   bash scripts/bench_against.sh BASE [ROUNDS] [FILTER]
#   PACKAGE=hexapod-kin BENCH=kinematics bash scripts/bench_against.sh BASE 3 '.*'
#
# BASE is a git revision (e.g. HEAD~3); ROUNDS defaults to 2; FILTER is criterion's regex,
# by default the native walk alone and with its cross-checks, and one standing step on each
# engine.
set -euo pipefail
cd "$(dirname "$0")/.."
package="${PACKAGE:-hexapod-sim}"
bench="${BENCH:-simulation}"
base="$1"
rounds="${2:-2}"
filter="${3:-^(paper_walk_10s/native_sim_alone|paper_walk_10s/native_with_cross_checks_and_feedforward|standing_step|native_standing_step)$}"
here="$(pwd)"
tree="$(mktemp -d)/base"
out="$(mktemp -d)"
git worktree add --detach "$tree" "$base" > /dev/null
trap 'git worktree remove --force "$tree"' EXIT

# Both sides' benchmark binaries, built once each and copied: the two checkouts' crates hash
# alike in one target directory, so each build replaces the other's binary.
build() { # DIR COPY
    local executable
    executable="$(cd "$1" && CARGO_TARGET_DIR="$here/target" cargo bench --locked -p "$package" \
        --bench "$bench" --no-run --message-format json 2> /dev/null \
        | python3 -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m.get("executable") and m["target"]["name"] == sys.argv[1]:
        print(m["executable"])' "$bench")"
    cp "$executable" "$2"
}
build "$tree" "$out/base-bench"
build "$here" "$out/new-bench"
# Alternately, the side that runs first swapped each round, so a drift of the machine's speed
# over the sitting favours neither.
for round in $(seq "$rounds"); do
    order="base new"
    [ $((round % 2)) -eq 0 ] && order="new base"
    for side in $order; do
        "$out/$side-bench" --bench "$filter" --noplot > "$out/$side-$round.txt" 2> /dev/null
    done
done

# Criterion prints `NAME  time: [low median high]`, the name on a line of its own when long.
python3 - "$out" "$rounds" <<'EOF'
import pathlib
import re
import statistics
import sys

out, rounds = pathlib.Path(sys.argv[1]), int(sys.argv[2])
units = {"ns": 1e-9, "µs": 1e-6, "us": 1e-6, "ms": 1e-3, "s": 1.0}
pattern = re.compile(r"^(\S+)\s+time:\s+\[\S+ \S+ (\S+) (\S+) \S+ \S+\]", re.M)


def medians(text):
    return {m.group(1): float(m.group(2)) * units[m.group(3)] for m in pattern.finditer(text)}


sides = {side: [medians((out / f"{side}-{r}.txt").read_text()) for r in range(1, rounds + 1)]
         for side in ("base", "new")}
print(f"{'benchmark':<58} {'base':>12} {'new':>12} {'new/base':>9} {'best new/best base':>19}")
for name in sides["base"][0]:
    base = statistics.median(m[name] for m in sides["base"])
    new = statistics.median(m[name] for m in sides["new"])
    best = min(m[name] for m in sides["new"]) / min(m[name] for m in sides["base"])
    print(f"{name:<58} {base * 1e6:>10.3f}us {new * 1e6:>10.3f}us {new / base:>9.3f} {best:>19.3f}")
EOF
