# The benchmark's orbit around structures/legs.yaml: two laps of an ellipse whose height
# climbs from 1.8 to 2.6 m, so the structure is seen from several heights; 40 scans.
name: legs-orbit
mount: {position: [0.6, 0.0, -0.3], tilt_down_deg: 25}
trajectory:
  orbit: {center: [0, 0], radius: [3.0, 2.7], height: [1.8, 2.6], stations: 40, laps: 2,
          start_angle_deg: -90, hold_s: 2.5, transit_s: 2.0}
station_keeping:
  surge: {amplitude_m: 0.02, frequency_hz: 0.11}
  sway:  {amplitude_m: 0.02, frequency_hz: 0.07}
  heave: {amplitude_m: 0.01, frequency_hz: 0.13}
  yaw:   {amplitude_deg: 0.25, frequency_hz: 0.05}
navigation:
  rate_hz: 10
  dvl_noise_mps: 0.01
  dvl_bias_mps: [0.002, -0.001, 0]
  dvl_dropout_rate_per_s: 0.005
  dvl_dropout_mean_s: 3
  heading_noise_deg: 0.2
  attitude_noise_deg: 0.05
  depth_noise_m: 0.01
