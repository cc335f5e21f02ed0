#!/usr/bin/env bash
# The layers' rule, over the sources: simcore < study < store < jobs < api <
# http < cli, includes point down (or sideways, within a layer), never up.
# Also: simcore includes no JSON, SQL or HTTP library; only store/ includes
# SQLite and holds SQL; only http/ includes cpp-httplib; no include climbs
# out of its folder ("../").
#   tests/check_layers.sh [ROOT]     check the tree at ROOT (default: the repo)
#   tests/check_layers.sh --self-test  inject an upward include into a copy and
#                                      check that it is caught
set -uo pipefail

layers=(simcore study store jobs api http cli)
rank_of() {
  local i
  for i in "${!layers[@]}"; do
    [ "${layers[$i]}" = "$1" ] && { echo "$i"; return; }
  done
  echo -1
}

check() {
  local root=$1 bad=0 file layer rank line target trank
  while IFS= read -r file; do
    rel=${file#"$root"/}
    case "$rel" in
      simcore/*) layer=simcore ;;
      server/*/*) layer=${rel#server/}; layer=${layer%%/*} ;;
      *) continue ;;
    esac
    rank=$(rank_of "$layer")
    [ "$rank" -ge 0 ] || continue
    while IFS= read -r line; do
      target=$(sed -E 's/^#include *"([^"]*)".*/\1/' <<<"$line")
      if [[ "$target" == *../* ]]; then
        echo "$rel: '$line' climbs out of its folder" >&2; bad=1; continue
      fi
      trank=$(rank_of "${target%%/*}")
      if [ "$trank" -gt "$rank" ]; then
        echo "$rel: '$line' points up: $layer may include only ${layers[*]:0:$((rank + 1))}" >&2
        bad=1
      fi
    done < <(grep -E '^#include *"' "$file")
    if [ "$layer" = simcore ] && grep -qE '^#include *<(nlohmann/|sqlite3|httplib)' "$file"; then
      echo "$rel: simcore includes a JSON, SQL or HTTP library" >&2; bad=1
    fi
    if [ "$layer" != store ] && grep -qE '^#include *<sqlite3' "$file"; then
      echo "$rel: only store/ includes SQLite" >&2; bad=1
    fi
    if [ "$layer" != http ] && grep -qE '^#include *<httplib' "$file"; then
      echo "$rel: only http/ includes cpp-httplib" >&2; bad=1
    fi
    if [ "$layer" != store ] && grep -qE '"(SELECT |INSERT INTO |DELETE FROM |UPDATE [a-z_]+ SET )' "$file"; then
      echo "$rel: SQL outside store/" >&2; bad=1
    fi
  done < <(find "$root/simcore" "$root/server" -type f \( -name '*.h' -o -name '*.cc' \) | sort)
  return $bad
}

if [ "${1:-}" = --self-test ]; then
  here=$(cd "$(dirname "$0")/.." && pwd)
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  cp -r "$here/simcore" "$here/server" "$tmp/"
  check "$tmp" 2>/dev/null || { echo "check_layers: the clean tree fails" >&2; exit 1; }
  sed -i '1i #include "api/handlers.h"' "$tmp/server/store/sqlite.cc"
  if check "$tmp" 2>/dev/null; then
    echo "check_layers: an upward include (store -> api) was not caught" >&2; exit 1
  fi
  sed -i '1d' "$tmp/server/store/sqlite.cc"
  sed -i '1i #include "jobs/chunk.h"' "$tmp/simcore/src/models.cc"
  if check "$tmp" 2>/dev/null; then
    echo "check_layers: an upward include (simcore -> jobs) was not caught" >&2; exit 1
  fi
  echo "check_layers: self-test passed (clean tree passes, upward includes fail)"
  exit 0
fi

root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
if check "$root"; then
  echo "check_layers: every include points down the layers (${layers[*]})"
else
  echo "check_layers: includes that point up the layers (above)" >&2
  exit 1
fi
