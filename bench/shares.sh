#!/usr/bin/env bash
# Where the fast workload's time goes, measured side by side in one run:
#   engine   `platoonlab run` without --db (simulation and its in-memory summary)
#   writer   `run --db` minus `run` (every record into SQLite)
#   summary  a server's cold summary of the stored study (GET .../summary on a
#            fresh `platoonlab serve`, which reads every record back)
# medians of RUNS interleaved runs of each (default 5), as shares of
# engine + writer + summary. Then the per-thread ratio against the GNU Octave
# peer (../shared/peers/octave, when `octave` is installed): Octave's
# per_iter_s against `run --threads 1`'s wall time per iteration, on the same
# (algorithm, MPR), both without start-up.
#   bench/shares.sh [BUILD_DIR] [RUNS]      (PEERS=DIR: the peers, ../shared/peers)
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=lib.sh
source bench/lib.sh
build=build
if [ $# -gt 0 ] && [ -d "$1" ]; then build=$1; shift; fi
runs=${1:-5}
bin=$build/platoonlab
[ -x "$bin" ] || { echo "shares: build first ($bin)" >&2; exit 2; }
args=(--algorithms DB,SD,SMC --mpr 0:1:0.1 --iterations 1000)
tmp=$(mktemp -d)
pid=""
trap '[ -z "$pid" ] || kill "$pid" 2>/dev/null || true; rm -rf "$tmp"' EXIT
median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
wall() {  # wall seconds of "$@"
  local s e
  s=$(date +%s.%N)
  "$@" >/dev/null 2>"$tmp/err"
  e=$(date +%s.%N)
  echo "$e - $s" | bc -l
}
: >"$tmp/engine"
: >"$tmp/db"
for _ in $(seq "$runs"); do
  wall "$bin" run "${args[@]}" >>"$tmp/engine"
  rm -f "$tmp"/s.sqlite*
  wall "$bin" run "${args[@]}" --db "$tmp/s.sqlite" >>"$tmp/db"
done
engine=$(median <"$tmp/engine")
db=$(median <"$tmp/db")
: >"$tmp/summary"
for _ in $(seq "$runs"); do
  start_serve server --db "$tmp/s.sqlite" --workers 1 --auth off --web web
  curl -sf -o /dev/null -w '%{time_total}\n' \
    "http://127.0.0.1:$port/api/v1/studies/1/summary" >>"$tmp/summary"
  kill -TERM "$pid"; wait "$pid" || true; pid=""
done
summary=$(median <"$tmp/summary")
awk -v e="$engine" -v d="$db" -v s="$summary" -v n="$runs" -v a="${args[*]}" 'BEGIN {
  w = d - e; if (w < 0) w = 0; t = e + w + s
  printf "fast workload (%s), medians of %d runs side by side:\n", a, n
  printf "  run            %.3f s\n  run --db       %.3f s\n  cold summary   %.3f s\n", e, d, s
  printf "shares           engine %.0f %%, writer %.0f %%, summary %.0f %% (of %.3f s)\n",
         100 * e / t, 100 * w / t, 100 * s / t, t
}'

algo=SD mpr=0.5 iters=1000
peer=${PEERS:-../shared/peers}/octave/run_mc.m
if ! command -v octave >/dev/null; then
  echo "octave peer      not run: octave is not installed (apt-get install -y --no-install-recommends octave)"
elif [ ! -f "$peer" ]; then
  echo "octave peer      not run: no $peer (PEERS=DIR names the peers' folder)"
else
  : >"$tmp/ours"
  : >"$tmp/theirs"
  for _ in $(seq "$runs"); do
    "$bin" run --algorithms "$algo" --mpr "$mpr" --iterations "$iters" --threads 1 \
      2>&1 >/dev/null | sed -n 's/.* iterations in \([0-9.]*\) s.*/\1/p' >>"$tmp/ours"
    octave --no-gui --no-history -q "$peer" "$iters" "$mpr" "$algo" 1 |
      sed -n 's/.*"per_iter_s":\([0-9.e+-]*\).*/\1/p' >>"$tmp/theirs"
  done
  ours=$(median <"$tmp/ours")
  theirs=$(median <"$tmp/theirs")
  awk -v o="$ours" -v t="$theirs" -v n="$iters" -v a="$algo" -v m="$mpr" 'BEGIN {
    printf "octave peer      %s at MPR %s, %d iterations, one thread, medians of '"$runs"':\n", a, m, n
    printf "  platoonlab     %.1f us per iteration\n  octave         %.1f us per iteration\n", 1e6 * o / n, 1e6 * t
    printf "  ratio          %.1fx (octave / platoonlab, per thread)\n", t * n / o
  }'
fi
