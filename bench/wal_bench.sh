#!/usr/bin/env bash
# The WAL under polling: a 10^6-iteration study (SD, DB, SMC x 11 MPRs x 30,303
# iterations = 999,999) on every core while 16 clients poll the study and its
# summary; prints the largest size the database's -wal file reached (sampled
# every 5 ms) and its size once the server has been idle for 2 s.
#   bench/wal_bench.sh [BUILD_DIR] [--seconds S] [--clients N]
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=lib.sh
source bench/lib.sh
build=build
if [ $# -gt 0 ] && [ "${1#--}" = "$1" ]; then build=$1; shift; fi
bin=$build/platoonlab
bench=$build/platoonlab_bench
[ -x "$bin" ] && [ -x "$bench" ] || { echo "wal_bench: build first ($bin, $bench)" >&2; exit 2; }
tmp=$(mktemp -d)
pid=""
trap '[ -z "$pid" ] || kill "$pid" 2>/dev/null || true; rm -rf "$tmp"' EXIT

start_serve server --db "$tmp/wal.sqlite" --workers "$(nproc)" --auth off --web web

study='{"name":"wal","algorithms":["SD","DB","SMC"],"mpr":{"from":0,"to":1,"step":0.1},"iterations":30303,"seed":1}'
"$bench" --port "$port" --clients 16 --seconds 60 --study "$study" --wal "$tmp/wal.sqlite-wal" "$@" || status=$?
sleep 2
echo "WAL after 2 s idle $(stat -c %s "$tmp/wal.sqlite-wal" 2>/dev/null || echo 0) bytes"
kill -TERM "$pid"; wait "$pid" || true
exit "${status:-0}"
