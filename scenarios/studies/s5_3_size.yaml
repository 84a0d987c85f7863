# Section 5.3 of the seed paper, "Particle size effect" (Figs. 18-20): the section-5.1 leading
# edge (scenarios/blade/leading_edge_sand_impact.yaml: Table 3 layers, 0.5 mm particles) struck
# normally at the apex, mid-span, at 70 m/s by sand grains (Table 4) of D = 0.1, 0.5, 1, 2 and 5 mm,
# with the paper's 1e-8 s step cap and 400 us of simulated time.
#
# Not given by the paper, chosen here (docs/blade-model.md, docs/studies.md):
# - fracture: both named parameter sets, as the `set` axis (the paper gives no fracture energies);
# - the horizon (3.0001 dx), the cut faces (clamped + 8 mm absorbing layers), the pair restitution
#   0.5 and friction 0.3, the plastic compression law: as the base scenario;
# - the start: 50 um from the particles' envelope for every size (aim.gap), so each grain meets the
#   surface at 0.7 us;
# - the D = 0.1 mm grain is 66 times lighter than one gelcoat particle: it touches one to four
#   particles, and the contact-aware step resolves its 0.29 us contact with 100 steps;
# - the metrics compared with the figures: as s5_2_velocity.yaml.
study:
  name: s5_3_size
  description: Particle size effect, section 5.3 (Figs. 18-20)
  scenario: ../blade/leading_edge_sand_impact.yaml
  set:
    time.end: 400 us
    output.snapshots: false
    time.stop_when: settled      # stop once the impact is over (docs/studies.md: what it changes against the full time)
    output.images:             # Fig. 18's damage contours, and a section through the impact point
      - {field: damage, view: top, zoom_center: [0, 18 mm, 20 mm], zoom_size: 16 mm, show_impactors: false, name: damage_top}
      - {field: damage, section_point: [0, 0, 20 mm], section_normal: [0, 0, 1], zoom_center: [0, 16 mm, 20 mm], zoom_size: 12 mm, name: damage_section}
  axes:
    - name: size
      key: impactors[0].diameter
      values: [0.1 mm, 0.5 mm, 1 mm, 2 mm, 5 mm]
      label: particle diameter
      unit: mm
    - name: set
      key: include
      label: parameter set
      values: {replication: ../blade/parameters/paper_replication.yaml, literature: ../blade/parameters/literature.yaml}
  plot: {x: size, panels: set}
  figures:
    - {y: mass_removed, unit: mg, label: total mass loss, paper: Fig. 19a, trend: increasing}
    - {y: mean_displacement_attached, unit: um, label: mean displacement of the laminate (no debris), paper: Fig. 19b}
    - {y: mean_displacement_free, unit: um, label: mean displacement (free particles and debris), paper: Fig. 19b, trend: increasing}
    - {y: max_von_mises_per_particle, unit: MPa, label: max stress per particle, paper: Fig. 20a, trend: decreasing}
    - {y: peak_force_per_particle, unit: N, label: max force per particle, paper: Fig. 20b, trend: increasing}
  pictures: [damage_top, damage_section]
