#!/usr/bin/env bash
# Long runs of the libFuzzer harnesses (fuzz/README.md), for the record in docs/benchmarks.md.
#   tools/fuzz.sh [--seconds S] [--jobs N] [--merge] [--build DIR] [HARNESS...]
# Builds the fuzz configuration (clang) in DIR (default build-fuzz), then runs each HARNESS
# (default: all) for S seconds (default 60) in N parallel jobs (default 1), under nice, from the
# committed corpus fuzz/corpus/<harness>/ plus the inputs of earlier runs in
# DIR/fuzz-runs/<harness>/corpus/ (new inputs go there; the committed corpus is not written).
# --merge then adds to fuzz/corpus/<harness>/ the inputs that reach new coverage (libFuzzer
# -merge=1), to be committed. A crashing input is kept as DIR/fuzz-runs/<harness>/crash-*.
# Prints one line per harness: executions, executions per second, corpus size, findings; exits 1
# when any harness found something.
set -euo pipefail
shopt -s nullglob
cd "$(dirname "$0")/.."
root="$(pwd)"
seconds=60 jobs=1 merge=0 build=build-fuzz
harnesses=()
while (($#)); do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --merge) merge=1; shift ;;
    --build) build="$2"; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    -*) echo "tools/fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) harnesses+=("$1"); shift ;;
  esac
done
[[ "$seconds" =~ ^[0-9]+$ && "$seconds" -gt 0 ]] || { echo "--seconds: expected a whole number > 0, got $seconds" >&2; exit 2; }
[[ "$jobs" =~ ^[0-9]+$ && "$jobs" -gt 0 ]] || { echo "--jobs: expected a whole number > 0, got $jobs" >&2; exit 2; }
if ((${#harnesses[@]} == 0)); then
  for d in fuzz/corpus/*/; do harnesses+=("$(basename "$d")"); done
fi
for h in "${harnesses[@]}"; do
  [ -f "fuzz/${h}_fuzz.cc" ] || { echo "tools/fuzz.sh: no harness '$h' (fuzz/${h}_fuzz.cc)" >&2; exit 2; }
done

command -v clang++ >/dev/null || { echo "tools/fuzz.sh: clang++ not found (Debian packages clang, libclang-rt-14-dev)" >&2; exit 1; }
[ -f "$build/CMakeCache.txt" ] ||
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
        -DEHSTEER_FUZZ=ON >/dev/null
targets=()
for h in "${harnesses[@]}"; do targets+=("${h}_fuzz"); done
nice cmake --build "$build" -j"$(nproc)" --target "${targets[@]}"

status=0
printf '%-18s %8s %14s %10s %8s %s\n' harness seconds executions exec/s corpus findings
for h in "${harnesses[@]}"; do
  run="$build/fuzz-runs/$h"
  mkdir -p "$run/corpus"
  rm -f "$run"/fuzz-*.log
  log="$run/last.log"
  artifacts() { find "$run" -maxdepth 1 \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' \) | wc -l; }
  before=$(artifacts)
  # -jobs=N (N > 1) runs N fuzzing processes, each writing $run/fuzz-<i>.log.
  parallel=()
  ((jobs == 1)) || parallel=(-jobs="$jobs" -workers="$jobs")
  set +e
  (cd "$run" && nice -n 10 "$root/$build/fuzz/${h}_fuzz" -max_total_time="$seconds" \
     "${parallel[@]}" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
     -artifact_prefix="$root/$run/" corpus "$root/fuzz/corpus/$h") >"$log" 2>&1
  rc=$?
  set -e
  logs=("$log" "$run"/fuzz-*.log)  # nullglob: fuzz-*.log only with --jobs > 1
  execs=$(awk '/stat::number_of_executed_units/ {n += $2} END {print n + 0}' "${logs[@]}")
  findings=$(($(artifacts) - before))
  if ((rc != 0 && findings == 0)); then findings="rc=$rc (see $log)"; fi
  [ "$findings" = 0 ] || status=1
  printf '%-18s %8s %14s %10s %8s %s\n' "$h" "$seconds" "$execs" "$((execs / seconds))" \
    "$(find "$run/corpus" -type f | wc -l)" "$findings"
  if ((merge)); then
    nice "$build/fuzz/${h}_fuzz" -merge=1 "fuzz/corpus/$h" "$run/corpus" >"$run/merge.log" 2>&1
  fi
done
exit $status
