# As two-laps-transit.yaml, with the DVL losing bottom lock for 20 s while out of view
# (150 to 170 s): the last velocity is held through the turn at the tank's end, and dead
# reckoning comes back to the structure off by the held velocity's error times 20 s.
name: dropout-transit
mount:                        # T_body_scanner; body frame: x forward, y left, z up
  position: [0.6, 0.0, -0.3]  # m: the scanner under the vehicle's bow
  tilt_down_deg: 25           # optical axis below the horizontal
trajectory:
  waypoints:
    - {t: 0.0, position: [0.000, -2.900, 2.00], rpy_deg: [0, 0, 90.00], scan: true}
    - {t: 2.5, position: [0.000, -2.900, 2.00], rpy_deg: [0, 0, 90.00]}
    - {t: 6.5, position: [1.236, -2.758, 2.01], rpy_deg: [0, 0, 114.14], scan: true}
    - {t: 9.0, position: [1.236, -2.758, 2.01], rpy_deg: [0, 0, 114.14]}
    - {t: 13.0, position: [2.351, -2.346, 2.02], rpy_deg: [0, 0, 135.06], scan: true}
    - {t: 15.5, position: [2.351, -2.346, 2.02], rpy_deg: [0, 0, 135.06]}
    - {t: 19.5, position: [3.236, -1.705, 2.03], rpy_deg: [0, 0, 152.22], scan: true}
    - {t: 22.0, position: [3.236, -1.705, 2.03], rpy_deg: [0, 0, 152.22]}
    - {t: 26.0, position: [3.804, -0.896, 2.04], rpy_deg: [0, 0, 166.74], scan: true}
    - {t: 28.5, position: [3.804, -0.896, 2.04], rpy_deg: [0, 0, 166.74]}
    - {t: 32.5, position: [4.000, 0.000, 2.05], rpy_deg: [0, 0, -180.00], scan: true}
    - {t: 35.0, position: [4.000, 0.000, 2.05], rpy_deg: [0, 0, -180.00]}
    - {t: 39.0, position: [3.804, 0.896, 2.06], rpy_deg: [0, 0, -166.74], scan: true}
    - {t: 41.5, position: [3.804, 0.896, 2.06], rpy_deg: [0, 0, -166.74]}
    - {t: 45.5, position: [3.236, 1.705, 2.07], rpy_deg: [0, 0, -152.22], scan: true}
    - {t: 48.0, position: [3.236, 1.705, 2.07], rpy_deg: [0, 0, -152.22]}
    - {t: 52.0, position: [2.351, 2.346, 2.08], rpy_deg: [0, 0, -135.06], scan: true}
    - {t: 54.5, position: [2.351, 2.346, 2.08], rpy_deg: [0, 0, -135.06]}
    - {t: 58.5, position: [1.236, 2.758, 2.09], rpy_deg: [0, 0, -114.14], scan: true}
    - {t: 61.0, position: [1.236, 2.758, 2.09], rpy_deg: [0, 0, -114.14]}
    - {t: 65.0, position: [0.000, 2.900, 2.11], rpy_deg: [0, 0, -90.00], scan: true}
    - {t: 67.5, position: [0.000, 2.900, 2.11], rpy_deg: [0, 0, -90.00]}
    - {t: 71.5, position: [-1.236, 2.758, 2.12], rpy_deg: [0, 0, -65.86], scan: true}
    - {t: 74.0, position: [-1.236, 2.758, 2.12], rpy_deg: [0, 0, -65.86]}
    - {t: 78.0, position: [-2.351, 2.346, 2.13], rpy_deg: [0, 0, -44.94], scan: true}
    - {t: 80.5, position: [-2.351, 2.346, 2.13], rpy_deg: [0, 0, -44.94]}
    - {t: 84.5, position: [-3.236, 1.705, 2.14], rpy_deg: [0, 0, -27.78], scan: true}
    - {t: 87.0, position: [-3.236, 1.705, 2.14], rpy_deg: [0, 0, -27.78]}
    - {t: 91.0, position: [-3.804, 0.896, 2.15], rpy_deg: [0, 0, -13.26], scan: true}
    - {t: 93.5, position: [-3.804, 0.896, 2.15], rpy_deg: [0, 0, -13.26]}
    - {t: 97.5, position: [-4.000, 0.000, 2.16], rpy_deg: [0, 0, -0.00], scan: true}
    - {t: 100.0, position: [-4.000, 0.000, 2.16], rpy_deg: [0, 0, -0.00]}
    - {t: 104.0, position: [-3.804, -0.896, 2.17], rpy_deg: [0, 0, 13.26], scan: true}
    - {t: 106.5, position: [-3.804, -0.896, 2.17], rpy_deg: [0, 0, 13.26]}
    - {t: 110.5, position: [-3.236, -1.705, 2.18], rpy_deg: [0, 0, 27.78], scan: true}
    - {t: 113.0, position: [-3.236, -1.705, 2.18], rpy_deg: [0, 0, 27.78]}
    - {t: 117.0, position: [-2.351, -2.346, 2.19], rpy_deg: [0, 0, 44.94], scan: true}
    - {t: 119.5, position: [-2.351, -2.346, 2.19], rpy_deg: [0, 0, 44.94]}
    - {t: 123.5, position: [-1.236, -2.758, 2.20], rpy_deg: [0, 0, 65.86], scan: true}
    - {t: 126.0, position: [-1.236, -2.758, 2.20], rpy_deg: [0, 0, 65.86]}
    - {t: 144.0, position: [6.000, -1.000, 2.20], rpy_deg: [0, 0, 0.00], scan: true}
    - {t: 146.5, position: [6.000, -1.000, 2.20], rpy_deg: [0, 0, 0.00]}
    - {t: 152.0, position: [6.000, 0.000, 2.20], rpy_deg: [0, 0, 0.00], scan: true}
    - {t: 154.5, position: [6.000, 0.000, 2.20], rpy_deg: [0, 0, 0.00]}
    - {t: 160.0, position: [6.000, 1.000, 2.20], rpy_deg: [0, 0, 0.00], scan: true}
    - {t: 162.5, position: [6.000, 1.000, 2.20], rpy_deg: [0, 0, 0.00]}
    - {t: 174.0, position: [4.000, -2.900, 2.30], rpy_deg: [0, 0, 150.00]}
    - {t: 186.0, position: [0.000, -2.900, 2.20], rpy_deg: [0, 0, 90.00], scan: true}
    - {t: 188.5, position: [0.000, -2.900, 2.20], rpy_deg: [0, 0, 90.00]}
    - {t: 192.5, position: [1.236, -2.758, 2.21], rpy_deg: [0, 0, 114.14], scan: true}
    - {t: 195.0, position: [1.236, -2.758, 2.21], rpy_deg: [0, 0, 114.14]}
    - {t: 199.0, position: [2.351, -2.346, 2.22], rpy_deg: [0, 0, 135.06], scan: true}
    - {t: 201.5, position: [2.351, -2.346, 2.22], rpy_deg: [0, 0, 135.06]}
    - {t: 205.5, position: [3.236, -1.705, 2.23], rpy_deg: [0, 0, 152.22], scan: true}
    - {t: 208.0, position: [3.236, -1.705, 2.23], rpy_deg: [0, 0, 152.22]}
    - {t: 212.0, position: [3.804, -0.896, 2.24], rpy_deg: [0, 0, 166.74], scan: true}
    - {t: 214.5, position: [3.804, -0.896, 2.24], rpy_deg: [0, 0, 166.74]}
    - {t: 218.5, position: [4.000, 0.000, 2.25], rpy_deg: [0, 0, -180.00], scan: true}
    - {t: 221.0, position: [4.000, 0.000, 2.25], rpy_deg: [0, 0, -180.00]}
    - {t: 225.0, position: [3.804, 0.896, 2.26], rpy_deg: [0, 0, -166.74], scan: true}
    - {t: 227.5, position: [3.804, 0.896, 2.26], rpy_deg: [0, 0, -166.74]}
    - {t: 231.5, position: [3.236, 1.705, 2.27], rpy_deg: [0, 0, -152.22], scan: true}
    - {t: 234.0, position: [3.236, 1.705, 2.27], rpy_deg: [0, 0, -152.22]}
    - {t: 238.0, position: [2.351, 2.346, 2.28], rpy_deg: [0, 0, -135.06], scan: true}
    - {t: 240.5, position: [2.351, 2.346, 2.28], rpy_deg: [0, 0, -135.06]}
    - {t: 244.5, position: [1.236, 2.758, 2.29], rpy_deg: [0, 0, -114.14], scan: true}
    - {t: 247.0, position: [1.236, 2.758, 2.29], rpy_deg: [0, 0, -114.14]}
    - {t: 251.0, position: [0.000, 2.900, 2.31], rpy_deg: [0, 0, -90.00], scan: true}
    - {t: 253.5, position: [0.000, 2.900, 2.31], rpy_deg: [0, 0, -90.00]}
    - {t: 257.5, position: [-1.236, 2.758, 2.32], rpy_deg: [0, 0, -65.86], scan: true}
    - {t: 260.0, position: [-1.236, 2.758, 2.32], rpy_deg: [0, 0, -65.86]}
    - {t: 264.0, position: [-2.351, 2.346, 2.33], rpy_deg: [0, 0, -44.94], scan: true}
    - {t: 266.5, position: [-2.351, 2.346, 2.33], rpy_deg: [0, 0, -44.94]}
    - {t: 270.5, position: [-3.236, 1.705, 2.34], rpy_deg: [0, 0, -27.78], scan: true}
    - {t: 273.0, position: [-3.236, 1.705, 2.34], rpy_deg: [0, 0, -27.78]}
    - {t: 277.0, position: [-3.804, 0.896, 2.35], rpy_deg: [0, 0, -13.26], scan: true}
    - {t: 279.5, position: [-3.804, 0.896, 2.35], rpy_deg: [0, 0, -13.26]}
    - {t: 283.5, position: [-4.000, 0.000, 2.36], rpy_deg: [0, 0, -0.00], scan: true}
    - {t: 286.0, position: [-4.000, 0.000, 2.36], rpy_deg: [0, 0, -0.00]}
    - {t: 290.0, position: [-3.804, -0.896, 2.37], rpy_deg: [0, 0, 13.26], scan: true}
    - {t: 292.5, position: [-3.804, -0.896, 2.37], rpy_deg: [0, 0, 13.26]}
    - {t: 296.5, position: [-3.236, -1.705, 2.38], rpy_deg: [0, 0, 27.78], scan: true}
    - {t: 299.0, position: [-3.236, -1.705, 2.38], rpy_deg: [0, 0, 27.78]}
    - {t: 303.0, position: [-2.351, -2.346, 2.39], rpy_deg: [0, 0, 44.94], scan: true}
    - {t: 305.5, position: [-2.351, -2.346, 2.39], rpy_deg: [0, 0, 44.94]}
    - {t: 309.5, position: [-1.236, -2.758, 2.40], rpy_deg: [0, 0, 65.86], scan: true}
    - {t: 312.0, position: [-1.236, -2.758, 2.40], rpy_deg: [0, 0, 65.86]}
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
    - {t: 150, duration_s: 20}
