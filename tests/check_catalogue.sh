#!/usr/bin/env bash
# The algorithm catalogue (simcore/catalogue.h, simcore/src/catalogue.cc) is
# the one table that lists the ICV algorithms: this fails when a switch over
# algorithms, a comparison with one of them, or a hard-coded list of them
# (of enum values or of names) appears anywhere else in simcore/ or server/
# (code only: comments may name them).
# Exempt: the catalogue itself, the enum's own definition (types.h), and the
# paper's design and findings, which name the paper's four algorithms
# (study/claims.cc, cli/reproduce_command.cc).
#   tests/check_catalogue.sh [ROOT]      check the tree at ROOT (default: the repo)
#   tests/check_catalogue.sh --self-test inject a switch, a comparison and a
#                                        list into a copy and check that each
#                                        is caught
set -uo pipefail

names='(DB|SD|SMC|TKED)'
alg='(simcore::)?Algorithm::k[A-Z]+'
pattern="case +${alg}|[=!]= *${alg}|${alg} *[=!]=|${alg} *, *${alg}|\"${names}\" *, *\"${names}\""

check() {
  local root=$1 hits
  hits=$(cd "$root" && find simcore server -type f \( -name '*.h' -o -name '*.cc' \) \
           -not -path simcore/src/catalogue.cc \
           -not -path simcore/include/simcore/types.h \
           -not -path server/study/claims.cc \
           -not -path server/cli/reproduce_command.cc -print0 | sort -z |
         xargs -0 perl -ne 'BEGIN { $p = shift } my $code = $_; $code =~ s{//.*}{};
           print "$ARGV:$.: $_" if $code =~ /$p/; close ARGV if eof' "$pattern")
  if [ -n "$hits" ]; then
    echo "$hits" >&2
    echo "check_catalogue: algorithms listed or switched on outside the catalogue (above); read simcore::AlgorithmCatalogue() / AlgorithmInfoOf() instead" >&2
    return 1
  fi
  return 0
}

if [ "${1:-}" = --self-test ]; then
  here=$(cd "$(dirname "$0")/.." && pwd)
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  cp -r "$here/simcore" "$here/server" "$tmp/"
  check "$tmp" 2>/dev/null || { echo "check_catalogue: the clean tree fails" >&2; exit 1; }
  target=$tmp/server/jobs/chunk.cc
  cp "$target" "$tmp/orig"
  for inject in \
      '    case simcore::Algorithm::kTKED: return 8;' \
      '  if (algorithm == simcore::Algorithm::kSMC) return 1;' \
      'const simcore::Algorithm kFast[] = {simcore::Algorithm::kDB, simcore::Algorithm::kSD};' \
      'const char* kNames[] = {"DB", "SD", "SMC", "TKED"};'; do
    cp "$tmp/orig" "$target"
    printf '%s\n' "$inject" >>"$target"
    if check "$tmp" 2>/dev/null; then
      echo "check_catalogue: '$inject' was not caught" >&2; exit 1
    fi
  done
  echo "check_catalogue: self-test passed (clean tree passes; a switch, a comparison and lists of algorithms outside the catalogue fail)"
  exit 0
fi

root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
if check "$root"; then
  echo "check_catalogue: algorithms are listed only by the catalogue"
else
  exit 1
fi
