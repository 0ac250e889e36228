# Effect 3 alone: a 2 mm sheet (the stripe widens on oblique surfaces), a Gaussian fan and
# mixed returns at depth edges, as in realistic.yaml.
# The paper's device otherwise (paper-scanner.yaml). Used by scripts/sensor-effects.sh.
sensor:
  stripe_sigma_px: 1.2
  sheet_thickness_mm: 2
  fan_falloff_deg: 30
  mixed_returns: true
