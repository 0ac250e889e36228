trajectory:
  waypoints:
    - {t: 0, position: [0, -3, 1.5], rpy_deg: [0,0,90], scan: true}
    - {t: 1e-320, position: [1, -3, 1.5]}
    - {t: 5, position: [1, -3, 1.5]}
