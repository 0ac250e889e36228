#!/usr/bin/env bash
# The README's main job: set up, build, then run the most complete job pipescan has so far on
# the built-in default scene (scenes/test-structure.yaml). Outputs go to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh release
pipescan=build/release/tools/pipescan
scene=scenes/test-structure.yaml
mkdir -p out
"$pipescan" models generate --out out/models
"$pipescan" scene check "$scene"
"$pipescan" scene render "$scene" --out out/test-structure.png
"$pipescan" scene export "$scene" --out out/test-structure.glb
echo
echo "main job done: out/models/ (CAD, catalog, previews), out/test-structure.png, out/test-structure.glb"
