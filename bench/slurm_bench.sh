#!/usr/bin/env bash
# The Slurm executor against the local one on this machine: starts a
# single-node Slurm cluster (tests/slurm/cluster.sh; needs root), then times a
# 10^5-iteration SD/DB/SMC study (3 algorithms x 11 MPRs x 3031 iterations)
# from POST to `successful` on `serve --executor local` and on
# `serve --executor slurm` (default task size), and the overhead per array task
# (a study of many one-iteration chunks, one chunk per task).
#   bench/slurm_bench.sh [BUILD_DIR] [--iterations N] [--tiny-tasks N]
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=lib.sh
source bench/lib.sh
build=build
if [ $# -gt 0 ] && [ "${1#--}" = "$1" ]; then build=$1; shift; fi
iterations=3031
tiny=40
while [ $# -gt 0 ]; do
  case "$1" in
    --iterations) iterations=$2; shift 2 ;;
    --tiny-tasks) tiny=$2; shift 2 ;;
    *) echo "slurm_bench: unknown option '$1'" >&2; exit 2 ;;
  esac
done
bin=$(realpath "$build/platoonlab")
[ "$(id -u)" = 0 ] || { echo "slurm_bench: needs root (it starts slurmd and munged)" >&2; exit 2; }
tmp=$(mktemp -d)
pid=""
source tests/slurm/cluster.sh
trap '[ -z "$pid" ] || kill "$pid" 2>/dev/null || true; cluster_stop "$tmp/cluster"; rm -rf "$tmp"' EXIT
cluster_start "$tmp/cluster"
cpus=$(nproc)

serve() {  # NAME ARGS...: starts a server, sets port and pid
  local name=$1
  shift
  start_serve "$name" --db "$tmp/$name.sqlite" --web none "$@"
}

timed_study() {  # BODY: seconds from POST to successful
  local t0 id status
  t0=$(date +%s.%N)
  id=$(curl -sf -X POST "http://127.0.0.1:$port/api/v1/studies" -H 'Content-Type: application/json' \
    -d "$1" | python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])')
  while :; do
    status=$(curl -sf "http://127.0.0.1:$port/api/v1/studies/$id" |
      python3 -c 'import json,sys; print(json.load(sys.stdin)["status"])')
    [ "$status" = successful ] && break
    [ "$status" = failed ] && { echo "slurm_bench: study failed" >&2; exit 1; }
    sleep 0.2
  done
  python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.1f}')" "$t0" "$(date +%s.%N)"
}

study="{\"algorithms\": [\"SD\", \"DB\", \"SMC\"], \"mpr\": {\"from\": 0, \"to\": 1, \"step\": 0.1}, \"iterations\": $iterations, \"seed\": 42}"
total=$((iterations * 33))

serve local --executor local --workers "$cpus"
local_s=$(timed_study "$study")
kill "$pid"; wait "$pid" 2>/dev/null || true; pid=""

serve slurm --executor slurm --spool "$tmp/spool" --slurm-max-running 8
slurm_s=$(timed_study "$study")
tasks=$(curl -sf "http://127.0.0.1:$port/metrics" | sed -n 's/^platoonlab_slurm_tasks_submitted_total //p')
kill "$pid"; wait "$pid" 2>/dev/null || true; pid=""

mprs=$(python3 -c "print(','.join(str(round(i / ($tiny - 1), 6)) for i in range($tiny)))")
serve tiny --executor slurm --spool "$tmp/spool-tiny" --slurm-chunks-per-task 1 --slurm-max-running "$cpus"
tiny_s=$(timed_study "{\"algorithms\": [\"SD\"], \"mpr\": [$mprs], \"iterations\": 1}")
kill "$pid"; wait "$pid" 2>/dev/null || true; pid=""

echo "== $total-iteration SD/DB/SMC study (11 MPRs x $iterations iterations), $cpus CPUs"
echo "local executor ($cpus workers):            ${local_s} s"
echo "slurm executor (single node, $tasks tasks):  ${slurm_s} s"
python3 - "$tiny_s" "$tiny" "$cpus" <<'PY'
import sys
wall, n, slots = float(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
print(f"== overhead per array task ({n} one-iteration tasks, {slots} at a time)")
print(f"wall time per task: {wall / n:.2f} s; one slot's time per task: {wall * slots / n:.2f} s")
PY
