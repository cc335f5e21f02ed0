#!/usr/bin/env bash
# TKED's benchmark, newton (the default) and NLopt's L-BFGS side by side in one
# run: median wall time of N runs of
#   build/platoonlab run --algorithms TKED --mpr 0:1:0.1 --iterations 1000
#     [--set tked.algorithm=lbfgs]
# (11,000 iterations; target <= 8 s on 2 quiet cores for newton), the solver's
# figures from the summary (solves per second, evaluations per solve,
# fallbacks), and ns per solve by problem size from re-solving the problems of
# a smaller run with both solvers (build/tked_corpus profile; thread CPU time).
# Usage: bench/tked_bench.sh [RUNS] [run options...]
#   (env PLATOONLAB, TKED_CORPUS: the binaries; PROFILE_ITERATIONS: per MPR of
#   the profile, default 20; 0 skips it)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${PLATOONLAB:-build/platoonlab}
corpus_bin=${TKED_CORPUS:-build/tked_corpus}
runs=${1:-3}
shift || true
args=("$@")
[ "${#args[@]}" -gt 0 ] || args=(--algorithms TKED --mpr 0:1:0.1 --iterations 1000)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
declare -A medians
for algorithm in newton lbfgs; do
  times=()
  for i in $(seq "$runs"); do
    start=$(date +%s.%N)
    "$bin" run "${args[@]}" --set tked.algorithm="$algorithm" \
      --json "$tmp/$algorithm.json" > /dev/null 2> "$tmp/err"
    end=$(date +%s.%N)
    t=$(echo "$end - $start" | bc -l)
    times+=("$t")
    printf '%s run %d: %.2f s wall, load average %s\n' "$algorithm" "$i" "$t" \
      "$(cut -d' ' -f1-3 /proc/loadavg)"
  done
  medians[$algorithm]=$(printf '%s\n' "${times[@]}" | sort -g |
    awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}')
done
printf '\n%s run %s\n' "$bin" "${args[*]}"
python3 - "$tmp" "${medians[newton]}" "${medians[lbfgs]}" "$runs" <<'PY'
import json, sys
tmp, wall_n, wall_l, runs = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
print(f"{'solver':8} {'median wall':>12} {'solves':>10} {'solves/s':>10} "
      f"{'evals/solve':>12} {'fallbacks':>10} {'fallback %':>11}")
for name, wall in (("newton", wall_n), ("lbfgs", wall_l)):
    points = json.load(open(f"{tmp}/{name}.json"))["points"]
    solves = sum(p["solver_solves"] for p in points)
    evals = sum(p["solver_evaluations"] for p in points)
    fallbacks = sum(p["solver_fallbacks"] for p in points)
    print(f"{name:8} {wall:11.2f}s {solves:10d} {solves / wall:10.0f} "
          f"{evals / max(solves, 1):12.2f} {fallbacks:10d} "
          f"{100.0 * fallbacks / max(solves, 1):10.4f}%")
print(f"median of {runs} runs each; lbfgs / newton wall time: {wall_l / wall_n:.2f}x")
PY
profile=${PROFILE_ITERATIONS:-20}
if [ "$profile" -gt 0 ] && [ -x "$corpus_bin" ]; then
  printf '\nns per solve by problem size (%s profile 0.2,0.5,0.8,1.0 %s):\n' \
    "$corpus_bin" "$profile"
  "$corpus_bin" profile 0.2,0.5,0.8,1.0 "$profile"
fi
