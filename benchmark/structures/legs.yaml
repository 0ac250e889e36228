# A loop on legs: a square loop at z = 0.5 m (four elbows, a ball valve, a butterfly valve, an
# R-Tee whose branch rises into a 3-way ball valve and a cap, a ball valve) with a support leg
# under every one of its pipes: legs stand where pipes meet the floor's view.
# Units: metres and degrees; rotation_deg is [roll, pitch, yaw], R = Rz(yaw) Ry(pitch) Rx(roll).
name: legs

tank: {size: [16, 8, 5], walls: true}
water: {refractive_index: 1.333, attenuation_per_m: 0.2}

objects:
  - {id: elbow-sw, model: elbow, position: [-0.55, -0.55, 0.5]}
  - {id: elbow-se, model: elbow, position: [0.55, -0.55, 0.5], rotation_deg: [0, 0, 90]}
  - {id: elbow-ne, model: elbow, position: [0.55, 0.55, 0.5], rotation_deg: [0, 0, 180]}
  - {id: elbow-nw, model: elbow, position: [-0.55, 0.55, 0.5], rotation_deg: [0, 0, -90]}
  - {id: ball-s, model: ball-valve, position: [0, -0.55, 0.5]}
  - {id: butterfly-e, model: butterfly-valve, position: [0.55, 0, 0.5], rotation_deg: [0, 0, 90]}
  - {id: tee-n, model: r-tee, position: [0, 0.55, 0.5], rotation_deg: [90, 0, 0]}
  - {id: ball-w, model: ball-valve, position: [-0.55, 0, 0.5], rotation_deg: [0, 0, 90]}
  - {id: three-way-up, model: 3-way-ball-valve, position: [0, 0.55, 0.9], rotation_deg: [0, -90, 0]}
  - {id: cap-up, model: r-socket, position: [0, 0.55, 1.22], rotation_deg: [0, 90, 0]}
  - {id: cap-side, model: r-socket, position: [0, 0.85, 0.9], rotation_deg: [0, 0, -90]}

pipes:
  - {from: elbow-sw.a, to: ball-s.a}
  - {from: ball-s.b, to: elbow-se.b}
  - {from: elbow-se.a, to: butterfly-e.a}
  - {from: butterfly-e.b, to: elbow-ne.b}
  - {from: elbow-ne.a, to: tee-n.b}
  - {from: tee-n.a, to: elbow-nw.b}
  - {from: elbow-nw.a, to: ball-w.b}
  - {from: ball-w.a, to: elbow-sw.b}
  - {from: tee-n.c, to: three-way-up.a}
  - {from: three-way-up.b, to: cap-up.a}
  - {from: three-way-up.c, to: cap-side.a}

supports:
  - {position: [-0.3, -0.55], height: 0.468, diameter: 0.04}
  - {position: [0.3, -0.55], height: 0.468, diameter: 0.04}
  - {position: [0.55, -0.3], height: 0.468, diameter: 0.04}
  - {position: [0.55, 0.3], height: 0.468, diameter: 0.04}
  - {position: [0.3, 0.55], height: 0.468, diameter: 0.04}
  - {position: [-0.3, 0.55], height: 0.468, diameter: 0.04}
  - {position: [-0.55, 0.3], height: 0.468, diameter: 0.04}
  - {position: [-0.55, -0.3], height: 0.468, diameter: 0.04}
