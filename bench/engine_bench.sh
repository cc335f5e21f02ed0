#!/usr/bin/env bash
# Where the time goes in the batched engine (README, "Benchmarks"): per
# algorithm (SD, DB, SMC at MPR 0.5, one thread) and per instruction-set path
# this CPU has (PLATOONLAB_SIMD), side by side in one run:
#   - instructions per vehicle-step under callgrind (a count: a loaded machine
#     does not move it), marginal: the count of
#       PLATOONLAB_SIMD=PATH build/platoonlab run --algorithms A --mpr 0.5
#           --iterations CG_N --threads 1 --json FILE
#     less that of CG_N / 10 iterations, over the difference in vehicle-steps
#     (so that start-up does not count)
#   - the wall-clock median of REPS runs of the same with N iterations, in ns
#     per vehicle-step (vehicle-steps: iterations x mean_steps_per_iteration x
#     cars of the summary);
#   - the scalar reference: the same commands on BEFORE (a build without the
#     engine, e.g. main's), when given;
#   - the limit probe of each path (build/step_probe_PATH: an SD step's
#     arithmetic for 16 lanes), counted and timed the same way, and the ratio
#     of the engine's SD figure to it.
# Usage: [BEFORE=BIN] [REPS=5] [CG_N=1000] bench/engine_bench.sh [N=20000]
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-20000}
reps=${REPS:-5}
cg_n=${CG_N:-1000}
bin=build/platoonlab
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# vehicle-steps of the summary in $1
vehicle_steps() {
  python3 - "$1" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
n = d["config"]["platoon.n_vehicles"]
print(sum(p["iterations"] * p["mean_steps_per_iteration"] * n for p in d["points"]))
PY
}
# median of the numbers on stdin
median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
# instructions of a command under callgrind
instructions() {
  # (valgrind hides AVX-512 from the CPU: that path has no count)
  if valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.out" "$@" > /dev/null 2> "$tmp/cg.err"; then
    sed -n 's/^summary: *//p' "$tmp/cg.out" | head -1
  fi
}
# wall seconds of a command
wall() {
  local t0 t1
  t0=$(date +%s.%N)
  "$@" > /dev/null 2>&1
  t1=$(date +%s.%N)
  echo "$t1 - $t0" | bc -l
}

paths=$(PLATOONLAB_SIMD=bogus "$bin" params 2>&1 | sed -n 's/.*this CPU has: \(.*\))/\1/p' | tr -d ',' || true)
printf '%-5s %-8s %16s %16s\n' alg path "instr/veh-step" "wall ns/veh-step"
row() {  # row ALG LABEL PATH BIN (PATH: PLATOONLAB_SIMD, empty for the CPU's best)
  local alg=$1 label=$2
  export PLATOONLAB_SIMD=$3
  shift 3
  local ir ir0 vs_cg vs0 per
  ir=$(instructions "$@" run --algorithms "$alg" --mpr 0.5 --iterations "$cg_n" --threads 1 --json "$tmp/c.json")
  vs_cg=$(vehicle_steps "$tmp/c.json")
  ir0=$(instructions "$@" run --algorithms "$alg" --mpr 0.5 --iterations "$((cg_n / 10))" --threads 1 --json "$tmp/c0.json")
  vs0=$(vehicle_steps "$tmp/c0.json")
  "$@" run --algorithms "$alg" --mpr 0.5 --iterations "$n" --threads 1 --json "$tmp/w.json" > /dev/null 2>&1
  local vs
  vs=$(vehicle_steps "$tmp/w.json")
  local med
  med=$(for r in $(seq "$reps"); do
    wall "$@" run --algorithms "$alg" --mpr 0.5 --iterations "$n" --threads 1 --json "$tmp/w.json"
  done | median)
  per=-
  [ -z "$ir" ] || [ -z "$ir0" ] || per=$(printf '%.1f' "$(echo "($ir - $ir0) / ($vs_cg - $vs0)" | bc -l)")
  printf '%-5s %-8s %16s %16.2f\n' "$alg" "$label" "$per" "$(echo "$med * 1000000000 / $vs" | bc -l)"
}
for alg in SD DB SMC; do
  for path in $paths; do
    row "$alg" "$path" "$path" "$bin"
  done
  if [ -n "${BEFORE:-}" ]; then row "$alg" scalar "" "$BEFORE"; fi
done
unset PLATOONLAB_SIMD
echo "limit probe (16 lanes of an 11-car SD step):"
for path in $paths; do
  [ -x "build/step_probe_$path" ] || continue
  steps=20000
  ir=$(instructions "build/step_probe_$path" 16 "$steps")
  ir0=$(instructions "build/step_probe_$path" 16 "$((steps / 10))")
  [ -z "$ir" ] || [ -z "$ir0" ] || ir=$(echo "($ir - $ir0) * 10 / 9" | bc -l)
  ns=$(for r in $(seq "$reps"); do "build/step_probe_$path" 16 2000000 | awk '{print $1}'; done | median)
  per=-
  [ -z "$ir" ] || per=$(printf '%.1f' "$(echo "$ir / ($steps * 16 * 11)" | bc -l)")
  printf 'probe %-8s %16s %16.2f\n' "$path" "$per" "$ns"
done
