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
failures=()  # "phase: what failed", printed again at the very end (a CI log is often read from its tail)
fail() { status=1; failures+=("$1"); }
# The tests a ctest run in $1 failed (ctest keeps the list in Testing/Temporary/LastTestsFailed.log).
failed_tests() { sed 's/^[0-9]*://' "$1/Testing/Temporary/LastTestsFailed.log" 2>/dev/null | paste -sd' ' -; }

# 1. The real-time tests (ctest label `realtime`: processes on the UDP bus at real time, each
# RUN_SERIAL) take most of the suite's wall time and little CPU: they mostly wait for the clock.
# The Release and the ASan/UBSan ones run side by side, one at a time in each configuration (so
# at most two real-time tests at once, on two cores), and meanwhile the libFuzzer harnesses are
# built at the lowest CPU priority (nice 19: the real-time processes, SCHED_FIFO where they ask
# for it, take the CPU whenever they need it).
echo "== real-time tests, Release and ASan/UBSan side by side; the fuzz build beside them =="
# field_process_tests binds fixed UDP ports (23001 ...), so its two copies must not overlap: the
# Release one in the Release chain, the ASan/UBSan one on its own after both chains.
# A host stall of tens of ms (this is a shared VM: wake-ups of SCHED_FIFO processes have come
# 100 ms late) fails a real-time run for reasons outside the code, so a failed real-time test gets
# one more attempt; the summary at the end names every test that needed it.
realtime() {  # realtime <build dir> <name> <ctest selection>...
  local dir="$1" name="$2" rc=0
  shift 2
  timed "$name real-time tests" ctest --test-dir "$dir" -L realtime "$@" -j1 --output-on-failure \
    --repeat until-pass:2 --timeout 600 > "$dir/realtime-tests.log" 2>&1 || rc=1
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
  [ "$(cat "$dir/realtime-tests.rc")" = 0 ] || fail "$dir real-time tests: $(failed_tests "$dir")"
done
timed "ASan/UBSan field_process_tests" ctest --test-dir build-asan -R '^field_process_tests$' \
  --output-on-failure --repeat until-pass:2 --timeout 600 2>&1 | tee build-asan/field-process-tests.log ||
  fail "build-asan field_process_tests"

# 2. Everything else (the unit tests and the CLI scripts), all cores, one configuration at a time.
echo "== Release =="
timed "Release tests (not real-time)" ctest --test-dir build -LE realtime -j"$jobs" --output-on-failure \
  --timeout 300 || fail "build tests (not real-time): $(failed_tests build)"
echo "== AddressSanitizer + UndefinedBehaviorSanitizer =="
timed "ASan/UBSan tests (not real-time)" ctest --test-dir build-asan -LE realtime -j"$jobs" \
  --output-on-failure --timeout 600 || fail "build-asan tests (not real-time): $(failed_tests build-asan)"

# 3. The libFuzzer harnesses: a short run of each.
echo "== libFuzzer harnesses: short runs (clang, ASan + UBSan) =="
fuzz_ctest_start=$SECONDS
if [ "$fuzz_status" = 0 ]; then
  ctest --test-dir build-fuzz -j"$jobs" --output-on-failure --timeout 300 ||
    fail "build-fuzz short runs: $(failed_tests build-fuzz)"
else
  echo "fuzz build failed: no short runs" >&2
  fail "build-fuzz: the build failed"
fi
echo "fuzz configuration: ${fuzz_build_s} s to configure and build, $((SECONDS - fuzz_ctest_start)) s of short runs"

# The summary, last, so that the tail of the log says what failed and where to look.
echo "== summary =="
for dir in build build-asan; do
  retried=$(cat "$dir/realtime-tests.log" "$dir/field-process-tests.log" 2>/dev/null |
    grep -E 'Test +#[0-9]+: .*\*\*\*(Failed|Timeout)' | sed -E 's/.*Test +#[0-9]+: ([^ ]+).*/\1/' |
    sort -u | paste -sd' ' -) || true
  [ -n "$retried" ] && echo "$dir: real-time tests that failed a first attempt: $retried (their output is above)"
done
if [ "$status" = 0 ]; then
  echo "every phase passed"
else
  for f in "${failures[@]}"; do echo "FAILED $f"; done
  # The failed checks of the shell tests (check.sh prints "FAIL ..."), with the test's own lines
  # around them, from the real-time logs (the other phases printed theirs just above).
  for dir in build build-asan; do
    [ "$(cat "$dir/realtime-tests.rc")" = 0 ] && continue
    echo "-- $dir/realtime-tests.log, the failed checks with 8 lines before each:"
    grep -B8 -E '^FAIL |\*\*\*Failed|\*\*\*Timeout|Exception' "$dir/realtime-tests.log" | tail -60 || true
  done
fi
exit $status
