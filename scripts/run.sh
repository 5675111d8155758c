#!/usr/bin/env bash
# The README's first command: installs what is missing, builds, starts the main job.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
exec build/bin/heatmpc serve "$@"
