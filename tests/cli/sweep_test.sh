#!/usr/bin/env bash
# Sweeps on the command line (docs/model.md, "Sweeps"): the grid of points and
# their values in the summary and the records, common random numbers (a sweep
# point equals the study run at that value alone), threads and chunking do not
# move it, and bad sweeps (exit 2, the option named, nothing written).
# Usage: sweep_test.sh path/to/platoonlab
set -u
BIN=${1:?usage: sweep_test.sh path/to/platoonlab}
. "$(dirname "$0")/check_lib.sh"

KEY=hv.reaction_time_s.mean
"$BIN" run --algorithms SD,DB --mpr 0,0.5 --iterations 120 --seed 9 --threads 1 \
  --sweep $KEY=0.8:1.6:0.4 --sweep icv.comm_delay_steps=0,3 \
  --json "$T/s.json" --db "$T/s.sqlite" > "$T/table.txt" 2> "$T/err.txt"
check "a 2-D sweep runs" test $? -eq 0
check "the table names the sweep values" grep -q "$KEY=1.2  icv.comm_delay_steps=3" "$T/table.txt"
check "points: algorithms x sweep points x MPRs, the first sweep outermost" python3 -c "
import json
d=json.load(open('$T/s.json'))
got=[(p['algorithm'],p['sweep']['$KEY'],p['sweep']['icv.comm_delay_steps'],p['mpr']) for p in d['points']]
want=[(a,r,c,m) for a in ['SD','DB'] for r in [0.8,1.2,1.6] for c in [0,3] for m in [0,0.5]]
assert got==want, got
assert all(p['iterations']==120 for p in d['points'])
"
"$BIN" run --algorithms SD,DB --mpr 0,0.5 --iterations 120 --seed 9 --threads 2 --chunk 7 \
  --sweep $KEY=0.8,1.2,1.6 --sweep icv.comm_delay_steps=0,3 --json "$T/s2.json" > /dev/null 2>&1
check "threads, chunking and a list for a range do not move a sweep" cmp -s "$T/s.json" "$T/s2.json"

# Common random numbers: the sweep point at 1.2 / 3 is the study run there.
"$BIN" run --algorithms SD,DB --mpr 0,0.5 --iterations 120 --seed 9 \
  --set $KEY=1.2 --set icv.comm_delay_steps=3 --json "$T/one.json" > /dev/null 2>&1
check "a sweep point equals the study at its values (same platoons)" python3 -c "
import json
s=json.load(open('$T/s.json')); o=json.load(open('$T/one.json'))
pts=[dict(p) for p in s['points'] if p['sweep']=={'$KEY':1.2,'icv.comm_delay_steps':3}]
for p in pts: del p['sweep']
assert pts==o['points'], 'differs'
"
check "the records: every iteration, mpr_index is the point index" python3 -c "
import sqlite3
c=sqlite3.connect('$T/s.sqlite')
assert c.execute('select count(*) from iterations').fetchone()[0]==2*6*2*120
assert c.execute('select min(mpr_index),max(mpr_index) from iterations').fetchone()==(0,11)
# point index = sweep_index * n_mprs + mpr_index: index 7 is sweep point 3 (1.2, 3) at MPR 0.5
assert {r[0] for r in c.execute('select distinct mpr from iterations where mpr_index=7')}=={0.5}
import json
sw=json.loads(c.execute('select sweep_json from studies').fetchone()[0])
assert sw==[{'key':'$KEY','values':[0.8,1.2,1.6]},{'key':'icv.comm_delay_steps','values':[0,3]}], sw
"
# A study without a sweep stores no sweep.
"$BIN" run --algorithms SD --mpr 0 --iterations 5 --db "$T/plain.sqlite" > /dev/null 2>&1
check "a study without a sweep stores sweep_json ''" \
  test "$(sqlite3 "$T/plain.sqlite" "select count(*) from studies where sweep_json=''")" -eq 1

bad() {  # bad "expected text" args...: exit 2, the message, nothing written
  local want=$1
  shift
  "$BIN" run --algorithms SD --mpr 0.5 --iterations 5 --json "$T/bad.json" --db "$T/bad.sqlite" "$@" \
    > /dev/null 2> "$T/bad.txt"
  local rc=$?
  check "exit 2 for: $*" test "$rc" -eq 2
  check "message '$want' for: $*" grep -qF -- "$want" "$T/bad.txt"
  check "nothing written for: $*" test ! -e "$T/bad.json" -a ! -e "$T/bad.sqlite"
}
bad "--sweep: unknown parameter 'hv.nope'" --sweep hv.nope=1,2
bad "--sweep.step: 0 must be above 0" --sweep $KEY=0.8:1.6:0
bad "at most 1001 per sweep" --sweep $KEY=0.5:2.5:0.000001
bad "10201 sweep points; at most 10000" --sweep $KEY=0.5:1.5:0.01 --sweep sd.time_headway_s=0.5:1.5:0.01
bad "is swept twice" --sweep $KEY=1,2 --sweep $KEY=1.5
bad "is a choice" --sweep hv.reaction=0,1
bad "'mpr' is every study's own axis" --sweep mpr=0,1
bad "is outside the valid range" --sweep icv.comm_delay_steps=1.5
bad "are closer than the tolerance" --sweep $KEY=1,1.0000000001
bad "is listed twice" --sweep $KEY=1,1.2,1
bad "is not KEY=from:to:step" --sweep $KEY
bad "3 sweeps; at most 2" --sweep $KEY=1 --sweep sd.time_headway_s=1 --sweep icv.comm_delay_steps=1

finish
