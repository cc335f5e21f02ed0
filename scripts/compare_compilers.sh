#!/usr/bin/env bash
# A GCC build and a Clang build give the same records: builds platoonlab with
# clang++ into build-clang/ (Release, ccache when installed) and checks its
# golden digests (tests/cli/golden_digest.sh: records and summaries of every
# algorithm and reading, pinned from the GCC build) against the pinned ones.
# Usage: scripts/compare_compilers.sh [JOBS]    (a clean build takes minutes)
set -eu
cd "$(dirname "$0")/.."
JOBS=${1:-2}
LAUNCHER=()
if command -v ccache > /dev/null; then
  LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B build-clang -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ "${LAUNCHER[@]}" > /dev/null
start=$(date +%s)
cmake --build build-clang -j"$JOBS" --target platoonlab
echo "compare_compilers: clang build took $(( $(date +%s) - start )) s"
bash tests/cli/golden_digest.sh build-clang/platoonlab
echo "compare_compilers: the Clang build's digests equal the pinned (GCC) ones"
