#!/usr/bin/env bash
# The README's main job: set up, build, then run the most complete job pipescan has so far on
# the built-in default scene (scenes/test-structure.yaml). Outputs go to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh release
pipescan=build/release/tools/pipescan
scene=scenes/test-structure.yaml
# Fresh outputs: a folder left by an older version would be refused as another job's.
rm -rf out/mission out/views out/views-crops out/confusion out/recognize
mkdir -p out
"$pipescan" models generate --out out/models
"$pipescan" scene check "$scene"
"$pipescan" scene render "$scene" --out out/test-structure.png
"$pipescan" scene export "$scene" --out out/test-structure.glb
"$pipescan" scan "$scene" --seed 1 --out out/scan.pcd --png out/scan.png
"$pipescan" scan "$scene" --seed 1 --yaw-rate 1 --out out/scan-yaw.pcd --png out/scan-yaw-error.png --color error
"$pipescan" mission "$scene" --trajectory scenes/test-mission.yaml --seed 1 --out out/mission
"$pipescan" views --out out/views --seed 1
"$pipescan" confusion --db out/views --out out/confusion --seed 1
"$pipescan" views --crops --out out/views-crops --seed 1
"$pipescan" recognize out/mission --db out/views-crops --out out/recognize --png
"$pipescan" bench scan
"$pipescan" bench mission --repeats 1
"$pipescan" bench recognition
echo
echo "main job done: out/models/ (CAD, catalog, previews), out/test-structure.{png,glb},"
echo "out/scan.{pcd,json,png} (a scan from 3 m), out/scan-yaw.* (1 deg/s yaw, coloured by error),"
echo "out/mission/ (100 scans around the structure, navigation.csv, manifest.json, pictures),"
echo "out/views/ (view database), out/confusion/ (confusion matrices and P(Z|X) per descriptor),"
echo "out/views-crops/ (the database cut like crops), out/recognize/ (the scan pipeline on every"
echo "mission scan against it: per-scan JSON and pictures, evaluation.md)"
