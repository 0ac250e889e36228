#!/usr/bin/env bash
# The README's main job: set up, build, then run the most complete job pipescan has so far.
# Today: regenerate the six PVC models with previews into out/models and check each one.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh release
pipescan=build/release/tools/pipescan
out=out/models
"$pipescan" models generate --out "$out"
for glb in "$out"/*.glb; do
  echo
  "$pipescan" models check "$glb"
done
echo
echo "main job done: models, catalog and previews in $out/"
