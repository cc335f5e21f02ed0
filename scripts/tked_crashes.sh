#!/usr/bin/env bash
# Every TKED crash in the all-ICV platoon (MPR 1) classified, under each
# solver, on the same platoons (docs/reproduction.md section 7):
#   build/tked_corpus crashes 1.0 ITERATIONS SEED tked.algorithm=ALGORITHM
# per crash: the follower's stop at its own maximum deceleration from the
# state when the lead's braking is first observable, against the room the
# lead's hardest stop leaves it (negative slack = unavoidable by physics),
# else a planning failure (with or without a fallback to SD); then the split.
# Usage: scripts/tked_crashes.sh [ITERATIONS] [SEED] [ALGORITHMS...]
#   defaults: 10000 iterations, seed 13, newton and lbfgs.
# Not part of CI: 10,000 iterations take about 2-3 CPU minutes per solver.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="${TKED_CORPUS:-$here/build/tked_corpus}"
iterations="${1:-10000}"
seed="${2:-13}"
shift 2 || shift $# || true
algorithms=("$@")
[ "${#algorithms[@]}" -gt 0 ] || algorithms=(newton lbfgs)
[ -x "$bin" ] || { echo "no $bin (cmake --build build --target tked_corpus)" >&2; exit 2; }
for algorithm in "${algorithms[@]}"; do
  printf '== tked.algorithm=%s: MPR 1, %s iterations, seed %s\n' \
    "$algorithm" "$iterations" "$seed"
  "$bin" crashes 1.0 "$iterations" "$seed" tked.algorithm="$algorithm"
  echo
done
