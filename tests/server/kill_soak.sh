#!/usr/bin/env bash
# The kill soak's long form: KILLS SIGKILLs (default 50) of a server running
# studies SCALE times longer (default 4), against the release build in build/.
# The bounded form (10 kills, scale 1) runs with the server tests in ctest.
# Usage: tests/server/kill_soak.sh [KILLS] [SCALE] [SEED]
set -euo pipefail
cd "$(dirname "$0")/../.."
cmake --build build --target server_tests platoonlab >&2
export PLATOONLAB_SOAK_KILLS="${1:-50}"
export PLATOONLAB_SOAK_SCALE="${2:-4}"
if [ -n "${3:-}" ]; then export PLATOONLAB_SOAK_SEED="$3"; fi
exec build/server_tests --gtest_filter='KillSoakTest.*'
