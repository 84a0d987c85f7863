# A PD-only impact on the layered leading-edge section of the seed paper (sections 4.2 and 5.1,
# Table 3 layers; 157,120 particles at 0.5 mm), with no DEM grain: the 16 gelcoat particles
# within 1 mm of the apex (0, 20 mm, 20 mm) start at 70 m/s towards the blade (-y), a crude
# stand-in for a grain with about a quarter of a 2 mm grain's kinetic energy (6.9 mJ against
# 27 mJ). 20 us at 0.8 x the stable step (186 steps; ~10 s solver loop on 2 threads): the struck
# spot breaks bonds and the stress waves cross the laminate (the paper-replication parameter set,
# clamped and absorbing cut faces, as in the section 5.1 run; docs/blade-model.md). The run with
# a real sand grain is leading_edge_sand_impact.yaml (the default of ./run.sh); `make run` runs
# this file.
name: leading_edge_pd_impact
description: Layered leading edge (Table 3), apex struck at 70 m/s (initial velocity field)

include: parameters/paper_replication.yaml   # or parameters/literature.yaml (docs/blade-model.md)

target:
  shape:
    type: leading_edge          # outer surface y = apex_height - x^2 / (2 apex_radius)
    apex_radius: 11.8 mm        # 157,120 particles at 0.5 mm (paper: 157,160; -0.03%)
    apex_height: 20 mm
    half_width: 20 mm
    y_min: -20 mm
    length: 40 mm
  spacing: 0.5 mm               # PD particle diameter (paper: radius 0.25 mm)
  horizon: 3.0001 dx
  layers:                       # outermost first, measured inward along the surface normal
    - {name: gelcoat,       material: gelcoat,     thickness: 2 mm}
    - {name: csm,           material: csm,         thickness: 2 mm}
    - {name: glass_epoxy_1, material: glass_epoxy, thickness: 2 mm}
    - {name: glass_epoxy_2, material: glass_epoxy, thickness: 2 mm}
  boundary:
    # The section is cut out of a blade. Where the laminate continues into the pressure and
    # suction sides it is clamped, one horizon deep: the bottom cut (y < -18.5 mm) and the side
    # cuts (|x| > 18.5 mm; the outer surface leaves the section through x = +-20 mm at
    # y = 3 mm). Along every cut face, the span-wise faces z = 0 and 40 mm included, an 8 mm
    # absorbing layer takes up the stress waves, so that they neither reflect back into the
    # section nor break bonds at the cuts (docs/blade-model.md measures both).
    - type: clamped
      region: {type: box, min: [-25 mm, -25 mm, -1 mm], max: [25 mm, -18.5 mm, 41 mm]}
    - type: clamped
      region: {type: box, min: [-25 mm, -25 mm, -1 mm], max: [-18.5 mm, 25 mm, 41 mm]}
    - type: clamped
      region: {type: box, min: [18.5 mm, -25 mm, -1 mm], max: [25 mm, 25 mm, 41 mm]}
    - {type: absorbing, point: [-20 mm, 0, 0], normal: [1, 0, 0], thickness: 8 mm}
    - {type: absorbing, point: [20 mm, 0, 0], normal: [-1, 0, 0], thickness: 8 mm}
    - {type: absorbing, point: [0, -20 mm, 0], normal: [0, 1, 0], thickness: 8 mm}
    - {type: absorbing, point: [0, 0, 0], normal: [0, 0, 1], thickness: 8 mm}
    - {type: absorbing, point: [0, 0, 40 mm], normal: [0, 0, -1], thickness: 8 mm}
  initial_velocity:
    - type: uniform
      region: {type: sphere, center: [0, 20 mm, 20 mm], radius: 1 mm}
      velocity: [0, -70 m/s, 0]

time:
  end: 20 us
  safety: 0.8

output:
  interval: 50
  images:
    - {field: damage, view: iso}
    - {field: damage, view: front, section_point: [0, 0, 20 mm], section_normal: [0, 0, 1], name: damage_section}
    - {field: damage, view: front, section_point: [0, 0, 20 mm], section_normal: [0, 0, 1], hide_removed: true, name: damage_section_removed}
    - {field: displacement, view: iso}
    - {field: stress, view: front, section_point: [0, 0, 20 mm], section_normal: [0, 0, 1], name: stress_section}
    - {field: layer, view: front, section_point: [0, 0, 20 mm], section_normal: [0, 0, 1], name: layers_section}

metrics:
  damage_threshold: 0.8
  mass: sphere                  # mass removed with Table 3's particle masses, rho pi/6 dx^3, whatever pd.mass
