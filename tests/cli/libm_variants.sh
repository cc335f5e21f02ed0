#!/usr/bin/env bash
# The same bits whatever libm variant glibc selects (docs/model.md section 8):
# a study's records (`run --db`, every REAL to 17 digits) and summary (`run
# --json`) with glibc's FMA/AVX2 variants masked
# (GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-AVX512F) equal those without.
# With det_log_compare (bench/det_log_compare.cc) also: over 2 M arguments of
# the random stream's log, DetLog's results are the same under both, and
# whether libm's are (they differ on a CPU with FMA: the masking works).
# Usage: libm_variants.sh path/to/platoonlab [path/to/det_log_compare]
set -u
BIN=${1:?usage: libm_variants.sh path/to/platoonlab [path/to/det_log_compare]}
CMP=${2:-}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
STUDY=(--algorithms SD,DB,SMC,TKED --mpr 0,0.2,0.5,0.8,1 --iterations 40 --seed 5)

dump() {  # dump DB: every row of both tables in key order, REALs exactly
  local table cols
  for table in iterations crashes; do
    cols=$(sqlite3 "$1" "SELECT group_concat(CASE WHEN type = 'REAL'
        THEN printf('printf(''%%!.17g'', %s)', name) ELSE name END, ', ')
        FROM pragma_table_info('$table') WHERE name != 'study_id'")
    sqlite3 -header "$1" "SELECT $cols FROM $table ORDER BY algorithm, mpr_index, iteration"
  done
}

run() {  # run NAME [env...]
  local name=$1
  shift
  env "$@" "$BIN" run "${STUDY[@]}" --db "$T/$name.sqlite" --json "$T/$name.json" \
    > /dev/null 2> "$T/$name.err" || { cat "$T/$name.err" >&2; exit 1; }
  dump "$T/$name.sqlite" > "$T/$name.csv"
}

run native
run masked GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-AVX512F
failed=0
cmp -s "$T/native.json" "$T/masked.json" || { echo "FAIL: summaries differ" >&2; failed=1; }
cmp -s "$T/native.csv" "$T/masked.csv" || { echo "FAIL: records differ" >&2; diff "$T/native.csv" "$T/masked.csv" | head >&2; failed=1; }
if [ -n "$CMP" ]; then
  "$CMP" 2000000 42 > "$T/native.log" || { echo "FAIL: $CMP" >&2; exit 1; }
  GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-AVX512F "$CMP" 2000000 42 > "$T/masked.log" ||
    { echo "FAIL: $CMP" >&2; exit 1; }
  ours() { sed 's/.*DetLog digest //' "$1"; }
  libm() { sed 's/.*libm digest \([0-9a-f]*\).*/\1/' "$1"; }
  [ "$(ours "$T/native.log")" = "$(ours "$T/masked.log")" ] ||
    { echo "FAIL: DetLog differs between libm variants" >&2; failed=1; }
  if [ "$(libm "$T/native.log")" != "$(libm "$T/masked.log")" ]; then
    echo "libm variants: glibc's log differs between its variants, DetLog does not"
  else
    echo "libm variants: glibc's log is the same under both here (no FMA variant on this CPU?)"
  fi
fi
rows=$(wc -l < "$T/native.csv")
[ "$rows" -gt 800 ] || { echo "FAIL: only $rows rows" >&2; failed=1; }
[ $failed = 0 ] && echo "libm variants: $rows record rows and the summary equal with FMA/AVX2 masked"
exit $failed
