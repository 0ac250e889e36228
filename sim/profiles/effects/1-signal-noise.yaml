# Effect 1 alone (sim/README.md "Sensor effects"): peak noise that follows the signal and
# detection as a probability, with realistic.yaml's camera noise.
# The paper's device otherwise (paper-scanner.yaml). Used by scripts/sensor-effects.sh.
sensor:
  noise_floor: 0.0002
  stripe_sigma_px: 1.2
