#!/usr/bin/env bash
# The golden closed loop: a small run of the improved set-up (6 scans of the default mission,
# CVFH, a calibration of one structure of 6 scans) whose metrics.json must equal the committed
# one byte for byte, on any x86-64 machine and with any thread count. Then its end-to-end
# counts are checked against an independent count (check_end_to_end.py), and the checker
# against a planted miscount.
# Usage: run_golden.sh PIPESCAN [--update]   (--update rewrites the golden file)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
pipescan=$1
golden=$here/closed-loop-metrics.json
work=$(mktemp -d /tmp/pipescan-golden.XXXXXX)
trap 'rm -rf "$work"' EXIT
"$pipescan" closed-loop --scans 6 --calibration-structures 1 --calibration-scans 6 \
  --descriptor cvfh --seed 1 --threads 2 --out "$work/run" --quiet
if [ "${2:-}" = "--update" ]; then
  cp "$work/run/metrics.json" "$golden"
  echo "run_golden: wrote $golden"
  exit 0
fi
if ! cmp -s "$work/run/metrics.json" "$golden"; then
  echo "run_golden: metrics.json differs from $golden:" >&2
  diff "$golden" "$work/run/metrics.json" | head -40 >&2 || true
  exit 1
fi
python3 "$here/check_end_to_end.py" "$work/run"
# The checker must see a miscount.
python3 - "$work/run/metrics.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
m["setups"][-1]["descriptors"]["cvfh"]["semantic"]["end_to_end"]["right"] += 1
json.dump(m, open(sys.argv[1], "w"))
PY
if python3 "$here/check_end_to_end.py" "$work/run" 2>/dev/null; then
  echo "run_golden: the independent count did not see a planted miscount" >&2
  exit 1
fi
echo "run_golden: metrics.json is the golden file's bytes; the end-to-end counts agree"
