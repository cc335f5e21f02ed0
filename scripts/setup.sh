#!/usr/bin/env bash
# Installs everything PlatoonLab needs on Debian 12 (idempotent), then configures
# and builds into build/. Usage: scripts/setup.sh [--no-build] [--browser]
#   --browser  also installs Debian's Chromium for the dashboard's browser tests.
set -euo pipefail
cd "$(dirname "$0")/.."

want_build=1
want_browser=0
for arg in "$@"; do
  case "$arg" in
    --no-build) want_build=0 ;;
    --browser) want_browser=1 ;;
    *) echo "setup.sh: unknown option '$arg' (valid: --no-build, --browser)" >&2; exit 2 ;;
  esac
done

debs=(build-essential cmake ninja-build pkg-config libeigen3-dev libnlopt-cxx-dev
      libnlopt-dev libcpp-httplib-dev nlohmann-json3-dev libsqlite3-dev sqlite3
      libgtest-dev libssl-dev zlib1g-dev clang-format nodejs npm
      nginx openssl slurm-wlm munge curl  # nginx, openssl: the proxy tests (deploy/nginx/platoonlab.conf);
      # slurm-wlm, munge: the Slurm executor's test cluster
      jq clang libclang-rt-14-dev llvm  # jq: scripts/reproduction_matrix.sh; clang + libFuzzer
      # runtime + llvm-symbolizer: tests/fuzz/
      python3-pytest python3-pandas python3-matplotlib python3-venv python3-pip)  # clients/python's
      # tests, its example and its venv install
if [ "$want_browser" = 1 ]; then debs+=(chromium); fi

missing=()
for p in "${debs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# node/npm may come from outside Debian's packages (an image's own Node.js).
if command -v node >/dev/null && command -v npm >/dev/null; then
  filtered=()
  for p in "${missing[@]}"; do [[ "$p" == nodejs || "$p" == npm ]] || filtered+=("$p"); done
  missing=("${filtered[@]+"${filtered[@]}"}")
fi
if [ "${#missing[@]}" -gt 0 ]; then
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
  echo "setup: installing ${missing[*]}" >&2
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

# Front-end libraries (pinned by web/package-lock.json), served by our own server.
if [ -f web/package-lock.json ]; then
  if [ ! -d web/node_modules ] || [ web/package-lock.json -nt web/node_modules/.package-lock.json ]; then
    (cd web && npm ci --no-audit --no-fund --loglevel=error >&2)
  fi
fi

if [ "$want_build" = 1 ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" >&2
  cmake --build build -j"$(nproc)" >&2
fi
