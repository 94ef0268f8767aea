#!/usr/bin/env bash
# Quick start, command 2 (and CI): every test, in a Release build and in an ASan/UBSan build,
# and the libFuzzer harnesses' short runs in a clang build.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
jobs="$(nproc)"
# Each phase prints its wall and CPU seconds (user+sys of the compilers, linkers and tests): on
# a shared machine the wall time says little, the CPU seconds are the cost (docs/benchmarks.md
# "Test suite time").
timed() {
  local TIMEFORMAT="$1: %0R s wall, %U+%S s CPU (user+sys)"
  shift
  time "$@"
}
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
timed "Release build" cmake --build build -j"$jobs"
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEHSTEER_SANITIZE=ON >/dev/null
timed "ASan/UBSan build" cmake --build build-asan -j"$jobs"
export ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1  # (plain builds ignore them)
status=0

# 1. The real-time tests (ctest label `realtime`: processes on the UDP bus at real time, each
# RUN_SERIAL) take most of the suite's wall time and little CPU: they mostly wait for the clock.
# The Release and the ASan/UBSan ones run side by side, one at a time in each configuration (so
# at most two real-time tests at once, on two cores), and meanwhile the libFuzzer harnesses are
# built at the lowest CPU priority (nice 19: the real-time processes, SCHED_FIFO where they ask
# for it, take the CPU whenever they need it).
echo "== real-time tests, Release and ASan/UBSan side by side; the fuzz build beside them =="
# field_process_tests binds fixed UDP ports (23001 ...), so its two copies must not overlap: the
# Release one in the Release chain, the ASan/UBSan one on its own after both chains.
realtime() {  # realtime <build dir> <name> <ctest selection>...
  local dir="$1" name="$2" rc=0
  shift 2
  timed "$name real-time tests" ctest --test-dir "$dir" -L realtime "$@" -j1 --output-on-failure \
    --timeout 600 > "$dir/realtime-tests.log" 2>&1 || rc=1
  echo "$rc" > "$dir/realtime-tests.rc"
}
realtime build Release 2> build/realtime-tests.time &
rt_release=$!
realtime build-asan ASan/UBSan -E '^field_process_tests$' 2> build-asan/realtime-tests.time &
rt_asan=$!
# The libFuzzer harnesses (fuzz/README.md): a clang build of just them and the libraries they
# link, run below. Without a clang that links libFuzzer they skip, saying why.
fuzz_start=$SECONDS
fuzz_cxx=clang++
command -v "$fuzz_cxx" >/dev/null || fuzz_cxx=c++
fuzz_status=0
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$fuzz_cxx" \
      -DEHSTEER_FUZZ=ON >/dev/null
timed "fuzz build (nice 19, beside the real-time tests)" nice -n 19 cmake --build build-fuzz -j"$jobs" ||
  fuzz_status=1
fuzz_build_s=$((SECONDS - fuzz_start))
wait $rt_release $rt_asan || true
for dir in build build-asan; do
  cat "$dir/realtime-tests.log" "$dir/realtime-tests.time"
  [ "$(cat "$dir/realtime-tests.rc")" = 0 ] || status=1
done
timed "ASan/UBSan field_process_tests" ctest --test-dir build-asan -R '^field_process_tests$' \
  --output-on-failure --timeout 600 || status=1

# 2. Everything else (the unit tests and the CLI scripts), all cores, one configuration at a time.
echo "== Release =="
timed "Release tests (not real-time)" ctest --test-dir build -LE realtime -j"$jobs" --output-on-failure \
  --timeout 300 || status=1
echo "== AddressSanitizer + UndefinedBehaviorSanitizer =="
timed "ASan/UBSan tests (not real-time)" ctest --test-dir build-asan -LE realtime -j"$jobs" \
  --output-on-failure --timeout 600 || status=1

# 3. The libFuzzer harnesses: a short run of each.
echo "== libFuzzer harnesses: short runs (clang, ASan + UBSan) =="
fuzz_ctest_start=$SECONDS
if [ "$fuzz_status" = 0 ]; then
  ctest --test-dir build-fuzz -j"$jobs" --output-on-failure --timeout 300 || status=1
else
  echo "fuzz build failed: no short runs" >&2
  status=1
fi
echo "fuzz configuration: ${fuzz_build_s} s to configure and build, $((SECONDS - fuzz_ctest_start)) s of short runs"
exit $status
