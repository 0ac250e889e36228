# The scanner of the paper (Section 5.1) as pipescan models it: every value here is the
# built-in default, so this file documents the fields and is a starting point for your own.
# Units: metres, pixels, seconds; angles in degrees (converted to radians on reading).
# Scanner frame S: origin at the camera's optical centre, z along the optical axis, x along the
# image columns, y along the rows.

timing:
  lines: 400               # laser lines (camera images) per scan
  scan_rate_hz: 0.5        # scans per second: a line lasts 1 / (0.5 * 400) = 5 ms

camera:                    # pinhole in air, behind the camera port; no lens distortion
  width_px: 1280           # columns
  height_px: 1000          # rows: one stripe peak per row, so about 1000 points per line
  fx_px: 1400              # focal length along columns, pixels (x 1.333 underwater)
  fy_px: 1400
  cx_px: 640               # principal point; pixel centres at i + 0.5
  cy_px: 500
  distortion: [0, 0, 0, 0] # Brown-Conrady k1 k2 p1 p2 of normalised image coordinates (none)

laser:
  mirror_position_m: [0.3, 0, 0]   # point on the galvo axis: a 0.3 m baseline along x
  mirror_axis: [0, 1, 0]           # galvo axis, which is also the direction the fan spreads in
  zero_angle_deg: 5.729577951      # laser plane at mirror angle 0: tilted 0.1 rad toward -x
  mirror_start_deg: -11.459155903  # mechanical angle of the first line (-0.2 rad) ...
  mirror_end_deg: 11.459155903     # ... and of the last; the plane turns by twice the angle:
                                   # 0.8 rad in air, about 0.6 rad and 4.5 mm between lines at 3 m in water
  fan_half_angle_deg: 20.626480625 # half opening of the laser fan in air (0.36 rad)
  rays_per_row: 1.2                # fan rays cast per image row for peak detection (> 1)

camera_port:               # flat viewport in front of the camera
  point_m: [0, 0, 0.05]    # a point on its inner (air) face
  normal: [0, 0, 1]        # from the air into the water
  thickness_m: 0.012
  n_air: 1.0
  n_glass: 1.49            # acrylic (1.49 to 1.52 for glass)
  n_water: 1.333           # what the calibration assumes; the scene's water is what is real

laser_port:                # flat viewport in front of the mirror
  point_m: [0, 0, 0.05]
  normal: [0, 0, 1]
  thickness_m: 0.012
  n_air: 1.0
  n_glass: 1.49
  n_water: 1.333

returns:                   # intensity = albedo cos(incidence) exp(-2 c R) / R^2, c from the scene's water
  detection_threshold: 0.002   # below it the peak detector finds nothing (grazing, far walls)
  albedo: {object: 0.8, pipe: 0.85, support: 0.5, floor: 0.3, wall: 0.4}

noise:                     # all multiplied by --noise-scale
  peak_sigma_px: 0.2       # sub-pixel peak localisation
  mirror_jitter_deg: 0.00114591559  # random mirror angle error per line (20 microradians)
  extra_sigma_m: 0         # optional isotropic noise per point

calibration_error:         # what the reconstruction believes differs from the device by
  baseline_m: 0
  angle_deg: 0
  distortion: [0, 0, 0, 0] # added to camera.distortion: what the reconstruction removes

sensor:                    # effects beyond the geometry (sim/README.md "Sensor effects"), each
                           # off at the value below; realistic.yaml turns them all on
  noise_floor: 0           # camera noise per pixel as an intensity (SNR 1 there): peak noise that
                           # follows the signal, detection a probability; 0: a hard threshold
  stripe_sigma_px: 1.0     # Gaussian std of the stripe's image on a surface square to the sheet
  sheet_thickness_mm: 0    # 1/e^2 full thickness of the laser sheet: the stripe widens (and dims)
                           # on oblique surfaces; 0: a thin sheet
  fan_falloff_deg: 0       # 1/e^2 half angle of the fan's Gaussian intensity profile; 0: flat
  mixed_returns: false     # rows across a depth edge see both surfaces (merged where they overlap)
  saturation: 0            # intensity that fills a pixel (dynamic range saturation / noise_floor)
  speckle_contrast: 0      # speckle's C (Dorsch et al. 1994; 1: fully developed); 0: none
  wavelength_nm: 532       # laser wavelength (air)
  f_number: 4              # the camera lens's working f-number
  pixel_pitch_um: 5.5      # the camera's pixel size
  pvc_specular: 0          # PVC's mirror share at normal incidence (Schlick's Fresnel: more at
                           # grazing): highlights and second bounces; 0: matte
  pvc_gloss: 50            # Phong exponent of its highlight
