#!/usr/bin/env bash
# Runs the libFuzzer targets of fuzz/ (clang, ASan + UBSan: the fuzz preset) for a while each.
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET=600] [TARGET...]   (targets: scene profile
#        trajectory pcd mesh database; default all)
# New inputs go to build/fuzz/corpus/<target> (not the repository); a finding is written to
# build/fuzz/findings/<target>/ and ends the script with exit 1: add it to
# fuzz/corpus/<target>/regression-<what>.<ext>, fix the cause, and ctest replays it for ever.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(scene profile trajectory pcd mesh database)
case "$seconds" in ''|*[!0-9]*) echo "fuzz.sh: SECONDS must be a whole number, got '$seconds'" >&2; exit 2;; esac

bash scripts/install-deps.sh
if [ ! -f build/fuzz/CMakeCache.txt ]; then
  cmake --preset fuzz >build-fuzz-configure.log 2>&1 || { cat build-fuzz-configure.log >&2; exit 1; }
  rm -f build-fuzz-configure.log
fi
cmake --build --preset fuzz --target "${targets[@]/#/fuzz_}"

export PIPESCAN_DATA_DIR=$PWD
# Leaks are not what these targets look for (PCL and yaml-cpp keep caches for the process).
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
status=0
for t in "${targets[@]}"; do
  corpus=build/fuzz/corpus/$t findings=build/fuzz/findings/$t
  mkdir -p "$corpus" "$findings"
  echo "fuzz.sh: $t for $seconds s" >&2
  # -timeout: an input taking 10 s is a hang; -rss_limit_mb: 2 GB is a memory bomb.
  if ! build/fuzz/fuzz/fuzz_$t -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -seed=1 -max_len=65536 -print_final_stats=1 -artifact_prefix="$findings/" \
      "$corpus" "fuzz/corpus/$t" 2> "build/fuzz/$t.log"; then
    echo "fuzz.sh: $t found a problem: $(ls "$findings" | head -3 | tr '\n' ' ')(log: build/fuzz/$t.log)" >&2
    tail -40 "build/fuzz/$t.log" >&2
    status=1
  else
    grep -E "stat::number_of_executed_units|cov:" "build/fuzz/$t.log" | tail -2 >&2
  fi
done
exit $status
