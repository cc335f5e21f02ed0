#!/usr/bin/env bash
# Median wall time of N runs of `build/platoonlab run ...`, each writing every
# record to a fresh SQLite file.
# Usage: bench/cli_bench.sh [RUNS] [run options...]
#   default: 5 runs of the paper's fast workload,
#   --algorithms DB,SD,SMC --mpr 0:1:0.1 --iterations 1000 (33,000 iterations)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-5}
shift || true
args=("$@")
[ "${#args[@]}" -gt 0 ] || args=(--algorithms DB,SD,SMC --mpr 0:1:0.1 --iterations 1000)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
times=()
for i in $(seq "$runs"); do
  rm -f "$tmp"/bench.sqlite*
  start=$(date +%s.%N)
  build/platoonlab run "${args[@]}" --db "$tmp/bench.sqlite" > /dev/null 2> "$tmp/err"
  end=$(date +%s.%N)
  t=$(echo "$end - $start" | bc -l)
  times+=("$t")
  printf 'run %d: %.3f s  (%s)\n' "$i" "$t" "$(grep "iterations in" "$tmp/err")"
done
median=$(printf '%s\n' "${times[@]}" | sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}')
printf 'median of %d runs: %.3f s wall  (build/platoonlab run %s --db FILE)\n' "$runs" "$median" "${args[*]}"
