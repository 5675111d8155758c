#!/usr/bin/env bash
# The installed program runs from any prefix: `cmake --install` into a temporary prefix,
# move the prefix elsewhere, then serve the default house and its dashboard from there and
# simulate a named scenario from the installed data. No path of the source tree is used.
source "$(dirname "$0")/common.bash"
build_dir=$(cd "$(dirname "$HEATMPC")/.." && pwd)
cmake --install "$build_dir" --prefix "$WORK/first" >"$WORK/install.log" 2>&1 ||
  fail "cmake --install: $(tail -5 "$WORK/install.log")"
mv "$WORK/first" "$WORK/moved"
HEATMPC="$WORK/moved/bin/heatmpc"
[ -x "$HEATMPC" ] || fail "no installed binary"
for f in share/heatmpc/houses/bk2020.json share/heatmpc/web-static/index.html \
         share/heatmpc/vendor/uplot/uPlot.iife.min.js share/heatmpc/data/README.md; do
  [ -f "$WORK/moved/$f" ] || fail "not installed: $f"
done
if grep -q "$(cd "$(dirname "$0")/../.." && pwd)" "$HEATMPC"; then
  fail "the installed binary names the source tree"
fi

cd "$WORK"  # nothing relative to the source tree either
start_server
api GET /api/v1/houses | jq -e '.[0].id == "default" and (.[0].rooms | length == 11)' >/dev/null ||
  fail "the installed default house: $(cat "$WORK/body")"
page=$(curl -sf "$BASE/")  # whole body first: grep -q would cut the pipe (pipefail)
grep -qi '<html' <<<"$page" || fail "no dashboard page from the moved prefix"
code=$(curl -s -o /dev/null -w '%{http_code}' "$BASE/vendor/uplot/uPlot.iife.min.js")
[ "$code" = 200 ] || fail "uPlot from the moved prefix: HTTP $code"
code=$(curl -s -o /dev/null -w '%{http_code}' "$BASE/static/app.js")
[ "$code" = 200 ] || fail "the dashboard's script from the moved prefix: HTTP $code"
stop_server

out=$("$HEATMPC" simulate --controller rbc --scenario dtu-2021-01 --days 1 2>"$WORK/sim.err") ||
  fail "simulate from the moved prefix: $(cat "$WORK/sim.err")"
grep -q "DTU Lyngby" "$WORK/sim.err" || fail "the scenario did not use the installed data: $(cat "$WORK/sim.err")"
# A data folder without the scenario's files is an error naming the file, not synthetic data.
mkdir -p "$WORK/empty"
if "$HEATMPC" simulate --controller rbc --scenario thesis --days 1 --data-dir "$WORK/empty" \
     >/dev/null 2>"$WORK/missing.err"; then
  fail "the thesis scenario ran without its data"
fi
grep -q "DNK_Copenhagen.061800_IWEC.epw (not found)" "$WORK/missing.err" ||
  fail "missing data message: $(cat "$WORK/missing.err")"
echo "install_moved_prefix: ok"
