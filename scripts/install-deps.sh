#!/usr/bin/env bash
# Installs every build, run and test dependency of heatmpc from Debian's packages.
# clang-15 and libfuzzer-15-dev build the fuzz targets (tests/fuzz/, docs/fuzzing.md);
# llvm-15 brings llvm-symbolizer-15, which gives their findings readable stacks.
# Idempotent: when everything is present it changes nothing and returns quickly.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev
  coinor-libipopt-dev coinor-libbonmin-dev coinor-libcbc-dev coinor-libclp-dev
  libcpp-httplib-dev nlohmann-json3-dev libsqlite3-dev libspdlog-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev
  libmosquitto-dev mosquitto mosquitto-clients
  systemd
  curl jq wrk sqlite3 ccache
  gnuplot-nox
  chromium
  clang-15 libfuzzer-15-dev llvm-15
)
# The dashboard's browser tests and its chart library need Node.js and npm: node 20 comes
# preinstalled on the usual machine; Debian's packages are the fallback when it is missing.
if ! command -v node >/dev/null 2>&1; then packages+=(nodejs); fi
if ! command -v npm >/dev/null 2>&1; then packages+=(npm); fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
else
  echo "install-deps: installing ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# npm packages of the dashboard (uPlot, served by the server under /vendor/uplot/), of
# its browser tests (playwright-core) and of the Node-RED integration test (node-red, 4.1:
# Node-RED 5 needs Node.js 22), exactly as package-lock.json pins them. Runs only
# when node_modules is missing or older than the lock file, so a second run does nothing.
cd "$(dirname "$0")/.."
if [ ! -d node_modules ] || [ package-lock.json -nt node_modules ]; then
  echo "install-deps: npm ci (node_modules missing or older than package-lock.json)"
  npm ci --no-audit --no-fund
  touch node_modules
else
  echo "install-deps: node_modules up to date with package-lock.json"
fi
