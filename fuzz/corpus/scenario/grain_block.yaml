name: fuzz
materials:
  sand: {density: 2650, youngs_modulus: 90 GPa, poisson_ratio: 0.2}
  gelcoat: {density: 1400, youngs_modulus: 7 GPa, poisson_ratio: 0.33, fracture_energy: 150 J/m^2}
target:
  shape: {type: box, min: [-2 mm, -2 mm, -2 mm], max: [2 mm, 2 mm, 0]}
  spacing: 0.5 mm
  material: gelcoat
impactors:
  - {material: sand, diameter: 1 mm, position: [0, 0, 0.8 mm], velocity: [0, 0, -70 m/s]}
time: {end: 1 us}
