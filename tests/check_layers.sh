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

# One perl pass over every file (a shell loop forking per include took a
# minute for the self-test's five checks).
check() {
  local root=$1
  find "$root/simcore" "$root/server" -type f \( -name '*.h' -o -name '*.cc' \) -print0 |
    sort -z | xargs -0 perl -e '
      my $root = shift @ARGV;
      my @layers = qw(simcore study store jobs api http cli);
      my %rank; @rank{@layers} = (0 .. $#layers);
      my $bad = 0;
      for my $file (@ARGV) {
        (my $rel = $file) =~ s/^\Q$root\E\///;
        my $layer;
        if ($rel =~ m{^simcore/}) { $layer = "simcore"; }
        elsif ($rel =~ m{^server/([^/]+)/}) { $layer = $1; }
        else { next; }
        next unless exists $rank{$layer};
        my $rank = $rank{$layer};
        open(my $fh, "<", $file) or die "$file: $!";
        local $/; my $text = <$fh>; close $fh;
        for my $line (split /\n/, $text) {
          next unless $line =~ /^#include *("|<(simcore|study|store|jobs|api|http|cli)\/)/;
          (my $target = $line) =~ s/^#include *["<]([^">]*)[">].*/$1/;
          if ($target =~ /\.\.\//) {
            print STDERR "$rel: \x27$line\x27 climbs out of its folder\n"; $bad = 1; next;
          }
          my ($first) = split /\//, $target;
          my $trank = exists $rank{$first} ? $rank{$first} : -1;
          if ($trank > $rank) {
            print STDERR "$rel: \x27$line\x27 points up: $layer may include only @layers[0 .. $rank]\n";
            $bad = 1;
          }
        }
        if ($layer eq "simcore" && $text =~ /^#include *<(nlohmann\/|sqlite3|httplib)/m) {
          print STDERR "$rel: simcore includes a JSON, SQL or HTTP library\n"; $bad = 1;
        }
        if ($layer ne "store" && $text =~ /^#include *<sqlite3/m) {
          print STDERR "$rel: only store/ includes SQLite\n"; $bad = 1;
        }
        if ($layer ne "http" && $text =~ /^#include *<httplib/m) {
          print STDERR "$rel: only http/ includes cpp-httplib\n"; $bad = 1;
        }
        next if $layer eq "store";
        if ($text =~ /"(SELECT |INSERT INTO |DELETE FROM |UPDATE [a-z_]+ SET )/) {
          print STDERR "$rel: SQL outside store/\n"; $bad = 1;
        }
        # SQL in raw string literals (R"(...)", R"sql(...)sql", across lines).
        while ($text =~ /R"([^(\s]{0,16})\((.*?)\)\1"/gs) {
          if ($2 =~ /\b(SELECT\s|INSERT\s+INTO\s|DELETE\s+FROM\s|UPDATE\s+[a-z_]+\s+SET\s|CREATE\s+(TABLE|INDEX)\s)/) {
            print STDERR "$file: SQL in a raw string outside store/\n"; $bad = 1; last;
          }
        }
      }
      exit($bad ? 1 : 0);' "$root"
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
  echo "check_layers: every include points down the layers (simcore study store jobs api http cli)"
else
  echo "check_layers: includes that point up the layers (above)" >&2
  exit 1
fi
