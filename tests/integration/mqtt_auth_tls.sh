#!/usr/bin/env bash
# The MQTT bridge against a broker that wants TLS and a user name and password (Debian's
# mosquitto with a test CA made by openssl): a wrong password is refused and reported
# (health, /api/v1/automation) while REST goes on; without the CA the TLS handshake fails;
# with the CA, the user name and the password from --mqtt-password-file the bridge connects
# and a measurement published over TLS is stored.
source "$(dirname "$0")/common.bash"
source "$(dirname "$0")/mqtt_common.bash"
cd "$WORK"
openssl req -x509 -newkey rsa:2048 -nodes -keyout ca.key -out ca.crt -days 2 \
  -subj "/CN=heatmpc test CA" >/dev/null 2>&1
openssl req -newkey rsa:2048 -nodes -keyout server.key -out server.csr -subj "/CN=localhost" >/dev/null 2>&1
printf 'subjectAltName=DNS:localhost,IP:127.0.0.1\n' > san.ext
openssl x509 -req -in server.csr -CA ca.crt -CAkey ca.key -CAcreateserial -out server.crt -days 2 \
  -extfile san.ext >/dev/null 2>&1
chmod 644 server.key
mosquitto_passwd -b -c passwords heatmpc 's3cret pass' 2>/dev/null
chmod 600 passwords
printf '%s\n' 'wrong' > wrong-password
printf '%s\n' 's3cret pass' > password
cd - >/dev/null

BROKER_AUTH=1
MQTT_HOST=localhost
MQTT_ARGS=(--cafile "$WORK/ca.crt" -u heatmpc -P 's3cret pass')
start_broker "cafile $WORK/ca.crt" "certfile $WORK/server.crt" "keyfile $WORK/server.key" \
  "password_file $WORK/passwords" "allow_anonymous false"

mqtt_status() { # mqtt_status JQ_FILTER: waits until /api/v1/automation's mqtt satisfies it
  for _ in $(seq 1 100); do
    api GET /api/v1/automation | jq -e ".mqtt | $1" >/dev/null && return 0
    sleep 0.1
  done
  fail "mqtt never satisfied $1: $(cat "$WORK/body")"
}

# A wrong password: refused, reported, REST unaffected.
start_server --mqtt-host localhost --mqtt-port "$BROKER_PORT" --mqtt-tls-ca-file "$WORK/ca.crt" \
  --mqtt-username heatmpc --mqtt-password-file "$WORK/wrong-password" --mqtt-client-id "it-tls-$$"
mqtt_status '.connected == false and (.last_error | test("refused"))'
api GET /api/v1/health | jq -e '.status == "ok" and .automation.mqtt.connected == false' >/dev/null ||
  fail "health: $(cat "$WORK/body")"
stop_server

# TLS without the CA: the broker's certificate is not trusted.
start_server --mqtt-host localhost --mqtt-port "$BROKER_PORT" --mqtt-username heatmpc \
  --mqtt-password-file "$WORK/password" --mqtt-client-id "it-tls-$$"
sleep 2
api GET /api/v1/automation | jq -e '.mqtt.connected == false and .mqtt.connects_total == 0' >/dev/null ||
  fail "connected without TLS to a TLS listener: $(cat "$WORK/body")"
stop_server

# The right password over TLS (from the environment this time).
HEATMPC_MQTT_PASSWORD='s3cret pass' start_server --mqtt-host localhost --mqtt-port "$BROKER_PORT" \
  --mqtt-tls-ca-file "$WORK/ca.crt" --mqtt-username heatmpc --mqtt-client-id "it-tls-$$"
mqtt_status '.connected and .last_error == null'
wait_text heatmpc/status online
put_forecasts "$T0" 24
pub heatmpc/default/measurements "$(sample "$T0" 20.5)"
for _ in $(seq 1 100); do
  [ "$(api GET "$H/setpoints" | jq -r .time)" = "$(iso "$T0")" ] && break
  sleep 0.1
done
[ "$(api GET "$H/setpoints" | jq -r .time)" = "$(iso "$T0")" ] || fail "the measurement over TLS did not step"
retained heatmpc/default/setpoints | jq -e --arg t "$(iso "$T0")" '.time == $t' >/dev/null ||
  fail "retained setpoints over TLS"
grep -q "s3cret" "$WORK/server.log" && fail "the password appears in the log"
echo "mqtt_auth_tls: ok (wrong password refused and reported, untrusted broker refused, TLS with user and password connected and stepped)"
