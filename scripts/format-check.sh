#!/usr/bin/env bash
# Every C and C++ file of the repository in the committed style (.clang-format): prints the
# files that drift and exits 1 if any does. `scripts/format-check.sh --fix` rewrites them.
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.c' '*.h' '*.inc' | grep -v '^fuzz/corpus/')
if [ "${1:-}" = "--fix" ]; then
  clang-format -i "${files[@]}"
  exit 0
fi
report=$(mktemp)
trap 'rm -f "$report"' EXIT
if ! clang-format --dry-run -Werror "${files[@]}" 2>"$report"; then
  grep -o '^[^:]*:[0-9]*' "$report" | cut -d: -f1 | sort -u |
    sed 's/^/format-check: drifts from .clang-format: /' >&2
  echo "format-check: run scripts/format-check.sh --fix" >&2
  exit 1
fi
echo "format-check: ${#files[@]} files in the committed style"
