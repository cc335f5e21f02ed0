#!/usr/bin/env bash
# The readings x claims matrix of docs/reproduction.md: `platoonlab reproduce`
# under every combination of the three model readings, then one table of
# verdicts (crash_rate reading / any_crash_probability reading) per claim.
# Usage: scripts/reproduction_matrix.sh [OUT_DIR] [ITERATIONS] [TKED_ITERATIONS]
# Not part of CI: at 1000 iterations each reading takes ~30-40 s on 2 quiet cores.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="${PLATOONLAB:-$here/build/platoonlab}"
out="${1:-$here/build/reproduction-matrix}"
iterations="${2:-1000}"
tked_iterations="${3:-1000}"
command -v jq >/dev/null || { echo "needs jq (apt-get install jq)" >&2; exit 2; }
mkdir -p "$out"

# READINGS="actual open_loop 0;commanded hv_model 0" runs only those.
readings=()
if [[ -n "${READINGS:-}" ]]; then
  IFS=';' read -r -a readings <<<"$READINGS"
fi
if [[ ${#readings[@]} -eq 0 ]]; then
  for lights in actual commanded; do
    for prediction in open_loop hv_model; do
      for looming in 0 0.003; do
        readings+=("$lights $prediction $looming")
      done
    done
  done
fi

for r in "${readings[@]}"; do
  read -r lights prediction looming <<<"$r"
  name="lights=$lights,prediction=$prediction,looming=$looming"
  dir="$out/$name"
  if [[ -f "$dir/claims.json" ]]; then continue; fi
  echo "== $name" >&2
  start=$(date +%s.%N)
  "$bin" reproduce --iterations "$iterations" --tked-iterations "$tked_iterations" \
    --set hv.brake_lights="$lights" --set tked.hv_prediction="$prediction" \
    --set hv.looming_threshold_radps="$looming" --out "$dir" >/dev/null
  echo "$(date +%s.%N) - $start" | bc > "$dir/seconds"
done

# One row per reading: the verdict of every claim, "crash_rate/any_crash".
printf '| brake lights | TKED prediction | looming | s |'
for i in $(seq 1 14); do printf ' %s |' "$i"; done
printf ' pass (crash_rate) |\n|---|---|---|---|'
for i in $(seq 1 14); do printf -- '---|'; done
printf -- '---|\n'
for r in "${readings[@]}"; do
  read -r lights prediction looming <<<"$r"
  dir="$out/lights=$lights,prediction=$prediction,looming=$looming"
  [[ -f "$dir/claims.json" ]] || continue
  printf '| %s | %s | %s | %.0f |' "$lights" "$prediction" "$looming" "$(cat "$dir/seconds" 2>/dev/null || echo 0)"
  jq -r '[.claims[] | (.verdict + (if .readings then "/" + .readings.any_crash_probability.verdict else "" end))] | map(" " + . + " |") | join("")' \
    "$dir/claims.json" | tr -d '\n'
  jq -r '[.claims[] | select(.verdict == "pass")] | length | " \(.) |"' "$dir/claims.json"
done
