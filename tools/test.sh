#!/usr/bin/env bash
# Quick start, command 2 (and CI): every test, in a Release build and in an ASan/UBSan build.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
jobs="$(nproc)"
# Each build prints its wall and CPU seconds (user+sys of the compilers and linkers): on a
# shared machine the wall time says little, the CPU seconds are the cost (docs/benchmarks.md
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
# The libFuzzer harnesses (fuzz/README.md): a clang build of just them and the libraries they
# link, then a short run of each. Without a clang that links libFuzzer they skip, saying why.
fuzz_start=$SECONDS
fuzz_cxx=clang++
command -v "$fuzz_cxx" >/dev/null || fuzz_cxx=c++
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$fuzz_cxx" \
      -DEHSTEER_FUZZ=ON >/dev/null
timed "fuzz build" cmake --build build-fuzz -j"$jobs"
fuzz_build_s=$((SECONDS - fuzz_start))
status=0
echo "== Release =="
timed "Release tests" ctest --test-dir build -j"$jobs" --output-on-failure --timeout 300 || status=1
echo "== AddressSanitizer + UndefinedBehaviorSanitizer =="
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  timed "ASan/UBSan tests" ctest --test-dir build-asan -j"$jobs" --output-on-failure --timeout 600 || status=1
echo "== libFuzzer harnesses: short runs (clang, ASan + UBSan) =="
fuzz_ctest_start=$SECONDS
ctest --test-dir build-fuzz -j"$jobs" --output-on-failure --timeout 300 || status=1
echo "fuzz configuration: ${fuzz_build_s} s to configure and build, $((SECONDS - fuzz_ctest_start)) s of short runs"
exit $status
