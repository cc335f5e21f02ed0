#!/usr/bin/env bash
# The study server under polling: starts `platoonlab serve` on a free loopback
# port with a temporary database and one worker per core, submits a study big
# enough to keep every worker busy, polls it with 16 clients for 10 s
# (build/platoonlab_bench; kept-alive connections, or a connection per request
# with --new-connections), then runs the same amount of work with
# `platoonlab run` alone for comparison, and prints the server's throughput
# as a ratio of run --db's measured in the same run (at nice 0, and at the
# workers' nice 10).
#   bench/server_bench.sh [BUILD_DIR] [--clients N] [--seconds S] [--conditional]
#                         [--interval-ms MS] [--new-connections]
# SERVE_ARGS adds options to serve (e.g. SERVE_ARGS="--malloc-arenas 0").
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=lib.sh
source bench/lib.sh
build=build
if [ $# -gt 0 ] && [ "${1#--}" = "$1" ]; then build=$1; shift; fi
bin=$build/platoonlab
bench=$build/platoonlab_bench
[ -x "$bin" ] && [ -x "$bench" ] || { echo "server_bench: build first ($bin, $bench)" >&2; exit 2; }
workers=$(nproc)
tmp=$(mktemp -d)
pid=""
trap '[ -z "$pid" ] || kill "$pid" 2>/dev/null || true; rm -rf "$tmp"' EXIT

start_serve server --db "$tmp/bench.sqlite" --workers "$workers" --auth off --web web ${SERVE_ARGS:-}

echo "== platoonlab serve, $workers workers, polled (port $port)"
"$bench" --port "$port" "$@" | tee "$tmp/bench.out" || status=$?
echo "server VmHWM       $(awk '/VmHWM/ {printf "%.1f MiB", $2 / 1024}' "/proc/$pid/status") (peak resident set)"
kill -TERM "$pid"; wait "$pid" || true
served=$(sed -n 's/^study throughput *\([0-9]*\) iterations.*/\1/p' "$tmp/bench.out")

# The server's workers run at nice 10 (the request threads come first), so on a
# machine shared with other work the fair comparison is at the same nice value.
for n in 0 10; do
  echo "== platoonlab run alone at nice $n, $workers threads, records to SQLite like the server"
  rm -f "$tmp/run.sqlite"*
  nice -n "$n" "$bin" run --algorithms SD,DB,SMC --mpr 0:1:0.1 --iterations 3000 --seed 1 \
    --threads "$workers" --db "$tmp/run.sqlite" 2>&1 >/dev/null | grep 'iterations/s' |
    tee "$tmp/run$n.out"
done
for n in 0 10; do
  alone=$(sed -n 's/.*(\([0-9]*\) iterations\/s).*/\1/p' "$tmp/run$n.out")
  awk -v s="${served:-0}" -v a="${alone:-0}" -v n="$n" 'BEGIN {
    if (a > 0) printf "ratio              %.0f %% of run --db at nice %d (%d against %d iterations/s)\n", 100 * s / a, n, s, a
  }'
done
exit "${status:-0}"
