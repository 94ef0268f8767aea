#!/usr/bin/env bash
# End-to-end checks of the field tests through the CLI (sim/field.h, docs/scenarios.md "Field
# tests"): the example scenarios with a path file, the tracking metrics and their spread over
# repetitions, the GNSS/INS frames on channel 1 (decoded by `ehsteer can decode` and by
# Wireshark's J1939 dissector), and the errors of a bad path file. Needs $EHSTEER; run from the
# repository root. Ends with "N passed, M failed".
set -u
source "$(dirname "${BASH_SOURCE[0]}")/check.sh"

# --- the example: two rows and a headland from a GeoJSON file ------------------------------------
poly=scenarios/examples/field-polyline.toml
"$EHSTEER" run "$poly" --out "$out/poly" > "$out/poly.txt" 2> "$out/poly.err"
rc=$?
check "run $poly exits 0" "[ $rc -eq 0 ]"
check "it prints 'path completed'" "grep -q 'path completed' $out/poly.txt"
json="$out/poly/field-polyline.json"
check "its JSON has the three metrics: tracking on straights and curves (m), steered angle (deg)" \
  "python3 - $json <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
m = d['metrics']
for k in ('rms_tracking_error_straight_m', 'rms_tracking_error_curve_m', 'rms_angle_error_deg'):
    assert k in m, k
    assert isinstance(m[k], float) and m[k] > 0, (k, m[k])
print(f\"     straight {m['rms_tracking_error_straight_m']:.3f} m, curve {m['rms_tracking_error_curve_m']:.3f} m, \"
      f\"angle {m['rms_angle_error_deg']:.2f} deg\")
assert m['rms_tracking_error_straight_m'] < 0.5 and m['rms_tracking_error_curve_m'] < 1.0
assert d['run']['path_completed'] is True and d['repetitions'][0]['path_completed'] is True
assert 100 < d['config']['field']['path'] < 110, d['config']['field']
assert d['run']['distance_m'] > 100 and d['run']['simulated_s'] < d['config']['duration_s']
EOF"
if command -v gnuplot > /dev/null 2>&1; then
  check "outputs.plots lists an -overhead.svg and an -rms.svg, both drawn" \
    "python3 - $json <<'EOF'
import json, os, sys
plots = json.load(open(sys.argv[1]))['outputs']['plots']
want = [p for p in plots if p.endswith('-overhead.svg') or p.endswith('-rms.svg')]
assert len(want) == 2, plots
for p in want:
    assert os.path.getsize(p) > 0 and '<svg' in open(p).read(), p
EOF"
else
  echo "SKIP: gnuplot not installed (no plots)"
fi
check "the reference path was written (outputs.path_csv)" \
  "[ -s $out/poly/field-polyline-path.csv ] && grep -q path_csv $json"

# The same points as CSV (lat_deg, lon_deg); --set names it from the working directory.
"$EHSTEER" run "$poly" --out "$out/polycsv" --json --set path.file=scenarios/examples/paths/headland.csv \
  > "$out/polycsv.json" 2> "$out/polycsv.err"
rc=$?
check "the CSV twin of the GeoJSON path gives the same path and metrics" \
  "[ $rc -eq 0 ] && python3 - $json $out/polycsv.json <<'EOF'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
assert abs(a['config']['field']['path'] - b['config']['field']['path']) < 1e-6
for k in ('rms_tracking_error_straight_m', 'rms_tracking_error_curve_m'):
    assert abs(a['metrics'][k] - b['metrics'][k]) < 1e-3, (k, a['metrics'][k], b['metrics'][k])
EOF"

pp=scenarios/examples/field-pure-pursuit.toml
"$EHSTEER" run "$pp" --out "$out/pp" --json > "$out/pp.json" 2> "$out/pp.err"; rc=$?
check "run $pp completes the path with pure pursuit" \
  "[ $rc -eq 0 ] && python3 -c 'import json; d=json.load(open(\"$out/pp.json\")); assert d[\"run\"][\"path_completed\"] is True and d[\"config\"][\"field\"][\"tracker_law\"] == \"pure_pursuit\"'"
"$EHSTEER" run "$pp" --out "$out/st" --json --set tracker.law=stanley > "$out/st.json" 2> "$out/st.err"; rc=$?
check "--set tracker.law=stanley switches the law" \
  "[ $rc -eq 0 ] && python3 -c 'import json; d=json.load(open(\"$out/st.json\")); assert d[\"run\"][\"path_completed\"] is True and d[\"config\"][\"field\"][\"tracker_law\"] == \"stanley\"'"

# --- a thesis field test, shortened: mean and spread over its three repetitions -------------------
"$EHSTEER" run scenarios/thesis/path-test2-ehpv.toml --json --set path.length_m=30 --out "$out/t2" \
  > "$out/t2.json" 2> "$out/t2.err"
rc=$?
check "run path-test2-ehpv --json --set path.length_m=30 exits 0" "[ $rc -eq 0 ]"
check "its JSON has rms_tracking_error_straight_m in metrics and metrics_spread (3 repetitions)" \
  "python3 - $out/t2.json <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
m, s = d['metrics'], d['metrics_spread']
k = 'rms_tracking_error_straight_m'
assert isinstance(m[k], float) and m[k] > 0, m
assert isinstance(s[k], float) and s[k] >= 0, s
assert m['rms_tracking_error_curve_m'] is None and s['rms_tracking_error_curve_m'] is None
assert len(d['repetitions']) == 3 and d['config']['repetitions'] == 3
print(f'     {k}: {m[k]:.4f} +- {s[k]:.4f} m')
EOF"

# --- the GNSS/INS receiver on channel 1: record a short field run ---------------------------------
log="$out/f.log"
pcap="$out/f.pcap"
"$EHSTEER" run scenarios/thesis/path-test2-ehpv.toml --set path.length_m=15 --out "$out/rec" \
  --can-log "$log" --pcap "$pcap" > "$out/rec.txt" 2> "$out/rec.err"
rc=$?
check "a field run with --can-log --pcap exits 0 and names both recordings" \
  "[ $rc -eq 0 ] && grep -q 'wrote .*f.log, .*f.pcap' $out/rec.txt"
frames=$(cat "$log" 2>/dev/null | grep -c .)
"$EHSTEER" can decode "$log" > "$out/decode.txt" 2> "$out/decode.err"; rc=$?
check "can decode reads the field recording ($frames frames), nothing malformed or unknown" \
  "[ $rc -eq 0 ] && grep -q \"summary: $frames frames\" $out/decode.txt && grep -q ', 0 malformed, 0 unknown' $out/decode.txt"
# Decoded lines: "0.250276  can1  09F8011D  GNSS Position Rapid Update  0x1D -> global  lat ...".
check "PGNs 129025, 127250, 128259, 127257 from source 0x1D on can1, about 10/s each" \
  "python3 - $out/decode.txt <<'EOF'
import re, sys
names = {129025: 'GNSS Position Rapid Update', 127250: 'Vessel Heading', 128259: 'Speed', 127257: 'Attitude'}
seen, bad = {}, []
for line in open(sys.argv[1]):
    row = re.match(r'^[0-9]+\.[0-9]{6}  (can[12])  ([0-9A-F]{8})  (.*?)  (0x[0-9A-F]{2}) -> ', line)
    if not row:
        continue
    iface, can_id, name, src = row.groups()
    pgn = (int(can_id, 16) >> 8) & 0x3FFFF
    if pgn not in names:
        continue
    seen[pgn] = seen.get(pgn, 0) + 1
    if (iface, src, name) != ('can1', '0x1D', names[pgn]):
        bad.append(line.strip())
rates = {}
for line in open(sys.argv[1]):
    row = re.match(r'^  can1\s+(.*?)\s+(\d+)\s+([0-9.]+)$', line)
    if row:
        rates[row.group(1)] = float(row.group(3))
print(f'     frames by PGN: {seen}; rates {[rates.get(n) for n in names.values()]}', *bad[:5], sep='\n     ')
ok = all(seen.get(p, 0) > 50 for p in names) and not bad
ok = ok and all(9 <= rates.get(n, 0) <= 11 for n in names.values())
sys.exit(0 if ok else 1)
EOF"
check "the path tracker sends Target Angle on can1 (the field run's steering command)" \
  "grep -q 'can1       600  Target Angle  auto-steer on target' $out/decode.txt"

if command -v tshark > /dev/null 2>&1; then
  tshark -r "$pcap" -d can.subdissector,j1939 -T fields -e frame.number -e can.id -e j1939.pgn \
    -e j1939.priority -e j1939.src_addr -e j1939.dst_addr > "$out/tshark.txt" 2> "$out/tshark.err"
  rc=$?
  check "tshark reads the field pcap (one row per logged frame)" \
    "[ $rc -eq 0 ] && [ \$(wc -l < $out/tshark.txt) -eq $frames ]"
  # tshark prints can.id and addresses in decimal and leaves the destination of a PDU2 PGN empty.
  check "tshark: 29-bit ids from source 29 (0x1D) whose PGN field is 129025, 127250, 128259, 127257" \
    "python3 - $log $out/tshark.txt <<'EOF'
import sys
log = [l.split()[2].split('#')[0] for l in open(sys.argv[1]) if l.strip()]
rows = [l.rstrip('\n').split('\t') for l in open(sys.argv[2])]
want = {'129025', '127250', '128259', '127257'}
seen, bad = {}, []
for n, row in enumerate(rows):
    number, can_id, pgn, prio, src, dst = (row + [''] * 6)[:6]
    if pgn not in want:
        continue
    seen[pgn] = seen.get(pgn, 0) + 1
    ident = int(can_id, 0)
    if len(log[n]) != 8 or ident != int(log[n], 16): bad.append(f'frame {number}: id {can_id} vs {log[n]}')
    if not 0x7FF < ident <= 0x1FFFFFFF: bad.append(f'frame {number}: {ident:#x} is not a 29-bit id')
    if str((ident >> 8) & 0x3FFFF) != pgn: bad.append(f'frame {number}: PGN field of {ident:#x} != {pgn}')
    if src != '29' or dst != '': bad.append(f'frame {number}: PGN {pgn} {src} -> {dst}')
print(f'     GNSS/INS frames by PGN: {seen}; {len(bad)} wrong', *bad[:5], sep='\n     ')
sys.exit(0 if all(seen.get(p, 0) > 50 for p in want) and not bad else 1)
EOF"
else
  echo "SKIP: tshark not installed"
fi

# --- bad path files -----------------------------------------------------------------------------
# (path.file is given before path.kind: every --set is validated as it is applied.)
"$EHSTEER" run scenarios/thesis/path-test2-ehpv.toml --out "$out/bad" \
  --set path.file=/nonexistent.geojson --set path.kind=file > /dev/null 2> "$out/err"; rc=$?
check "a missing path file exits 2 naming the file" \
  "[ $rc -eq 2 ] && grep -q '/nonexistent.geojson' $out/err"
printf '{"type": "Feature", "properties": {}, "geometry": {"type": "Point", "coordinates": [127.08, 37.54]}}\n' \
  > "$out/point.geojson"
"$EHSTEER" run scenarios/thesis/path-test2-ehpv.toml --out "$out/bad" \
  --set path.file="$out/point.geojson" --set path.kind=file > /dev/null 2> "$out/err"; rc=$?
check "a GeoJSON Point instead of a LineString exits 2 naming the file and LineString" \
  "[ $rc -eq 2 ] && grep -q 'point.geojson' $out/err && grep -q 'LineString' $out/err"
check "a bad path file leaves no outputs" "[ ! -e $out/bad ]"

# --- the tracker process refuses a scenario without a path -----------------------------------
"$EHSTEER" tracker --config scenarios/thesis/hil-sine-p.toml --can1 udp:127.0.0.1:23991,23992 \
  > "$out/trk.txt" 2> "$out/trk.err"; rc=$?
check "tracker without a path exits 2 naming path.kind" "[ $rc -eq 2 ] && grep -q 'path.kind' $out/trk.err"

finish
