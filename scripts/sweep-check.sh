#!/usr/bin/env bash
# The workflow's end-to-end check: the tiny grid (workflow/tiny.yaml, 4 cells)
#   1. locally with one structure file broken: its two cells fail with their logs named, the
#      other two finish; then, the file removed, a rerun does only what is missing;
#   2. through a single-node Slurm started here (scripts/slurm-local.sh) and stopped at the
#      end, even on failure;
# and checks that both merged tables, reports and figures are the same bytes.
# Usage: scripts/sweep-check.sh [PIPESCAN]   (default: build/release/tools/pipescan)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
pipescan=${1:-$root/build/release/tools/pipescan}
pipescan=$(cd "$(dirname "$pipescan")" && pwd)/$(basename "$pipescan")
[ -x "$pipescan" ] || { echo "sweep-check: $pipescan is not an executable" >&2; exit 1; }
command -v snakemake >/dev/null ||
  { echo "sweep-check: snakemake not found (scripts/install-deps.sh installs it)" >&2; exit 1; }
export USER=${USER:-$(id -un)}  # Snakemake's Slurm executor reads it

work=$(mktemp -d /tmp/pipescan-sweep-check.XXXXXX)
cleanup() {
  "$root/scripts/slurm-local.sh" stop "$work/slurm" || true
  if [ "${keep:-0}" = 1 ]; then echo "sweep-check: kept $work" >&2; else rm -rf "$work"; fi
}
trap cleanup EXIT
fail() { echo "sweep-check: $*" >&2; keep=1; exit 1; }

snake=(snakemake -s "$root/workflow/Snakefile" --configfile "$root/workflow/tiny.yaml"
       --config "pipescan=$pipescan" --quiet)

# 1. Local, with structure 3 broken before the run: a scene the checker refuses.
mkdir -p "$work/local/sweep/tiny/structures"
printf 'name: broken\ntank: {size: [1, 1]}\n' > "$work/local/sweep/tiny/structures/s3.yaml"
start=$(date +%s)
if (cd "$work/local" && "${snake[@]}" --profile "$root/workflow/profiles/local" \
      > "$work/local.log" 2>&1); then
  fail "the run with a broken structure succeeded"
fi
for c in s3_seed1_noise1.0 s3_seed1_noise2.0; do
  log=$(ls "$work"/local/sweep/tiny/logs/cells/$c*.log)
  grep -q "s3.yaml" "$log" || fail "$log does not name the broken file: $(cat "$log")"
  grep -q "failed: .*$(basename "$log")" "$work/local.log" ||
    fail "the failed cell's log is not reported (see $work/local.log)"
done
for c in s4_seed1_noise1.0 s4_seed1_noise2.0; do
  ls "$work"/local/sweep/tiny/cells/$c*/metrics.json >/dev/null 2>&1 ||
    fail "cell $c did not finish beside the failed ones"
done
rm "$work/local/sweep/tiny/structures/s3.yaml"
todo=$(cd "$work/local" && "${snake[@]}" --cores 2 --dry-run 2>/dev/null |
       awk '$1 == "cell" || $1 == "structure" || $1 == "database" || $1 == "confusion" {print $1 "=" $2}' |
       sort | tr '\n' ' ')
[ "$todo" = "cell=2 structure=1 " ] || fail "the rerun would do more or less than what is missing: $todo"
(cd "$work/local" && "${snake[@]}" --profile "$root/workflow/profiles/local" > "$work/local2.log" 2>&1) ||
  fail "the rerun failed (see $work/local2.log)"
local_s=$(( $(date +%s) - start ))

# 2. Through Slurm.
eval "$("$root/scripts/slurm-local.sh" start "$work/slurm")"
start=$(date +%s)
(cd "$work" && mkdir -p slurm-run && cd slurm-run &&
   "${snake[@]}" --profile "$root/workflow/profiles/slurm" > "$work/slurm.log" 2>&1) ||
  fail "the Slurm run failed (see $work/slurm.log)"
slurm_s=$(( $(date +%s) - start ))
submitted=$(grep -c "has been submitted with SLURM jobid" "$work/slurm.log" || true)
[ "$submitted" -ge 8 ] || fail "only $submitted jobs went through Slurm (see $work/slurm.log)"

# 3. The same bytes.
a=$work/local/sweep/tiny/merged
b=$work/slurm-run/sweep/tiny/merged
for f in "$a"/*; do
  cmp -s "$f" "$b/$(basename "$f")" || fail "merged $(basename "$f") differs between the local and the Slurm run"
done
for f in "$work"/local/sweep/tiny/cells/*/metrics.json; do
  cell=$(basename "$(dirname "$f")")
  cmp -s "$f" "$work/slurm-run/sweep/tiny/cells/$cell/metrics.json" ||
    fail "cell $cell's metrics.json differs between the local and the Slurm run"
done
echo "sweep-check: tiny grid local ${local_s} s (failure, then the rerun of what was missing), Slurm ${slurm_s} s ($submitted jobs submitted); $(ls "$a" | wc -l) merged files identical"
