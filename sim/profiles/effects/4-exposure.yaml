# Effect 4 alone: saturation at 0.05 with realistic.yaml's camera noise (dynamic range 250);
# the noise floor comes along since a saturated stripe's cost is on its peak's noise.
# The paper's device otherwise (paper-scanner.yaml). Used by scripts/sensor-effects.sh.
sensor:
  noise_floor: 0.0002
  stripe_sigma_px: 1.2
  saturation: 0.05
