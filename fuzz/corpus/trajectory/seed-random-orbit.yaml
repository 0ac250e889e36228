# A 30-station orbit for `pipescan scene random` structures (about 1.3 x 1.3 m, centred on the
# tank's axis): 2.0 to 3.5 m from the structure, one lap. Used for the scan pipeline's figures
# on random structures (recognition/README.md, "Scan pipeline"):
#   pipescan scene random --seed 11 --out s11.yaml
#   pipescan mission s11.yaml --trajectory scenes/random-orbit.yaml --seed 11 --out m11
#   pipescan recognize m11 --db DB --out r11
name: random-orbit
mount: {position: [0.6, 0.0, -0.3], tilt_down_deg: 25}
trajectory:
  orbit: {center: [0, 0], radius: [3.2, 2.8], height: [1.9, 2.3], stations: 30, laps: 1,
          start_angle_deg: -90, hold_s: 2.5, transit_s: 2.0}
