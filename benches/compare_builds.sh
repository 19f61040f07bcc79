#!/usr/bin/env bash
# Compares the criterion benchmarks of an earlier commit with the working tree's, on this
# machine, in one run: both bench binaries are built first, then run alternately, so that a
# slow spell of the shared machine falls on both. Prints each benchmark's median per run.
#
#   benches/compare_builds.sh REV [ROUNDS] [CRITERION FILTER]
#
# e.g. `benches/compare_builds.sh HEAD~1 3 n-link` (docs/performance.md).
set -euo pipefail
rev=${1:?usage: benches/compare_builds.sh REV [ROUNDS] [FILTER]}
rounds=${2:-2}
filter=()
[ -n "${3:-}" ] && filter=("$3")
top=$(git rev-parse --show-toplevel)
work=$(mktemp -d)
trap 'git -C "$top" worktree remove --force "$work/old" >/dev/null 2>&1 || true; rm -rf "$work"' EXIT

# Each build's bench binary is the newest core-* executable cargo reports.
bench_binary() {
  (cd "$1" && CARGO_TARGET_DIR="$2" cargo bench --bench core --no-run --message-format=json 2>/dev/null) |
    python3 -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == "core" and m.get("executable"):
        print(m["executable"])' | tail -n 1
}

git -C "$top" worktree add --detach -q "$work/old" "$rev"
old=$(bench_binary "$work/old" "$work/target-old")
new=$(bench_binary "$top" "$top/target")
echo "old: $rev ($old)"
echo "new: working tree ($new)"
for round in $(seq "$rounds"); do
  for which in old new; do
    bin=${!which}
    echo "== round $round, $which"
    # criterion prints the benchmark's name on a line of its own (or before "time:" on the
    # same line when it is short), then "time: [low median high]"
    "$bin" --bench --warm-up-time 1 --measurement-time 3 "${filter[@]}" 2>/dev/null |
      awk '/^[^ ]/ && !/^Found / && !/time:/ {name=$0}
           /time:/ {if ($1 != "time:") {name=$0; sub(/ +time:.*/, "", name)}
                    sub(/.*time: +\[/, ""); split($0, f, " "); print "  " f[3] " " f[4] "  " name}'
  done
done
