#!/usr/bin/env bash
# Bad input through the CLI, as an attacker would give it: every case must end in a clear error
# (exit 2, naming the key or file and the value) within seconds - never a crash, a hang, a silent
# default or a file written outside --out. Needs $EHSTEER; run from the repository root.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/check.sh"

# run CMD...: runs with a 20 s limit, stdout to $out/o, stderr to $out/e, exit status in $rc
# (124 = it hung, 139 = SIGSEGV).
run() { timeout 20 "$@" > "$out/o" 2> "$out/e"; rc=$?; }
base() { printf 'name = "%s"\nduration_s = 2.5\n' "$1"; }

# --- outputs stay inside --out ----------------------------------------------------------------
mkdir -p "$out/a/b/o"
for name in '../../escaped' '/tmp/ehsteer-abs-escape' 'x/../../y' '..'; do
  base "$name" > "$out/n.toml"
  rm -rf "$out/a/b/o"/* /tmp/ehsteer-abs-escape.*
  run "$EHSTEER" run "$out/n.toml" --out "$out/a/b/o"
  check "name '$name': exits 0 and writes only inside --out" \
    "[ $rc -eq 0 ] && [ -z \"\$(find $out -path $out/a/b/o -prune -o -type f -newer $out/n.toml -print | grep -v '/[oe]\$')\" ] && ! ls /tmp/ehsteer-abs-escape.* >/dev/null 2>&1 && ls $out/a/b/o/*.json >/dev/null"
done
printf 'name = ""\n' > "$out/n.toml"
run "$EHSTEER" run "$out/n.toml" --out "$out/a/b/o"
check "empty name exits 2 naming the key" "[ $rc -eq 2 ] && grep -q 'name = \"\"' $out/e"
printf 'name = "a\\u0000b"\n' > "$out/n.toml"
run "$EHSTEER" run "$out/n.toml" --out "$out/a/b/o"
check "a NUL in the name exits 2 naming the key" "[ $rc -eq 2 ] && grep -q 'name' $out/e"

# --- files that are not files ---------------------------------------------------------------
run "$EHSTEER" run /dev/zero
check "run /dev/zero exits 2 at once naming the file" "[ $rc -eq 2 ] && grep -q '/dev/zero' $out/e && grep -qi 'regular file' $out/e"
run "$EHSTEER" can decode /dev/zero
check "can decode /dev/zero exits 2 at once naming the file" "[ $rc -eq 2 ] && grep -q '/dev/zero' $out/e"
run "$EHSTEER" can replay /dev/zero --to virtual --fast
check "can replay /dev/zero exits 2" "[ $rc -eq 2 ] && grep -q '/dev/zero' $out/e"
mkdir -p "$out/dir.toml"
run "$EHSTEER" run "$out/dir.toml"
check "a directory as the scenario exits 2" "[ $rc -eq 2 ] && grep -q 'dir.toml' $out/e"
head -c 3000000 /dev/zero | tr '\0' '#' > "$out/big.toml"
run "$EHSTEER" run "$out/big.toml"
check "a 3 MB scenario exits 2 naming the size limit" "[ $rc -eq 2 ] && grep -q 'big.toml' $out/e && grep -q 'bytes' $out/e"
head -c 2000000 /dev/zero | tr '\0' 'A' > "$out/long.log"
run "$EHSTEER" can decode "$out/long.log"
check "a log with a 2 MB line exits 2" "[ $rc -eq 2 ] && grep -q 'long.log:1' $out/e"
python3 -c "print('{\"type\":\"LineString\",\"coordinates\":' + '[' * 100000)" > "$out/deep.geojson"
printf 'name = "deep"\n[field]\nenabled = true\n[path]\nkind = "file"\nfile = "deep.geojson"\n' > "$out/deep.toml"
run "$EHSTEER" run "$out/deep.toml" --out "$out/o1"
check "GeoJSON nested 100000 deep exits 2 naming the file and the nesting" "[ $rc -eq 2 ] && grep -q 'deep.geojson' $out/e && grep -qi 'nest' $out/e"
printf '{"type":"LineString","coordinates":[[0,0],[1e999,0]]}' > "$out/huge.geojson"
sed 's/deep.geojson/huge.geojson/' "$out/deep.toml" > "$out/huge.toml"
run "$EHSTEER" run "$out/huge.toml" --out "$out/o1"
check "a GeoJSON number out of range exits 2 naming the file, no json.exception" \
  "[ $rc -eq 2 ] && grep -q 'huge.geojson' $out/e && ! grep -q 'json.exception' $out/e"

# --- numbers ----------------------------------------------------------------------------------
for d in inf 1e12 -1 nan; do
  run "$EHSTEER" ecu --config scenarios/thesis/step-ehpv.toml --can1 udp:127.0.0.1:29901,29902 \
      --can2 udp:127.0.0.1:29903,29904 --duration "$d"
  check "ecu --duration $d exits 2 naming --duration" "[ $rc -eq 2 ] && grep -q -- '--duration' $out/e"
done
for kv in 'controller.transform_a=1e308' 'cylinder.stroke_m=5e-324' 'oil.bulk_modulus_pa=1e300' \
          'sensor.noise_std_deg=-1' 'gnss.period_s=1e-300' 'tractor.wheelbase_m=1e9'; do
  run "$EHSTEER" run scenarios/thesis/step-ehpv.toml --set "$kv" --out "$out/o2"
  check "--set $kv exits 2 naming --set and the key" "[ $rc -eq 2 ] && grep -q -- '--set' $out/e && grep -q \"${kv%%=*}\" $out/e"
done
printf 'name = "x"\n[cylinder]\nstroke_m = 5e-324\n' > "$out/tiny.toml"
run "$EHSTEER" run "$out/tiny.toml" --out "$out/o2"
check "cylinder.stroke_m = 5e-324 in a file exits 2 naming file and key" "[ $rc -eq 2 ] && grep -q 'tiny.toml' $out/e && grep -q 'cylinder.stroke_m' $out/e"
run "$EHSTEER" run scenarios/thesis/step-ehpv.toml --set $'duration_s=3\nfoo=1' --out "$out/o2"
check "--set with a line break exits 2" "[ $rc -eq 2 ] && grep -q -- '--set' $out/e"
run "$EHSTEER" run scenarios/thesis/step-ehpv.toml --set sim.plant_step_s=0.004 --out "$out/o2"
check "a --set value that fails validation is reported against --set" \
  "[ $rc -eq 2 ] && grep -q -- '--set' $out/e && ! grep -q 'step-ehpv.toml' $out/e"
# Documented [0.001, 1] but enforced [0.01, 1]: documentation and checks now say [0.01, 1].
run "$EHSTEER" run scenarios/thesis/step-ehpv.toml --set ecu.control_period_s=0.002 --out "$out/o2"
check "ecu.control_period_s = 0.002 exits 2 naming the key and [0.01, 1]" \
  "[ $rc -eq 2 ] && grep -q 'ecu.control_period_s = 0.002' $out/e && grep -qF '[0.01, 1]' $out/e"
check "docs/scenarios.md documents ecu.control_period_s as [0.01, 1]" \
  "grep -q 'ecu.control_period_s.*\[0.01, 1\]' docs/scenarios.md && ! grep -q 'control_period_s.*0.001, 1' docs/*.md"
run "$EHSTEER" run scenarios/thesis/hil-sine-p.toml --set metrics.start_s=1000 --out "$out/o2"
check "metrics.start_s past the end names metrics.start_s (not first_index)" \
  "[ $rc -eq 2 ] && grep -q 'metrics.start_s' $out/e && ! grep -q first_index $out/e"
run "$EHSTEER" run scenarios/thesis/step-ehpv.toml --set target.start_s=1000 --out "$out/o2"
check "target.start_s past the end names target.start_s (not t_step)" \
  "[ $rc -eq 2 ] && grep -q 'target.start_s' $out/e && ! grep -q t_step $out/e"

# --- logs -------------------------------------------------------------------------------------
printf '(0000000001.000000) can1 600#0100\n(9200000001.000000) can1 600#0100\n' > "$out/gap.log"
run "$EHSTEER" can replay "$out/gap.log" --to virtual --speed 0.001
check "can replay of a 9.2e9 s gap exits 2 naming the gap" "[ $rc -eq 2 ] && grep -q 'gap.log' $out/e"
run "$EHSTEER" can replay "$out/gap.log" --to virtual --fast
check "can replay --fast of a 9.2e9 s gap exits 2" "[ $rc -eq 2 ] && grep -q 'gap.log' $out/e"
printf '(0000000001.000000) can\033[31m1 600#0100\n' > "$out/esc.log"
run "$EHSTEER" can decode "$out/esc.log"
check "an interface name with a terminal escape is refused, the escape not printed" \
  "[ $rc -eq 2 ] && ! grep -q \$'\\033' $out/e $out/o"
run "$EHSTEER" can replay "$out/gap.log" --to virtual --fast --interface $'x\033[2J'
check "an --interface with a terminal escape is not echoed raw" "[ $rc -eq 2 ] && ! grep -q \$'\\033' $out/e"
printf '(0000000001.000000) can1 600#0100\n' > "$out/one.log"
run "$EHSTEER" can replay "$out/one.log" --to $'socketcan:x\033[2J' --fast
check "a socketcan interface with a terminal escape is not echoed raw" "[ $rc -ne 0 ] && ! grep -q \$'\\033' $out/e"

finish
