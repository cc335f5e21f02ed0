#!/usr/bin/env bash
# Builds the libFuzzer harnesses (clang, ASan + UBSan) into build-fuzz/ and runs
# each for SECONDS (default 30) from its seed corpus tests/fuzz/<name>/.
# A crash, a leak, undefined behaviour or a failed property fails the run; the
# input that did it is kept as build-fuzz/artifacts/<name>/crash-*, to replay
# with: build-fuzz/fuzz_<name> build-fuzz/artifacts/<name>/crash-...
# Usage: tests/fuzz/run.sh [SECONDS] [NAME...]   (prints execs/s per harness)
set -euo pipefail
cd "$(dirname "$0")/../.."

seconds="${1:-30}"
shift || true
names=("$@")
if [ "${#names[@]}" = 0 ]; then
  names=(study_request query router summary_json record_codec)
fi

launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
# Line tables only: a crash's stack still names file and line.
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only -DNDEBUG" \
  -DCMAKE_CXX_COMPILER=clang++ -DPLATOONLAB_FUZZ=ON "${launcher[@]}" >&2
targets=()
for n in "${names[@]}"; do targets+=("fuzz_$n"); done
cmake --build build-fuzz -j"$(nproc)" --target "${targets[@]}" >&2

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
# One harness per core at a time (each libFuzzer process is single-threaded).
jobs="${PLATOONLAB_FUZZ_JOBS:-$(nproc)}"
run_one() {
  local n="$1"
  local work="build-fuzz/corpus/$n"   # new inputs land here; the seeds stay as committed
  local art="build-fuzz/artifacts/$n"
  mkdir -p "$work" "$art"
  if build-fuzz/"fuzz_$n" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
       -print_final_stats=1 -artifact_prefix="$art/" "$work" "tests/fuzz/$n" \
       >"build-fuzz/fuzz_$n.log" 2>&1; then
    echo ok >"build-fuzz/fuzz_$n.status"
  else
    echo FAILED >"build-fuzz/fuzz_$n.status"
  fi
}
running=0
for n in "${names[@]}"; do
  echo "== fuzz_$n for ${seconds}s" >&2
  run_one "$n" &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then wait -n || true; running=$((running - 1)); fi
done
wait

summary=()
failed=0
for n in "${names[@]}"; do
  log="build-fuzz/fuzz_$n.log"
  status=$(cat "build-fuzz/fuzz_$n.status")
  if [ "$status" != ok ]; then
    failed=1
    echo "== fuzz_$n FAILED; the end of $log:" >&2
    tail -n 60 "$log" >&2
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  took=$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  rate="?"
  if [ -n "${runs:-}" ] && [ -n "${took:-}" ] && [ "$took" -gt 0 ]; then rate=$((runs / took)); fi
  summary+=("$(printf '%-14s %-6s %10s runs %8s execs/s  cov %s' "$n" "$status" "${runs:-?}" "$rate" "${cov:-?}")")
done
echo "== fuzzing, ${seconds}s each, $jobs at a time (ASan + UBSan):"
printf '%s\n' "${summary[@]}"
exit "$failed"
