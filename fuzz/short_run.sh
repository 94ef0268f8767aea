#!/usr/bin/env bash
# The ctest short run of one harness (fuzz/CMakeLists.txt):
#   short_run.sh HARNESS CORPUS SECONDS WORKDIR
# replays every input of the committed CORPUS, then fuzzes for SECONDS from it with a fixed
# seed. New inputs go to WORKDIR/new (the committed corpus is never written), a crashing input
# to WORKDIR/ (its path is printed by libFuzzer). Exit 0 when nothing was found.
#   short_run.sh --skip REASON
# prints why the harnesses are not built and exits 77 (ctest: skipped).
set -euo pipefail
if [ "${1:-}" = "--skip" ]; then
  echo "SKIPPED: fuzz harnesses not built: $2"
  exit 77
fi
harness="$1" corpus="$2" seconds="$3" work="$4"
[ -d "$corpus" ] || { echo "no corpus folder $corpus" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work/new"
# -rss_limit_mb: the harnesses are small; more means a leak or an unbounded allocation.
# -timeout: seconds for one input; more is a hang.
exec "$harness" -seed=1 -max_total_time="$seconds" -timeout=10 -rss_limit_mb=1024 \
  -print_final_stats=1 -artifact_prefix="$work/" "$work/new" "$corpus"
