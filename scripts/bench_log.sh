#!/usr/bin/env bash
# What the walk's MCAP log costs: the paper's 10 s walk (cross-checks and feed-forward, as
# `walk` runs it) with and without its log, on both engines, run alternately ROUNDS times
# (default 5) so that the shared machine's drift falls on both alike. Prints criterion's
# median of each run, the median over the rounds, the log's overhead, the log's size and the
# log thread's own work (`walk_log/write_10s_walk`, when the checkout has it).
#
#     bash scripts/bench_log.sh [ROUNDS]
set -euo pipefail
cd "$(dirname "$0")/.."
ROUNDS=${1:-5}
CRITERION=${CARGO_TARGET_DIR:-target}/criterion
LOG="${TMPDIR:-/tmp}/hexapod-bench-walk.mcap"

bench() {  # runs the benchmarks whose ids match the regex $1, quietly
  cargo bench -q -p hexapod-sim --bench simulation -- "$1" > /dev/null 2>&1
}
median_ms() {  # criterion's median of the last run of benchmark $1, in ms ("n/a" if none ran)
  local file="$CRITERION/$1/new/estimates.json"
  if [ -f "$file" ]; then
    python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["median"]["point_estimate"] / 1e6)' "$file"
  else
    echo n/a
  fi
}

echo "## $(date -u '+%Y-%m-%d %H:%M') UTC, $(git rev-parse --short HEAD), on $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores"
cargo bench -q -p hexapod-sim --bench simulation --no-run 2> /dev/null
for engine in native rapier; do
  prefix=$([ "$engine" = native ] && echo native_ || true)
  plain=paper_walk_10s/${prefix}with_cross_checks_and_feedforward
  logged=paper_walk_10s/${prefix}with_cross_checks_feedforward_and_log
  rm -rf "$CRITERION/$plain" "$CRITERION/$logged"
  rows=()
  for round in $(seq "$ROUNDS"); do
    bench "^$plain\$"
    bench "^$logged\$"
    rows+=("$(median_ms "$plain") $(median_ms "$logged")")
    echo "$engine round $round: without log ${rows[-1]% *} ms, with log ${rows[-1]#* } ms"
  done
  printf '%s\n' "${rows[@]}" | python3 -c '
import statistics, sys
engine = sys.argv[1]
rows = [line.split() for line in sys.stdin]
if any("n/a" in row for row in rows):
    print(f"{engine}: this checkout has no such benchmark pair")
    sys.exit()
plain = statistics.median(float(a) for a, _ in rows)
logged = statistics.median(float(b) for _, b in rows)
ratio = statistics.median(float(b) / float(a) for a, b in rows)
print(f"{engine}: median without log {plain:.1f} ms, with log {logged:.1f} ms; "
      f"median ratio of the rounds {ratio:.3f} (overhead {100 * (ratio - 1):+.1f} %)")
' "$engine"
done
echo "log of the 10 s walk: $(stat -c %s "$LOG") bytes"
rm -rf "$CRITERION/walk_log/write_10s_walk"
bench '^walk_log/write_10s_walk$'
echo "the log thread's work for that walk (walk_log/write_10s_walk): $(median_ms walk_log/write_10s_walk) ms"
