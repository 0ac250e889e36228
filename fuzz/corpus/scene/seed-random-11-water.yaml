# pipescan random structure, seed 11
name: random-11
tank:
  size: [16, 8, 5]
objects:
  - id: o1
    model: r-tee
    position: [-0.207, 0.387, 0.713]
    rotation_deg: [0, 0, 180]
  - id: o2
    model: elbow
    attach: {port: a, to: o1.c, pipe_length: 0.37, roll_deg: 0}
  - id: o3
    model: elbow
    attach: {port: a, to: o2.b, pipe_length: 0.18, roll_deg: 180}
  - id: o4
    model: r-tee
    attach: {port: a, to: o1.a, pipe_length: 0.14, roll_deg: 270}
  - id: o5
    model: 3-way-ball-valve
    attach: {port: a, to: o4.b, pipe_length: 0.23, roll_deg: 90}
  - id: o6
    model: r-tee
    attach: {port: a, to: o4.c, pipe_length: 0.12, roll_deg: 90}
  - id: o7
    model: butterfly-valve
    attach: {port: b, to: o5.c, pipe_length: 0.12, roll_deg: 90}
  - id: o8
    model: 3-way-ball-valve
    attach: {port: a, to: o3.b, pipe_length: 0.14, roll_deg: 180}
  - id: o9
    model: r-tee
    attach: {port: c, to: o6.c, pipe_length: 0.17, roll_deg: 0}
  - id: o10
    model: butterfly-valve
    attach: {port: b, to: o9.b, pipe_length: 0.16, roll_deg: 90}
supports:
  - {position: [-0.207, 0.118], height: 0.681, diameter: 0.04}
  - {position: [-0.381, -0.151], height: 0.681, diameter: 0.04}
  - {position: [-0.053, 0.387], height: 0.681, diameter: 0.04}
  - {position: [0.3, 0.387], height: 0.681, diameter: 0.04}
water:
  refractive_index: 1.34
  attenuation_per_m: 0.4
  scattering_per_m: 0.22
  scattering_asymmetry: 0.9
  forward_scatter_deg: 4
  particles_per_litre: 3
  particle_diameter_mm: 0.7
