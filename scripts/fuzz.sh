#!/usr/bin/env bash
# Runs the libFuzzer targets of fuzz/ (clang, ASan + UBSan: the fuzz preset) for a while each.
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET=600] [TARGET...]   (targets: scene profile
#        trajectory pcd mesh database observations observation_model metrics scan_pipeline;
#        default all)
# New inputs go to build/fuzz/corpus/<target> (not the repository); a finding is written to
# build/fuzz/findings/<target>/ and ends the script with exit 1: add it to
# fuzz/corpus/<target>/regression-<what>.<ext>, fix the cause, and ctest replays it for ever.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] &&
  targets=(scene profile trajectory pcd mesh database observations observation_model metrics
    scan_pipeline)
case "$seconds" in ''|*[!0-9]*) echo "fuzz.sh: SECONDS must be a whole number, got '$seconds'" >&2; exit 2;; esac

bash scripts/install-deps.sh
if [ ! -f build/fuzz/CMakeCache.txt ]; then
  cmake --preset fuzz >build-fuzz-configure.log 2>&1 || { cat build-fuzz-configure.log >&2; exit 1; }
  rm -f build-fuzz-configure.log
fi
cmake --build --preset fuzz --target "${targets[@]/#/fuzz_}"

export PIPESCAN_DATA_DIR=$PWD
# Leaks are not what these targets look for (PCL and yaml-cpp keep caches for the process).
# alloc_dealloc_mismatch: Debian's libpcl_features (PCL 1.13) releases with operator delete a
# buffer it allocated with malloc, inside OUR-CVFH's reference frames (computeRFAndShapeDistribution,
# on views with several frames); glibc's operator delete is free, so nothing is corrupted, and
# AddressSanitizer cannot suppress this report for one library only.
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:alloc_dealloc_mismatch=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
status=0
for t in "${targets[@]}"; do
  corpus=build/fuzz/corpus/$t findings=build/fuzz/findings/$t
  mkdir -p "$corpus" "$findings"
  echo "fuzz.sh: $t for $seconds s" >&2
  # -timeout: an input taking 10 s is a hang; -rss_limit_mb: 2 GB is a memory bomb. The scan
  # pipeline's inputs are whole clouds: a mission scan's 87,000 points take 500 kB, and about
  # a second each under the sanitizers.
  max_len=65536 timeout=10
  if [ "$t" = scan_pipeline ]; then max_len=1048576 timeout=60; fi
  if ! build/fuzz/fuzz/fuzz_$t -max_total_time="$seconds" -timeout=$timeout -rss_limit_mb=2048 \
      -seed=1 -max_len=$max_len -print_final_stats=1 -artifact_prefix="$findings/" \
      "$corpus" "fuzz/corpus/$t" 2> "build/fuzz/$t.log"; then
    echo "fuzz.sh: $t found a problem: $(ls "$findings" | head -3 | tr '\n' ' ')(log: build/fuzz/$t.log)" >&2
    tail -40 "build/fuzz/$t.log" >&2
    status=1
  else
    grep -E "stat::number_of_executed_units|cov:" "build/fuzz/$t.log" | tail -2 >&2
  fi
done
exit $status
