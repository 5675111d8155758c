#!/usr/bin/env bash
# The layering check (cmake/check_layering.cmake) passes on the source tree and fails, naming
# the file and the edge, on copies of it with one wrong edge each: core including api/,
# core including db/, api including db/, one module including another's internal header, SQLite outside db/.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
CHECK="$ROOT/cmake/check_layering.cmake"
WORK=$(mktemp -d "${TMPDIR:-/tmp}/heatmpc-layering.XXXXXX")
trap 'rm -rf "$WORK"' EXIT

cmake -DROOT="$ROOT" -P "$CHECK" >/dev/null || { echo "FAIL: the source tree breaks the layering" >&2; exit 1; }

expect_rejected() { # expect_rejected FILE LINE EXPECTED-MESSAGE
  local tree="$WORK/tree"
  rm -rf "$tree"
  mkdir -p "$tree"
  cp -r "$ROOT/core" "$ROOT/api" "$ROOT/db" "$ROOT/server" "$tree/"
  [ -d "$ROOT/service" ] && cp -r "$ROOT/service" "$tree/"
  mkdir -p "$(dirname "$tree/$1")"
  printf '%s\n' "$2" >> "$tree/$1"
  if cmake -DROOT="$tree" -P "$CHECK" >"$WORK/out" 2>&1; then
    echo "FAIL: '$2' in $1 was accepted" >&2; exit 1
  fi
  grep -qF "$3" "$WORK/out" || { echo "FAIL: expected '$3' in: $(cat "$WORK/out")" >&2; exit 1; }
}

expect_rejected core/model/multizone_model.h '#include "api/service.h"' \
  "core/model/multizone_model.h: #include api/service.h: core/model may not depend on api"
expect_rejected core/control/control_loop.cc '#include "db/store.h"' "core/control may not depend on db"
expect_rejected core/estimation/multizone_ekf.cc '#include "core/control/comfort_mpc.h"' \
  "core/estimation may not depend on core/control"
expect_rejected core/sim/plant.cc '#include "core/control/internal/flex_problem.h"' \
  "includes another module's internal header"
expect_rejected api/router.cc '#include <sqlite3.h>' "api may not use sqlite"
expect_rejected api/handlers_automation.cc '#include "db/store.h"' \
  "api/handlers_automation.cc: #include db/store.h: api may not depend on db"
expect_rejected core/control/flex_mpc.cc '#include <IpTNLP.hpp>' "core/control may not use coin"
echo "check_layering: ok (the tree passes; 7 wrong edges rejected)"
