#!/usr/bin/env bash
# TKED's benchmark: median wall time of N runs of
#   build/platoonlab run --algorithms TKED --mpr 0:1:0.1 --iterations 1000
# (11,000 iterations; target <= 60 s on 2 cores), plus the solver's figures from
# the summary: solves per second, mean evaluations per solve, fallback rate.
# Usage: bench/tked_bench.sh [RUNS] [run options...]   (env PLATOONLAB: the binary)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${PLATOONLAB:-build/platoonlab}
runs=${1:-3}
shift || true
args=("$@")
[ "${#args[@]}" -gt 0 ] || args=(--algorithms TKED --mpr 0:1:0.1 --iterations 1000)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
times=()
for i in $(seq "$runs"); do
  start=$(date +%s.%N)
  "$bin" run "${args[@]}" --json "$tmp/summary.json" > /dev/null 2> "$tmp/err"
  end=$(date +%s.%N)
  t=$(echo "$end - $start" | bc -l)
  times+=("$t")
  printf 'run %d: %.2f s wall, load average %s\n' "$i" "$t" "$(cut -d' ' -f1-3 /proc/loadavg)"
done
median=$(printf '%s\n' "${times[@]}" | sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}')
printf 'median of %d runs: %.2f s wall  (%s run %s)\n' "$runs" "$median" "$bin" "${args[*]}"
python3 - "$tmp/summary.json" "$median" <<'EOF'
import json, sys
points = json.load(open(sys.argv[1]))["points"]
solves = sum(p["solver_solves"] for p in points)
evals = sum(p["solver_evaluations"] for p in points)
fallbacks = sum(p["solver_fallbacks"] for p in points)
wall = float(sys.argv[2])
if solves:
    print(f"solves {solves}, {solves / wall:.0f} solves/s (wall), "
          f"{evals / solves:.2f} evaluations per solve, "
          f"fallbacks {fallbacks} ({100.0 * fallbacks / solves:.4f} % of solves)")
EOF
