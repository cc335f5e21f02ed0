#!/usr/bin/env bash
# The front door's figures:
#  1. /trajectory of one TKED iteration (the dashboard's largest answer, ~1 MB
#     of JSON): median time of N requests plain, with "Accept-Encoding: gzip"
#     and with a browser's "gzip, deflate, br" (target: under 200 ms locally);
#  2. slow clients: p50/p99 of 50 probes from 127.0.0.2 while 200 connections
#     from 127.0.0.1 trickle header bytes, straight to `platoonlab serve` and
#     through nginx with deploy/nginx/platoonlab.conf (the server tests'
#     SlowClients cases, which print these figures).
#   bench/front_bench.sh [BUILD_DIR] [--requests N] [--no-slow-clients]
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=lib.sh
source bench/lib.sh
build=build
if [ $# -gt 0 ] && [ "${1#--}" = "$1" ]; then build=$1; shift; fi
requests=7
slow=1
while [ $# -gt 0 ]; do
  case "$1" in
    --requests) requests=$2; shift 2 ;;
    --no-slow-clients) slow=0; shift ;;
    *) echo "front_bench: unknown option '$1'" >&2; exit 2 ;;
  esac
done
bin=$build/platoonlab
[ -x "$bin" ] || { echo "front_bench: build first ($bin)" >&2; exit 2; }
command -v curl >/dev/null || { echo "front_bench: needs curl" >&2; exit 2; }
tmp=$(mktemp -d)
pid=""
trap '[ -z "$pid" ] || kill "$pid" 2>/dev/null || true; rm -rf "$tmp"' EXIT

start_serve server --db "$tmp/bench.sqlite" --workers 2 --auth off --web web
base=http://127.0.0.1:$port/api/v1
id=$(curl -s -X POST "$base/studies" -H 'Content-Type: application/json' \
  -d '{"algorithms": ["TKED"], "mpr": [0.5], "iterations": 2, "seed": 7}' |
  python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])')
for _ in $(seq 600); do
  status=$(curl -s "$base/studies/$id" | python3 -c 'import json,sys; print(json.load(sys.stdin)["status"])')
  [ "$status" = successful ] && break
  sleep 0.1
done
[ "$status" = successful ] || { echo "front_bench: the study is $status" >&2; exit 1; }
url="$base/studies/$id/trajectory?algorithm=TKED&mpr=0.5&iteration=1"

# Median seconds and the bytes of N requests with the given Accept-Encoding.
measure() {
  local label=$1 ae=$2 t size
  local times=()
  for _ in $(seq "$requests"); do
    if [ -n "$ae" ]; then
      read -r t size < <(curl -s -o /dev/null -H "Accept-Encoding: $ae" -w '%{time_total} %{size_download}\n' "$url")
    else
      read -r t size < <(curl -s -o /dev/null -w '%{time_total} %{size_download}\n' "$url")
    fi
    times+=("$t")
  done
  local median
  median=$(printf '%s\n' "${times[@]}" | sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}')
  printf '/trajectory %-28s median %6.1f ms over %d requests, %8d bytes\n' \
    "$label" "$(echo "$median * 1000" | bc -l)" "$requests" "$size"
}
echo "== one TKED iteration's /trajectory (study $id, port $port)"
measure "plain" ""
measure "gzip" "gzip"
measure "gzip, deflate, br (browser)" "gzip, deflate, br"
kill -TERM "$pid"; wait "$pid" || true; pid=""

if [ "$slow" = 1 ]; then
  tests=$build/server_tests
  [ -x "$tests" ] || { echo "front_bench: build $tests for the slow-client figures" >&2; exit 2; }
  echo "== slow clients (200 trickling connections, 50 probes from another address)"
  "$tests" --gtest_filter='FrontDoorTest.SlowClients*:ProxyTest.SlowClients*' 2>&1 |
    grep -E '^\[ slow clients \]|FAILED|PASSED' || true
fi
