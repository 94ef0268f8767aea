#!/usr/bin/env bash
# End-to-end checks of the CAN side of the CLI: record a run (candump log + pcap), decode it,
# cross-check the pcap's J1939 identifiers with Wireshark's dissector, replay the log onto the
# virtual transport. Needs $EHSTEER; run from the repository root. Ends with "N passed, M failed".
set -u
source "$(dirname "${BASH_SOURCE[0]}")/check.sh"

scenario=scenarios/thesis/hil-sine-p-dt-db-sf.toml
log="$out/run.log"
pcap="$out/run.pcap"

# --- recording ------------------------------------------------------------------------------
"$EHSTEER" run "$scenario" --out "$out" --can-log "$log" --pcap "$pcap" > "$out/run.txt" 2> "$out/run.err"
rc=$?
check "run --can-log --pcap exits 0" "[ $rc -eq 0 ]"
check "run names the recordings in its 'wrote' line" "grep -q 'wrote .*run.log, .*run.pcap' $out/run.txt"
check "candump log has both channels, can1 and can2" \
  "grep -q '^([0-9]*\.[0-9]*) can1 ' $log && grep -q '^([0-9]*\.[0-9]*) can2 ' $log"
frames=$(cat "$log" 2>/dev/null | grep -c .)
# 24-byte header + 32 bytes per frame: one record for every line of the log.
check "pcap holds one record per logged frame ($frames)" \
  "[ $frames -gt 1000 ] && [ \$(stat -c %s $pcap) -eq \$((24 + 32 * $frames)) ]"

# Both channels merged strictly in time order (pcap too), on the wall clock of the run's start.
check "candump log never steps back in time" \
  "python3 -c 'import sys; t=[float(l[1:l.index(\")\")]) for l in open(\"$log\")]; sys.exit(any(b < a for a, b in zip(t, t[1:])))'"
check "pcap records never step back in time" \
  "python3 -c 'import struct,sys; d=open(\"$pcap\",\"rb\").read(); t=[struct.unpack_from(\"<II\",d,o) for o in range(24,len(d),32)]; sys.exit(any(b < a for a, b in zip(t, t[1:])))'"
check "candump timestamps are on the run's wall-clock epoch" \
  "python3 -c 'import sys,time; t=float(open(\"$log\").readline()[1:18]); sys.exit(abs(t - time.time()) > 3600)'"
"$EHSTEER" run "$scenario" --set duration_s=4 --out "$out" --can-log "$out/fixed.log" --log-epoch 1700000000 > /dev/null 2>&1
check "--log-epoch fixes the epoch" "head -1 $out/fixed.log | grep -q '^(1700000000\.'"
"$EHSTEER" run "$scenario" --set duration_s=4 --out "$out" --can-log "$out/bad.log" --log-epoch -5 2> "$out/err"; rc=$?
check "a negative --log-epoch exits 2 naming it" "[ $rc -eq 2 ] && grep -q -- '--log-epoch' $out/err"

"$EHSTEER" run "$scenario" --out "$out" --can-log "$out/no/such/dir/x.log" 2> "$out/err"; rc=$?
check "unwritable --can-log exits 2 naming the path" "[ $rc -eq 2 ] && grep -q 'no/such/dir/x.log' $out/err"
"$EHSTEER" run "$scenario" --out "$out" --pcap "$out/no/such/dir/x.pcap" 2> "$out/err"; rc=$?
check "unwritable --pcap exits 2 naming the path" "[ $rc -eq 2 ] && grep -q 'no/such/dir/x.pcap' $out/err"

# --- decode ---------------------------------------------------------------------------------
"$EHSTEER" can decode "$log" > "$out/decode.txt" 2> "$out/decode.err"; rc=$?
check "can decode exits 0" "[ $rc -eq 0 ]"
check "decode prints one line per frame plus the summary" \
  "[ \$(grep -c '^[0-9]*\.[0-9]\{6\}  can[12]  ' $out/decode.txt) -eq $frames ]"
check "decode shows a valve command with addressing and units" \
  "grep -q 'can2  0CFE3019  Auxiliary Valve Command valve 0  0x19 -> global  flow [0-9.]* % ' $out/decode.txt"
check "decode shows the target and wheel angle in deg" \
  "grep -q 'can1       600  Target Angle  auto-steer on target -\?[0-9.]* deg' $out/decode.txt && grep -q 'Primary Steered Wheel Angle  angle -\?[0-9.]* deg' $out/decode.txt"
check "the recording has no malformed and no unknown frames" "grep -q ', 0 malformed, 0 unknown' $out/decode.txt"
# Rates from the summary table: "  can2  Auxiliary Valve Command valve 0  1400  100.0".
rate_ok() {  # interface, message, low, high
  python3 - "$out/decode.txt" "$1" "$2" "$3" "$4" <<'EOF'
import re, sys
path, iface, name, lo, hi = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4]), float(sys.argv[5])
for line in open(path):
    row = re.match(r'^  (\S+)\s+(.*?)\s+(\d+)\s+([0-9.]+)$', line)
    if row and row.group(1) == iface and row.group(2) == name:
        rate = float(row.group(4))
        print(f"     {iface} {name}: {rate} frames/s")
        sys.exit(0 if lo <= rate <= hi else 1)
sys.exit(1)
EOF
}
check "Target Angle ~100/s on can1" "rate_ok can1 'Target Angle' 95 105"
check "Primary Steered Wheel Angle ~100/s on can2" "rate_ok can2 'Primary Steered Wheel Angle' 95 105"
check "Auxiliary Valve Command ~100/s on can2" "rate_ok can2 'Auxiliary Valve Command valve 0' 95 105"
check "Auxiliary Valve Estimated Flow ~10/s on can2" "rate_ok can2 'Auxiliary Valve Estimated Flow valve 0' 9 11"

"$EHSTEER" can decode "$log" --limit 5 > "$out/limit.txt"; rc=$?
check "--limit 5 prints 5 frames, then the summary of all" \
  "[ $rc -eq 0 ] && [ \$(grep -c '^[0-9]*\.[0-9]\{6\}  ' $out/limit.txt) -eq 5 ] && grep -q 'more frames not shown' $out/limit.txt && grep -q \"summary: $frames frames\" $out/limit.txt"

"$EHSTEER" can decode "$pcap" > "$out/decode_pcap.txt"; rc=$?
check "decode reads the pcap too (same frames, interface 'pcap')" \
  "[ $rc -eq 0 ] && grep -q \"summary: $frames frames\" $out/decode_pcap.txt && grep -q '  pcap  0CFE3019  Auxiliary Valve Command valve 0' $out/decode_pcap.txt"

{ head -3 "$log"; echo "(0000000001.000000) can2 0CFE3019#ZZ"; } > "$out/bad.log"
"$EHSTEER" can decode "$out/bad.log" > /dev/null 2> "$out/err"; rc=$?
check "malformed log line exits 2 naming file and line" "[ $rc -eq 2 ] && grep -q 'bad.log:4:' $out/err"
"$EHSTEER" can decode "$out/missing.log" 2> "$out/err"; rc=$?
check "missing file exits 2 naming it" "[ $rc -eq 2 ] && grep -q 'missing.log' $out/err"
printf '(0.000000) can1 0CF00400#01020304\n(0.100000) can1 105#00\n' > "$out/odd.log"
"$EHSTEER" can decode "$out/odd.log" > "$out/odd.txt"; rc=$?
check "unknown frames show raw, malformed payloads show the reason" \
  "[ $rc -eq 0 ] && grep -q 'unknown  PGN 61444 (0x0F004) prio 3  0x00 -> global  raw 01 02 03 04' $out/odd.txt && grep -q 'Primary Steered Wheel Angle  malformed: DLC shorter than the message layout  raw 00' $out/odd.txt"

# --- Wireshark's J1939 dissector on the pcap ---------------------------------------------------
if command -v tshark > /dev/null 2>&1; then
  tshark -r "$pcap" -d can.subdissector,j1939 -T fields -e frame.number -e can.id -e j1939.pgn \
    -e j1939.priority -e j1939.src_addr -e j1939.dst_addr > "$out/tshark.txt" 2> "$out/tshark.err"
  rc=$?
  check "tshark reads the pcap" "[ $rc -eq 0 ] && [ \$(wc -l < $out/tshark.txt) -eq $frames ]"
  # Frame n of the pcap is line n of the candump log: both sinks saw the same frames in order.
  # Expected (PGN: priority, source, destination) from docs/can-database.md and ecu/network.h. tshark
  # prints addresses in decimal and leaves the destination of a PDU2 (broadcast) PGN empty.
  check "every 29-bit frame: 65072 0x19 -> global, 65040 0x80 -> global (44032 0x19 -> global), priority 3, id as logged" \
    "python3 - $log $out/tshark.txt <<'EOF'
import sys
log = [l.split()[2].split('#')[0] for l in open(sys.argv[1]) if l.strip()]
rows = [l.rstrip('\n').split('\t') for l in open(sys.argv[2])]
expected = {
    '65072': [('3', '25', '')],     # Auxiliary Valve Command valve 0, steering ECU, PDU2
    '65040': [('3', '128', '')],    # Auxiliary Valve Estimated Flow valve 0, PVED-CC, PDU2
    '44032': [('3', '25', '255')],  # Guidance Machine Status, steering ECU to global
}
# Network management (ISO 11783-5), priority 6, from a node of the database's address table.
nodes = ['25', '128', '19', '28', '29', '56', '254']
expected['60928'] = [('6', sa, '255') for sa in nodes]
expected['59904'] = [('6', sa, da) for sa in nodes for da in nodes + ['255']]
bad, seen = [], {}
for n, row in enumerate(rows):
    number, can_id, pgn, prio, src, dst = (row + [''] * 6)[:6]
    if len(log[n]) != 8:
        if pgn: bad.append(f'frame {number}: 11-bit {log[n]} decoded as J1939')
        continue
    seen[pgn] = seen.get(pgn, 0) + 1
    if int(can_id, 0) != int(log[n], 16): bad.append(f'frame {number}: id {can_id} != {log[n]}')
    if (prio, src, dst) not in expected.get(pgn, []):
        bad.append(f'frame {number}: PGN {pgn} prio {prio} {src} -> {dst}')
print(f'     29-bit frames by PGN: {seen}; {len(bad)} wrong', *bad[:5], sep='\n     ')
sys.exit(0 if seen.get('65072', 0) > 1000 and seen.get('65040', 0) > 100 and not bad else 1)
EOF"
else
  echo "SKIP: tshark not installed"
fi

# --- replay ---------------------------------------------------------------------------------
"$EHSTEER" can replay "$log" --fast --to virtual > "$out/replay.txt" 2> "$out/replay.err"; rc=$?
check "replay --fast onto virtual exits 0" "[ $rc -eq 0 ]"
check "replay sent every frame, none failed" "grep -q \": $frames frames sent, 0 failed\" $out/replay.txt"
check "the virtual bus delivered every frame" "grep -q \": $frames frames delivered to the receiving port\" $out/replay.txt"
"$EHSTEER" can replay "$log" --fast --interface can1 --to virtual > "$out/replay1.txt"; rc=$?
can1_frames=$(grep -c ') can1 ' "$log")
check "replay --interface can1 sends only can1's frames ($can1_frames)" \
  "[ $rc -eq 0 ] && grep -q \": $can1_frames frames delivered\" $out/replay1.txt"
head -50 "$log" > "$out/short.log"
"$EHSTEER" can replay "$out/short.log" --speed 4 --to virtual > "$out/replay_t.txt"; rc=$?
check "replay --speed 4 keeps the logged timing (50 frames in about a quarter of their span)" \
  "[ $rc -eq 0 ] && python3 -c \"
import re; s = open('$out/replay_t.txt').read()
wall = float(re.search(r'wall time ([0-9.]+) s', s).group(1)); span = float(re.search(r'log span ([0-9.]+) s', s).group(1))
assert span > 0.1 and 0.9 * span / 4 <= wall <= span / 4 + 0.5, (wall, span)\""
# A real transport: the UDP bus (cannelloni datagrams on loopback) with a listener as the peer.
head -300 "$log" > "$out/udp.log"
check "replay --fast onto udp: every frame arrives as a datagram, the first one as logged" \
  "python3 - \"$EHSTEER\" $out/udp.log <<'EOF'
import socket, subprocess, sys
ehsteer, path = sys.argv[1], sys.argv[2]
first = open(path).readline().split()[2]
listener = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
listener.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 << 20)
listener.bind(('127.0.0.1', 0))
probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
probe.bind(('127.0.0.1', 0))
local = probe.getsockname()[1]
probe.close()
spec = f'udp:127.0.0.1:{local},{listener.getsockname()[1]}'
replay = subprocess.Popen([ehsteer, 'can', 'replay', path, '--fast', '--to', spec],
                          stdout=subprocess.PIPE, text=True)
listener.settimeout(2.0)
datagrams = []
try:
    while len(datagrams) < 300:
        datagrams.append(listener.recv(64))
except socket.timeout:
    pass
summary = replay.communicate()[0]
d = datagrams[0] if datagrams else b''
can_id, length = int.from_bytes(d[5:9], 'big') & 0x1FFFFFFF, d[9] if len(d) > 9 else -1
ok = (replay.returncode == 0 and len(datagrams) == 300 and '300 frames sent, 0 failed' in summary
      and d[0] == 2 and f'{can_id:0{len(first.split(\"#\")[0])}X}#{d[10:10 + length].hex().upper()}' == first)
print(f'     {len(datagrams)} datagrams; first {d.hex()} vs {first}')
sys.exit(0 if ok else 1)
EOF"
"$EHSTEER" can replay "$log" --fast --to nowhere:0 2> "$out/err"; rc=$?
check "unknown transport exits 2 naming it" "[ $rc -eq 2 ] && grep -q 'nowhere:0' $out/err"
"$EHSTEER" can replay "$log" --fast --speed 2 --to virtual 2> /dev/null; rc=$?
check "--fast and --speed exclude each other" "[ $rc -eq 2 ]"

finish
