#!/usr/bin/env bash
# Sets up (Debian packages, npm packages, Chromium), builds, and runs every test:
# the layer and clang-format checks, the GoogleTest suites, the CLI contract, the server against a real process,
# the dashboard's unit tests and its browser test in headless Chromium; then the
# model's tests again under AddressSanitizer and UndefinedBehaviorSanitizer,
# the libFuzzer harnesses for PLATOONLAB_FUZZ_SECONDS each (default 30), and the
# jobs and server tests against a platoonlab built with ThreadSanitizer
# (PLATOONLAB_SKIP_SANITIZERS=1 skips these three passes). The kill soak's
# bounded form is one of the server tests; tests/server/kill_soak.sh is its
# long form.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/setup.sh --browser
# The tests that measure the server's latency, threads and memory (label
# server) run one at a time; the rest (the model's statistics, the lint
# scripts, the CLI, the dashboard, the Python client and the Slurm cluster, whose
# waits are bounds, not measurements) three at a time.
ctest --test-dir build --output-on-failure --timeout 900 -LE server -j3
ctest --test-dir build --output-on-failure --timeout 900 -L server

if [ "${PLATOONLAB_SKIP_SANITIZERS:-0}" != 1 ]; then
  echo "== simcore, study and jobs tests under ASan + UBSan" >&2
  # Line tables only (-g1): a report still names file and line, and full debug
  # information is about a third of a sanitizer build's compile time.
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPLATOONLAB_SANITIZE=ON \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" >&2
  cmake --build build-asan -j"$(nproc)" --target simcore_tests study_tests jobs_tests >&2
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    ctest --test-dir build-asan --output-on-failure -L 'simcore|study|jobs' --timeout 900 \
      -E 'ShapeTest|TkedNewtonStudyTest'  # the statistical checks (shapes, newton against lbfgs) run the same code at length: release only

  echo "== libFuzzer harnesses under ASan + UBSan" >&2
  tests/fuzz/run.sh "${PLATOONLAB_FUZZ_SECONDS:-30}"

  echo "== jobs and server tests under TSan" >&2
  cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPLATOONLAB_SANITIZE=thread \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" >&2
  cmake --build build-tsan -j"$(nproc)" --target jobs_tests server_tests platoonlab >&2
  # A report fails the test that made it: the test binary's own by its exit
  # code, the server's by ServerProcess finding it in the server's log.
  # One suppression, for the uninstrumented httplib library (tests/tsan.supp
  # says why). Not under TSan, being minutes of the same code
  # at 5-20x the cost: the kill soak (sized for release chunk times,
  # tests/server/kill_soak_test.cc) and ResumeTest (a study sized to be caught
  # mid-run by kill -9, then the CLI's run of it; HardeningTest's SIGTERM case
  # resumes a study under TSan), and the test growing a partial summary into
  # the whole one (SummaryOfARunningStudyIsPartial runs).
  TSAN_OPTIONS="halt_on_error=1:exitcode=66:second_deadlock_stack=1:suppressions=$PWD/tests/tsan.supp" \
    ctest --test-dir build-tsan --output-on-failure -L 'jobs|server' --timeout 900 \
      -E 'KillSoakTest|ResumeTest|PartialSummariesGrowIntoTheCliDocument'
fi
