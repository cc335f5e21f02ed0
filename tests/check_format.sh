#!/usr/bin/env bash
# The C++ tree stays as clang-format (.clang-format: Google) writes it.
# Fails listing the files that differ; `clang-format -i FILE` fixes one.
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files -- '*.h' '*.cc' 2>/dev/null ||
                     find simcore server tests bench -name '*.h' -o -name '*.cc')
log=$(mktemp)
trap 'rm -f "$log"' EXIT
if clang-format --dry-run -Werror "${files[@]}" 2>"$log"; then
  echo "check_format: ${#files[@]} C++ files as clang-format writes them"
else
  grep -oE '^[^:]+\.(h|cc)' "$log" | sort -u | sed 's/^/not formatted: /' >&2
  exit 1
fi
