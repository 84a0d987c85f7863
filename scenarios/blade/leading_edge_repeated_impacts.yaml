# Section 5.5 of the seed paper ("Multiple particle impacts", Figs. 28-29): five sand grains,
# D = 2 mm, at v = 60 m/s and theta = 45 deg "relative to the blade length", strike the same point
# of the leading edge one after another. Fig. 28 a-e shows the damage after each impact, Fig. 29
# the mass loss (a) and the mean displacement (b) against the number of impacts; summary.json
# `impacts` has the state after each one (docs/outputs.md; "after impact k" is the state just
# before grain k + 1 first touches the target, the end of the run for the last).
#
# The section, its layers, boundaries, contact and step are those of section 5.1
# (leading_edge_sand_impact.yaml), copied rather than included: a study or `--set include=FILE`
# swaps the parameter set by replacing this file's `include`, which would drop an included
# scenario along with it. What the paper does not give, and what was chosen:
#   * the plane of impact: "45 deg relative to the blade length" is read as section 5.4.2's line
#     of impact along the blade (aim.line: along): the grain flies in the y-z plane through the
#     apex, 45 deg to the surface, towards +z (along the span);
#   * the point: the apex at mid-span (offset 0), the same for all five; each grain is aimed on the
#     undeformed particles' envelope (dem/aim.cpp), so the later ones fly the same line into the
#     crater the earlier ones left;
#   * the interval: 100 us between launches (aim.launch_time pulls each start back along its line
#     by speed x launch_time, so it arrives that much later). Measured on one grain at 0.5 mm
#     (docs/studies-repeated-impacts.md): the contact lasts 10.8 us; 99% of its broken bonds
#     exist 28 us after the first touch, 99.9% after 50 us, and the mass removed is final after
#     45 us, so each impact's damage has settled before the next grain arrives;
#   * the grains among themselves (sphere-sphere contact is on; impactors.csv `other_contacts`
#     shows it): the first grain rebounds forward along the span, (0, 29, 27) m/s at 0.5 mm, and
#     its centre stays 3.25 mm (> 2 mm) from the second grain's. They can meet, though: a grain
#     rebounding along the normal at 41 m/s needs about 120 us between launches to clear the
#     next one's line, and with the paper-replication set the later grains do not rebound at all:
#     from the second on they stay in the crater (in contact with its debris to the end of the
#     run), and the third, fourth and fifth strike the grains lodged there (from 235 us on at
#     0.5 mm). No spacing short of the run avoids that; the records say so (`rebound_status`
#     `in_contact` / `moving_in` at the next impact). A grain also first touches the debris above
#     the crater, 1 to 4 mm up its line, before it reaches the surface (so up to 66 us early);
#   * the rest of the run after the fifth impact: 100 us, as after the others (time.end 500 us);
#   * the fracture parameters: the paper-replication set (scenarios/blade/parameters/), as in
#     section 5.1; the literature set by `--set include=scenarios/blade/parameters/literature.yaml`
#     or the study scenarios/studies/s5_5_repeated_impacts.yaml, which runs both.
name: leading_edge_repeated_impacts
description: Layered leading edge (Table 3), five 2 mm sand grains at 60 m/s and 45 deg along the span, one after another on the apex (section 5.5)

include: parameters/paper_replication.yaml   # or parameters/literature.yaml (docs/blade-model.md)

materials:
  sand:        {density: 2650 kg/m^3, youngs_modulus: 90 GPa,  poisson_ratio: 0.2}

target:                         # section 5.1's (leading_edge_sand_impact.yaml)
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
    # Clamped one horizon deep where the laminate continues into the pressure and suction sides,
    # an 8 mm absorbing layer along every cut face (docs/blade-model.md; as section 5.1).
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

impactors:
  # Five grains on one line: 45 deg to the surface at the apex, mid-span, in the plane along the
  # span; each starts 50 um (normal distance) from the particles' envelope plus speed x
  # launch_time back along the line, so they touch about 1.2 us + 0, 100, 200, 300, 400 us.
  - {material: sand, diameter: 2 mm, aim: {speed: 60 m/s, angle: 45 deg, offset: 0 mm, line: along, gap: 50 um, launch_time: 0 us}}
  - {material: sand, diameter: 2 mm, aim: {speed: 60 m/s, angle: 45 deg, offset: 0 mm, line: along, gap: 50 um, launch_time: 100 us}}
  - {material: sand, diameter: 2 mm, aim: {speed: 60 m/s, angle: 45 deg, offset: 0 mm, line: along, gap: 50 um, launch_time: 200 us}}
  - {material: sand, diameter: 2 mm, aim: {speed: 60 m/s, angle: 45 deg, offset: 0 mm, line: along, gap: 50 um, launch_time: 300 us}}
  - {material: sand, diameter: 2 mm, aim: {speed: 60 m/s, angle: 45 deg, offset: 0 mm, line: along, gap: 50 um, launch_time: 400 us}}
contact: {restitution: 0.5, restitution_of: pair, friction: 0.3, effective_radius: pair, effective_mass: pair}   # section 5.1's

time:
  # The paper's cap of 1e-8 s holds while any grain is in or near contact, which with grains lodged
  # in the crater is most of the run: 43,000 steps at 1 mm (measured), some 50,000 at 0.5 mm (an
  # estimate: half an hour on 2 quiet cores). `--set time.max_step="1 us" --set time.steps_per_contact=25` leaves the
  # step to the contact limit, which at 0.5 mm is 0.8 x the stable step throughout (78 ns: 75
  # steps per grain-blade Hertz contact at 60 m/s, 31 per grain-grain): 6,401 steps, 8.3 minutes
  # on this 2-core machine under load (docs/studies-repeated-impacts.md compares the two at 1 mm).
  end: 500 us                   # five intervals of 100 us
  max_step: 1e-8 s              # the paper's cap while a grain is in or near contact
  safety: 0.8
  adaptive: contact_aware       # 0.8 x the PD stable step in between (docs/validation.md)

output:
  snapshots: false              # 20 MB each at 0.5 mm; set true (with output.interval) for ParaView
  interval: 2000
  fields: [displacement, velocity, damage, von_mises, layer, contact_force, max_contact_force]
  images:
    # Fig. 28 a-e: the damage seen from above after each impact, at 100, 200, 300, 400 us (each
    # just before the next grain arrives, 1.2 us later) and at the end; one montage, one colour
    # range (damage 0 to 1). The grains are drawn (grey, with their velocity).
    - {field: damage, view: top, zoom_center: [0, 18 mm, 20 mm], zoom_size: 12 mm, at: [100 us, 200 us, 300 us, 400 us, 500 us], width: 460, height: 400, name: damage_top_after_each_impact}
    # the same through the plane of impact (x = 0, the y-z plane the grains fly in): the crater
    # deepening through the layers
    - {field: damage, section_point: [0, 0, 0], section_normal: [1, 0, 0], zoom_center: [0, 16 mm, 20 mm], zoom_size: 12 mm, at: [100 us, 200 us, 300 us, 400 us, 500 us], width: 460, height: 400, name: damage_section_after_each_impact}
    # after the fifth: the whole section, and the particles with damage > 0.8 removed (Fig. 12's view)
    - {field: damage, view: iso, name: damage_iso}
    - {field: damage, view: iso, hide_removed: true, zoom_center: [0, 18 mm, 20 mm], zoom_size: 12 mm, name: damage_removed_iso_zoom}

metrics:
  damage_threshold: 0.8
  mass: sphere                  # Table 3's particle masses, rho pi/6 dx^3 (as section 5.1)
