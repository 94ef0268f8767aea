#!/usr/bin/env bash
# A field run as three real-time processes on the UDP bus (loopback), the way it is deployed on a
# tractor: `ehsteer ecu` (steering ECU), `ehsteer tracker` (path tracker, reads the GNSS/INS
# frames) and `ehsteer plant --no-tracker` (the twin: plant, PVED-CC, sensor, tractor, GNSS/INS
# receiver). A 15 m line at 5.5 km/h, about 10 s. Needs $EHSTEER; run from the repository root.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/check.sh"
pids=""
trap 'for p in $pids; do kill $p 2>/dev/null; done; rm -rf "$out"' EXIT

# The fault matrix's field rig (path Test 2 at 5.5 km/h, `ehsteer faults --rig field`), shortened
# to a 15 m line, with the full controller; every process gets the same overrides.
"$EHSTEER" faults --rig field > "$out/field.toml"
sets=(--set duration_s=14.0 --set path.length_m=15.0 --set controller.dead_time=true
      --set controller.tau_dt_s=0.19 --set controller.dead_band=true --set controller.static_friction=true)

# Ports: channel 1 - plant 23001, ECU 23011, tracker 23021; channel 2 - plant 23002, ECU 23012.
"$EHSTEER" ecu --config "$out/field.toml" "${sets[@]}" --can1 udp:127.0.0.1:23011,23001,23021 \
  --can2 udp:127.0.0.1:23012,23002 --duration 13 > "$out/ecu.txt" 2>&1 &
pids="$pids $!"
"$EHSTEER" tracker --config "$out/field.toml" "${sets[@]}" --can1 udp:127.0.0.1:23021,23001,23011 \
  --duration 15 --log "$out/tracker.csv" > "$out/tracker.txt" 2>&1 &
tracker_pid=$!
pids="$pids $tracker_pid"
sleep 0.3
"$EHSTEER" plant --config "$out/field.toml" "${sets[@]}" --no-tracker --duration 12 --json \
  --can1 udp:127.0.0.1:23001,23011,23021 --can2 udp:127.0.0.1:23002,23012 --out "$out" \
  > "$out/plant.txt" 2> "$out/plant.err"
rc=$?
wait $tracker_pid
trc=$?
wait
check "plant exits 0" "[ $rc -eq 0 ]"
check "tracker exits 0 and reached the path's end" "[ $trc -eq 0 ] && grep -q '^path finished' $out/tracker.txt"
check "tracker tracked from the GNSS frames (10 Hz updates)" \
  "grep -q 'tracking s .* updates [1-9][0-9]' $out/tracker.txt"
check "tracker log has rows" "[ \$(wc -l < $out/tracker.csv) -gt 500 ]"
check "the ECU steered (active) while the tracker sent" "grep -q '] active (none)' $out/ecu.txt"
check "plant metrics: tracking error on the straight below 0.3 m, target not known here" \
  "python3 -c 'import json; d=json.loads(open(\"$out/plant.txt\").read().strip().splitlines()[-1]); m=d[\"metrics\"]; print(\"tracking RMS\", m[\"rms_tracking_error_straight_m\"]); assert 0 < m[\"rms_tracking_error_straight_m\"] < 0.3 and m[\"rms_angle_error_deg\"] is None'"
[ $failed -eq 0 ] || { echo "--- tracker"; tail -5 "$out/tracker.txt"; echo "--- ecu"; tail -5 "$out/ecu.txt"; echo "--- plant"; tail -5 "$out/plant.err"; }
finish
