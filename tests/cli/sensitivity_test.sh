#!/usr/bin/env bash
# platoonlab sensitivity: sensitivity.json (platoonlab.sensitivity/1) and the
# self-contained HTML tornado chart; each change is the paired difference to
# the base on the same platoons (it equals the difference of two `run`s'
# crash rates); integers step by 1; a key at an edge of its range steps
# one-sided and says so; bad input exits 2 and writes nothing.
# Usage: sensitivity_test.sh path/to/platoonlab
set -u
BIN=${1:?usage: sensitivity_test.sh path/to/platoonlab}
. "$(dirname "$0")/check_lib.sh"

mkdir "$T/out"
"$BIN" sensitivity --algorithm SD --mpr 0.5 --iterations 150 --seed 4 \
  --keys hv.reaction_time_s.mean,icv.comm_delay_steps --set icv.comm_delay_steps=0 \
  --out "$T/out" > /dev/null 2> "$T/err.txt"
check "sensitivity exits 0" test $? -eq 0
check "it names what it wrote" grep -q "sensitivity.json, sensitivity.html" "$T/err.txt"
"$BIN" run --algorithms SD --mpr 0.5 --iterations 150 --seed 4 --set icv.comm_delay_steps=0 \
  --json "$T/base.json" > /dev/null 2>&1
"$BIN" run --algorithms SD --mpr 0.5 --iterations 150 --seed 4 --set icv.comm_delay_steps=0 \
  --set hv.reaction_time_s.mean=1.21 --json "$T/up.json" > /dev/null 2>&1
check "the document: schema, steps, one-sided at the edge, paired changes" python3 -c "
import json
d=json.load(open('$T/out/sensitivity.json'))
assert d['schema']=='platoonlab.sensitivity/1'
assert d['algorithm']=='SD' and d['mpr']==0.5 and d['iterations']==150
p={x['key']:x for x in d['parameters']}
rt=p['hv.reaction_time_s.mean']
assert abs(rt['base']-1.1)<1e-12 and abs(rt['down']['value']-0.99)<1e-12 and abs(rt['up']['value']-1.21)<1e-12
assert rt['one_sided'] is False
cd=p['icv.comm_delay_steps']
assert cd['down'] is None and cd['up']['value']==1 and cd['one_sided'] is True
assert 'one-sided' in cd['note'] and 'down' in cd['note'], cd['note']
base=json.load(open('$T/base.json'))['points'][0]; up=json.load(open('$T/up.json'))['points'][0]
diff=up['crash_rate']-base['crash_rate']
e=rt['up']['crash_rate']
assert abs(e['difference']-diff)<1e-12, (e, diff)
assert e['ci95'][0]<=e['difference']<=e['ci95'][1] and e['n']==150 and 0<=e['p']<=1
assert abs(d['base']['crash_rate']-base['crash_rate'])<1e-12
"
check "the HTML is self-contained with two tornado charts" python3 -c "
h=open('$T/out/sensitivity.html').read()
assert h.count('<svg class=\"tornado\"')==2
assert h.count('class=\"bar\"')==2*3, h.count('class=\"bar\"')
assert '<script src' not in h and 'http://' not in h.replace('http://www.w3.org/2000/svg','')
"

bad() {  # bad "expected text" args...: exit 2, the message, nothing written
  local want=$1
  shift
  mkdir -p "$T/bad"
  "$BIN" sensitivity --iterations 5 --out "$T/bad" "$@" > /dev/null 2> "$T/bad.txt"
  local rc=$?
  check "exit 2 for: $*" test "$rc" -eq 2
  check "message '$want' for: $*" grep -qF -- "$want" "$T/bad.txt"
  check "nothing written for: $*" test -z "$(ls -A "$T/bad")"
}
bad "--keys: unknown parameter 'hv.nope'" --keys hv.nope
bad "--keys: 'hv.reaction' is a choice" --keys hv.reaction
bad "--mpr: takes one MPR" --mpr 0,0.5
bad "--algorithm: takes one algorithm" --algorithm SD,DB
bad "--keys: 'kinematics.tau_s' is listed twice" --keys kinematics.tau_s,kinematics.tau_s

finish
