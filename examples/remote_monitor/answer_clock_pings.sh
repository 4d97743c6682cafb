#!/bin/sh
# The other half of a remote AURA monitor with no SDK: it answers the cell's clock pings,
# so that the cell's `mqtt` monitor (with "clock_sync" in its config) measures this
# machine's clock offset by request/response instead of guessing it from arrival times
# (docs/distributed.md, "Clock offset"). Run it beside publish_heart_rate.sh.
#
# For each ping {"id": N, "t0": T} on $AURA_MQTT_PREFIX/$AURA_CELL/clock/ping it answers on
#   $AURA_MQTT_PREFIX/$AURA_CELL/clock/pong/$AURA_MONITOR
#   {"id": N, "t0": T (echoed as it came), "t1": <when the ping came>, "t2": <when answered>}
# with this machine's Unix time. Starting mosquitto_pub takes a few milliseconds after t2;
# the cell counts that in the exchange's delay, so the offset stays within delay / 2 of
# the truth (a client that keeps its connection open answers tighter).
#
# Environment as publish_heart_rate.sh: AURA_MQTT_HOST, AURA_MQTT_PORT, AURA_MQTT_USER,
# AURA_MQTT_PASSWORD, AURA_MQTT_PREFIX (aura), AURA_CELL (cell_a), AURA_MONITOR (wearable).
# AURA_CLOCK_SKEW_S (0) is added to every time it sends: a test's way to play a machine
# whose clock is off.
set -eu

host=${AURA_MQTT_HOST:-127.0.0.1}
port=${AURA_MQTT_PORT:-1883}
prefix=${AURA_MQTT_PREFIX:-aura}
cell=${AURA_CELL:-cell_a}
monitor=${AURA_MONITOR:-wearable}
skew=${AURA_CLOCK_SKEW_S:-0}

set -- -h "$host" -p "$port"
if [ -n "${AURA_MQTT_USER:-}" ]; then set -- "$@" -u "$AURA_MQTT_USER" -P "${AURA_MQTT_PASSWORD:-}"; fi

now() { echo "$(date +%s.%N) $skew" | awk '{ printf "%.6f", $1 + $2 }'; }

mosquitto_sub "$@" -q 0 -t "$prefix/$cell/clock/ping" | while IFS= read -r ping; do
  t1=$(now)
  id=$(echo "$ping" | sed -n 's/.*"id":\([0-9][0-9]*\).*/\1/p')
  t0=$(echo "$ping" | sed -n 's/.*"t0":\([0-9.eE+-][0-9.eE+-]*\).*/\1/p')
  if [ -z "$id" ] || [ -z "$t0" ]; then
    echo "answer_clock_pings: skipped \"$ping\": expected {\"id\": N, \"t0\": T}" >&2
    continue
  fi
  t2=$(now)
  mosquitto_pub "$@" -q 0 -t "$prefix/$cell/clock/pong/$monitor" \
    -m "{\"id\": $id, \"t0\": $t0, \"t1\": $t1, \"t2\": $t2}"
done
