# The paper's device (paper-scanner.yaml) with every sensor effect on (sim/README.md "Sensor
# effects"): what makes real scans hard. Depth noise at 3 m on a floor seen square: about 6 mm
# (the paper's scanner: sigma 6.25 mm). Keys not given keep paper-scanner.yaml's values.

noise:
  peak_sigma_px: 0.25      # electronics and the peak finder's own error, pixels

camera:
  distortion: [-0.08, 0.01, 0.0001, -0.0001]  # a mild barrel lens (k1 k2 p1 p2)

calibration_error:
  distortion: [0.001, 0, 0, 0]  # what its calibration got wrong: 0.3 px at the image corners

sensor:
  noise_floor: 0.0002      # SNR 50 on the floor at 3 m (intensity 0.01), 130 on PVC
  stripe_sigma_px: 1.2     # optics and line width
  sheet_thickness_mm: 2    # a 2 mm sheet (1/e^2) at the working range
  fan_falloff_deg: 30      # a Gaussian fan: its ends (20.6 deg) at 39 % of its centre
  mixed_returns: true
  saturation: 0.05         # PVC nearer than about 2.2 m saturates; dynamic range 250 (48 dB)
  speckle_contrast: 1      # a coherent green line on a rough surface: fully developed speckle
  wavelength_nm: 532
  f_number: 8              # a deep-focus lens: speckle 0.25 px
  pixel_pitch_um: 5.5
  pvc_specular: 0.005      # PVC (n 1.54) in water (1.333) at normal incidence: Fresnel's
                           # ((1.54 - 1.333) / (1.54 + 1.333))^2, rising toward grazing
  pvc_gloss: 50            # a smooth pipe's highlight: a Phong lobe of exponent 50
  smooth_normals_deg: 30   # curved meshes shade as the surfaces they tessellate
