# A 2 mm sand grain at 50 m/s on a small gelcoat plate (tests/cli/test_run_outputs.py): the grain's
# outputs (impactors.csv, summary impactors, contact-force fields, a picture with the grain).
name: grain_on_plate
materials:
  sand: {density: 2650 kg/m^3, youngs_modulus: 90 GPa, poisson_ratio: 0.2}
  gelcoat: {density: 1400 kg/m^3, youngs_modulus: 7 GPa, poisson_ratio: 0.33, fracture_energy: 150 J/m^2}
target:
  shape: {type: box, min: [-3 mm, -3 mm, -2 mm], max: [3 mm, 3 mm, 0]}
  spacing: 0.5 mm
  material: gelcoat
  boundary: [{type: clamped, region: {type: box, min: [-1, -1, -1], max: [1, 1, -1.5 mm]}}]
impactors:
  - {material: sand, diameter: 2 mm, position: [0.25 mm, 0.25 mm, 1.1 mm], velocity: [10 m/s, 0, -50 m/s]}
contact: {restitution: 0.5, friction: 0.3}
time: {end: 12 us, max_step: 1e-8 s, adaptive: contact_aware}
output:
  images:
    - {field: max_contact_force, view: top, show_impactors: false, width: 400, height: 300, name: contact_force_top}
    - {field: damage, section_point: [0, 0.25 mm, 0], section_normal: [0, 1, 0], width: 400, height: 300, name: damage_section}
    - {field: stress, section_point: [0, 0.25 mm, 0], section_normal: [0, 1, 0], width: 400, height: 300, at: 3 us, name: stress_during}
