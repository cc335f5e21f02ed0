#!/usr/bin/env bash
# The Python client's tests against a real server: ctest's python_client_*
# entries (tests/CMakeLists.txt). Usage: clients/python/tests/run.sh PLATOONLAB [PYTEST ARGS]
# Debian's interpreter and its python3-pytest, whatever python3 comes first on
# PATH; PLATOONLAB_NO_PANDAS=1 in the environment hides pandas from the client.
set -uo pipefail
if [ $# -lt 1 ]; then
  echo "usage: $0 PLATOONLAB_BINARY [PYTEST ARGS]" >&2
  exit 2
fi
export PLATOONLAB_BINARY=$(realpath -- "$1")
shift
cd "$(dirname "$0")/.." || exit 1
export PYTHONDONTWRITEBYTECODE=1
/usr/bin/python3 -m pytest -q -p no:cacheprovider -rs "$@"
rc=$?
if [ "$rc" = 5 ]; then
  echo "run.sh: pytest collected no tests; that is a failure" >&2
  exit 1
fi
exit "$rc"
