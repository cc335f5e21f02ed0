#!/usr/bin/env bash
# Sets up (Debian packages, npm packages, Chromium), builds, and runs every test:
# the layer and clang-format checks, the GoogleTest suites, the CLI contract, the server against a real process,
# the dashboard's unit tests and its browser test in headless Chromium; then the
# model's tests again under AddressSanitizer and UndefinedBehaviorSanitizer,
# and the libFuzzer harnesses for PLATOONLAB_FUZZ_SECONDS each (default 30)
# (PLATOONLAB_SKIP_SANITIZERS=1 skips both passes).
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/setup.sh --browser
ctest --test-dir build --output-on-failure --timeout 900

if [ "${PLATOONLAB_SKIP_SANITIZERS:-0}" != 1 ]; then
  echo "== simcore, study and jobs tests under ASan + UBSan" >&2
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPLATOONLAB_SANITIZE=ON >&2
  cmake --build build-asan -j"$(nproc)" --target simcore_tests study_tests jobs_tests >&2
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    ctest --test-dir build-asan --output-on-failure -L 'simcore|study|jobs' --timeout 900 \
      -E 'ShapeTest'  # the statistical shape checks run the same code at length: release only

  echo "== libFuzzer harnesses under ASan + UBSan" >&2
  tests/fuzz/run.sh "${PLATOONLAB_FUZZ_SECONDS:-30}"
fi
