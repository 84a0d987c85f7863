# Small fracturing PD run used by the CLI tests (tests/cli/test_run_outputs.py,
# tests/cli/test_determinism.py): a 20 x 10 x 20 mm three-layer plate (gelcoat / csm /
# glass-epoxy, the materials of tests/physics/helpers.hpp) at 1 mm spacing (4,000 particles).
# As in the blade scenarios y is up: the struck face is y = 10 mm, the bottom (y < 1 mm) is
# clamped, and the particles within 2 mm of the top centre start at -150 m/s. Bonds break from
# the first step; 20 us (93 steps) take well under a second on one thread.
name: fracture_plate
description: CLI test fixture - 3-layer plate, top centre struck at 150 m/s (initial velocity)

materials:
  gelcoat:     {density: 1400 kg/m^3, youngs_modulus: 7 GPa,   poisson_ratio: 0.33, fracture_energy: 150 J/m^2}
  csm:         {density: 1100 kg/m^3, youngs_modulus: 3.5 GPa, poisson_ratio: 0.33, fracture_energy: 1000 J/m^2}
  glass_epoxy: {density: 2540 kg/m^3, youngs_modulus: 26 GPa,  poisson_ratio: 0.25, fracture_energy: 1000 J/m^2}

interfaces:
  - {between: [gelcoat, csm],     fracture_energy: 150 J/m^2}
  - {between: [csm, glass_epoxy], fracture_energy: 500 J/m^2}

target:
  shape: {type: half_space_block, min: [0, 0, 0], max: [20 mm, 10 mm, 20 mm], normal: [0, 1, 0]}  # layers: down from y = 10 mm
  spacing: 1 mm
  horizon: 3.0001 dx
  layers:
    - {name: gelcoat,     material: gelcoat,     thickness: 2 mm}
    - {name: csm,         material: csm,         thickness: 2 mm}
    - {name: glass_epoxy, material: glass_epoxy, thickness: 6 mm}
  boundary:
    - type: clamped
      region: {type: box, min: [-1 mm, -1 mm, -1 mm], max: [21 mm, 1 mm, 21 mm]}
  initial_velocity:
    - type: uniform
      region: {type: sphere, center: [10 mm, 10 mm, 10 mm], radius: 2 mm}
      velocity: [0, -150 m/s, 0]

time:
  end: 20 us
  safety: 0.8

output:
  interval: 25                  # snapshots at steps 0, 25, 50, 75 and the last (93)
  images:
    - {field: damage, view: iso, width: 400, height: 300}
    - {field: damage, view: front, section_point: [10 mm, 5 mm, 10 mm], section_normal: [0, 0, 1], name: damage_section, width: 480, height: 360}
    # a time sequence (one montage of 2 x 2 panels of 200 x 150, one colour range) of a section seen from iso
    - {field: stress, view: iso, section_point: [10 mm, 5 mm, 10 mm], section_normal: [0, 0, 1], at: [5 us, 10 us, 15 us, 20 us], width: 200, height: 150, colormap: rainbow, name: stress_sequence}

metrics:
  damage_threshold: 0.8
