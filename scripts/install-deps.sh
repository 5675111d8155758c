#!/usr/bin/env bash
# Installs every build, run and test dependency of heatmpc from Debian's packages.
# Idempotent: when everything is present it changes nothing and returns quickly.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev
  coinor-libipopt-dev coinor-libbonmin-dev coinor-libcbc-dev
  libcpp-httplib-dev nlohmann-json3-dev libsqlite3-dev libspdlog-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  curl jq wrk
  gnuplot-nox
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
