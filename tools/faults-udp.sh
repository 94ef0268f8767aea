#!/usr/bin/env bash
# The fault matrix over the real processes (issue 10): `ehsteer ecu` and `ehsteer plant` on the
# UDP bus, one run per fault, and the time from the last good frame to the valve block as the
# plant's PVED-CC sees it (its JSON "valve_block"). Process faults are real signals to the ECU
# process (SIGKILL: killed, SIGSTOP: hung); the twin's own faults are `plant --fault`.
#   tools/faults-udp.sh [EHSTEER]        (default build/src/apps/ehsteer)
# Prints one line per case and exits 1 if any case did not block within 300 ms.
set -u
EHSTEER=${1:-build/src/apps/ehsteer}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
# The in-process matrix's rig: HIL sine 5 deg at 0.5 Hz (zero crossings at 0.5 + k s).
"$EHSTEER" faults --rig sine > "$WORK/sine.toml" || { echo "$EHSTEER faults --rig sine failed"; exit 1; }
ONSET=2.5      # plant time; a zero crossing of the sine: the wheel is moving
BASE=23100
fail=0
printf '%-22s %10s  %-5s %9s  %s\n' case "block ms" ok "late ms" "ECU's last status / plant"
run_case() {
  local id=$1 how=$2 port=$BASE
  BASE=$((BASE + 10))
  local e1=$port e2=$((port + 1)) p1=$((port + 2)) p2=$((port + 3))
  "$EHSTEER" ecu --config "$WORK/sine.toml" --can1 udp:127.0.0.1:$e1,$p1 --can2 udp:127.0.0.1:$e2,$p2 \
    --duration 6 > "$WORK/$id.ecu" 2>&1 &
  local ecu=$!
  sleep 0.3
  local extra=() at=$ONSET
  [ "$how" = plant ] && extra=(--fault "$id")
  # A signal lands about ONSET s after the plant's launch, a little before its own 2.5 s (it
  # starts later): check engagement at 2.0 s instead.
  [ "$how" != plant ] && at=2.0
  "$EHSTEER" plant --config "$WORK/sine.toml" --can1 udp:127.0.0.1:$p1,$e1 --can2 udp:127.0.0.1:$p2,$e2 \
    --duration 4 --out "$WORK/$id" --json --fault-at "$at" "${extra[@]}" > "$WORK/$id.plant" 2>&1 &
  local plant=$!
  if [ "$how" != plant ]; then
    sleep "$ONSET"
    kill "-$how" "$ecu" 2>/dev/null
  fi
  wait "$plant"
  kill -CONT "$ecu" 2>/dev/null
  kill -TERM "$ecu" 2>/dev/null
  wait "$ecu" 2>/dev/null
  local json
  json=$(grep '^{' "$WORK/$id.plant" | tail -1)
  local ms ok status
  # A case counts only if the valve was open (auto-steer engaged) at the onset.
  ms=$(printf '%s' "$json" | python3 -c 'import json,sys; v=json.load(sys.stdin)["valve_block"]; print("%.1f" % v["time_to_block_ms"] if "time_to_block_ms" in v and v["valve_open_at_onset"] else "-")' 2>/dev/null || echo "-")
  status=$(grep '^\[' "$WORK/$id.ecu" | tail -1 | sed 's/ target.*//')
  [ -z "$status" ] && status="(ECU printed no status: $how)"
  # The ECU's worst wake-up lateness over the run (its schedule line): on a loaded machine a
  # wake-up later than the 50 ms wheel-angle timeout faults the ECU before the onset.
  local late
  late=$(grep -o 'max [0-9]* us late' "$WORK/$id.ecu" | tail -1 | awk '{printf "%.1f", $2 / 1000}')
  [ -z "$late" ] && late="-"
  [ "$ms" = "-" ] && status="$status (valve not open at the onset: case invalid)"
  ok=FAIL
  if [ "$ms" != "-" ] && python3 -c "import sys; sys.exit(0 if float('$ms') <= 300.0 else 1)"; then ok=pass; else fail=1; fi
  printf '%-22s %10s  %-5s %9s  %s\n' "$id" "$ms" "$ok" "$late" "$status"
}
run_case ecu-killed KILL
run_case ecu-hung STOP
for id in target-lost target-mode-invalid target-plus-300 target-minus-327 target-0x7fff \
          sensor-lost sensor-frozen sensor-wrong-sign; do
  run_case "$id" plant
done
exit $fail
