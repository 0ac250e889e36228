trajectory:
  waypoints:
    - {t: 0, position: [.nan, 0, 2], scan: true}
    - {t: 1, position: [1, 0, 2]}
