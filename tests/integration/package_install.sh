#!/usr/bin/env bash
# The .deb CPack builds (packaging/cpack.cmake) installs into a clean root with dpkg and
# serves from there, as the systemd unit would start it:
#  - its Depends name the Debian package of every shared library the program loads;
#  - the files land where the unit and the program expect them (/usr/bin, the unit,
#    /usr/share/heatmpc with houses, dashboard and chart library, docs);
#  - the unit passes systemd-analyze verify and its hardening scores "OK" offline;
#  - the program, started from the root with the unit's arguments as an unprivileged user
#    (what DynamicUser gives it; as the current user when not run as root), creates its token and database in the state directory,
#    serves health, the dashboard, the chart library and a control step.
# Not covered here: running under systemd itself (this machine's tests have no systemd
# as PID 1), so DynamicUser and the syscall filter are checked by systemd-analyze only.
source "$(dirname "$0")/common.bash"
BUILD=$(cd "$(dirname "$(dirname "$HEATMPC")")" && pwd)
for tool in cpack dpkg dpkg-deb systemd-analyze setpriv; do
  command -v "$tool" >/dev/null || fail "$tool missing: run scripts/install-deps.sh"
done

cpack --config "$BUILD/CPackConfig.cmake" -G DEB -B "$WORK/pkg" > "$WORK/cpack.log" 2>&1 ||
  fail "cpack: $(tail -20 "$WORK/cpack.log")"
DEB=$(ls "$WORK"/pkg/heatmpc_*.deb)

# A clean root: an empty dpkg database, nothing else.
ROOT=$WORK/root
mkdir -p "$ROOT/var/lib/dpkg/info" "$ROOT/var/lib/dpkg/updates"
touch "$ROOT/var/lib/dpkg/status" "$ROOT/var/lib/dpkg/available"
# --force-depends: the root has none of the libraries (they come from this machine, where
# the build found them); --force-script-chrootless: the maintainer scripts see DPKG_ROOT
# and leave systemd alone, as they must inside an image being built.
NOT_ROOT=()
[ "$(id -u)" = 0 ] || NOT_ROOT=(--force-not-root)
dpkg --root="$ROOT" "${NOT_ROOT[@]}" --force-script-chrootless --force-depends -i "$DEB" > "$WORK/dpkg.log" 2>&1 ||
  fail "dpkg -i: $(cat "$WORK/dpkg.log")"
dpkg --root="$ROOT" -s heatmpc | grep -q '^Status: install ok installed' || fail "not installed"
for f in usr/bin/heatmpc usr/lib/systemd/system/heatmpc.service usr/share/heatmpc/houses/bk2020.json \
         usr/share/heatmpc/web-static/index.html usr/share/heatmpc/vendor/uplot/uPlot.iife.min.js \
         usr/share/doc/heatmpc/heatmpc.default usr/share/doc/heatmpc/README.md; do
  [ -e "$ROOT/$f" ] || fail "/$f not installed"
done

# Every library the program loads belongs to a package the .deb depends on.
depends=$(dpkg-deb -f "$DEB" Depends)
ldd "$ROOT/usr/bin/heatmpc" > "$WORK/ldd.txt"
! grep -q 'not found' "$WORK/ldd.txt" || fail "unresolved libraries: $(grep 'not found' "$WORK/ldd.txt")"
needed=$(objdump -p "$ROOT/usr/bin/heatmpc" | awk '/NEEDED/ {print $2}')
for lib in $needed; do
  path=$(awk -v l="$lib" '$1 == l {print $3}' "$WORK/ldd.txt")
  package=$(dpkg -S "$(readlink -f "$path")" 2>/dev/null | head -1 | cut -d: -f1) ||
    package=$(dpkg -S "$path" 2>/dev/null | head -1 | cut -d: -f1)
  [ -n "$package" ] || fail "no package owns $path ($lib)"
  # The package or a name it provides (libspdlog1.10 provides libspdlog1.10-fmt9).
  names="$package $(dpkg-query -W -f='${Provides}' "$package" | tr -d ',' | sed 's/([^)]*)//g')"
  found=""
  for name in $names; do
    if sed 's/, /\n/g' <<<"$depends" | awk '{print $1}' | grep -Fxq "$name"; then found=$name; fi
  done
  [ -n "$found" ] || fail "$lib comes from $package, which Depends lacks: $depends"
done

# The unit: no unknown directive, no missing program (checked against the root's copy).
UNIT=$ROOT/usr/lib/systemd/system/heatmpc.service
grep -q '^ExecStart=/usr/bin/heatmpc serve --data-dir /var/lib/heatmpc' "$UNIT" || fail "ExecStart: $(grep ExecStart "$UNIT")"
grep -q '^DynamicUser=yes' "$UNIT" && grep -q '^StateDirectory=heatmpc' "$UNIT" || fail "DynamicUser/StateDirectory"
mkdir -p "$WORK/unit"
sed "s|/usr/bin/heatmpc|$ROOT/usr/bin/heatmpc|" "$UNIT" > "$WORK/unit/heatmpc.service"
verify=$(systemd-analyze verify "$WORK/unit/heatmpc.service" 2>&1) || fail "systemd-analyze verify: $verify"
[ -z "$verify" ] || fail "systemd-analyze verify: $verify"
security=$(systemd-analyze security --offline=yes --threshold=20 "$WORK/unit/heatmpc.service" 2>&1) ||
  fail "hardening exposure above 2.0: $(tail -3 <<<"$security")"
exposure=$(grep -o 'Overall exposure level for heatmpc.service: [0-9.]*' <<<"$security" | awk '{print $NF}')

# Start it as the unit does, from the root, as a user that owns nothing but the state
# directory (uid 61234, no supplementary groups), on a free loopback port.
STATE=$ROOT/var/lib/heatmpc
mkdir -p "$STATE" && chmod 700 "$STATE"
AS_USER=()
OWNER=$(id -u)
if [ "$(id -u)" = 0 ]; then  # as root: a made-up user, as DynamicUser gives the service
  chown 61234:61234 "$STATE"
  chmod 755 "$WORK"
  AS_USER=(setpriv --reuid=61234 --regid=61234 --clear-groups)
  OWNER=61234
fi
args=$(sed -n 's|^ExecStart=/usr/bin/heatmpc ||p' "$UNIT" | sed "s|/var/lib/heatmpc|$STATE|; s| \$HEATMPC_ARGS||")
unset HEATMPC_TOKEN
: > "$WORK/server.log"
# shellcheck disable=SC2086
"${AS_USER[@]}" "$ROOT/usr/bin/heatmpc" $args \
  --listen 127.0.0.1:0 >>"$WORK/server.log" 2>&1 &
SERVER_PID=$!
for _ in $(seq 1 100); do
  BASE=$(grep -o 'listening on http://[0-9.:]*' "$WORK/server.log" | head -1 | sed 's/listening on //') || true
  [ -n "$BASE" ] && break
  kill -0 "$SERVER_PID" 2>/dev/null || fail "the installed program exited: $(cat "$WORK/server.log")"
  sleep 0.1
done
[ -n "$BASE" ] || fail "the installed program did not listen"
[ "$(stat -c '%u %a' "$STATE/token")" = "$OWNER 600" ] || fail "token: $(stat -c '%u %a' "$STATE/token")"
HEATMPC_TOKEN=$(cat "$STATE/token")
[ -f "$STATE/heatmpc.sqlite" ] || fail "no database in the state directory"
# The version is the project's (CMakeLists.txt), the one the package carries.
version=$(sed -n 's/^project(heatmpc VERSION \([0-9.]*\).*/\1/p' "$(dirname "$0")/../../CMakeLists.txt")
[ -n "$version" ] || fail "no project version in CMakeLists.txt"
api GET /api/v1/health | jq -e --arg v "$version" '.status == "ok" and .version == $v' >/dev/null ||
  fail "health (version $version expected): $(cat "$WORK/body")"
page=$(curl -s "$BASE/")  # the whole body first: grep -q would cut the pipe (pipefail)
grep -qi '<html' <<<"$page" || fail "dashboard page"
[ "$(curl -s -o /dev/null -w '%{http_code}' "$BASE/vendor/uplot/uPlot.iife.min.js")" = 200 ] || fail "chart library"
# The installed service runs like a real house (no --replay): data of today, not of 2021.
now=$(date -u +%s)
today=$((now - now % 900 - 900))
put_forecasts "$today" 24
out=$(api POST "$H/measurements" "$(sample "$today" 20.5)")
[ "$(jq .control_steps_run <<<"$out")" = 1 ] || fail "control step: $out"
api GET "$H/setpoints" | jq -e '.source == "comfort_mpc" or .source == "flex_off"' >/dev/null || fail "setpoints: $(cat "$WORK/body")"
grep -q '"level":"info"' "$WORK/server.log" || fail "not JSON logs as the unit asks"
stop_server
dpkg --root="$ROOT" "${NOT_ROOT[@]}" --force-script-chrootless -r heatmpc > "$WORK/dpkg-r.log" 2>&1 || fail "dpkg -r: $(cat "$WORK/dpkg-r.log")"
[ ! -e "$ROOT/usr/bin/heatmpc" ] || fail "dpkg -r left the program"
[ -f "$STATE/heatmpc.sqlite" ] || fail "dpkg -r removed the data"
echo "package_install: ok ($(basename "$DEB"), $(du -k "$DEB" | cut -f1) kB; Depends: $depends; unit exposure $exposure)"
