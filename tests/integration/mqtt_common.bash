# Shared by tests/integration/mqtt_*.sh (source after common.bash): Debian's mosquitto
# broker on a free loopback port in the test's folder, and mosquitto_pub/mosquitto_sub.
BROKER_PID=""
BROKER_PORT=""
BROKER_CONF="$WORK/mosquitto.conf"
LISTENER_PIDS=()
# Extra mosquitto_pub/_sub arguments (TLS, user name) when the broker needs them.
MQTT_ARGS=()
MQTT_HOST=127.0.0.1

broker_cleanup() {
  for pid in "${LISTENER_PIDS[@]}"; do kill "$pid" 2>/dev/null || true; done
  if [ -n "$BROKER_PID" ] && kill -0 "$BROKER_PID" 2>/dev/null; then
    kill -TERM "$BROKER_PID" 2>/dev/null || true
    wait "$BROKER_PID" 2>/dev/null || true
  fi
  cleanup
}
trap broker_cleanup EXIT

# write_broker_conf PORT [extra lines]: persistence on, so a restart keeps sessions and
# queued QoS 1 messages (mosquitto saves them at a clean stop).
write_broker_conf() {
  local port=$1; shift
  {
    echo "listener $port 127.0.0.1"
    [ "${BROKER_AUTH:-}" = 1 ] || echo "allow_anonymous true"
    echo "persistence true"
    echo "persistence_location $WORK/"
    echo "log_dest file $WORK/mosquitto.log"
    echo "log_type error"
    echo "log_type warning"
    echo "log_type notice"
    echo "log_type information"
    echo "connection_messages true"
    # mosquitto started as root drops to the user "mosquitto" unless told to stay.
    echo "user $(id -un)"
    for line in "$@"; do echo "$line"; done
  } > "$BROKER_CONF"
}

# pick_broker_port [extra conf lines]: a free port and the broker's configuration for it.
pick_broker_port() {
  for _ in $(seq 1 50); do
    local p=$((20000 + RANDOM % 40000))
    local listening
    listening=$(ss -ltn "sport = :$p")
    if ! grep -q LISTEN <<<"$listening"; then BROKER_PORT=$p; break; fi
  done
  [ -n "$BROKER_PORT" ] || fail "no free port for the broker"
  write_broker_conf "$BROKER_PORT" "$@"
}

# start_broker [extra conf lines]: picks a free port the first time, keeps it on restarts.
start_broker() {
  if [ -z "$BROKER_PORT" ]; then pick_broker_port "$@"; fi
  mosquitto -c "$BROKER_CONF" >>"$WORK/mosquitto.out" 2>&1 &
  BROKER_PID=$!
  for _ in $(seq 1 100); do
    if mosquitto_pub -h "$MQTT_HOST" -p "$BROKER_PORT" "${MQTT_ARGS[@]}" -t heatmpc-test/ping -m x -q 0 2>/dev/null; then return 0; fi
    kill -0 "$BROKER_PID" 2>/dev/null || fail "mosquitto exited: $(cat "$WORK/mosquitto.out" "$WORK/mosquitto.log" 2>/dev/null)"
    sleep 0.1
  done
  fail "mosquitto did not start"
}

stop_broker() { # a clean stop: mosquitto writes its persistence file
  kill -TERM "$BROKER_PID"
  wait "$BROKER_PID" 2>/dev/null || true
  BROKER_PID=""
}

# pub TOPIC PAYLOAD: QoS 1, so it returns once the broker acknowledged the message.
pub() { mosquitto_pub -h "$MQTT_HOST" -p "$BROKER_PORT" "${MQTT_ARGS[@]}" -q 1 -t "$1" -m "$2"; }

# retained TOPIC: the retained message on TOPIC (empty after 1 s without one).
retained() { mosquitto_sub -h "$MQTT_HOST" -p "$BROKER_PORT" "${MQTT_ARGS[@]}" -t "$1" -C 1 -W 1 2>/dev/null || true; }

# wait_retained TOPIC JQ_FILTER [TRIES]: until the retained payload satisfies the filter.
wait_retained() {
  local topic=$1 filter=$2 tries=${3:-100} value=""
  for _ in $(seq 1 "$tries"); do
    value=$(retained "$topic")
    if [ -n "$value" ] && jq -e "$filter" <<<"$value" >/dev/null 2>&1; then echo "$value"; return 0; fi
    sleep 0.1
  done
  fail "retained $topic never satisfied $filter (last: ${value:0:300})"
}

# start_listener TOPIC FILE: every message on TOPIC (one per line, "topic payload") into FILE.
start_listener() {
  mosquitto_sub -h 127.0.0.1 -p "$BROKER_PORT" -q 1 -v -t "$1" > "$2" 2>/dev/null &
  LISTENER_PIDS+=("$!")
  sleep 0.3
}

# wait_text TOPIC TEXT [TRIES]: until the retained payload is exactly TEXT.
wait_text() {
  local value=""
  for _ in $(seq 1 "${3:-100}"); do
    value=$(retained "$1")
    [ "$value" = "$2" ] && return 0
    sleep 0.1
  done
  fail "retained $1 is '$value', not '$2'"
}
