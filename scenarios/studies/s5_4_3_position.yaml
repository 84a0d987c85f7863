# Section 5.4.3 of the seed paper, "Impacts on the side of leading edge" (Figs. 25-27): the
# section-5.1 leading edge (scenarios/blade/leading_edge_sand_impact.yaml: Table 3 layers, 0.5 mm
# particles) struck by a 2 mm sand grain (Table 4) at 70 m/s, on the apex and slightly to its side,
# at 15, 30, 45, 60, 75 and 90 degrees to the surface, the line of impact across the blade, with
# the paper's 1e-8 s step cap and 1000 us. Figs. 26-27 put both positions on one plot: here the
# `position` axis is the plots' series.
#
# Not given by the paper, chosen here (docs/blade-model.md, docs/studies.md):
# - "slightly to the side": 5 mm of arc from the apex across the blade (x = 4.9 mm, where the
#   surface has turned 22.6 degrees; the grain's 1 mm radius stays clear of the apex);
# - the angle is measured from the tangent plane at the aim point, the tangential velocity pointing
#   away from the apex (+x);
# - fracture: both named parameter sets, as the `set` axis; the horizon, cut faces, restitution,
#   friction, plastic compression and metrics: as s5_2_velocity.yaml.
# The paper's remark that the position matters little for D <= 1 mm: s5_4_3_position_size.yaml.
study:
  name: s5_4_3_position
  description: Impacts on the apex and beside it, section 5.4.3 (Figs. 25-27)
  scenario: ../blade/leading_edge_sand_impact.yaml
  set:
    time.end: 1000 us
    output.snapshots: false
    time.stop_when: settled      # stop once the impact is over (docs/studies.md: what it changes against the full time)
    impactors[0].aim.line: across
    output.images:             # Fig. 25's damage contours and a section (as s5_4_angle.yaml: its across cases are the apex here)
      - {field: damage, view: top, zoom_center: [2.5 mm, 18 mm, 20 mm], zoom_size: 18 mm, show_impactors: false, name: damage_top}
      - {field: damage, section_point: [0, 0, 20 mm], section_normal: [0, 0, 1], zoom_center: [2.5 mm, 16 mm, 20 mm], zoom_size: 14 mm, name: damage_section}
  axes:
    - name: angle
      key: impactors[0].aim.angle
      values: [15 deg, 30 deg, 45 deg, 60 deg, 75 deg, 90 deg]
      label: impact angle
      unit: deg
    - name: position
      key: impactors[0].aim.offset
      label: impact position
      values: {apex: 0 mm, side: 5 mm}
    - name: set
      key: include
      label: parameter set
      values: {replication: ../blade/parameters/paper_replication.yaml, literature: ../blade/parameters/literature.yaml}
  plot: {x: angle, series: [position], panels: set}
  figures:
    - {y: mass_removed, unit: mg, label: total mass loss, paper: Fig. 26a}
    - {y: mean_displacement_attached, unit: um, label: mean displacement of the laminate (no debris), paper: Fig. 26b}
    - {y: mean_displacement_free, unit: um, label: mean displacement (free particles and debris), paper: Fig. 26b}
    - {y: max_von_mises_per_particle, unit: MPa, label: max stress per particle, paper: Fig. 27b}
    - {y: peak_force_per_particle, unit: N, label: max force per particle, paper: Fig. 27a}
  pictures: [damage_top, damage_section]
