#!/usr/bin/env bash
# The server's peak memory over a big study: starts `platoonlab serve` (one
# worker per core, temporary database), submits SD, DB and SMC x 11 MPRs with
# ITERATIONS in all (default 1,000,000), polls its state and both summaries
# (summary/1 and ?schema=2) every 100 ms until it is done, then prints the
# server's peak resident set (VmHWM from /proc) against the 128 MiB target.
#   bench/rss_bench.sh [BUILD_DIR] [ITERATIONS]
# SERVE_ARGS adds options to serve (e.g. SERVE_ARGS="--malloc-arenas 0" for
# glibc's own arena count); SUMMARY=0 polls the state only.
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=lib.sh
source bench/lib.sh
build=build
if [ $# -gt 0 ] && [ -d "$1" ]; then build=$1; shift; fi
total=${1:-1000000}
bin=$build/platoonlab
[ -x "$bin" ] || { echo "rss_bench: build first ($bin)" >&2; exit 2; }
per_point=$(( (total + 32) / 33 ))
tmp=$(mktemp -d)
pid=""
trap '[ -z "$pid" ] || kill "$pid" 2>/dev/null || true; rm -rf "$tmp"' EXIT
start_serve server --db "$tmp/rss.sqlite" --workers "$(nproc)" --auth off --web web \
  --max-study-iterations 100000000 --max-study-cost 1e12 ${SERVE_ARGS:-}
base=http://127.0.0.1:$port/api/v1/studies
id=$(curl -sf -H 'Content-Type: application/json' -d \
  "{\"name\":\"rss\",\"algorithms\":[\"SD\",\"DB\",\"SMC\"],\"mpr\":{\"from\":0,\"to\":1,\"step\":0.1},\"iterations\":$per_point,\"seed\":1}" \
  "$base" | jq -r .id)
start=$(date +%s.%N)
status=running
while [ "$status" = running ] || [ "$status" = accepted ]; do
  status=$(curl -sf "$base/$id" | jq -r .status)
  [ "${SUMMARY:-1}" = 0 ] || curl -s -o /dev/null "$base/$id/summary" || true
  [ "${SUMMARY:-1}" = 0 ] || curl -s -o /dev/null "$base/$id/summary?schema=2" || true
  sleep 0.1
done
end=$(date +%s.%N)
done_n=$(curl -sf "$base/$id" | jq -r .iterations_done)
hwm=$(awk '/VmHWM/ {print $2}' "/proc/$pid/status")
rss=$(awk '/VmRSS/ {print $2}' "/proc/$pid/status")
printf 'study              %s, %s iterations (33 points x %d) in %.0f s, polled every 100 ms\n' \
  "$status" "$done_n" "$per_point" "$(echo "$end - $start" | bc -l)"
printf 'server VmHWM       %.1f MiB peak (VmRSS now %.1f MiB); target < 128 MiB\n' \
  "$(echo "$hwm / 1024" | bc -l)" "$(echo "$rss / 1024" | bc -l)"
[ "$status" = successful ] && [ "$hwm" -lt $((128 * 1024)) ]
