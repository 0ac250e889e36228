# Effect 7b alone: realistic.yaml's smooth shading normals (facets meeting at under 30 degrees
# share their corners' normals). The paper's device otherwise (paper-scanner.yaml). Used by
# scripts/sensor-effects.sh.
sensor:
  smooth_normals_deg: 30
