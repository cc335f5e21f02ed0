#!/usr/bin/env bash
# The Slurm executor against a real single-node Slurm cluster that this script
# starts (munged, slurmctld, slurmd as processes; tests/slurm/cluster.sh) and
# stops: studies identical to `platoonlab run` for several task splits, cancel,
# a killed array task, a killed server, two owners at once; and a hostile
# spool: a FIFO and poisoned result files planted at result paths, a result
# path that never takes a file (the study fails, its jobs are scancel'ed), a
# spool whose file system stops answering (tests/slurm/stall_fs.py).
#   tests/slurm/slurm_test.sh build/platoonlab build/spool_poison
set -uo pipefail
BIN=$(realpath "$1")
POISON=$(realpath "${2:-$(dirname "$BIN")/spool_poison}")
HERE=$(cd "$(dirname "$0")" && pwd)
if [[ $(id -u) -ne 0 ]]; then
  echo "SKIPPED: the Slurm tests start slurmd and munged, which need root (CI runs as root)"
  exit 77
fi
T=$(mktemp -d /tmp/platoonlab-slurm.XXXXXX)
# shellcheck source=cluster.sh
source "$HERE/cluster.sh"
PIDS=()
STALL_PID=""
STALL_DIR=""
cleanup() {
  for p in "${PIDS[@]}"; do kill -9 "$p" 2>/dev/null; done
  if [[ -n $STALL_PID ]]; then
    kill "$STALL_PID" 2>/dev/null
    wait "$STALL_PID" 2>/dev/null
    umount -l "$STALL_DIR" 2>/dev/null
  fi
  cluster_stop "$T/cluster"
  rm -rf "$T"
}
trap cleanup EXIT
if ! cluster_start "$T/cluster"; then
  tail -n 20 "$T"/cluster/*.log "$T"/cluster/munge/*.log
  exit 1
fi
echo "slurm up: $(sinfo -h -o '%N %c CPUs %T')"

fails=0
check() {
  local what=$1
  shift
  if "$@"; then echo "ok - $what"; else echo "FAIL - $what"; fails=$((fails + 1)); fi
}

# start NAME DB SPOOL [serve options]: starts a server, sets PORT_NAME.
start() {
  local name=$1 db=$2 spool=$3
  shift 3
  # Emptied here, not by the redirection below: that one runs in the background
  # child, and the loop could read a killed server's port before it.
  : > "$T/$name.out"
  "$BIN" serve --listen 127.0.0.1:0 --db "$db" --executor slurm --spool "$spool" \
    --web none "$@" > "$T/$name.out" 2>> "$T/$name.err" &
  local pid=$!
  PIDS+=("$pid")
  eval "PID_$name=$pid"
  local port=""
  for _ in $(seq 1 100); do
    port=$(sed -n 's/.*dashboard at http:\/\/127.0.0.1:\([0-9]*\)\/.*/\1/p' "$T/$name.out")
    [[ -n $port ]] && break
    sleep 0.1
  done
  eval "PORT_$name=$port"
}

# post PORT BODY [TOKEN] -> study id
post() {
  local auth=()
  [[ -n ${3:-} ]] && auth=(-H "Authorization: Bearer $3")
  curl -sf -X POST "http://127.0.0.1:$1/api/v1/studies" -H 'Content-Type: application/json' \
    "${auth[@]}" -d "$2" | python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])'
}

# field PORT ID EXPR [TOKEN]: a Python expression over the study resource d.
field() {
  local auth=()
  [[ -n ${4:-} ]] && auth=(-H "Authorization: Bearer $4")
  curl -sf "${auth[@]}" "http://127.0.0.1:$1/api/v1/studies/$2" |
    python3 -c "import json,sys; d=json.load(sys.stdin); print($3)" 2>/dev/null
}

# wait_for SECONDS COMMAND...: polls until the command succeeds.
wait_for() {
  local limit=$1
  shift
  local end=$((SECONDS + limit))
  while ((SECONDS < end)); do
    "$@" && return 0
    sleep 0.3
  done
  return 1
}
is_status() { [[ $(field "$1" "$2" 'd["status"]' "${4:-}") == "$3" ]]; }
server_id() { sed -n 's/.*server id \([0-9a-f]*\),.*/\1/p' "$T/$1.err" | head -1; }
# jobs_of SERVER_ID STUDY STATE_REGEX: array tasks of the study in squeue.
jobs_of() {
  squeue -h --array -o '%i %T %j' | grep -E " $3 platoonlab-$1-s$2-" || true
}
running_task() { [[ -n $(jobs_of "$1" "$2" RUNNING) ]]; }

# identical PORT ID DB RUN_ARGS...: summary byte-identical to `platoonlab run`
# and the records equal to its --db.
identical() {
  local port=$1 id=$2 db=$3
  shift 3
  local ref="$T/ref-$port-$id"
  "$BIN" run "$@" --json "$ref.json" --db "$ref.sqlite" > /dev/null 2>&1 || return 1
  curl -sf "http://127.0.0.1:$port/api/v1/studies/$id/summary" > "$ref.server.json" || return 1
  cmp -s "$ref.json" "$ref.server.json" || { echo "summary differs" >&2; return 1; }
  python3 "$HERE/compare_records.py" "$db" "$id" "$ref.sqlite" 1
}

START=$SECONDS
# Slow chunks (about a second each) for the cases that act while tasks run.
SLOW='"params": {"platoon.n_vehicles": 64, "time.dt_s": 0.001}'
SLOW_RUN=(--set platoon.n_vehicles=64 --set time.dt_s=0.001)

# 1. Several task splits, all against the same reference.
BODY='{"algorithms": ["SD", "DB", "SMC"], "mpr": [0, 1], "iterations": 100, "seed": 11}'
RUN_ARGS=(--algorithms SD,DB,SMC --mpr 0,1 --iterations 100 --seed 11)
start one "$T/one.sqlite" "$T/spool-one" --slurm-chunks-per-task 1 --slurm-max-running 8
start five "$T/five.sqlite" "$T/spool-five" --slurm-chunks-per-task 5 --slurm-max-running 8
start auto "$T/auto.sqlite" "$T/spool-auto"
ID_one=$(post "$PORT_one" "$BODY")
ID_five=$(post "$PORT_five" "$BODY")
ID_auto=$(post "$PORT_auto" "$BODY")
for s in one five auto; do
  port_var=PORT_$s id_var=ID_$s
  check "split $s: study successful" wait_for 120 is_status "${!port_var}" "${!id_var}" successful
  check "split $s: summary and records identical to platoonlab run" \
    identical "${!port_var}" "${!id_var}" "$T/$s.sqlite" "${RUN_ARGS[@]}"
done
check "study resource shows the executor and its jobs" \
  test "$(field "$PORT_one" "$ID_one" 'd["executor"], len(d["slurm"]["jobs"]) > 0, all(j["state"] == "finished" for j in d["slurm"]["jobs"])')" == "slurm True True"
check "split 1 ran one task per chunk (12 tasks)" \
  bash -c "curl -sf http://127.0.0.1:$PORT_one/metrics | grep -qx 'platoonlab_slurm_tasks_submitted_total 12'"
check "split 5 ran 3 tasks (5+1 chunks for each algorithm's points... or fewer)" \
  bash -c "n=\$(curl -sf http://127.0.0.1:$PORT_five/metrics | sed -n 's/^platoonlab_slurm_tasks_submitted_total //p'); ((n >= 3 && n < 12))"
kill "$PID_five" "$PID_auto"
echo "splits done after $((SECONDS - START)) s"

# 2. Cancel scancels the study's jobs.
SID=$(server_id one)
ID=$(post "$PORT_one" "{\"algorithms\": [\"SD\"], \"mpr\": [0, 0.5, 1], \"iterations\": 256, $SLOW}")
check "cancel: a task is running" wait_for 60 running_task "$SID" "$ID"
curl -sf -X DELETE "http://127.0.0.1:$PORT_one/api/v1/studies/$ID" > /dev/null
check "cancel: study dismissed" is_status "$PORT_one" "$ID" dismissed
no_jobs() { [[ -z $(jobs_of "$SID" "$ID" '[A-Z]+') ]]; }
check "cancel: no task of the study left in squeue" wait_for 20 no_jobs
echo "cancel done after $((SECONDS - START)) s"

# 3. One array task killed mid-run is resubmitted; the study ends identical.
ID=$(post "$PORT_one" "{\"algorithms\": [\"SD\"], \"mpr\": [0.5], \"iterations\": 192, \"seed\": 5, $SLOW}")
check "killed task: a task is running" wait_for 60 running_task "$SID" "$ID"
TASK=$(jobs_of "$SID" "$ID" RUNNING | head -1 | cut -d' ' -f1)
scancel --signal=KILL "$TASK"
check "killed task: study successful" wait_for 120 is_status "$PORT_one" "$ID" successful
check "killed task: it was resubmitted" grep -q "resubmitting" "$T/one.err"
check "killed task: identical to platoonlab run" identical "$PORT_one" "$ID" "$T/one.sqlite" \
  --algorithms SD --mpr 0.5 --iterations 192 --seed 5 "${SLOW_RUN[@]}"
check "killed task: counted in /metrics" \
  bash -c "curl -sf http://127.0.0.1:$PORT_one/metrics | grep -Eq '^platoonlab_slurm_tasks_resubmitted_total [1-9]'"
kill "$PID_one"
echo "killed task done after $((SECONDS - START)) s"

# 4. The server killed with -9 while tasks run; the restarted one re-adopts them.
start crash "$T/crash.sqlite" "$T/spool-crash" --slurm-chunks-per-task 1 --slurm-max-running 8
SID=$(server_id crash)
ID=$(post "$PORT_crash" "{\"algorithms\": [\"SD\", \"DB\"], \"mpr\": [0.5], \"iterations\": 128, \"seed\": 9, $SLOW}")
check "server kill: a task is running" wait_for 60 running_task "$SID" "$ID"
kill -9 "$PID_crash"
sleep 1
start crash "$T/crash.sqlite" "$T/spool-crash" --slurm-chunks-per-task 1 --slurm-max-running 8
check "server kill: same server id after restart" test "$(server_id crash | sort -u | wc -l)" -eq 1
check "server kill: study successful after restart" wait_for 120 is_status "$PORT_crash" "$ID" successful
check "server kill: its unfinished tasks were found in the spool" grep -q "unfinished tasks found in the spool" "$T/crash.err"
check "server kill: identical to platoonlab run" identical "$PORT_crash" "$ID" "$T/crash.sqlite" \
  --algorithms SD,DB --mpr 0.5 --iterations 128 --seed 9 "${SLOW_RUN[@]}"
kill "$PID_crash"
echo "server kill done after $((SECONDS - START)) s"

# 5. Two owners: the second owner's study runs while the first one's is queued.
"$BIN" token create --db "$T/owners.sqlite" --user alice > "$T/alice.txt"
"$BIN" token create --db "$T/owners.sqlite" --user bob > "$T/bob.txt"
ALICE=$(tail -1 "$T/alice.txt")
BOB=$(tail -1 "$T/bob.txt")
start owners "$T/owners.sqlite" "$T/spool-owners" --auth on --slurm-chunks-per-task 1 --slurm-max-running 2
A=$(post "$PORT_owners" "{\"algorithms\": [\"SD\"], \"mpr\": [0, 0.25, 0.5, 0.75, 1], \"iterations\": 128, $SLOW}" "$ALICE")
sleep 1
B=$(post "$PORT_owners" "{\"algorithms\": [\"SD\"], \"mpr\": [0.5], \"iterations\": 64, $SLOW}" "$BOB")
check "owners: bob's study finishes" wait_for 120 is_status "$PORT_owners" "$B" successful "$BOB"
check "owners: while alice's is still running" is_status "$PORT_owners" "$A" running "$ALICE"
check "owners: the owner goes to Slurm as the comment" \
  bash -c "squeue -h -o '%k' | grep -q 'platoonlab owner alice'"
check "owners: alice's study finishes too" wait_for 120 is_status "$PORT_owners" "$A" successful "$ALICE"
kill "$PID_owners"
echo "owners done after $((SECONDS - START)) s"

# 6. A hostile spool. Files planted at a study's result paths before it runs
#    (study 1 of a fresh server): a FIFO, a NaN energy loss, a crash row twice
#    (well-formed and checksummed: only their values are wrong). Each is moved
#    to SPOOL/rejected/, its chunk runs, the study ends identical to the CLI.
start hostile "$T/hostile.sqlite" "$T/spool-hostile" --slurm-chunks-per-task 1 --slurm-max-running 8
SID=$(server_id hostile)
R="$T/spool-hostile/$SID/s1/results"
mkdir -p "$R"
mkfifo "$R/p0-0.res"
"$POISON" "$R/p0-64.res" 1 0 64 64 0 7 nan-energy
"$POISON" "$R/p0-128.res" 1 0 128 64 0 7 duplicate-crash
ID=$(post "$PORT_hostile" '{"algorithms": ["SD"], "mpr": [0], "iterations": 192, "seed": 7}')
check "hostile spool: the study is study 1" test "$ID" == 1
healthy() { [[ $(curl -s -o /dev/null -w '%{http_code}' --max-time 5 "http://127.0.0.1:$1/healthz") == 200 ]]; }
check "hostile spool: /healthz answers 200 meanwhile" healthy "$PORT_hostile"
check "hostile spool: study successful" wait_for 120 is_status "$PORT_hostile" "$ID" successful
check "hostile spool: identical to platoonlab run (no crash row doubled)" \
  identical "$PORT_hostile" "$ID" "$T/hostile.sqlite" --algorithms SD --mpr 0 --iterations 192 --seed 7
check "hostile spool: the FIFO was refused" grep -q "p0-0.res: .*not a regular file" "$T/hostile.err"
check "hostile spool: the NaN was refused, naming it" grep -q "p0-64.res: .*energy_loss_j NaN" "$T/hostile.err"
check "hostile spool: the doubled crash row was refused" grep -q "p0-128.res: .*twice" "$T/hostile.err"
check "hostile spool: the three files are in SPOOL/rejected/" \
  test "$(find "$T/spool-hostile/rejected" -name "$SID-s1-p0-*" | wc -l)" -eq 3
check "hostile spool: counted in /metrics" \
  bash -c "curl -sf http://127.0.0.1:$PORT_hostile/metrics | grep -qx 'platoonlab_slurm_results_rejected_total 3'"
kill "$PID_hostile"
echo "hostile spool done after $((SECONDS - START)) s"

# 7. A result path that never takes a file (a folder planted there, and a
#    file planted at SPOOL/rejected so that it cannot be moved aside): the
#    chunk's task fails three times, the study fails naming the chunk and the
#    reason, and its other tasks, still queued or running, are scancel'ed.
start failing "$T/failing.sqlite" "$T/spool-failing" --slurm-chunks-per-task 1 --slurm-max-running 4
SID=$(server_id failing)
mkdir -p "$T/spool-failing/$SID/s1/results/p0-0.res"
touch "$T/spool-failing/rejected"
ID=$(post "$PORT_failing" "{\"algorithms\": [\"SD\"], \"mpr\": [0, 1], \"iterations\": 1024, $SLOW}")
check "failing study: failed" wait_for 120 is_status "$PORT_failing" "$ID" failed
check "failing study: the error names the chunk and the reason" \
  bash -c "curl -sf http://127.0.0.1:$PORT_failing/api/v1/studies/$ID | grep -q 'chunk SD at MPR 0, iterations 0..63: slurm task [0-9_]* failed: .*p0-0.res'"
no_jobs() { [[ -z $(jobs_of "$SID" "$ID" '[A-Z]+') ]]; }
check "failing study: no task of it left in squeue" wait_for 20 no_jobs
check "failing study: the resource lists its jobs cancelled, none running" \
  test "$(field "$PORT_failing" "$ID" '[j["state"] for j in d["slurm"]["jobs"] if j["state"] in ("running", "pending")] == [] and any(j["state"] == "cancelled" for j in d["slurm"]["jobs"])')" == True
check "failing study: scancel logged" grep -q "study $ID: scancel of" "$T/failing.err"
check "failing study: the file that stays is logged once per attempt, not per poll" \
  test "$(grep -c 'p0-0.res: is not a regular file (cannot be moved aside' "$T/failing.err")" -le 3
kill "$PID_failing"
echo "failing study done after $((SECONDS - START)) s"

# 8. The worker: a symlink inside the spool is not followed, and values the
#    server would refuse are refused (exit 2, naming the value, nothing
#    written).
W="$T/spool-worker"
mkdir -p "$W/srv/s1/b1" "$T/outside"
ln -s "$T/outside" "$W/srv/s1/results"
task() { # MPR -> a task file of one chunk (the default parameters)
  printf '{"format": 1, "server": "srv", "study": 1, "owner": "o", "seed": 1, "attempt": 1, "config": {}, "results": "srv/s1/results", "chunks": [{"point": 0, "algorithm": "SD", "mpr_index": 0, "mpr": %s, "first": 0, "count": 4}]}\n' "$1"
}
task 0.5 > "$W/srv/s1/b1/0.task"
"$BIN" worker --spool "$W" --task "$W/srv/s1/b1/0.task" --quiet 2> "$T/worker-link.err"
check "worker: nothing written through a symlink in the spool" test -z "$(ls -A "$T/outside")"
check "worker: the symlink is named" grep -q "symlink" "$T/worker-link.err"
rm "$W/srv/s1/results" "$W/srv/s1/b1/0.done"
for mpr in 2.0 -1e308; do
  task "$mpr" > "$W/srv/s1/b1/0.task"
  "$BIN" worker --spool "$W" --task "$W/srv/s1/b1/0.task" --quiet 2> "$T/worker-mpr.err"
  rc=$?
  check "worker: mpr $mpr refused with exit 2" test "$rc" -eq 2
  check "worker: mpr $mpr: the message names mpr and the range" \
    grep -q "mpr.*outside the valid range \[0, 1\]" "$T/worker-mpr.err"
  check "worker: mpr $mpr: nothing written" \
    test ! -e "$W/srv/s1/b1/0.done" -a ! -e "$W/srv/s1/results"
done

# 9. A spool whose file system stops answering (a FUSE mount that never
#    replies, over the results folder of study 1 before it is posted): the
#    poller's call is stuck in the kernel; /healthz turns degraded with
#    reason "spool stalled", the API still answers, SIGTERM exits in < 5 s.
start stall "$T/stall.sqlite" "$T/spool-stall" --slurm-chunks-per-task 1
SID=$(server_id stall)
STALL_DIR="$T/spool-stall/$SID/s1/results"
mkdir -p "$STALL_DIR"
python3 "$HERE/stall_fs.py" "$STALL_DIR" > "$T/stall_fs.out" 2>&1 &
STALL_PID=$!
wait_for 20 grep -q "^mounted" "$T/stall_fs.out"
if grep -q "^mounted" "$T/stall_fs.out"; then
  ID=$(post "$PORT_stall" '{"algorithms": ["SD"], "mpr": [0.5], "iterations": 64, "seed": 3}')
  stalled() { curl -s --max-time 5 "http://127.0.0.1:$PORT_stall/healthz" | grep -q '"reason":"spool stalled"'; }
  check "stalled spool: /healthz degraded with reason spool stalled" wait_for 30 stalled
  check "stalled spool: /healthz answers 503" \
    test "$(curl -s -o /dev/null -w '%{http_code}' --max-time 5 "http://127.0.0.1:$PORT_stall/healthz")" == 503
  check "stalled spool: the API still answers" test -n "$(field "$PORT_stall" "$ID" 'd["status"]')"
  T0=$(date +%s%N)
  kill -TERM "$PID_stall"
  exited() { # gone, or a zombie (its parent, this script, has not waited)
    local st
    st=$(ps -o stat= -p "$PID_stall" 2>/dev/null)
    [[ -z $st || $st == Z* ]]
  }
  wait_for 10 exited
  MS=$((($(date +%s%N) - T0) / 1000000))
  check "stalled spool: SIGTERM exits in < 5 s (${MS} ms)" test "$MS" -lt 5000
else
  echo "SKIPPED: stalled spool (no FUSE here: $(cat "$T/stall_fs.out"))"
fi
kill "$STALL_PID" 2>/dev/null
wait "$STALL_PID" 2>/dev/null
umount -l "$STALL_DIR" 2>/dev/null
STALL_PID=""
echo "stalled spool done after $((SECONDS - START)) s"

if ((fails > 0)); then
  echo "$fails checks failed; server logs:"
  tail -n 30 "$T"/*.err
  exit 1
fi
echo "all Slurm checks passed in $((SECONDS - START)) s"
