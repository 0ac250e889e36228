#!/usr/bin/env bash
# The README's test command: set up, build, run every test under ctest, then (release, the
# default) the sweep workflow's check (scripts/sweep-check.sh: the tiny grid locally and through
# a single-node Slurm started and stopped by it, about 3 minutes) and each libFuzzer target for
# 10 s (scripts/fuzz.sh; a minute in all).
# Usage: scripts/test.sh [release|debug|asan]
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-release}
bash scripts/build.sh "$preset"
ctest --preset "$preset" -j 2
if [ "$preset" = release ]; then
  bash scripts/sweep-check.sh "build/$preset/tools/pipescan"
  bash scripts/fuzz.sh 10
fi
