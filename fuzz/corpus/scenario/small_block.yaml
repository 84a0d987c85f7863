# A small valid scenario: a 6 x 6 x 6 mm block of one material, spacing 1 mm, 2 us.
# The base of the bad-input fixtures (tests/fixtures/bad/, one defect each) and of the --set
# tests in tests/cli/test_bad_inputs.py. Checks in well under a second.
name: small_block
description: 6 mm cube of gelcoat moving at 1 m/s

materials:
  gelcoat:
    density: 1400 kg/m^3
    youngs_modulus: 7 GPa
    poisson_ratio: 0.33
    fracture_energy: 150 J/m^2

target:
  shape: {type: box, min: [0, 0, 0], max: [6 mm, 6 mm, 6 mm]}
  spacing: 1 mm
  horizon: 3.0001 dx
  material: gelcoat
  initial_velocity:
    - type: uniform
      region: {type: all}
      velocity: [0, 0, -1 m/s]

time:
  end: 2 us

output:
  interval: 0
