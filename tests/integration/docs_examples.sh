#!/usr/bin/env bash
# Every shell block a user would paste from README.md or docs/*.md runs as written (issues 24
# and 25). A fenced block right after a line
#   <!-- example: NAME [server] [mqtt] [days=N] -->
# is extracted and run by bash under `set -euo pipefail`, from a folder that looks like the
# repository's (build/bin/heatmpc is the binary under test; examples/, houses/, data/,
# scripts/ are the repository's; docs/results/ is empty, so a block that writes figures
# there leaves the repository alone). What is changed, and only this:
#  - port 8080 becomes a free one (a developer's demo may hold 8080);
#  - `server`: a server with the default house runs on that port before the block (no
#    --replay: a house's clock is the wall clock, as for a new user), with HEATMPC_TOKEN set;
#  - `mqtt`: also a mosquitto broker on a free port, the server bridged to it, and
#    mosquitto_pub/mosquitto_sub pointed at it. Nothing may arrive on heatmpc/+/error and
#    every command published must be answered on heatmpc/+/result;
#  - `days=N`: `--days M` becomes `--days N` (a 7-day simulation in the docs runs 1 day here).
# Every curl must succeed: a `curl` first on the PATH runs the real one with --fail-with-body.
# A shell block the check would miss fails it: a fence tagged sh/bash/shell, or an untagged one
# whose first line is a command (heatmpc, curl, mosquitto_*, a loop, VAR=$(...)), without the
# marker. Output and synopses are tagged `text` or `json`, or are plainly not commands.
set -euo pipefail
HEATMPC=${1:?usage: $0 path/to/heatmpc}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
HEATMPC=$(cd "$(dirname "$HEATMPC")" && pwd)/$(basename "$HEATMPC")
WORK=$(mktemp -d "${TMPDIR:-/tmp}/heatmpc-docs.XXXXXX")
PIDS=()
cleanup() {
  for pid in "${PIDS[@]}"; do kill "$pid" 2>/dev/null || true; done
  pkill -f -- "--data-dir $WORK/" 2>/dev/null || true
  rm -rf "$WORK"
}
trap cleanup EXIT
unset HEATMPC_TOKEN
fail() { echo "FAIL: $*"; exit 1; }
free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }

# 1. Extract. The manifest has one line per marked block: index, name, source, options.
mkdir "$WORK/blocks" "$WORK/bin"
(cd "$ROOT" && awk -v dir="$WORK/blocks" '
  FNR == 1 { want = 0; inside = 0 }
  /^<!-- example: [a-z0-9-]+( [a-z0-9=]+)* -->$/ {
    name = $3; opts = ""
    for (i = 4; i < NF; i++) opts = opts " " $i
    want = 1; next
  }
  !inside && /^```/ {
    tag = substr($0, 4); inside = 1; first = ""
    if (want) { n++; file = sprintf("%s/%03d-%s.sh", dir, n, name)
                printf "%03d %s %s:%d%s\n", n, name, FILENAME, FNR, opts > (dir "/manifest") }
    else file = ""
    marked = want; want = 0; start = FNR; next
  }
  inside && /^```/ {
    inside = 0
    if (!marked && (tag ~ /^(sh|bash|shell)$/ ||
                    (tag == "" && first ~ /^(\.\/)?(build\/bin\/)?(heatmpc|curl|mosquitto_pub|mosquitto_sub) |^for |^[A-Z_]+=\$\(/)))
      printf "%s:%d\n", FILENAME, start > (dir "/unmarked")
    next
  }
  inside { if (first == "") first = $0; if (file != "") print > file; next }
  { want = 0 }
' README.md docs/*.md)
if [ -s "$WORK/blocks/unmarked" ]; then
  fail "shell blocks without an '<!-- example: NAME -->' marker (mark them, or tag output as text):
$(cat "$WORK/blocks/unmarked")"
fi
[ -s "$WORK/blocks/manifest" ] || fail "no example block in README.md or docs/: the check would check nothing"
grep -q ' README.md:' "$WORK/blocks/manifest" || fail "README.md has no example block"

# 2. The folder the blocks run in, and the wrappers on the PATH.
TREE=$WORK/tree
mkdir -p "$TREE/build/bin" "$TREE/docs/results"
ln -s "$HEATMPC" "$TREE/build/bin/heatmpc"
for d in examples houses data scripts web-static; do ln -s "$ROOT/$d" "$TREE/$d"; done
cat > "$WORK/bin/curl" <<'EOF'
#!/usr/bin/env bash
exec /usr/bin/curl --fail-with-body "$@"
EOF
chmod +x "$WORK/bin/curl"

server_pid=""
broker_pid=""
start_server() { # start_server NAME PORT [MQTT_PORT]
  local data=$WORK/server-$1 args=(serve --listen "127.0.0.1:$2" --data-dir "$WORK/server-$1/")
  [ -n "${3-}" ] && args+=(--mqtt-host 127.0.0.1 --mqtt-port "$3")
  mkdir "$data"
  HEATMPC_TOKEN=docs-token "$HEATMPC" "${args[@]}" > "$data.log" 2>&1 &
  server_pid=$!
  PIDS+=("$server_pid")
  for _ in $(seq 1 100); do
    /usr/bin/curl -sf "http://127.0.0.1:$2/api/v1/health" > /dev/null && return 0
    kill -0 "$server_pid" 2>/dev/null || fail "server for '$1' exited: $(tail -20 "$data.log")"
    sleep 0.1
  done
  fail "server for '$1' did not start"
}
start_broker() { # start_broker PORT
  printf 'listener %s 127.0.0.1\nallow_anonymous true\nuser %s\n' "$1" "$(id -un)" > "$WORK/mosquitto.conf"
  mosquitto -c "$WORK/mosquitto.conf" > "$WORK/mosquitto.log" 2>&1 &
  broker_pid=$!
  PIDS+=("$broker_pid")
  for _ in $(seq 1 100); do
    mosquitto_pub -h 127.0.0.1 -p "$1" -t docs-test/ping -m x 2> /dev/null && return 0
    sleep 0.1
  done
  fail "mosquitto did not start: $(cat "$WORK/mosquitto.log")"
}
stop_all() {
  for pid in $server_pid $broker_pid; do kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; done
  server_pid=""
  broker_pid=""
}

# 3. Run each block.
count=0
while read -r index name source opts_line; do
  read -r -a opts <<< "${opts_line:-}"
  block=$WORK/blocks/$index-$name.sh
  port=$(free_port)
  sed_args=(-e "s#127\.0\.0\.1:8080#127.0.0.1:$port#g" -e "s#localhost:8080#localhost:$port#g"
            -e "s#mktemp -d)#mktemp -d $WORK/data.XXXXXX)/#")
  env_args=(PATH="$WORK/bin:$PATH")
  mqtt_port=""
  for opt in "${opts[@]}"; do
    case $opt in
      server) ;;
      mqtt) mqtt_port=$(free_port) ;;
      days=*) sed_args+=(-e "s#--days [0-9][0-9]*#--days ${opt#days=}#g") ;;
      *) fail "$source: unknown example option '$opt'" ;;
    esac
  done
  sed "${sed_args[@]}" "$block" > "$WORK/$index.run.sh"
  if [[ " ${opts[*]} " == *" server "* || -n "$mqtt_port" ]]; then
    if [ -n "$mqtt_port" ]; then
      start_broker "$mqtt_port"
      # Point the user's mosquitto_pub/sub at the test broker (the docs say -h 127.0.0.1).
      for tool in mosquitto_pub mosquitto_sub; do
        printf '#!/usr/bin/env bash\nexec /usr/bin/%s -p %s "$@"\n' "$tool" "$mqtt_port" > "$WORK/bin/$tool"
        chmod +x "$WORK/bin/$tool"
      done
      /usr/bin/mosquitto_sub -h 127.0.0.1 -p "$mqtt_port" -v -t 'heatmpc/+/error' > "$WORK/$index.errors" 2>&1 &
      PIDS+=("$!")
      /usr/bin/mosquitto_sub -h 127.0.0.1 -p "$mqtt_port" -v -t 'heatmpc/+/result' > "$WORK/$index.results" 2>&1 &
      PIDS+=("$!")
    fi
    start_server "$index-$name" "$port" "$mqtt_port"
    env_args+=(HEATMPC_TOKEN=docs-token)
  fi
  echo "docs_examples: running '$name' from $source${opts_line:+ (${opts_line# })} ($(wc -l < "$block") lines)"
  if ! (cd "$TREE" && env "${env_args[@]}" timeout 600 bash -euo pipefail "$WORK/$index.run.sh" \
          > "$WORK/$index.out" 2>&1); then
    echo "FAIL: block '$name' ($source) failed; its output:"
    tail -40 "$WORK/$index.out"
    [ -f "$WORK/server-$index-$name.log" ] && tail -20 "$WORK/server-$index-$name.log"
    exit 1
  fi
  if [ -n "$mqtt_port" ]; then
    published=$(grep -c 'mosquitto_pub' "$block" || true)
    for _ in $(seq 1 50); do
      [ "$(wc -l < "$WORK/$index.results")" -ge "$published" ] && break
      sleep 0.1
    done
    [ ! -s "$WORK/$index.errors" ] || fail "block '$name' ($source): heatmpc answered on the error topic: $(cat "$WORK/$index.errors")"
    [ "$(wc -l < "$WORK/$index.results")" -ge "$published" ] ||
      fail "block '$name' ($source): $published command(s) published, $(wc -l < "$WORK/$index.results") answered on the result topic"
    rm -f "$WORK/bin/mosquitto_pub" "$WORK/bin/mosquitto_sub"
  fi
  stop_all
  count=$((count + 1))
done < "$WORK/blocks/manifest"
echo "docs_examples: ok ($count block(s) from README.md and docs/)"

# 4. Commands that are not run (benchmark and campaign reproductions, synopses, inline
# `heatmpc ...` in prose) name only subcommands and options heatmpc has: each is checked against
# `heatmpc <subcommand> --help`, so a renamed flag fails here instead of in a reader's shell.
# Indented (4-space) lines and their backslash continuations, and inline code spans.
(cd "$ROOT" && awk '
  /^```/ { fenced = !fenced; next }
  fenced { next }
  cont { line = line " " $0; if ($0 !~ /\\$/) { print FILENAME ":" start ": " line; cont = 0 }; next }
  /^    (\.\/)?(build\/bin\/)?heatmpc [a-z]/ {
    line = $0; start = FNR
    if ($0 ~ /\\$/) cont = 1; else print FILENAME ":" start ": " line
    next
  }
  {
    rest = $0
    while (match(rest, /`(\.\/)?(build\/bin\/)?heatmpc [a-z][^`]*`/)) {
      print FILENAME ":" FNR ": " substr(rest, RSTART + 1, RLENGTH - 2)
      rest = substr(rest, RSTART + RLENGTH)
    }
  }
' README.md docs/*.md) > "$WORK/commands"
bad=()
checked=0
declare -A help_cache
while IFS= read -r entry; do
  where=${entry%%: *}
  cmd=${entry#*: }
  cmd=${cmd//\\/ }
  read -r -a words <<< "$cmd"
  sub=()
  for word in "${words[@]:1}"; do
    [[ $word =~ ^[a-z][a-z-]*$ ]] || break
    sub+=("$word")
  done
  key="${sub[*]}"
  if [ -z "${help_cache[$key]+x}" ]; then
    help_cache[$key]=$("$HEATMPC" "${sub[@]}" --help 2>&1) || { bad+=("$where: 'heatmpc $key' is no subcommand"); continue; }
  fi
  for word in "${words[@]}"; do
    [[ $word =~ ^\[?(--[a-z][a-z0-9-]*) ]] || continue
    flag=${BASH_REMATCH[1]}
    grep -qE -- "(^|[ ,])$flag([ =,]|$)" <<< "${help_cache[$key]}" ||
      bad+=("$where: 'heatmpc $key' has no option $flag")
  done
  checked=$((checked + 1))
done < "$WORK/commands"
[ "${#bad[@]}" = 0 ] || fail "command lines in the docs that heatmpc would refuse:
$(printf '  %s\n' "${bad[@]}")"
[ "$checked" -gt 0 ] || fail "no heatmpc command line found in the docs: the check would check nothing"
echo "docs_examples: ok ($checked command line(s) in README.md and docs/ name only options heatmpc has)"
