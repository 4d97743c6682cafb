#!/bin/sh
# A remote AURA monitor with no SDK: a wearable gateway that publishes heart-rate evidence
# to a cell over MQTT with mosquitto_pub (Debian: mosquitto-clients). Copy and adapt.
#
# Reads one heart rate (beats per minute) per line on stdin and publishes, for each, on
#   $AURA_MQTT_PREFIX/$AURA_CELL/evidence/$AURA_MONITOR
# the JSON the cell's `mqtt` monitor applies (docs/distributed.md):
#   {"sent_unix_s": <this machine's Unix time>, "extensions": {"<monitor>": {"bpm": <bpm>}}}
# "sent_unix_s" lets the cell estimate this machine's clock offset and refuse stale
# evidence; the rest is the evidence patch of the plugin ABI (state, objects, steps,
# events, extensions, confidence). A state variable works too when the task's
# state_schema.json declares it: {"state": {"operator_heart_rate": 72}}.
#
# Environment: AURA_MQTT_HOST (127.0.0.1), AURA_MQTT_PORT (1883), AURA_MQTT_USER,
# AURA_MQTT_PASSWORD, AURA_MQTT_PREFIX (aura), AURA_CELL (cell_a), AURA_MONITOR (wearable).
# The password is passed to mosquitto_pub with -P (visible in ps on this machine); a
# gateway shared with others should use a mosquitto_pub config file (-o) instead.
#
#   printf '72\n75\n' | AURA_MQTT_USER=wearable AURA_MQTT_PASSWORD=... ./publish_heart_rate.sh
set -eu

host=${AURA_MQTT_HOST:-127.0.0.1}
port=${AURA_MQTT_PORT:-1883}
prefix=${AURA_MQTT_PREFIX:-aura}
cell=${AURA_CELL:-cell_a}
monitor=${AURA_MONITOR:-wearable}
topic="$prefix/$cell/evidence/$monitor"

set -- -h "$host" -p "$port" -q 1 -t "$topic"
if [ -n "${AURA_MQTT_USER:-}" ]; then set -- "$@" -u "$AURA_MQTT_USER" -P "${AURA_MQTT_PASSWORD:-}"; fi

while IFS= read -r bpm; do
  case $bpm in
    ''|*[!0-9.]*) echo "publish_heart_rate: skipped \"$bpm\": expected a number of beats per minute" >&2; continue ;;
  esac
  now=$(date +%s.%N)
  mosquitto_pub "$@" -m "{\"sent_unix_s\": $now, \"extensions\": {\"$monitor\": {\"bpm\": $bpm}}}"
done
