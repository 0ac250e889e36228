# Coastal water for the realistic track: Petzold's coastal-ocean measurement at 530 nm, beam
# attenuation c = 0.398 /m of which b = 0.219 /m scatters (the Henyey-Greenstein g = 0.924 fit
# is the scene format's default), and some marine snow crossing the laser sheet.
water:
  refractive_index: 1.34
  attenuation_per_m: 0.398
  scattering_per_m: 0.219
  particles_per_litre: 2
  particle_diameter_mm: 0.5
