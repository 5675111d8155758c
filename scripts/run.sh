#!/usr/bin/env bash
# The README's first command: installs what is missing, builds, starts the server with the
# demo plant simulation feeding it (pass more `heatmpc serve` options after it).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
exec build/bin/heatmpc serve --demo "$@"
