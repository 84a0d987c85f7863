# Section 5.2 of the seed paper, "Impact velocity effect" (Figs. 15-17): the section-5.1 leading
# edge (scenarios/blade/leading_edge_sand_impact.yaml: Table 3 layers, 0.5 mm particles) struck
# normally at the apex, mid-span, by a 2 mm sand grain (Table 4) at 30, 50, 70 and 100 m/s, with
# the paper's 1e-8 s step cap and 1000 us of simulated time.
#
# Not given by the paper, chosen here (docs/blade-model.md, docs/studies.md):
# - fracture: both named parameter sets, as the `set` axis (the paper gives no fracture energies);
# - the horizon (3.0001 dx), the cut faces (clamped + 8 mm absorbing layers), the pair restitution
#   0.5 and friction 0.3, the plastic compression law: as the base scenario;
# - the metrics compared with the figures: mass with damage > 0.8 and Table 3's sphere masses
#   (Fig. 16a), the mean displacement of the free particles, debris included, and of the laminate
#   alone (Fig. 16b), the largest von Mises stress of a
#   particle at the end (Fig. 17a), the largest net force on a particle during the run (Fig. 17b).
study:
  name: s5_2_velocity
  description: Impact velocity effect, section 5.2 (Figs. 15-17)
  scenario: ../blade/leading_edge_sand_impact.yaml
  set:
    time.end: 1000 us
    output.snapshots: false
    time.stop_when: settled      # stop once the impact is over (docs/studies.md: what it changes against the full time)
    output.images:             # Fig. 15's damage contours, and a section through the impact point
      - {field: damage, view: top, zoom_center: [0, 18 mm, 20 mm], zoom_size: 16 mm, show_impactors: false, name: damage_top}
      - {field: damage, section_point: [0, 0, 20 mm], section_normal: [0, 0, 1], zoom_center: [0, 16 mm, 20 mm], zoom_size: 12 mm, name: damage_section}
  axes:
    - name: speed
      key: impactors[0].aim.speed
      values: [30 m/s, 50 m/s, 70 m/s, 100 m/s]
      label: impact velocity
      unit: m/s
    - name: set
      key: include
      label: parameter set
      values: {replication: ../blade/parameters/paper_replication.yaml, literature: ../blade/parameters/literature.yaml}
  plot: {x: speed, panels: set}
  figures:
    - {y: mass_removed, unit: mg, label: total mass loss, paper: Fig. 16a, trend: increasing}
    - {y: mean_displacement_free, unit: um, label: mean displacement (free particles and debris), paper: Fig. 16b, trend: increasing}
    - {y: mean_displacement_attached, unit: um, label: mean displacement of the laminate (no debris), paper: Fig. 16b}
    - {y: max_von_mises_per_particle, unit: MPa, label: max stress per particle, paper: Fig. 17a, trend: decreasing}
    - {y: peak_force_per_particle, unit: N, label: max force per particle, paper: Fig. 17b, trend: increasing}
  pictures: [damage_top, damage_section]
