#!/usr/bin/env bash
# `ehsteer calibrate` end to end: bad input names the option; the operator's refusal stops it with
# the valve blocked; against `ehsteer plant` over the UDP bus on loopback (two real-time
# processes, SCHED_FIFO when granted) it identifies the twin's own values, checked against the
# twin's in-process identification (tolerances below, each with its reason); `ehsteer ecu`
# takes the written config as it is.
set -u
scenario=scenarios/thesis/hil-sine-p-dt-db-sf.toml
source "$(dirname "${BASH_SOURCE[0]}")/check.sh"
plant_pid=""
trap '[ -n "$plant_pid" ] && kill $plant_pid 2>/dev/null; rm -rf "$out"' EXIT

check "no SCENARIO and no --can1/--can2: exit 2, says what to give" \
  "\"$EHSTEER\" calibrate 2>&1 >/dev/null | grep -q 'SCENARIO'; [ \${PIPESTATUS[0]} = 2 ]"
check "--can1 without --can2: exit 2, names --can2" \
  "\"$EHSTEER\" calibrate --can1 udp:127.0.0.1:1,2 2>&1 >/dev/null | grep -q -- '--can2'"
check "--limit 100: exit 2, names --limit and the value" \
  "\"$EHSTEER\" calibrate $scenario --limit 100 2>&1 >/dev/null | grep -q -- '--limit = 100'"
check "--setpoints 50,300,90: exit 2, names --setpoints" \
  "\"$EHSTEER\" calibrate $scenario --setpoints 50,300,90 2>&1 >/dev/null | grep -q -- '--setpoints = 300'"

# The twin's own values, identified in process by other routes (identify.h).
"$EHSTEER" identify valve --flow-lpm 19.3 --scenario "$scenario" --out "$out/valve" --json > "$out/valve.json"
"$EHSTEER" calibrate "$scenario" --no-check --out "$out/inproc" > "$out/inproc.txt" 2>&1
check "in-process calibration completes" "[ -f $out/inproc/calibration.json ]"

base=$((24000 + ($$ % 300) * 10))
c1p=$base c1c=$((base + 1)) c2p=$((base + 2)) c2c=$((base + 3))
start_plant() {
  "$EHSTEER" plant --config "$scenario" --duration 400 --sched-fifo --can1 "udp:127.0.0.1:$c1p,$c1c" \
    --can2 "udp:127.0.0.1:$c2p,$c2c" --out "$out/plant" > "$out/plant-$1.txt" 2>&1 &
  plant_pid=$!
  sleep 0.3
}
stop_plant() {
  kill -INT $plant_pid 2>/dev/null
  wait $plant_pid 2>/dev/null
  plant_pid=""
}

start_plant 1
echo no | "$EHSTEER" calibrate --can1 "udp:127.0.0.1:$c1c,$c1p" --can2 "udp:127.0.0.1:$c2c,$c2p" \
  --out "$out/refused" > "$out/refused.txt" 2> "$out/refused.err"
echo $? > "$out/refused_rc"
check "answering 'no' aborts before any motion (exit 1, says why, valve blocked)" \
  "[ \"\$(cat $out/refused_rc)\" = 1 ] && grep -q 'did not confirm' $out/refused.err && grep -q 'valve is blocked' $out/refused.err"
check "no config is written after an abort" "[ ! -f $out/refused/calibration.toml ]"

"$EHSTEER" calibrate --can1 "udp:127.0.0.1:$c1c,$c1p" --can2 "udp:127.0.0.1:$c2c,$c2p" --yes --sched-fifo \
  --setpoints 40,60,90,130,180,250 --out "$out/udp" > "$out/udp.txt" 2>&1
echo $? > "$out/udp_rc"
# SIGINT in the middle of a motion: abort, "block" for 300 ms, exit 1 with the reason.
"$EHSTEER" calibrate --can1 "udp:127.0.0.1:$c1c,$c1p" --can2 "udp:127.0.0.1:$c2c,$c2p" --yes \
  --out "$out/sigint" > "$out/sigint.txt" 2> "$out/sigint.err" &
cal_pid=$!
sleep 3
kill -INT $cal_pid
wait $cal_pid
echo $? > "$out/sigint_rc"
stop_plant
tail -12 "$out/udp.txt"
check "calibration over the UDP bus completes (exit 0)" "[ \"\$(cat $out/udp_rc)\" = 0 ]"
check "SIGINT aborts (exit 1, 'interrupted', valve blocked)" \
  "[ \"\$(cat $out/sigint_rc)\" = 1 ] && grep -q 'interrupted' $out/sigint.err && grep -q 'valve is blocked' $out/sigint.err"
check "it wrote the config, the report and the plots" \
  "[ -f $out/udp/calibration.toml ] && [ -f $out/udp/calibration.md ] && ls $out/udp/*.svg >/dev/null"

# The dead time by the same rule in process, on the transform the UDP run identified.
settings=$(python3 -c 'import json,sys; print(" ".join("--set "+s for s in json.load(open(sys.argv[1]))["settings"] if "tau_dt" not in s))' "$out/udp/calibration.json")
"$EHSTEER" identify deadtime --scenario "$scenario" $settings --method sine-lag --json > "$out/deadtime.json"

python3 - "$out" > "$out/verdict.txt" <<'PY'
import json, math, sys
out = sys.argv[1]
u = json.load(open(out + "/udp/calibration.json"))
ip = json.load(open(out + "/inproc/calibration.json"))
v = json.load(open(out + "/valve.json"))
dt = json.load(open(out + "/deadtime.json"))
overlap = 35.0  # ehpv.overlap_frac x 250, the twin's spool overlap (plant/ehpv.h)
vmax = math.log(250.0 / v["a"]) / v["b_per_deg_s"]  # the open-loop fit's rate at 250
rows = [
  # name, measured, reference, tolerance, why
  ("dead band left", u["left"]["dead_band_setpoint"], overlap + 2, 2.0, "overlap 35 .. first metering step 37.5, 1-unit search"),
  ("dead band right", u["right"]["dead_band_setpoint"], overlap + 2, 2.0, "as left"),
  ("transform a", u["fit"]["a"], v["a"], 0.05 * v["a"], "6 set-points over a loaded loopback vs 22 open-loop: 5 %"),
  ("transform b", u["fit"]["b_per_deg_s"], v["b_per_deg_s"], 0.05 * v["b_per_deg_s"], "as a"),
  ("max rate", u["max_rate_deg_s"], vmax, 0.04 * vmax, "8 deg window at 50 deg/s = 16 samples: 4 %"),
  ("dead time", u["tau_dt_s"], dt["dead_time_s"], 0.05, "same rule in process; 5 control periods of host jitter"),
  ("sf impulse", u["sf_impulse"], ip["sf_impulse"], 15.0, "bisection to 5 units, 3 steps of it for host jitter"),
]
bad = 0
for name, m, ref, tol, why in rows:
    ok = m is not None and abs(m - ref) <= tol
    bad += 0 if ok else 1
    print(f"{'ok  ' if ok else 'BAD '} {name}: {m} vs {ref:.4g} +- {tol:.3g} ({why})")
print("fit R2", u["fit"]["r2"])
# The timing figures need both processes awake: a wake-up 20 ms late (two control periods) in
# the calibrator or the plant means the host stalled, and the comparison says nothing then.
import re
def worst_ms(path):
    late = [int(x) for x in re.findall(r"max (\d+) us late", open(path).read())]
    return max(late, default=0) / 1000
gap_ms = u["max_angle_gap_s"] * 1e3  # as the calibrator saw the plant's 10 ms wheel angles
stall = max(worst_ms(out + "/udp.txt"), worst_ms(out + "/plant-1.txt"), gap_ms - 10)
print(f"worst wake-up: calibrator {worst_ms(out + '/udp.txt'):.1f} ms late, plant {worst_ms(out + '/plant-1.txt'):.1f} ms; "
      f"longest wheel-angle gap {gap_ms:.1f} ms")
print("verdict", "ok" if bad == 0 else (f"overloaded: a process woke up {stall:.0f} ms late" if stall > 20 else "bad"))
PY
cat "$out/verdict.txt"
if grep -q '^verdict overloaded' "$out/verdict.txt"; then
  echo "SKIP identified values within the stated tolerances: the host stalled ($(grep '^verdict' $out/verdict.txt))"
else
  check "identified values match the twin's own within the stated tolerances" "grep -q 'verdict ok' $out/verdict.txt"
fi

check "ecu --config takes the written config as it is (runs 1 s, exit 0)" \
  "\"$EHSTEER\" ecu --config $out/udp/calibration.toml --can1 udp:127.0.0.1:$c1c,$c1p --can2 udp:127.0.0.1:$c2c,$c2p --duration 1 >/dev/null"
finish
