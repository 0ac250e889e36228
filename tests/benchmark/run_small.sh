#!/usr/bin/env bash
# The benchmark end to end on a small run, then its refusals:
#   1. `--split dev --track clear --structures 2 --scans 10`: results.csv has a row per cell,
#      summary.csv and report.md are written, and a rerun resumes (the same bytes, no cell rerun);
#   2. bad input exits 2 with one line naming the option or the file and line, nothing written;
#   3. a split whose second structure is one of the calibration's structures: that cell fails
#      (the calibration refuses the structure it scores), is listed in the report with its
#      log's last lines, and the other cell finishes;
#   4. mission folders as structures (a simulated one, scored; one imported from its bag,
#      listed unscored) with a --classifier-cmd, whose figures join the report and summary.
# Usage: run_small.sh PIPESCAN
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
pipescan=$1
work=$(mktemp -d /tmp/pipescan-benchmark-test.XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "run_small: $*" >&2; exit 1; }

# 1. The small run, then its resumption.
"$pipescan" benchmark --split dev --track clear --structures 2 --scans 10 --out "$work/small" --quiet
rows=$(tail -n +2 "$work/small/results.csv" | grep -c ',ok,' || true)
[ "$rows" = 2 ] || fail "results.csv has $rows finished cells, not 2: $(cat "$work/small/results.csv")"
grep -q '^clear,cvfh_semantic_end_to_end_mean_class,2,' "$work/small/summary.csv" ||
  fail "summary.csv lacks the pooled end-to-end figure"
grep -q '| clear | ' "$work/small/report.md" || fail "report.md lacks the clear track's row"
grep -q '^stages-clear-r11,"scan pipeline",' "$work/small/times.csv" ||
  fail "times.csv lacks the cells' stage times: $(head -5 "$work/small/times.csv")"
sha() { (cd "$1" && sha256sum results.csv summary.csv report.md cells/*/*/metrics.json); }
before=$(sha "$work/small")
start=$(date +%s)
"$pipescan" benchmark --split dev --track clear --structures 2 --scans 10 --out "$work/small" --quiet
[ "$(sha "$work/small")" = "$before" ] || fail "the rerun changed the results"
[ $(( $(date +%s) - start )) -lt 60 ] || fail "the rerun took a minute: it redid finished cells"

# 2. Bad input.
refuse() {  # refuse EXPECTED-TEXT ARGS...
  local expected=$1; shift
  set +e; "$pipescan" benchmark "$@" > "$work/out.txt" 2>&1; local rc=$?; set -e
  [ $rc = 2 ] || fail "benchmark $* exited $rc, not 2: $(cat "$work/out.txt")"
  [ "$(wc -l < "$work/out.txt")" = 1 ] || fail "benchmark $* printed more than one line: $(cat "$work/out.txt")"
  grep -q -- "$expected" "$work/out.txt" || fail "benchmark $*: '$(cat "$work/out.txt")' does not name $expected"
}
refuse "split: 'nosuch'" --split nosuch --out "$work/bad1"
refuse "--track: murky" --track murky --out "$work/bad2"
cat > "$work/twice.yaml" <<YAML
split: mine
defaults: {orbit: $here/../../scenes/random-orbit.yaml, survey: $here/../../benchmark/missions/survey.yaml}
structures:
  - {name: a, seed: 11, random: {}}
  - {name: b, seed: 11, random: {objects: 6}}
YAML
refuse "twice.yaml:5: seed 11 is listed twice" --split "$work/twice.yaml" --out "$work/bad3"
printf 'name: broken\ntank: {size: [1, 1]}\n' > "$work/broken.yaml"
sed -e 's/- {name: b, seed: 11, random: {objects: 6}}/- {name: b, seed: 12, scene: broken.yaml}/' \
  "$work/twice.yaml" > "$work/broken-split.yaml"
refuse "structure b: " --split "$work/broken-split.yaml" --out "$work/bad4"
for d in bad1 bad2 bad3 bad4; do [ ! -e "$work/$d" ] || fail "a refused run wrote $work/$d"; done

# 3. A structure the calibration was measured on (random structure 1001 for seed 1).
sed -e 's/- {name: b, seed: 11, random: {objects: 6}}/- {name: copy, seed: 1001, random: {}}/' \
  "$work/twice.yaml" > "$work/copy.yaml"
set +e
"$pipescan" benchmark --split "$work/copy.yaml" --track clear --scans 10 --calibration-structures 2 \
  --calibration-scans 10 --out "$work/copy" --quiet 2> "$work/copy.err"
rc=$?
set -e
[ $rc = 1 ] || fail "a run with a failed cell exited $rc, not 1: $(cat "$work/copy.err")"
grep -q "1 cells failed" "$work/copy.err" || fail "the failure is not reported: $(cat "$work/copy.err")"
grep -q "is the structure being scored" "$work/copy/report.md" ||
  fail "report.md does not show the failed cell's log: $(cat "$work/copy/report.md")"
grep -q '^clear,a,ok,' "$work/copy/results.csv" || fail "the other cell did not finish"
grep -q '^clear,copy,failed' "$work/copy/results.csv" || fail "results.csv does not list the failed cell"

# 4. Mission folders as structures, one simulated and one imported from its bag (no ground
#    truth), with a classifier of crops as a command beside the descriptors.
"$pipescan" mission "$here/../../scenes/test-structure.yaml" \
  --trajectory "$here/../../scenes/test-mission.yaml" --scans 3 --out "$work/m" --quiet
"$pipescan" export rosbag "$work/m" --out "$work/m.bag" --quiet
"$pipescan" import rosbag "$work/m.bag" --odometry-topic /pipescan/odometry/navigation \
  --out "$work/rec" --quiet
cat > "$work/size.py" <<'PY'
import json, sys
for line in sys.stdin:
    head = open(line.strip(), "rb").read(2000).split(b"\n")
    n = int([h for h in head if h.startswith(b"POINTS")][0].split()[1])
    scores = [0.2] * 6
    scores[1 if n > 2000 else 2] = 1.0
    print(json.dumps(scores), flush=True)
PY
printf 'split: folders\nstructures:\n  - {name: sim, seed: 21, mission: m}\n  - {name: rec, seed: 22, mission: rec}\n' \
  > "$work/folders.yaml"
"$pipescan" benchmark --split "$work/folders.yaml" --track clear --calibration-structures 1 \
  --calibration-scans 3 --classifier-cmd "size=/usr/bin/python3 $work/size.py" \
  --out "$work/folders" --quiet
grep -q '^clear,sim,ok,' "$work/folders/results.csv" || fail "the simulated folder was not scored"
grep -q '^clear,rec,unscored,' "$work/folders/results.csv" ||
  fail "the recording is not listed unscored: $(cat "$work/folders/results.csv")"
grep -q '^clear,size_semantic_end_to_end_mean_class,1,' "$work/folders/summary.csv" ||
  fail "summary.csv lacks the classifier's figures (pooled over the one scored cell)"
grep -q 'Missions without ground truth' "$work/folders/report.md" ||
  fail "report.md does not list the recording"
grep -q '| size end to end |' "$work/folders/report.md" || fail "report.md lacks the classifier"
echo "run_small: the small run, its resumption, 4 refusals, a failed cell, mission folders and a classifier as expected"
