#!/usr/bin/env bash
# The layers' rule, over the sources: simcore < study < store < jobs < api <
# http < cli, includes point down (or sideways, within a layer), never up.
# Also: simcore includes no JSON, SQL or HTTP library; only store/ includes
# SQLite and holds SQL (in plain or raw string literals); only http/
# includes cpp-httplib; no include climbs out of its folder ("../"). A layer
# included with angle brackets (<api/problem.h>) counts like one in quotes.
#   tests/check_layers.sh [ROOT]     check the tree at ROOT (default: the repo)
#   tests/check_layers.sh --self-test  inject violations into a copy (upward
#                                      includes in quotes and in angle
#                                      brackets, SQL in a raw string) and
#                                      check that each is caught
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
      target=$(sed -E 's/^#include *["<]([^">]*)[">].*/\1/' <<<"$line")
      if [[ "$target" == *../* ]]; then
        echo "$rel: '$line' climbs out of its folder" >&2; bad=1; continue
      fi
      trank=$(rank_of "${target%%/*}")
      if [ "$trank" -gt "$rank" ]; then
        echo "$rel: '$line' points up: $layer may include only ${layers[*]:0:$((rank + 1))}" >&2
        bad=1
      fi
    done < <(grep -E '^#include *("|<(simcore|study|store|jobs|api|http|cli)/)' "$file")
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
  # SQL in raw string literals (R"(...)", R"sql(...)sql", across lines)
  # outside store/: one pass over every file.
  find "$root/simcore" "$root/server" -type f \( -name '*.h' -o -name '*.cc' \) \
      -not -path "$root/server/store/*" -print0 | sort -z |
    xargs -0 perl -0777 -ne '
      while (/R"([^(\s]{0,16})\((.*?)\)\1"/gs) {
        if ($2 =~ /\b(SELECT\s|INSERT\s+INTO\s|DELETE\s+FROM\s|UPDATE\s+[a-z_]+\s+SET\s|CREATE\s+(TABLE|INDEX)\s)/) {
          print STDERR "$ARGV: SQL in a raw string outside store/\n"; $bad = 1; last;
        }
      }
      END { exit($bad ? 1 : 0) }' || bad=1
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
  sed -i '1d' "$tmp/simcore/src/models.cc"
  sed -i '1i #include <api/problem.h>' "$tmp/server/study/clock.cc"
  if check "$tmp" 2>/dev/null; then
    echo "check_layers: an upward include in angle brackets (study -> api) was not caught" >&2; exit 1
  fi
  sed -i '1d' "$tmp/server/study/clock.cc"
  printf '%s\n' 'constexpr const char* kSql = R"sql(' '  SELECT id FROM studies)sql";' >>"$tmp/server/jobs/chunk.cc"
  if check "$tmp" 2>/dev/null; then
    echo "check_layers: SQL in a raw string outside store/ was not caught" >&2; exit 1
  fi
  echo "check_layers: self-test passed (clean tree passes; upward includes, in quotes or angle brackets, and SQL in a raw string fail)"
  exit 0
fi

root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
if check "$root"; then
  echo "check_layers: every include points down the layers (${layers[*]})"
else
  echo "check_layers: includes that point up the layers (above)" >&2
  exit 1
fi
