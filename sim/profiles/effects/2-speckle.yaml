# Effect 2 alone: laser speckle of a green line through an F/8 lens (0.25 px), as in realistic.yaml.
# The paper's device otherwise (paper-scanner.yaml). Used by scripts/sensor-effects.sh.
sensor:
  speckle_contrast: 1
  f_number: 8
