#!/usr/bin/env bash
# The steering ECU and the twin as two processes over the UDP bus on loopback: the HIL sine
# (full controller, 41 s) in real time, compared with the in-process twin of the same scenario.
# Both processes ask for SCHED_FIFO (granted to root; otherwise they say so and run normally).
# The two processes start their 10 ms clocks independently, so the ECU's control step falls at a
# random phase after the sensor's sample; in process that phase is sim.ecu_phase_s (1 ms), and
# the RMS moves with it by several per cent (the angle the controller sees is 0-10 ms old). The
# reference is therefore the twin's range over the ten phases 0..9 ms, with the dead time the
# ECU is given; the real-time run must fall within it, widened by 5 % (the loopback's latency and
# the host's jitter). A run outside is repeated once, and both results are printed.
set -u
scenario=scenarios/thesis/hil-sine-p-dt-db-sf.toml
source "$(dirname "${BASH_SOURCE[0]}")/check.sh"
ecu_pid=""
trap '[ -n "$ecu_pid" ] && kill $ecu_pid 2>/dev/null; rm -rf "$out"' EXIT

# Ten periods of the sine: the RMS of a stick-slip loop varies from run to run over fewer.
"$EHSTEER" run "$scenario" --set duration_s=41 --out "$out/inproc" --json > "$out/inproc.json"
# The ECU process does not run the twin: it is given the dead time the in-process run used.
tau=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["config"]["tau_dt_s"])' "$out/inproc.json")
# The twin at every phase of the ECU's control step after the sensor's sample, this dead time.
# (Under the sanitizers the comparison is reported, not asserted: the in-process run stands for all.)
phases="0 1 2 3 4 5 6 7 8 9"
[ "${EHSTEER_SANITIZED:-0}" = 1 ] && phases=""
for ms in $phases; do
  "$EHSTEER" run "$scenario" --set duration_s=41 --set repetitions=1 --set "controller.tau_dt_s=$tau" \
    --set "sim.ecu_phase_s=0.00$ms" --out "$out/phase" --json > "$out/phase-$ms.json"
done
check "an ECU without controller.tau_dt_s refuses to start (exit 2, names the key)" \
  "\"$EHSTEER\" ecu --config $scenario --can1 udp:127.0.0.1:1,2 --can2 udp:127.0.0.1:3,4 --duration 1 2>&1 >/dev/null | grep -q 'controller.tau_dt_s'"

# run_pair N: one ECU process and one plant process; writes $out/N/verdict (ok|bad).
run_pair() {
  local d="$out/$1"
  mkdir -p "$d"
  # Ports from the PID and attempt, so parallel runs on one machine do not collide.
  local base=$((20000 + ($$ % 300) * 20 + $1 * 10))
  local c1p=$base c1e=$((base + 1)) c2p=$((base + 2)) c2e=$((base + 3))
  "$EHSTEER" ecu --config "$scenario" --set "controller.tau_dt_s=$tau" --can1 "udp:127.0.0.1:$c1e,$c1p" --can2 "udp:127.0.0.1:$c2e,$c2p" \
    --duration 43 --sched-fifo --log "$d/ecu.csv" > "$d/ecu.txt" 2>&1 &
  ecu_pid=$!
  sleep 0.3
  "$EHSTEER" plant --config "$scenario" --can1 "udp:127.0.0.1:$c1p,$c1e" --can2 "udp:127.0.0.1:$c2p,$c2e" \
    --duration 41 --sched-fifo --out "$d" --json > "$d/plant.txt" 2>&1
  echo $? > "$d/plant_rc"
  wait $ecu_pid; echo $? > "$d/ecu_rc"
  ecu_pid=""
  tail -3 "$d/ecu.txt"
  python3 - "$d" "$out" <<'PY'
import json, sys, glob
d, out = sys.argv[1], sys.argv[2]
rt = json.load(open(glob.glob(d + "/*-realtime.json")[0]))
files = sorted(glob.glob(out + "/phase-*.json")) or [out + "/inproc.json"]
twin = [json.load(open(f))["metrics"]["rms_angle_error_deg"] for f in files]
a = rt["metrics"]["rms_angle_error_deg"]
lo, hi = min(twin), max(twin)
print(f"twin at {len(twin)} ECU phase(s) (0..9 ms): rms " + " ".join(f"{x:.4f}" for x in twin) + " deg")
print(f"two processes: rms {a:.4f} deg; the twin's range {lo:.4f} .. {hi:.4f} deg, widened by 5 %: "
      f"{0.95 * lo:.4f} .. {1.05 * hi:.4f}")
print("plant schedule:", rt["schedule"]["histogram"])
print("plant periods more than 1 ms late:", rt["schedule"]["over_1ms"], "(reported, not asserted: shared machine)")
# A loop that stalled for more than 5 ms in over 0.1 % of its periods did not run in real time
# (the machine was overloaded): the comparison says nothing about the ECU then.
hist = rt["schedule"]["histogram"]
stalled = int(hist.rsplit(">5000us:", 1)[1].split()[0]) if ">5000us:" in hist else 0
periods = rt["schedule"].get("periods", 41000)
# The ECU's faults while the plant ran (its --log, one row per 10 ms; it starts 0.3 s before the
# plant's 41 s and outlives it, so its wheel angle times out at the end) and its worst wake-up.
import csv, re
faults = {}
for row in csv.DictReader(open(d + "/ecu.csv")):
    if row["fault"] != "none" and float(row["time_s"]) < 41.0:
        faults.setdefault(row["fault"], row["time_s"])
print("ECU faults (first seen at, s):", faults or "none")
m = re.search(r"max (\d+) us late", open(d + "/ecu.txt").read())
ecu_late_ms = int(m.group(1)) / 1000 if m else 0.0
plant_late_ms = rt["schedule"]["max_late_us"] / 1000
# A stall longer than the ECU's wheel-angle deadline (50 ms timeout less its 10 ms control
# period, steering_ecu.h) makes the ECU block the valve, as it must: a timeout fault after such
# a stall is the host's doing, and the rest of the run no longer tracks the sine.
stall_ms = max(ecu_late_ms, plant_late_ms)
host_timeout = stall_ms > 40 and any("timed out" in f for f in faults)
if 0.95 * lo <= a <= 1.05 * hi:
    verdict = "ok"
elif host_timeout:
    verdict = (f"overloaded: a process stalled {stall_ms:.0f} ms (plant {plant_late_ms:.0f}, ECU {ecu_late_ms:.0f}), "
               f"past the ECU's 40 ms wheel-angle deadline, and the ECU blocked the valve ({', '.join(faults)})")
elif stalled > 0.001 * periods:
    verdict = f"overloaded: {stalled} plant periods more than 5 ms late"
else:
    verdict = "bad"
print("verdict:", verdict)
open(d + "/verdict", "w").write(verdict)
PY
}

run_pair 1
final=1
if [ "$(cat "$out/1/verdict" 2>/dev/null)" != ok ] && [ "${EHSTEER_SANITIZED:-0}" != 1 ]; then
  echo "outside the twin's range on the first run: repeating once"
  run_pair 2
  final=2
fi
d="$out/$final"
check "plant process completed" "[ \"\$(cat $d/plant_rc)\" = 0 ]"
check "ecu process completed" "[ \"\$(cat $d/ecu_rc)\" = 0 ]"
check "ECU was active and sent valve commands" "grep -q 'active' $d/ecu.txt"
if [ "${EHSTEER_SANITIZED:-0}" = 1 ]; then
  echo "SKIP RMS within the twin's range: sanitizer build, the processes run several times slower (verdict: $(cat $d/verdict))"
elif grep -q '^overloaded' "$d/verdict"; then
  echo "SKIP RMS within the twin's range: the machine did not keep real time ($(cat $d/verdict)); not a verdict on the ECU"
else
  check "RMS angle error within the twin's range over the ECU's phases (+- 5 %)" "[ \"\$(cat $d/verdict)\" = ok ]"
fi
finish
