#!/usr/bin/env bash
# The CLI's contract: outputs, determinism across thread counts, --db records,
# trace, and bad input (exit 2, a message naming the option, nothing written).
# Usage: cli_test.sh path/to/platoonlab
set -u
BIN=${1:?usage: cli_test.sh path/to/platoonlab}
. "$(dirname "$0")/check_lib.sh"

# A study: table on stdout, JSON document, byte-identical for 1 and 2 threads.
"$BIN" run --algorithms SD,DB --mpr 0:1:0.5 --iterations 300 --seed 7 --threads 1 \
  --json "$T/a.json" > "$T/table.txt" 2> "$T/err.txt"
check "run exits 0" test $? -eq 0
check "table lists 6 points" test "$(grep -cE '^(SD|DB) ' "$T/table.txt")" -eq 6
check "one final line on a non-terminal stderr" grep -q "1800 iterations in" "$T/err.txt"
"$BIN" run --algorithms SD,DB --mpr 0,0.5,1 --iterations 300 --seed 7 --threads 2 --chunk 7 \
  --json "$T/b.json" > /dev/null 2>&1
check "summary identical for 1 and 2 threads, range and list" cmp -s "$T/a.json" "$T/b.json"
"$BIN" run --algorithms SD,DB --mpr 0:1:0.5 --iterations 300 --seed 8 --json "$T/c.json" \
  > /dev/null 2>&1
check "another seed gives another summary" bash -c "! cmp -s '$T/a.json' '$T/c.json'"
check "summary schema" python3 -c "
import json,sys
d=json.load(open('$T/a.json'))
assert d['schema']=='platoonlab.summary/1' and d['seed']==7
assert [ (p['algorithm'],p['mpr']) for p in d['points']]==[('SD',0),('SD',0.5),('SD',1),('DB',0),('DB',0.5),('DB',1)]
p=d['points'][0]
for k in ['iterations','crash_rate','crash_rate_ci95','any_crash_probability','mean_crashes_per_iteration','energy_loss_per_crash_kj','mean_energy_loss_per_iteration_kj','by_car','energy_histogram','min_gap_m','min_ttc_s']: assert k in p, k
assert [c['car'] for c in p['by_car']]==list(range(2,12))
assert len(p['energy_histogram']['edges_kj'])==len(p['energy_histogram']['counts'])+1
assert d['config']['sd.time_headway_s']==1.0 and d['config']['hv.reaction']=='onset'
"
"$BIN" run --algorithms SD --mpr 0.5 --iterations 5 --json - > "$T/stdout.json" 2>/dev/null
check "--json - writes only JSON to stdout" python3 -c "import json; json.load(open('$T/stdout.json'))"

# A special file or a link is written in place, never replaced (as root, a
# rename over /dev/null would turn it into a regular file).
ln -s "$T/target.json" "$T/link.json"
"$BIN" run --algorithms SD --mpr 0 --iterations 5 --json "$T/link.json" > /dev/null 2>&1
check "--json to a link keeps the link and writes its target" \
  bash -c "test -L '$T/link.json' && python3 -c \"import json; json.load(open('$T/target.json'))\""
if mknod "$T/null" c 1 3 2> /dev/null; then
  "$BIN" run --algorithms SD --mpr 0 --iterations 5 --json "$T/null" > /dev/null 2>&1
  check "--json to a device keeps the device" test -c "$T/null"
  "$BIN" trace --algorithm SD --mpr 0 --iteration 1 --csv "$T/null" 2> /dev/null
  check "--csv to a device keeps the device" test -c "$T/null"
fi

# --db: every record, keyed by (algorithm, MPR, iteration).
"$BIN" run --algorithms SD,SMC --mpr 0,0.5 --iterations 200 --seed 3 --db "$T/r.sqlite" \
  --json "$T/r.json" > /dev/null 2>&1
check "--db writes every iteration" test "$(sqlite3 "$T/r.sqlite" 'select count(*) from iterations')" -eq 800
check "--db crashes match the summary" python3 -c "
import json,sqlite3
d=json.load(open('$T/r.json')); db=sqlite3.connect('$T/r.sqlite')
assert sum(p['crashes'] for p in d['points'])==db.execute('select count(*) from crashes').fetchone()[0]
assert db.execute('select sum(crashes) from iterations').fetchone()[0]==db.execute('select count(*) from crashes').fetchone()[0]
assert db.execute('select status from studies').fetchone()[0]=='successful'
"
check "--db schema version" test "$(sqlite3 "$T/r.sqlite" 'pragma user_version')" -ge 1

# trace: the same iteration as in the study.
"$BIN" trace --algorithm SD --mpr 0.5 --iteration 17 --seed 3 --csv "$T/t.csv" 2> "$T/terr.txt"
check "trace exits 0" test $? -eq 0
check "trace header" test "$(head -1 "$T/t.csv")" = "t_s,car,type,x_m,v_mps,a_mps2,a_des_mps2,gap_m,crash"
layout=$(sqlite3 "$T/r.sqlite" "select layout from iterations where algorithm='SD' and mpr_index=1 and iteration=17")
steps=$(sqlite3 "$T/r.sqlite" "select steps from iterations where algorithm='SD' and mpr_index=1 and iteration=17")
check "trace layout equals the study's record" grep -q "layout $layout," "$T/terr.txt"
check "trace has 11 rows per step" test "$(($(wc -l < "$T/t.csv") - 1))" -eq $((11 * (steps + 1)))

# params.
"$BIN" params > "$T/params.txt"
check "params lists keys" grep -qE '^sd.time_headway_s +s +1 ' "$T/params.txt"
check "params lists the driver seam hv.model" grep -qE '^hv.model +- +paper +one of paper, idm, gipps, ' "$T/params.txt"
# The table stays readable: a long range (tked.algorithm's choices) wraps
# inside its column, never into the description (which starts where the
# header's does, after two spaces).
desc_col=$(head -1 "$T/params.txt" | awk '{ print index($0, "description") }')
check "params: no range runs into its description" awk -v c="$desc_col" \
  'NR > 1 && length($0) >= c - 1 && substr($0, c - 2, 2) != "  " { print; bad = 1 } END { exit bad }' "$T/params.txt"
check "params: tked.algorithm's choices wrap in their column" \
  grep -qE '^tked.algorithm +- +newton +one of lbfgs, slsqp, mma, +TKED: the solver' "$T/params.txt"
check "params lists the controllers' gains" \
  bash -c "grep -qE '^acc.time_gap_s +s +1.5 ' '$T/params.txt' && grep -qE '^cacc_ploeg.kd_per_s +1/s +0.7 ' '$T/params.txt' && grep -qE '^cacc_path.omega_n_radps +rad/s +0.2 ' '$T/params.txt' && grep -qE '^ms_cacc.gc_gain_gap +1/s +0.45 ' '$T/params.txt'"
for k in hv.idm.time_headway_s hv.gipps.max_accel_mps2.mean hv.gipps.tau_s hv.ovm.sensitivity_per_s; do
  check "params lists $k" grep -qE "^$k " "$T/params.txt"
done

# algorithms: the catalogue, one line per algorithm the API serves (its names
# are the ones run --algorithms takes), then the driver models.
"$BIN" algorithms > "$T/algorithms.txt"
check "algorithms exits 0" test $? -eq 0
for a in DB SD SMC TKED ACC CACC_PATH CACC_PLOEG MS_ACC MS_CACC; do
  check "algorithms lists $a with its chunk class and weight" \
    grep -qE "^$a +(fast|slow)/[0-9]+ +[0-9.]+ " "$T/algorithms.txt"
done
check "algorithms: TKED is the slow one, SD weighs 1" \
  bash -c "grep -qE '^TKED +slow/8 ' '$T/algorithms.txt' && grep -qE '^SD +fast/64 +1 +sd\\.\\* ' '$T/algorithms.txt'"
check "algorithms lists the driver model paper" grep -qE '^paper +the paper' "$T/algorithms.txt"
check "algorithms takes no options" bash -c "! '$BIN' algorithms --bogus 2> /dev/null"

# Bad input: exit 2, the option named, nothing written.
bad() {  # bad "expected text" args...
  local want=$1
  shift
  "$BIN" "$@" --json "$T/bad.json" --db "$T/bad.sqlite" > /dev/null 2> "$T/bad.txt"
  local rc=$?
  check "exit 2 for: $*" test "$rc" -eq 2
  check "message '$want' for: $*" grep -qF -- "$want" "$T/bad.txt"
  check "nothing written for: $*" test ! -e "$T/bad.json" -a ! -e "$T/bad.sqlite"
}
bad "unknown algorithm 'XX'" run --algorithms SD,XX
bad "1.5 is outside the valid range [0, 1]" run --mpr 0,1.5
bad "--mpr.step" run --mpr 0:1:0
# Points the ?mpr= filters could not tell apart (study/points.h): refused.
bad "--mpr: 0.5 and 0.5000000000001 are closer than the tolerance 1e-09" run --mpr 0.5,0.5000000000001
bad "--mpr: 5e-324 and 0 are closer than the tolerance 1e-09" run --mpr 5e-324,0
bad "0.3 is listed twice" run --mpr 0.3,0.1,0.3
bad "--mpr.step" run --mpr 0:1:-0.1
bad "--iterations" run --iterations 0
bad "[1, 10000000]" run --iterations 10000001
bad "--iterations" run --iterations ten
bad "--set foo.bar: unknown parameter" run --set foo.bar=1
bad "--set crash.restitution: 2 is outside the valid range [0, 1]" run --set crash.restitution=2
bad "not a number" run --set sd.eps_m=abc
bad "--set hv.model: 'krauss' is not valid; expected one of paper, idm, gipps, ovm" run --set hv.model=krauss
bad "--set hv.idm.delta: 0 is outside the valid range (0, 20]" run --set hv.idm.delta=0
bad "hv.gipps.max_accel_mps2.max" run --set hv.gipps.max_accel_mps2.min=3
bad "not key=value" run --set sd.eps_m
bad "unknown option '--bogus'" run --bogus 1
bad "--seed" run --seed -5
bad "--set time.dt_s" run --set time.dt_s=0.6
bad "[0.001, 1]" run --set time.dt_s=0.0005
# Scenarios (docs/model.md section 11): placements outside the platoon,
# malformed, oversized and inconsistent lead profiles.
bad "--set icv.positions: car 12 is outside the platoon" run --mpr 0.2 \
  --set icv.placement=explicit --set icv.positions=2,5,12
bad "icv.positions lists 2" run --mpr 0.5 --set icv.placement=explicit --set icv.positions=2,5
bad "--set icv.positions: is given, but icv.placement is not explicit" run --set icv.positions=3
bad "--set fleet.bus_share" run --set fleet.truck_share=0.7 --set fleet.bus_share=0.5
bad "--set v2v.loss: 'lossy' is not valid" run --set v2v.loss=lossy
printf 't_s,a_mps2\n0,-3\n2,abc\n' > "$T/profile_bad.csv"
bad "--lead-profile: line 3: '2,abc' is not two numbers" run \
  --set lead.manoeuvre=profile --lead-profile "$T/profile_bad.csv"
printf '0,-3\n0,-2\n' > "$T/profile_order.csv"
bad "times must increase" run --set lead.manoeuvre=profile --lead-profile "$T/profile_order.csv"
awk 'BEGIN { for (i = 0; i <= 10000; ++i) printf "%d,-1\n", i / 10 }' > "$T/profile_big.csv"
bad "more than 10000 points" run --set lead.manoeuvre=profile --lead-profile "$T/profile_big.csv"
bad "--lead-profile: is required with lead.manoeuvre = profile" run --set lead.manoeuvre=profile
printf '0,-3\n' > "$T/profile_one.csv"
bad "--lead-profile: is given, but lead.manoeuvre is not profile" run --lead-profile "$T/profile_one.csv"
bad "--lead-profile: cannot read" run --set lead.manoeuvre=profile --lead-profile "$T/none.csv"

# A profile on the command line is the profile of the study request: the
# stored configuration and the summary carry it.
printf '# t_s,a_mps2\nt_s,a_mps2\n0,-3\n2,-3\n4,0\n' > "$T/profile.csv"
"$BIN" run --algorithms SD --mpr 0.5 --iterations 4 --seed 3 --set lead.manoeuvre=profile \
  --lead-profile "$T/profile.csv" --json "$T/profile.json" > /dev/null 2>&1
check "run --lead-profile writes its summary" test -s "$T/profile.json"
check "the summary's config holds the profile" python3 -c "
import json, sys
c = json.load(open('$T/profile.json'))['config']
sys.exit(0 if c['lead_profile'] == {'t_s': [0, 2, 4], 'a_mps2': [-3, -3, 0]} and c['lead.manoeuvre'] == 'profile' else 1)"
check "a default study's config names no scenario key" python3 -c "
import json, sys
c = json.load(open('$T/a.json'))['config']
sys.exit(1 if any(k.startswith(('fleet.', 'v2v.', 'lead.')) or k in ('icv.placement', 'lead_profile') for k in c) else 0)"

# A run of more than a second prints the server's cost prediction first (the
# run is then stopped: only the prediction is checked).
timeout 2 "$BIN" run --algorithms TKED --mpr 1 --iterations 100000 --threads 1 \
  --json "$T/long.json" > /dev/null 2> "$T/cost.txt"
check "run prints the predicted cost" grep -q "predicted cost .* vehicle-steps .* chunk peak memory" "$T/cost.txt"

bad_reproduce() {  # bad_reproduce "expected text" args...: exit 2, no --out directory
  local want=$1
  shift
  "$BIN" reproduce "$@" > /dev/null 2> "$T/bad.txt"
  local rc=$?
  check "exit 2 for: reproduce $*" test "$rc" -eq 2
  check "message '$want' for: reproduce $*" grep -qF -- "$want" "$T/bad.txt"
  check "nothing written for: reproduce $*" test ! -e "$T/repro"
}
bad_reproduce "--out: required" --iterations 10
bad_reproduce "--set hv.brake_lights" --out "$T/repro" --set hv.brake_lights=on
bad_reproduce "--set tked.hv_prediction" --out "$T/repro" --set tked.hv_prediction=perfect
bad_reproduce "--calibrate: 'hv.reaction' is not a real-valued parameter" --out "$T/repro" \
  --calibrate hv.reaction
bad_reproduce "--tked-iterations" --out "$T/repro" --tked-iterations 1

# The batched engine's instruction-set paths (docs/model.md section 12): run
# names its path; PLATOONLAB_SIMD forces one (the same records on each), and a
# path that is not one, or that the CPU lacks, exits 2 naming the CPU's paths.
"$BIN" run --algorithms SD,TKED --mpr 0.5 --iterations 3 --set tked.horizon_s=0.5 \
  --json "$T/simd.json" > /dev/null 2> "$T/simd.txt"
check "run names the engine and its path" grep -qE \
  "engine: (batched on the (avx2|avx512) path|scalar \(no AVX2\)) for SD; scalar for TKED" "$T/simd.txt"
paths=$(PLATOONLAB_SIMD=bogus "$BIN" params 2>&1 > /dev/null |
  sed -n 's/.*this CPU has: \(.*\))/\1/p' | tr -d ',')
check "PLATOONLAB_SIMD=bogus names the CPU's paths" test -n "$paths"
PLATOONLAB_SIMD=bogus "$BIN" run --algorithms SD --mpr 0.5 --iterations 3 > /dev/null 2>&1
check "exit 2 for PLATOONLAB_SIMD=bogus" test "$?" -eq 2
for path in $paths; do
  PLATOONLAB_SIMD=$path "$BIN" run --algorithms DB,SD,SMC --mpr 0:1:0.5 --iterations 40 \
    --json "$T/simd-$path.json" > /dev/null 2> "$T/simd-$path.txt"
  check "PLATOONLAB_SIMD=$path runs the $path path" grep -q "on the $path path" "$T/simd-$path.txt"
  check "PLATOONLAB_SIMD=$path: the same summary as sse2" cmp -s "$T/simd-sse2.json" "$T/simd-$path.json"
done
for path in sse2 avx2 avx512; do
  case " $paths " in *" $path "*) continue ;; esac
  PLATOONLAB_SIMD=$path "$BIN" params > /dev/null 2> "$T/simd-missing.txt"
  check "exit 2 for PLATOONLAB_SIMD=$path on a CPU without it" test "$?" -eq 2
  check "the message names the CPU's paths" grep -q "this CPU has" "$T/simd-missing.txt"
done

# serve --malloc-arenas: a count outside 0..1024 is refused by name, exit 2;
# the start-up line names the count the server set.
"$BIN" serve --malloc-arenas 1025 --db "$T/arenas.sqlite" > /dev/null 2> "$T/arenas-bad.txt"
check "exit 2 for serve --malloc-arenas 1025" test "$?" -eq 2
check "the message names --malloc-arenas and its range" \
  grep -q -- "--malloc-arenas.*1025.*\[0, 1024\]" "$T/arenas-bad.txt"
"$BIN" serve --listen 127.0.0.1:0 --malloc-arenas 3 --db "$T/arenas.sqlite" > "$T/arenas-out.txt" 2> "$T/arenas-log.txt" &
serve_pid=$!
for _ in $(seq 100); do grep -q "^.*serving .* with " "$T/arenas-log.txt" && break; sleep 0.1; done
kill -TERM "$serve_pid"; wait "$serve_pid"
check "serve's start-up line names its malloc arenas" grep -q "3 malloc arenas" "$T/arenas-log.txt"

finish
