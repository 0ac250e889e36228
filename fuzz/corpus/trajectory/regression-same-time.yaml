trajectory:
  waypoints:
    - {t: 0, position: [0, 0, 2], scan: true}
    - {t: 0, position: [1, 0, 2]}
