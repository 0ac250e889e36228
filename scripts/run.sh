#!/usr/bin/env bash
# The README's main job: set up, build, then run the most complete job pipescan has so far on
# the built-in default scene (scenes/test-structure.yaml). Outputs go to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh release
pipescan=build/release/tools/pipescan
scene=scenes/test-structure.yaml
# Fresh outputs: a folder left by an older version would be refused as another job's.
rm -rf out/mission out/views out/views-crops out/views-scanner-crops out/confusion out/recognize out/closed-loop \
  out/closed-loop-paper
mkdir -p out
"$pipescan" models generate --out out/models
"$pipescan" scene check "$scene"
"$pipescan" scene render "$scene" --out out/test-structure.png
"$pipescan" scene export "$scene" --out out/test-structure.glb
"$pipescan" scan "$scene" --seed 1 --out out/scan.pcd --png out/scan.png
"$pipescan" scan "$scene" --seed 1 --yaw-rate 1 --out out/scan-yaw.pcd --png out/scan-yaw-error.png --color error
# The closed loop, twice: the paper's set-up (ideal database, the isolated-view SYN
# P(Z|X)), then the improved one (scanner views cut like crops, P(Z|X) measured on crops of random
# structures per band of the descriptor's margin, unrecognisable views left out), which also
# scores the paper's SYN P(Z|X) on its crops so that each step shows on its own.
"$pipescan" closed-loop --setup paper --seed 1 --out out/closed-loop-paper
"$pipescan" closed-loop --seed 1 --confusion out/closed-loop-paper/confusion --png --out out/closed-loop
"$pipescan" bench scan
"$pipescan" bench mission --repeats 1
echo
echo "main job done: out/models/ (CAD, catalog, previews), out/test-structure.{png,glb},"
echo "out/scan.{pcd,json,png} (a scan from 3 m), out/scan-yaw.* (1 deg/s yaw, coloured by error),"
echo "out/closed-loop-paper/ and out/closed-loop/: the default mission simulated (mission/),"
echo "recognised scan by scan (recognize/, with pictures in the second), tracked, estimated and"
echo "scored: report.md beside the paper's Tables 3, 5 and 6 with Figures 12 to 14, metrics.json;"
echo "their view databases, the SYN confusion matrices (closed-loop-paper/confusion/) and the"
echo "crops' P(Z|X) from random structures (closed-loop/calibration/)"
