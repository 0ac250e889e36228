# A valve manifold on a header pipe: a header along x at z = 0.35 m with three R-Tees whose
# branches rise into a ball valve, a butterfly valve and a 3-way ball valve, each capped by an
# R-Socket; elbows at the header's ends turn up into caps; legs under the header.
# Units: metres and degrees; rotation_deg is [roll, pitch, yaw], R = Rz(yaw) Ry(pitch) Rx(roll).
name: valve-manifold

tank: {size: [16, 8, 5], walls: true}
water: {refractive_index: 1.333, attenuation_per_m: 0.2}

objects:
  - {id: elbow-w, model: elbow, position: [-0.8, 0, 0.35], rotation_deg: [90, 0, 0]}
  - {id: tee-1, model: r-tee, position: [-0.4, 0, 0.35], rotation_deg: [90, 0, 0]}
  - {id: tee-2, model: r-tee, position: [0, 0, 0.35], rotation_deg: [90, 0, 0]}
  - {id: tee-3, model: r-tee, position: [0.4, 0, 0.35], rotation_deg: [90, 0, 0]}
  - {id: elbow-e, model: elbow, position: [0.8, 0, 0.35], rotation_deg: [90, 0, 180]}
  - {id: ball-1, model: ball-valve, position: [-0.4, 0, 0.75], rotation_deg: [0, -90, 0]}
  - {id: butterfly-2, model: butterfly-valve, position: [0, 0, 0.78], rotation_deg: [0, -90, 0]}
  - {id: three-way-3, model: 3-way-ball-valve, position: [0.4, 0, 0.78], rotation_deg: [0, -90, 0]}
  - {id: cap-1, model: r-socket, position: [-0.4, 0, 1.05], rotation_deg: [0, 90, 0]}
  - {id: cap-2, model: r-socket, position: [0, 0, 1.12], rotation_deg: [0, 90, 0]}
  - {id: cap-3, model: r-socket, position: [0.4, 0, 1.12], rotation_deg: [0, 90, 0]}
  - {id: cap-3c, model: r-socket, position: [0.4, 0.32, 0.78], rotation_deg: [0, 0, -90]}
  - {id: cap-w, model: r-socket, position: [-0.8, 0, 0.75], rotation_deg: [0, 90, 0]}
  - {id: cap-e, model: r-socket, position: [0.8, 0, 0.75], rotation_deg: [0, 90, 0]}

pipes:
  - {from: elbow-w.a, to: tee-1.a}
  - {from: tee-1.b, to: tee-2.a}
  - {from: tee-2.b, to: tee-3.a}
  - {from: tee-3.b, to: elbow-e.a}
  - {from: tee-1.c, to: ball-1.a}
  - {from: tee-2.c, to: butterfly-2.a}
  - {from: tee-3.c, to: three-way-3.a}
  - {from: ball-1.b, to: cap-1.a}
  - {from: butterfly-2.b, to: cap-2.a}
  - {from: three-way-3.b, to: cap-3.a}
  - {from: three-way-3.c, to: cap-3c.a}
  - {from: elbow-w.b, to: cap-w.a}
  - {from: elbow-e.b, to: cap-e.a}

supports:
  - {position: [-0.6, 0], height: 0.318, diameter: 0.04}
  - {position: [0.2, 0], height: 0.318, diameter: 0.04}
