#!/usr/bin/env bash
# The golden digest: SHA-256 of the records (every iteration and crash row of
# `run --db`, in key order, every REAL printed to 17 significant digits so that
# it reads back to the same bits) and of the summary document (`run --json`) of
# a small study of every algorithm under every reading. The columns of
# migrations/0007 (the surrogate safety measures) have a digest of their own,
# the third: the records' digest covers the columns from before them, so that
# it stays what it was pinned to before the measures existed. Pinned in
# tests/cli/golden_digests.txt, so that no change moves a bit silently. Also:
# the same digests for other thread counts and chunk sizes.
#
# Usage: golden_digest.sh path/to/platoonlab [--print]
#   --print (or PLATOONLAB_PRINT_DIGESTS=1): print the current digests in the
#   file's format instead of checking them. To re-pin deliberately (a change
#   that is announced to move records):
#     bash tests/cli/golden_digest.sh build/platoonlab --print > tests/cli/golden_digests.txt
set -u
BIN=${1:?usage: golden_digest.sh path/to/platoonlab [--print]}
PRINT=${PLATOONLAB_PRINT_DIGESTS:-0}
[ "${2:-}" = "--print" ] && PRINT=1
HERE=$(cd "$(dirname "$0")" && pwd)
PINNED="$HERE/golden_digests.txt"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT

STUDY=(--algorithms SD,DB,SMC,TKED --mpr 0,0.3,0.7,1 --iterations 12 --seed 42)
# name | the readings (--set ...)
CASES=(
  "default|"
  "legacy|--set hv.brake_lights=actual --set tked.hv_prediction=open_loop"
  "delayed|--set hv.reaction=delayed"
  "actual_hv_model|--set hv.brake_lights=actual"
  "looming|--set hv.looming_threshold_radps=0.0005 --set hv.brake_lights=actual --set tked.hv_prediction=open_loop"
  "looming_hv_model|--set hv.looming_threshold_radps=0.0005 --set hv.brake_lights=actual"
  # TKED on NLopt's L-BFGS, the default before newton: the digests of the
  # default and legacy cases as pinned before newton became the default.
  "lbfgs|--set tked.algorithm=lbfgs"
  "legacy_lbfgs|--set hv.brake_lights=actual --set tked.hv_prediction=open_loop --set tked.algorithm=lbfgs"
)

# The columns migrations/0007 added (the surrogate safety measures).
SSM_COLUMNS="'tet_s', 'tit_s2', 'drac_max_mps2', 'mttc_min_s', 'delta_v_front_mps', 'delta_v_rear_mps', 'injury_risk'"

# The rows of one table in key order, REAL columns printed exactly: every
# column but the measures (WHICH = base), or the key and the measures (ssm).
dump_table() {  # dump_table DB TABLE ORDER WHICH
  local cols where
  if [ "$4" = ssm ]; then
    where="name IN ($SSM_COLUMNS, 'algorithm', 'mpr_index', 'iteration', 'car')"
  else
    where="name NOT IN ($SSM_COLUMNS)"
  fi
  cols=$(sqlite3 "$1" "SELECT group_concat(CASE WHEN type = 'REAL'
      THEN printf('printf(''%%!.17g'', %s)', name) ELSE name END, ', ')
      FROM pragma_table_info('$2') WHERE name != 'study_id' AND $where")
  sqlite3 -header -separator ',' "$1" "SELECT $cols FROM $2 ORDER BY $3"
}

# Prints "records_sha256 summary_sha256 ssm_sha256" of one run.
digests() {  # digests OUTDIR run-arguments...
  local dir=$1
  shift
  mkdir -p "$dir"
  "$BIN" run "$@" --db "$dir/r.sqlite" --json "$dir/s.json" > /dev/null 2> "$dir/err" ||
    { echo "run failed: $*" >&2; cat "$dir/err" >&2; return 1; }
  {
    dump_table "$dir/r.sqlite" iterations "algorithm, mpr_index, iteration" base
    dump_table "$dir/r.sqlite" crashes "algorithm, mpr_index, iteration, time_s, car" base
  } > "$dir/records.csv"
  {
    dump_table "$dir/r.sqlite" iterations "algorithm, mpr_index, iteration" ssm
    dump_table "$dir/r.sqlite" crashes "algorithm, mpr_index, iteration, time_s, car" ssm
  } > "$dir/ssm.csv"
  echo "$(sha256sum < "$dir/records.csv" | cut -c1-64) $(sha256sum < "$dir/s.json" | cut -c1-64) $(sha256sum < "$dir/ssm.csv" | cut -c1-64)"
}

failed=0
out=""
i=0
for c in "${CASES[@]}"; do
  name=${c%%|*}
  # shellcheck disable=SC2206
  sets=(${c#*|})
  d=$(digests "$T/$i" "${STUDY[@]}" "${sets[@]}" --threads 2 --chunk 5) || exit 1
  out+="$name $d"$'\n'
  if [ "$name" = default ]; then
    # Threads and chunking do not move a bit.
    for variant in "--threads 1 --chunk 64" "--threads 3 --chunk 1"; do
      # shellcheck disable=SC2086
      v=$(digests "$T/$i-v${#variant}" "${STUDY[@]}" $variant) || exit 1
      if [ "$v" != "$d" ]; then
        echo "FAIL: default with $variant: $v, with --threads 2 --chunk 5: $d" >&2
        failed=1
      fi
    done
  fi
  i=$((i + 1))
done

# Every case's readings change its records (else the case tests nothing).
if [ "$(printf '%s' "$out" | cut -d' ' -f2 | sort -u | wc -l)" != "${#CASES[@]}" ]; then
  echo "FAIL: two cases have the same records:" >&2
  printf '%s' "$out" >&2
  failed=1
fi

if [ "$PRINT" = 1 ]; then
  echo "# name records_sha256 summary_sha256 ssm_sha256 (tests/cli/golden_digest.sh --print)"
  printf '%s' "$out"
  exit $failed
fi
if ! diff <(grep -v '^#' "$PINNED") <(printf '%s' "$out") >&2; then
  echo "FAIL: the golden digests moved (< pinned, > now). A change that means to" >&2
  echo "move records re-pins with: bash tests/cli/golden_digest.sh BIN --print > tests/cli/golden_digests.txt" >&2
  failed=1
fi
[ $failed = 0 ] && echo "golden digests: ${#CASES[@]} cases equal, threads and chunking invariant"
exit $failed
