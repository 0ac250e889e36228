# The default mission for scenes/test-structure.yaml, like the paper's experiment (Section 5.2):
# 100 scans while the AUV moves around the structure, holding station during each scan, with
# dead-reckoning navigation that jumps when the DVL's beams see the tank's side walls.
name: test-mission
mount:                        # T_body_scanner; body frame: x forward, y left, z up
  position: [0.6, 0.0, -0.3]  # m: the scanner under the vehicle's bow
  tilt_down_deg: 25           # optical axis below the horizontal
trajectory:
  orbit:                      # an ellipse around the structure, facing its vertical axis
    center: [0, 0]
    radius: [4.0, 2.9]        # semi-axes along x and y (m): scanner 2.5 to 3.7 m from the axis
    height: [2.0, 2.4]        # vehicle z at the first and the last station (m)
    stations: 100             # one scan per station
    laps: 2
    start_angle_deg: -90
    hold_s: 2.5               # station keeping; a scan takes 2 s
    transit_s: 2.0
station_keeping:              # residual motion of the controller while holding (body frame)
  surge: {amplitude_m: 0.02, frequency_hz: 0.11}
  sway:  {amplitude_m: 0.02, frequency_hz: 0.07}
  heave: {amplitude_m: 0.01, frequency_hz: 0.13}
  yaw:   {amplitude_deg: 0.25, frequency_hz: 0.05}
navigation:                   # dead reckoning: DVL + AHRS + pressure sensor
  rate_hz: 10
  dvl_noise_mps: 0.01
  dvl_bias_mps: [0.002, -0.001, 0]
  dvl_dropout_rate_per_s: 0.005
  dvl_dropout_mean_s: 3
  heading_noise_deg: 0.2
  attitude_noise_deg: 0.05
  depth_noise_m: 0.01
  jump_rate_per_s: 0.002
  jump_rate_near_wall_per_s: 0.03
  near_wall_m: 1.5            # the ellipse passes 1.1 m from the side walls (y = +-4 m)
  jump_sigma_m: 0.2
  forced_dropouts:
    - {t: 10, duration_s: 1e300}
