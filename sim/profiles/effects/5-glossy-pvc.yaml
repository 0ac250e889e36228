# Effect 5 alone: glossy PVC (Fresnel's F0 for PVC in water) with highlights and second bounces.
# The paper's device otherwise (paper-scanner.yaml). Used by scripts/sensor-effects.sh.
sensor:
  pvc_specular: 0.005
  pvc_gloss: 50
