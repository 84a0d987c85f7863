# A 2 mm sand grain at 70 m/s on a gelcoat block with absorbing sides (tests/cli/test_run_outputs.py):
# the run stops once the impact is over (time.stop_when: settled), long before time.end.
name: grain_settles
materials:
  sand: {density: 2650 kg/m^3, youngs_modulus: 90 GPa, poisson_ratio: 0.2}
  gelcoat: {density: 1400 kg/m^3, youngs_modulus: 7 GPa, poisson_ratio: 0.33, fracture_energy: 150 J/m^2}
target:
  shape: {type: box, min: [-4 mm, -4 mm, -3 mm], max: [4 mm, 4 mm, 0]}
  spacing: 0.5 mm
  material: gelcoat
  boundary:
    - {type: clamped, region: {type: box, min: [-1, -1, -1], max: [1, 1, -2.5 mm]}}
    - {type: absorbing, point: [-4 mm, 0, 0], normal: [1, 0, 0], thickness: 2 mm}
    - {type: absorbing, point: [4 mm, 0, 0], normal: [-1, 0, 0], thickness: 2 mm}
    - {type: absorbing, point: [0, -4 mm, 0], normal: [0, 1, 0], thickness: 2 mm}
    - {type: absorbing, point: [0, 4 mm, 0], normal: [0, -1, 0], thickness: 2 mm}
    - {type: absorbing, point: [0, 0, -3 mm], normal: [0, 0, 1], thickness: 3 mm}
impactors:
  - {material: sand, diameter: 2 mm, position: [0.1 mm, 0.2 mm, 1.05 mm], velocity: [0, 0, -70 m/s]}
contact: {restitution: 0.5, friction: 0.3}
time:
  end: 400 us
  max_step: 1e-8 s
  adaptive: contact_aware
  stop_when: settled
  settle: {window: 3 us, kinetic_fraction: 0.01}
output:
  interval: 1000
  images:
    - {field: damage, section_point: [0, 0.2 mm, 0], section_normal: [0, 1, 0], width: 400, height: 300, name: damage_section}
    - {field: stress, view: top, at: [2 us, 300 us], width: 200, height: 150, name: stress_sequence}
