# Effect 7 alone: realistic.yaml's barrel lens and its calibration error.
# The paper's device otherwise (paper-scanner.yaml). Used by scripts/sensor-effects.sh.
camera:
  distortion: [-0.08, 0.01, 0.0001, -0.0001]
calibration_error:
  distortion: [0.001, 0, 0, 0]
