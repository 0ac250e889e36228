# pipescan's version of the paper's test structure (Section 5.2, Figure 11): about 1.4 m wide,
# 1.4 m deep and 1.2 m high, 13 objects of the six classes joined by 64 mm PVC pipes, standing
# on legs on the floor of a 16 x 8 x 5 m test tank (walls are what plane segmentation removes).
#
# A horizontal loop at z = 0.35 m with an elbow at each corner, a ball valve, an R-Tee (whose
# branch rises), a butterfly valve, a 3-way ball valve (whose branch rises) and a second R-Tee
# (whose branch ends in an R-Socket) along its edges; the two risers meet over the middle
# through two elbows and a ball valve at z = 1.1 m. Every connectivity group of Table 4 is
# present: 3 pipes (tees, 3-way), 2 orthogonal (elbows), 2 collinear (valves), 1 pipe (socket).
#
# Units: metres and degrees. rotation_deg is [roll, pitch, yaw]: R = Rz(yaw) Ry(pitch) Rx(roll).
name: test-structure

tank:
  size: [16, 8, 5]          # length x, width y, water depth z (floor at z = 0)
  walls: true

water:
  refractive_index: 1.333
  attenuation_per_m: 0.2    # beam attenuation at 532 nm in pool water

objects:
  # Lower loop, corners (elbow ports: a along model +x, b along model +y).
  - {id: elbow-sw, model: elbow, position: [-0.6, -0.6, 0.35]}
  - {id: elbow-se, model: elbow, position: [0.6, -0.6, 0.35], rotation_deg: [0, 0, 90]}
  - {id: elbow-ne, model: elbow, position: [0.6, 0.6, 0.35], rotation_deg: [0, 0, 180]}
  - {id: elbow-nw, model: elbow, position: [-0.6, 0.6, 0.35], rotation_deg: [0, 0, -90]}
  # Lower loop, along the edges.
  - {id: ball-s, model: ball-valve, position: [-0.3, -0.6, 0.35]}
  - {id: tee-s, model: r-tee, position: [0, -0.6, 0.35], rotation_deg: [90, 0, 0]}
  - {id: butterfly-e, model: butterfly-valve, position: [0.6, 0, 0.35], rotation_deg: [0, 0, 90]}
  - {id: three-way-n, model: 3-way-ball-valve, position: [0, 0.6, 0.35], rotation_deg: [90, 0, 0]}
  - {id: tee-w, model: r-tee, position: [-0.6, 0, 0.35], rotation_deg: [0, 0, -90]}
  # The R-Socket is placed by topology: its port a faces tee-w's branch through 0.25 m of pipe.
  - id: socket-w
    model: r-socket
    attach: {port: a, to: tee-w.c, pipe_length: 0.25}
  # Top run over the middle.
  - {id: elbow-top-s, model: elbow, position: [0, -0.6, 1.1], rotation_deg: [0, 90, 0]}
  - {id: elbow-top-n, model: elbow, position: [0, 0.6, 1.1], rotation_deg: [0, 90, 180]}
  - {id: ball-top, model: ball-valve, position: [0, 0, 1.1], rotation_deg: [0, 0, 90]}

pipes:
  - {from: elbow-sw.a, to: ball-s.a}
  - {from: ball-s.b, to: tee-s.a}
  - {from: tee-s.b, to: elbow-se.b}
  - {from: elbow-se.a, to: butterfly-e.a}
  - {from: butterfly-e.b, to: elbow-ne.b}
  - {from: elbow-ne.a, to: three-way-n.b}
  - {from: three-way-n.a, to: elbow-nw.b}
  - {from: elbow-nw.a, to: tee-w.a}
  - {from: tee-w.b, to: elbow-sw.b}
  - {from: tee-s.c, to: elbow-top-s.a}
  - {from: elbow-top-s.b, to: ball-top.a}
  - {from: ball-top.b, to: elbow-top-n.b}
  - {from: elbow-top-n.a, to: three-way-n.c}

supports:                   # legs from the floor to the underside of the lower loop's pipes
  - {position: [0.3, -0.6], height: 0.318, diameter: 0.04}
  - {position: [-0.3, 0.6], height: 0.318, diameter: 0.04}
  - {position: [0.6, -0.35], height: 0.318, diameter: 0.04}
  - {position: [0.6, 0.35], height: 0.318, diameter: 0.04}
  - {position: [-0.6, -0.3], height: 0.318, diameter: 0.04}
  - {position: [-0.6, 0.3], height: 0.318, diameter: 0.04}
