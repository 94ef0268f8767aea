#!/usr/bin/env bash
# Bad input to `ehsteer vt` / `ehsteer live` (docs/vt.md): each exits 2 with a message naming
# the option or key and the value, before anything listens or runs; a port in use exits 1.
# Needs $EHSTEER; run from the repository root. Ends with "N passed, M failed".
set -u
source "$(dirname "${BASH_SOURCE[0]}")/check.sh"

field=scenarios/thesis/path-test1-ehpv.toml
expect2() {  # description, expected text in stderr, command...
  local what="$1" text="$2"
  shift 2
  timeout 20 "$EHSTEER" "$@" > "$out/stdout" 2> "$out/err"
  local rc=$?
  check "$what: exit 2 naming '$text'" "[ $rc -eq 2 ] && grep -qF -- '$text' $out/err"
}
expect2 "live on a non-loopback address without --allow-remote" "--listen" \
  live "$field" --listen 0.0.0.0:18080
expect2 "live with a malformed --listen" "--listen" live "$field" --listen 127.0.0.1
expect2 "live with a host name" "--listen" live "$field" --listen example.org:80
expect2 "live --speed 0" "--speed" live "$field" --speed 0
expect2 "live on an EPS scenario (the EPS never hears the VT)" "system" \
  live scenarios/thesis/path-test1-eps.toml
expect2 "live with the ECU in steer-ready mode" "ecu.command_source" \
  live "$field" --set ecu.command_source=guidance --set tracker.output=guidance
expect2 "live with an unknown key" "nosuch.key" live "$field" --set nosuch.key=1
expect2 "live with a missing file" "no/such.toml" live no/such.toml
expect2 "vt with a bad transport" "--can1" vt --can1 udp:nonsense
expect2 "vt on a non-loopback address" "--listen" vt --can1 udp:127.0.0.1:18101,18102 --listen 10.1.2.3:80

# A second VT on the same HTTP port: the bind fails with the address named, exit 1.
port=$((20000 + $$ % 5000))
timeout 20 "$EHSTEER" vt --can1 udp:127.0.0.1:$((port + 1)),$((port + 2)) --listen 127.0.0.1:$port \
  --duration 5 > "$out/first" 2>&1 &
first=$!
for _ in $(seq 50); do grep -q "VT page:" "$out/first" && break; sleep 0.1; done
check "vt prints its page URL with a 32-hex-digit token" \
  "grep -qE 'VT page: http://127.0.0.1:$port/#token=[0-9a-f]{32}$' $out/first"
timeout 20 "$EHSTEER" vt --can1 udp:127.0.0.1:$((port + 3)),$((port + 2)) --listen 127.0.0.1:$port \
  --duration 1 > /dev/null 2> "$out/err"
rc=$?
check "a second vt on the same port exits 1 naming the address" \
  "[ $rc -eq 1 ] && grep -q '127.0.0.1:$port' $out/err"
kill "$first" 2> /dev/null
wait "$first" 2> /dev/null
finish
