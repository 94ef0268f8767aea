#!/usr/bin/env bash
# `ehsteer faults` and what the processes report about bad input (issue 10): the matrix is 100 %
# as JSON and as text, an unknown case is a usage error naming it, and `ehsteer ecu` reports
# UDP datagrams it could not parse and Guidance System Commands from a sender without a claim
# (before, both were counted internally and never shown).
set -u
source "$(dirname "${BASH_SOURCE[0]}")/check.sh"

"$EHSTEER" faults --json > "$out/m.json"; rc=$?
check "faults --json exits 0 when every case is as expected" "[ $rc -eq 0 ]"
check "every case passed" "python3 -c 'import json; m=json.load(open(\"$out/m.json\")); assert m[\"passed\"] == m[\"total\"] >= 25'"
check "every block case within 300 ms" "python3 -c 'import json; m=json.load(open(\"$out/m.json\")); assert all(c[\"time_to_block_ms\"] is not None and c[\"time_to_block_ms\"] <= 300 for c in m[\"cases\"] if c[\"block_case\"])'"
"$EHSTEER" faults --case sensor-frozen > "$out/one.txt"; rc=$?
check "one case as text names its reason" "[ $rc -eq 0 ] && grep -q 'wheel angle does not follow the valve' '$out/one.txt'"
"$EHSTEER" faults --case nope > /dev/null 2> "$out/err.txt"; rc=$?
check "an unknown case exits 2 and names it" "[ $rc -eq 2 ] && grep -q 'nope' '$out/err.txt'"
# The rigs the cases run on, for the process tests (tools/faults-udp.sh, field_process_test.sh).
for rig in sine field; do
  "$EHSTEER" faults --rig "$rig" > "$out/$rig.toml"; rc=$?
  check "faults --rig $rig prints a scenario that loads" \
    "[ $rc -eq 0 ] && \"$EHSTEER\" keys '$out/$rig.toml' > '$out/$rig.keys'"
done
check "the field rig is a field run on path Test 2" \
  "grep -q '^field.enabled  *bool  *true' '$out/field.keys' && grep -q '^path.kind .*test2' '$out/field.keys'"
"$EHSTEER" faults --rig nope > /dev/null 2> "$out/err.txt"; rc=$?
check "an unknown rig exits 2 and names it" "[ $rc -eq 2 ] && grep -q -- '--rig = nope' '$out/err.txt'"

# The ECU on the UDP bus; garbage datagrams and an unclaimed Guidance System Command.
base=$((24000 + ($$ % 200) * 10))
"$EHSTEER" ecu --config scenarios/thesis/hil-sine-p-dt-db-sf.toml --set controller.tau_dt_s=0.2 \
  --can1 "udp:127.0.0.1:$base,$((base + 2))" \
  --can2 "udp:127.0.0.1:$((base + 1)),$((base + 3))" --duration 3 > "$out/ecu.txt" 2>&1 &
ecu=$!
# Wait for its first line (its ports are open then).
for _ in $(seq 50); do grep -q "^ehsteer ecu" "$out/ecu.txt" 2>/dev/null && break; sleep 0.1; done
sleep 0.2
python3 - "$base" "$((base + 2))" <<'PY'
import socket, struct, sys
ecu, me = int(sys.argv[1]), int(sys.argv[2])
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
s.bind(("127.0.0.1", me))
s.sendto(b"\x09garbage", ("127.0.0.1", ecu))             # version 9: malformed
# cannelloni v2, one 29-bit frame: Guidance System Command from 0x2A (never claimed) to 0x19
frame = struct.pack(">I", 0x80000000 | 0x0CAD192A) + bytes([8, 0x80, 0x7D, 0xFD, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF])
s.sendto(bytes([2, 0, 0]) + struct.pack(">H", 1) + frame, ("127.0.0.1", ecu))
PY
wait $ecu
check "the ECU reports the bad datagram" "grep -q 'bad datagrams 1' '$out/ecu.txt'"
check "the ECU reports the rejected command" "grep -q 'rejected (no claim) 1' '$out/ecu.txt'"
finish
