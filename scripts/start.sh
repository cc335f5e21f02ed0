#!/usr/bin/env bash
# Sets up and builds PlatoonLab, then serves the dashboard and the REST API on an
# embedded SQLite file. Options after the script name go to `platoonlab serve`
# (defaults: --listen 127.0.0.1:8080 --db platoonlab.sqlite --web web).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
args=("$@")
has() { local o; for o in "${args[@]+"${args[@]}"}"; do [[ "$o" == "$1" || "$o" == "$1="* ]] && return 0; done; return 1; }
has --listen || args+=(--listen 127.0.0.1:8080)
has --db || args+=(--db platoonlab.sqlite)
has --web || args+=(--web web)
exec build/platoonlab serve "${args[@]}"
