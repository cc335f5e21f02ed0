#!/usr/bin/env bash
# Where the time goes (README, "Benchmarks"): ns per vehicle-step on one
# thread for each batched algorithm on each instruction-set path this CPU has
# (PLATOONLAB_SIMD), from the user CPU time of
#   PLATOONLAB_SIMD=PATH build/platoonlab run --algorithms A --mpr 0.5
#       --iterations N --threads 1 --json FILE
# divided by the vehicle-steps the summary reports (iterations x
# mean_steps_per_iteration x cars); then the limit probe of each path
# (build/step_probe_PATH: an SD step's arithmetic for 16 lanes), the writer's
# share of the fast workload (user CPU with and without --db), and the GNU
# Octave peer (../shared/peers/octave/) when `octave` is installed.
# CPU time, not wall time, so that a busy machine moves the figures less.
# The scalar reference is the same command on a build from before the engine
# (BEFORE=path/to/platoonlab adds its rows).
# Usage: [BEFORE=BIN] bench/engine_bench.sh [ITERATIONS=10000]
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-10000}
bin=build/platoonlab
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# user CPU seconds of a command (its output to $tmp/out, stderr to $tmp/err)
cpu() {
  /usr/bin/time -f '%U' -o "$tmp/time" "$@" > "$tmp/out" 2> "$tmp/err"
  cat "$tmp/time"
}

# vehicle-steps of the summary in $tmp/s.json
vehicle_steps() {
  python3 - "$tmp/s.json" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
n = d["config"]["platoon.n_vehicles"]
print(sum(p["iterations"] * p["mean_steps_per_iteration"] * n for p in d["points"]))
EOF
}

paths=$(PLATOONLAB_SIMD=bogus "$bin" params 2>&1 | sed -n 's/.*this CPU has: \(.*\))/\1/p' | tr -d ',' || true)
printf '%-6s %-8s %12s %14s\n' alg path "cpu s" "ns/veh-step"
for alg in SD DB SMC; do
  for path in $paths; do
    t=$(PLATOONLAB_SIMD=$path cpu "$bin" run --algorithms "$alg" --mpr 0.5 \
        --iterations "$n" --threads 1 --json "$tmp/s.json")
    vs=$(vehicle_steps)
    printf '%-6s %-8s %12s %14.2f\n' "$alg" "$path" "$t" "$(echo "$t * 1000000000 / $vs" | bc -l)"
  done
  if [ -n "${BEFORE:-}" ]; then
    t=$(cpu "$BEFORE" run --algorithms "$alg" --mpr 0.5 --iterations "$n" \
        --threads 1 --json "$tmp/s.json")
    vs=$(vehicle_steps)
    printf '%-6s %-8s %12s %14.2f\n' "$alg" before "$t" "$(echo "$t * 1000000000 / $vs" | bc -l)"
  fi
done
for path in $paths; do
  [ -x "build/step_probe_$path" ] || continue
  printf 'limit probe %-8s %s\n' "$path" "$("build/step_probe_$path" 16 1000000)"
done
t_db=$(cpu "$bin" run --algorithms DB,SD,SMC --mpr 0:1:0.1 --iterations 1000 --threads 1 --db "$tmp/w.sqlite")
t_no=$(cpu "$bin" run --algorithms DB,SD,SMC --mpr 0:1:0.1 --iterations 1000 --threads 1)
printf 'fast workload, one thread: %s s CPU with --db, %s s without (writer %.0f %%)\n' \
  "$t_db" "$t_no" "$(echo "($t_db - $t_no) * 100 / $t_db" | bc -l)"
if command -v octave > /dev/null && [ -d ../shared/peers/octave ]; then
  echo "octave peer: see ../shared/peers/octave/README (run there)"
else
  echo "octave peer: octave is not installed (no ratio)"
fi
