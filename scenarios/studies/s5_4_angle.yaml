# Sections 5.4.1 and 5.4.2 of the seed paper, "Impact angle effect" (Figs. 21-24): the section-5.1
# leading edge (scenarios/blade/leading_edge_sand_impact.yaml: Table 3 layers, 0.5 mm particles)
# struck at the apex, mid-span, by a 2 mm sand grain (Table 4) at 70 m/s and 15, 30, 45, 60, 75
# and 90 degrees to the surface, the line of impact across the blade (perpendicular to its length,
# 5.4.1, Fig. 21) and along it (5.4.2, Fig. 22), with the paper's 1e-8 s step cap and 1000 us.
# Figs. 23-24 put both lines on one plot: here the `line` axis is the plots' series.
#
# Not given by the paper, chosen here (docs/blade-model.md, docs/studies.md):
# - fracture: both named parameter sets, as the `set` axis (the paper gives no fracture energies);
# - the angle is measured from the tangent plane at the aim point (90 deg: normal), the grain's
#   tangential velocity pointing +x (across) or +z (along); the start 50 um from the envelope
#   along the path (dem/aim.cpp);
# - the horizon, cut faces, restitution 0.5, friction 0.3, plastic compression: as the base
#   scenario; the metrics compared with the figures: as s5_2_velocity.yaml.
study:
  name: s5_4_angle
  description: Impact angle effect across and along the blade, sections 5.4.1-5.4.2 (Figs. 21-24)
  scenario: ../blade/leading_edge_sand_impact.yaml
  set:
    time.end: 1000 us
    output.snapshots: false
    time.stop_when: settled      # stop once the impact is over (docs/studies.md: what it changes against the full time)
    # Figs. 21-22's damage contours, and a section through the impact point. The same pictures as
    # s5_4_3_position.yaml, so that its apex cases are these across cases, run once (pdlee study
    # copies a run from a study beside it when the scenario is the same).
    output.images:
      - {field: damage, view: top, zoom_center: [2.5 mm, 18 mm, 20 mm], zoom_size: 18 mm, show_impactors: false, name: damage_top}
      - {field: damage, section_point: [0, 0, 20 mm], section_normal: [0, 0, 1], zoom_center: [2.5 mm, 16 mm, 20 mm], zoom_size: 14 mm, name: damage_section}
  axes:
    - name: angle
      key: impactors[0].aim.angle
      values: [15 deg, 30 deg, 45 deg, 60 deg, 75 deg, 90 deg]
      label: impact angle
      unit: deg
    - name: line
      key: impactors[0].aim.line
      label: line of impact
      values: [across, along]
    - name: set
      key: include
      label: parameter set
      values: {replication: ../blade/parameters/paper_replication.yaml, literature: ../blade/parameters/literature.yaml}
  plot: {x: angle, series: [line], panels: set}
  figures:
    - {y: mass_removed, unit: mg, label: total mass loss, paper: Fig. 23a, trend: increasing}
    - {y: mean_displacement_attached, unit: um, label: mean displacement of the laminate (no debris), paper: Fig. 23b}
    - {y: mean_displacement_free, unit: um, label: mean displacement (free particles and debris), paper: Fig. 23b, trend: increasing}
    - {y: max_von_mises_per_particle, unit: MPa, label: max stress per particle, paper: Fig. 24a, trend: decreasing}
    - {y: peak_force_per_particle, unit: N, label: max force per particle, paper: Fig. 24b, trend: increasing}
  pictures: [damage_top, damage_section]
