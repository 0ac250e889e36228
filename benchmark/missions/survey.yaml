# The survey track's mission: a lawnmower over the tank's middle, where every benchmark
# structure stands. Three rows 1 m apart along x, the scanner looking ahead down the row
# (25 deg down); at 3 m its fan (41 deg) covers about 2.2 m across, so neighbouring rows see
# the structure in part only, each from one side, and the return rows from the other. The
# navigation is worse than the orbits': three times the DVL bias and frequent dropouts.
name: survey
mount: {position: [0.6, 0.0, -0.3], tilt_down_deg: 25}
trajectory:
  lawnmower: {center: [0, 0], size: [8, 2.0], heading_deg: 0, height: 2.1, rows: 3,
              stations_per_row: 13, hold_s: 2.5, transit_s: 3.0}
station_keeping:
  surge: {amplitude_m: 0.02, frequency_hz: 0.11}
  sway:  {amplitude_m: 0.02, frequency_hz: 0.07}
  heave: {amplitude_m: 0.01, frequency_hz: 0.13}
  yaw:   {amplitude_deg: 0.25, frequency_hz: 0.05}
navigation:
  rate_hz: 10
  dvl_noise_mps: 0.015
  dvl_bias_mps: [0.006, -0.004, 0]
  dvl_dropout_rate_per_s: 0.02
  dvl_dropout_mean_s: 4
  heading_noise_deg: 0.3
  attitude_noise_deg: 0.05
  depth_noise_m: 0.01
