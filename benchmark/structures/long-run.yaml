# A long run with isolated valves: 2.6 m of pipe along x at z = 0.3 m from cap to cap, a ball
# valve, a butterfly valve, a 3-way ball valve (its branch rising into a cap) and a second ball
# valve spaced along it, on legs. Few objects, far apart: little context for the semantic step.
# Units: metres and degrees; rotation_deg is [roll, pitch, yaw], R = Rz(yaw) Ry(pitch) Rx(roll).
name: long-run

tank: {size: [16, 8, 5], walls: true}
water: {refractive_index: 1.333, attenuation_per_m: 0.2}

objects:
  - {id: cap-w, model: r-socket, position: [-1.3, 0, 0.3]}
  - {id: ball-w, model: ball-valve, position: [-0.8, 0, 0.3]}
  - {id: butterfly, model: butterfly-valve, position: [-0.2, 0, 0.3]}
  - {id: three-way, model: 3-way-ball-valve, position: [0.4, 0, 0.3], rotation_deg: [90, 0, 0]}
  - {id: cap-up, model: r-socket, position: [0.4, 0, 0.72], rotation_deg: [0, 90, 0]}
  - {id: ball-e, model: ball-valve, position: [0.9, 0, 0.3]}
  - {id: cap-e, model: r-socket, position: [1.3, 0, 0.3], rotation_deg: [0, 0, 180]}

pipes:
  - {from: cap-w.a, to: ball-w.a}
  - {from: ball-w.b, to: butterfly.a}
  - {from: butterfly.b, to: three-way.a}
  - {from: three-way.b, to: ball-e.a}
  - {from: ball-e.b, to: cap-e.a}
  - {from: three-way.c, to: cap-up.a}

supports:
  - {position: [-1.05, 0], height: 0.268, diameter: 0.04}
  - {position: [-0.5, 0], height: 0.268, diameter: 0.04}
  - {position: [0.1, 0], height: 0.268, diameter: 0.04}
  - {position: [0.65, 0], height: 0.268, diameter: 0.04}
  - {position: [1.1, 0], height: 0.268, diameter: 0.04}
