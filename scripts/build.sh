#!/usr/bin/env bash
# Installs what is missing, configures (first time only) and builds incrementally.
# Usage: scripts/build.sh [release|debug|asan]
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-release}
case "$preset" in release|debug|asan) ;; *) echo "build.sh: unknown preset '$preset' (release, debug, asan)" >&2; exit 2;; esac

bash scripts/install-deps.sh

configure_args=()
# CI treats warnings as errors; a developer's build only shows them.
if [ "${CI:-}" = "true" ]; then configure_args+=(-DPIPESCAN_WERROR=ON); fi
if [ ! -f "build/$preset/CMakeCache.txt" ] || [ ${#configure_args[@]} -gt 0 ]; then
  cmake --preset "$preset" "${configure_args[@]}" >"build-$preset-configure.log" 2>&1 ||
    { cat "build-$preset-configure.log" >&2; exit 1; }
  rm -f "build-$preset-configure.log"
fi
cmake --build --preset "$preset"
