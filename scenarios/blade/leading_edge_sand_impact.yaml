# Section 5.1 of the seed paper: the layered leading-edge section (Table 3 layers; 157,120
# particles at 0.5 mm) struck normally at its apex, mid-span, by a 2 mm sand grain (Table 4) at
# 70 m/s: a rigid DEM sphere in Hertz-Mindlin contact with the PD particles it touches
# (Eq. 10-14; restitution 0.5 per pair, friction 0.3), fracture parameters from the paper-
# replication set (scenarios/blade/parameters/), elastic-perfectly-plastic bonds (Fig. 2),
# clamped and absorbing cut faces (docs/blade-model.md). 30 us with the contact-aware step: the paper's
# 1e-8 s cap while the grain is in or near contact, 0.8 x the PD stable step otherwise. The
# default scenario of ./run.sh; leading_edge_pd_impact.yaml is a PD-only variant.
name: leading_edge_sand_impact
description: Layered leading edge (Table 3), 2 mm sand grain at 70 m/s normal to the apex (section 5.1)

include: parameters/paper_replication.yaml   # or parameters/literature.yaml (docs/blade-model.md)

materials:
  sand:        {density: 2650 kg/m^3, youngs_modulus: 90 GPa,  poisson_ratio: 0.2}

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

impactors:
  # normal to the surface at the apex, mid-span, starting 50 um from the particles' envelope
  - {material: sand, diameter: 2 mm, aim: {speed: 70 m/s, angle: 90 deg, offset: 0 mm, line: across, gap: 50 um}}
# restitution_of: pair: 0.5 is each grain-particle pair's; the grain's own rebound comes out of the
# target's plastic work and fracture (summary.json impactors[].restitution_normal, about 0.7 at
# 70 m/s); restitution_of: grain makes 0.5 the grain's, but its dashpot takes the energy out
# beside the laminate instead of through it (docs/blade-model.md)
contact: {restitution: 0.5, restitution_of: pair, friction: 0.3, effective_radius: pair, effective_mass: pair}

time:
  end: 30 us
  max_step: 1e-8 s             # the paper's cap: about 580 steps per Hertz contact (5.8 us)
  safety: 0.8
  adaptive: contact_aware      # the cap while the grain is in or near contact, the PD step otherwise (docs/validation.md)

output:
  interval: 300                 # steps between ParaView snapshots (about 20 MB each)
  fields: [displacement, velocity, damage, von_mises, layer, contact_force, max_contact_force]
  images:                       # the pictures of section 5.1 (docs/pictures.md); section: the plane z = 20 mm through the impact point
    # Fig. 8, damage
    - {field: damage, view: iso}
    - {field: damage, view: top, zoom_center: [0, 18 mm, 20 mm], zoom_size: 12 mm, name: damage_top_zoom}
    # Fig. 9, von Mises stress at the peak contact force (the grain touches from 0.7 to 9.5 us; peak near 4 us); the
    # body view capped at 5 MPa as Fig. 14 below (the contact spot's 55 MPa would leave the rest one colour)
    - {field: stress, view: iso, at: 4 us, max: 5e6, name: stress_iso_4us}
    - {field: stress, section_point: [0, 0, 20 mm], section_normal: [0, 0, 1], zoom_center: [0, 18 mm, 20 mm], zoom_size: 9 mm, at: 4 us, name: stress_section_zoom_4us}
    # Fig. 10, the largest contact force each particle felt
    - {field: max_contact_force, view: top, zoom_center: [0, 20 mm, 20 mm], zoom_size: 5 mm, show_impactors: false, name: contact_force_top}
    # Fig. 11, displacement
    - {field: displacement, view: iso}
    - {field: displacement, section_point: [0, 0, 20 mm], section_normal: [0, 0, 1], zoom_center: [0, 18 mm, 20 mm], zoom_size: 9 mm, at: 4 us, name: displacement_section_zoom_4us}
    # Fig. 12, particles with damage > metrics.damage_threshold (0.8) removed
    - {field: damage, view: iso, hide_removed: true, zoom_center: [0, 18 mm, 20 mm], zoom_size: 12 mm, name: damage_removed_iso_zoom}
    # Fig. 13, the section through the impact point: the layers, and the damage across their interfaces (b: > 0.8 removed)
    - {field: damage, section_point: [0, 0, 20 mm], section_normal: [0, 0, 1], name: damage_section}
    - {field: layer, section_point: [0, 0, 20 mm], section_normal: [0, 0, 1], zoom_center: [0, 16 mm, 20 mm], zoom_size: 12 mm, name: layers_section_zoom}
    - {field: damage, section_point: [0, 0, 20 mm], section_normal: [0, 0, 1], zoom_center: [0, 16 mm, 20 mm], zoom_size: 12 mm, name: damage_section_zoom}
    - {field: damage, section_point: [0, 0, 20 mm], section_normal: [0, 0, 1], zoom_center: [0, 16 mm, 20 mm], zoom_size: 12 mm, hide_removed: true, name: damage_section_removed_zoom}
    # Fig. 14 a-f, the stress rings spreading from the impact: von Mises on the surface seen from above, one colour
    # range for all, capped at 5 MPa (the contact spot reaches 55 MPa at 0.5 mm and would leave the rings one colour)
    - {field: stress, view: top, at: [1 us, 2 us, 4 us, 6 us, 8 us, 10 us], max: 5e6, width: 460, height: 400, name: stress_rings_top}

metrics:
  damage_threshold: 0.8
  mass: sphere                  # mass removed with Table 3's particle masses, rho pi/6 dx^3, whatever pd.mass
