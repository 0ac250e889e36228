#!/usr/bin/env bash
# The cost of each sensor effect to recognition (sim/README.md "Sensor effects"): the closed
# loop with no effect, each effect alone (sim/profiles/effects/) and all of them
# (sim/profiles/realistic.yaml, in scattering water), on the default mission and on
# `pipescan scene random` structures with their orbit, then a Markdown table of the CVFH rates (improved set-up), pipe recall, crop
# purity and completeness, object recall and the rebuilt structure's object F1. Every closed loop
# resumes into OUT, so a killed run goes on where it stopped. About 2 minutes a closed loop on 2
# cores: 20 for the default mission and one random structure. Effect 6, the water, is the
# scene's: each structure is also written in pool water that scatters (below), where the row
# "6-water" runs the paper's device and "realistic" every effect.
# Usage: scripts/sensor-effects.sh OUT [RANDOM_SEED...]   (default: random structure 11)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: scripts/sensor-effects.sh OUT [RANDOM_SEED...]}
shift
seeds=("${@:-11}")
pipescan=${PIPESCAN:-build/release/tools/pipescan}
mkdir -p "$out"
profiles=(none sim/profiles/effects/*.yaml 6-water sim/profiles/realistic.yaml)
# Pool water (c 0.2 per metre) half of whose attenuation is scattering, with 2 particles of
# marine snow (0.5 mm) per litre.
water="water:
  refractive_index: 1.333
  attenuation_per_m: 0.2
  scattering_per_m: 0.1
  particles_per_litre: 2"
structures=(default)
sed '/^water:/,/^[a-z]/{/^water:/d;/^  /d}' scenes/test-structure.yaml > "$out/default.yaml"
for s in "${seeds[@]}"; do
  "$pipescan" scene random --seed "$s" --out "$out/random-$s.yaml" -q
  structures+=("random-$s")
done
for st in "${structures[@]}"; do
  { cat "$out/$st.yaml"; echo "$water"; } > "$out/$st-water.yaml"
  for prof in "${profiles[@]}"; do
    name=$(basename "$prof" .yaml)
    dir="$out/$st-$name"
    [ -f "$dir/metrics.json" ] && continue
    args=(--out "$dir" -q)
    scene=$st
    case $name in
      none) ;;
      6-water) scene=$st-water ;;
      realistic) scene=$st-water; args+=(--profile "$prof") ;;
      *) args+=(--profile "$prof") ;;
    esac
    if [ "$st" = default ] && [ "$scene" = default ]; then
      "$pipescan" closed-loop "${args[@]}"
    elif [ "$st" = default ]; then
      "$pipescan" closed-loop "$out/$scene.yaml" --trajectory scenes/test-mission.yaml "${args[@]}"
    else
      "$pipescan" closed-loop "$out/$scene.yaml" --seed "${st#random-}" "${args[@]}"
    fi
  done
done
names=()
for prof in "${profiles[@]}"; do names+=("$(basename "$prof" .yaml)"); done
python3 - "$out" "${structures[*]}" "${names[*]}" <<'PY'
import json, os, sys
out, structures, names = sys.argv[1], sys.argv[2].split(), sys.argv[3].split()
for st in structures:
    print(f"\n{st}\n")
    print("| effects | descriptor | Bayesian | semantic | pipe recall | crop purity | "
          "crop completeness | object recall | twin F1 |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name in names:
        d = f"{st}-{name}"
        if not os.path.exists(os.path.join(out, d, "metrics.json")):
            continue
        m = json.load(open(os.path.join(out, d, "metrics.json")))
        setup = [s for s in m["setups"] if s.get("name") == m["headline_setup"]][0]
        cvfh = setup["descriptors"]["cvfh"]
        rate = lambda k: cvfh[k]["average_recognition_percent"]
        e = json.load(open(os.path.join(out, d, "recognize", "evaluation.json")))
        f1 = m["structure"]["cvfh"]["score"]["object_f1"]
        print(f"| {name} | {rate('descriptor'):.1f} | {rate('bayesian'):.1f} | "
              f"{rate('semantic'):.1f} | {e['pipe_recall']:.3f} | {e['median_crop_purity']:.3f} | "
              f"{e['median_crop_completeness']:.3f} | {e['object_recall']:.3f} | {f1:.3f} |")
PY
